//! Recognition against the fixtures' truth (FreeCAD- and OpenSCAD-made parts), and its
//! invariance under rigid motion, uniform scale and renumbering.

use shape_terra::pipeline::{HeatStages, Params, Silent, recognize};
use shape_terra::report::{FeatureKind, Report};
use shape_terra::{Mesh, read_mesh};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

/// Named tolerances of the accuracy asserted here (the targets of issue 3 are looser).
const DIRECTION_DEG: f64 = 0.5;
const HEIGHT_REL: f64 = 0.01;
const MIN_IOU: f64 = 0.9;

fn geometric() -> Params {
    let mut p = Params::default();
    p.skip_heat = true;
    p
}

fn truth(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn iou(a: &BTreeSet<u32>, b: &BTreeSet<u32>) -> f64 {
    a.intersection(b).count() as f64 / a.union(b).count().max(1) as f64
}

/// The vertex set of a truth feature.
fn true_vertices(tf: &serde_json::Value) -> BTreeSet<u32> {
    tf["vertices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap() as u32)
        .collect()
}

/// The reported feature whose vertices overlap `tv` best, with that IoU.
fn best_match<'a>(
    report: &'a Report,
    tv: &BTreeSet<u32>,
) -> (&'a shape_terra::report::Feature, f64) {
    report
        .features
        .iter()
        .map(|f| (f, iou(&f.vertices.iter().copied().collect(), tv)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
}

/// Asserts that `report` finds exactly the true features of `t`, each with its kind, through
/// flag, direction, height and vertices; returns how many profiles have the true shape.
fn assert_matches(report: &Report, t: &serde_json::Value, name: &str) -> usize {
    let mut profiles = 0;
    let feats = t["features"].as_array().unwrap();
    assert_eq!(report.features.len(), feats.len(), "{name}: feature count");
    // The report feature matched to each true one, for the parents.
    let mut matched = Vec::new();
    for tf in feats {
        let (best, j) = best_match(report, &true_vertices(tf));
        assert!(j >= MIN_IOU, "{name}: IoU {j}");
        matched.push(best.id);
        assert_eq!(best.kind.as_str(), tf["kind"].as_str().unwrap(), "{name}");
        assert_eq!(best.through, tf["through"].as_bool().unwrap(), "{name}");
        let d: Vec<f64> = tf["direction"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let mut c: f64 = (0..3).map(|k| d[k] * best.direction[k]).sum();
        if best.through {
            c = c.abs();
        }
        let err = c.clamp(-1.0, 1.0).acos().to_degrees();
        assert!(
            err < DIRECTION_DEG,
            "{name}: direction off by {err} degrees"
        );
        let h = tf["height"].as_f64().unwrap();
        assert!(
            (best.height - h).abs() < HEIGHT_REL * h,
            "{name}: height {} vs {h}",
            best.height
        );
        if best.cross_section.shape == tf["profile"]["shape"].as_str().unwrap() {
            profiles += 1;
        } else {
            eprintln!(
                "{name}: profile {} for a {}",
                best.cross_section.shape, tf["profile"]["shape"]
            );
        }
    }
    // A feature on the tip or floor of feature k has k's match as its parent; one on a face
    // of the base part has none.
    for (tf, &id) in feats.iter().zip(&matched) {
        let face = tf["host"]["face"].as_str().unwrap();
        let want = face
            .rsplit_once("of feature ")
            .map(|(_, k)| matched[k.parse::<usize>().unwrap()]);
        assert_eq!(
            report.features[id].parent, want,
            "{name}: parent of a feature on {face}"
        );
    }
    profiles
}

/// The families whose every feature has sharp rims on a planar host: recognized exactly, and
/// asserted so here. The soft-edge families (fillet, chamfer, draft) are measured by
/// `scripts/eval.py` and have their own floors below.
const SHARP_FAMILIES: [&str; 7] = [
    "block_top",
    "combo",
    "disk_top",
    "multi_face",
    "nested",
    "rotated",
    "through",
];

fn each_truth(variant: &str, mut f: impl FnMut(&Path, &serde_json::Value)) -> usize {
    let mut n = 0;
    let mut dirs: Vec<_> = SHARP_FAMILIES.iter().map(|d| fixtures().join(d)).collect();
    dirs.sort();
    for dir in dirs {
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        for p in files {
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            if name.ends_with(&format!(".{variant}.truth.json")) {
                let t = truth(&p);
                let mesh = dir.join(t["mesh"].as_str().unwrap());
                f(&mesh, &t);
                n += 1;
            }
        }
    }
    n
}

/// Every fixture of `variant` is recognized; at least `min_profile` of the profiles have the
/// true shape (the figure measured when the test was written, in the README's table).
fn run_variant(variant: &str, min_profile: f64, min_parts: usize) {
    let (mut found, mut total) = (0, 0);
    let n = each_truth(variant, |mesh, t| {
        let m = read_mesh(mesh).unwrap();
        let r = recognize(&m, &geometric(), &mut Silent).unwrap();
        found += assert_matches(&r, t, &mesh.display().to_string());
        total += t["features"].as_array().unwrap().len();
    });
    assert!(n >= min_parts, "only {n} fixtures of variant {variant}");
    let share = found as f64 / total as f64;
    assert!(share >= min_profile, "{variant}: profile accuracy {share}");
}

#[test]
fn every_uniform_2mm_fixture_is_recognized() {
    run_variant("uniform2", 1.0, 10);
}

#[test]
fn every_raw_cad_tessellation_is_recognized() {
    run_variant("raw", 1.0, 10);
}

/// 15-17k vertices each; `plate_mix` caught a through hole dropped from both ends when the
/// float32 host normals carried 1e-6 components of the same sign.
#[test]
fn every_uniform_1mm_fixture_is_recognized() {
    run_variant("uniform1", 1.0, 3);
}

#[test]
fn every_noisy_fixture_is_recognized() {
    run_variant("noisy", 0.95, 10);
}

#[test]
fn every_openscad_stl_is_recognized() {
    run_variant("scad", 1.0, 10);
}

#[test]
fn the_full_method_with_heat_agrees_on_a_block_with_two_pockets_and_a_boss() {
    let dir = fixtures().join("combo");
    let m = read_mesh(&dir.join("two_pockets_boss.uniform2.ply")).unwrap();
    let t = truth(&dir.join("two_pockets_boss.uniform2.truth.json"));
    let mut params = Params::default();
    params.heat_stages = HeatStages::Always;
    let r = recognize(&m, &params, &mut Silent).unwrap();
    assert_eq!(assert_matches(&r, &t, "two_pockets_boss with heat"), 3);
    for key in ["laplacian", "eigen", "heat", "cluster", "features"] {
        assert!(r.timings_ms.contains_key(key), "no timing for {key}");
    }
    // The heat islands cover the boss: its confidence is above the pockets' floor of 0.75.
    assert!(
        r.features
            .iter()
            .all(|f| f.confidence > 0.75 && f.confidence <= 1.0)
    );
    // Leftover and features partition the vertices (rims are shared by no two features here).
    let mut all: BTreeSet<u32> = r.leftover.iter().copied().collect();
    for f in &r.features {
        all.extend(f.vertices.iter().copied());
    }
    assert_eq!(all.len(), m.n_vertices());
}

/// A part finer than `proxy_vertices` gets its heat stages on a coarser proxy: the report says
/// so, every vertex still carries a retention, the heat mesh has about the asked size, and the
/// features and their measures are those of the full-resolution run (the geometry is not
/// touched) with confidences within 0.1 of it.
#[test]
fn a_fine_part_gets_its_heat_stages_on_a_proxy_and_the_same_features() {
    use shape_terra::pipeline::recognize_with_signature;
    let dir = fixtures().join("combo");
    let m = read_mesh(&dir.join("two_pockets_boss.uniform2.ply")).unwrap();
    let t = truth(&dir.join("two_pockets_boss.uniform2.truth.json"));
    let mut proxy = Params::default();
    proxy.refine.max_vertices = 1500;
    proxy.heat_stages = HeatStages::Always;
    let mut full = proxy.clone();
    full.refine.max_vertices = 0;
    let a = recognize_with_signature(&m, &proxy, &mut Silent).unwrap();
    let b = recognize(&m, &full, &mut Silent).unwrap();
    assert_eq!(
        assert_matches(&a.report, &t, "two_pockets_boss, proxy heat"),
        3
    );
    let sig = a.signature.as_ref().expect("the heat stages ran");
    assert_eq!(sig.components.len(), 1);
    let heat_n = sig.components[0].heat_mesh.n_vertices();
    assert!(
        (1000..=1800).contains(&heat_n) && sig.components[0].refined,
        "proxy of {heat_n} vertices for a cap of 1500"
    );
    assert!(
        a.report.warnings.iter().any(|w| w.contains("proxy mesh")),
        "{:?}",
        a.report.warnings
    );
    assert!(
        b.warnings.iter().all(|w| !w.contains("proxy")),
        "{:?}",
        b.warnings
    );
    let (level, value) = sig.per_working_vertex(a.working.mesh.n_vertices());
    assert!(level.iter().chain(&value).all(|x| x.is_finite()));
    assert_eq!(a.report.features.len(), b.features.len());
    for (x, y) in a.report.features.iter().zip(&b.features) {
        assert_eq!((x.kind, x.through), (y.kind, y.through));
        assert_eq!(x.vertices, y.vertices);
        assert_eq!((x.height, x.direction), (y.height, y.direction));
        assert!(
            (x.confidence - y.confidence).abs() < 0.1,
            "confidence {} with the proxy, {} without",
            x.confidence,
            y.confidence
        );
    }
}
/// The mesh moved by a rotation about (1, 2, 3) by 37 degrees, scaled by `s` and translated,
/// with its vertices and triangles renumbered by fixed permutations. Returns it and, for each
/// new vertex, its old index.
fn transformed(m: &Mesh, s: f64) -> (Mesh, Vec<u32>) {
    let a = [1.0f64, 2.0, 3.0];
    let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let (x, y, z) = (a[0] / na, a[1] / na, a[2] / na);
    let (sn, c) = 37f64.to_radians().sin_cos();
    let r = [
        [
            c + x * x * (1.0 - c),
            x * y * (1.0 - c) - z * sn,
            x * z * (1.0 - c) + y * sn,
        ],
        [
            y * x * (1.0 - c) + z * sn,
            c + y * y * (1.0 - c),
            y * z * (1.0 - c) - x * sn,
        ],
        [
            z * x * (1.0 - c) - y * sn,
            z * y * (1.0 - c) + x * sn,
            c + z * z * (1.0 - c),
        ],
    ];
    let n = m.n_vertices();
    // A permutation: multiply by a number coprime with n.
    let step = (1..)
        .map(|k| 7919 * k + 1)
        .find(|s| gcd(*s, n) == 1)
        .unwrap();
    let old_of_new: Vec<u32> = (0..n).map(|i| ((i * step) % n) as u32).collect();
    let mut new_of_old = vec![0u32; n];
    for (new, &old) in old_of_new.iter().enumerate() {
        new_of_old[old as usize] = new as u32;
    }
    let positions = old_of_new
        .iter()
        .map(|&o| {
            let p = m.positions[o as usize];
            let mut q = [0.0; 3];
            for i in 0..3 {
                q[i] =
                    s * (r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2]) + [5.0, -3.0, 11.0][i];
            }
            q
        })
        .collect();
    let mut triangles: Vec<[u32; 3]> = m
        .triangles
        .iter()
        .map(|t| {
            // Rotate the corners too (orientation kept).
            [
                new_of_old[t[1] as usize],
                new_of_old[t[2] as usize],
                new_of_old[t[0] as usize],
            ]
        })
        .collect();
    triangles.reverse();
    (Mesh::new(positions, triangles), old_of_new)
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

#[test]
fn recognition_ignores_pose_scale_and_numbering() {
    let dir = fixtures().join("combo");
    for (file, heat) in [
        ("two_pockets_boss.raw.ply", false),
        ("plate_mix.uniform2.ply", false),
        ("two_pockets_boss.uniform2.ply", true),
    ] {
        let m = read_mesh(&dir.join(file)).unwrap();
        let mut p = Params::default();
        p.skip_heat = !heat;
        let a = recognize(&m, &p, &mut Silent).unwrap();
        let s = 2.5;
        let (tm, old_of_new) = transformed(&m, s);
        let b = recognize(&tm, &p, &mut Silent).unwrap();
        assert_eq!(a.features.len(), b.features.len(), "{file}");
        // Match by vertex sets mapped back to the original numbering.
        for fb in &b.features {
            let vb: BTreeSet<u32> = fb
                .vertices
                .iter()
                .map(|&v| old_of_new[v as usize])
                .collect();
            let fa = a
                .features
                .iter()
                .find(|fa| fa.vertices.iter().copied().collect::<BTreeSet<u32>>() == vb)
                .unwrap_or_else(|| panic!("{file}: a feature of the moved part has no twin"));
            assert_eq!(fa.kind, fb.kind);
            assert_eq!(fa.cross_section.shape, fb.cross_section.shape);
            assert!((fb.height - s * fa.height).abs() < 1e-6 * s * fa.height.max(1.0));
            assert!(
                (fb.cross_section.area - s * s * fa.cross_section.area).abs()
                    < 1e-6 * s * s * fa.cross_section.area
            );
        }
    }
}

#[test]
fn a_region_of_interest_limits_the_analysis_to_its_features() {
    let dir = fixtures().join("combo");
    let m = read_mesh(&dir.join("two_pockets_boss.uniform2.ply")).unwrap();
    let all = recognize(&m, &geometric(), &mut Silent).unwrap();
    assert_eq!(all.features.len(), 3);
    // The region: one feature's vertices and a ring of host around it (every vertex within
    // 3 mm of the feature's base point, plus the feature).
    let f = &all.features[0];
    let mut region: BTreeSet<u32> = f.vertices.iter().copied().collect();
    let reach = f.cross_section.outline.iter().fold(0.0f64, |r, q| {
        r.max(
            ((q[0] - f.base_point[0]).powi(2)
                + (q[1] - f.base_point[1]).powi(2)
                + (q[2] - f.base_point[2]).powi(2))
            .sqrt(),
        )
    }) + 3.0;
    for (v, p) in m.positions.iter().enumerate() {
        let d = ((p[0] - f.base_point[0]).powi(2)
            + (p[1] - f.base_point[1]).powi(2)
            + (p[2] - f.base_point[2]).powi(2))
        .sqrt();
        if d < reach {
            region.insert(v as u32);
        }
    }
    let mut p = geometric();
    p.region = Some(region.iter().copied().collect());
    let r = recognize(&m, &p, &mut Silent).unwrap();
    assert_eq!(r.features.len(), 1);
    assert_eq!(r.features[0].vertices, f.vertices);
    assert!((r.features[0].height - f.height).abs() < 1e-9);
    assert!(r.leftover.iter().all(|v| region.contains(v)));
}

/// The families with soft edges: filleted, chamfered and drafted features on planar hosts.
const SOFT_FAMILIES: [&str; 3] = ["chamfer", "draft", "fillet"];

/// What the soft families give on one variant: (true blends, blends found at their edge with
/// a size within 10%, of those the right kind; worst draft error in degrees).
fn soft_variant(variant: &str) -> (usize, usize, usize, f64) {
    let (mut blends, mut sized, mut kinds, mut worst_draft) = (0, 0, 0, 0.0f64);
    for family in SOFT_FAMILIES {
        let dir = fixtures().join(family);
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                p.to_string_lossy()
                    .ends_with(&format!(".{variant}.truth.json"))
            })
            .collect();
        files.sort();
        assert!(
            files.len() >= 5,
            "{family}/{variant}: {} parts",
            files.len()
        );
        for p in files {
            let t = truth(&p);
            let mesh = dir.join(t["mesh"].as_str().unwrap());
            let name = mesh.display().to_string();
            let r = recognize(&read_mesh(&mesh).unwrap(), &geometric(), &mut Silent).unwrap();
            let feats = t["features"].as_array().unwrap();
            assert_eq!(r.features.len(), feats.len(), "{name}: feature count");
            for tf in feats {
                let (best, j) = best_match(&r, &true_vertices(tf));
                assert!(j >= 0.8, "{name}: IoU {j}");
                assert_eq!(best.kind.as_str(), tf["kind"].as_str().unwrap(), "{name}");
                let d: Vec<f64> = (0..3)
                    .map(|k| tf["direction"][k].as_f64().unwrap())
                    .collect();
                let c: f64 = (0..3).map(|k| d[k] * best.direction[k]).sum();
                let c = if best.through { c.abs() } else { c };
                let err = c.clamp(-1.0, 1.0).acos().to_degrees();
                assert!(err < DIRECTION_DEG, "{name}: direction off by {err}");
                let h = tf["height"].as_f64().unwrap();
                assert!(
                    (best.height - h).abs() < 0.03 * h,
                    "{name}: height {} vs {h}",
                    best.height
                );
                assert_eq!(
                    best.cross_section.shape,
                    tf["profile"]["shape"].as_str().unwrap(),
                    "{name}: profile"
                );
                let draft = tf["draft_deg"].as_f64().unwrap();
                let got = best.draft_deg.expect("a draft is reported");
                worst_draft = worst_draft.max((got - draft).abs());
                let reported = best.blends.clone().unwrap_or_default();
                for tb in tf["blends"].as_array().unwrap() {
                    blends += 1;
                    let size = tb["size"].as_f64().unwrap();
                    let edge = tb["edge"].as_str().unwrap();
                    if let Some(b) = reported.iter().find(|b| {
                        format!("{:?}", b.edge).to_lowercase() == edge
                            && (b.size - size).abs() <= 0.1 * size
                    }) {
                        sized += 1;
                        if format!("{:?}", b.kind).to_lowercase() == tb["kind"].as_str().unwrap() {
                            kinds += 1;
                        }
                    }
                }
            }
        }
    }
    (blends, sized, kinds, worst_draft)
}

/// Soft edges on the CAD tessellation: every feature, every blend at its edge with its kind
/// and its size to 10%, every draft to 0.5 degrees (measured: 12 of 12 blends, sizes within
/// 1.2%, drafts within 0.03 degrees).
#[test]
fn soft_edges_of_raw_tessellations_are_measured() {
    let (blends, sized, kinds, draft) = soft_variant("raw");
    assert_eq!((sized, kinds), (blends, blends), "of {blends} blends");
    assert!(draft < 0.5, "draft off by {draft} degrees");
}

/// Soft edges on 2 mm meshes, clean and noisy: every feature; of the blends, at least 9 of 12
/// at their edge with a size within 10% (measured: 10 and 11), and drafts to 0.5 degrees
/// (measured: worst 0.37). A fillet spanned by one row of triangles is a chamfer to the mesh:
/// the kinds are not asserted here.
#[test]
fn soft_edges_of_2mm_meshes_are_measured() {
    for variant in ["uniform2", "noisy"] {
        let (blends, sized, _, draft) = soft_variant(variant);
        assert_eq!(blends, 12, "{variant}");
        assert!(sized >= 9, "{variant}: {sized} of {blends} blends sized");
        assert!(draft < 0.5, "{variant}: draft off by {draft} degrees");
    }
}

/// Features on curved hosts, on the 2 mm meshes and the raw CAD tessellations: on a shaft (a
/// cylinder along a direction that is no axis) radial blind and through holes, a keyway and a
/// radial boss, alone and together; on a dome (a hemisphere joined tangentially to a disk's
/// side, so no sharp edge separates the two) a boss and a hole. Every feature found with its
/// direction within 0.5 degrees, its height within 1% (the extent of its surface along its
/// axis, report-v1), its vertices, and its host reported: the shaft's cylinder (radius 14, axis
/// unit(1, 0.35, 0.2)) or the dome's sphere (radius 20).
#[test]
fn features_on_shafts_and_domes_are_recognized_with_their_own_axes() {
    let dir = fixtures().join("curved");
    let axis = {
        let a = [1.0, 0.35, 0.2f64];
        let l = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        a.map(|x| x / l)
    };
    let mut n = 0;
    for part in [
        "shaft_hole",
        "shaft_through_hole",
        "shaft_keyway",
        "shaft_boss",
        "shaft_mix",
        "dome_boss",
        "dome_hole",
    ] {
        for variant in ["uniform2", "raw"] {
            let name = format!("{part}.{variant}");
            let m = read_mesh(&dir.join(format!("{name}.ply"))).unwrap();
            let t = truth(&dir.join(format!("{name}.truth.json")));
            let r = recognize(&m, &geometric(), &mut Silent).unwrap();
            n += assert_matches(&r, &t, &name);
            for f in &r.features {
                let host = f.host.as_ref().expect("a host");
                let radius = host.radius.unwrap();
                if part.starts_with("shaft") {
                    assert_eq!(host.shape, "cylinder", "{name}");
                    assert!((radius - 14.0).abs() < 0.14, "{name}: {host:?}");
                    let a = host.axis.unwrap();
                    let c: f64 = (0..3).map(|k| a[k] * axis[k]).sum();
                    assert!(c.abs() > 0.5f64.to_radians().cos(), "{name}: axis {a:?}");
                } else {
                    assert_eq!(host.shape, "sphere", "{name}");
                    assert!((radius - 20.0).abs() < 0.2, "{name}: {host:?}");
                }
            }
        }
    }
    // Profiles (circle, slot) are read from the mid-height section: all of them.
    assert_eq!(n, 18);
}

/// Features on a cone (the curved family's frustum, r 20 to 10 over 40 mm along unit(1, 0.35,
/// 0.2), half-angle 14.04 degrees), their axes normal to its surface: a blind hole, a boss and a
/// through hole, whose two ends face 28 degrees off opposite. On the 2 mm meshes and the raw
/// tessellations each is found as the shaft's are (direction within 0.5 degrees, height within
/// 1%, vertices), with its host the cone: axis from the apex into it within 0.5 degrees of
/// minus the frustum's, half-angle within 0.05 degrees, apex within 0.5 mm, and the radius at
/// the base point the truth's within 1%. On the noisy meshes (0.05 mm on each coordinate) the
/// direction holds to 0.5 degrees and the blind features' heights, measured on the fitted
/// host and the cap's mean level, to 1% (the through hole's, the extent of its noisy
/// vertices, to 4 sigma: 0.2 mm).
#[test]
fn features_on_a_cone_are_recognized_normal_to_its_surface() {
    let dir = fixtures().join("curved");
    let axis = {
        let a = [1.0, 0.35, 0.2f64];
        let l = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        a.map(|x| -x / l)
    };
    let vec3 = |v: &serde_json::Value| -> [f64; 3] {
        let a = v.as_array().unwrap();
        [0, 1, 2].map(|k| a[k].as_f64().unwrap())
    };
    let dot = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| a[k] * b[k]).sum::<f64>();
    let mut n = 0;
    for part in ["cone_hole", "cone_boss", "cone_through_hole"] {
        for variant in ["uniform2", "raw", "noisy"] {
            let name = format!("{part}.{variant}");
            let m = read_mesh(&dir.join(format!("{name}.ply"))).unwrap();
            let t = truth(&dir.join(format!("{name}.truth.json")));
            let r = recognize(&m, &geometric(), &mut Silent).unwrap();
            let tf = &t["features"][0];
            if variant == "noisy" {
                assert_eq!(r.features.len(), 1, "{name}");
                let (f, j) = best_match(&r, &true_vertices(tf));
                assert!(j >= MIN_IOU, "{name}: IoU {j}");
                assert_eq!(f.kind.as_str(), tf["kind"].as_str().unwrap(), "{name}");
                assert_eq!(f.through, tf["through"].as_bool().unwrap(), "{name}");
                let c = dot(f.direction, vec3(&tf["direction"])).abs().min(1.0);
                assert!(
                    c.acos().to_degrees() < DIRECTION_DEG,
                    "{name}: {:?}",
                    f.direction
                );
                let h = tf["height"].as_f64().unwrap();
                let tolerance = if f.through { 0.2 } else { 0.01 * h };
                assert!(
                    (f.height - h).abs() < tolerance,
                    "{name}: height {} vs {h}",
                    f.height
                );
            } else {
                n += assert_matches(&r, &t, &name);
            }
            let th = &tf["host"];
            for f in &r.features {
                let host = f.host.as_ref().expect("a host");
                assert_eq!(host.shape, "cone", "{name}");
                let a = host.axis.unwrap();
                assert!(
                    dot(a, axis) > 0.5f64.to_radians().cos(),
                    "{name}: axis {a:?}"
                );
                let alpha = host.half_angle_deg.unwrap();
                let want = th["half_angle_deg"].as_f64().unwrap();
                assert!((alpha - want).abs() < 0.05, "{name}: half-angle {alpha}");
                let apex = host.apex.unwrap();
                let d = [0, 1, 2].map(|k| apex[k] - vec3(&th["apex"])[k]);
                assert!(dot(d, d).sqrt() < 0.5, "{name}: apex {apex:?}");
                let radius = host.radius.unwrap();
                let want = th["radius"].as_f64().unwrap();
                assert!(
                    (radius - want).abs() < 0.01 * want,
                    "{name}: radius {radius}"
                );
            }
        }
    }
    // Profiles: circles, on every 2 mm and raw mesh.
    assert_eq!(n, 6);
}

/// With `heat_stages` auto (the default), a part whose faces explain every triangle gets no
/// heat stages, says so, and has the features and measures of a run with them (`always`); a
/// 2 mm part and a scan (whose rounded edges no primitive fits, in strips too narrow to hold a
/// feature).
#[test]
fn heat_stages_auto_skips_them_where_the_faces_explain_the_part() {
    let dir = fixtures().join("combo");
    for name in ["two_pockets_boss.uniform2", "two_pockets_boss.scan"] {
        let m = read_mesh(&dir.join(format!("{name}.ply"))).unwrap();
        let t = truth(&dir.join(format!("{name}.truth.json")));
        let auto = recognize(&m, &Params::default(), &mut Silent).unwrap();
        let mut always = Params::default();
        always.heat_stages = HeatStages::Always;
        let heat = recognize(&m, &always, &mut Silent).unwrap();
        if name.ends_with("uniform2") {
            assert_eq!(assert_matches(&auto, &t, name), 3);
        } else {
            assert_eq!(auto.features.len(), t["features"].as_array().unwrap().len());
        }
        assert!(
            !auto.timings_ms.contains_key("eigen"),
            "{:?}",
            auto.timings_ms
        );
        assert!(
            heat.timings_ms.contains_key("eigen"),
            "{:?}",
            heat.timings_ms
        );
        assert!(
            auto.warnings
                .iter()
                .any(|w| w.contains("heat stages did not run (heat_stages auto)")),
            "{:?}",
            auto.warnings
        );
        assert_eq!(auto.features.len(), heat.features.len());
        for (a, h) in auto.features.iter().zip(&heat.features) {
            assert_eq!((a.kind, &a.vertices), (h.kind, &h.vertices), "{name}");
            assert_eq!(a.height, h.height, "{name}");
            assert_eq!(a.direction, h.direction, "{name}");
            assert_eq!(a.cross_section.shape, h.cross_section.shape, "{name}");
        }
    }
}

/// A smooth bump (a Gaussian, 8 high, sigma 6) on the flat top of a 60 x 60 x 10 slab of 1 mm
/// cells: no plane, cylinder or sphere fits the bump, but the flat top around it bounds it with
/// a rim, so the rims find it and the heat stages do not run (auto). Its height is the extent
/// of its surface (the flat fragments at its foot are no cap: they read 0.23 before), its
/// mid-height section the circle of radius sigma sqrt(2 ln 2).
#[test]
fn a_smooth_bump_on_a_flat_top_is_found_by_its_rim() {
    let bump = |x: f64, y: f64| {
        let r2 = (x - 30.0).powi(2) + (y - 30.0).powi(2);
        10.0 + 8.0 * (-r2 / (2.0 * 36.0)).exp()
    };
    let m = crate::support::height_field_slab(60.0, 60, 0.0, bump);
    assert!(m.signed_volume() > 0.0);
    let r = recognize(&m, &Params::default(), &mut Silent).unwrap();
    assert!(!r.timings_ms.contains_key("eigen"), "{:?}", r.timings_ms);
    assert_eq!(r.features.len(), 1, "{:?}", r.features);
    let f = &r.features[0];
    assert_eq!(f.kind, FeatureKind::Protrusion);
    assert!(
        f.direction[2] > 0.5f64.to_radians().cos(),
        "{:?}",
        f.direction
    );
    assert!((f.height - 8.0).abs() < 0.02 * 8.0, "height {}", f.height);
    assert_eq!(f.cross_section.shape, "circle");
    let radius = 6.0 * (2.0 * std::f64::consts::LN_2).sqrt();
    let got = f.cross_section.dimensions["radius"];
    assert!(
        (got - radius).abs() < 0.03 * radius,
        "radius {got} for {radius}"
    );
}

/// The same bump (8 high) and a dent (6 deep) on a saddle top (z = 12 + 0.004 (x^2 - y^2)
/// about the centre), which the faces carve into flat parts: nothing bounds the bump or the
/// dent with a rim, so the surface is open and `heat_stages` auto runs the heat stages, whose
/// retention stands out there (13% and 8% from the rim): a protrusion and a pocket along +z
/// holding the apex vertex, their heights the extent from their rim planes (within 10%: the
/// regions end where the fitted flat parts begin, up the bump's flank). Without the heat stages
/// (`never`) nothing is found: the row of the heat stages in the ablation.
#[test]
fn open_freeform_bumps_and_dents_are_found_by_the_heat_signature() {
    for (sign, amplitude, kind) in [
        (1.0, 8.0, FeatureKind::Protrusion),
        (-1.0, 6.0, FeatureKind::Pocket),
    ] {
        let top = |x: f64, y: f64| {
            let (dx, dy) = (x - 30.0, y - 30.0);
            let r2 = dx * dx + dy * dy;
            12.0 + 0.004 * (dx * dx - dy * dy) + sign * amplitude * (-r2 / 72.0).exp()
        };
        let m = crate::support::height_field_slab(60.0, 60, 0.0, top);
        let apex = (30 * 61 + 30) as u32;
        assert_eq!(m.positions[apex as usize][..2], [30.0, 30.0]);
        let auto = recognize(&m, &Params::default(), &mut Silent).unwrap();
        assert!(
            auto.timings_ms.contains_key("eigen"),
            "{:?}",
            auto.timings_ms
        );
        assert!(
            auto.warnings
                .iter()
                .any(|w| w.contains("found by the heat signature")),
            "{:?}",
            auto.warnings
        );
        assert_eq!(auto.features.len(), 1, "{kind:?}: {:?}", auto.features);
        let f = &auto.features[0];
        assert_eq!(f.kind, kind);
        assert!(
            f.direction[2] > 1f64.to_radians().cos(),
            "{:?}",
            f.direction
        );
        assert!(
            (f.height - amplitude).abs() < 0.1 * amplitude,
            "{kind:?}: height {}",
            f.height
        );
        assert!(f.vertices.binary_search(&apex).is_ok());
        let mut never = Params::default();
        never.heat_stages = HeatStages::Never;
        let skipped = recognize(&m, &never, &mut Silent).unwrap();
        assert!(!skipped.timings_ms.contains_key("eigen"));
        assert!(skipped.features.is_empty(), "{:?}", skipped.features);
    }
}

/// The PartDesign bodies (fixtures `partdesign`: pads, pockets, holes, linear and polar
/// pattern instances, holes through a pocket's floor, an inclined hole pair on a datum plane,
/// side and bottom pockets, a boss cut by a slot across its tip, a notch through a side wall),
/// truth from each body's history: every feature found on the 2 mm, raw and noisy meshes with
/// its kind, direction within 0.5 degrees, height within 1%, vertices (IoU 0.9), profile shape
/// and parent. The notch and the slot break out through a wall, so they have no closed rim
/// (`features::open_pockets`). No boss has a blend or a draft, the slotted pad included (its
/// sections crossed the slot: a top fillet of 1.7 mm, 14.7 degrees of draft when noisy).
#[test]
fn partdesign_bodies_are_recognized_feature_by_feature() {
    let dir = fixtures().join("partdesign");
    let mut profiles = 0;
    for part in ["pd_flange", "pd_plate", "pd_wedge"] {
        for variant in ["uniform2", "raw", "noisy"] {
            let name = format!("{part}.{variant}");
            let m = read_mesh(&dir.join(format!("{name}.ply"))).unwrap();
            let t = truth(&dir.join(format!("{name}.truth.json")));
            let r = recognize(&m, &geometric(), &mut Silent).unwrap();
            profiles += assert_matches(&r, &t, &name);
            for f in r
                .features
                .iter()
                .filter(|f| f.kind.as_str() == "protrusion")
            {
                assert_eq!(f.blends.as_deref(), Some(&[][..]), "{name}: boss {}", f.id);
                assert_eq!(f.draft_deg, Some(0.0), "{name}: boss {}", f.id);
            }
        }
    }
    // 8 + 10 + 9 features on each of the three meshes, every profile right.
    assert_eq!(profiles, 81);
}

/// Every PartDesign pattern (a PolarPattern of 6 holes on the flange, a LinearPattern of 3
/// pockets on the plate and of 3 pads on the wedge) is one reported pattern of its kind with the
/// right count, holding the features its copies were matched to. The truth names each copy by its
/// pattern (`history.feature`); the count is the copies plus the feature they copy.
#[test]
fn partdesign_patterns_are_reported_as_one_pattern_with_their_count() {
    let mut checked = 0;
    for body in ["pd_flange", "pd_plate", "pd_wedge"] {
        for variant in ["uniform2", "raw", "noisy"] {
            let dir = fixtures().join("partdesign");
            let t = truth(&dir.join(format!("{body}.{variant}.truth.json")));
            let mesh = read_mesh(&dir.join(format!("{body}.{variant}.ply"))).unwrap();
            let report = recognize(&mesh, &geometric(), &mut Silent).unwrap();
            let mut by_pattern: std::collections::BTreeMap<String, Vec<&serde_json::Value>> =
                Default::default();
            for tf in t["features"].as_array().unwrap() {
                let h = &tf["history"];
                if let Some(ty) = h["type"].as_str().filter(|ty| ty.ends_with("Pattern")) {
                    by_pattern.entry(ty.to_string()).or_default().push(tf);
                }
            }
            assert!(!by_pattern.is_empty(), "{body}: the truth names no pattern");
            for (ty, copies) in by_pattern {
                let kind = if ty == "PolarPattern" {
                    "polar"
                } else {
                    "linear"
                };
                let ids: BTreeSet<usize> = copies
                    .iter()
                    .map(|tf| best_match(&report, &true_vertices(tf)).0.id)
                    .collect();
                let found = report
                    .patterns
                    .iter()
                    .find(|p| p.kind == kind && ids.iter().all(|i| p.features.contains(i)));
                let p = found.unwrap_or_else(|| {
                    panic!(
                        "{body}.{variant}: no {kind} pattern holds {ids:?}: {:?}",
                        report.patterns
                    )
                });
                assert_eq!(p.count, copies.len() + 1, "{body}.{variant}: {p:?}");
                assert_eq!(p.features.len(), p.count);
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 9);
}

/// The report's `base` is the stock each fixture was modelled from: a block's extrusion along
/// its thickness (the axis of its two largest faces) with its 60 x 40 rectangle and 20 mm
/// height, a disk's or a shaft's revolution with its radius (and a shaft's axis), within 1% (or
/// 0.5 degree), on every mesh but the scans.
#[test]
fn the_base_is_the_stock_each_fixture_was_made_from() {
    let mut checked = 0;
    for variant in ["uniform2", "raw", "noisy"] {
        each_truth(variant, |path, t| {
            let b = &t["base"];
            let kind = b["kind"].as_str().unwrap_or("");
            let dims: Vec<f64> = b["dims"]
                .as_array()
                .map(|d| d.iter().filter_map(|x| x.as_f64()).collect())
                .unwrap_or_default();
            let mesh = read_mesh(path).unwrap();
            let report = recognize(&mesh, &geometric(), &mut Silent).unwrap();
            let base = report.base.as_ref().expect("a base");
            let near = |a: f64, b: f64| (a - b).abs() <= 0.01 * b;
            let name = path.display();
            match kind {
                "block" => {
                    let mut d = dims.clone();
                    d.sort_by(f64::total_cmp);
                    assert_eq!(
                        base.kind,
                        shape_terra::report::BaseKind::Extrusion,
                        "{name}"
                    );
                    assert!(near(base.height, d[0]), "{name}: height {}", base.height);
                    assert_eq!(base.cross_section.shape, "rectangle", "{name}");
                    let w = base.cross_section.dimensions["width"];
                    let l = base.cross_section.dimensions["length"];
                    assert!(near(w, d[1]) && near(l, d[2]), "{name}: {w} x {l}");
                }
                "disk" | "shaft" => {
                    assert_eq!(
                        base.kind,
                        shape_terra::report::BaseKind::Revolution,
                        "{name}"
                    );
                    let r = base.cross_section.dimensions["radius"];
                    assert!(near(r, dims[0]), "{name}: radius {r}");
                    if let Some(axis) = b["axis"].as_array() {
                        let a: Vec<f64> = axis.iter().map(|x| x.as_f64().unwrap()).collect();
                        let c = (0..3).map(|k| a[k] * base.direction[k]).sum::<f64>().abs();
                        assert!(
                            c > 0.5f64.to_radians().cos(),
                            "{name}: axis {:?}",
                            base.direction
                        );
                    }
                }
                _ => return,
            }
            checked += 1;
        });
    }
    assert!(checked >= 100, "{checked}");
}
