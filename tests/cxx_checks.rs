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
    /// Thresholds of CGAL's region growing (mesh units, degrees).
    struct CgalRegionParams {
        /// Least_squares_plane_fit_region: max distance of a triangle's vertices to the plane.
        plane_distance: f64,
        /// ... and max angle of its normal to the plane's.
        plane_angle_deg: f64,
        /// Least_squares_{cylinder,sphere}_fit_region: max distance of a triangle's centroid
        /// to the surface.
        curved_distance: f64,
        /// ... and max angle of its normal to the surface's.
        curved_angle_deg: f64,
        /// Largest cylinder or sphere radius accepted.
        max_radius: f64,
        /// Planar regions of at least this area are left out of the cylinder and sphere runs.
        min_plane_area: f64,
        /// Fewest triangles of a cylinder or sphere region (planes: 1).
        min_triangles: u32,
    }
    /// One region CGAL's region growing finds.
    struct CgalRegion {
        /// 0 plane, 1 cylinder, 2 sphere.
        kind: u8,
        /// Its triangles, ascending.
        triangles: Vec<u32>,
        /// Plane `[nx, ny, nz, d]`, cylinder `[px, py, pz, ax, ay, az, r]`, sphere
        /// `[cx, cy, cz, r]`.
        params: Vec<f64>,
    }
    unsafe extern "C++" {
        include!("shape-terra/cpp/cxx/checks.h");
        fn openmesh_read(path: &str) -> Result<MeshArrays>;
        fn cgal_operator(positions: &[f64], triangles: &[u32]) -> Result<CgalOperator>;
        fn cgal_regions(
            positions: &[f64],
            triangles: &[u32],
            params: &CgalRegionParams,
        ) -> Result<Vec<CgalRegion>>;
        fn cgal_cylinder_fit(
            positions: &[f64],
            triangles: &[u32],
            subset: &[u32],
        ) -> Result<Vec<f64>>;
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

/// How one of our faces compares with CGAL's best region of the same kind.
struct FaceMatch {
    /// Our face's index.
    face: usize,
    /// Our face's surface.
    surface: shape_terra::features::surfaces::Surface,
    /// Our face's share of the part's area.
    share: f64,
    /// Area-weighted IoU of our face's triangles and the best region's (0 when none).
    iou: f64,
    /// Angle between our normal (plane) or axis (cylinder) and the region's, degrees.
    angle_deg: f64,
    /// The region's radius (cylinder, sphere).
    cgal_radius: f64,
    /// Cylinders: CGAL's cylinder fit to our face's own triangles, axis angle to ours (degrees)
    /// and radius.
    own_fit: (f64, f64),
}

/// One fixture's comparison.
struct Agreement {
    name: String,
    /// Our faces with a surface over `MIN_SHARE` of the area, by kind (plane, cylinder, sphere).
    ours: [usize; 3],
    /// CGAL's regions over `MIN_SHARE` of the area, by kind.
    theirs: [usize; 3],
    matches: Vec<FaceMatch>,
}

/// Faces and regions under this share of the part's area are left out.
const MIN_SHARE: f64 = 0.01;

fn area_of(m: &Mesh, t: &[u32]) -> f64 {
    t.iter().map(|&f| m.face_area(f as usize)).sum()
}

fn area_iou(m: &Mesh, a: &[u32], b: &[u32]) -> f64 {
    let sb: std::collections::BTreeSet<u32> = b.iter().copied().collect();
    let inter: Vec<u32> = a.iter().copied().filter(|f| sb.contains(f)).collect();
    let i = area_of(m, &inter);
    i / (area_of(m, a) + area_of(m, b) - i)
}

fn angle_deg(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let nb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
    (d / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
}

fn compare_with_cgal(name: &str, m: &Mesh, params: &bridge::CgalRegionParams) -> Agreement {
    use shape_terra::features::{FeatureParams, patches::Patches, surfaces::Surface};
    let fp = FeatureParams::default();
    let ours = Patches::new(m, fp.smooth_angle_deg, fp.planar_tolerance_deg);
    let xyz: Vec<f64> = m.positions.iter().flatten().copied().collect();
    let tri: Vec<u32> = m.triangles.iter().flatten().copied().collect();
    let regions =
        bridge::cgal_regions(&xyz, &tri, params).unwrap_or_else(|e| panic!("{name}: {e}"));
    let total = m.area();
    let mut a = Agreement {
        name: name.to_string(),
        ours: [0; 3],
        theirs: [0; 3],
        matches: Vec::new(),
    };
    for r in &regions {
        if area_of(m, &r.triangles) >= MIN_SHARE * total {
            a.theirs[r.kind as usize] += 1;
        }
    }
    for (face, p) in ours.patches.iter().enumerate() {
        let Some(surface) = p.surface else { continue };
        if p.area < MIN_SHARE * total {
            continue;
        }
        let kind = match surface {
            Surface::Plane { .. } => 0u8,
            Surface::Cylinder { .. } => 1,
            Surface::Sphere { .. } => 2,
            // The bridge's region growing fits planes, cylinders and spheres: our cone faces
            // (the cone parts' hosts) have no CGAL counterpart to compare with.
            Surface::Cone { .. } => continue,
        };
        a.ours[kind as usize] += 1;
        let best = regions
            .iter()
            .filter(|r| r.kind == kind)
            .map(|r| (area_iou(m, &p.triangles, &r.triangles), r))
            .max_by(|x, y| x.0.total_cmp(&y.0));
        let mut fm = FaceMatch {
            face,
            surface,
            share: p.area / total,
            iou: 0.0,
            angle_deg: f64::NAN,
            cgal_radius: f64::NAN,
            own_fit: (f64::NAN, f64::NAN),
        };
        if let Surface::Cylinder { axis, .. } = surface {
            let q = bridge::cgal_cylinder_fit(&xyz, &tri, &p.triangles).unwrap();
            if q.len() == 7 {
                let t = angle_deg(axis, [q[3], q[4], q[5]]);
                fm.own_fit = (t.min(180.0 - t), q[6]);
            }
        }
        if let Some((iou, r)) = best {
            fm.iou = iou;
            let q = &r.params;
            match surface {
                Surface::Plane { normal, .. } => {
                    fm.angle_deg = angle_deg(normal, [q[0], q[1], q[2]])
                }
                Surface::Cylinder { axis, .. } => {
                    let t = angle_deg(axis, [q[3], q[4], q[5]]);
                    fm.angle_deg = t.min(180.0 - t);
                    fm.cgal_radius = q[6];
                }
                Surface::Sphere { .. } => {
                    fm.angle_deg = 0.0;
                    fm.cgal_radius = q[3];
                }
                Surface::Cone { .. } => unreachable!("cone faces are skipped above"),
            }
        }
        a.matches.push(fm);
    }
    a
}

/// Whether CGAL has a region that agrees with our face: covers most of it and fits the same
/// primitive (planes and spheres; see [`cgal_region_growing_agrees_with_our_faces`]).
fn agrees(f: &FaceMatch) -> bool {
    let radius = f.surface.radius().unwrap_or(f64::NAN);
    match f.surface.name() {
        "plane" => f.iou >= PLANE_MIN_IOU && f.angle_deg <= PLANE_MAX_DEG,
        _ => {
            f.iou >= CURVED_MIN_IOU
                && f.angle_deg <= CYLINDER_MAX_DEG
                && (f.cgal_radius - radius).abs() <= SPHERE_MAX_RADIUS * radius
        }
    }
}

/// Whether CGAL's cylinder fit to our cylinder face's own triangles gives our cylinder.
fn own_fit_agrees(f: &FaceMatch) -> bool {
    let radius = f.surface.radius().unwrap_or(f64::NAN);
    f.own_fit.0 <= CYLINDER_MAX_DEG && (f.own_fit.1 - radius).abs() <= CYLINDER_MAX_RADIUS * radius
}

const PLANE_MIN_IOU: f64 = 0.85;
const PLANE_MAX_DEG: f64 = 1.0;
const CURVED_MIN_IOU: f64 = 0.75;
const SPHERE_MAX_RADIUS: f64 = 0.01;
const CYLINDER_MAX_DEG: f64 = 4.0;
const CYLINDER_MAX_RADIUS: f64 = 0.05;

/// The fixtures compared: block_top's raw and noisy meshes, curved's raw, uniform2 and noisy.
fn segmentation_fixtures() -> Vec<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    let mut files: Vec<PathBuf> = Vec::new();
    for (fam, suffixes) in [
        ("block_top", &[".raw.ply", ".noisy.ply"][..]),
        ("curved", &[".raw.ply", ".uniform2.ply", ".noisy.ply"][..]),
    ] {
        let mut v: Vec<PathBuf> = std::fs::read_dir(root.join(fam))
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .filter(|p| suffixes.iter().any(|s| p.to_string_lossy().ends_with(s)))
            .collect();
        v.sort();
        files.extend(v);
    }
    files
}

/// CGAL's thresholds for a fixture (mm): noise-free meshes (raw CAD tessellations, uniform2
/// remeshes) get tight ones, so that the 2 mm facets of an r 14 shaft (chord sag 0.036 mm, 8
/// degrees apart) are not read as planes; the noisy meshes (sigma 0.05 mm) 3 sigma.
fn cgal_params(path: &Path, m: &Mesh) -> bridge::CgalRegionParams {
    let noisy = path.to_string_lossy().contains(".noisy.");
    let b = m.bbox().unwrap();
    let diag = (0..3)
        .map(|k| (b.max[k] - b.min[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    bridge::CgalRegionParams {
        plane_distance: if noisy { 0.15 } else { 0.02 },
        plane_angle_deg: if noisy { 10.0 } else { 5.0 },
        curved_distance: if noisy { 0.2 } else { 0.05 },
        curved_angle_deg: if noisy { 15.0 } else { 10.0 },
        max_radius: diag,
        min_plane_area: 0.015 * m.area(),
        min_triangles: 6,
    }
}

fn run_segmentation_comparison() -> Vec<Agreement> {
    let filter = std::env::var("CGAL_FIXTURES").unwrap_or_default();
    let mut out = Vec::new();
    eprintln!(
        "| fixture | our faces P/C/S | CGAL regions P/C/S | matched | worst plane IoU | worst normal deg | curved: IoU, axis deg, radius ours/CGAL |"
    );
    eprintln!("|---|---|---|---|---|---|---|");
    for path in segmentation_fixtures()
        .iter()
        .filter(|p| p.to_string_lossy().contains(&filter))
    {
        let m = shape_terra::read_mesh(path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let a = compare_with_cgal(&name, &m, &cgal_params(path, &m));
        let planes: Vec<&FaceMatch> = a
            .matches
            .iter()
            .filter(|f| f.surface.name() == "plane")
            .collect();
        let worst_iou = planes.iter().map(|f| f.iou).fold(f64::INFINITY, f64::min);
        let worst_deg = planes.iter().map(|f| f.angle_deg).fold(0.0, f64::max);
        let curved: Vec<String> = a
            .matches
            .iter()
            .filter(|f| f.surface.name() != "plane")
            .map(|f| {
                format!(
                    "{} {:.0}%: {:.2}, {:.1}, {:.2}/{:.2} (fit to ours {:.1}, {:.2})",
                    &f.surface.name()[..3],
                    100.0 * f.share,
                    f.iou,
                    f.angle_deg,
                    f.surface.radius().unwrap_or(0.0),
                    f.cgal_radius,
                    f.own_fit.0,
                    f.own_fit.1
                )
            })
            .collect();
        let matched = a.matches.iter().filter(|f| agrees(f)).count();
        eprintln!(
            "| {} | {}/{}/{} | {}/{}/{} | {matched}/{} | {worst_iou:.3} | {worst_deg:.2} | {} |",
            a.name,
            a.ours[0],
            a.ours[1],
            a.ours[2],
            a.theirs[0],
            a.theirs[1],
            a.theirs[2],
            a.matches.len(),
            curved.join("; ")
        );
        out.push(a);
    }
    out
}

/// Our faces against CGAL 5.5's Shape_detection region growing (`cgal_regions`) on 56 meshes:
/// block_top's raw and noisy, curved's raw, uniform2 and noisy (the cone parts' cone faces,
/// which the bridge cannot grow, left out; their planar end faces compared). Faces and
/// regions under 1% of the part's area are left out; IoU is over the triangles, weighted by
/// area. Measured (the
/// table this test prints) and asserted:
/// - every planar face of ours has a CGAL plane region with IoU >= 0.85 (measured worst 0.876,
///   a pocket floor of a noisy mesh, where CGAL's 3-sigma vertex distance drops triangles; 0.918
///   elsewhere, 1.000 on every raw mesh) and a normal within 1 degree (worst 0.40);
/// - every sphere face of ours that a CGAL sphere region covers with IoU >= 0.75 has its radius
///   within 1% (worst 0.5%; IoU 0.76 to 0.96), and each of the 6 dome meshes has one;
/// - cylinders: CGAL's grown cylinder regions cover none of our cylinder faces (IoU <= 0.50,
///   most under 0.2: its region grows from a fit that pairs consecutive normals and stops
///   short), so they are only printed; what is asserted is that CGAL's own cylinder fit
///   (`cgal_cylinder_fit`) to each of our cylinder faces' triangles gives our axis within 4
///   degrees and radius within 5% for at least 90% of them (measured: all but one, a 3.5 mm
///   hole of a uniform2 mesh that CGAL fits at 4.19).
#[test]
fn cgal_region_growing_agrees_with_our_faces() {
    let all = run_segmentation_comparison();
    let filtered = std::env::var("CGAL_FIXTURES").is_ok_and(|f| !f.is_empty());
    let mut domes = 0;
    let (mut cylinders, mut cylinders_fitted) = (0, 0);
    for a in &all {
        let mut dome = false;
        for f in &a.matches {
            match f.surface.name() {
                "plane" => assert!(
                    agrees(f),
                    "{}: planar face {} ({:.1}% of the area): best CGAL plane IoU {:.3}, normal {:.2} deg",
                    a.name,
                    f.face,
                    100.0 * f.share,
                    f.iou,
                    f.angle_deg
                ),
                "sphere" if f.iou >= CURVED_MIN_IOU => {
                    assert!(
                        agrees(f),
                        "{}: sphere face {}: CGAL radius {}",
                        a.name,
                        f.face,
                        f.cgal_radius
                    );
                    dome = true;
                }
                "cylinder" => {
                    cylinders += 1;
                    if own_fit_agrees(f) {
                        cylinders_fitted += 1;
                    } else {
                        eprintln!(
                            "{}: CGAL fits cylinder face {} (r {:.2}) at r {:.2}, axis {:.1} deg off",
                            a.name,
                            f.face,
                            f.surface.radius().unwrap_or(0.0),
                            f.own_fit.1,
                            f.own_fit.0
                        );
                    }
                }
                _ => {}
            }
        }
        domes += dome as usize;
    }
    if !filtered {
        assert_eq!(all.len(), 56);
        assert_eq!(domes, 6, "dome meshes with a CGAL sphere on our dome");
        assert!(
            cylinders_fitted as f64 >= 0.9 * cylinders as f64,
            "CGAL's fit agrees on {cylinders_fitted} of our {cylinders} cylinder faces"
        );
    }
}
