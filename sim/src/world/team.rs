//! A fixed team of step threads that stay awake between the parallel loops of a step.
//!
//! A step has two parallel loops (kick–drift, forces) of ~20–130 µs each on two
//! threads, with a few µs of serial work between them. A general pool (rayon) puts an idle
//! worker to sleep after a few rounds of looking for work, and waking it costs a system call
//! and a scheduler round trip at every loop. The team instead keeps its helper threads
//! spinning for [`SPIN`] after each loop, so that the next loop starts at once, then yielding
//! their core between checks until [`YIELD_UNTIL`], and lets them sleep (park) only after
//! that, so that a world waiting on the protocol or the recorder does not hold a core; the
//! caller waiting for the helpers to finish a loop does the same.
//!
//! [`Team::run`] hands one closure to every thread, itself included as thread 0, and returns
//! once every thread that started it has finished it; [`Team::for_each_owned`] hands out
//! items. Thread t owns a range of the items, the same from step to step, so that while all
//! threads run each keeps working on the same grains and finds them in its own cache; a thread
//! done with its own range takes the items next to it that another has not reached yet. A
//! helper that has not started a loop by the time the caller has done every item is not
//! waited for: the caller closes that loop for it. So a team of more threads than free cores
//! (several worlds on few cores, `--threads` above the core count) does not wait at every loop
//! for a thread that the scheduler has not run yet, and while it waits it yields its core.

use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::{JoinHandle, Thread};
use std::time::{Duration, Instant};

/// How long a waiting thread spins before it starts yielding its core: longer than the serial
/// work between the loops of a step (a few µs).
pub const SPIN: Duration = Duration::from_micros(30);

/// How long a waiting thread keeps waiting, spinning and yielding its core to any other thread
/// that is ready to run on it (`sched_yield`), before it parks (sleeps until woken): about
/// the time of a few steps, shorter than a time slice.
///
/// Measured (session 9, `examples/fingerprint`, N = 6 bench pile, 2 threads, 2000 steps):
/// parking after 30 µs of spinning, as before, put ~1800 context switches into the 2000 steps
/// (a thread that had to wait a little longer than 30 µs, at a rebuild of the neighbour list
/// or behind the other thread, then paid a wake-up through the kernel); with 1 ms there are ~50.
/// Medians of twelve alternating runs: 0.778 s parking after 30 µs, 0.671 s spinning 300 µs,
/// 0.629 s spinning 30 µs and yielding up to 1 ms. Yielding, unlike spinning, lets runs that
/// share cores (more step threads than cores) go on: two 2-thread runs at once on two cores
/// took 0.56–0.63 s with it, 0.59–0.65 s parking after 30 µs and 0.81–0.95 s spinning 300 µs.
pub const YIELD_UNTIL: Duration = Duration::from_millis(1);

/// Wait until `ready()` holds or [`YIELD_UNTIL`] has passed (spinning for [`SPIN`], then
/// yielding the core between checks); returns whether it holds.
#[inline]
fn spin_until(ready: impl Fn() -> bool) -> bool {
    let start = Instant::now();
    let mut round = 0u32;
    loop {
        if ready() {
            return true;
        }
        round = round.wrapping_add(1);
        if round % 64 == 0 {
            let waited = start.elapsed();
            if waited > YIELD_UNTIL {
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

    /// Run `f(items[i])` once for every item, each on one of the threads. Thread t owns the
    /// items `cuts[t]..cuts[t + 1]`: an even thread takes them front to back, an odd one back
    /// to front, so that two neighbouring threads both end at the cut between them. A thread
    /// that has run out of its own items takes the last items the other threads have left, the
    /// neighbour that ends at the same cut first. So each thread keeps its own part of the
    /// work from step to step (and finds its data in its own cache), and a thread that is
    /// slower in this loop, for whatever reason (an interrupt, a busy neighbour on its core, a
    /// cut that was a little off), hands the end of its range, next to the other thread's, to
    /// a faster one instead of making it wait.
    ///
    /// `cuts` must start at 0, end at `items.len()`, not decrease, and have one range per
    /// thread (`threads() + 1` entries); otherwise every thread takes items from the front.
    pub fn for_each_owned<T: Send>(&self, items: Vec<T>, cuts: &[usize], f: impl Fn(T) + Sync) {
        let n = items.len();
        let cells: Vec<Mutex<Option<T>>> = items.into_iter().map(|x| Mutex::new(Some(x))).collect();
        let take = |i: usize| cells[i].lock().unwrap_or_else(|e| e.into_inner()).take();
        // run items `i` in order until one is found taken: the owner of a range takes a prefix
        // of its order and the others a suffix (the first to find the last item free takes on
        // until it meets a taken one; any later one finds the last item taken and stops), so
        // when either finds a taken item, everything beyond it is taken
        let run_until_taken = |order: &mut dyn Iterator<Item = usize>| {
            for i in order {
                match take(i) {
                    Some(x) => f(x),
                    None => break,
                }
            }
        };
        let threads = self.threads();
        let valid = cuts.len() == threads + 1
            && cuts.first() == Some(&0)
            && cuts.last() == Some(&n)
            && cuts.windows(2).all(|w| w[0] <= w[1]);
        self.run(&|t| {
            if !valid {
                (0..n).filter_map(take).for_each(&f);
                return;
            }
            let range = |o: usize| cuts[o]..cuts[o + 1];
            // the owner's order: forward for even threads, backward for odd ones
            if t % 2 == 0 {
                run_until_taken(&mut range(t));
            } else {
                run_until_taken(&mut range(t).rev());
            }
            // the others' ranges, nearest first, the neighbour that shares our end first, each
            // from the end its owner reaches last
            for d in 1..threads {
                let sides = if t % 2 == 0 { [t + d, t.wrapping_sub(d)] } else { [t.wrapping_sub(d), t + d] };
                for o in sides {
                    if o >= threads {
                        continue;
                    }
                    if o % 2 == 0 {
                        run_until_taken(&mut range(o).rev());
                    } else {
                        run_until_taken(&mut range(o));
                    }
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
    fn for_each_owned_runs_every_item_once_with_more_threads_than_cores() {
        let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
        for threads in [2, 3, cores + 2] {
            let team = Team::new(threads).unwrap();
            let mut data = vec![0u64; 1000];
            for round in 1..=2000u64 {
                let items: Vec<(usize, &mut [u64])> = (0..).step_by(7).zip(data.chunks_mut(7)).collect();
                let n = items.len();
                // equal ranges, skewed ranges with empty ones, and cuts that do not fit (all
                // threads then take from the front)
                let cuts: Vec<usize> = match round % 3 {
                    0 => (0..=threads).map(|k| n * k / threads).collect(),
                    1 => (0..=threads).map(|k| if k == threads { n } else { k * k }).collect(),
                    _ => vec![0, n],
                };
                team.for_each_owned(items, &cuts, |(start, block)| {
                    for (k, x) in block.iter_mut().enumerate() {
                        *x += round * (start + k) as u64;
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
    fn a_thread_done_with_its_range_takes_what_a_slow_one_has_left() {
        let team = Team::new(2).unwrap();
        // the caller owns one quick item, the helper 99 slow ones
        let ran_by_caller = AtomicU32::new(0);
        let caller = std::thread::current().id();
        let items: Vec<usize> = (0..100).collect();
        team.for_each_owned(items, &[0, 1, 100], |i| {
            if i > 0 {
                std::thread::sleep(Duration::from_millis(1));
            }
            if std::thread::current().id() == caller {
                ran_by_caller.fetch_add(1, Ordering::Relaxed);
            }
        });
        assert!(ran_by_caller.load(Ordering::Relaxed) > 1);
    }

    #[test]
    fn helpers_park_after_spinning_and_wake_for_the_next_job() {
        let team = Team::new(2).unwrap();
        let n = AtomicU32::new(0);
        for _ in 0..3 {
            std::thread::sleep(YIELD_UNTIL * 5);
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
        team.for_each_owned(vec![1u32, 2], &[0, 1, 2], |x| {
            done.fetch_add(x, Ordering::Relaxed);
        });
        assert_eq!(done.load(Ordering::Relaxed), 4);
    }
}
