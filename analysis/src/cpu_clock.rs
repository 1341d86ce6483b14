//! CPU time of the calling thread, for the per-stage split of `cells bench`.
//!
//! Stage times used to be wall-clock laps on each thread; on a shared machine (more runnable
//! threads than cores) a lap then also counts the time the thread sat preempted, and the split
//! reflected the load more than the code. [`CpuClock`] reads the thread's own CPU clock
//! (`CLOCK_THREAD_CPUTIME_ID`: a system call, 0.2 µs in a tight loop here and more between the
//! stages of a frame). Elsewhere than on Linux it falls back to the wall clock. Only
//! `cells bench` times the stages; elsewhere the clocks are off ([`CpuClock::start_if`]).

use std::time::Instant;

/// A running lap timer on the calling thread's CPU clock \[ns\].
pub struct CpuClock {
    last: u64,
    wall: Instant,
    /// A clock that is off reads nothing and laps 0 ([`CpuClock::start_if`]).
    on: bool,
}

/// CPU time consumed by the calling thread so far \[ns\], or `None` where unsupported.
#[cfg(target_os = "linux")]
pub fn thread_cpu_ns() -> Option<u64> {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime only writes the timespec we pass, which lives on this stack frame;
    // std offers no per-thread CPU clock.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    (rc == 0).then(|| ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64)
}

/// CPU time consumed by the calling thread so far [ns], or `None` where unsupported.
#[cfg(not(target_os = "linux"))]
pub fn thread_cpu_ns() -> Option<u64> {
    None
}

impl CpuClock {
    /// Start timing on the calling thread.
    pub fn start() -> Self {
        CpuClock::start_if(true)
    }

    /// Start timing if `on`; otherwise a clock whose laps are 0 and cost no system call.
    pub fn start_if(on: bool) -> Self {
        let wall = Instant::now();
        let last = if on { thread_cpu_ns().unwrap_or(0) } else { 0 };
        CpuClock { last, wall, on }
    }

    /// Time since the previous lap (or the start) \[ns\], and restart.
    pub fn lap(&mut self) -> u64 {
        if !self.on {
            return 0;
        }
        match thread_cpu_ns() {
            Some(now) => {
                let d = now.saturating_sub(self.last);
                self.last = now;
                d
            }
            None => {
                let now = Instant::now();
                let d = now.duration_since(self.wall).as_nanos() as u64;
                self.wall = now;
                d
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn laps_count_work_not_sleep() {
        let mut c = CpuClock::start();
        let mut x = 0u64;
        for i in 0..2_000_000u64 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(i);
        }
        std::hint::black_box(x);
        let busy = c.lap();
        std::thread::sleep(std::time::Duration::from_millis(30));
        let idle = c.lap();
        assert!(busy > 0);
        if thread_cpu_ns().is_some() {
            assert!(idle < 10_000_000, "sleeping counted as CPU time: {idle} ns");
        }
    }
}
