//! How the work of a step is cut among the threads of the world's [`Team`](super::team::Team).
//!
//! Both parallel loops of a step run over blocks of [`GRAIN_CHUNK`](super::step::GRAIN_CHUNK)
//! grains (kick and drift; the forces: a block's pairs as i, then its grains). Each thread owns
//! one contiguous range of blocks, cut by `block_cuts` to equal time in the last step's force
//! loop and moved only for a clearly better balance (`sticky_cuts`), so that each thread keeps integrating and evaluating the same grains and pairs and
//! finds them in its own cache. In the kick–drift loop, what a thread has left of its range
//! when another is done, the other takes
//! ([`Team::for_each_owned`](super::team::Team::for_each_owned)); in the force loop a range
//! stays with its thread, since its ghosts (see [`super::step`]) are taken for it. None of this
//! changes a result: the per-grain and per-pair work does not depend on the thread, the
//! per-block partials are maxima and flags (independent of order), and the sums over grains
//! (the wall forces, [`super::walls::wall_sums`]) and over pairs (per grain, in list order) run
//! in a fixed order after the loops or inside one grain.
//!
//! History:
//! - Session 4: with blocks handed out one at a time (work stealing from one shared list),
//!   which thread gets a block changes from step to step, and a large part of the grain and
//!   pair data would move between the cores' caches at every step. Measured on an idle
//!   machine (`examples/fingerprint`, N = 6, 2000 steps, 2 threads, four interleaved runs
//!   each): 7.46–7.75e6 particle-steps/s with fixed spans against 7.43–7.78e6 with blocks
//!   handed out one at a time.
//! - Sessions 5–8: one fixed span per thread, of equal grains (kick), of equal time in the last
//!   step (pairs, gather). A thread that was slower in a loop than in the last step (timing
//!   noise, a busy neighbour on its core) left the other waiting: with 2 threads on the N = 6
//!   pile, the caller waited 13–20 µs of a ~200 µs pair loop on average (session 9), and the
//!   kick–drift loop's equal spans did not match the gather's, so grains moved between the
//!   caches at every step (the caller took 30 µs for its half of the kick, the helper 21 µs).
//! - Session 9: owned ranges that the threads take the ends of from each other; the waits
//!   fell to 2–3 µs per loop.
//! - Session 13: the pairs and the gather became one force loop over grain blocks
//!   ([`super::step`]), whose ranges cannot be handed between threads (each carries its
//!   ghosts); to keep them apart from the timing noise, a cut moves only when that balances
//!   the last step's times better by more than `STICKY` (2 %). The best cut by one step's times had
//!   flipped between two neighbouring blocks every few steps.

use super::BlockPartial;

/// Where the threads' ranges of blocks start and end in a loop: thread t owns blocks
/// `cuts[t]..cuts[t + 1]` of `parts` (see [`Team::for_each_owned`](super::team::Team::for_each_owned)),
/// ranges of about equal cost by the blocks' measured times in the last step (`cost`, of the
/// force loop), so that the threads finish the loop together and each keeps
/// the same blocks. At the first step, when no time is known, all blocks count the same.
/// The cut changes no result (every block keeps its own partials, reduced in block order), so
/// timing noise only moves work between the threads; what the cut misses, the threads even out
/// by taking the ends of each other's ranges.
///
/// Measured for the pair loop (session 5, `examples/fingerprint`, 2 threads, nine alternating
/// runs each): against spans cut by a cost model of the last step (8 per pair in contact, 1 per pair),
/// N = 6 went from median 6.66e6 and 6.72e6 to 7.31e6 and 7.47e6 particle-steps/s in two
/// rounds, and N = 64 from 6.88e6 to 7.04e6: a block's cost depends on more than its contact
/// count (how deep the overlaps are, the N, how many pairs its certificates skip).
pub(super) fn block_cuts(parts: &[BlockPartial], threads: usize) -> Vec<usize> {
    let t = threads.max(1);
    let cost = |p: &BlockPartial| p.cost.max(1) as u64;
    let total: u64 = parts.iter().map(cost).sum();
    let mut cuts = Vec::with_capacity(t + 1);
    cuts.push(0);
    let (mut done, mut n) = (0u64, 0usize);
    for k in 1..t {
        // the blocks whose middle comes before k/t of the total cost
        let goal = total * k as u64 / t as u64;
        while n < parts.len() && 2 * done + cost(&parts[n]) <= 2 * goal {
            done += cost(&parts[n]);
            n += 1;
        }
        cuts.push(n);
    }
    cuts.push(parts.len());
    cuts
}

/// How much better, as a share of the step's total cost, a new cut must balance the threads
/// than the current one before [`sticky_cuts`] moves a range's end. Moving a block from one
/// thread to the other moves its grains' and pairs' data between the cores' caches, and the
/// best cut by the last step's times flips between neighbouring blocks from step to step
/// (≈ 40 blocks of ≈ 2.5 % each on the 2500-grain bench piles; timing noise of the same size).
pub(super) const STICKY: f64 = 0.02;

/// The cuts of [`block_cuts`], except that a cut between two ranges stays where it was in
/// `old` (the last step's cuts) unless the new one balances the costs better by more than
/// [`STICKY`] of the total. `old` of another length or block count is ignored.
pub(super) fn sticky_cuts(parts: &[BlockPartial], threads: usize, old: &[usize]) -> Vec<usize> {
    let mut cuts = block_cuts(parts, threads);
    if old.len() != cuts.len() || old.last() != cuts.last() {
        return cuts;
    }
    let mut prefix = Vec::with_capacity(parts.len() + 1);
    prefix.push(0u64);
    for p in parts {
        prefix.push(prefix[prefix.len() - 1] + p.cost.max(1) as u64);
    }
    let total = prefix[parts.len()];
    let t = cuts.len() - 1;
    let margin = (STICKY * total as f64) as u64;
    for k in 1..t {
        let goal = total * k as u64 / t as u64;
        let miss = |c: usize| prefix[c].abs_diff(goal);
        if miss(old[k]) <= miss(cuts[k]) + margin {
            cuts[k] = old[k];
        }
    }
    // (a kept cut and a moved neighbour must not cross)
    for k in 1..=t {
        cuts[k] = cuts[k].max(cuts[k - 1]);
    }
    cuts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_cuts_cut_the_blocks_in_order_by_cost() {
        let n_blocks = 10;
        let mut parts = vec![BlockPartial::default(); n_blocks];
        // the first three blocks are expensive: 60 of 67 cost units
        for (k, p) in parts.iter_mut().enumerate() {
            p.cost = if k < 3 { 20 } else { 1 };
        }
        assert_eq!(block_cuts(&parts, 1), vec![0, n_blocks]);
        assert_eq!(block_cuts(&parts, 2), vec![0, 2, n_blocks]);
        assert_eq!(block_cuts(&parts, 3), vec![0, 1, 2, n_blocks]);
        // no blocks: empty ranges
        assert_eq!(block_cuts(&[], 2), vec![0, 0, 0]);
        // unknown costs (0) count the same
        assert_eq!(block_cuts(&vec![BlockPartial::default(); 10], 2), vec![0, 5, 10]);
    }

    #[test]
    fn sticky_cuts_move_only_for_a_clearly_better_balance() {
        // 40 blocks of cost 100 (total 4000, margin 80): the balanced cut is 20
        let mut parts = vec![BlockPartial { cost: 100, ..Default::default() }; 40];
        assert_eq!(sticky_cuts(&parts, 2, &[0, 20, 40]), vec![0, 20, 40]);
        // a cut one block off misses by 100 > 0 + 80: it moves
        assert_eq!(sticky_cuts(&parts, 2, &[0, 21, 40]), vec![0, 20, 40]);
        // one block 30 % dearer (total 4030, goal 2015, margin 80): the best cut is still 20
        // (miss 15); a cut kept at 19 misses by 85, not more than 80 worse: it stays
        parts[5].cost = 130;
        assert_eq!(block_cuts(&parts, 2), vec![0, 20, 40]);
        assert_eq!(sticky_cuts(&parts, 2, &[0, 19, 40]), vec![0, 19, 40]);
        // the cut of another world (other block count or threads) is not kept
        assert_eq!(sticky_cuts(&parts, 2, &[0, 19, 39]), vec![0, 20, 40]);
        assert_eq!(sticky_cuts(&parts, 3, &[0, 19, 40]), block_cuts(&parts, 3));
        // three threads: cuts stay in order
        let c = sticky_cuts(&parts, 3, &[0, 13, 27, 40]);
        assert!(c.windows(2).all(|w| w[0] <= w[1]), "{c:?}");
    }
}
