//! Meshes as users have them: parts that touch themselves at a vertex or along an edge,
//! unwelded triangle soups, parts modelled in metres. Each is made from a fixture of known
//! features (two_pockets_boss: a circular pocket 8 deep, a rectangular pocket 6 deep, a
//! hexagonal boss 10 high) and must give that fixture's features, on the input's vertices.
//!
//! `tests/data/two_pockets_boss_soup.obj` is `fixtures/combo/two_pockets_boss.raw.ply` written
//! as a soup: vertex `3 f + k` is corner `k` of triangle `f`, coordinates printed `%.6g`.

use shape_terra::pipeline::Silent;
use shape_terra::report::Report;
use shape_terra::{Mesh, Params, read_mesh, recognize};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn raw_part() -> Mesh {
    read_mesh(&root().join("fixtures/combo/two_pockets_boss.raw.ply")).unwrap()
}

/// (kind, height, shape) of each feature, sorted, heights multiplied by `scale`.
fn summary(r: &Report, scale: f64) -> Vec<(String, i64, String)> {
    let mut s: Vec<_> = r
        .features
        .iter()
        .map(|f| {
            (
                f.kind.as_str().to_string(),
                (f.height * scale * 1000.0).round() as i64,
                f.cross_section.shape.clone(),
            )
        })
        .collect();
    s.sort();
    s
}

fn vertex_sets(r: &Report) -> BTreeSet<Vec<u32>> {
    r.features.iter().map(|f| f.vertices.clone()).collect()
}

/// The part's three features, as the fixture's truth gives them (heights in mm x 1000).
fn expected() -> Vec<(String, i64, String)> {
    vec![
        ("pocket".into(), 6000, "rectangle".into()),
        ("pocket".into(), 8000, "circle".into()),
        ("protrusion".into(), 10000, "hexagon".into()),
    ]
}

fn no_heat_failure(r: &Report) {
    assert!(
        !r.warnings.iter().any(|w| w.contains("heat stages failed")),
        "{:?}",
        r.warnings
    );
    for f in &r.features {
        assert!(f.height > 0.0);
        assert!(
            !(f.cross_section.shape == "polygon"
                && f.cross_section.dimensions.get("sides") == Some(&2.0))
        );
    }
}

/// `m` and a copy moved by `offset`, the copy's vertices that land on `m`'s shared with it;
/// returns the mesh and, for each vertex of the copy, its index.
fn with_copy(m: &Mesh, offset: [f64; 3]) -> (Mesh, Vec<u32>) {
    let mut positions = m.positions.clone();
    let mut index = Vec::new();
    for p in &m.positions {
        let q = [p[0] + offset[0], p[1] + offset[1], p[2] + offset[2]];
        let at = m.positions.iter().position(|&x| x == q);
        index.push(at.unwrap_or_else(|| {
            positions.push(q);
            positions.len() - 1
        }) as u32);
    }
    let mut triangles = m.triangles.clone();
    triangles.extend(m.triangles.iter().map(|t| t.map(|v| index[v as usize])));
    (Mesh::new(positions, triangles), index)
}

/// The corner of the block under the boss at (x max, y max) and its height: the top of the
/// block there.
fn block_corner(m: &Mesh) -> [f64; 3] {
    let b = m.bbox().unwrap();
    m.positions
        .iter()
        .copied()
        .filter(|p| p[0] == b.max[0] && p[1] == b.max[1])
        .max_by(|a, c| a[2].total_cmp(&c[2]))
        .unwrap()
}

/// Checks a two-copies part: six features, each copy's three on its own vertices, the heat
/// stages run, and the repair named in the warnings.
fn assert_two_copies(m: &Mesh, index: &[u32], single: &Report, r: &Report, what: &str) {
    no_heat_failure(r);
    assert!(
        r.warnings.iter().any(|w| w.contains(what)),
        "no {what:?} in {:?}",
        r.warnings
    );
    let mut twice = expected();
    twice.extend(expected());
    twice.sort();
    assert_eq!(summary(r, 1.0), twice);
    let got = vertex_sets(r);
    for f in &single.features {
        assert!(got.contains(&f.vertices), "copy A's {:?}", f.kind);
        let mut moved: Vec<u32> = f.vertices.iter().map(|&v| index[v as usize]).collect();
        moved.sort_unstable();
        assert!(got.contains(&moved), "copy B's {:?}", f.kind);
    }
    // Every vertex is in a feature or left over, none twice in the leftover.
    let left: BTreeSet<u32> = r.leftover.iter().copied().collect();
    assert_eq!(left.len(), r.leftover.len());
    assert!(left.iter().all(|&v| (v as usize) < m.n_vertices()));
}

#[test]
fn a_part_touching_itself_at_a_vertex_is_split_there_and_recognized() {
    let part = raw_part();
    let single = recognize(&part, &Params::default(), &mut Silent).unwrap();
    assert_eq!(summary(&single, 1.0), expected());
    let b = part.bbox().unwrap();
    let c = block_corner(&part);
    // The copy's bottom corner at (x min, y min) on the block's top corner.
    let (m, index) = with_copy(&part, [c[0] - b.min[0], c[1] - b.min[1], c[2] - b.min[2]]);
    assert_eq!(
        m.n_vertices(),
        2 * part.n_vertices() - 1,
        "one shared vertex"
    );
    let v = shape_terra::mesh::validate(&m).unwrap();
    assert_eq!((v.non_manifold_vertices, v.non_manifold_edges), (1, 0));
    let r = recognize(&m, &Params::default(), &mut Silent).unwrap();
    assert_two_copies(&m, &index, &single, &r, "1 non-manifold vertices");
}

#[test]
fn a_part_touching_itself_along_an_edge_is_split_there_and_recognized() {
    let part = raw_part();
    let single = recognize(&part, &Params::default(), &mut Silent).unwrap();
    let b = part.bbox().unwrap();
    // The copy's vertical edge at (x min, y min) on the block's edge at (x max, y max).
    let (m, index) = with_copy(&part, [b.max[0] - b.min[0], b.max[1] - b.min[1], 0.0]);
    assert_eq!(m.n_vertices(), 2 * part.n_vertices() - 2, "one shared edge");
    let v = shape_terra::mesh::validate(&m).unwrap();
    assert_eq!((v.non_manifold_vertices, v.non_manifold_edges), (0, 1));
    let r = recognize(&m, &Params::default(), &mut Silent).unwrap();
    assert_two_copies(&m, &index, &single, &r, "1 non-manifold edges");
    // `--method paper` needs the heat stages: it now runs instead of stopping.
    let mut paper = Params::default();
    paper.method = shape_terra::params::Method::Paper;
    recognize(&m, &paper, &mut Silent).expect("the paper's method on a split part");
}

#[test]
fn an_unwelded_soup_is_welded_at_its_precision_and_gives_the_welded_parts_features() {
    let part = raw_part();
    let single = recognize(&part, &Params::default(), &mut Silent).unwrap();
    let soup = read_mesh(&root().join("tests/data/two_pockets_boss_soup.obj")).unwrap();
    assert_eq!(soup.n_vertices(), 3 * part.n_faces());
    let t = std::time::Instant::now();
    let r = recognize(&soup, &Params::default(), &mut Silent).unwrap();
    let seconds = t.elapsed().as_secs_f64();
    no_heat_failure(&r);
    let w = r
        .warnings
        .iter()
        .find(|w| w.contains("not welded"))
        .unwrap_or_else(|| panic!("no weld warning in {:?}", r.warnings));
    // The tolerance: 4 units of the 6th digit at the part's scale (60): 4e-4.
    assert!(w.contains("tolerance of 4.000e-4"), "{w}");
    assert!(w.contains("6 significant digits"), "{w}");
    assert!(
        w.contains(&format!("welded into {}", part.n_vertices())),
        "{w}"
    );
    assert_eq!(summary(&r, 1.0), expected());
    // Each feature holds every soup corner of the part's feature: corner k of triangle f.
    for f in &single.features {
        let inside: BTreeSet<u32> = f.vertices.iter().copied().collect();
        let corners: Vec<u32> = (0..3 * part.n_faces() as u32)
            .filter(|&c| inside.contains(&part.triangles[(c / 3) as usize][(c % 3) as usize]))
            .collect();
        assert!(
            r.features.iter().any(|g| g.vertices == corners),
            "the soup's {:?}",
            f.kind
        );
    }
    // Heights agree to the rounding of the coordinates.
    for (a, b) in single.features.iter().zip(&r.features) {
        assert!(
            (a.height - b.height).abs() < 1e-3,
            "{} {}",
            a.height,
            b.height
        );
    }
    assert!(seconds < 60.0, "{seconds} s");
}

/// A soup of pairs of triangles (each pair a 4-vertex component): before the weld, each
/// component got a refinement and an eigensolve of its own (minutes on a few thousand).
#[test]
fn a_soup_of_small_pieces_is_welded_not_solved_piece_by_piece() {
    let part = raw_part();
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for pair in part.triangles.chunks(2) {
        let mut ids: Vec<u32> = Vec::new();
        let mut local = |v: u32, positions: &mut Vec<[f64; 3]>| -> u32 {
            if let Some(i) = ids.iter().position(|&x| x == v) {
                return (positions.len() - ids.len() + i) as u32;
            }
            ids.push(v);
            positions.push(part.positions[v as usize]);
            (positions.len() - 1) as u32
        };
        for t in pair {
            let nt = [
                local(t[0], &mut positions),
                local(t[1], &mut positions),
                local(t[2], &mut positions),
            ];
            triangles.push(nt);
        }
    }
    let soup = Mesh::new(positions, triangles);
    assert!(shape_terra::mesh::components(&soup).1 > 50);
    let r = recognize(&soup, &Params::default(), &mut Silent).unwrap();
    no_heat_failure(&r);
    assert!(r.warnings.iter().any(|w| w.contains("not welded")));
    assert_eq!(summary(&r, 1.0), expected());
}

#[test]
fn a_part_in_metres_gives_the_millimetre_parts_features_in_metres() {
    let part = raw_part();
    let single = recognize(&part, &Params::default(), &mut Silent).unwrap();
    assert_eq!(single.input.units, "mm");
    assert!(!single.warnings.iter().any(|w| w.contains("units")));
    let metres = Mesh::new(
        part.positions.iter().map(|p| p.map(|x| x * 1e-3)).collect(),
        part.triangles.clone(),
    );
    let r = recognize(&metres, &Params::default(), &mut Silent).unwrap();
    no_heat_failure(&r);
    assert_eq!(r.input.units, "m");
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("read as metres") && w.contains("under 1")),
        "{:?}",
        r.warnings
    );
    assert_eq!(summary(&r, 1000.0), expected());
    assert_eq!(vertex_sets(&r), vertex_sets(&single));
    for (a, b) in single.features.iter().zip(&r.features) {
        assert_eq!(a.vertices, b.vertices, "same order");
        assert!((b.height * 1e3 - a.height).abs() < 1e-9 * a.height);
        assert!((b.cross_section.area * 1e6 - a.cross_section.area).abs() < 1e-9 * a.height);
    }
    // Given units are reported as given, without a guess.
    let mut p = Params::default();
    p.set_text("units", "in").unwrap();
    let r = recognize(&metres, &p, &mut Silent).unwrap();
    assert_eq!(r.input.units, "in");
    assert_eq!(r.params["units"], "in");
    assert!(!r.warnings.iter().any(|w| w.contains("metres")));
}

/// The command line: `--units`, `info`'s pinched-vertex count, the eigensolver's options.
#[test]
fn the_command_line_takes_units_and_counts_pinched_vertices() {
    let bin = env!("CARGO_BIN_EXE_shape-terra");
    let dir = std::env::temp_dir().join(format!("shape-terra-robust-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let part = raw_part();
    let c = block_corner(&part);
    let b = part.bbox().unwrap();
    let (m, _) = with_copy(&part, [c[0] - b.min[0], c[1] - b.min[1], c[2] - b.min[2]]);
    let path: PathBuf = dir.join("pinched.obj");
    crate::support::write_obj(&m, &path);
    let out = std::process::Command::new(bin)
        .args(["info", path.to_str().unwrap(), "--json", "-"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["non_manifold_vertices"], 1);
    assert_eq!(j["non_manifold_edges"], 0);
    let soup = root().join("tests/data/two_pockets_boss_soup.obj");
    let out = std::process::Command::new(bin)
        .args(["info", soup.to_str().unwrap(), "--json", "-"])
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["components"], 156);
    let said = j["warnings"].as_array().unwrap().iter().any(|w| {
        let w = w.as_str().unwrap();
        w.starts_with("not welded")
            && w.contains("into 80 vertices, 0 boundary edges and 1 components")
    });
    assert!(said, "{}", j["warnings"]);
    let out = std::process::Command::new(bin)
        .args(["-q", "recognize", path.to_str().unwrap(), "--json", "-"])
        .args(["--units", "cm", "--skip-heat"])
        .args([
            "--param",
            "eigen_subspace=400",
            "--param",
            "eigen_max_restarts=50",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["input"]["units"], "cm");
    assert_eq!(j["params"]["eigen_subspace"], 400);
    assert_eq!(j["params"]["eigen_max_restarts"], 50);
    assert_eq!(j["features"].as_array().unwrap().len(), 6);
    let out = std::process::Command::new(bin)
        .args(["recognize", path.to_str().unwrap(), "--units", "furlong"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "a clap error");
    let out = std::process::Command::new(bin)
        .arg("params")
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for name in [
        "eigen_max_restarts",
        "eigen_subspace",
        "eigen_block",
        "units",
    ] {
        assert!(j.get(name).is_some(), "params lacks {name}");
    }
    // `heat` on a soup: every copy of a welded vertex carries its retention (none is left at
    // the "not analysed" -1).
    let soup = root().join("tests/data/two_pockets_boss_soup.obj");
    let ply = dir.join("soup_heat.ply");
    let out = std::process::Command::new(bin)
        .args([
            "-q",
            "heat",
            soup.to_str().unwrap(),
            "--out",
            ply.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&ply).unwrap();
    let body = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    // x y z retention_level retention_value quality, little-endian f32.
    let levels: Vec<f32> = (0..468)
        .map(|v| {
            let at = body + 24 * v + 12;
            f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap())
        })
        .collect();
    assert!(levels.iter().all(|&l| l >= 0.0), "{levels:?}");
    std::fs::remove_dir_all(&dir).ok();
}
