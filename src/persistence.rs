//! Stage 3: persistence clustering of the heat retention over the mesh graph.
//!
//! The paper groups adjacent vertices whose retention is "within a defined similarity
//! percentage", growing each cluster from the vertex that retains heat best, and repeats from
//! the hottest vertex left over. This is a 0-dimensional persistence of the retention over the
//! vertex graph: each cluster is born at its seed (a local maximum of what is left) and takes
//! the connected band of vertices the similarity admits.
//!
//! **Similarity.** "`r` is within similarity `s` of the seed's `r_seed`" means
//!
//! ```text
//! |r - r_seed| <= (1 - s) * max(|r_seed|, eps)        (s in [0, 1], eps = floor * max_x |r_x|)
//! ```
//!
//! **Reference: the seed (a change from the paper's literal reading, measured by issue 3).**
//! Every candidate is compared with the cluster's seed: since the seed is the hottest vertex
//! left, a cluster is the connected component, among the unassigned vertices, of the band
//! `[s r_seed, r_seed]` that holds the seed. The bands of a smooth field are its level-set
//! rings, which is what the paper's figures 10 and 11 show (elongated features as rings).
//! The literal reading compares each vertex with the cluster member it is reached from; on a
//! smooth field every mesh edge then joins two similar vertices, so similarity between
//! neighbours chains the whole part into one cluster (on the 35 uniform 2 mm fixtures it
//! yields no candidate at all).
//!
//! **Determinism.** Seeds are taken by decreasing retention, ties by increasing vertex index.
//! The partition does not depend on the vertex numbering (a cluster is a connected component
//! of a set defined by values only, and seeds of equal value yield the same components in
//! either order); only the cluster labels may differ when seeds tie.
//!
//! Cost: `O(N + E)` for the bands (every vertex is assigned once, and an edge is examined at
//! most once per cluster that reaches either end), `O(N log N)` for the seed order.

use crate::mesh::Adjacency;

/// Parameters of the persistence clustering. In the parameter tree of the recognition
/// ([`crate::params::Params`]) only `floor` appears (as `cluster_floor`): the similarity is
/// set by each level of the multiscale filtering.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
#[non_exhaustive]
pub struct ClusterParams {
    /// Similarity `s` in `[0, 1]` (values outside are clamped): a vertex joins when its
    /// retention is within `(1 - s)` of the seed's, relatively. Default 0.85 (the paper's).
    #[serde(skip)]
    pub similarity: f64,
    /// The relative floor `eps / max |r|` of the tolerance, so that a zero reference still
    /// admits exact equals and rounding noise. Default `1e-9`.
    #[serde(rename = "cluster_floor")]
    pub floor: f64,
}

impl Default for ClusterParams {
    fn default() -> Self {
        Self {
            similarity: 0.85,
            floor: 1e-9,
        }
    }
}

impl ClusterParams {
    /// These parameters with another similarity.
    pub fn with_similarity(&self, similarity: f64) -> Self {
        Self {
            similarity,
            ..self.clone()
        }
    }
}

/// One cluster: a connected set of vertices of similar retention.
#[derive(Debug, Clone, PartialEq)]
pub struct Cluster {
    /// Its hottest vertex (ties: the smallest index), the seed it was grown from.
    pub seed: u32,
    /// Its vertices, ascending.
    pub vertices: Vec<u32>,
    /// Mean retention of its vertices (units of the clustered signal).
    pub mean: f64,
    /// Mean position of its vertices, in mesh units.
    pub centroid: [f64; 3],
}

/// The partition of the vertices into clusters.
#[derive(Debug, Clone, PartialEq)]
pub struct Clustering {
    /// Cluster index of every vertex.
    pub label: Vec<u32>,
    /// The clusters, by decreasing retention of their seed (ties: smaller seed index first).
    pub clusters: Vec<Cluster>,
}

const UNSET: u32 = u32::MAX;

/// `a` is hotter than `b` in the seed order: larger retention, ties by smaller index.
#[inline]
fn hotter(r: &[f64], a: u32, b: u32) -> bool {
    match r[a as usize].total_cmp(&r[b as usize]) {
        std::cmp::Ordering::Greater => true,
        std::cmp::Ordering::Less => false,
        std::cmp::Ordering::Equal => a < b,
    }
}

/// Clusters the vertices by similar `retention` (one value per vertex) over the mesh graph
/// `adj`. `positions` (one per vertex) only give the centroids. `adj`, `positions` and
/// `retention` must describe the same vertices (the pipeline builds them together; a length
/// mismatch is a programming error and panics). Non-finite retentions form clusters of their
/// own.
pub fn cluster(
    adj: &Adjacency,
    positions: &[[f64; 3]],
    retention: &[f64],
    params: &ClusterParams,
) -> Clustering {
    let n = retention.len();
    assert_eq!(positions.len(), n, "one position per retention value");
    assert_eq!(adj.offsets.len(), n + 1, "adjacency of the same vertices");
    let r = retention;
    let s = if params.similarity.is_nan() {
        1.0
    } else {
        params.similarity.clamp(0.0, 1.0)
    };
    let slack = 1.0 - s;
    let max_abs = r
        .iter()
        .filter(|x| x.is_finite())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let eps = params.floor.max(0.0) * max_abs;

    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_unstable_by(|&a, &b| {
        r[b as usize]
            .total_cmp(&r[a as usize])
            .then_with(|| a.cmp(&b))
    });

    let mut label = vec![UNSET; n];
    let mut members: Vec<Vec<u32>> = Vec::new();
    let mut stack = Vec::new();
    for &seed in &order {
        if label[seed as usize] != UNSET {
            continue;
        }
        let c = members.len() as u32;
        let r_seed = r[seed as usize];
        let tol_seed = slack * r_seed.abs().max(eps);
        label[seed as usize] = c;
        let mut list = vec![seed];
        stack.clear();
        stack.push(seed);
        while let Some(u) = stack.pop() {
            for &v in adj.of(u as usize) {
                if label[v as usize] != UNSET {
                    continue;
                }
                if (r[v as usize] - r_seed).abs() <= tol_seed {
                    label[v as usize] = c;
                    list.push(v);
                    stack.push(v);
                }
            }
        }
        members.push(list);
    }

    finish(positions, r, label, members)
}

/// Orders the clusters by their hottest vertex and computes the summaries.
fn finish(
    positions: &[[f64; 3]],
    r: &[f64],
    mut label: Vec<u32>,
    members: Vec<Vec<u32>>,
) -> Clustering {
    let mut clusters: Vec<Cluster> = members
        .into_iter()
        .map(|mut vertices| {
            vertices.sort_unstable();
            let seed = vertices
                .iter()
                .copied()
                .reduce(|a, b| if hotter(r, b, a) { b } else { a })
                .unwrap();
            let k = vertices.len() as f64;
            let mean = vertices.iter().map(|&v| r[v as usize]).sum::<f64>() / k;
            let mut centroid = [0.0; 3];
            for &v in &vertices {
                for (c, p) in centroid.iter_mut().zip(positions[v as usize]) {
                    *c += p;
                }
            }
            centroid.iter_mut().for_each(|c| *c /= k);
            Cluster {
                seed,
                vertices,
                mean,
                centroid,
            }
        })
        .collect();
    clusters.sort_by(|a, b| {
        if a.seed == b.seed {
            std::cmp::Ordering::Equal
        } else if hotter(r, a.seed, b.seed) {
            std::cmp::Ordering::Less
        } else {
            std::cmp::Ordering::Greater
        }
    });
    for (c, cl) in clusters.iter().enumerate() {
        for &v in &cl.vertices {
            label[v as usize] = c as u32;
        }
    }
    Clustering { label, clusters }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Mesh, primitives};

    fn field(m: &Mesh, f: impl Fn([f64; 3]) -> f64) -> Vec<f64> {
        m.positions.iter().map(|&p| f(p)).collect()
    }

    fn gauss(p: [f64; 3], c: [f64; 2], sigma: f64) -> f64 {
        let d2 = (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2);
        (-d2 / (2.0 * sigma * sigma)).exp()
    }

    /// Every cluster is connected over the mesh and every vertex has exactly one cluster.
    fn check_partition(adj: &Adjacency, c: &Clustering) {
        let n = c.label.len();
        let mut seen = vec![false; n];
        for (k, cl) in c.clusters.iter().enumerate() {
            for &v in &cl.vertices {
                assert_eq!(c.label[v as usize], k as u32);
                assert!(!seen[v as usize]);
                seen[v as usize] = true;
            }
            // Connectivity: BFS inside the cluster from its seed reaches all of it.
            let mut reached = vec![false; n];
            let mut stack = vec![cl.seed];
            reached[cl.seed as usize] = true;
            let mut count = 1;
            while let Some(u) = stack.pop() {
                for &v in adj.of(u as usize) {
                    if c.label[v as usize] == k as u32 && !reached[v as usize] {
                        reached[v as usize] = true;
                        count += 1;
                        stack.push(v);
                    }
                }
            }
            assert_eq!(count, cl.vertices.len(), "cluster {k} is not connected");
        }
        assert!(seen.iter().all(|&s| s));
    }

    #[test]
    fn the_first_cluster_is_exactly_the_similarity_band_of_the_seed() {
        // One Gaussian bump on a 1 + bump field: the first cluster is the connected set of
        // vertices with r >= s * r_max around the peak, which is a disc.
        let m = primitives::grid(1.0, 1.0, 40, 40);
        let adj = Adjacency::new(&m);
        let r = field(&m, |p| 1.0 + gauss(p, [0.5, 0.5], 0.12));
        let p = ClusterParams::default();
        let c = cluster(&adj, &m.positions, &r, &p);
        check_partition(&adj, &c);
        let peak = (0..r.len()).max_by(|&a, &b| r[a].total_cmp(&r[b])).unwrap();
        assert_eq!(c.clusters[0].seed as usize, peak);
        let band: Vec<u32> = (0..r.len() as u32)
            .filter(|&v| r[v as usize] >= 0.85 * r[peak])
            .collect();
        assert_eq!(c.clusters[0].vertices, band);
        // Its centroid is the bump's centre.
        let ctr = c.clusters[0].centroid;
        assert!((ctr[0] - 0.5).abs() < 1e-9 && (ctr[1] - 0.5).abs() < 1e-9);
        let mean = band.iter().map(|&v| r[v as usize]).sum::<f64>() / band.len() as f64;
        assert!((c.clusters[0].mean - mean).abs() < 1e-12);
    }

    #[test]
    fn a_ring_field_gives_rings_at_high_similarity() {
        // Retention that depends on the distance to the centre only: at 0.95 the clusters
        // after the central disc are annuli (each surrounds the centre: it meets all four
        // half-axes through the centre).
        let m = primitives::grid(2.0, 2.0, 60, 60);
        let adj = Adjacency::new(&m);
        let r = field(&m, |p| {
            let d = ((p[0] - 1.0).powi(2) + (p[1] - 1.0).powi(2)).sqrt();
            2.0 - d.min(0.95)
        });
        let c = cluster(
            &adj,
            &m.positions,
            &r,
            &ClusterParams::default().with_similarity(0.95),
        );
        check_partition(&adj, &c);
        assert!(c.clusters.len() >= 4, "{} clusters", c.clusters.len());
        let on_axis = |v: u32, q: usize| {
            let p = m.positions[v as usize];
            let (dx, dy) = (p[0] - 1.0, p[1] - 1.0);
            match q {
                0 => dy.abs() < 1e-9 && dx > 0.0,
                1 => dy.abs() < 1e-9 && dx < 0.0,
                2 => dx.abs() < 1e-9 && dy > 0.0,
                _ => dx.abs() < 1e-9 && dy < 0.0,
            }
        };
        for cl in &c.clusters[1..4] {
            let d_min = cl
                .vertices
                .iter()
                .map(|&v| {
                    let p = m.positions[v as usize];
                    ((p[0] - 1.0).powi(2) + (p[1] - 1.0).powi(2)).sqrt()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(d_min > 0.0, "a ring does not hold the centre");
            for q in 0..4 {
                assert!(
                    cl.vertices.iter().any(|&v| on_axis(v, q)),
                    "cluster around {:?} misses half-axis {q}",
                    cl.centroid
                );
            }
            // A ring is centred on the field's centre.
            assert!((cl.centroid[0] - 1.0).abs() < 0.05 && (cl.centroid[1] - 1.0).abs() < 0.05);
        }
    }

    #[test]
    fn a_ramp_splits_into_bands_within_the_similarity_of_their_seed() {
        // r = 1 + 4 x on [0, 1]: neighbours differ by 4 / 40 = 0.1, within 15% of r >= 1, so
        // a similarity between neighbours would make one cluster of it.
        let m = primitives::grid(1.0, 0.25, 40, 10);
        let adj = Adjacency::new(&m);
        let r = field(&m, |p| 1.0 + 4.0 * p[0]);
        let c = cluster(&adj, &m.positions, &r, &ClusterParams::default());
        check_partition(&adj, &c);
        // Bands [0.85^k * 5, 0.85^(k-1) * 5] down to 1: ceil(ln 5 / ln(1/0.85)) = 10.
        let expect = (5f64.ln() / (1.0 / 0.85f64).ln()).ceil() as usize;
        assert!(
            (c.clusters.len() as i64 - expect as i64).abs() <= 1,
            "{} clusters, expected about {expect}",
            c.clusters.len()
        );
        // Each band holds whole columns and its values lie within 15% of its seed.
        for cl in &c.clusters {
            let rs = r[cl.seed as usize];
            assert!(
                cl.vertices
                    .iter()
                    .all(|&v| r[v as usize] >= 0.85 * rs - 1e-12)
            );
        }
    }

    #[test]
    fn partition_is_invariant_under_vertex_renumbering() {
        let m = primitives::grid(1.0, 1.0, 30, 30);
        let r = field(&m, |p| {
            1.0 + gauss(p, [0.3, 0.3], 0.1) + 0.7 * gauss(p, [0.7, 0.65], 0.08) + 0.05 * p[0]
        });
        let n = m.n_vertices();
        // A fixed pseudo-random permutation: new index perm[old].
        let mut perm: Vec<u32> = (0..n as u32).collect();
        let mut state = 0x9E3779B97F4A7C15u64;
        for i in (1..n).rev() {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            perm.swap(i, (state % (i as u64 + 1)) as usize);
        }
        let mut r2 = vec![0.0; n];
        for old in 0..n {
            r2[perm[old] as usize] = r[old];
        }
        let m2 = m.renumbered(&perm).expect("a permutation");
        let p = ClusterParams::default().with_similarity(0.9);
        let a = cluster(&Adjacency::new(&m), &m.positions, &r, &p);
        let b = cluster(&Adjacency::new(&m2), &m2.positions, &r2, &p);
        assert_eq!(a.clusters.len(), b.clusters.len());
        // Values are distinct, so even the labels agree.
        for (old, &new) in perm.iter().enumerate() {
            assert_eq!(a.label[old], b.label[new as usize]);
        }
    }

    #[test]
    fn nan_and_constant_fields_do_not_break_it() {
        let m = primitives::grid(1.0, 1.0, 5, 5);
        let adj = Adjacency::new(&m);
        let zero = vec![0.0; m.n_vertices()];
        let c = cluster(&adj, &m.positions, &zero, &ClusterParams::default());
        assert_eq!(c.clusters.len(), 1);
        let mut r = vec![1.0; m.n_vertices()];
        r[7] = f64::NAN;
        let c = cluster(&adj, &m.positions, &r, &ClusterParams::default());
        check_partition(&adj, &c);
        assert_eq!(c.clusters.len(), 2);
    }
}
