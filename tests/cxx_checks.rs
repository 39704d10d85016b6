//! Cross-checks against OpenMesh and CGAL, called through a `cxx` bridge (feature
//! `cxx-checks`; the C++ half is `cpp/cxx/checks.cc`, compiled by build.rs):
//! - OpenMesh reads the same files as our readers: same counts, same triangles, same positions
//!   (OpenMesh parses single precision, so ours rounded to f32 must equal its values); STL as
//!   sets, since both weld corners but may number them differently;
//! - CGAL's cotangent weights (`CGAL::Weights::cotangent_weight`) and vertex areas
//!   (`barycentric_area`, `mixed_voronoi_area`) equal `laplacian::Operator`'s to 1e-10.

use crate::support::{write_obj, write_off};
use shape_terra::laplacian::{MassKind, Operator, OperatorParams};
use shape_terra::mesh::{Mesh, primitives};
use std::path::{Path, PathBuf};

#[cxx::bridge(namespace = "st_cxx")]
mod bridge {
    /// A mesh as flat arrays.
    struct MeshArrays {
        positions: Vec<f64>,
        triangles: Vec<u32>,
    }
    /// An off-diagonal entry of the cotangent stiffness.
    struct EdgeWeight {
        i: u32,
        j: u32,
        w: f64,
    }
    /// CGAL's operator data.
    struct CgalOperator {
        weights: Vec<EdgeWeight>,
        barycentric: Vec<f64>,
        mixed_voronoi: Vec<f64>,
        /// Whether the vertex has an obtuse incident triangle.
        obtuse: Vec<bool>,
    }
    unsafe extern "C++" {
        include!("shape-terra/cpp/cxx/checks.h");
        fn openmesh_read(path: &str) -> Result<MeshArrays>;
        fn cgal_operator(positions: &[f64], triangles: &[u32]) -> Result<CgalOperator>;
    }
}

// The bridge's C++ objects (built by build.rs into OUT_DIR, found through its link-search
// path) and what they need: linked into this test binary only.
#[link(name = "shape_terra_cxx_checks", kind = "static")]
unsafe extern "C" {}
#[link(name = "OpenMeshCore")]
unsafe extern "C" {}
#[link(name = "stdc++")]
unsafe extern "C" {}

fn scratch() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cxx_checks");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Some fixtures of each indexed format and STL.
fn fixtures(ext: &str, limit: usize) -> Vec<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    let mut out = Vec::new();
    for fam in std::fs::read_dir(root).into_iter().flatten().flatten() {
        for f in std::fs::read_dir(fam.path())
            .into_iter()
            .flatten()
            .flatten()
        {
            if f.path().extension().is_some_and(|e| e == ext) {
                out.push(f.path());
            }
        }
    }
    out.sort();
    out.truncate(limit);
    out
}

/// Our positions rounded to single precision, as OpenMesh's readers store them.
fn as_f32(p: [f64; 3]) -> [f64; 3] {
    p.map(|c| c as f32 as f64)
}

fn om(path: &Path) -> Mesh {
    let a = bridge::openmesh_read(path.to_str().unwrap())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Mesh::new(
        a.positions
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
        a.triangles
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
    )
}

#[test]
fn openmesh_reads_obj_off_and_ply_exactly_as_we_do() {
    let dir = scratch();
    let mut files = Vec::new();
    // Full double-precision coordinates: OpenMesh keeps their single-precision rounding.
    for (name, m) in [
        ("icosphere", primitives::icosphere(3.7, 3)),
        ("torus", primitives::torus(31.3, 7.9, 40, 14)),
        ("grid", primitives::grid(40.1, 20.3, 20, 10)),
    ] {
        for ext in ["obj", "off"] {
            let p = dir.join(format!("{name}.{ext}"));
            if ext == "obj" {
                write_obj(&m, &p);
            } else {
                write_off(&m, &p);
            }
            files.push(p);
        }
    }
    files.extend(fixtures("ply", 12));
    for path in &files {
        let ours = shape_terra::read_mesh(path).unwrap();
        let theirs = om(path);
        assert_eq!(ours.n_vertices(), theirs.n_vertices(), "{}", path.display());
        assert_eq!(ours.triangles, theirs.triangles, "{}", path.display());
        for (v, (a, b)) in ours.positions.iter().zip(&theirs.positions).enumerate() {
            assert_eq!(as_f32(*a), *b, "{} vertex {v}", path.display());
        }
    }
}

/// The triangles as sets of corner positions, each rotated to start at its smallest corner
/// (orientation kept).
fn triangle_set(m: &Mesh) -> Vec<[[u64; 3]; 3]> {
    let key = |p: [f64; 3]| p.map(f64::to_bits);
    let mut out: Vec<[[u64; 3]; 3]> = (0..m.n_faces())
        .map(|f| {
            let c = m.corners(f).map(key);
            let k = (0..3).min_by_key(|&k| c[k]).unwrap();
            [c[k], c[(k + 1) % 3], c[(k + 2) % 3]]
        })
        .collect();
    out.sort();
    out
}

#[test]
fn openmesh_reads_stl_as_the_same_set_of_triangles() {
    let files = fixtures("stl", 12);
    assert!(!files.is_empty());
    for path in &files {
        let ours = shape_terra::read_mesh(path).unwrap();
        let theirs = om(path);
        assert_eq!(ours.n_vertices(), theirs.n_vertices(), "{}", path.display());
        assert_eq!(ours.n_faces(), theirs.n_faces(), "{}", path.display());
        assert_eq!(
            triangle_set(&ours),
            triangle_set(&theirs),
            "{}",
            path.display()
        );
    }
}

fn near(a: f64, b: f64, scale: f64) -> bool {
    // 1e-10 relative; the absolute floor (1e-12 of the operator's typical entry) only matters
    // for weights that vanish by cancellation (right angles), where both sides are round-off.
    (a - b).abs() <= 1e-10 * a.abs().max(b.abs()) + 1e-12 * scale
}

#[test]
fn cgal_cotangent_weights_and_vertex_areas_equal_ours() {
    let mut meshes = vec![
        ("icosphere".to_string(), primitives::icosphere(2.0, 3)),
        ("torus".to_string(), primitives::torus(30.0, 8.0, 48, 16)),
        ("grid".to_string(), primitives::grid(4.0, 2.0, 16, 8)),
    ];
    // Raw CAD tessellations: long, skinny, obtuse triangles.
    for p in fixtures("ply", 200)
        .into_iter()
        .filter(|p| p.to_string_lossy().contains(".raw."))
        .take(4)
    {
        meshes.push((p.display().to_string(), shape_terra::read_mesh(&p).unwrap()));
    }
    for (name, m) in &meshes {
        let xyz: Vec<f64> = m.positions.iter().flatten().copied().collect();
        let tri: Vec<u32> = m.triangles.iter().flatten().copied().collect();
        let cgal = bridge::cgal_operator(&xyz, &tri).unwrap_or_else(|e| panic!("{name}: {e}"));
        let mixed = Operator::new(m, &OperatorParams::default()).unwrap();
        let mut bp = OperatorParams::default();
        bp.mass = MassKind::Barycentric;
        let bary = Operator::new(m, &bp).unwrap();
        let w = mixed.stiffness.as_ref();
        let scale = cgal.weights.iter().map(|e| e.w.abs()).sum::<f64>() / cgal.weights.len() as f64;
        assert!(!cgal.weights.is_empty());
        for e in &cgal.weights {
            let (i, j) = (e.i as usize, e.j as usize);
            let ours_ij = w.get(i, j).copied().unwrap_or(0.0);
            let ours_ji = w.get(j, i).copied().unwrap_or(0.0);
            assert!(
                near(ours_ij, e.w, scale) && ours_ij == ours_ji,
                "{name}: W[{i},{j}] ours {ours_ij} CGAL {}",
                e.w
            );
        }
        let mut compared_voronoi = 0;
        for v in 0..m.n_vertices() {
            let b = bary.mass[v] * bary.area;
            assert!(
                near(b, cgal.barycentric[v], 0.0),
                "{name}: barycentric area of {v}: ours {b} CGAL {}",
                cgal.barycentric[v]
            );
            // CGAL 5.5's mixed_voronoi_area gives a non-obtuse corner of an obtuse triangle
            // half the triangle (Meyer et al. give it a quarter, as we do), so the mixed
            // areas are compared where every incident triangle is non-obtuse.
            if !cgal.obtuse[v] {
                let a = mixed.mass[v] * mixed.area;
                assert!(
                    near(a, cgal.mixed_voronoi[v], 0.0),
                    "{name}: mixed Voronoi area of {v}: ours {a} CGAL {}",
                    cgal.mixed_voronoi[v]
                );
                compared_voronoi += 1;
            }
        }
        eprintln!(
            "{name}: {} weights, {} barycentric and {compared_voronoi} mixed Voronoi areas equal CGAL's",
            cgal.weights.len(),
            m.n_vertices()
        );
    }
}
