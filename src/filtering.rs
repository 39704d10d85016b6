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
//! tips); with [`FilterParams::tips_from_all_levels`] off, the lowest level's tips and those
//! of higher levels that no eligible lower-level island holds. An island is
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

use crate::mesh::Adjacency;
use crate::persistence::{self, ClusterParams, Clustering};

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
    /// Take the tips of every level's islands as pre-identified tips; when false, only the
    /// lowest level's and those that no eligible island of a lower level holds (which leaves
    /// "the most tips enclosed" mostly tied). Default true: on the 35 uniform 2 mm fixtures it
    /// finds 41 of 63 features against 35 (the whole islands of rectangles and L shapes, whose
    /// corners are separate tips at high similarity).
    pub tips_from_all_levels: bool,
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
            tips_from_all_levels: true,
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

/// What the filtering did, for the report and for tuning.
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

/// The candidate features of the mesh (hot first, then cold); see the module docs.
/// `adj`, `positions` and `retention` describe the same vertices.
pub fn filter(
    adj: &Adjacency,
    positions: &[[f64; 3]],
    retention: &[f64],
    params: &FilterParams,
) -> Vec<Candidate> {
    filter_with_info(adj, positions, retention, params).0
}

/// [`filter`], with what it found at each level.
pub fn filter_with_info(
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

/// What every level shares: the graph, the vertex areas and the mesh's pieces.
struct MeshData<'a> {
    adj: &'a Adjacency,
    positions: &'a [[f64; 3]],
    /// Estimated area per vertex, squared mesh units.
    area: Vec<f64>,
    /// Piece (connected component) of each vertex.
    piece: Vec<u32>,
    /// Area of each piece.
    piece_area: Vec<f64>,
}

impl<'a> MeshData<'a> {
    fn new(adj: &'a Adjacency, positions: &'a [[f64; 3]]) -> Self {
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
    use crate::mesh::{cross, norm, sub};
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

/// One level of one search.
struct Level {
    similarity: f64,
    clustering: Clustering,
    /// Island of each cluster (`u32::MAX` for the bases and discarded clusters).
    island_of: Vec<u32>,
    islands: Vec<Island>,
    /// Base clusters.
    bases: Vec<u32>,
    discarded: usize,
    below_base: usize,
}

struct Island {
    clusters: Vec<u32>,
    /// Hottest vertex (of the searched field; ties: smaller index).
    tip: u32,
    area: f64,
    vertices: usize,
    piece: u32,
    eligible: bool,
}

impl Level {
    #[inline]
    fn island_of_vertex(&self, v: u32) -> u32 {
        self.island_of[self.clustering.label[v as usize] as usize]
    }
}

/// Links of each cluster: `(neighbour, shared mesh edges)`, by neighbour.
fn cluster_graph(adj: &Adjacency, label: &[u32], n_clusters: usize) -> Vec<Vec<(u32, u32)>> {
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
fn groups(graph: &[Vec<(u32, u32)>], set: &[u32], mark: &mut [u32], stamp: u32) -> Vec<Vec<u32>> {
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
fn coldest_weighted(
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
            Some((_, bs)) if !(s > bs) => best,
            _ => Some((c, s)),
        })
        .map(|b| b.0)
}

/// Clusters, bases and validated islands of one level.
fn level(mesh: &MeshData, field: &[f64], similarity: f64, cp: &ClusterParams) -> Level {
    let clustering = persistence::cluster(
        mesh.adj,
        mesh.positions,
        field,
        &cp.with_similarity(similarity),
    );
    let nc = clustering.clusters.len();
    let graph = cluster_graph(mesh.adj, &clustering.label, nc);
    let mean: Vec<f64> = clustering.clusters.iter().map(|c| c.mean).collect();
    let area: Vec<f64> = clustering
        .clusters
        .iter()
        .map(|c| c.vertices.iter().map(|&v| mesh.area[v as usize]).sum())
        .collect();
    // `a` warmer than `b`: larger mean, ties by the earlier cluster (hotter seed).
    let warmer = |a: u32, b: u32| match mean[a as usize].total_cmp(&mean[b as usize]) {
        std::cmp::Ordering::Greater => true,
        std::cmp::Ordering::Less => false,
        std::cmp::Ordering::Equal => a < b,
    };

    let mut mark = vec![0u32; nc];
    let mut stamp = 1u32;
    let all: Vec<u32> = (0..nc as u32).collect();
    all.iter().for_each(|&c| mark[c as usize] = stamp);
    let pieces = groups(&graph, &all, &mut mark, stamp);
    let mut bases = Vec::new();
    let mut below_base = 0;
    let mut work = Vec::new();
    for p in pieces {
        let b = coldest_weighted(&p, &mean, &area, |_| true).unwrap();
        bases.push(b);
        // Only what is warmer than the base can stand on it: colder clusters (basins, the
        // concave rings at the foot of features) are left to the cold search.
        let before = p.len() - 1;
        let rest: Vec<u32> = p
            .into_iter()
            .filter(|&c| c != b && mean[c as usize] > mean[b as usize])
            .collect();
        below_base += before - rest.len();
        stamp += 1;
        rest.iter().for_each(|&c| mark[c as usize] = stamp);
        work.extend(groups(&graph, &rest, &mut mark, stamp));
    }
    let mut discarded = 0;
    let mut validated = Vec::new();
    while let Some(set) = work.pop() {
        stamp += 1;
        set.iter().for_each(|&c| mark[c as usize] = stamp);
        let is_max = |c: u32, mark: &[u32]| {
            graph[c as usize]
                .iter()
                .all(|&(d, _)| mark[d as usize] != stamp || !warmer(d, c))
        };
        let maxima = set.iter().filter(|&&c| is_max(c, &mark)).count();
        if maxima <= 1 {
            validated.push(set);
            continue;
        }
        let degree = |c: u32| {
            graph[c as usize]
                .iter()
                .filter(|&&(d, _)| mark[d as usize] == stamp)
                .count()
        };
        let junction = coldest_weighted(&set, &mean, &area, |c| !is_max(c, &mark) && degree(c) > 2);
        let body = junction
            .or_else(|| coldest_weighted(&set, &mean, &area, |c| !is_max(c, &mark)))
            .expect("two maxima of a connected set have a non-maximal cluster between them");
        discarded += 1;
        mark[body as usize] = 0;
        let rest: Vec<u32> = set.into_iter().filter(|&c| c != body).collect();
        work.extend(groups(&graph, &rest, &mut mark, stamp));
    }
    // Deterministic island order: by their hottest cluster.
    validated.sort_by_key(|s| s[0]);
    let mut island_of = vec![u32::MAX; nc];
    let islands = validated
        .into_iter()
        .enumerate()
        .map(|(i, clusters)| {
            let mut tip = u32::MAX;
            let mut a = 0.0;
            let mut vertices = 0;
            for &c in &clusters {
                island_of[c as usize] = i as u32;
                let cl = &clustering.clusters[c as usize];
                // A cluster's seed is its hottest vertex.
                let s = cl.seed;
                if tip == u32::MAX || hotter(field, s, tip) {
                    tip = s;
                }
                a += area[c as usize];
                vertices += cl.vertices.len();
            }
            Island {
                clusters,
                tip,
                area: a,
                vertices,
                piece: mesh.piece[tip as usize],
                eligible: false,
            }
        })
        .collect();
    Level {
        similarity,
        clustering,
        island_of,
        islands,
        bases,
        discarded,
        below_base,
    }
}

#[inline]
fn hotter(r: &[f64], a: u32, b: u32) -> bool {
    match r[a as usize].total_cmp(&r[b as usize]) {
        std::cmp::Ordering::Greater => true,
        std::cmp::Ordering::Less => false,
        std::cmp::Ordering::Equal => a < b,
    }
}

/// One search (hot on `field`, or cold on the mirrored field); `original` is the retention
/// itself (for the means and contrasts reported). Returns its candidates, per-level info and
/// the number of pre-identified tips.
fn search(
    mesh: &MeshData,
    field: &[f64],
    original: &[f64],
    cold: bool,
    params: &FilterParams,
    claimed: &mut [bool],
) -> (Vec<Candidate>, Vec<LevelInfo>, usize) {
    let n = field.len();
    let clamp = |s: f64| if s.is_nan() { 1.0 } else { s.clamp(0.0, 1.0) };
    let report = clamp(params.report_level);
    let mut sims: Vec<f64> = params.levels.iter().map(|&s| clamp(s)).collect();
    sims.push(report);
    sims.sort_by(f64::total_cmp);
    sims.dedup();
    let mut levels: Vec<Level> = sims
        .iter()
        .map(|&s| level(mesh, field, s, &params.cluster))
        .collect();
    let report_idx = sims.iter().position(|&s| s == report).unwrap();

    // The report level's base, as a vertex mask, and its size.
    let mut in_base = vec![false; n];
    let mut base_size = 0usize;
    {
        let l = &levels[report_idx];
        for &b in &l.bases {
            for &v in &l.clustering.clusters[b as usize].vertices {
                in_base[v as usize] = true;
                base_size += 1;
            }
        }
    }
    // Eligibility: does an island swallow the base?
    for l in &mut levels {
        let mut base_inside = vec![0usize; l.islands.len()];
        for v in 0..n as u32 {
            if in_base[v as usize] {
                let i = l.island_of_vertex(v);
                if i != u32::MAX {
                    base_inside[i as usize] += 1;
                }
            }
        }
        for (i, isl) in l.islands.iter_mut().enumerate() {
            let b = base_inside[i] as f64;
            isl.eligible = isl.area
                <= params.max_island_fraction * mesh.piece_area[isl.piece as usize]
                && b <= params.base_overlap * base_size as f64
                && b <= params.base_overlap * isl.vertices as f64;
        }
    }
    // Pre-identified tips: those of the lowest level's islands, then those of each higher
    // level's islands that no eligible island of a lower level holds (unless every level's
    // tips are wanted).
    let mut tips: Vec<u32> = Vec::new();
    for (k, l) in levels.iter().enumerate() {
        for isl in l.islands.iter().filter(|i| i.eligible) {
            let seen = (0..k).any(|j| {
                let i = levels[j].island_of_vertex(isl.tip);
                i != u32::MAX && levels[j].islands[i as usize].eligible
            });
            if params.tips_from_all_levels || !seen {
                tips.push(isl.tip);
            }
        }
    }
    tips.sort_unstable();
    tips.dedup();
    let mut enclosed: Vec<Vec<usize>> = levels.iter().map(|l| vec![0; l.islands.len()]).collect();
    for &t in &tips {
        for (k, l) in levels.iter().enumerate() {
            let i = l.island_of_vertex(t);
            if i != u32::MAX {
                enclosed[k][i as usize] += 1;
            }
        }
    }
    // Per tip, the best eligible island containing it.
    let mut chosen: Vec<(usize, u32)> = tips
        .iter()
        .filter_map(|&t| {
            (0..levels.len())
                .filter_map(|k| {
                    let i = levels[k].island_of_vertex(t);
                    (i != u32::MAX && levels[k].islands[i as usize].eligible).then_some((k, i))
                })
                .min_by(|&(ka, ia), &(kb, ib)| {
                    enclosed[kb][ib as usize]
                        .cmp(&enclosed[ka][ia as usize])
                        .then_with(|| {
                            (sims[ka] - report)
                                .abs()
                                .total_cmp(&(sims[kb] - report).abs())
                        })
                        .then_with(|| ka.cmp(&kb))
                })
        })
        .collect();
    chosen.sort_unstable();
    chosen.dedup();
    chosen.sort_by(|&(ka, ia), &(kb, ib)| {
        let (a, b) = (
            &levels[ka].islands[ia as usize],
            &levels[kb].islands[ib as usize],
        );
        enclosed[kb][ib as usize]
            .cmp(&enclosed[ka][ia as usize])
            .then_with(|| field[b.tip as usize].total_cmp(&field[a.tip as usize]))
            .then_with(|| a.tip.cmp(&b.tip))
            .then_with(|| ka.cmp(&kb))
    });

    let report_level = &levels[report_idx];
    let mut candidates = Vec::new();
    let mut inside = vec![false; n];
    for (k, i) in chosen {
        let l = &levels[k];
        let isl = &l.islands[i as usize];
        let all: Vec<u32> = isl
            .clusters
            .iter()
            .flat_map(|&c| l.clustering.clusters[c as usize].vertices.iter().copied())
            .collect();
        let mut vertices: Vec<u32> = all
            .iter()
            .copied()
            .filter(|&v| !claimed[v as usize])
            .collect();
        if 2 * vertices.len() < all.len() || vertices.is_empty() {
            continue;
        }
        vertices.sort_unstable();
        let candidate = build(
            mesh,
            field,
            original,
            report_level,
            &vertices,
            &mut inside,
            cold,
            sims[k],
            enclosed[k][i as usize],
        );
        let floor = if cold {
            params.min_cold_contrast
        } else {
            params.min_hot_contrast
        };
        if !(candidate.contrast >= floor) {
            continue;
        }
        if cold {
            let area: f64 = vertices.iter().map(|&v| mesh.area[v as usize]).sum();
            let piece = mesh.piece_area[mesh.piece[candidate.tip as usize] as usize];
            if !(area >= params.min_cold_fraction * piece) {
                continue;
            }
        }
        for &v in &vertices {
            claimed[v as usize] = true;
        }
        candidates.push(candidate);
    }
    let info = levels
        .iter()
        .map(|l| LevelInfo {
            similarity: l.similarity,
            clusters: l.clustering.clusters.len(),
            bases: l.bases.len(),
            below_base: l.below_base,
            discarded: l.discarded,
            islands: l.islands.len(),
            eligible: l.islands.iter().filter(|i| i.eligible).count(),
        })
        .collect();
    (candidates, info, tips.len())
}

/// The candidate made of `vertices` (ascending), decomposed by the report level's clusters.
#[allow(clippy::too_many_arguments)]
fn build(
    mesh: &MeshData,
    field: &[f64],
    original: &[f64],
    report: &Level,
    vertices: &[u32],
    inside: &mut [bool],
    cold: bool,
    level: f64,
    tips: usize,
) -> Candidate {
    let label = &report.clustering.label;
    let mut by_cluster: Vec<(u32, Vec<u32>)> = Vec::new();
    let mut sorted: Vec<u32> = vertices.to_vec();
    sorted.sort_by_key(|&v| (label[v as usize], v));
    for v in sorted {
        let c = label[v as usize];
        match by_cluster.last_mut() {
            Some((lc, list)) if *lc == c => list.push(v),
            _ => by_cluster.push((c, vec![v])),
        }
    }
    // Base to tip: ascending mean of the searched field (ties: the later, colder-seeded
    // cluster first).
    let mean = |c: u32| report.clustering.clusters[c as usize].mean;
    by_cluster.sort_by(|a, b| mean(a.0).total_cmp(&mean(b.0)).then_with(|| b.0.cmp(&a.0)));
    let centroids = by_cluster
        .iter()
        .map(|(_, list)| {
            let mut c = [0.0; 3];
            for &v in list {
                for (ck, p) in c.iter_mut().zip(mesh.positions[v as usize]) {
                    *ck += p;
                }
            }
            c.map(|x| x / list.len() as f64)
        })
        .collect();
    let clusters = by_cluster.into_iter().map(|(_, l)| l).collect();
    let tip = vertices
        .iter()
        .copied()
        .reduce(|a, b| if hotter(field, b, a) { b } else { a })
        .unwrap();
    let mean_in =
        vertices.iter().map(|&v| original[v as usize]).sum::<f64>() / vertices.len() as f64;
    for &v in vertices {
        inside[v as usize] = true;
    }
    let (mut ring_sum, mut ring_n) = (0.0, 0usize);
    for &u in vertices {
        for &v in mesh.adj.of(u as usize) {
            if !inside[v as usize] {
                // Count each ring vertex once: mark it inside for the rest of the scan.
                inside[v as usize] = true;
                ring_sum += original[v as usize];
                ring_n += 1;
            }
        }
    }
    let ring_mean = ring_sum / ring_n.max(1) as f64;
    // Unmark everything for the next candidate.
    for &u in vertices {
        inside[u as usize] = false;
        for &v in mesh.adj.of(u as usize) {
            inside[v as usize] = false;
        }
    }
    let contrast = if ring_n == 0 {
        0.0
    } else {
        let d = if cold {
            ring_mean - mean_in
        } else {
            mean_in - ring_mean
        };
        d / ring_mean.abs().max(f64::MIN_POSITIVE)
    };
    Candidate {
        vertices: vertices.to_vec(),
        clusters,
        centroids,
        tip,
        mean_retention: mean_in,
        contrast,
        cold,
        level,
        tips,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::primitives;

    fn gauss(p: [f64; 3], c: [f64; 2], sigma: f64) -> f64 {
        let d2 = (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2);
        (-d2 / (2.0 * sigma * sigma)).exp()
    }

    #[test]
    fn vertex_areas_sum_to_the_mesh_area() {
        let m = primitives::grid(2.0, 3.0, 7, 5);
        let a = vertex_areas(&Adjacency::new(&m), &m.positions);
        assert!((a.iter().sum::<f64>() - 6.0).abs() < 1e-12);
        let s = primitives::icosphere(1.0, 2);
        let a = vertex_areas(&Adjacency::new(&s), &s.positions);
        assert!((a.iter().sum::<f64>() - s.area()).abs() < 1e-12 * s.area());
    }

    #[test]
    fn two_bumps_give_two_islands_around_them() {
        let m = primitives::grid(1.0, 1.0, 50, 50);
        let adj = Adjacency::new(&m);
        let centres = [[0.3, 0.3], [0.7, 0.66]];
        let r: Vec<f64> = m
            .positions
            .iter()
            .map(|&p| 1.0 + gauss(p, centres[0], 0.06) + 0.8 * gauss(p, centres[1], 0.06))
            .collect();
        let params = FilterParams {
            cold: false,
            ..Default::default()
        };
        let (c, info) = filter_with_info(&adj, &m.positions, &r, &params);
        assert_eq!(c.len(), 2, "{info:?}");
        for (cand, ctr) in c.iter().zip(centres) {
            let tp = m.positions[cand.tip as usize];
            assert!((tp[0] - ctr[0]).abs() < 1e-9 && (tp[1] - ctr[1]).abs() < 1e-9);
            // Every vertex of the candidate is on its bump (the bump lifts it above the flat
            // background by at least 2%), and the bump's core (lifted 20%) is all in it.
            for &v in &cand.vertices {
                let p = m.positions[v as usize];
                let d = ((p[0] - ctr[0]).powi(2) + (p[1] - ctr[1]).powi(2)).sqrt();
                assert!(d < 0.3, "vertex at distance {d} from its bump");
            }
            for v in 0..r.len() as u32 {
                let p = m.positions[v as usize];
                let d = ((p[0] - ctr[0]).powi(2) + (p[1] - ctr[1]).powi(2)).sqrt();
                if d < 0.05 {
                    assert!(
                        cand.vertices.binary_search(&v).is_ok(),
                        "core vertex missing"
                    );
                }
            }
            assert!(cand.contrast > 0.0);
            // Base to tip: the cluster pieces' mean retention rises.
            let means: Vec<f64> = cand
                .clusters
                .iter()
                .map(|l| l.iter().map(|&v| r[v as usize]).sum::<f64>() / l.len() as f64)
                .collect();
            assert!(means.windows(2).all(|w| w[0] <= w[1] + 1e-12), "{means:?}");
            // The last piece holds the tip and its centroid is at the bump.
            assert!(cand.clusters.last().unwrap().contains(&cand.tip));
            let last = cand.centroids.last().unwrap();
            assert!((last[0] - ctr[0]).abs() < 0.02 && (last[1] - ctr[1]).abs() < 0.02);
        }
        // The two candidates do not overlap.
        assert!(
            c[0].vertices
                .iter()
                .all(|v| c[1].vertices.binary_search(v).is_err())
        );
    }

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
        let default = filter(&adj, &m.positions, &r, &FilterParams::default());
        assert!(default.iter().all(|c| !c.cold));
        let params = FilterParams {
            min_cold_fraction: 0.01,
            ..Default::default()
        };
        let c = filter(&adj, &m.positions, &r, &params);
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
    fn a_bump_beside_a_basin_does_not_swallow_the_basin() {
        // Regression: the ring between a bump and a nearby basin is colder than the base, and
        // used to join the basin to the bump's island (whose contrast then fell below zero).
        let m = primitives::grid(100.0, 100.0, 100, 100);
        let adj = Adjacency::new(&m);
        let (bump, basin) = ([70.0, 25.0], [50.0, 30.0]);
        let r: Vec<f64> = m
            .positions
            .iter()
            .map(|&p| 1.0 + 0.4 * gauss(p, bump, 4.0) - 0.3 * gauss(p, basin, 6.0))
            .collect();
        // The bump's island reaches down its skirt to the background: its mean stands 10%
        // above its ring, at the default threshold's edge, so this test lowers it.
        let params = FilterParams {
            min_hot_contrast: 0.05,
            min_cold_fraction: 0.01,
            ..Default::default()
        };
        let c = filter(&adj, &m.positions, &r, &params);
        let hot: Vec<_> = c.iter().filter(|c| !c.cold).collect();
        assert_eq!(hot.len(), 1);
        assert_eq!(m.positions[hot[0].tip as usize][..2], bump);
        assert!(hot[0].contrast > 0.05);
        for &v in &hot[0].vertices {
            assert!(
                r[v as usize] > 1.0,
                "a vertex below the background is in the bump"
            );
        }
        let cold: Vec<_> = c.iter().filter(|c| c.cold).collect();
        assert_eq!(cold.len(), 1);
        assert_eq!(m.positions[cold[0].tip as usize][..2], basin);
    }

    #[test]
    fn a_flat_field_has_no_candidates() {
        let m = primitives::grid(1.0, 1.0, 10, 10);
        let adj = Adjacency::new(&m);
        let r = vec![3.0; m.n_vertices()];
        let (c, info) = filter_with_info(&adj, &m.positions, &r, &FilterParams::default());
        assert!(c.is_empty());
        assert!(
            info.hot
                .iter()
                .all(|l| l.clusters == 1 && l.bases == 1 && l.islands == 0)
        );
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
        let a = filter(
            &Adjacency::new(&m),
            &m.positions,
            &r,
            &FilterParams::default(),
        );
        let b = filter(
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
