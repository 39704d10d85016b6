//! Prints how long each mesh reader takes on a generated surface of about a million triangles
//! (median of three runs). Run with `cargo bench --bench read_mesh`.

use shape_terra::io::{Format, parse_as};
use std::fmt::Write as _;
use std::time::Instant;

/// A wavy height field of `n x n` quads (2 n^2 triangles), as positions and triangles.
fn surface(n: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut p = Vec::with_capacity((n + 1) * (n + 1));
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f64 * 0.125, j as f64 * 0.125);
            p.push([
                x,
                y,
                ((x * 0.7).sin() * (y * 0.3).cos() * 8.0) as f32 as f64,
            ]);
        }
    }
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut t = Vec::with_capacity(2 * n * n);
    for j in 0..n {
        for i in 0..n {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (p, t)
}

fn binary_stl(p: &[[f64; 3]], t: &[[u32; 3]]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(t.len() as u32).to_le_bytes());
    for tri in t {
        b.extend_from_slice(&[0u8; 12]);
        for &v in tri {
            for c in p[v as usize] {
                b.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        b.extend_from_slice(&[0, 0]);
    }
    b
}

fn ascii_stl(p: &[[f64; 3]], t: &[[u32; 3]]) -> Vec<u8> {
    let mut s = String::from("solid bench\n");
    for tri in t {
        s.push_str("facet normal 0 0 0\nouter loop\n");
        for &v in tri {
            let [x, y, z] = p[v as usize];
            writeln!(s, "vertex {x} {y} {z}").unwrap();
        }
        s.push_str("endloop\nendfacet\n");
    }
    s.push_str("endsolid bench\n");
    s.into_bytes()
}

fn binary_ply(p: &[[f64; 3]], t: &[[u32; 3]]) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\n\
         property float y\nproperty float z\nelement face {}\n\
         property list uchar int vertex_indices\nend_header\n",
        p.len(),
        t.len()
    )
    .into_bytes();
    for v in p {
        for c in v {
            b.extend_from_slice(&(*c as f32).to_le_bytes());
        }
    }
    for tri in t {
        b.push(3);
        for &i in tri {
            b.extend_from_slice(&(i as i32).to_le_bytes());
        }
    }
    b
}

fn obj(p: &[[f64; 3]], t: &[[u32; 3]]) -> Vec<u8> {
    let mut s = String::new();
    for [x, y, z] in p {
        writeln!(s, "v {x} {y} {z}").unwrap();
    }
    for [a, b, c] in t {
        writeln!(s, "f {} {} {}", a + 1, b + 1, c + 1).unwrap();
    }
    s.into_bytes()
}

fn off(p: &[[f64; 3]], t: &[[u32; 3]]) -> Vec<u8> {
    let mut s = format!("OFF\n{} {} 0\n", p.len(), t.len());
    for [x, y, z] in p {
        writeln!(s, "{x} {y} {z}").unwrap();
    }
    for [a, b, c] in t {
        writeln!(s, "3 {a} {b} {c}").unwrap();
    }
    s.into_bytes()
}

fn nastran(p: &[[f64; 3]], t: &[[u32; 3]]) -> Vec<u8> {
    let mut s = String::from("BEGIN BULK\n");
    for (i, [x, y, z]) in p.iter().enumerate() {
        let f = |v: f64| {
            let t = format!("{v:.4}");
            t[..t.len().min(8)].to_string()
        };
        writeln!(
            s,
            "GRID    {:>8}        {:>8}{:>8}{:>8}",
            i + 1,
            f(*x),
            f(*y),
            f(*z)
        )
        .unwrap();
    }
    for (e, [a, b, c]) in t.iter().enumerate() {
        writeln!(
            s,
            "CTRIA3  {:>8}{:>8}{:>8}{:>8}{:>8}",
            e + 1,
            1,
            a + 1,
            b + 1,
            c + 1
        )
        .unwrap();
    }
    s.push_str("ENDDATA\n");
    s.into_bytes()
}

fn main() {
    let n = 708; // 2 * 708^2 = 1,002,528 triangles
    let (p, t) = surface(n);
    println!(
        "reading a generated surface of {} vertices and {} triangles (median of 3)",
        p.len(),
        t.len()
    );
    let cases: [(&str, Format, Vec<u8>); 6] = [
        ("binary STL", Format::Stl, binary_stl(&p, &t)),
        ("ascii STL", Format::Stl, ascii_stl(&p, &t)),
        ("binary PLY", Format::Ply, binary_ply(&p, &t)),
        ("OBJ", Format::Obj, obj(&p, &t)),
        ("OFF", Format::Off, off(&p, &t)),
        ("Nastran", Format::Nastran, nastran(&p, &t)),
    ];
    for (name, format, bytes) in &cases {
        let mut times = Vec::new();
        let mut faces = 0;
        for _ in 0..3 {
            let start = Instant::now();
            let mesh = parse_as(bytes, *format).expect("generated file reads");
            times.push(start.elapsed().as_secs_f64());
            faces = mesh.n_faces();
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{name:>11}: {:7.3} s  ({:6.1} MB, {faces} triangles, {:5.0} MB/s)",
            times[1],
            bytes.len() as f64 / 1e6,
            bytes.len() as f64 / 1e6 / times[1]
        );
    }
}
