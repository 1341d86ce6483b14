//! A fixed team of step threads that stay awake between the parallel loops of a step.
//!
//! A step has three parallel loops (kick–drift, pairs, gather) of ~50–150 µs each on two
//! threads, with a few µs of serial work between them. A general pool (rayon) puts an idle
//! worker to sleep after a few rounds of looking for work, and waking it costs a system call
//! and a scheduler round trip at every loop. The team instead keeps its helper threads
//! spinning for [`SPIN`] after each loop, so that the next loop starts at once, and lets them
//! sleep (park) only after that, so that a world waiting on the protocol or the recorder does
//! not hold a core; the caller waiting for the helpers to finish a loop does the same.
//!
//! [`Team::run`] hands one closure to every thread, itself included as thread 0, and returns
//! once every thread that started it has finished it; [`Team::for_each`] hands out items.
//! Thread t takes item t first, so that while all threads run, each keeps working on the same
//! grains from step to step and finds them in its own cache; then any item left. A helper
//! that has not started a loop by the time the caller has done every item is not waited for:
//! the caller closes that loop for it. So a team of more threads than free cores (several
//! worlds on few cores, `--threads` above the core count) does not wait at every loop for a
//! thread that the scheduler has not run yet. It still loses time there, to the spinning:
//! two `sim record --preset tiny` runs of two threads each at once on two cores took 7.9 s
//! against 4.2 s with rayon (session 8), where one run alone takes 3.1–5.2 s.

use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::{JoinHandle, Thread};
use std::time::{Duration, Instant};

/// How long a waiting thread spins before it parks (sleeps until woken): longer than the serial
/// work between the loops of a step (a few µs), shorter than a time slice.
pub const SPIN: Duration = Duration::from_micros(30);

/// Spin until `ready()` holds or [`SPIN`] has passed; returns whether it holds.
#[inline]
fn spin_until(ready: impl Fn() -> bool) -> bool {
    let start = Instant::now();
    let mut round = 0u32;
    loop {
        if ready() {
            return true;
        }
        round = round.wrapping_add(1);
        if round % 64 == 0 && start.elapsed() > SPIN {
            return false;
        }
        std::hint::spin_loop();
    }
}

/// The job of the current generation: a closure borrowed for the duration of [`Team::run`],
/// its lifetime erased (see the safety note there).
type Job = &'static (dyn Fn(usize) + Sync);

struct Shared {
    /// Raised by [`Team::run`] to publish a job (generation g ≥ 1).
    generation: AtomicU64,
    job: Mutex<Option<Job>>,
    /// Per helper: 2g once it has entered generation g's job, 2g + 1 once the caller has
    /// closed generation g for it before it entered. Whoever moves it first decides.
    claim: Vec<AtomicU64>,
    /// Per helper: the last generation whose job it finished.
    finished: Vec<AtomicU64>,
    /// Helpers that are parked or about to park.
    sleeping: AtomicUsize,
    /// The thread waiting in [`Team::run`] for the helpers, and whether it is parked or about
    /// to park.
    caller: Mutex<Option<Thread>>,
    caller_sleeping: AtomicBool,
    /// A helper's job panicked in this generation.
    panicked: AtomicBool,
    quit: AtomicBool,
}

/// `threads` threads: the caller of [`Team::run`] and `threads − 1` helpers.
pub struct Team {
    shared: Arc<Shared>,
    helpers: Vec<JoinHandle<()>>,
}

impl std::fmt::Debug for Team {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Team").field("threads", &self.threads()).finish()
    }
}

impl Team {
    /// A team of `threads` (≥ 1) threads; fails if the system cannot start a thread.
    pub fn new(threads: usize) -> std::io::Result<Team> {
        let h = threads.max(1) - 1;
        let shared = Arc::new(Shared {
            generation: AtomicU64::new(0),
            job: Mutex::new(None),
            claim: (0..h).map(|_| AtomicU64::new(0)).collect(),
            finished: (0..h).map(|_| AtomicU64::new(0)).collect(),
            sleeping: AtomicUsize::new(0),
            caller: Mutex::new(None),
            caller_sleeping: AtomicBool::new(false),
            panicked: AtomicBool::new(false),
            quit: AtomicBool::new(false),
        });
        let mut team = Team { shared, helpers: Vec::new() };
        for t in 1..=h {
            let s = Arc::clone(&team.shared);
            let h = std::thread::Builder::new().name(format!("sim-step-{t}")).spawn(move || helper(&s, t))?;
            team.helpers.push(h);
        }
        Ok(team)
    }

    /// Number of threads, the caller included.
    pub fn threads(&self) -> usize {
        self.helpers.len() + 1
    }

    /// Run `f(t)` on thread 0 (the calling thread) and on every helper t that starts before
    /// thread 0 has returned from it; return when all of those have returned. A panic in any
    /// of them is resumed here, after all have finished.
    pub fn run(&self, f: &(dyn Fn(usize) + Sync)) {
        let s = &*self.shared;
        if self.helpers.is_empty() {
            return f(0);
        }
        // SAFETY: a helper uses the job only after it has entered the generation (`claim` =
        // 2g) and until it has marked it finished, and this function does not return (nor
        // unwind: `Wait` waits on drop) before every helper has either finished it or been
        // shut out of it (`claim` = 2g + 1, after which it does not read the job), so the
        // borrow outlives every use.
        let job: Job = unsafe { std::mem::transmute::<&(dyn Fn(usize) + Sync), Job>(f) };
        *s.job.lock().unwrap_or_else(|e| e.into_inner()) = Some(job);
        let g = s.generation.fetch_add(1, Ordering::SeqCst) + 1;
        if s.sleeping.load(Ordering::SeqCst) > 0 {
            for h in &self.helpers {
                h.thread().unpark();
            }
        }
        let wait = Wait { shared: s, generation: g };
        f(0);
        drop(wait);
        if s.panicked.swap(false, Ordering::Relaxed) {
            resume_unwind(Box::new("a step thread panicked"));
        }
    }

    /// Run `f(i, items[i])` once for every item, each on one of the threads: thread t takes
    /// item t first, then any item no thread has taken yet, in order.
    pub fn for_each<T: Send>(&self, items: Vec<T>, f: impl Fn(usize, T) + Sync) {
        let cells: Vec<Mutex<Option<T>>> = items.into_iter().map(|x| Mutex::new(Some(x))).collect();
        let take = |i: usize| cells[i].lock().unwrap_or_else(|e| e.into_inner()).take();
        self.run(&|t| {
            if t < cells.len() {
                if let Some(x) = take(t) {
                    f(t, x);
                }
            }
            for i in 0..cells.len() {
                if let Some(x) = take(i) {
                    f(i, x);
                }
            }
        });
    }
}

/// Waits, also while unwinding, until every helper has finished the generation's job or has
/// been shut out of it.
struct Wait<'a> {
    shared: &'a Shared,
    generation: u64,
}

impl Drop for Wait<'_> {
    fn drop(&mut self) {
        let s = self.shared;
        let g = self.generation;
        for (claim, finished) in s.claim.iter().zip(&s.finished) {
            let mut c = claim.load(Ordering::Acquire);
            // shut the helper out unless it has entered (claims only grow, and a helper
            // enters no later generation than g before this returns)
            while c != 2 * g {
                match claim.compare_exchange(c, 2 * g + 1, Ordering::AcqRel, Ordering::Acquire) {
                    Ok(_) => break,
                    Err(now) => c = now,
                }
            }
            if c != 2 * g {
                continue;
            }
            let done = || finished.load(Ordering::Acquire) >= g;
            if !spin_until(done) {
                *s.caller.lock().unwrap_or_else(|e| e.into_inner()) = Some(std::thread::current());
                loop {
                    s.caller_sleeping.store(true, Ordering::SeqCst);
                    // a helper finishing after this load sees the flag and unparks us (it
                    // reads the flag after marking itself finished, both SeqCst)
                    if finished.load(Ordering::SeqCst) >= g {
                        break;
                    }
                    std::thread::park();
                }
                s.caller_sleeping.store(false, Ordering::SeqCst);
            }
        }
        *s.job.lock().unwrap_or_else(|e| e.into_inner()) = None;
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        self.shared.quit.store(true, Ordering::SeqCst);
        self.shared.generation.fetch_add(1, Ordering::SeqCst);
        for h in self.helpers.drain(..) {
            h.thread().unpark();
            let _ = h.join();
        }
    }
}

/// Helper `t` (≥ 1): wait for a generation, enter it unless the caller has closed it, run the
/// job, mark it finished.
fn helper(s: &Shared, t: usize) {
    let (claim, finished) = (&s.claim[t - 1], &s.finished[t - 1]);
    let mut seen = 0u64;
    loop {
        // spin for the next generation, then park
        let fresh = || s.generation.load(Ordering::Acquire) != seen;
        if !spin_until(fresh) {
            loop {
                s.sleeping.fetch_add(1, Ordering::SeqCst);
                // a generation published after this load unparks us (it reads `sleeping`
                // after raising `generation`, both SeqCst)
                let published = s.generation.load(Ordering::SeqCst) != seen;
                if !published {
                    std::thread::park();
                }
                s.sleeping.fetch_sub(1, Ordering::SeqCst);
                if published || fresh() {
                    break;
                }
            }
        }
        let g = s.generation.load(Ordering::Acquire);
        seen = g;
        if s.quit.load(Ordering::SeqCst) {
            return;
        }
        // enter generation g, unless the caller has closed it (or a later one) for us
        let c = claim.load(Ordering::Acquire);
        if c >= 2 * g || claim.compare_exchange(c, 2 * g, Ordering::AcqRel, Ordering::Acquire).is_err() {
            continue;
        }
        let job = *s.job.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(job) = job {
            if catch_unwind(AssertUnwindSafe(|| job(t))).is_err() {
                s.panicked.store(true, Ordering::Relaxed);
            }
        }
        finished.store(g, Ordering::SeqCst);
        if s.caller_sleeping.load(Ordering::SeqCst) {
            if let Some(c) = &*s.caller.lock().unwrap_or_else(|e| e.into_inner()) {
                c.unpark();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicU32;

    #[test]
    fn the_caller_runs_every_job_and_a_helper_at_most_once() {
        for threads in 1..=3 {
            let team = Team::new(threads).unwrap();
            assert_eq!(team.threads(), threads);
            let hits: Vec<AtomicU32> = (0..threads).map(|_| AtomicU32::new(0)).collect();
            for round in 1..=1000 {
                team.run(&|t| {
                    hits[t].fetch_add(1, Ordering::Relaxed);
                });
                assert_eq!(hits[0].load(Ordering::Relaxed), round);
                for h in &hits[1..] {
                    assert!(h.load(Ordering::Relaxed) <= round);
                }
            }
        }
    }

    #[test]
    fn helpers_take_part_when_the_caller_waits_for_them() {
        let team = Team::new(2).unwrap();
        for _ in 0..100 {
            let helped = AtomicBool::new(false);
            team.run(&|t| {
                if t == 1 {
                    helped.store(true, Ordering::SeqCst);
                } else {
                    while !helped.load(Ordering::SeqCst) {
                        std::hint::spin_loop();
                    }
                }
            });
        }
    }

    #[test]
    fn for_each_runs_every_item_once_with_more_threads_than_cores() {
        let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
        for threads in [2, cores + 2] {
            let team = Team::new(threads).unwrap();
            let mut data = vec![0u64; 1000];
            for round in 1..=2000u64 {
                let spans: Vec<&mut [u64]> = data.chunks_mut(1000 / threads + 1).collect();
                let width = spans[0].len();
                team.for_each(spans, |i, span| {
                    for (k, x) in span.iter_mut().enumerate() {
                        *x += round * (i * width + k) as u64;
                    }
                });
            }
            let total: u64 = (1..=2000u64).sum();
            for (k, &x) in data.iter().enumerate() {
                assert_eq!(x, total * k as u64, "{threads} threads, element {k}");
            }
        }
    }

    #[test]
    fn helpers_park_after_spinning_and_wake_for_the_next_job() {
        let team = Team::new(2).unwrap();
        let n = AtomicU32::new(0);
        for _ in 0..3 {
            std::thread::sleep(SPIN * 20);
            // the caller waits for the helper, which must wake up to run
            let woke = AtomicBool::new(false);
            team.run(&|t| {
                n.fetch_add(1, Ordering::Relaxed);
                if t == 1 {
                    woke.store(true, Ordering::SeqCst);
                } else {
                    while !woke.load(Ordering::SeqCst) {
                        std::hint::spin_loop();
                    }
                }
            });
        }
        assert_eq!(n.load(Ordering::Relaxed), 6);
    }

    #[test]
    fn a_panic_on_a_helper_reaches_the_caller_after_the_job() {
        let team = Team::new(2).unwrap();
        let done = AtomicU32::new(0);
        let started = AtomicBool::new(false);
        let r = catch_unwind(AssertUnwindSafe(|| {
            team.run(&|t| {
                if t == 1 {
                    started.store(true, Ordering::SeqCst);
                    panic!("helper");
                }
                while !started.load(Ordering::SeqCst) {
                    std::hint::spin_loop();
                }
                done.fetch_add(1, Ordering::Relaxed);
            })
        }));
        assert!(r.is_err());
        assert_eq!(done.load(Ordering::Relaxed), 1);
        // the team still works
        team.for_each(vec![1u32, 2], |_, x| {
            done.fetch_add(x, Ordering::Relaxed);
        });
        assert_eq!(done.load(Ordering::Relaxed), 4);
    }
}
