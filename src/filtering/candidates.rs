//! A candidate from the vertices of a chosen island: its clusters of the report level from base
//! to tip, their centroids, its tip, its mean retention and its contrast with the ring around
//! it.

use super::Candidate;
use super::graph::MeshData;
use super::levels::{Level, hotter};

/// The candidate made of `vertices` (ascending), decomposed by the report level's clusters.
#[allow(clippy::too_many_arguments)]
pub(super) fn build(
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
    use super::super::test_support::gauss;
    use super::super::*;
    use crate::mesh::primitives;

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
        let (c, info) = filter(&adj, &m.positions, &r, &params);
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
}
