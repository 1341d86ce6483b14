//! A persistent team of worker threads for the parallel loops of a step.
//!
//! A step has three short parallel loops (drift, pair forces, gather) of ~50–200 µs each on
//! the bench pile, separated by serial reductions of a microsecond or two. A work-stealing
//! pool that puts its idle threads to sleep between them pays a futex wake-up (tens of µs in
//! a VM) per loop; this team instead keeps its helpers spinning for a short while
//! ([`SPIN`], then yielding the core until [`YIELD`]) after each loop, so the next loop, which
//! almost always comes within microseconds, starts without a wake-up. A helper that found no
//! work for longer parks (no core is burnt while the world is not stepped, e.g. while the
//! protocol writes a frame), and is unparked by the next loop.
//!
//! Work division: [`Team::for_each`] hands out block indices from an atomic counter, to the
//! calling thread and to every helper that joins, each index exactly once. Blocks that write
//! only their own slots give the same results whoever runs them, so the step stays
//! bit-identical for any thread count. The caller closes the loop once the counter is spent
//! and waits only for the helpers that joined: a helper that is descheduled (machine
//! oversubscribed) or still parked when the loop starts costs nothing, the caller simply runs
//! its blocks.

use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicU64, AtomicUsize, Ordering::*};
use std::sync::{Arc, Mutex};
use std::thread::{JoinHandle, Thread};
use std::time::{Duration, Instant};

/// How long an idle thread spins on the shared state before it starts yielding its core.
const SPIN: Duration = Duration::from_micros(20);
/// How long an idle thread keeps polling (yielding between polls) before it parks.
const YIELD: Duration = Duration::from_micros(300);

/// `entry` layout: loop number << 16 | closed bit | number of helpers that joined.
const EPOCH_SHIFT: u32 = 16;
const CLOSED: u64 = 1 << 15;
const JOINED: u64 = CLOSED - 1;

/// One parallel loop, on the calling thread's stack while [`Team::for_each`] runs.
struct Job<'a> {
    work: &'a (dyn Fn(usize) + Sync),
    next: AtomicUsize,
    blocks: usize,
}

impl Job<'_> {
    fn run(&self) {
        loop {
            let b = self.next.fetch_add(1, Relaxed);
            if b >= self.blocks {
                return;
            }
            (self.work)(b);
        }
    }
}

/// State shared by the caller and the helpers.
struct Shared {
    /// The current loop (see `EPOCH_SHIFT`); helpers join by incrementing the count.
    entry: AtomicU64,
    /// The current loop's [`Job`] (lifetime erased; valid while its loop is open or joined
    /// helpers are still running it).
    job: AtomicPtr<Job<'static>>,
    /// Joined helpers that have finished the current loop.
    finished: AtomicUsize,
    /// A helper's job panicked (re-raised on the calling thread).
    panicked: AtomicBool,
    shutdown: AtomicBool,
    /// Per helper: parked or about to park (the caller then unparks it).
    asleep: Vec<AtomicBool>,
    /// The caller, while it waits parked for the helpers.
    caller_asleep: AtomicBool,
    caller: Mutex<Option<Thread>>,
}

/// `threads − 1` helper threads; the thread calling [`Team::for_each`] is the last member.
pub struct Team {
    shared: Arc<Shared>,
    helpers: Vec<JoinHandle<()>>,
    epoch: Cell<u64>,
}

impl std::fmt::Debug for Team {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Team").field("threads", &(self.helpers.len() + 1)).finish()
    }
}

/// Poll `ready` (spin, then yield); `false` if it did not become true within [`YIELD`].
fn poll(ready: impl Fn() -> bool) -> bool {
    let t0 = Instant::now();
    let mut k = 0u32;
    loop {
        if ready() {
            return true;
        }
        k = k.wrapping_add(1);
        if k % 64 == 0 {
            let waited = t0.elapsed();
            if waited > YIELD {
                return false;
            }
            if waited > SPIN {
                std::thread::yield_now();
                continue;
            }
        }
        std::hint::spin_loop();
    }
}

impl Team {
    /// A team of `threads` threads (the caller and `threads − 1` helpers).
    pub fn new(threads: usize) -> std::io::Result<Team> {
        let helpers = threads.saturating_sub(1);
        let shared = Arc::new(Shared {
            entry: AtomicU64::new(CLOSED),
            job: AtomicPtr::new(std::ptr::null_mut()),
            finished: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
            shutdown: AtomicBool::new(false),
            asleep: (0..helpers).map(|_| AtomicBool::new(false)).collect(),
            caller_asleep: AtomicBool::new(false),
            caller: Mutex::new(None),
        });
        let mut team = Team {
            shared,
            helpers: Vec::with_capacity(helpers),
            epoch: Cell::new(0),
        };
        for id in 0..helpers {
            let s = team.shared.clone();
            let h = std::thread::Builder::new()
                .name(format!("sim-worker-{}", id + 1))
                .spawn(move || helper(&s, id))?;
            team.helpers.push(h);
        }
        Ok(team)
    }

    /// Threads in the team, the caller included.
    pub fn threads(&self) -> usize {
        self.helpers.len() + 1
    }

    /// Run `work(b)` once for every block b in `0..blocks`, spread over the team (module
    /// docs), and return when all have run. A panic in a block is re-raised here.
    pub fn for_each(&self, blocks: usize, work: &(dyn Fn(usize) + Sync)) {
        if self.helpers.is_empty() || blocks <= 1 {
            (0..blocks).for_each(work);
            return;
        }
        let s = &*self.shared;
        let job = Job {
            work,
            next: AtomicUsize::new(0),
            blocks,
        };
        let epoch = self.epoch.get() + 1;
        self.epoch.set(epoch);
        // SAFETY of the lifetime erasure: helpers dereference `job` only after joining this
        // loop (a successful increment of `entry` while it is open), and this function
        // returns only after closing the loop and seeing every joined helper finish.
        let ptr = &job as *const Job<'_> as *mut Job<'static>;
        s.job.store(ptr, Relaxed);
        s.finished.store(0, Relaxed);
        s.entry.store(epoch << EPOCH_SHIFT, SeqCst);
        for (k, asleep) in s.asleep.iter().enumerate() {
            if asleep.load(SeqCst) {
                self.helpers[k].thread().unpark();
            }
        }
        let mine = catch_unwind(AssertUnwindSafe(|| job.run()));
        if mine.is_err() {
            // stop handing out blocks; the joined helpers finish the ones they hold
            job.next.store(blocks, Relaxed);
        }
        let joined = (s.entry.fetch_or(CLOSED, AcqRel) & JOINED) as usize;
        let done = || s.finished.load(SeqCst) == joined;
        if !poll(done) {
            *s.caller.lock().unwrap() = Some(std::thread::current());
            s.caller_asleep.store(true, SeqCst);
            while !done() {
                std::thread::park();
            }
            s.caller_asleep.store(false, SeqCst);
        }
        if let Err(p) = mine {
            std::panic::resume_unwind(p);
        }
        if s.panicked.swap(false, Relaxed) {
            panic!("a worker thread of the simulation panicked");
        }
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        self.shared.shutdown.store(true, SeqCst);
        for h in &self.helpers {
            h.thread().unpark();
        }
        for h in self.helpers.drain(..) {
            let _ = h.join();
        }
    }
}

/// A helper's loop: wait for an open loop it has not run yet, join it, run blocks, report.
fn helper(s: &Shared, id: usize) {
    let mut seen = 0u64;
    loop {
        let fresh = || {
            let e = s.entry.load(SeqCst);
            (e >> EPOCH_SHIFT != seen && e & CLOSED == 0) || s.shutdown.load(Relaxed)
        };
        if !poll(fresh) {
            s.asleep[id].store(true, SeqCst);
            while !fresh() {
                std::thread::park();
            }
            s.asleep[id].store(false, SeqCst);
        }
        if s.shutdown.load(Relaxed) {
            return;
        }
        let mut e = s.entry.load(Acquire);
        let joined = loop {
            if e >> EPOCH_SHIFT == seen || e & CLOSED != 0 {
                break false;
            }
            match s.entry.compare_exchange_weak(e, e + 1, AcqRel, Acquire) {
                Ok(_) => break true,
                Err(now) => e = now,
            }
        };
        seen = e >> EPOCH_SHIFT;
        if !joined {
            continue;
        }
        // SAFETY: joined while open, so the caller keeps the job alive until `finished` counts
        // this helper (see `Team::for_each`).
        let job = unsafe { &*s.job.load(Relaxed) };
        if catch_unwind(AssertUnwindSafe(|| job.run())).is_err() {
            s.panicked.store(true, Relaxed);
            job.next.store(job.blocks, Relaxed);
        }
        s.finished.fetch_add(1, SeqCst);
        if s.caller_asleep.load(SeqCst) {
            if let Some(t) = s.caller.lock().unwrap().as_ref() {
                t.unpark();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicU32;

    #[test]
    fn every_block_runs_exactly_once() {
        for threads in [1, 2, 3, 5] {
            let team = Team::new(threads).unwrap();
            for blocks in [0, 1, 2, 7, 100, 1000] {
                let hits: Vec<AtomicU32> = (0..blocks).map(|_| AtomicU32::new(0)).collect();
                team.for_each(blocks, &|b| {
                    hits[b].fetch_add(1, Relaxed);
                });
                assert!(hits.iter().all(|h| h.load(Relaxed) == 1), "{threads} threads, {blocks} blocks");
            }
        }
    }

    /// Loops after the helpers have parked, and many loops back to back, all complete.
    #[test]
    fn loops_complete_after_parking_and_in_a_row() {
        let team = Team::new(2).unwrap();
        let sum = AtomicU64::new(0);
        for round in 0..3 {
            std::thread::sleep(YIELD * 3);
            for _ in 0..2000 {
                team.for_each(8, &|b| {
                    sum.fetch_add(b as u64, Relaxed);
                });
            }
            assert_eq!(sum.load(Relaxed), (round + 1) * 2000 * 28);
        }
    }

    #[test]
    fn a_panicking_block_panics_the_caller_and_the_team_survives() {
        let team = Team::new(2).unwrap();
        let r = catch_unwind(AssertUnwindSafe(|| {
            team.for_each(64, &|b| {
                if b == 40 {
                    panic!("block {b}");
                }
            })
        }));
        assert!(r.is_err());
        let n = AtomicUsize::new(0);
        team.for_each(64, &|_| {
            n.fetch_add(1, Relaxed);
        });
        assert_eq!(n.load(Relaxed), 64);
    }
}
