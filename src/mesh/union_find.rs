//! Disjoint sets over `0..n` (union-find with path halving), for every grouping by connectivity
//! the crate does: a mesh's components, the fans of triangle corners around a vertex, the faces
//! of one cut.

/// Disjoint sets over `0..n`. The root of a set is its smallest member, so the grouping and
/// every root read from it do not depend on the order of the unions.
#[derive(Debug, Clone)]
pub struct UnionFind(Vec<u32>);

impl UnionFind {
    /// `n` singletons.
    pub fn new(n: usize) -> Self {
        Self((0..n as u32).collect())
    }

    /// The root (smallest member) of `x`'s set.
    pub fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let p = self.0[x as usize];
            self.0[x as usize] = self.0[p as usize];
            x = p;
        }
        x
    }

    /// Joins the sets of `a` and `b`.
    pub fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = (ra.min(rb), ra.max(rb));
            self.0[hi as usize] = lo;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_are_the_smallest_members_whatever_the_order() {
        let mut u = UnionFind::new(6);
        u.union(5, 3);
        u.union(3, 4);
        u.union(1, 2);
        assert_eq!([0, 1, 2, 3, 4, 5].map(|x| u.find(x)), [0, 1, 1, 3, 3, 3]);
        u.union(4, 2);
        assert_eq!([0, 1, 2, 3, 4, 5].map(|x| u.find(x)), [0, 1, 1, 1, 1, 1]);
    }
}
