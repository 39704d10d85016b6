//! Stage 4: multiscale filtering, from the clusters of stage 3 to candidate features.
//!
//! The paper builds, at each similarity level, the network graph of the clusters, removes the
//! "coldest weighted body" and what it joins, keeps the groups of clusters that remain as
//! feature "islands" (a feature with its hot tip), and finally merges the levels by "searching
//! for the optimal clusters enclosing most pre-identified" tips. Its description is short; what
//! follows is our reading of it, each step defined so that it can be tested.
//!
//! **Cluster graph.** Nodes are the clusters of one level; two clusters are linked when a mesh
//! edge joins them, with weight the number of such edges. Heat "flows" along a link from the
//! warmer cluster (higher mean retention) to the colder one.
//!
//! **Coldest weighted body (the base).** In each connected component of the cluster graph (one
//! per separate piece of the mesh), the cluster maximising `area * coldness`, where
//! `coldness = (hi - mean) / (hi - lo)` over that component's cluster means (1 for the coldest
//! cluster, 0 for the warmest): the large, cold host surface the features stand on. Areas are
//! estimated per vertex as a third of the mesh triangles around it (the triangles being the
//! 3-cycles of the adjacency), so a finely meshed patch does not outweigh a coarse one. The
//! base is discarded with its links; the clusters it touched are the paper's "new starting
//! points", and the connected groups of clusters left are the first islands. Clusters colder
//! than the base (on average) are discarded with it: a hot feature stands above its host, and
//! a cold basin next to a hot feature would otherwise join the feature's island through the
//! ring between them (the cold search finds the basin).
//!
//! **Splitting islands (figure 13).** The paper discards "interconnected subsets with more than
//! two unidirectional flows" and disables starting points "that do not hold more than one
//! directional flow". We read it as: a single feature is a chain of rings down from one hot tip,
//! each ring taking heat from the one above and giving it to the one below (at most two flows);
//! a cluster joining more than two others where several tips meet is a body, not a feature.
//! So an island is *validated* when it has at most one local maximum (a cluster with no warmer
//! neighbour in the island). Otherwise its coldest weighted body among its non-maximal clusters
//! is discarded, preferring those with more than two links inside the island (the junctions),
//! and the pieces left are examined again, until every island is validated.
//!
//! **Merge across levels.** Each validated island has a tip, its hottest vertex. The
//! pre-identified tips are the tips of the eligible islands of every level (a rectangle's
//! corners are separate tips at 0.95 and one island at 0.75: that island encloses the most
//! tips). Taking only the lowest level's tips and those of higher levels that no eligible
//! lower-level island holds leaves "the most tips enclosed" mostly tied: on the 35 uniform
//! 2 mm fixtures that finds 35 of 63 features, every level's tips 41 (the whole islands of
//! rectangles and L shapes, whose corners are separate tips at high similarity). An island is
//! eligible unless it "swallows the base": it holds more than [`FilterParams::base_overlap`] of
//! the base clusters' vertices at the report level, or more than that share of its own vertices
//! lie in that base, or its area exceeds [`FilterParams::max_island_fraction`] of its piece of
//! the mesh. For every tip, among the eligible islands of every level that contain it, the one
//! enclosing the most pre-identified tips is chosen (ties: the level nearest the report level,
//! then the lower level). The chosen islands, most tips first, become candidates; an island
//! whose vertices are already mostly taken by an earlier candidate is dropped and the others
//! keep only their vertices not yet taken. A candidate that stands out less than
//! [`FilterParams::min_hot_contrast`] is dropped too (leaving its vertices free).
//!
//! **Cold regions (beyond the paper, issue 3).** Through holes and pocket floors read as
//! regions *colder* than their surroundings, which a search for hot tips misses. The whole
//! search is run a second time on the mirrored field `max + min - r`, whose hot islands are the
//! cold basins of `r`; these candidates are flagged [`Candidate::cold`], must reach
//! [`FilterParams::min_cold_contrast`] and [`FilterParams::min_cold_fraction`] and may not
//! reuse vertices of hot candidates. Measured on the uniform 2 mm fixtures with the default
//! cell weight of [`crate::heat`]: pocket floors are *hot* there (the heat kernel is intrinsic,
//! and a pocket is isometric to a boss of the same depth), so pockets come from the hot search;
//! through holes are cold (their walls retain 13% less than the rest of the part) and come
//! from this one.
//!
//! Cost per level: the clustering (`O(N + E)`), the graph (`O(E log E)`) and the splitting
//! (`O(C^2)` in the number of clusters `C` at worst, small in practice).

mod candidates;
mod graph;
mod levels;
mod merge;

use crate::mesh::Adjacency;
use crate::persistence::ClusterParams;
use graph::MeshData;
use merge::search;

/// Parameters of the multiscale filtering. In the parameter tree of the recognition
/// ([`crate::params::Params`]) the fields go by the names given in `serde(rename)`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub struct FilterParams {
    /// Similarity levels scanned, each in `[0, 1]`. Default 0.70, 0.75, ..., 0.95 (the paper's).
    #[serde(rename = "similarity_levels")]
    pub levels: Vec<f64>,
    /// The level at which candidates are decomposed into clusters (the paper's 0.85); it is
    /// scanned even when not in [`Self::levels`]. Default 0.85.
    #[serde(rename = "similarity")]
    pub report_level: f64,
    /// Clustering parameters; the similarity is replaced by each level. Default
    /// [`ClusterParams::default`].
    #[serde(flatten)]
    pub cluster: ClusterParams,
    /// An island larger than this share of its piece of the mesh (by area) swallows the base
    /// and is not a candidate. Default 0.5.
    pub max_island_fraction: f64,
    /// An island holding more than this share of the report level's base, or lying more than
    /// this share inside it, is not a candidate. Default 0.5.
    pub base_overlap: f64,
    /// Also search cold basins (through holes, pocket floors). Default true.
    #[serde(rename = "cold_candidates")]
    pub cold: bool,
    /// Least [`Candidate::contrast`] of a hot candidate. Default 0.1: on the 35 uniform 2 mm
    /// fixtures the block's own corners and their surroundings stand out by 0.08 to 0.09 and
    /// the features by 0.08 to 0.5; 0.1 drops 55 of 70 false hot candidates and none of the 38
    /// true ones.
    /// 0 keeps every island, as the paper does.
    pub min_hot_contrast: f64,
    /// Least [`Candidate::contrast`] of a cold candidate: its retention must be "markedly
    /// lower" than its surroundings. Default 0.05 (5%).
    pub min_cold_contrast: f64,
    /// Least share of its piece of the mesh (by area) a cold candidate covers. Default 0.05:
    /// on the 35 uniform 2 mm fixtures (60 x 40 x 20 mm blocks, features of 5 to 25 mm) the
    /// through holes found cover 9 to 34% of the part, while most false cold candidates are the
    /// thin concave rings at the foot of bosses (0.05 keeps all 3 true ones and drops 28 of 42
    /// false ones). Lower it for small holes in large parts.
    pub min_cold_fraction: f64,
}

impl Default for FilterParams {
    fn default() -> Self {
        Self {
            levels: vec![0.70, 0.75, 0.80, 0.85, 0.90, 0.95],
            report_level: 0.85,
            cluster: ClusterParams::default(),
            max_island_fraction: 0.5,
            base_overlap: 0.5,
            cold: true,
            min_hot_contrast: 0.1,
            min_cold_contrast: 0.05,
            min_cold_fraction: 0.05,
        }
    }
}

/// A candidate feature: an island of clusters around one hot tip (or cold floor).
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Its vertices, ascending.
    pub vertices: Vec<u32>,
    /// Its vertices split by the clusters of the report level, ordered from the base (the
    /// coldest cluster; for a cold candidate the warmest, its rim) to the tip.
    pub clusters: Vec<Vec<u32>>,
    /// Mean position of each of [`Self::clusters`], in mesh units (for the axis of stage 5).
    pub centroids: Vec<[f64; 3]>,
    /// The hottest vertex (for a cold candidate the coldest).
    pub tip: u32,
    /// Mean retention of its vertices (units of the clustered signal).
    pub mean_retention: f64,
    /// How much it stands out: `(island - ring) / |ring|` for a hot candidate and
    /// `(ring - island) / |ring|` for a cold one, with `ring` the mean retention of the vertices
    /// just outside it (0 when nothing surrounds it). Dimensionless, for a confidence.
    pub contrast: f64,
    /// Found as a cold basin rather than a hot island.
    pub cold: bool,
    /// The similarity level its island was taken from.
    pub level: f64,
    /// How many pre-identified tips its island enclosed.
    pub tips: usize,
}

/// What the filtering found at one level of one search.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelInfo {
    /// The similarity level.
    pub similarity: f64,
    /// Clusters at this level.
    pub clusters: usize,
    /// Bases discarded (one per piece of the mesh).
    pub bases: usize,
    /// Clusters colder than their base, left out of the islands.
    pub below_base: usize,
    /// Further clusters discarded to split islands.
    pub discarded: usize,
    /// Validated islands.
    pub islands: usize,
    /// Islands eligible as candidates (not swallowing the base).
    pub eligible: usize,
}

/// What the filtering did (each search, level by level, and its pre-identified tips), to tune
/// its parameters.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FilterInfo {
    /// The hot search, per scanned level (ascending).
    pub hot: Vec<LevelInfo>,
    /// The cold search, per scanned level (empty when it is off).
    pub cold: Vec<LevelInfo>,
    /// Pre-identified tips of the hot search.
    pub hot_tips: usize,
    /// Pre-identified tips of the cold search.
    pub cold_tips: usize,
}

/// The candidate features of the mesh (hot first, then cold), and what each search found at
/// each level; see the module docs. `adj`, `positions` and `retention` describe the same
/// vertices.
pub fn filter(
    adj: &Adjacency,
    positions: &[[f64; 3]],
    retention: &[f64],
    params: &FilterParams,
) -> (Vec<Candidate>, FilterInfo) {
    let n = retention.len();
    assert_eq!(positions.len(), n, "one position per retention value");
    assert_eq!(adj.offsets.len(), n + 1, "adjacency of the same vertices");
    let mut info = FilterInfo::default();
    if n == 0 {
        return (Vec::new(), info);
    }
    let mesh = MeshData::new(adj, positions);
    let mut claimed = vec![false; n];
    let (mut out, levels, tips) = search(&mesh, retention, retention, false, params, &mut claimed);
    info.hot = levels;
    info.hot_tips = tips;
    if params.cold {
        let (lo, hi) = retention
            .iter()
            .filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                (l.min(x), h.max(x))
            });
        let mirrored: Vec<f64> = retention.iter().map(|&x| hi + lo - x).collect();
        let (cold, levels, tips) = search(&mesh, &mirrored, retention, true, params, &mut claimed);
        out.extend(cold);
        info.cold = levels;
        info.cold_tips = tips;
    }
    (out, info)
}

#[cfg(test)]
mod test_support {
    pub(super) fn gauss(p: [f64; 3], c: [f64; 2], sigma: f64) -> f64 {
        let d2 = (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2);
        (-d2 / (2.0 * sigma * sigma)).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::gauss;
    use super::*;
    use crate::mesh::primitives;

    #[test]
    fn a_cold_basin_is_found_and_flagged() {
        let m = primitives::grid(1.0, 1.0, 50, 50);
        let adj = Adjacency::new(&m);
        let r: Vec<f64> = m
            .positions
            .iter()
            .map(|&p| 2.0 + gauss(p, [0.26, 0.26], 0.06) - 0.8 * gauss(p, [0.7, 0.7], 0.07))
            .collect();
        // The basin covers about 2.5% of the square: below the default area share.
        let (default, _) = filter(&adj, &m.positions, &r, &FilterParams::default());
        assert!(default.iter().all(|c| !c.cold));
        let params = FilterParams {
            min_cold_fraction: 0.01,
            ..Default::default()
        };
        let (c, _) = filter(&adj, &m.positions, &r, &params);
        let hot: Vec<_> = c.iter().filter(|c| !c.cold).collect();
        let cold: Vec<_> = c.iter().filter(|c| c.cold).collect();
        assert_eq!(hot.len(), 1);
        assert_eq!(cold.len(), 1);
        let share = cold[0].vertices.len() as f64 / m.n_vertices() as f64;
        assert!(share > 0.01 && share < 0.05, "{share}");
        let tp = m.positions[cold[0].tip as usize];
        assert!((tp[0] - 0.7).abs() < 1e-9 && (tp[1] - 0.7).abs() < 1e-9);
        assert!(cold[0].contrast > 0.05);
        assert!(cold[0].mean_retention < 2.0);
        let tp = m.positions[hot[0].tip as usize];
        assert!((tp[0] - 0.26).abs() < 1e-9 && (tp[1] - 0.26).abs() < 1e-9);
    }

    #[test]
    fn candidates_do_not_depend_on_the_vertex_numbering() {
        let m = primitives::grid(1.0, 1.0, 40, 40);
        let r: Vec<f64> = m
            .positions
            .iter()
            .map(|&p| {
                1.0 + gauss(p, [0.3, 0.3], 0.07) + 0.7 * gauss(p, [0.7, 0.6], 0.05)
                    - 0.5 * gauss(p, [0.3, 0.75], 0.06)
                    + 0.01 * p[0]
            })
            .collect();
        let n = m.n_vertices();
        let perm: Vec<u32> = (0..n as u32)
            .map(|i| ((i as u64 * 7919) % n as u64) as u32)
            .collect();
        // 7919 is prime and does not divide n = 1681 = 41^2, so this is a permutation
        // (`renumbered` checks).
        let mut r2 = vec![0.0; n];
        for old in 0..n {
            r2[perm[old] as usize] = r[old];
        }
        let m2 = m.renumbered(&perm).expect("a permutation");
        let (a, _) = filter(
            &Adjacency::new(&m),
            &m.positions,
            &r,
            &FilterParams::default(),
        );
        let (b, _) = filter(
            &Adjacency::new(&m2),
            &m2.positions,
            &r2,
            &FilterParams::default(),
        );
        assert!(!a.is_empty());
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            let mut mapped: Vec<u32> = x.vertices.iter().map(|&v| perm[v as usize]).collect();
            mapped.sort_unstable();
            assert_eq!(mapped, y.vertices);
            assert_eq!(perm[x.tip as usize], y.tip);
            assert_eq!(x.cold, y.cold);
            assert!((x.contrast - y.contrast).abs() < 1e-12);
        }
    }
}
