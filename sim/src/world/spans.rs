//! How the work of a step is cut among the threads of the world's [`Team`](super::team::Team).
//!
//! Every parallel loop of a step gives each thread one contiguous span: of the grains (kick and
//! drift, gather) or of the pair list (pair forces). The team hands span t to thread t, the same
//! one at every step, so that each thread keeps integrating, evaluating and gathering the same
//! grains and pairs and finds them in its own cache. None of the cuts changes a result: the
//! per-grain and per-pair work does not depend on the thread, the per-span partials are maxima
//! and flags (independent of order), and the sums over grains (the wall forces,
//! [`super::walls::wall_sums`]) and over pairs (per grain, in list order) run in a fixed order
//! after the loops or inside one grain.
//!
//! History: with blocks handed out one at a time (work stealing), which thread gets a block
//! changes from step to step, and a large part of the grain and pair data would move between
//! the cores' caches at every step. Measured on an idle machine (session 4, `examples/
//! fingerprint`, N = 6, 2000 steps, 2 threads, four interleaved runs each): 7.46–7.75e6
//! particle-steps/s with spans against 7.43–7.78e6 with blocks handed out one at a time: no
//! difference then (the two cores share the L3 cache), but the spans cost nothing.

use super::neighbors::PairSlot;
use super::step::PAIR_BLOCK;
use super::BlockPartial;

/// Where the grain spans of `threads` threads start and end: thread t takes grains
/// `cuts[t]..cuts[t + 1]` of `n`, spans of equal length to one grain.
///
/// Until session 8 the grain loops were cut into whole blocks of 256 grains, which gave the
/// first of two threads 1280 of the 2500 bench grains and the second 1220, and left the second
/// waiting for the first at every loop (perf, session 8: the helper thread spent 4 % more of
/// the samples waiting than the main thread).
pub fn grain_cuts(n: usize, threads: usize) -> Vec<usize> {
    let t = threads.max(1);
    (0..=t).map(|k| n * k / t).collect()
}

/// Move the grain cuts of the gather (`cuts`, as [`grain_cuts`] gives them, for `n` grains) so
/// that the spans take equal time, from the time `times[t]` [ns] span t took in the last step.
/// The cost is taken as uniform within each span, which brings a cut close to balance in one
/// step however the cost is spread (grains touching a wall cost several times as much in the
/// gather, and in a pile deposited under gravity they fill the first span: the floor layer).
/// Cuts of another grain count or thread count are reset to equal spans. Like every cut, it
/// changes no result, so timing noise only moves work between the threads.
pub fn balance_cuts(cuts: &mut Vec<usize>, times: &[u64], n: usize) {
    let t = times.len().max(1);
    if cuts.len() != t + 1 || cuts[t] != n {
        *cuts = grain_cuts(n, t);
        return;
    }
    let total: u64 = times.iter().sum();
    if total == 0 {
        return;
    }
    let old = cuts.clone();
    let mut done = 0u64; // time of spans before `s`
    let mut s = 0;
    for k in 1..t {
        let goal = total as f64 * k as f64 / t as f64;
        while s + 1 < t && (done + times[s]) as f64 <= goal {
            done += times[s];
            s += 1;
        }
        let len = (old[s + 1] - old[s]) as f64;
        let frac = if times[s] > 0 { ((goal - done as f64) / times[s] as f64).clamp(0.0, 1.0) } else { 0.5 };
        cuts[k] = (old[s] + (frac * len).round() as usize).clamp(cuts[k - 1], n);
    }
}

/// `s` cut at `cuts` (as [`grain_cuts`] gives them), one slice per span.
pub fn split_mut<'a, T>(mut s: &'a mut [T], cuts: &[usize]) -> Vec<&'a mut [T]> {
    let mut out = Vec::with_capacity(cuts.len().saturating_sub(1));
    for w in cuts.windows(2) {
        let (a, b) = std::mem::take(&mut s).split_at_mut(w[1] - w[0]);
        out.push(a);
        s = b;
    }
    out
}

/// `s` cut at `cuts`, one slice per span.
pub fn split<'a, T>(s: &'a [T], cuts: &[usize]) -> Vec<&'a [T]> {
    cuts.windows(2).map(|w| &s[w[0]..w[1]]).collect()
}

/// The pair list, its results and its block partials cut into one span of whole blocks per
/// thread, of about equal cost by the blocks' measured times in the last step, so that the
/// threads finish the pair loop together and each keeps the pairs of its part of the grains
/// (see [`grain_cuts`]). At the first step, when no time is known, all blocks count the same.
/// The cut changes no result (every block keeps its own partials, reduced in block order), so
/// timing noise only moves work between the threads.
///
/// Measured (session 5, `examples/fingerprint`, 2 threads, nine alternating runs each):
/// against spans cut by a cost model of the last step (8 per pair in contact, 1 per pair),
/// N = 6 went from median 6.66e6 and 6.72e6 to 7.31e6 and 7.47e6 particle-steps/s in two
/// rounds, and N = 64 from 6.88e6 to 7.04e6: a block's cost depends on more than its contact
/// count (how deep the overlaps are, the N, how many pairs its certificates skip).
pub(super) fn pair_spans<'a>(
    pairs: &'a mut [PairSlot],
    results: &'a mut [[f64; 4]],
    parts: &'a mut [BlockPartial],
    threads: usize,
) -> Vec<(&'a mut [PairSlot], &'a mut [[f64; 4]], &'a mut [BlockPartial])> {
    let t = threads.max(1);
    let cost = |p: &BlockPartial| p.cost.max(1) as u64;
    let total: u64 = parts.iter().map(cost).sum();
    let mut out = Vec::with_capacity(t);
    let (mut pairs, mut results, mut parts) = (pairs, results, parts);
    let mut done: u64 = 0;
    for k in 1..t {
        // the blocks whose middle comes before k/t of the total cost
        let goal = total * k as u64 / t as u64;
        let mut n = 0;
        while n < parts.len() && 2 * done + cost(&parts[n]) <= 2 * goal {
            done += cost(&parts[n]);
            n += 1;
        }
        let cut = (n * PAIR_BLOCK).min(pairs.len());
        let (p0, p1) = std::mem::take(&mut pairs).split_at_mut(cut);
        let (r0, r1) = std::mem::take(&mut results).split_at_mut(cut);
        let (b0, b1) = std::mem::take(&mut parts).split_at_mut(n);
        out.push((p0, r0, b0));
        (pairs, results, parts) = (p1, r1, b1);
    }
    out.push((pairs, results, parts));
    out
}


#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn balance_cuts_moves_the_cut_to_equal_time() {
        // 2500 grains of cost 1, and the first 60 (the floor layer) 125 more each
        let cost = |a: usize, b: usize| (b - a) as f64 + 125.0 * (a.min(60)..b.min(60)).len() as f64;
        let mut cuts = grain_cuts(2500, 2);
        for _ in 0..30 {
            let times: Vec<u64> = cuts.windows(2).map(|w| cost(w[0], w[1]) as u64).collect();
            balance_cuts(&mut cuts, &times, 2500);
        }
        let (t0, t1) = (cost(cuts[0], cuts[1]), cost(cuts[1], cuts[2]));
        // balanced to the cost of one grain
        assert!((t0 - t1).abs() <= 2.0 * 126.0, "cuts {cuts:?}: {t0} against {t1}");
        assert_eq!((cuts[0], cuts[2]), (0, 2500));
        // a new grain or thread count starts from equal spans
        balance_cuts(&mut cuts, &[1, 1, 1], 2500);
        assert_eq!(cuts, grain_cuts(2500, 3));
        // three threads, one slow middle span: the outer spans grow
        let mut cuts = grain_cuts(300, 3);
        balance_cuts(&mut cuts, &[100, 400, 100], 300);
        assert!(cuts[1] > 100 && cuts[2] < 200, "{cuts:?}");
        assert!(cuts.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn grain_cuts_cover_the_grains_in_equal_spans() {
        assert_eq!(grain_cuts(2500, 2), vec![0, 1250, 2500]);
        assert_eq!(grain_cuts(10, 3), vec![0, 3, 6, 10]);
        assert_eq!(grain_cuts(7, 1), vec![0, 7]);
        // more threads than grains: empty spans
        assert_eq!(grain_cuts(1, 3), vec![0, 0, 0, 1]);
        let mut v: Vec<u32> = (0..10).collect();
        let cuts = grain_cuts(10, 3);
        let lens: Vec<usize> = split_mut(&mut v, &cuts).iter().map(|s| s.len()).collect();
        assert_eq!(lens, vec![3, 3, 4]);
        let parts = split(&v, &cuts);
        assert_eq!(parts.concat(), v);
    }

    #[test]
    fn pair_spans_cut_the_list_in_order_by_cost() {
        let n_blocks = 10;
        let mut pairs = vec![PairSlot::default(); n_blocks * PAIR_BLOCK - 17];
        let mut results = vec![[0.0; 4]; pairs.len()];
        let mut parts = vec![BlockPartial::default(); n_blocks];
        // the first three blocks are expensive: 60 of 67 cost units
        for (k, p) in parts.iter_mut().enumerate() {
            p.cost = if k < 3 { 20 } else { 1 };
        }
        let len = pairs.len();
        for (threads, cuts) in [(1, vec![n_blocks]), (2, vec![2, n_blocks - 2]), (3, vec![1, 1, n_blocks - 2])] {
            let spans = pair_spans(&mut pairs, &mut results, &mut parts, threads);
            assert_eq!(spans.iter().map(|s| s.2.len()).collect::<Vec<_>>(), cuts, "{threads} threads");
            assert_eq!(spans.iter().map(|s| s.0.len()).sum::<usize>(), len);
            for (p, r, b) in &spans {
                assert_eq!(p.len(), r.len());
                // whole blocks, but for the list's last, short one
                assert_eq!(p.len().div_ceil(PAIR_BLOCK), b.len());
            }
        }
    }

}
