//! One search across the similarity levels: eligibility of the islands, the pre-identified
//! tips, the choice of the island enclosing the most tips and the claiming of vertices
//! (module docs of [`crate::filtering`]).

use super::candidates::build;
use super::graph::MeshData;
use super::levels::{Level, level};
use super::{Candidate, FilterParams, LevelInfo};

/// One search (hot on `field`, or cold on the mirrored field); `original` is the retention
/// itself (for the means and contrasts reported). Returns its candidates, per-level info and
/// the number of pre-identified tips.
pub(super) fn search(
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
    // Pre-identified tips: those of every level's eligible islands.
    let mut tips: Vec<u32> = levels
        .iter()
        .flat_map(|l| l.islands.iter().filter(|i| i.eligible).map(|i| i.tip))
        .collect();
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
        let stands_out = candidate.contrast >= floor;
        if !stands_out {
            continue;
        }
        if cold {
            let area: f64 = vertices.iter().map(|&v| mesh.area[v as usize]).sum();
            let piece = mesh.piece_area[mesh.piece[candidate.tip as usize] as usize];
            let large_enough = area >= params.min_cold_fraction * piece;
            if !large_enough {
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
