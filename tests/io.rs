//! Mesh readers: every format and variant gives the same box; every malformed file gives its
//! own error, at the right line or byte. The files are written by scripts/make_malformed.py.

use shape_terra::Mesh;
use shape_terra::io::{
    Format, Location, ReadError, ReadOptions, detect_format, parse_as, parse_mesh, read_mesh,
    read_mesh_warned, read_mesh_with,
};
use shape_terra::mesh::validate;
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn malformed_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/malformed")
        .join(name)
}

/// The box of scripts/make_malformed.py: corners in order of first appearance in the fanned
/// triangle list, and that list.
fn the_box() -> Mesh {
    let positions = vec![
        [-1.25, 0.5, 3.0],
        [-1.25, 1.0, 3.0],
        [1.25, 1.0, 3.0],
        [1.25, 0.5, 3.0],
        [-1.25, 0.5, 6.0],
        [1.25, 0.5, 6.0],
        [1.25, 1.0, 6.0],
        [-1.25, 1.0, 6.0],
    ];
    let quads = [
        [0, 1, 2, 3],
        [4, 5, 6, 7],
        [0, 3, 5, 4],
        [2, 1, 7, 6],
        [3, 2, 6, 5],
        [0, 4, 7, 1],
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    Mesh::new(positions, triangles)
}

const VALID: &[&str] = &[
    "box_ascii.stl",
    "box_binary.stl",
    "box_binary_solid_header.stl",
    "box_crlf.stl",
    "box_ascii.ply",
    "box_le.ply",
    "box_be.ply",
    "box_le_ushort.ply",
    "box_le_empty_element_huge_count.ply",
    "box.obj",
    "box.off",
    "box_coff.off",
    "box_noff.off",
    "box_small.dat",
    "box_large.nas",
    "box_free.bdf",
    "box_tabs_elements_first.dat",
    "box_obj_named.stl",
    "box_ply_named.obj",
    "box_stl_binary_named.dat",
    "box_off_no_extension",
    "box_nastran.txt",
    // Accepted since issue 11, item 5 (see the tests below for their warnings).
    "box_continued_unknown.obj",
    "box_utf16le.obj",
    "box_utf16be.obj",
    "box_created_by.ply",
    "box_glued.off",
    "box_free_format.off",
    "box_headerless.off",
];

#[test]
fn every_format_and_variant_gives_the_same_box() {
    let expected = the_box();
    for name in VALID {
        let mesh = read_mesh(&data(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(mesh, expected, "{name}");
    }
}

#[test]
fn the_box_is_closed_outward_and_has_the_right_area_and_volume() {
    // Geometry known from its construction: 2.5 x 0.5 x 3.
    let mesh = read_mesh(&data("box_small.dat")).unwrap();
    let v = validate(&mesh).unwrap();
    assert_eq!((v.vertices, v.faces, v.components), (8, 12, 1));
    assert_eq!((v.boundary_edges, v.non_manifold_edges), (0, 0));
    assert!((mesh.area() - 2.0 * (2.5 * 0.5 + 2.5 * 3.0 + 0.5 * 3.0)).abs() < 1e-12);
    assert!((mesh.signed_volume() - 2.5 * 0.5 * 3.0).abs() < 1e-12);
}

#[test]
fn content_decides_where_the_extension_lies_or_is_missing() {
    let cases = [
        ("box_obj_named.stl", Some("stl"), Format::Obj),
        ("box_ply_named.obj", Some("obj"), Format::Ply),
        ("box_stl_binary_named.dat", Some("dat"), Format::Stl),
        ("box_off_no_extension", None, Format::Off),
        ("box_nastran.txt", Some("txt"), Format::Nastran),
        ("box_binary_solid_header.stl", None, Format::Stl),
        ("box_ascii.stl", None, Format::Stl),
        ("box.obj", None, Format::Obj),
        ("box_large.nas", None, Format::Nastran),
        ("box_free.bdf", Some("dat"), Format::Nastran),
        ("box_utf16le.obj", None, Format::Obj),
        ("box_utf16be.obj", None, Format::Obj),
        ("box_glued.off", None, Format::Off),
        ("box_headerless.off", Some("off"), Format::Off),
    ];
    for (name, ext, format) in cases {
        let bytes = std::fs::read(data(name)).unwrap();
        assert_eq!(detect_format(&bytes, ext), Some(format), "{name}");
    }
    // A headerless OFF starts with its counts: only the extension tells it.
    let bytes = std::fs::read(data("box_headerless.off")).unwrap();
    assert_eq!(detect_format(&bytes, None), None);
}

/// The reader's warnings for a file, each of which starts with the path.
fn warnings(name: &str) -> Vec<String> {
    let path = data(name);
    let read = read_mesh_warned(&path, &ReadOptions::default()).unwrap();
    let prefix = format!("{}: ", path.display());
    read.warnings
        .iter()
        .map(|w| {
            w.strip_prefix(&prefix)
                .unwrap_or_else(|| panic!("{name}: '{w}' does not start with the path"))
                .to_string()
        })
        .collect()
}

#[test]
fn skipped_statements_and_header_lines_are_counted_warnings() {
    assert_eq!(
        warnings("box_continued_unknown.obj"),
        vec![
            "skipped 4 OBJ statements this reader does not use: 'vw' x1 (first at line 15), \
             'usemtl_name_only_here' x1 (first at line 16), 't' x2 (first at line 21)"
                .to_string()
        ]
    );
    assert_eq!(
        warnings("box_created_by.ply"),
        vec![
            "skipped 1 PLY header lines that start with no PLY keyword: 'Created' x1 (first at \
             line 3)"
                .to_string()
        ]
    );
    // The files they vary warn of nothing.
    for name in ["box.obj", "box_ascii.ply", "box.off", "box_small.dat"] {
        assert_eq!(warnings(name), Vec::<String>::new(), "{name}");
    }
}

#[test]
fn reader_warnings_reach_the_report() {
    let mut params = shape_terra::pipeline::Params::default();
    params.skip_heat = true;
    let path = data("box_continued_unknown.obj");
    let report =
        shape_terra::pipeline::recognize_file(&path, &params, &mut shape_terra::pipeline::Silent)
            .unwrap();
    assert!(
        report.warnings[0].starts_with(&format!("{}: skipped 4 OBJ statements", path.display())),
        "{:?}",
        report.warnings
    );
    // The pipeline's own warning (skip_heat) follows the reader's.
    assert_eq!(report.warnings.len(), 2, "{:?}", report.warnings);
}

/// Each triangle with its smallest corner first, sorted: the same surface, wound the same way,
/// whatever corner each triangle starts from and in whatever order.
fn canonical(triangles: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut out: Vec<[u32; 3]> = triangles
        .iter()
        .map(|t| {
            let k = (0..3).min_by_key(|&k| t[k]).unwrap();
            [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
        })
        .collect();
    out.sort();
    out
}

#[test]
fn ply_triangle_strips_give_the_box() {
    let expected = the_box();
    for name in ["box_tristrips.ply", "box_tristrips_le.ply"] {
        let mesh = read_mesh(&data(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(mesh.positions, expected.positions, "{name}");
        // Strips start each triangle elsewhere: same triangles, same winding.
        assert_eq!(
            canonical(&mesh.triangles),
            canonical(&expected.triangles),
            "{name}"
        );
        let v = validate(&mesh).unwrap();
        assert_eq!((v.vertices, v.faces, v.components), (8, 12, 1), "{name}");
        assert_eq!((v.boundary_edges, v.non_manifold_edges), (0, 0), "{name}");
        assert!(
            (mesh.signed_volume() - 2.5 * 0.5 * 3.0).abs() < 1e-12,
            "{name}"
        );
    }
}

fn assert_near(p: [f64; 3], q: [f64; 3], tol: f64, what: &str) {
    for c in 0..3 {
        assert!((p[c] - q[c]).abs() <= tol, "{what}: {p:?} is not {q:?}");
    }
}

#[test]
fn nastran_local_systems_land_in_basic_coordinates() {
    // One GRID in each kind of system (local_systems_point.dat), worked by hand:
    // CORD2R 1: origin (1, 2, 3), z = basic z, x towards C - A = basic y, so y = -basic x.
    // GRID 1 (1, 0, 0) in 1 is (1, 3, 3). CORD2C 2 is system 1 made cylindrical (its points
    // are given in 1): GRID 2 (R 2, theta 90, z 5) is 1 + 2 y + 5 z = (1, 2, 3) + (-2, 0, 0) +
    // (0, 0, 5) = (-1, 2, 8). CORD2S 3 is basic made spherical: GRID 3 (R 2, theta 90,
    // phi 90) is (0, 2, 0). CORD1R 4 runs from GRID 1 towards GRID 2 (z) with GRID 3 in its
    // xz plane: GRID 4 at its origin is GRID 1's point, GRID 5 at z = |G2 - G1| = sqrt(30)
    // is GRID 2's.
    let mesh = read_mesh(&data("local_systems_point.dat")).unwrap();
    let expected = [
        [1.0, 3.0, 3.0],
        [-1.0, 2.0, 8.0],
        [0.0, 2.0, 0.0],
        [1.0, 3.0, 3.0],
        [-1.0, 2.0, 8.0],
    ];
    assert_eq!(mesh.n_vertices(), 5);
    for (k, (&p, q)) in mesh.positions.iter().zip(expected).enumerate() {
        assert_near(p, q, 1e-12, &format!("GRID {}", k + 1));
    }
    assert_eq!(mesh.triangles, vec![[0, 1, 2], [2, 3, 4]]);
    // The box with every GRID in a local system, nested three deep (a CORD2S defined in a
    // CORD2C defined in a CORD2R; a CORD1C through GRIDs in those), cards in any order.
    let mesh = read_mesh(&data("box_local_systems.bdf")).unwrap();
    let expected = the_box();
    assert_eq!(mesh.triangles, expected.triangles);
    for (k, (&p, &q)) in mesh.positions.iter().zip(&expected.positions).enumerate() {
        assert_near(p, q, 1e-9, &format!("vertex {k}"));
    }
    // The same box as written in basic coordinates: the systems are not a no-op.
    let text = std::fs::read_to_string(data("box_local_systems.bdf")).unwrap();
    assert!(
        !text.contains("GRID,17,10,-1.25,1.0,3.0"),
        "GRID 17 is written in system 10"
    );
}

#[test]
fn nastran_superelements_are_separate_parts() {
    let path = data("box_superelements.dat");
    let mesh = read_mesh(&path).unwrap();
    let boxed = the_box();
    let v = validate(&mesh).unwrap();
    assert_eq!((v.vertices, v.faces, v.components), (16, 24, 2));
    assert_eq!(&mesh.positions[..8], &boxed.positions[..]);
    for (p, q) in mesh.positions[8..].iter().zip(&boxed.positions) {
        assert_eq!(*p, [q[0] + 10.0, q[1], q[2]]);
    }
    assert_eq!(&mesh.triangles[..12], &boxed.triangles[..]);
    for (t, u) in mesh.triangles[12..].iter().zip(&boxed.triangles) {
        assert_eq!(*t, u.map(|i| i + 8));
    }
    assert_eq!(
        warnings("box_superelements.dat"),
        vec![
            "read 1 superelement partition(s) (SUPER=1 at line 26) apart from the main bulk \
             data: each has its own GRID ids and is its own part of the mesh"
                .to_string()
        ]
    );
}

/// Our STL reader against stl_io on the same files: same triangles, corner by corner.
#[test]
fn stl_matches_stl_io() {
    for name in ["box_ascii.stl", "box_binary.stl"] {
        let bytes = std::fs::read(data(name)).unwrap();
        let ours = parse_as(&bytes, Format::Stl).unwrap();
        let theirs = stl_io::read_stl(&mut std::io::Cursor::new(&bytes)).unwrap();
        assert_eq!(theirs.faces.len(), ours.n_faces(), "{name}");
        for (f, face) in theirs.faces.iter().enumerate() {
            for k in 0..3 {
                let p = theirs.vertices[face.vertices[k]];
                let q = ours.positions[ours.triangles[f][k] as usize];
                for c in 0..3 {
                    assert_eq!(p[c] as f64, q[c], "{name} face {f}");
                }
            }
        }
    }
}

/// Our PLY reader against ply-rs on the same files: same vertices and faces.
#[test]
fn ply_matches_ply_rs() {
    use ply_rs::parser::Parser;
    use ply_rs::ply::{DefaultElement, Property};
    for name in ["box_ascii.ply", "box_le.ply", "box_be.ply"] {
        let bytes = std::fs::read(data(name)).unwrap();
        let ours = parse_as(&bytes, Format::Ply).unwrap();
        let ply = Parser::<DefaultElement>::new()
            .read_ply(&mut std::io::Cursor::new(&bytes))
            .unwrap();
        let real = |p: &Property| match p {
            Property::Float(v) => *v as f64,
            Property::Double(v) => *v,
            other => panic!("{other:?}"),
        };
        let vertices = &ply.payload["vertex"];
        assert_eq!(vertices.len(), ours.n_vertices(), "{name}");
        for (v, e) in vertices.iter().enumerate() {
            let p = [real(&e["x"]), real(&e["y"]), real(&e["z"])];
            assert_eq!(p, ours.positions[v], "{name} vertex {v}");
        }
        let mut fanned = Vec::new();
        for e in &ply.payload["face"] {
            let idx: Vec<u32> = match &e["vertex_indices"] {
                Property::ListInt(l) => l.iter().map(|&i| i as u32).collect(),
                Property::ListUInt(l) => l.clone(),
                other => panic!("{other:?}"),
            };
            for k in 1..idx.len() - 1 {
                fanned.push([idx[0], idx[k], idx[k + 1]]);
            }
        }
        assert_eq!(fanned, ours.triangles, "{name}");
    }
}

#[test]
fn nastran_implicit_exponents_in_small_field() {
    // box_small.dat spells every coordinate with an implicit exponent ("5.-1", "1.25+0").
    let text = std::fs::read_to_string(data("box_small.dat")).unwrap();
    assert!(text.contains("5.-1") && text.contains("-1.25+0"));
    let mesh = read_mesh(&data("box_small.dat")).unwrap();
    assert_eq!(mesh.positions[0], [-1.25, 0.5, 3.0]);
    // And a hand-written card: 7.0-3 is 7.0e-3, 1.+2 is 100, -2.5-1 is -0.25.
    let one = b"GRID,1,,7.0-3,1.+2,-2.5-1\nGRID,2,,1.,0.,0.\nGRID,3,,0.,1.,0.\nCTRIA3,1,1,1,2,3\n";
    let m = parse_mesh(one, None).unwrap();
    assert_eq!(m.positions[0], [7.0e-3, 100.0, -0.25]);
}

#[test]
fn nastran_small_large_and_free_field_are_equivalent() {
    let small = read_mesh(&data("box_small.dat")).unwrap();
    for name in [
        "box_large.nas",
        "box_free.bdf",
        "box_tabs_elements_first.dat",
    ] {
        assert_eq!(read_mesh(&data(name)).unwrap(), small, "{name}");
    }
}

#[test]
fn tolerance_weld_merges_a_rounded_corner() {
    let path = data("box_rounded.stl");
    let exact = read_mesh(&path).unwrap();
    assert_eq!(
        exact.n_vertices(),
        9,
        "exact weld keeps the moved corner apart"
    );
    let welded = read_mesh_with(&path, &ReadOptions::with_weld_tolerance(1e-6)).unwrap();
    let expected = the_box();
    assert_eq!(welded.triangles, expected.triangles);
    for (p, q) in welded.positions.iter().zip(&expected.positions) {
        for c in 0..3 {
            assert!((p[c] - q[c]).abs() <= 1e-6);
        }
    }
    let bad = read_mesh_with(&path, &ReadOptions::with_weld_tolerance(-1.0)).unwrap_err();
    assert!(bad.to_string().contains("weld tolerance must be positive"));
}

#[test]
fn errors_name_the_file_and_the_line() {
    let path = malformed_path("obj_index_zero.obj");
    let e = read_mesh(&path).unwrap_err();
    let text = e.to_string();
    assert!(text.starts_with(&path.display().to_string()), "{text}");
    assert!(
        text.contains(": line 23: vertex index 0 is invalid"),
        "{text}"
    );
    let missing = read_mesh(&malformed_path("no_such_file.stl")).unwrap_err();
    assert!(matches!(missing, ReadError::Io { .. }));
}

/// Reads a malformed file and checks its error: where, and a key phrase of the message.
fn check(name: &str, at: Location, phrase: &str) {
    match read_mesh(&malformed_path(name)) {
        Ok(m) => panic!(
            "{name}: read as a mesh of {} vertices and {} triangles",
            m.n_vertices(),
            m.n_faces()
        ),
        Err(ReadError::Parse { source, .. }) => {
            assert_eq!(source.at, at, "{name}: {source}");
            assert!(
                source.message.contains(phrase),
                "{name}: '{}' lacks '{phrase}'",
                source.message
            );
        }
        Err(e) => panic!("{name}: {e}"),
    }
}

/// Byte offset of the body of a PLY file (just after `end_header\n`).
fn ply_body(name: &str) -> u64 {
    let b = std::fs::read(malformed_path(name)).unwrap();
    let i = b.windows(11).position(|w| w == b"end_header\n").unwrap();
    (i + 11) as u64
}

macro_rules! malformed {
    ($($test:ident: $file:literal => $at:expr, $phrase:literal;)*) => {
        $(
            #[test]
            fn $test() {
                check($file, $at, $phrase);
            }
        )*
        /// Every file of the corpus has its test above, and every test its file.
        #[test]
        fn corpus_and_tests_agree() {
            let mut files: Vec<String> = std::fs::read_dir(malformed_path(""))
                .unwrap()
                .map(|e| e.unwrap().file_name().into_string().unwrap())
                .collect();
            files.sort();
            let mut tested = vec![$($file.to_string()),*];
            tested.sort();
            assert_eq!(files, tested);
            assert!(files.len() >= 30);
        }
    };
}

use Location::{Byte, Line, Whole};

malformed! {
    empty_stl: "empty.stl" => Whole, "empty file";
    empty_dat: "empty.dat" => Whole, "empty file";
    unknown_format: "unknown_format.bin" => Whole, "cannot tell the mesh format";

    stl_truncated: "stl_truncated.stl" => Byte(80), "declares 12 triangles but holds only 664 bytes";
    stl_huge_count: "stl_huge_count.stl" => Byte(80),
        "declares 4000000000 triangles but holds only 84 bytes";
    stl_count_too_small: "stl_count_too_small.stl" => Byte(634),
        "declares 11 triangles (634 bytes) but holds 684 bytes";
    stl_short_header: "stl_short_header.stl" => Byte(50), "binary STL too short: 50 bytes";
    stl_binary_nan: "stl_binary_nan.stl" => Byte(84 + 3 * 50 + 24),
        "triangle 3 has a non-finite coordinate NaN";
    stl_ascii_nan: "stl_ascii_nan.stl" => Line(11), "x coordinate 'nan' is not finite";
    stl_ascii_truncated: "stl_ascii_truncated.stl" => Line(12), "file ends inside a facet";
    stl_ascii_misspelt: "stl_ascii_misspelt.stl" => Line(4),
        "expected 'vertex' or 'endloop', found 'vertx'";
    stl_ascii_two_vertices: "stl_ascii_two_vertices.stl" => Line(3),
        "facet loop has 2 vertices";
    stl_ascii_non_utf8: "stl_ascii_non_utf8.stl" => Line(4), "not valid UTF-8";
    stl_ascii_no_facets: "stl_ascii_no_facets.stl" => Whole, "no triangles in this STL file";

    ply_bad_magic: "ply_bad_magic.ply" => Line(1), "the first line must be 'ply'";
    ply_bad_format: "ply_bad_format.ply" => Line(2),
        "unknown PLY format 'binary_middle_endian'";
    ply_bad_property_type: "ply_bad_property_type.ply" => Line(6),
        "unknown property type 'flaot'";
    ply_no_end_header: "ply_no_end_header.ply" => Line(9), "without 'end_header'";
    ply_negative_count: "ply_negative_count.ply" => Line(4),
        "element count must be a non-negative integer, got '-8'";
    ply_no_format: "ply_no_format.ply" => Line(10), "no 'format' line";
    ply_huge_vertex_count: "ply_huge_vertex_count.ply" => Byte(ply_body("ply_huge_vertex_count.ply")),
        "declares 4000000000 'vertex' elements of at least 12 bytes";
    ply_huge_face_count_ascii: "ply_huge_face_count_ascii.ply" => Line(9),
        "declares 99999999999 'face' elements";
    ply_list_255_short: "ply_list_255_short.ply" => Byte(ply_body("ply_list_255_short.ply") + 96),
        "a list of 255 values";
    ply_index_out_of_range: "ply_index_out_of_range.ply" => Line(20),
        "vertex index 8 is out of range";
    ply_binary_index_out_of_range: "ply_binary_index_out_of_range.ply"
        => Byte(ply_body("ply_binary_index_out_of_range.ply") + 96 + 1 + 8),
        "vertex index 99 is out of range";
    ply_truncated_ascii: "ply_truncated_ascii.ply" => Line(23),
        "the file ends after 4 of the 6 'face' elements";
    ply_truncated_binary: "ply_truncated_binary.ply"
        => Byte(ply_body("ply_truncated_binary.ply") + 96 + 4 * 17),
        "runs past the end of the file";
    ply_no_z: "ply_no_z.ply" => Line(4), "lacks property x, y or z";
    ply_nan_ascii: "ply_nan_ascii.ply" => Line(12), "y coordinate 'NaN' is not finite";
    ply_property_before_element: "ply_property_before_element.ply" => Line(3),
        "a property before any element";
    ply_face_two_vertices: "ply_face_two_vertices.ply" => Line(20),
        "a face needs at least 3 vertices, this one has 2";
    ply_points_only: "ply_points_only.ply" => Whole, "no triangles in this PLY file (8 vertices)";
    ply_misspelt_property: "ply_misspelt_property.ply" => Line(4),
        "lacks property x, y or z (line 7, starting 'proprety', was skipped as no PLY keyword)";
    ply_tristrips_bad_index: "ply_tristrips_bad_index.ply" => Line(19),
        "vertex index -2 is out of range (the file declares 8 vertices); -1 restarts a strip";
    ply_float_indices: "ply_float_indices.ply" => Line(10), "face indices must be of an integer type";

    obj_index_zero: "obj_index_zero.obj" => Line(23), "vertex index 0 is invalid";
    obj_index_out_of_range: "obj_index_out_of_range.obj" => Line(23),
        "vertex index 9 is out of range (the file defines 8 vertices)";
    obj_relative_too_far: "obj_relative_too_far.obj" => Line(4),
        "relative vertex index -9 reaches before the first vertex";
    obj_nan: "obj_nan.obj" => Line(8), "y coordinate 'nan' is not finite";
    obj_non_utf8: "obj_non_utf8.obj" => Line(8), "not valid UTF-8 text (byte 0xE9";
    obj_face_two_corners: "obj_face_two_corners.obj" => Line(23),
        "a face needs at least 3 vertices, this one has 2";
    obj_bad_corner: "obj_bad_corner.obj" => Line(23), "'x/2' does not start with a vertex index";
    obj_missing_coordinate: "obj_missing_coordinate.obj" => Line(8), "missing z coordinate";
    obj_continued_bad_corner: "obj_continued_bad_corner.obj" => Line(24),
        "'x/2' does not start with a vertex index";
    obj_vertex_without_keyword: "obj_vertex_without_keyword.obj" => Line(8),
        "a statement starts with '1.25', a number: is its keyword ('v') missing?";
    obj_utf16_unpaired_surrogate: "obj_utf16_unpaired_surrogate.obj" => Line(18),
        "not valid UTF-16 text: unpaired surrogate 0xD800";
    obj_points_only: "obj_points_only.obj" => Whole, "no triangles in this OBJ file (3 vertices)";

    off_huge_counts: "off_huge_counts.off" => Line(2),
        "declares 4000000000 vertices and 4000000000 faces, more than the";
    off_negative_count: "off_negative_count.off" => Line(3),
        "vertex count must be a non-negative integer, got '-8'";
    off_truncated: "off_truncated.off" => Line(14), "the file ends after 3 of the 6 faces";
    off_index_out_of_range: "off_index_out_of_range.off" => Line(12),
        "vertex index 8 is out of range";
    off_4d: "off_4d.off" => Line(1), "'4OFF'";
    off_binary: "off_binary.off" => Line(1), "binary OFF is not supported";
    off_face_too_few: "off_face_too_few.off" => Line(17),
        "the file ends inside face 6 of 6: it declares 4 vertices and lists 2";
    off_glued_bad_count: "off_glued_bad_count.off" => Line(1),
        "vertex count must be a non-negative integer, got '8x'";
    off_headerless_truncated: "off_headerless_truncated.off" => Line(12),
        "the file ends after 3 of the 6 faces";
    off_nan: "off_nan.off" => Line(4), "y coordinate 'inf' is not finite";

    nastran_unknown_grid: "nastran_unknown_grid.dat" => Line(17),
        "refers to GRID 4242 which is not defined";
    nastran_ctria3_missing_field: "nastran_ctria3_missing_field.dat" => Line(18),
        "CTRIA3 lacks grid G3 (field 6)";
    nastran_bad_exponent: "nastran_bad_exponent.dat" => Line(9),
        "GRID 2 coordinate X1 '1.25+' is not a finite Nastran real";
    nastran_duplicate_grid: "nastran_duplicate_grid.dat" => Line(8),
        "GRID 1001 is defined twice (first at line 7)";
    nastran_nonzero_cp: "nastran_nonzero_cp.dat" => Line(9),
        "GRID 2 is given in coordinate system CP=5, which no CORD2R/C/S or CORD1R/C/S card defines";
    nastran_cord_cycle: "nastran_cord_cycle.dat" => Line(3),
        "CORD2R 1 is defined through itself (systems 1 -> 2 -> 1)";
    nastran_cord_collinear: "nastran_cord_collinear.dat" => Line(4),
        "CORD2S 7: its points A, B and C (origin, z axis, xz plane) coincide or are collinear";
    nastran_replication: "nastran_replication.bdf" => Line(6),
        "replication ('=') of the GRID card at line 4 is not supported";
    nastran_super_unknown_grid: "nastran_super_unknown_grid.dat" => Line(35),
        "element refers to GRID 1001 which is not defined in superelement 1";
    nastran_auxmodel: "nastran_auxmodel.dat" => Line(5),
        "partition 'BEGIN AUXMODEL=1' is not read";
    nastran_non_utf8: "nastran_non_utf8.dat" => Line(11), "not valid UTF-8";
    nastran_orphan_continuation: "nastran_orphan_continuation.dat" => Line(2),
        "a continuation line without a card before it";
    nastran_include: "nastran_include.bdf" => Line(2), "INCLUDE is not supported";
    nastran_grid_id_not_integer: "nastran_grid_id_not_integer.dat" => Line(13),
        "grid id '33.5' is not an integer";
    nastran_no_elements: "nastran_no_elements.dat" => Whole,
        "no triangles in this Nastran bulk data file (8 vertices)";
    nastran_free_bad_real: "nastran_free_bad_real.bdf" => Line(2),
        "X1 '1.0E' is not a finite Nastran real";
}

/// Every reader on every test file cut short, with bytes flipped, or lines spliced from the
/// formats' new syntax (continuations, strips, systems, partitions, replication): an error or
/// a mesh whose indices are in range, never a panic.
#[test]
fn mangled_inputs_fail_cleanly() {
    let mut files = Vec::new();
    for dir in [data(""), malformed_path("")] {
        for e in std::fs::read_dir(dir).unwrap() {
            files.push(std::fs::read(e.unwrap().path()).unwrap());
        }
    }
    let splices: &[&[u8]] = &[
        b"\\\n",
        b"\n-1 ",
        b"\nCORD2C,9,9,0.,0.,0.,0.,0.,1.\n",
        b"\nGRID,77,9,1.,2.,3.\n",
        b"\nBEGIN SUPER=3\n",
        b"\n=(4)\n",
        b",*1,",
        b"\nOFF",
        b"\xff\xfe",
        b" 3 0 1 2",
        b"\nelement tristrips 2\nproperty list int int vertex_indices\n",
    ];
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = |n: usize| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n.max(1) as u64) as usize
    };
    let formats = [
        Format::Stl,
        Format::Ply,
        Format::Obj,
        Format::Off,
        Format::Nastran,
    ];
    for bytes in &files {
        for _ in 0..300 {
            let mut b = bytes.clone();
            match next(3) {
                0 => b.truncate(next(b.len() + 1)),
                1 => {
                    for _ in 0..1 + next(4) {
                        let at = next(b.len());
                        if at < b.len() {
                            b[at] = next(256) as u8;
                        }
                    }
                }
                _ => {
                    let at = next(b.len() + 1);
                    let s = splices[next(splices.len())];
                    b.splice(at..at, s.iter().copied());
                }
            }
            for format in formats {
                if let Ok(m) = parse_as(&b, format) {
                    let n = m.n_vertices() as u32;
                    assert!(m.triangles.iter().flatten().all(|&i| i < n));
                    assert!(m.positions.iter().flatten().all(|c| c.is_finite()));
                }
            }
        }
    }
}

/// The C ABI's reader keeps the reader's warnings: `st_mesh_warning_count` / `st_mesh_warning`
/// give them, `st_recognize` puts them first in the report as `recognize_file` does, and a
/// mesh from arrays (or NULL) has none. `shape-terra info` lists them too.
#[test]
fn the_c_abi_reader_and_info_keep_the_readers_warnings() {
    use shape_terra::ffi::*;
    use std::ffi::{CStr, CString};
    let path = data("box_created_by.ply");
    let c_path = CString::new(path.to_str().unwrap()).unwrap();
    let mut mesh = std::ptr::null_mut();
    unsafe {
        assert_eq!(st_mesh_read(c_path.as_ptr(), &mut mesh), st_status::ST_OK);
        assert_eq!(st_mesh_warning_count(mesh), 1);
        let w = CStr::from_ptr(st_mesh_warning(mesh, 0)).to_str().unwrap();
        assert!(w.contains("skipped 1 PLY header lines"), "{w}");
        assert!(st_mesh_warning(mesh, 1).is_null());
        assert_eq!(st_mesh_warning_count(std::ptr::null()), 0);
        assert!(st_mesh_warning(std::ptr::null(), 0).is_null());
        let params = st_params_default();
        let never = CString::new(r#"{"heat_stages": "never"}"#).unwrap();
        assert_eq!(st_params_set_json(params, never.as_ptr()), st_status::ST_OK);
        let mut report = std::ptr::null_mut();
        assert_eq!(
            st_recognize(mesh, params, None, std::ptr::null_mut(), &mut report),
            st_status::ST_OK
        );
        let json: serde_json::Value =
            serde_json::from_str(CStr::from_ptr(st_report_json(report)).to_str().unwrap()).unwrap();
        assert_eq!(json["warnings"][0].as_str().unwrap(), w);
        st_report_free(report);
        st_params_free(params);
        st_mesh_free(mesh);
        let xyz = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        let tri = [0u32, 1, 2];
        let mut arrays = std::ptr::null_mut();
        assert_eq!(
            st_mesh_from_arrays(xyz.as_ptr(), 3, tri.as_ptr(), 1, &mut arrays),
            st_status::ST_OK
        );
        assert_eq!(st_mesh_warning_count(arrays), 0);
        st_mesh_free(arrays);
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_shape-terra"))
        .args(["info", path.to_str().unwrap(), "--json", "-"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let info: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(
        info["warnings"][0]
            .as_str()
            .unwrap()
            .contains("skipped 1 PLY header lines"),
        "{info}"
    );
}
