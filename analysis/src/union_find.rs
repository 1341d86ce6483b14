//! Disjoint sets over the vertices 0..n, for counting connected components while the contact
//! network is built ([`crate::network::Network::build`]).
//!
//! Counting components by union–find during the build replaces two depth-first searches over
//! the finished CSR lists (one over the whole network for Euler's relation, one over the
//! grain–grain graph for ⟨k⟩): a union per edge touches two short parent chains, where a search
//! revisits every half-edge and keeps its own stack and visited marks.

/// Parent forest with path halving; a union hangs the larger root under the smaller.
#[derive(Clone, Debug, Default)]
pub struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    /// n singleton sets.
    pub fn new(n: usize) -> UnionFind {
        UnionFind { parent: (0..n as u32).collect() }
    }

    /// Representative of the set of `x`.
    #[inline]
    pub fn find(&mut self, mut x: u32) -> u32 {
        loop {
            let p = self.parent[x as usize];
            if p == x {
                return x;
            }
            let gp = self.parent[p as usize];
            self.parent[x as usize] = gp;
            x = gp;
        }
    }

    /// Join the sets of `a` and `b`; true if they were different (the set count drops by one).
    #[inline(always)] // in both copies of `Network::build` (see `crate::cpu`)
    pub fn union(&mut self, a: u32, b: u32) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        self.parent[ra.max(rb) as usize] = ra.min(rb);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unions_count_merges() {
        let mut uf = UnionFind::new(6);
        assert!(uf.union(0, 1));
        assert!(uf.union(2, 3));
        assert!(!uf.union(1, 0));
        assert!(uf.union(3, 0));
        assert!(!uf.union(2, 1));
        assert_eq!(uf.find(3), uf.find(1));
        assert_ne!(uf.find(4), uf.find(5));
        assert_ne!(uf.find(4), uf.find(0));
    }
}
