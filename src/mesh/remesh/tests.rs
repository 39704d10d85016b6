//! Remeshing against known truth: a cube and a coarse CAD block with two pockets (planar
//! faces: area, volume and every vertex exact), a CAD cylinder, an icosphere (already
//! uniform: little changes), rigid motions, and refused inputs.

use super::*;
use crate::geom::{cross, normalize};
use crate::mesh::validate;
use crate::mesh::{Mesh, primitives};
use std::f64::consts::PI;

/// Appends a planar convex polygon, fanned from its first corner, with every triangle turned
/// to face `outward`.
fn fan(tris: &mut Vec<[u32; 3]>, pos: &[[f64; 3]], ids: &[u32], outward: [f64; 3]) {
    for i in 1..ids.len() - 1 {
        let t = [ids[0], ids[i], ids[i + 1]];
        let n = area_vec(pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
        tris.push(if dot(n, outward) > 0.0 {
            t
        } else {
            [t[0], t[2], t[1]]
        });
    }
}

fn cube() -> Mesh {
    let pos: Vec<[f64; 3]> = (0..8)
        .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
        .collect();
    let mut t = Vec::new();
    fan(&mut t, &pos, &[0, 1, 3, 2], [0.0, 0.0, -1.0]);
    fan(&mut t, &pos, &[4, 5, 7, 6], [0.0, 0.0, 1.0]);
    fan(&mut t, &pos, &[0, 1, 5, 4], [0.0, -1.0, 0.0]);
    fan(&mut t, &pos, &[2, 3, 7, 6], [0.0, 1.0, 0.0]);
    fan(&mut t, &pos, &[0, 2, 6, 4], [-1.0, 0.0, 0.0]);
    fan(&mut t, &pos, &[1, 3, 7, 5], [1.0, 0.0, 0.0]);
    Mesh::new(pos, t)
}

/// The raw CAD tessellation of a 6 x 3 x 1 block with two 1 x 1 x 0.5 pockets in its top:
/// 24 vertices, 44 triangles, the top face fanned into long skinny triangles.
/// Area 58, volume 17.
fn block_with_two_pockets() -> Mesh {
    let mut pos: Vec<[f64; 3]> = vec![
        [0.0, 0.0, 0.0],
        [6.0, 0.0, 0.0],
        [6.0, 3.0, 0.0],
        [0.0, 3.0, 0.0],
        [0.0, 0.0, 1.0],
        [6.0, 0.0, 1.0],
        [6.0, 3.0, 1.0],
        [0.0, 3.0, 1.0],
    ];
    for x0 in [1.0, 4.0] {
        for z in [1.0, 0.5] {
            for (dx, dy) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
                pos.push([x0 + dx, 1.0 + dy, z]);
            }
        }
    }
    let (up, down) = ([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]);
    let mut t = Vec::new();
    fan(&mut t, &pos, &[0, 1, 2, 3], down);
    fan(&mut t, &pos, &[0, 1, 5, 4], [0.0, -1.0, 0.0]);
    fan(&mut t, &pos, &[1, 2, 6, 5], [1.0, 0.0, 0.0]);
    fan(&mut t, &pos, &[2, 3, 7, 6], [0.0, 1.0, 0.0]);
    fan(&mut t, &pos, &[3, 0, 4, 7], [-1.0, 0.0, 0.0]);
    fan(&mut t, &pos, &[4, 5, 17, 16, 9, 8], up);
    fan(&mut t, &pos, &[5, 6, 18, 17], up);
    fan(&mut t, &pos, &[6, 7, 11, 10, 19, 18], up);
    fan(&mut t, &pos, &[7, 4, 8, 11], up);
    fan(&mut t, &pos, &[9, 16, 19, 10], up);
    for r in [8u32, 16] {
        let f = r + 4;
        fan(&mut t, &pos, &[r, r + 3, f + 3, f], [1.0, 0.0, 0.0]);
        fan(
            &mut t,
            &pos,
            &[r + 1, r + 2, f + 2, f + 1],
            [-1.0, 0.0, 0.0],
        );
        fan(&mut t, &pos, &[r, r + 1, f + 1, f], [0.0, 1.0, 0.0]);
        fan(
            &mut t,
            &pos,
            &[r + 3, r + 2, f + 2, f + 3],
            [0.0, -1.0, 0.0],
        );
        fan(&mut t, &pos, &[f, f + 1, f + 2, f + 3], up);
    }
    Mesh::new(pos, t)
}

/// A CAD cylinder (radius 1, height 2, `n` segments): caps fanned from one rim vertex, no
/// centre vertex, as CAD tessellators do.
fn cad_cylinder(n: usize) -> Mesh {
    let mut pos = Vec::new();
    for z in [0.0, 2.0] {
        for i in 0..n {
            let a = 2.0 * PI * i as f64 / n as f64;
            pos.push([a.cos(), a.sin(), z]);
        }
    }
    let n32 = n as u32;
    let mut t = Vec::new();
    let bottom: Vec<u32> = (0..n32).collect();
    let top: Vec<u32> = (n32..2 * n32).collect();
    fan(&mut t, &pos, &bottom, [0.0, 0.0, -1.0]);
    fan(&mut t, &pos, &top, [0.0, 0.0, 1.0]);
    for i in 0..n32 {
        let j = (i + 1) % n32;
        let a = 2.0 * PI * (i as f64 + 0.5) / n as f64;
        fan(
            &mut t,
            &pos,
            &[i, j, j + n32, i + n32],
            [a.cos(), a.sin(), 0.0],
        );
    }
    Mesh::new(pos, t)
}

/// Undirected edges of a mesh with their two triangles (`NONE` on a boundary).
fn edges(m: &Mesh) -> Vec<([u32; 2], [u32; 2])> {
    let mut e: Vec<([u32; 2], u32)> = Vec::new();
    for (f, t) in m.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            e.push(([a.min(b), a.max(b)], f as u32));
        }
    }
    e.sort_unstable();
    let mut out: Vec<([u32; 2], [u32; 2])> = Vec::new();
    for (k, f) in e {
        match out.last_mut() {
            Some(last) if last.0 == k => last.1[1] = f,
            _ => out.push((k, [f, NONE])),
        }
    }
    out
}

/// Asserts a closed, manifold, consistently oriented mesh without degenerate triangles, and
/// returns its Euler characteristic.
fn assert_closed_manifold(m: &Mesh) -> i64 {
    let v = validate(m).expect("valid");
    assert_eq!(v.boundary_edges, 0, "boundary edges");
    assert_eq!(v.non_manifold_edges, 0, "non-manifold edges");
    assert_eq!(v.degenerate_faces, 0, "degenerate triangles");
    assert_eq!(v.duplicate_faces, 0, "duplicate triangles");
    assert_eq!(v.unused_vertices, 0, "unused vertices");
    // Consistent orientation and one fan per vertex.
    assert!(Work::build(m).is_ok(), "orientation or fans broken");
    let ne = Adjacency::new(m).edges.len() as i64;
    m.n_vertices() as i64 - ne + m.n_faces() as i64
}

/// Edge lengths, sorted.
fn edge_lengths(m: &Mesh) -> Vec<f64> {
    let mut l: Vec<f64> = edges(m)
        .iter()
        .map(|(e, _)| norm(sub(m.positions[e[0] as usize], m.positions[e[1] as usize])))
        .collect();
    l.sort_by(f64::total_cmp);
    l
}

/// Smallest triangle angle, degrees.
fn min_angle_deg(m: &Mesh) -> f64 {
    let mut best = 180.0f64;
    for f in 0..m.n_faces() {
        let c = m.corners(f);
        for k in 0..3 {
            let a = sub(c[(k + 1) % 3], c[k]);
            let b = sub(c[(k + 2) % 3], c[k]);
            best = best.min(norm(cross(a, b)).atan2(dot(a, b)).to_degrees());
        }
    }
    best
}

/// Largest distance from an output vertex to the input surface (brute force).
fn max_distance_to(out: &Mesh, input: &Mesh) -> f64 {
    out.positions
        .iter()
        .map(|&p| {
            (0..input.n_faces())
                .map(|f| {
                    let [a, b, c] = input.corners(f);
                    norm(sub(closest_on_triangle(p, a, b, c), p))
                })
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// Feature edges (dihedral above `deg`) as segments.
fn feature_segments(m: &Mesh, deg: f64) -> Vec<[[f64; 3]; 2]> {
    let c = deg.to_radians().cos();
    edges(m)
        .iter()
        .filter(|(_, f)| {
            f[1] == NONE || dot(m.face_normal(f[0] as usize), m.face_normal(f[1] as usize)) < c
        })
        .map(|(e, _)| [m.positions[e[0] as usize], m.positions[e[1] as usize]])
        .collect()
}

/// Asserts that the feature edges of `out` lie on those of `input` and have the same total
/// length.
fn assert_features_kept(out: &Mesh, input: &Mesh) {
    let fin = feature_segments(input, 40.0);
    let fout = feature_segments(out, 40.0);
    let total = |s: &[[[f64; 3]; 2]]| s.iter().map(|s| norm(sub(s[1], s[0]))).sum::<f64>();
    let (tin, tout) = (total(&fin), total(&fout));
    assert!(
        (tin - tout).abs() <= 1e-9 * tin,
        "feature length {tout} vs {tin}"
    );
    for s in &fout {
        for p in [s[0], s[1], scale(add(s[0], s[1]), 0.5)] {
            let d = fin
                .iter()
                .map(|f| norm(sub(closest_on_segment(p, f[0], f[1]), p)))
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= 1e-12,
                "output feature point {p:?} is {d} off the input features"
            );
        }
    }
}

fn params(l: f64) -> RemeshParams {
    RemeshParams {
        target_edge: EdgeLength::Absolute(l),
        ..Default::default()
    }
}

fn median(v: &[f64]) -> f64 {
    v[v.len() / 2]
}

#[test]
fn cube_at_a_tenth_of_its_side() {
    let input = cube();
    let l = 0.1;
    let r = remesh(&input, &params(l)).unwrap();
    let m = &r.mesh;
    assert_eq!(assert_closed_manifold(m), 2);
    let lens = edge_lengths(m);
    let med = median(&lens);
    assert!((med - l).abs() <= 0.15 * l, "median edge {med}");
    assert!((m.area() - 6.0).abs() <= 6e-9, "area {}", m.area());
    assert!(
        (m.signed_volume() - 1.0).abs() <= 1e-9,
        "volume {}",
        m.signed_volume()
    );
    // Every vertex on the cube's surface: inside the unit box, one coordinate at 0 or 1.
    for p in &m.positions {
        assert!(
            p.iter().all(|&c| (-1e-12..=1.0 + 1e-12).contains(&c)),
            "{p:?}"
        );
        let off = p
            .iter()
            .map(|&c| c.abs().min((c - 1.0).abs()))
            .fold(f64::INFINITY, f64::min);
        assert!(off <= 1e-12, "{p:?} off the surface by {off}");
    }
    assert_features_kept(m, &input);
    assert_eq!(r.info.feature_edges, 12);
    assert_eq!(r.info.corners, 8);
    assert_eq!(r.info.patches, 6);
    for i in 0..8 {
        let o = r.input_to_output[i] as usize;
        assert_eq!(m.positions[o], input.positions[i]);
        assert_eq!(r.origin[o], Origin::Vertex(i as u32));
        // Surviving input vertices come first, in input order.
        assert_eq!(o, i);
    }
    // Labels back to the input: each input vertex reads its own output vertex.
    let labels: Vec<u32> = (0..m.n_vertices() as u32).collect();
    assert_eq!(r.labels_to_input(&labels).unwrap(), r.input_to_output);
    assert!(matches!(
        r.labels_to_input(&labels[1..]),
        Err(RemeshError::LabelCount { .. })
    ));
    // The top face's four corners span exactly the output vertices at z = 1.
    let top: Vec<u32> = (0..8)
        .filter(|i| input.positions[*i as usize][2] == 1.0)
        .collect();
    let region = r.region_to_output(&top).unwrap();
    let expect: Vec<u32> = (0..m.n_vertices() as u32)
        .filter(|&v| m.positions[v as usize][2] == 1.0)
        .collect();
    assert_eq!(region, expect);
    assert!(region.len() > 100);
    eprintln!(
        "cube: {} -> {} vertices, edges min {:.4} median {:.4} max {:.4}, min angle {:.1}",
        input.n_vertices(),
        m.n_vertices(),
        lens[0],
        med,
        lens[lens.len() - 1],
        min_angle_deg(m)
    );
    assert!(min_angle_deg(m) > 20.0);
}

#[test]
fn raw_cad_block_with_two_pockets() {
    let input = block_with_two_pockets();
    assert_eq!((input.n_vertices(), input.n_faces()), (24, 44));
    assert!((input.area() - 58.0).abs() < 1e-12);
    assert!((input.signed_volume() - 17.0).abs() < 1e-12);
    assert_eq!(assert_closed_manifold(&input), 2);
    let l = 0.15;
    let r = remesh(&input, &params(l)).unwrap();
    let m = &r.mesh;
    assert_eq!(assert_closed_manifold(m), 2);
    assert!((m.area() - 58.0).abs() <= 58e-9, "area {}", m.area());
    assert!((m.signed_volume() - 17.0).abs() <= 17e-9);
    let d = max_distance_to(m, &input);
    assert!(d <= 1e-12, "a vertex is {d} off the input");
    assert_features_kept(m, &input);
    // Every input vertex is a corner here: all kept, first, in order.
    assert_eq!(r.info.corners, 24);
    for i in 0..24 {
        assert_eq!(r.input_to_output[i] as usize, i);
        assert_eq!(m.positions[i], input.positions[i]);
    }
    let lens = edge_lengths(m);
    let med = median(&lens);
    assert!((med - l).abs() <= 0.15 * l, "median edge {med}");
    // The first pocket's eight corners span its floor and walls (area 3) and nothing else.
    let pocket: Vec<u32> = (8..16).collect();
    let region = r.region_to_output(&pocket).unwrap();
    for &v in &region {
        let p = m.positions[v as usize];
        assert!((1.0..=2.0).contains(&p[0]) && (1.0..=2.0).contains(&p[1]) && p[2] <= 1.0);
    }
    let expect = m
        .positions
        .iter()
        .filter(|p| {
            (1.0..=2.0).contains(&p[0])
                && (1.0..=2.0).contains(&p[1])
                && (0.5..=1.0).contains(&p[2])
                && (p[2] < 1.0 || p[0] == 1.0 || p[0] == 2.0 || p[1] == 1.0 || p[1] == 2.0)
        })
        .count();
    assert_eq!(region.len(), expect);
    eprintln!(
        "block: {} -> {} vertices, edges min {:.4} median {:.4} max {:.4}, min angle {:.1}",
        input.n_vertices(),
        m.n_vertices(),
        lens[0],
        med,
        lens[lens.len() - 1],
        min_angle_deg(m)
    );
    assert!(min_angle_deg(m) > 15.0);
}

#[test]
fn cad_cylinder_keeps_area_and_volume() {
    let input = cad_cylinder(32);
    let r = remesh(&input, &RemeshParams::default()).unwrap();
    let m = &r.mesh;
    assert_eq!(assert_closed_manifold(m), 2);
    let (a0, v0) = (input.area(), input.signed_volume());
    let (a1, v1) = (m.area(), m.signed_volume());
    assert!((a1 - a0).abs() <= 0.005 * a0, "area {a1} vs {a0}");
    assert!((v1 - v0).abs() <= 0.005 * v0, "volume {v1} vs {v0}");
    let d = max_distance_to(m, &input);
    assert!(d <= 1e-12, "a vertex is {d} off the input");
    // The two rims (64 segments) are the features; the 11.25 degree facet edges are not.
    assert_eq!(r.info.feature_edges, 64);
    assert_features_kept(m, &input);
    let lens = edge_lengths(m);
    let l = r.info.target_edge;
    assert!(
        (median(&lens) - l).abs() <= 0.15 * l,
        "median {} vs {l}",
        median(&lens)
    );
    eprintln!(
        "cylinder: {} -> {} vertices, median edge {:.4} (target {l:.4}), min angle {:.1}, {:.3} s",
        input.n_vertices(),
        m.n_vertices(),
        median(&lens),
        min_angle_deg(m),
        r.info.seconds
    );
}

#[test]
fn uniform_icosphere_changes_little() {
    let input = primitives::icosphere(1.0, 3);
    let lens0 = edge_lengths(&input);
    let mean0 = lens0.iter().sum::<f64>() / lens0.len() as f64;
    let r = remesh(&input, &params(mean0)).unwrap();
    let m = &r.mesh;
    assert_eq!(assert_closed_manifold(m), 2);
    assert_eq!(r.info.feature_edges, 0);
    let n0 = input.n_vertices() as f64;
    let n1 = m.n_vertices() as f64;
    assert!((n1 - n0).abs() <= 0.2 * n0, "{n1} vertices vs {n0}");
    assert!((m.area() - input.area()).abs() <= 0.005 * input.area());
    assert!(max_distance_to(m, &input) <= 1e-12);
    let lens = edge_lengths(m);
    let mean = lens.iter().sum::<f64>() / lens.len() as f64;
    assert!(
        (mean - mean0).abs() <= 0.1 * mean0,
        "mean edge {mean} vs {mean0}"
    );
    assert!(min_angle_deg(m) > 0.6 * min_angle_deg(&input));
    eprintln!(
        "icosphere: {n0} -> {n1} vertices, mean edge {mean:.4} vs {mean0:.4}, min angle {:.1} vs {:.1}",
        min_angle_deg(m),
        min_angle_deg(&input)
    );
}

#[test]
fn coarsening_maps_removed_input_vertices_nearby() {
    let input = primitives::icosphere(1.0, 3);
    let lens0 = edge_lengths(&input);
    let l = 2.0 * lens0.iter().sum::<f64>() / lens0.len() as f64;
    let r = remesh(&input, &params(l)).unwrap();
    let m = &r.mesh;
    assert_eq!(assert_closed_manifold(m), 2);
    // Doubling the edge length quarters the vertex count.
    let ratio = m.n_vertices() as f64 / input.n_vertices() as f64;
    assert!((0.15..0.4).contains(&ratio), "ratio {ratio}");
    assert!(max_distance_to(m, &input) <= 1e-12);
    for i in 0..input.n_vertices() {
        let o = r.input_to_output[i] as usize;
        let d = norm(sub(m.positions[o], input.positions[i]));
        assert!(d <= 1.5 * l, "input vertex {i} maps {d} away (L = {l})");
    }
    assert!(matches!(
        r.region_to_output(&[input.n_vertices() as u32]),
        Err(RemeshError::VertexOutOfRange { .. })
    ));
    // The whole input spans the whole output.
    let all: Vec<u32> = (0..input.n_vertices() as u32).collect();
    assert_eq!(r.region_to_output(&all).unwrap().len(), m.n_vertices());
}

#[test]
fn rigid_motion_gives_the_same_statistics() {
    let input = block_with_two_pockets();
    let base = remesh(&input, &params(0.2)).unwrap();
    let stats = |m: &Mesh| {
        let l = edge_lengths(m);
        (
            m.n_vertices() as f64,
            m.area(),
            m.signed_volume(),
            median(&l),
        )
    };
    let s0 = stats(&base.mesh);
    for (k, axis) in [[1.0, 2.0, 3.0], [0.0, 0.0, 1.0], [-2.0, 0.5, 1.0]]
        .iter()
        .enumerate()
    {
        let angle = 0.3 + k as f64;
        let u = normalize(*axis);
        let (s, c) = angle.sin_cos();
        let shift = [10.0, -3.0 * k as f64, 7.5];
        let rot = |p: [f64; 3]| {
            // Rodrigues' formula.
            let r = add(
                add(scale(p, c), scale(cross(u, p), s)),
                scale(u, dot(u, p) * (1.0 - c)),
            );
            add(r, shift)
        };
        let moved = Mesh::new(
            input.positions.iter().map(|&p| rot(p)).collect(),
            input.triangles.clone(),
        );
        let r = remesh(&moved, &params(0.2)).unwrap();
        let s1 = stats(&r.mesh);
        assert!(
            (s1.0 - s0.0).abs() <= 0.03 * s0.0,
            "vertices {} vs {}",
            s1.0,
            s0.0
        );
        assert!((s1.1 - s0.1).abs() <= 1e-9 * s0.1);
        assert!((s1.2 - s0.2).abs() <= 1e-9 * s0.2);
        assert!((s1.3 - s0.3).abs() <= 0.03 * s0.3);
        // The input vertices map to their own moved positions.
        for i in 0..input.n_vertices() {
            let o = r.input_to_output[i] as usize;
            assert!(norm(sub(r.mesh.positions[o], moved.positions[i])) == 0.0);
        }
    }
}

#[test]
fn refuses_what_it_cannot_remesh() {
    let mut m = cube();
    m.triangles[3] = [m.triangles[3][0], m.triangles[3][2], m.triangles[3][1]];
    assert!(matches!(
        remesh(&m, &RemeshParams::default()),
        Err(RemeshError::InconsistentOrientation { .. })
    ));
    let mut m = cube();
    m.positions.push([0.5, 0.5, 3.0]);
    let t = m.triangles[0];
    m.triangles.push([t[0], t[1], 8]);
    assert!(matches!(
        remesh(&m, &RemeshParams::default()),
        Err(RemeshError::NonManifoldEdge { faces: 3, .. })
    ));
    // Two triangles touching at one vertex.
    let bow = Mesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
        ],
        vec![[0, 1, 2], [0, 3, 4]],
    );
    assert_eq!(
        remesh(&bow, &RemeshParams::default()).unwrap_err(),
        RemeshError::NonManifoldVertex { vertex: 0 }
    );
    assert!(matches!(
        remesh(&cube(), &params(1e-6)),
        Err(RemeshError::TooManyVertices { .. })
    ));
    assert!(matches!(
        remesh(&cube(), &params(-1.0)),
        Err(RemeshError::InvalidEdgeLength(_))
    ));
    assert!(matches!(
        remesh(&cube(), &params(f64::NAN)),
        Err(RemeshError::InvalidEdgeLength(_))
    ));
    let p = RemeshParams {
        sharp_angle_deg: 0.0,
        ..Default::default()
    };
    assert!(matches!(
        remesh(&cube(), &p),
        Err(RemeshError::InvalidSharpAngle(_))
    ));
    let mut m = cube();
    m.positions[2][0] = f64::INFINITY;
    assert!(matches!(
        remesh(&m, &RemeshParams::default()),
        Err(RemeshError::Mesh(_))
    ));
}

#[test]
fn open_grid_keeps_its_boundary() {
    let input = primitives::grid(2.0, 1.0, 2, 1);
    let r = remesh(&input, &params(0.1)).unwrap();
    let m = &r.mesh;
    let v = validate(m).unwrap();
    assert_eq!(v.non_manifold_edges, 0);
    assert_eq!(v.degenerate_faces, 0);
    assert!((m.area() - 2.0).abs() < 1e-12);
    // The outline's six unit edges are halved until shorter than 4/3 L: 8 pieces each.
    assert_eq!(v.boundary_edges, 48);
    assert!(m.positions.iter().all(|p| p[2] == 0.0));
    assert_eq!(
        m.n_vertices() as i64 - Adjacency::new(m).edges.len() as i64 + m.n_faces() as i64,
        1
    );
}

/// Release-mode figures: `cargo test --release --lib mesh::remesh::tests::bench -- --ignored
/// --nocapture`.
#[test]
#[ignore]
fn bench() {
    for (name, input, l) in [
        ("block with two pockets", block_with_two_pockets(), 0.037),
        ("CAD cylinder, 64 segments", cad_cylinder(64), 0.03),
        ("torus 128x64", primitives::torus(3.0, 1.0, 128, 64), 0.1),
    ] {
        let r = remesh(&input, &params(l)).unwrap();
        let m = &r.mesh;
        let lens = edge_lengths(m);
        let mean = lens.iter().sum::<f64>() / lens.len() as f64;
        let within = lens.iter().filter(|&&x| (x - l).abs() <= 0.2 * l).count();
        eprintln!(
            "{name}: {} v / {} f -> {} v / {} f in {:.3} s (L = {l}); edges min {:.4} median {:.4} \
             mean {:.4} max {:.4}, {:.1}% within 20% of L; min angle {:.1} deg; area {:.6} -> {:.6}, \
             volume {:.6} -> {:.6}; {} splits {} collapses {} flips",
            input.n_vertices(),
            input.n_faces(),
            m.n_vertices(),
            m.n_faces(),
            r.info.seconds,
            lens[0],
            median(&lens),
            mean,
            lens[lens.len() - 1],
            100.0 * within as f64 / lens.len() as f64,
            min_angle_deg(m),
            input.area(),
            m.area(),
            input.signed_volume(),
            m.signed_volume(),
            r.info.splits,
            r.info.collapses,
            r.info.flips,
        );
    }
}
