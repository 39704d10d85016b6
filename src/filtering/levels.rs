//! One level of one search: the clustering at one similarity, its bases and its validated
//! islands (module docs of [`crate::filtering`]).

use super::graph::{MeshData, cluster_graph, coldest_weighted, groups};
use crate::persistence::{self, ClusterParams, Clustering};

/// One level of one search.
pub(super) struct Level {
    pub(super) similarity: f64,
    pub(super) clustering: Clustering,
    /// Island of each cluster (`u32::MAX` for the bases and discarded clusters).
    pub(super) island_of: Vec<u32>,
    pub(super) islands: Vec<Island>,
    /// Base clusters.
    pub(super) bases: Vec<u32>,
    pub(super) discarded: usize,
    pub(super) below_base: usize,
}

pub(super) struct Island {
    pub(super) clusters: Vec<u32>,
    /// Hottest vertex (of the searched field; ties: smaller index).
    pub(super) tip: u32,
    pub(super) area: f64,
    pub(super) vertices: usize,
    pub(super) piece: u32,
    pub(super) eligible: bool,
}

impl Level {
    #[inline]
    pub(super) fn island_of_vertex(&self, v: u32) -> u32 {
        self.island_of[self.clustering.label[v as usize] as usize]
    }
}

/// Clusters, bases and validated islands of one level.
pub(super) fn level(mesh: &MeshData, field: &[f64], similarity: f64, cp: &ClusterParams) -> Level {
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
pub(super) fn hotter(r: &[f64], a: u32, b: u32) -> bool {
    match r[a as usize].total_cmp(&r[b as usize]) {
        std::cmp::Ordering::Greater => true,
        std::cmp::Ordering::Less => false,
        std::cmp::Ordering::Equal => a < b,
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::gauss;
    use super::super::*;
    use crate::mesh::primitives;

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
        let (c, _) = filter(&adj, &m.positions, &r, &params);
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
        let (c, info) = filter(&adj, &m.positions, &r, &FilterParams::default());
        assert!(c.is_empty());
        assert!(
            info.hot
                .iter()
                .all(|l| l.clusters == 1 && l.bases == 1 && l.islands == 0)
        );
    }
}
