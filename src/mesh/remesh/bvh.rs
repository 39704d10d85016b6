//! A bounding-volume hierarchy for closest-point queries: every remeshed vertex is projected
//! back onto the input surface (a patch of input triangles, or a feature line of input segments)
//! after each move, so the query must cost O(log n), not O(n).

use crate::geom::{dot, sub};

/// Items per leaf: small leaves keep the exact tests few; deeper trees cost more box tests.
const LEAF: usize = 4;

#[derive(Debug, Clone)]
struct Node {
    min: [f64; 3],
    max: [f64; 3],
    /// Leaf: first item in `items`. Inner node: index of the left child (right is `+ 1`).
    first: u32,
    /// Number of items for a leaf, 0 for an inner node.
    count: u32,
}

/// Hierarchy of axis-aligned boxes over caller-numbered items (triangles, segments, points).
#[derive(Debug, Clone, Default)]
pub(crate) struct Bvh {
    nodes: Vec<Node>,
    items: Vec<u32>,
}

impl Bvh {
    /// Builds the hierarchy over `items`, each with its box `(min, max)` from `bounds`.
    pub(crate) fn new(items: Vec<u32>, bounds: impl Fn(u32) -> ([f64; 3], [f64; 3])) -> Self {
        let mut entries: Vec<(u32, [f64; 3], [f64; 3])> = items
            .iter()
            .map(|&i| {
                let (lo, hi) = bounds(i);
                (i, lo, hi)
            })
            .collect();
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(2 * entries.len() / LEAF + 1),
            items: Vec::with_capacity(entries.len()),
        };
        if !entries.is_empty() {
            bvh.nodes.push(Node {
                min: [0.0; 3],
                max: [0.0; 3],
                first: 0,
                count: 0,
            });
            bvh.build(0, &mut entries);
        }
        bvh
    }

    fn build(&mut self, node: usize, entries: &mut [(u32, [f64; 3], [f64; 3])]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for e in entries.iter() {
            for k in 0..3 {
                lo[k] = lo[k].min(e.1[k]);
                hi[k] = hi[k].max(e.2[k]);
            }
        }
        self.nodes[node].min = lo;
        self.nodes[node].max = hi;
        if entries.len() <= LEAF {
            self.nodes[node].first = self.items.len() as u32;
            self.nodes[node].count = entries.len() as u32;
            self.items.extend(entries.iter().map(|e| e.0));
            return;
        }
        let ext = sub(hi, lo);
        let axis = if ext[0] >= ext[1] && ext[0] >= ext[2] {
            0
        } else if ext[1] >= ext[2] {
            1
        } else {
            2
        };
        let mid = entries.len() / 2;
        entries.select_nth_unstable_by(mid, |x, y| {
            (x.1[axis] + x.2[axis]).total_cmp(&(y.1[axis] + y.2[axis]))
        });
        let left = self.nodes.len();
        let blank = Node {
            min: [0.0; 3],
            max: [0.0; 3],
            first: 0,
            count: 0,
        };
        self.nodes.push(blank.clone());
        self.nodes.push(blank);
        self.nodes[node].first = left as u32;
        let (a, b) = entries.split_at_mut(mid);
        self.build(left, a);
        self.build(left + 1, b);
    }

    /// The item nearest to `p` and the nearest point on it, given `closest(item, p)`, the
    /// nearest point of one item. `None` when the hierarchy is empty.
    pub(crate) fn nearest(
        &self,
        p: [f64; 3],
        closest: impl Fn(u32, [f64; 3]) -> [f64; 3],
    ) -> Option<(u32, [f64; 3])> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut best: Option<(u32, [f64; 3])> = None;
        let mut best_d2 = f64::INFINITY;
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        stack.push(0);
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if box_d2(node, p) >= best_d2 {
                continue;
            }
            if node.count > 0 {
                let s = node.first as usize;
                for &item in &self.items[s..s + node.count as usize] {
                    let q = closest(item, p);
                    let d = sub(q, p);
                    let d2 = dot(d, d);
                    if d2 < best_d2 {
                        best_d2 = d2;
                        best = Some((item, q));
                    }
                }
            } else {
                let l = node.first;
                let (dl, dr) = (
                    box_d2(&self.nodes[l as usize], p),
                    box_d2(&self.nodes[l as usize + 1], p),
                );
                // Nearer child last, so it is popped first and tightens the bound early.
                if dl < dr {
                    stack.push(l + 1);
                    stack.push(l);
                } else {
                    stack.push(l);
                    stack.push(l + 1);
                }
            }
        }
        best
    }
}

fn box_d2(n: &Node, p: [f64; 3]) -> f64 {
    let mut d2 = 0.0;
    for k in 0..3 {
        let d = if p[k] < n.min[k] {
            n.min[k] - p[k]
        } else if p[k] > n.max[k] {
            p[k] - n.max[k]
        } else {
            0.0
        };
        d2 += d * d;
    }
    d2
}

/// Box of a few points.
pub(crate) fn bounds_of(points: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::closest_on_triangle;

    #[test]
    fn nearest_triangle_matches_brute_force() {
        // A strip of 200 triangles along x, queried at scattered points.
        let mut pts = Vec::new();
        for i in 0..=100 {
            let x = i as f64 * 0.1;
            pts.push([x, 0.0, (x * 0.7).sin()]);
            pts.push([x, 1.0, (x * 0.7).cos()]);
        }
        let tris: Vec<[usize; 3]> = (0..100)
            .flat_map(|i| {
                [
                    [2 * i, 2 * i + 2, 2 * i + 1],
                    [2 * i + 1, 2 * i + 2, 2 * i + 3],
                ]
            })
            .collect();
        let bvh = Bvh::new((0..tris.len() as u32).collect(), |t| {
            let t = tris[t as usize];
            bounds_of(&[pts[t[0]], pts[t[1]], pts[t[2]]])
        });
        let close = |t: u32, p| {
            let t = tris[t as usize];
            closest_on_triangle(p, pts[t[0]], pts[t[1]], pts[t[2]])
        };
        for k in 0..300 {
            let f = k as f64;
            let p = [
                (f * 0.37) % 11.0 - 0.5,
                (f * 0.61) % 1.6 - 0.3,
                (f * 0.23) % 2.4 - 1.2,
            ];
            let (_, q) = bvh.nearest(p, close).unwrap();
            let brute = (0..tris.len() as u32)
                .map(|t| {
                    let d = sub(close(t, p), p);
                    dot(d, d)
                })
                .fold(f64::INFINITY, f64::min);
            let d = sub(q, p);
            assert!((dot(d, d) - brute).abs() <= 1e-12 * (1.0 + brute));
        }
    }

    #[test]
    fn triangle_regions() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]);
        assert_eq!(
            closest_on_triangle([0.5, 0.5, 3.0], a, b, c),
            [0.5, 0.5, 0.0]
        );
        assert_eq!(closest_on_triangle([-1.0, -1.0, 0.0], a, b, c), a);
        assert_eq!(
            closest_on_triangle([1.0, -1.0, 1.0], a, b, c),
            [1.0, 0.0, 0.0]
        );
        let q = closest_on_triangle([2.0, 2.0, 0.0], a, b, c);
        assert!((q[0] - 1.0).abs() < 1e-15 && (q[1] - 1.0).abs() < 1e-15);
    }
}
