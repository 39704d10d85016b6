//! Stages 3 and 4 on real heat retention: FreeCAD-made fixtures whose truth (the feature's
//! vertices) comes from the solids, run through the operator, the spectrum and the heat stage.

use shape_terra::filtering::{Candidate, FilterParams, filter};
use shape_terra::heat::{HeatParams, retention};
use shape_terra::laplacian::{Operator, OperatorParams};
use shape_terra::mesh::{Adjacency, Mesh};
use shape_terra::spectrum::{SpectrumParams, smallest_eigenpairs};
use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(name)
}

/// The truth features of a fixture: (kind, sorted vertices) each.
type Truth = Vec<(String, Vec<u32>)>;

/// The mesh, its retention value and the truth features.
fn load(name: &str) -> (Mesh, Vec<f64>, Truth) {
    let mesh = shape_terra::read_mesh(&fixture(&format!("{name}.ply"))).unwrap();
    let mut op_params = OperatorParams::default();
    op_params.intrinsic_delaunay = true;
    let op = Operator::new(&mesh, &op_params).unwrap();
    let sp = smallest_eigenpairs(
        op.stiffness.as_ref(),
        &op.mass,
        &SpectrumParams::default(),
        &mut |_| true,
    )
    .unwrap();
    let r = retention(
        &op.mass,
        &sp.values,
        sp.vectors.as_ref(),
        &HeatParams::default(),
    )
    .unwrap();
    let text = std::fs::read_to_string(fixture(&format!("{name}.truth.json"))).unwrap();
    let truth: serde_json::Value = serde_json::from_str(&text).unwrap();
    let features = truth["features"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            let mut v: Vec<u32> = f["vertices"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap() as u32)
                .collect();
            v.sort_unstable();
            (f["kind"].as_str().unwrap().to_string(), v)
        })
        .collect();
    (mesh, r.value, features)
}

fn iou(c: &Candidate, truth: &[u32]) -> f64 {
    let inter = c
        .vertices
        .iter()
        .filter(|v| truth.binary_search(v).is_ok())
        .count();
    inter as f64 / (c.vertices.len() + truth.len() - inter) as f64
}

fn candidates(mesh: &Mesh, r: &[f64]) -> Vec<Candidate> {
    filter(
        &Adjacency::new(mesh),
        &mesh.positions,
        r,
        &FilterParams::default(),
    )
    .0
}

#[test]
fn a_circular_boss_is_one_hot_island_and_its_tip_on_the_cap() {
    let (mesh, r, truth) = load("block_top/boss_circle.uniform2");
    assert_eq!(truth.len(), 1);
    // The boss retains more heat than the rest of the part.
    let on: Vec<bool> = {
        let mut on = vec![false; mesh.n_vertices()];
        truth[0].1.iter().for_each(|&v| on[v as usize] = true);
        on
    };
    let mean = |want: bool| {
        let (s, k) = (0..r.len())
            .filter(|&v| on[v] == want)
            .fold((0.0, 0), |(s, k), v| (s + r[v], k + 1));
        s / k as f64
    };
    assert!(mean(true) > 1.05 * mean(false));
    let c = candidates(&mesh, &r);
    let matched: Vec<&Candidate> = c.iter().filter(|c| iou(c, &truth[0].1) >= 0.5).collect();
    assert_eq!(matched.len(), 1);
    let boss = matched[0];
    assert!(!boss.cold);
    // The block is 20 mm high and the boss 10 mm: its tip lies on the cap, z = 30.
    assert!((mesh.positions[boss.tip as usize][2] - 30.0).abs() < 1e-6);
    // Every other hot candidate is a small corner region (under 2% of the vertices).
    for other in c.iter().filter(|x| !x.cold && !std::ptr::eq(*x, boss)) {
        assert!(other.vertices.len() * 50 < mesh.n_vertices());
    }
}

#[test]
fn a_pocket_floor_is_hot_not_cold() {
    // The heat kernel is intrinsic: a pocket is isometric to a boss of the same depth, so its
    // floor is found by the hot search.
    let (mesh, r, truth) = load("block_top/pocket_circle.uniform2");
    let c = candidates(&mesh, &r);
    let matched: Vec<&Candidate> = c.iter().filter(|c| iou(c, &truth[0].1) >= 0.5).collect();
    assert_eq!(matched.len(), 1);
    assert!(!matched[0].cold);
    // Its tip is on the floor: the block's top is z = 20, the pocket 10 mm deep.
    assert!((mesh.positions[matched[0].tip as usize][2] - 10.0).abs() < 1e-6);
}

#[test]
fn a_through_slot_is_a_cold_basin() {
    let (mesh, r, truth) = load("through/through_slot.uniform2");
    let c = candidates(&mesh, &r);
    let matched: Vec<&Candidate> = c.iter().filter(|c| iou(c, &truth[0].1) >= 0.5).collect();
    assert_eq!(matched.len(), 1);
    assert!(matched[0].cold);
    assert!(matched[0].contrast > 0.05);
}
