//! A binary little-endian PLY writer for meshes with extra per-vertex properties, the format
//! MeshLab opens with every property kept: `quality` becomes the vertex quality (Colorize by
//! quality), `red`/`green`/`blue` the vertex colour, any other scalar a custom per-vertex
//! attribute.

use crate::mesh::Mesh;
use std::io::{self, Write};

/// One extra per-vertex property, a value per vertex of the mesh.
pub enum Property<'a> {
    /// A `float` property.
    Float(&'a str, &'a [f32]),
    /// A `uchar` property.
    Uchar(&'a str, &'a [u8]),
}

impl Property<'_> {
    fn name(&self) -> &str {
        match self {
            Property::Float(n, _) | Property::Uchar(n, _) => n,
        }
    }
    fn len(&self) -> usize {
        match self {
            Property::Float(_, v) => v.len(),
            Property::Uchar(_, v) => v.len(),
        }
    }
}

/// Writes `mesh` with `props` after `x y z` (as `float`) and its triangles as
/// `list uchar int vertex_indices`.
pub fn write(out: &mut dyn Write, mesh: &Mesh, props: &[Property<'_>]) -> io::Result<()> {
    let n = mesh.n_vertices();
    if let Some(p) = props.iter().find(|p| p.len() != n) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "property {} has {} values for {n} vertices",
                p.name(),
                p.len()
            ),
        ));
    }
    if n > i32::MAX as usize {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "more vertices than PLY's int indices address",
        ));
    }
    let mut header = String::new();
    header.push_str("ply\nformat binary_little_endian 1.0\n");
    header.push_str(&format!(
        "comment written by shape-terra {}\n",
        env!("CARGO_PKG_VERSION")
    ));
    header.push_str(&format!("element vertex {n}\n"));
    for axis in ["x", "y", "z"] {
        header.push_str(&format!("property float {axis}\n"));
    }
    for p in props {
        let ty = match p {
            Property::Float(..) => "float",
            Property::Uchar(..) => "uchar",
        };
        header.push_str(&format!("property {ty} {}\n", p.name()));
    }
    header.push_str(&format!("element face {}\n", mesh.n_faces()));
    header.push_str("property list uchar int vertex_indices\nend_header\n");
    out.write_all(header.as_bytes())?;
    let mut buf = Vec::with_capacity(12 + 4 * props.len());
    for (v, p) in mesh.positions.iter().enumerate() {
        buf.clear();
        for c in p {
            buf.extend_from_slice(&(*c as f32).to_le_bytes());
        }
        for prop in props {
            match prop {
                Property::Float(_, vals) => buf.extend_from_slice(&vals[v].to_le_bytes()),
                Property::Uchar(_, vals) => buf.push(vals[v]),
            }
        }
        out.write_all(&buf)?;
    }
    for t in &mesh.triangles {
        buf.clear();
        buf.push(3);
        for &i in t {
            buf.extend_from_slice(&(i as i32).to_le_bytes());
        }
        out.write_all(&buf)?;
    }
    Ok(())
}
