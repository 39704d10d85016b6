//! The C ABI (`src/ffi`), first from Rust, then through the C and C++ programs of `cpp/`,
//! compiled here with the `cc` crate against the library that `cargo test` just built:
//! - `cpp/c_error_test.c`, every error path, run plainly and under valgrind;
//! - `cpp/harness.cpp`, which reads meshes with OpenMesh and must give the same report as the
//!   library's own `recognize_file` and as `shape-terra recognize`, on generated meshes and on
//!   the fixtures.
//!
//! Needs a C/C++ compiler, libopenmesh-dev, pkg-config and valgrind; set
//! `SHAPE_TERRA_SKIP_CPP=1` to skip the compiled programs on a machine without them (CI never
//! sets it). `SHAPE_TERRA_HARNESS_ALL=1` compares the harness on every fixture instead of the
//! CAD tessellations (`.raw.`, `.scad.`) only.

use crate::support::{write_obj, write_off};
use serde_json::Value;
use shape_terra::ffi::*;
use shape_terra::mesh::{Mesh, primitives};
use shape_terra::pipeline::{Params, Silent, recognize_file};
use shape_terra::report::Report;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::ptr;
use std::sync::OnceLock;

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("ffi")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `a == b` up to one unit in the last place: serde_json (without its `float_roundtrip`
/// feature) may parse a number one ulp off the value it printed.
fn same_f64(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 2.0 * f64::EPSILON * a.abs().max(b.abs())
}

fn same3(a: [f64; 3], b: [f64; 3]) -> bool {
    (0..3).all(|k| same_f64(a[k], b[k]))
}

fn last_error() -> String {
    unsafe { CStr::from_ptr(st_last_error()) }
        .to_string_lossy()
        .into_owned()
}

/// The report as JSON with what legitimately differs between two runs removed: wall times, and
/// the path (empty for a mesh passed as arrays).
fn comparable(json: &str) -> Value {
    let mut v: Value = serde_json::from_str(json).expect("a report is JSON");
    let o = v.as_object_mut().unwrap();
    o.remove("timings_ms");
    o["input"]["path"] = Value::String(String::new());
    v
}

/// A mesh with every coordinate exactly representable in single precision, so that OpenMesh
/// (whose readers parse floats) and our readers see the same numbers.
fn f32_exact(mut m: Mesh) -> Mesh {
    for p in &mut m.positions {
        for c in p.iter_mut() {
            *c = *c as f32 as f64;
        }
    }
    m
}

/// Small CAD tessellations from the fixtures (PLY and STL) that exercise feature recognition.
fn small_fixtures() -> Vec<PathBuf> {
    let mut out = Vec::new();
    let all = std::env::var_os("SHAPE_TERRA_HARNESS_ALL").is_some();
    let root = manifest().join("fixtures");
    let Ok(families) = std::fs::read_dir(&root) else {
        return out;
    };
    for fam in families.flatten() {
        let Ok(files) = std::fs::read_dir(fam.path()) else {
            continue;
        };
        for f in files.flatten() {
            let name = f.file_name().to_string_lossy().into_owned();
            let mesh = name.ends_with(".ply") || name.ends_with(".stl");
            if mesh && (all || name.contains(".raw.") || name.contains(".scad.")) {
                out.push(f.path());
            }
        }
    }
    out.sort();
    out
}

/// Parameters the tests run with: the defaults, except fewer eigenpairs so that the comparisons
/// stay quick (the comparisons are between implementations, not against truth).
fn test_params() -> Params {
    let mut p = Params::default();
    p.spectrum.k = 40;
    // Not the default, so that every path (C setter, harness flag, CLI flag) must carry it.
    p.spectrum.tol = 1e-7;
    p
}

unsafe fn c_params(p: &Params) -> *mut st_params {
    let c = st_params_default();
    assert!(!c.is_null());
    unsafe {
        assert_eq!(st_params_set_eigenpairs(c, p.spectrum.k), st_status::ST_OK);
        assert_eq!(st_params_set_seed(c, p.spectrum.seed), st_status::ST_OK);
        assert_eq!(st_params_set_eigen_tol(c, p.spectrum.tol), st_status::ST_OK);
    }
    c
}

/// The positions and triangles of `mesh` as the flat arrays of `st_mesh_from_arrays`.
fn flat_arrays(mesh: &Mesh) -> (Vec<f64>, Vec<u32>) {
    (
        mesh.positions.iter().flatten().copied().collect(),
        mesh.triangles.iter().flatten().copied().collect(),
    )
}

/// `mesh` through `st_mesh_from_arrays` (which must accept it); free it with `st_mesh_free`.
fn c_mesh(mesh: &Mesh) -> *mut st_mesh {
    let (xyz, tri) = flat_arrays(mesh);
    let mut m = ptr::null_mut();
    unsafe {
        assert_eq!(
            st_mesh_from_arrays(
                xyz.as_ptr(),
                mesh.n_vertices(),
                tri.as_ptr(),
                mesh.n_faces(),
                &mut m
            ),
            st_status::ST_OK,
            "{}",
            last_error()
        );
    }
    m
}

/// Reads `path` through the C ABI and recognizes it; returns the report handle.
fn c_recognize(path: &Path, p: &Params) -> *mut st_report {
    let cpath = CString::new(path.to_str().unwrap()).unwrap();
    let mut m = ptr::null_mut();
    let mut r = ptr::null_mut();
    unsafe {
        assert_eq!(
            st_mesh_read(cpath.as_ptr(), &mut m),
            st_status::ST_OK,
            "{}",
            last_error()
        );
        let cp = c_params(p);
        let s = st_recognize(m, cp, None, ptr::null_mut(), &mut r);
        assert_eq!(s, st_status::ST_OK, "{}: {}", path.display(), last_error());
        st_params_free(cp);
        st_mesh_free(m);
    }
    r
}

#[test]
fn every_accessor_agrees_with_the_json_of_the_same_report() {
    let files = small_fixtures();
    assert!(!files.is_empty(), "fixtures/ holds no mesh");
    let mut features_seen = 0;
    // Features on a cone host (the curved family's cone parts), whose apex and half-angle the
    // accessors give.
    let mut cones = 0;
    for path in files
        .iter()
        .filter(|p| p.to_string_lossy().contains(".raw."))
    {
        let r = c_recognize(path, &test_params());
        unsafe {
            let json = CStr::from_ptr(st_report_json(r)).to_str().unwrap();
            let report: Report = serde_json::from_str(json).unwrap();
            let n = st_report_feature_count(r);
            assert_eq!(n, report.features.len());
            features_seen += n;
            let mut labels = ptr::null();
            let mut nl = 0;
            assert_eq!(st_report_labels(r, &mut labels, &mut nl), st_status::ST_OK);
            assert_eq!(nl, report.input.vertices);
            assert_eq!(st_report_input_vertex_count(r), nl);
            let labels = std::slice::from_raw_parts(labels, nl);
            let mut expected = vec![-1i32; nl];
            for (i, f) in report.features.iter().enumerate() {
                assert_eq!(f.id, i);
                let mut kind = st_feature_kind::ST_FEATURE_OTHER;
                assert_eq!(st_report_feature_kind(r, i, &mut kind), st_status::ST_OK);
                let name = CStr::from_ptr(st_report_feature_kind_name(r, i));
                assert_eq!(name.to_str().unwrap(), f.kind.as_str());
                let want = match f.kind.as_str() {
                    "protrusion" => st_feature_kind::ST_FEATURE_PROTRUSION,
                    "pocket" => st_feature_kind::ST_FEATURE_POCKET,
                    "chamfer" => st_feature_kind::ST_FEATURE_CHAMFER,
                    "fillet" => st_feature_kind::ST_FEATURE_FILLET,
                    _ => st_feature_kind::ST_FEATURE_OTHER,
                };
                assert_eq!(kind, want);
                let mut through = !f.through;
                assert_eq!(
                    st_report_feature_through(r, i, &mut through),
                    st_status::ST_OK
                );
                assert_eq!(through, f.through);
                let mut d = [f64::NAN; 3];
                assert_eq!(
                    st_report_feature_direction(r, i, d.as_mut_ptr()),
                    st_status::ST_OK
                );
                assert!(same3(d, f.direction), "{d:?} vs {:?}", f.direction);
                assert_eq!(
                    st_report_feature_centroid(r, i, d.as_mut_ptr()),
                    st_status::ST_OK
                );
                assert!(same3(d, f.centroid), "{d:?} vs {:?}", f.centroid);
                assert_eq!(
                    st_report_feature_base_point(r, i, d.as_mut_ptr()),
                    st_status::ST_OK
                );
                assert!(same3(d, f.base_point), "{d:?} vs {:?}", f.base_point);
                let mut x = f64::NAN;
                assert_eq!(st_report_feature_height(r, i, &mut x), st_status::ST_OK);
                assert!(same_f64(x, f.height), "{x} vs {}", f.height);
                assert_eq!(st_report_feature_area(r, i, &mut x), st_status::ST_OK);
                assert!(
                    same_f64(x, f.cross_section.area),
                    "{x} vs {}",
                    f.cross_section.area
                );
                assert_eq!(st_report_feature_confidence(r, i, &mut x), st_status::ST_OK);
                assert!(same_f64(x, f.confidence), "{x} vs {}", f.confidence);
                let shape = CStr::from_ptr(st_report_feature_shape(r, i));
                assert_eq!(shape.to_str().unwrap(), f.cross_section.shape);
                let mut count = usize::MAX;
                assert_eq!(
                    st_report_feature_vertex_count(r, i, &mut count),
                    st_status::ST_OK
                );
                assert_eq!(count, f.vertices.len());
                let mut v = ptr::null();
                assert_eq!(
                    st_report_feature_vertices(r, i, &mut v, &mut count),
                    st_status::ST_OK
                );
                assert_eq!(std::slice::from_raw_parts(v, count), &f.vertices[..]);
                // The optional fields of report-v1.
                let host = CStr::from_ptr(st_report_feature_host_shape(r, i));
                assert_eq!(
                    host.to_str().unwrap(),
                    f.host.as_ref().map_or("", |h| h.shape.as_str())
                );
                let mut known = false;
                let mut axis = [f64::NAN; 3];
                assert_eq!(
                    st_report_feature_host_axis(r, i, axis.as_mut_ptr(), &mut known),
                    st_status::ST_OK
                );
                let want = f.host.as_ref().and_then(|h| h.axis);
                assert_eq!(known, want.is_some());
                assert!(
                    same3(axis, want.unwrap_or([0.0; 3])),
                    "{axis:?} vs {want:?}"
                );
                assert_eq!(
                    st_report_feature_host_radius(r, i, &mut x, &mut known),
                    st_status::ST_OK
                );
                let want = f.host.as_ref().and_then(|h| h.radius);
                assert_eq!(known, want.is_some());
                assert!(same_f64(x, want.unwrap_or(0.0)), "{x} vs {want:?}");
                assert_eq!(
                    st_report_feature_host_apex(r, i, axis.as_mut_ptr(), &mut known),
                    st_status::ST_OK
                );
                // The JSON's host has no apex or half-angle (report-v1 gives `host` its
                // shape, axis and radius only): they are checked against those instead. The
                // base point lies on the cone, at the JSON's radius from the axis through the
                // apex, and at the half-angle seen from the apex.
                let cone = f.host.as_ref().filter(|h| h.shape == "cone");
                assert_eq!(known, cone.is_some(), "{:?}", f.host);
                let apex = axis;
                let mut alpha = f64::NAN;
                let mut alpha_known = false;
                assert_eq!(
                    st_report_feature_host_half_angle(r, i, &mut alpha, &mut alpha_known),
                    st_status::ST_OK
                );
                assert_eq!(alpha_known, cone.is_some());
                if let Some(h) = cone {
                    let (a, radius) = (h.axis.unwrap(), h.radius.unwrap());
                    let v = [0, 1, 2].map(|k| f.base_point[k] - apex[k]);
                    let along = v[0] * a[0] + v[1] * a[1] + v[2] * a[2];
                    let off = [0, 1, 2].map(|k| v[k] - along * a[k]);
                    let radial = (off[0] * off[0] + off[1] * off[1] + off[2] * off[2]).sqrt();
                    assert!(along > 0.0, "apex {apex:?} behind {:?}", f.base_point);
                    assert!(
                        (radial - radius).abs() < 1e-6 * radius,
                        "{radial} vs {radius}"
                    );
                    let seen = radial.atan2(along).to_degrees();
                    assert!((seen - alpha).abs() < 1e-6, "{seen} vs {alpha}");
                } else {
                    assert_eq!((apex, alpha), ([0.0; 3], 0.0));
                }
                cones += usize::from(cone.is_some());
                let mut parent = i64::MIN;
                assert_eq!(
                    st_report_feature_parent(r, i, &mut parent),
                    st_status::ST_OK
                );
                assert_eq!(parent, f.parent.map_or(-1, |p| p as i64));
                let mut known = false;
                assert_eq!(
                    st_report_feature_draft(r, i, &mut x, &mut known),
                    st_status::ST_OK
                );
                assert_eq!(known, f.draft_deg.is_some());
                assert!(
                    f.draft_deg.is_none_or(|d| same_f64(x, d)),
                    "{x} vs {:?}",
                    f.draft_deg
                );
                let blends = f.blends.clone().unwrap_or_default();
                assert_eq!(
                    st_report_feature_blend_count(r, i, &mut count),
                    st_status::ST_OK
                );
                assert_eq!(count, blends.len());
                for (k, b) in blends.iter().enumerate() {
                    let (mut e, mut kd) =
                        (st_blend_edge::ST_BLEND_BASE, st_blend_kind::ST_BLEND_FILLET);
                    assert_eq!(
                        st_report_feature_blend(r, i, k, &mut e, &mut kd, &mut x),
                        st_status::ST_OK
                    );
                    assert!(same_f64(x, b.size), "{x} vs {}", b.size);
                    assert_eq!(
                        format!("{e:?}").to_lowercase(),
                        format!("st_blend_{:?}", b.edge).to_lowercase()
                    );
                    assert_eq!(
                        format!("{kd:?}").to_lowercase(),
                        format!("st_blend_{:?}", b.kind).to_lowercase()
                    );
                }
                machining_fields_agree(r, i, f);
                for &v in &f.vertices {
                    if expected[v as usize] < 0 {
                        expected[v as usize] = i as i32;
                    }
                }
            }
            assert_eq!(labels, &expected[..], "{}", path.display());
            let mut nw = usize::MAX;
            assert_eq!(st_report_warning_count(r, &mut nw), st_status::ST_OK);
            assert_eq!(nw, report.warnings.len());
            for (k, w) in report.warnings.iter().enumerate() {
                assert_eq!(CStr::from_ptr(st_report_warning(r, k)).to_str().unwrap(), w);
            }
            assert!(st_report_warning(r, nw).is_null());
            base_and_patterns_agree(r, &report);
            // Leftover vertices lie on no feature.
            assert!(report.leftover.iter().all(|&v| labels[v as usize] < 0));
            // One past the end is refused.
            let mut kind = st_feature_kind::ST_FEATURE_OTHER;
            assert_eq!(
                st_report_feature_kind(r, n, &mut kind),
                st_status::ST_ERR_INVALID_ARGUMENT
            );
            assert!(last_error().contains(&format!("feature {n} does not exist")));
            st_report_free(r);
        }
    }
    assert!(
        features_seen > 0,
        "no fixture gave a feature: the accessors were never exercised"
    );
    assert!(
        cones >= 3,
        "{cones} features on cones: the cone accessors were hardly exercised"
    );
}

/// The text of a string accessor, `None` for NULL.
unsafe fn c_str_opt(p: *const c_char) -> Option<String> {
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string())
}

/// The report's string of a value as the JSON writes it (`"counterbore"`, `"extrusion"`).
fn json_name<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_value(v)
        .unwrap()
        .as_str()
        .unwrap()
        .to_string()
}

/// The accessors of report-v1's machining fields of feature `i` against the JSON's `f`: what
/// the JSON gives they give, what it lacks they answer as absent. (Their values with every
/// field set are the unit tests' of `src/ffi/report.rs`.)
unsafe fn machining_fields_agree(r: *const st_report, i: usize, f: &shape_terra::report::Feature) {
    unsafe {
        let (mut class, mut known) = (st_feature_class::ST_CLASS_OTHER, false);
        assert_eq!(
            st_report_feature_class(r, i, &mut class, &mut known),
            st_status::ST_OK
        );
        assert_eq!(known, f.class.is_some());
        assert_eq!(
            c_str_opt(st_report_feature_class_name(r, i)).as_deref(),
            f.class.map(|c| c.as_str())
        );
        if let Some(c) = f.class {
            assert_eq!(
                format!("{class:?}"),
                format!("ST_CLASS_{}", c.as_str().to_uppercase())
            );
        }
        let mut ends = u32::MAX;
        assert_eq!(
            st_report_feature_open_ends(r, i, &mut ends, &mut known),
            st_status::ST_OK
        );
        assert_eq!(known.then_some(ends), f.open_ends.map(u32::from));
        let (mut t, mut b) = (st_hole_type::ST_HOLE_SIMPLE, st_hole_bottom::ST_BOTTOM_FLAT);
        let (mut d, mut h) = (f64::NAN, f64::NAN);
        assert_eq!(
            st_report_feature_hole(r, i, &mut t, &mut b, &mut d, &mut h, &mut known),
            st_status::ST_OK
        );
        assert_eq!(known, f.hole.is_some());
        assert_eq!(
            c_str_opt(st_report_feature_hole_type_name(r, i)),
            f.hole.as_ref().map(|h| json_name(&h.hole_type))
        );
        assert_eq!(
            c_str_opt(st_report_feature_hole_standard(r, i)),
            f.hole.as_ref().and_then(|h| h.standard.clone())
        );
        if let Some(hole) = &f.hole {
            assert!(same_f64(d, hole.diameter) && same_f64(h, hole.depth));
            assert_eq!(
                format!("{t:?}"),
                format!("ST_HOLE_{}", json_name(&hole.hole_type).to_uppercase())
            );
            assert_eq!(
                format!("{b:?}"),
                format!("ST_BOTTOM_{}", json_name(&hole.bottom).to_uppercase())
            );
        }
        let hole = f.hole.as_ref();
        assert_eq!(
            st_report_feature_hole_tip_angle(r, i, &mut d, &mut known),
            st_status::ST_OK
        );
        let want = hole.and_then(|h| h.tip_angle_deg);
        assert_eq!(known, want.is_some());
        assert!(same_f64(d, want.unwrap_or(0.0)));
        assert_eq!(
            st_report_feature_hole_counterbore(r, i, &mut d, &mut h, &mut known),
            st_status::ST_OK
        );
        let want = hole.and_then(|h| h.counterbore);
        assert_eq!(known, want.is_some());
        assert!(want.is_none_or(|c| same_f64(d, c.diameter) && same_f64(h, c.depth)));
        assert_eq!(
            st_report_feature_hole_countersink(r, i, &mut d, &mut h, &mut known),
            st_status::ST_OK
        );
        let want = hole.and_then(|h| h.countersink);
        assert_eq!(known, want.is_some());
        assert!(want.is_none_or(|c| same_f64(d, c.diameter) && same_f64(h, c.angle_deg)));
        let mut a = f64::NAN;
        assert_eq!(
            st_report_feature_edge_blend(r, i, &mut d, &mut h, &mut a, &mut known),
            st_status::ST_OK
        );
        assert_eq!(known, f.blend.is_some());
        assert!(f.blend.is_none_or(|e| same_f64(d, e.size)
            && same_f64(h, e.length)
            && same_f64(a, e.angle_deg)));
        for (role, want) in [
            st_triangle_role::ST_ROLE_WALL,
            st_triangle_role::ST_ROLE_FLOOR,
            st_triangle_role::ST_ROLE_CAP,
            st_triangle_role::ST_ROLE_BLEND,
        ]
        .into_iter()
        .zip(f.triangles.as_ref().map_or([None; 4], |t| {
            [&t.wall, &t.floor, &t.cap, &t.blend].map(|v| Some(v.as_slice()))
        })) {
            let (mut p, mut n) = (ptr::null(), usize::MAX);
            assert_eq!(
                st_report_feature_triangles(r, i, role as i32, &mut p, &mut n),
                st_status::ST_OK
            );
            let got = (!p.is_null()).then(|| std::slice::from_raw_parts(p, n));
            assert_eq!(got, want, "{role:?}");
            let mut count = usize::MAX;
            assert_eq!(
                st_report_feature_triangle_count(r, i, role as i32, &mut count),
                st_status::ST_OK
            );
            assert_eq!(count, want.map_or(0, <[u32]>::len));
        }
    }
}

/// The accessors of the report's base and patterns against the JSON's.
unsafe fn base_and_patterns_agree(r: *const st_report, report: &Report) {
    unsafe {
        let mut kind = st_base_kind::ST_BASE_OTHER;
        let (mut d, mut h, mut known) = ([f64::NAN; 3], f64::NAN, false);
        assert_eq!(
            st_report_base(r, &mut kind, d.as_mut_ptr(), &mut h, &mut known),
            st_status::ST_OK
        );
        let base = report.base.as_ref();
        assert_eq!(known, base.is_some());
        assert_eq!(
            c_str_opt(st_report_base_kind_name(r)),
            base.map(|b| json_name(&b.kind))
        );
        assert_eq!(
            c_str_opt(st_report_base_shape(r)),
            base.map(|b| b.cross_section.shape.clone())
        );
        if let Some(b) = base {
            assert!(same3(d, b.direction) && same_f64(h, b.height));
            assert_eq!(
                format!("{kind:?}"),
                format!("ST_BASE_{}", json_name(&b.kind).to_uppercase())
            );
        }
        for (role, want) in [
            (
                st_base_role::ST_BASE_SIDE,
                base.map(|b| &b.triangles.side[..]),
            ),
            (
                st_base_role::ST_BASE_END,
                base.map(|b| &b.triangles.end[..]),
            ),
        ] {
            let (mut p, mut n) = (ptr::null(), usize::MAX);
            assert_eq!(
                st_report_base_triangles(r, role as i32, &mut p, &mut n),
                st_status::ST_OK
            );
            let got = (!p.is_null()).then(|| std::slice::from_raw_parts(p, n));
            assert_eq!(got, want, "{role:?}");
        }
        let mut n = usize::MAX;
        assert_eq!(st_report_pattern_count(r, &mut n), st_status::ST_OK);
        assert_eq!(n, report.patterns.len());
        for (k, pat) in report.patterns.iter().enumerate() {
            assert_eq!(
                c_str_opt(st_report_pattern_kind(r, k)).as_deref(),
                Some(pat.kind.as_str())
            );
            let (mut p, mut count) = (ptr::null(), usize::MAX);
            assert_eq!(
                st_report_pattern_features(r, k, &mut p, &mut n, &mut count),
                st_status::ST_OK
            );
            assert_eq!(std::slice::from_raw_parts(p, n), &pat.features[..]);
            assert_eq!(count, pat.count);
        }
        assert!(st_report_pattern_kind(r, report.patterns.len()).is_null());
    }
}

#[test]
fn the_abi_gives_the_report_of_recognize_file_and_from_arrays_the_same() {
    for path in small_fixtures().iter().take(6) {
        let p = test_params();
        let r = c_recognize(path, &p);
        let ours = unsafe { CStr::from_ptr(st_report_json(r)) }
            .to_str()
            .unwrap()
            .to_string();
        let direct = recognize_file(path, &p, &mut Silent).unwrap();
        let mut a: Value = serde_json::from_str(&ours).unwrap();
        let mut b: Value = serde_json::from_str(&direct.to_json()).unwrap();
        a.as_object_mut().unwrap().remove("timings_ms");
        b.as_object_mut().unwrap().remove("timings_ms");
        assert_eq!(a, b, "{}", path.display());
        // The same mesh passed as arrays: same report but for the (empty) path.
        let mesh = shape_terra::read_mesh(path).unwrap();
        let (xyz, tri) = flat_arrays(&mesh);
        unsafe {
            let m = c_mesh(&mesh);
            assert_eq!(st_mesh_vertex_count(m), mesh.n_vertices());
            assert_eq!(st_mesh_triangle_count(m), mesh.n_faces());
            assert_eq!(
                std::slice::from_raw_parts(st_mesh_positions(m), xyz.len()),
                &xyz[..]
            );
            assert_eq!(
                std::slice::from_raw_parts(st_mesh_triangles(m), tri.len()),
                &tri[..]
            );
            let cp = c_params(&p);
            let mut r2 = ptr::null_mut();
            assert_eq!(
                st_recognize(m, cp, None, ptr::null_mut(), &mut r2),
                st_status::ST_OK
            );
            let from_arrays = CStr::from_ptr(st_report_json(r2)).to_str().unwrap();
            assert_eq!(comparable(from_arrays), comparable(&ours));
            let v: Value = serde_json::from_str(from_arrays).unwrap();
            assert_eq!(v["input"]["path"], "");
            st_report_free(r2);
            st_params_free(cp);
            st_mesh_free(m);
            st_report_free(r);
        }
    }
}

#[test]
fn failures_map_to_their_status_with_a_message() {
    unsafe {
        let mut m: *mut st_mesh = ptr::dangling_mut();
        let missing = CString::new("/nonexistent/dir/part.stl").unwrap();
        assert_eq!(st_mesh_read(missing.as_ptr(), &mut m), st_status::ST_ERR_IO);
        assert!(m.is_null());
        assert!(last_error().contains("/nonexistent/dir/part.stl"));

        let bad = scratch("statuses").join("bad.off");
        std::fs::write(&bad, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1\n").unwrap();
        let bad = CString::new(bad.to_str().unwrap()).unwrap();
        assert_eq!(st_mesh_read(bad.as_ptr(), &mut m), st_status::ST_ERR_PARSE);
        assert!(last_error().contains("bad.off"), "{}", last_error());

        let xyz = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, f64::NAN, 0.0];
        let tri = [0u32, 1, 2];
        assert_eq!(
            st_mesh_from_arrays(xyz.as_ptr(), 3, tri.as_ptr(), 1, &mut m),
            st_status::ST_ERR_INVALID_MESH
        );
        assert!(last_error().contains("vertex 2"), "{}", last_error());
        let xyz = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        let tri = [0u32, 1, 3];
        assert_eq!(
            st_mesh_from_arrays(xyz.as_ptr(), 3, tri.as_ptr(), 1, &mut m),
            st_status::ST_ERR_INVALID_MESH
        );
        assert!(
            last_error().contains("triangle 0 refers to vertex 3"),
            "{}",
            last_error()
        );
        assert!(m.is_null());

        // A rejected setter leaves the parameters as they were.
        let p = st_params_default();
        assert_eq!(st_params_set_eigenpairs(p, 7), st_status::ST_OK);
        assert_eq!(
            st_params_set_eigenpairs(p, 0),
            st_status::ST_ERR_INVALID_ARGUMENT
        );
        assert_eq!((*p).params().spectrum.k, 7);
        assert_eq!(
            st_params_set_time_range(p, 0.5, 0.1, 0.01),
            st_status::ST_ERR_INVALID_ARGUMENT
        );
        assert_eq!((*p).params().heat.t_min, 0.001);
        assert_eq!(st_params_set_edge_length(p, 2.5), st_status::ST_OK);
        assert_eq!((*p).params().refine.edge_length, Some(2.5));
        assert_eq!(st_params_set_edge_length(p, 0.0), st_status::ST_OK);
        assert_eq!((*p).params().refine.edge_length, None);
        let region = [3u32, 1, 2];
        assert_eq!(
            st_params_set_region(p, region.as_ptr(), 3),
            st_status::ST_OK
        );
        assert_eq!((*p).params().region.as_deref(), Some(&region[..]));
        st_params_free(p);

        // The parameters read back as JSON: the defaults are the library's own.
        let p = st_params_default();
        let read = |p: *const st_params| -> serde_json::Value {
            serde_json::from_str(CStr::from_ptr(st_params_json(p)).to_str().unwrap()).unwrap()
        };
        let defaults = read(p);
        assert_eq!(
            defaults,
            serde_json::Value::Object(Params::default().to_json())
        );
        // Every parameter can be set by name; a bad object changes nothing and names the culprit.
        let set = |p: *mut st_params, text: &str| {
            let c = CString::new(text).unwrap();
            st_params_set_json(p, c.as_ptr())
        };
        assert_eq!(
            set(
                p,
                r#"{"eigenpairs": 50, "refine": "never", "min_cold_fraction": 0.02}"#
            ),
            st_status::ST_OK
        );
        let now = read(p);
        assert_eq!(now["eigenpairs"], 50);
        assert_eq!(now["refine"], "never");
        assert_eq!(now["min_cold_fraction"], 0.02);
        assert_eq!(now["t_min"], defaults["t_min"]);
        assert_eq!((*p).params().filtering.min_cold_fraction, 0.02);
        for (bad, named) in [
            (r#"{"eigenpairs": 10, "mu": -1}"#, "mu"),
            (r#"{"no_such_knob": 1}"#, "no_such_knob"),
            (r#"{"eigenpairs": "many"}"#, "eigenpairs"),
            ("{not json", "not JSON"),
            ("[1]", "object"),
        ] {
            assert_eq!(set(p, bad), st_status::ST_ERR_INVALID_ARGUMENT, "{bad}");
            assert!(last_error().contains(named), "{bad}: {}", last_error());
            assert_eq!(read(p), now, "{bad} changed the parameters");
        }
        assert_eq!(st_params_set_method(p, 1), st_status::ST_OK);
        assert_eq!(st_params_set_skip_heat(p, true), st_status::ST_OK);
        assert_eq!(read(p)["method"], "paper");
        assert_eq!(read(p)["skip_heat"], true);
        assert_eq!(
            st_params_set_method(p, 7),
            st_status::ST_ERR_INVALID_ARGUMENT
        );
        assert!(st_params_json(ptr::null()).is_null());
        st_params_free(p);

        assert_eq!(st_test_panic_boundary(), st_status::ST_ERR_INTERNAL);
        assert!(last_error().contains("caught panic"), "{}", last_error());
        assert!(CStr::from_ptr(st_version()).to_str().unwrap() == env!("CARGO_PKG_VERSION"));
    }
}

/// Progress state for the cancel test: counts calls and cancels at call `cancel_at`.
struct Counter {
    calls: usize,
    cancel_at: usize,
    after_cancel: bool,
    stages: Vec<String>,
}

unsafe extern "C" fn count(user: *mut c_void, stage: *const c_char, fraction: f64) -> c_int {
    let c = unsafe { &mut *(user as *mut Counter) };
    if c.cancel_at > 0 && c.calls >= c.cancel_at {
        c.after_cancel = true;
    }
    c.calls += 1;
    assert!((0.0..=1.0).contains(&fraction), "fraction {fraction}");
    let s = unsafe { CStr::from_ptr(stage) }
        .to_str()
        .unwrap()
        .to_string();
    if c.stages.last() != Some(&s) {
        c.stages.push(s);
    }
    (c.calls == c.cancel_at) as c_int
}

#[test]
fn cancelling_at_any_progress_call_stops_the_run() {
    let path = small_fixtures()
        .into_iter()
        .find(|p| p.to_string_lossy().contains(".raw.ply"))
        .expect("a raw PLY fixture");
    let cpath = CString::new(path.to_str().unwrap()).unwrap();
    unsafe {
        let mut m = ptr::null_mut();
        assert_eq!(st_mesh_read(cpath.as_ptr(), &mut m), st_status::ST_OK);
        let p = c_params(&test_params());
        let mut full = Counter {
            calls: 0,
            cancel_at: 0,
            after_cancel: false,
            stages: vec![],
        };
        let mut r = ptr::null_mut();
        let s = st_recognize(
            m,
            p,
            Some(count),
            (&mut full as *mut Counter).cast(),
            &mut r,
        );
        assert_eq!(s, st_status::ST_OK, "{}", last_error());
        assert!(full.calls >= 1);
        st_report_free(r);
        // Every call when there are few, else a spread of them including the first and last.
        let points: Vec<usize> = if full.calls <= 60 {
            (1..=full.calls).collect()
        } else {
            let mut v: Vec<usize> = (0..=40).map(|k| 1 + k * (full.calls - 1) / 40).collect();
            v.dedup();
            v
        };
        for k in points {
            let mut c = Counter {
                calls: 0,
                cancel_at: k,
                after_cancel: false,
                stages: vec![],
            };
            let mut r: *mut st_report = ptr::dangling_mut();
            let s = st_recognize(m, p, Some(count), (&mut c as *mut Counter).cast(), &mut r);
            assert_eq!(
                s,
                st_status::ST_ERR_CANCELLED,
                "cancel at call {k} of {} (stages {:?})",
                full.calls,
                full.stages
            );
            assert!(r.is_null());
            assert!(
                !c.after_cancel,
                "progress called again after cancelling at {k}"
            );
            assert_eq!(last_error(), "cancelled");
        }
        st_params_free(p);
        st_mesh_free(m);
    }
}

// ---- The compiled programs of cpp/ ----

fn skip_cpp() -> bool {
    if std::env::var_os("SHAPE_TERRA_SKIP_CPP").is_some() {
        eprintln!("SHAPE_TERRA_SKIP_CPP is set: C and C++ programs not built");
        true
    } else {
        false
    }
}

/// Where the library that this test binary was built with lives (target/<profile>/deps).
fn lib_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().to_path_buf();
    assert!(
        dir.join("libshape_terra.so").exists(),
        "no libshape_terra.so next to the test binary in {}",
        dir.display()
    );
    dir
}

fn pkg_config(args: &[&str]) -> Vec<String> {
    let out = Command::new("pkg-config")
        .args(args)
        .output()
        .expect("pkg-config not found: apt-get install -y pkg-config libopenmesh-dev");
    assert!(
        out.status.success(),
        "pkg-config {args:?} failed: apt-get install -y libopenmesh-dev"
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .split_whitespace()
        .map(String::from)
        .collect()
}

/// Compiles `sources` into `out` with cc's compiler and -Wall -Wextra -Werror, against the
/// library's header and the cdylib (found through an rpath, as a host would).
fn build_program(cpp: bool, sources: &[&str], extra: &[String], out: &Path) {
    let mut b = cc::Build::new();
    b.target(env!("SHAPE_TERRA_TARGET"))
        .host(env!("SHAPE_TERRA_HOST"))
        .opt_level(1)
        .debug(true)
        .cargo_metadata(false)
        .cpp(cpp)
        .std(if cpp { "c++17" } else { "c11" })
        .warnings(true)
        .extra_warnings(true)
        .warnings_into_errors(true);
    let mut cmd = b.get_compiler().to_command();
    let root = manifest();
    let lib = lib_dir();
    cmd.arg("-Wall")
        .arg("-Wextra")
        .arg("-Werror")
        .arg(format!("-I{}", root.join("include").display()))
        .arg(format!("-I{}", root.join("cpp").display()));
    for s in sources {
        cmd.arg(root.join(s));
    }
    cmd.args(extra)
        .arg(format!("-L{}", lib.display()))
        .arg("-lshape_terra")
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .args(["-lpthread", "-lm", "-o"])
        .arg(out);
    let t = std::time::Instant::now();
    let o = cmd.output().expect("C/C++ compiler not found");
    assert!(
        o.status.success(),
        "compiling {sources:?} failed:\n{:?}\n{}",
        cmd,
        String::from_utf8_lossy(&o.stderr)
    );
    eprintln!(
        "built {} in {:.1} s",
        out.display(),
        t.elapsed().as_secs_f64()
    );
}

fn c_error_test() -> &'static Path {
    static EXE: OnceLock<PathBuf> = OnceLock::new();
    EXE.get_or_init(|| {
        let out = scratch("bin").join("c_error_test");
        build_program(false, &["cpp/c_error_test.c"], &[], &out);
        out
    })
}

fn harness() -> &'static Path {
    static EXE: OnceLock<PathBuf> = OnceLock::new();
    EXE.get_or_init(|| {
        let out = scratch("bin").join("shape-terra-harness");
        let mut flags = pkg_config(&["--cflags", "openmesh"]);
        flags.extend(pkg_config(&["--libs", "openmesh"]));
        // OpenMesh's own headers trip GCC's maybe-uninitialized analysis (PropertyT::push_back).
        flags.push("-Wno-maybe-uninitialized".into());
        build_program(true, &["cpp/harness.cpp"], &flags, &out);
        out
    })
}

/// A small mesh for the C error test, written as OBJ.
fn small_obj() -> PathBuf {
    let path = scratch("meshes").join("icosphere2.obj");
    write_obj(&f32_exact(primitives::icosphere(10.0, 2)), &path);
    path
}

/// Runs a compiled program. `cargo test` puts target/<profile> on LD_LIBRARY_PATH, which
/// would win over the program's rpath and could load a stale uplifted libshape_terra.so from
/// an earlier `cargo build`: the programs must load the library this test was built with.
fn run(cmd: &mut Command) -> std::process::Output {
    cmd.env_remove("LD_LIBRARY_PATH")
        .output()
        .unwrap_or_else(|e| panic!("{cmd:?}: {e}"))
}

#[test]
fn the_c_error_test_passes() {
    if skip_cpp() {
        return;
    }
    let dir = scratch("c_error_test");
    let o = run(Command::new(c_error_test()).arg(&dir).arg(small_obj()));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "c_error_test failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!stdout.contains("not ok"));
    // The plan line proves the program ran to its end.
    assert!(stdout.lines().any(|l| l.starts_with("1..")), "{stdout}");
    for l in stdout.lines().filter(|l| l.starts_with('#')) {
        eprintln!("{l}");
    }
}

/// The harness's arguments for `p` (only what differs from the defaults).
fn harness_args(p: &Params) -> Vec<String> {
    vec![
        "--eigenpairs".into(),
        p.spectrum.k.to_string(),
        "--eigen-tol".into(),
        p.spectrum.tol.to_string(),
        "--seed".into(),
        p.spectrum.seed.to_string(),
        "--quiet".into(),
    ]
}

#[test]
fn the_openmesh_harness_gives_the_report_of_the_library_and_of_the_cli() {
    if skip_cpp() {
        return;
    }
    let dir = scratch("harness");
    let mut files = Vec::new();
    for (name, m) in [
        ("icosphere", primitives::icosphere(20.0, 3)),
        ("torus", primitives::torus(30.0, 8.0, 48, 16)),
        ("grid", primitives::grid(40.0, 20.0, 24, 12)),
    ] {
        let m = f32_exact(m);
        let obj = dir.join(format!("{name}.obj"));
        let off = dir.join(format!("{name}.off"));
        write_obj(&m, &obj);
        write_off(&m, &off);
        files.push(obj);
        files.push(off);
    }
    files.extend(small_fixtures());
    let p = test_params();
    let cli = PathBuf::from(env!("CARGO_BIN_EXE_shape-terra"));
    let mut with_features = 0;
    for path in &files {
        let o = run(Command::new(harness()).arg(path).args(harness_args(&p)));
        assert!(
            o.status.success(),
            "harness on {}: {}",
            path.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        let from_harness = comparable(std::str::from_utf8(&o.stdout).unwrap());
        let direct = recognize_file(path, &p, &mut Silent).unwrap();
        assert_eq!(
            from_harness,
            comparable(&direct.to_json()),
            "harness and recognize_file differ on {}",
            path.display()
        );
        let json = dir.join("cli.json");
        let o = run(Command::new(&cli)
            .arg("recognize")
            .arg(path)
            .arg("--json")
            .arg(&json)
            .args(["--eigenpairs", &p.spectrum.k.to_string()])
            .args(["--eigen-tol", &p.spectrum.tol.to_string()])
            .args(["--seed", &p.spectrum.seed.to_string()]));
        assert!(
            o.status.success(),
            "shape-terra recognize {}: {}",
            path.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        let from_cli = std::fs::read_to_string(&json).unwrap();
        std::fs::remove_file(&json).unwrap();
        assert_eq!(
            from_harness,
            comparable(&from_cli),
            "harness and `shape-terra recognize` differ on {}",
            path.display()
        );
        with_features += !direct.features.is_empty() as usize;
    }
    eprintln!(
        "harness = library = CLI on {} meshes ({with_features} with features)",
        files.len()
    );
}

/// The machining fields of a report-v1 JSON in the shape `shape-terra-harness --features`
/// prints them: per feature its id, kind, class, open ends, hole, edge blend and triangles;
/// the base without its cross-section's dimensions and outline; each pattern's kind, members
/// and count.
fn machining_of(report: &Value) -> Value {
    let keep = |v: &Value, keys: &[&str]| -> Value {
        let o = v.as_object().unwrap();
        Value::Object(
            keys.iter()
                .filter_map(|k| o.get(*k).map(|x| (k.to_string(), x.clone())))
                .collect(),
        )
    };
    let features: Vec<Value> = report["features"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            keep(
                f,
                &[
                    "id",
                    "kind",
                    "class",
                    "open_ends",
                    "hole",
                    "blend",
                    "triangles",
                ],
            )
        })
        .collect();
    let mut out = serde_json::json!({ "features": features });
    if let Some(b) = report.get("base") {
        let mut b = keep(
            b,
            &["kind", "direction", "height", "cross_section", "triangles"],
        );
        b["cross_section"] = keep(&b["cross_section"], &["shape", "area"]);
        out["base"] = b;
    }
    let patterns: Vec<Value> =
        report
            .get("patterns")
            .and_then(Value::as_array)
            .map_or(vec![], |ps| {
                ps.iter()
                    .map(|p| keep(p, &["kind", "features", "count"]))
                    .collect()
            });
    out["patterns"] = Value::Array(patterns);
    out
}

/// `v` with every number as a double: the harness prints 1200.0 as `1200`, the report
/// writes `1200.0`, and serde_json tells the two apart.
fn numbers_as_f64(v: Value) -> Value {
    match v {
        Value::Number(n) => serde_json::json!(n.as_f64().unwrap()),
        Value::Array(a) => Value::Array(a.into_iter().map(numbers_as_f64).collect()),
        Value::Object(o) => {
            Value::Object(o.into_iter().map(|(k, x)| (k, numbers_as_f64(x))).collect())
        }
        other => other,
    }
}

/// The C++ wrapper reads the machining fields the report's JSON holds, and no others.
#[test]
fn the_cpp_wrapper_reads_the_machining_fields_of_the_json() {
    if skip_cpp() {
        return;
    }
    let p = test_params();
    let files: Vec<PathBuf> = small_fixtures().into_iter().take(6).collect();
    assert!(!files.is_empty());
    for path in &files {
        let o = run(Command::new(harness())
            .arg(path)
            .args(harness_args(&p))
            .arg("--features"));
        assert!(
            o.status.success(),
            "harness --features on {}: {}",
            path.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        let from_wrapper: Value = serde_json::from_slice(&o.stdout).unwrap();
        let direct = recognize_file(path, &p, &mut Silent).unwrap();
        let json: Value = serde_json::from_str(&direct.to_json()).unwrap();
        assert_eq!(
            numbers_as_f64(from_wrapper),
            numbers_as_f64(machining_of(&json)),
            "the wrapper's machining fields differ from the JSON's on {}",
            path.display()
        );
    }
}

/// The C++ wrapper reads every machining field of a report that sets them all
/// (`tests/data/report_machining.json`, read back through `st_report_from_json`), and the
/// report read back is the one written.
#[test]
fn the_cpp_wrapper_reads_every_machining_field_of_a_full_report() {
    if skip_cpp() {
        return;
    }
    let path = manifest().join("tests/data/report_machining.json");
    let json: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let o = run(Command::new(harness())
        .arg("--from-json")
        .arg(&path)
        .arg("--features"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let from_wrapper: Value = serde_json::from_slice(&o.stdout).unwrap();
    let want = machining_of(&json);
    // Every field is there to compare: a wrapper that dropped one would not pass unnoticed.
    for key in ["class", "hole", "triangles"] {
        assert!(want["features"][0].get(key).is_some(), "{key}");
    }
    for key in ["class", "open_ends", "blend"] {
        assert!(want["features"][1].get(key).is_some(), "{key}");
    }
    assert!(want.get("base").is_some() && !want["patterns"].as_array().unwrap().is_empty());
    assert_eq!(numbers_as_f64(from_wrapper), numbers_as_f64(want));
    // Without --features: the report's own JSON, as written.
    let o = run(Command::new(harness()).arg("--from-json").arg(&path));
    assert!(o.status.success());
    let back: Report = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(back, serde_json::from_value::<Report>(json).unwrap());
    // Text that is no report: ST_ERR_PARSE (3) through the wrapper's exception.
    let bad = scratch("from_json").join("bad.json");
    std::fs::write(&bad, "{\"schema\": 1}").unwrap();
    let o = run(Command::new(harness()).arg("--from-json").arg(&bad));
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("not a report-v1 document") && err.contains("status 3"),
        "{err}"
    );
}

#[test]
fn the_harness_reports_unreadable_files_and_library_errors() {
    if skip_cpp() {
        return;
    }
    let dir = scratch("harness_errors");
    let o = run(Command::new(harness()).arg(dir.join("missing.obj")));
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    // A file whose faces name missing vertices: OpenMesh skips those faces, and the library
    // refuses the empty mesh that is left (ST_ERR_INVALID_MESH = 4) with a message.
    let bad = dir.join("bad_faces.off");
    std::fs::write(&bad, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n").unwrap();
    let o = run(Command::new(harness()).arg(&bad).arg("--quiet"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains("status 4") && err.contains("no triangles"),
        "{err}"
    );
    let o = run(Command::new(harness())
        .arg(small_obj())
        .args(["--eigenpairs", "0"]));
    assert_eq!(o.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&o.stderr).contains("eigenpairs"));
}

/// The harness keeps no defaults of its own: what it prints for its flags is the library's
/// parameter tree with those flags set.
#[test]
fn the_harness_takes_its_parameters_and_defaults_from_the_library() {
    if skip_cpp() {
        return;
    }
    let o = run(Command::new(harness()).args([
        "--t-min",
        "0.002",
        "--refine",
        "never",
        "--levels",
        "0.8,0.9",
        "--param",
        "min_cold_fraction=0.02",
        "--method",
        "paper",
        "--print-params",
    ]));
    assert!(o.status.success(), "{o:?}");
    let got: Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut want = Params::default();
    want.heat.t_min = 0.002;
    want.refine.mode = shape_terra::params::Refine::Never;
    want.filtering.levels = vec![0.8, 0.9];
    want.filtering.min_cold_fraction = 0.02;
    want.method = shape_terra::params::Method::Paper;
    assert_eq!(got, Value::Object(want.to_json()));
    let o = run(Command::new(harness()).args(["--param", "eigen_toll=1", "--print-params"]));
    assert_eq!(o.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&o.stderr).contains("eigen_toll"));
}

fn valgrind(args: &[&std::ffi::OsStr]) -> std::process::Output {
    let mut cmd = Command::new("valgrind");
    cmd.args([
        "--error-exitcode=99",
        "--leak-check=full",
        "--errors-for-leak-kinds=definite,indirect",
        "--show-leak-kinds=definite,indirect",
        "--track-origins=yes",
        "-q",
    ])
    .args(args)
    .env_remove("LD_LIBRARY_PATH");
    match cmd.output() {
        Ok(o) => o,
        Err(e) => panic!("valgrind not runnable ({e}): apt-get install -y valgrind"),
    }
}

#[test]
fn the_c_programs_run_clean_under_valgrind() {
    if skip_cpp() {
        return;
    }
    let dir = scratch("valgrind");
    let mesh = small_obj();
    let o = valgrind(&[
        c_error_test().as_os_str(),
        dir.as_os_str(),
        mesh.as_os_str(),
    ]);
    assert!(
        o.status.success(),
        "c_error_test under valgrind: {:?}\n{}\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let fixture = small_fixtures()
        .into_iter()
        .find(|p| p.to_string_lossy().contains(".raw.ply"))
        .unwrap_or(mesh);
    let o = valgrind(&[
        harness().as_os_str(),
        fixture.as_os_str(),
        "--eigenpairs".as_ref(),
        "20".as_ref(),
        // Unrefined: valgrind runs the whole pipeline ~50 times slower, and the refined copy of
        // even a small part takes it minutes.
        "--refine".as_ref(),
        "never".as_ref(),
    ]);
    assert!(
        o.status.success(),
        "harness under valgrind: {:?}\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["schema"], "shape-terra/report/v1");
}

/// Two icospheres touching at one vertex (input index 41): a non-manifold vertex, which the
/// refinement before the heat stages cannot take. It is split (one copy per fan) before any
/// stage, so both methods run their heat stages, through Rust and the C ABI alike, the
/// report says what was split, and every reported vertex is an input vertex.
#[test]
fn a_non_manifold_vertex_is_split_and_both_methods_run_their_heat_stages() {
    let a = primitives::icosphere(1.0, 1);
    let p0 = a.positions[0];
    // B: A reflected through its vertex 0 (so B touches A there only), winding reversed.
    let mut positions: Vec<[f64; 3]> = a.positions[1..]
        .iter()
        .map(|q| [2.0 * p0[0] - q[0], 2.0 * p0[1] - q[1], 2.0 * p0[2] - q[2]])
        .collect();
    let nb = positions.len() as u32; // 41: A's vertex 0 comes next, at index 41
    positions.extend(&a.positions);
    let b_index = |v: u32| if v == 0 { nb } else { v - 1 };
    let mut triangles: Vec<[u32; 3]> = a
        .triangles
        .iter()
        .map(|t| [b_index(t[0]), b_index(t[2]), b_index(t[1])])
        .collect();
    triangles.extend(a.triangles.iter().map(|t| t.map(|v| v + nb)));
    let mesh = Mesh {
        positions,
        triangles,
    };
    let v = shape_terra::mesh::validate(&mesh).unwrap();
    assert_eq!((v.non_manifold_vertices, v.non_manifold_edges), (1, 0));
    let report = shape_terra::recognize(&mesh, &test_params(), &mut Silent).unwrap();
    let split = "1 non-manifold vertices (where the part touches itself";
    assert!(
        report.warnings.iter().any(|w| w.starts_with(split)),
        "{:?}",
        report.warnings
    );
    assert!(
        !report
            .warnings
            .iter()
            .any(|w| w.contains("heat stages failed")),
        "{:?}",
        report.warnings
    );
    let mut paper = test_params();
    paper.method = shape_terra::params::Method::Paper;
    let r = shape_terra::recognize(&mesh, &paper, &mut Silent).expect("the paper's method runs");
    assert!(r.leftover.iter().all(|&v| (v as usize) < mesh.n_vertices()));
    assert!(r.leftover.contains(&41) || r.features.iter().any(|f| f.vertices.contains(&41)));
    unsafe {
        let m = c_mesh(&mesh);
        let p = c_params(&test_params());
        assert_eq!(st_params_set_method(p, 1), st_status::ST_OK);
        let mut r = ptr::null_mut();
        assert_eq!(
            st_recognize(m, p, None, ptr::null_mut(), &mut r),
            st_status::ST_OK,
            "{}",
            last_error()
        );
        assert!(!r.is_null());
        st_report_free(r);
        st_params_free(p);
        st_mesh_free(m);
    }
}
