//! What every level shares (the vertex areas and the mesh's pieces) and the cluster graph of
//! one level: its links, its connected groups and its coldest weighted body.

use crate::mesh::Adjacency;

/// What every level shares: the graph, the vertex areas and the mesh's pieces.
pub(super) struct MeshData<'a> {
    pub(super) adj: &'a Adjacency,
    pub(super) positions: &'a [[f64; 3]],
    /// Estimated area per vertex, squared mesh units.
    pub(super) area: Vec<f64>,
    /// Piece (connected component) of each vertex.
    pub(super) piece: Vec<u32>,
    /// Area of each piece.
    pub(super) piece_area: Vec<f64>,
}

impl<'a> MeshData<'a> {
    pub(super) fn new(adj: &'a Adjacency, positions: &'a [[f64; 3]]) -> Self {
        let n = positions.len();
        let area = vertex_areas(adj, positions);
        let mut piece = vec![u32::MAX; n];
        let mut piece_area = Vec::new();
        let mut stack = Vec::new();
        for s in 0..n {
            if piece[s] != u32::MAX {
                continue;
            }
            let id = piece_area.len() as u32;
            let mut a = 0.0;
            piece[s] = id;
            stack.push(s as u32);
            while let Some(u) = stack.pop() {
                a += area[u as usize];
                for &v in adj.of(u as usize) {
                    if piece[v as usize] == u32::MAX {
                        piece[v as usize] = id;
                        stack.push(v);
                    }
                }
            }
            piece_area.push(a);
        }
        Self {
            adj,
            positions,
            area,
            piece,
            piece_area,
        }
    }
}

/// A third of the area of the triangles around each vertex, the triangles being the 3-cycles
/// of the adjacency. Vertices on no triangle get the mean area (or 1 when there is none), so
/// that every vertex weighs something.
fn vertex_areas(adj: &Adjacency, positions: &[[f64; 3]]) -> Vec<f64> {
    use crate::geom::{cross, norm, sub};
    let n = positions.len();
    let mut area = vec![0.0; n];
    for &[a, b] in &adj.edges {
        // Common neighbours c > b: each triangle a < b < c is found once, from its edge (a, b).
        let (na, nb) = (adj.of(a as usize), adj.of(b as usize));
        let (mut i, mut j) = (0, 0);
        while i < na.len() && j < nb.len() {
            match na[i].cmp(&nb[j]) {
                std::cmp::Ordering::Less => i += 1,
                std::cmp::Ordering::Greater => j += 1,
                std::cmp::Ordering::Equal => {
                    let c = na[i];
                    if c > b {
                        let (pa, pb, pc) = (
                            positions[a as usize],
                            positions[b as usize],
                            positions[c as usize],
                        );
                        let t = 0.5 * norm(cross(sub(pb, pa), sub(pc, pa))) / 3.0;
                        area[a as usize] += t;
                        area[b as usize] += t;
                        area[c as usize] += t;
                    }
                    i += 1;
                    j += 1;
                }
            }
        }
    }
    let positive: Vec<f64> = area.iter().copied().filter(|&a| a > 0.0).collect();
    let fill = if positive.is_empty() {
        1.0
    } else {
        positive.iter().sum::<f64>() / positive.len() as f64
    };
    for a in &mut area {
        if !(*a > 0.0 && a.is_finite()) {
            *a = fill;
        }
    }
    area
}

/// Links of each cluster: `(neighbour, shared mesh edges)`, by neighbour.
pub(super) fn cluster_graph(
    adj: &Adjacency,
    label: &[u32],
    n_clusters: usize,
) -> Vec<Vec<(u32, u32)>> {
    let mut pairs: Vec<(u32, u32)> = adj
        .edges
        .iter()
        .filter_map(|&[a, b]| {
            let (la, lb) = (label[a as usize], label[b as usize]);
            (la != lb).then(|| (la.min(lb), la.max(lb)))
        })
        .collect();
    pairs.sort_unstable();
    let mut graph = vec![Vec::new(); n_clusters];
    let mut i = 0;
    while i < pairs.len() {
        let mut j = i;
        while j < pairs.len() && pairs[j] == pairs[i] {
            j += 1;
        }
        let (a, b) = pairs[i];
        let w = (j - i) as u32;
        graph[a as usize].push((b, w));
        graph[b as usize].push((a, w));
        i = j;
    }
    for g in &mut graph {
        g.sort_unstable();
    }
    graph
}

/// Connected groups of the clusters in `set` (all marked `mark[c] == stamp`) over `graph`.
pub(super) fn groups(
    graph: &[Vec<(u32, u32)>],
    set: &[u32],
    mark: &mut [u32],
    stamp: u32,
) -> Vec<Vec<u32>> {
    // Visiting unmarks: a cluster is visited once.
    let mut out = Vec::new();
    let mut stack = Vec::new();
    for &s in set {
        if mark[s as usize] != stamp {
            continue;
        }
        mark[s as usize] = 0;
        let mut g = vec![s];
        stack.push(s);
        while let Some(u) = stack.pop() {
            for &(v, _) in &graph[u as usize] {
                if mark[v as usize] == stamp {
                    mark[v as usize] = 0;
                    g.push(v);
                    stack.push(v);
                }
            }
        }
        g.sort_unstable();
        out.push(g);
    }
    out
}

/// The cluster of `set` maximising `area * coldness` (module docs); among `only` when given.
pub(super) fn coldest_weighted(
    set: &[u32],
    mean: &[f64],
    area: &[f64],
    only: impl Fn(u32) -> bool,
) -> Option<u32> {
    let (lo, hi) = set
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &c| {
            (l.min(mean[c as usize]), h.max(mean[c as usize]))
        });
    let span = hi - lo;
    let score = |c: u32| {
        let coldness = if span > 0.0 && span.is_finite() {
            (hi - mean[c as usize]) / span
        } else {
            1.0
        };
        area[c as usize] * coldness
    };
    set.iter()
        .copied()
        .filter(|&c| only(c))
        .map(|c| (c, score(c)))
        .fold(None, |best: Option<(u32, f64)>, (c, s)| match best {
            Some((_, bs)) if s > bs => Some((c, s)),
            Some(_) => best,
            None => Some((c, s)),
        })
        .map(|b| b.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    #[test]
    fn vertex_areas_sum_to_the_mesh_area() {
        let m = primitives::grid(2.0, 3.0, 7, 5);
        let a = vertex_areas(&Adjacency::new(&m), &m.positions);
        assert!((a.iter().sum::<f64>() - 6.0).abs() < 1e-12);
        let s = primitives::icosphere(1.0, 2);
        let a = vertex_areas(&Adjacency::new(&s), &s.positions);
        assert!((a.iter().sum::<f64>() - s.area()).abs() < 1e-12 * s.area());
    }
}
