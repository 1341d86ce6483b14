//! Step 2 — rattlers: grains that carry no load.
//!
//! Algorithm (paper Section II.C, "rattlers are identified by the force-chain network"): a grain
//! with fewer than [`RattlerOptions::min_contacts`] contacts is dropped together with its contacts;
//! dropping it lowers its neighbours' contact counts, so the removal is repeated until every
//! remaining grain has at least `min_contacts` contacts. With the default `min_contacts = 2` this
//! is exactly "drop grains with no contact, then repeatedly drop grains with a single contact
//! (and that contact) until none is left".
//!
//! **Wall contacts count** towards a grain's contacts and walls are never dropped: a grain held
//! between one neighbour and a wall carries load, and dropping it would break the boundary stress
//! identity of [`crate::stress::stress_identity`].
//!
//! The peeling is a work-list, O(n + m). With `min_contacts ≤ 2` (the default) a grain is only
//! ever dropped with at most one contact left, so each grain keeps the XOR of the indices of its
//! remaining contacts: with one left, that XOR *is* the contact (as in the peeling of invertible
//! Bloom filters), and no incidence list is built. A larger threshold peels over a CSR incidence
//! list. Both give the same result: the grains and contacts left by such a peeling do not depend
//! on the order in which grains are dropped.

/// Options of the rattler removal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct RattlerOptions {
    /// A grain needs at least this many (grain or wall) contacts to stay. Default 2; 1 keeps every
    /// grain that touches anything, 0 keeps all grains.
    pub min_contacts: u32,
}

impl Default for RattlerOptions {
    fn default() -> Self {
        RattlerOptions { min_contacts: 2 }
    }
}

/// Result of the rattler removal.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rattlers {
    /// `true` for grains kept (rattler-free), per grain index.
    pub active_grain: Vec<bool>,
    /// `true` for contacts kept (both ends kept), per contact.
    pub active_contact: Vec<bool>,
    /// Contacts of each kept grain that were kept (grain and wall contacts).
    pub degree: Vec<u32>,
    /// Number of dropped grains.
    pub rattlers: usize,
}

impl Rattlers {
    /// Fraction of grains that are rattlers [-] (0 for an empty frame).
    pub fn fraction(&self) -> f64 {
        if self.active_grain.is_empty() {
            0.0
        } else {
            self.rattlers as f64 / self.active_grain.len() as f64
        }
    }
}

/// Find the rattlers of a frame with `n` grains and contacts `(ci[k], cj[k])`, where
/// `cj[k] >= n` marks a wall contact (see [`crate::load::FrameView`]).
pub fn find_rattlers(n: usize, ci: &[u32], cj: &[u32], opts: RattlerOptions) -> Rattlers {
    if opts.min_contacts <= 2 {
        peel_by_xor(n, ci, cj, opts.min_contacts)
    } else {
        peel_by_incidence(n, ci, cj, opts)
    }
}

/// The peeling for `min_contacts ≤ 2`: a grain below the threshold has no contact left, or one,
/// whose index is the XOR of its remaining contacts' indices.
#[multiversion::multiversion(targets("x86_64+avx2+bmi1+bmi2+fma+lzcnt+popcnt+movbe+f16c"))]
fn peel_by_xor(n: usize, ci: &[u32], cj: &[u32], min_contacts: u32) -> Rattlers {
    let m = ci.len();
    let mut degree = vec![0u32; n];
    let mut xor = vec![0u32; n];
    for k in 0..m {
        let (a, b) = (ci[k] as usize, cj[k] as usize);
        degree[a] += 1;
        xor[a] ^= k as u32;
        if b < n {
            degree[b] += 1;
            xor[b] ^= k as u32;
        }
    }
    let mut active_grain = vec![true; n];
    let mut active_contact = vec![true; m];
    let mut work: Vec<u32> = (0..n as u32).filter(|&g| degree[g as usize] < min_contacts).collect();
    for g in &work {
        active_grain[*g as usize] = false;
    }
    while let Some(g) = work.pop() {
        let g = g as usize;
        if degree[g] == 0 {
            continue;
        }
        // its one remaining contact
        let k = xor[g] as usize;
        active_contact[k] = false;
        degree[g] = 0;
        xor[g] = 0;
        let other = (ci[k] ^ cj[k]) as usize ^ g;
        if other < n {
            degree[other] -= 1;
            xor[other] ^= k as u32;
            if active_grain[other] && degree[other] < min_contacts {
                active_grain[other] = false;
                work.push(other as u32);
            }
        }
    }
    let rattlers = active_grain.iter().filter(|&&a| !a).count();
    Rattlers { active_grain, active_contact, degree, rattlers }
}

/// The peeling over a CSR incidence list (any threshold).
fn peel_by_incidence(n: usize, ci: &[u32], cj: &[u32], opts: RattlerOptions) -> Rattlers {
    let m = ci.len();
    let mut degree = vec![0u32; n];
    for k in 0..m {
        degree[ci[k] as usize] += 1;
        if (cj[k] as usize) < n {
            degree[cj[k] as usize] += 1;
        }
    }
    // CSR incidence: contacts of each grain.
    let mut off = vec![0u32; n + 1];
    for g in 0..n {
        off[g + 1] = off[g] + degree[g];
    }
    let mut fill = off.clone();
    let mut inc = vec![0u32; off[n] as usize];
    for k in 0..m {
        let a = ci[k] as usize;
        inc[fill[a] as usize] = k as u32;
        fill[a] += 1;
        let b = cj[k] as usize;
        if b < n {
            inc[fill[b] as usize] = k as u32;
            fill[b] += 1;
        }
    }
    let mut active_grain = vec![true; n];
    let mut active_contact = vec![true; m];
    let mut queued = vec![false; n];
    let mut work: Vec<u32> = Vec::new();
    for g in 0..n {
        if degree[g] < opts.min_contacts {
            queued[g] = true;
            work.push(g as u32);
        }
    }
    let mut rattlers = 0;
    while let Some(g) = work.pop() {
        let g = g as usize;
        active_grain[g] = false;
        rattlers += 1;
        for &k in &inc[off[g] as usize..off[g + 1] as usize] {
            let k = k as usize;
            if !active_contact[k] {
                continue;
            }
            active_contact[k] = false;
            degree[g] -= 1;
            let other = if ci[k] as usize == g { cj[k] as usize } else { ci[k] as usize };
            if other < n {
                degree[other] -= 1;
                if !queued[other] && degree[other] < opts.min_contacts {
                    queued[other] = true;
                    work.push(other as u32);
                }
            }
        }
    }
    Rattlers { active_grain, active_contact, degree, rattlers }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_is_peeled_and_wall_contacts_count() {
        // 0-1-2-3 chain: everything peels. 4 sits between grain 5 and a wall: kept;
        // 5 between 4 and the wall too. 6 has no contact.
        let n = 7;
        let w = n as u32; // wall vertex
        let ci = [0, 1, 2, 4, 4, 5];
        let cj = [1, 2, 3, 5, w, w + 1];
        let r = find_rattlers(n, &ci, &cj, RattlerOptions::default());
        assert_eq!(r.active_grain, vec![false, false, false, false, true, true, false]);
        assert_eq!(r.active_contact, vec![false, false, false, true, true, true]);
        assert_eq!(r.rattlers, 5);
        assert_eq!(r.degree[4], 2);
        assert!((r.fraction() - 5.0 / 7.0).abs() < 1e-15);
    }

    proptest::proptest! {
        /// The XOR peeling (thresholds ≤ 2) gives what the peeling over the incidence list
        /// gives, on random sparse graphs with wall contacts (walls are vertices n..n+4).
        #[test]
        fn xor_peeling_matches_the_incidence_peeling(
            n in 1usize..60,
            edges in proptest::collection::vec((0usize..1000, 0usize..1000), 0..120),
            min_contacts in 0u32..=2,
        ) {
            let (mut ci, mut cj) = (Vec::new(), Vec::new());
            for (a, b) in edges {
                let (a, b) = (a % n, b % (n + 4));
                if a != b {
                    ci.push(a as u32);
                    cj.push(b as u32);
                }
            }
            let opts = RattlerOptions { min_contacts };
            proptest::prop_assert_eq!(peel_by_xor(n, &ci, &cj, min_contacts), peel_by_incidence(n, &ci, &cj, opts));
        }
    }

    #[test]
    fn thresholds_above_two_peel_over_the_incidence_list() {
        // a 4-cycle with a chord: degrees 3, 2, 3, 2; with 3 contacts required everything goes
        let ci = [0, 1, 2, 3, 0];
        let cj = [1, 2, 3, 0, 2];
        let r = find_rattlers(4, &ci, &cj, RattlerOptions { min_contacts: 3 });
        assert_eq!(r.rattlers, 4);
        assert_eq!(r.active_contact, vec![false; 5]);
        assert_eq!(find_rattlers(4, &ci, &cj, RattlerOptions { min_contacts: 2 }).rattlers, 0);
    }

    #[test]
    fn triangle_with_tail() {
        // Triangle 0-1-2 with a tail 2-3-4: the tail goes, the triangle stays.
        let ci = [0, 1, 0, 2, 3];
        let cj = [1, 2, 2, 3, 4];
        let r = find_rattlers(5, &ci, &cj, RattlerOptions::default());
        assert_eq!(r.active_grain, vec![true, true, true, false, false]);
        assert_eq!(r.active_contact, vec![true, true, true, false, false]);
        let keep_all = find_rattlers(5, &ci, &cj, RattlerOptions { min_contacts: 1 });
        assert_eq!(keep_all.rattlers, 0);
    }
}
