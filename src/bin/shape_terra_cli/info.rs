//! `shape-terra info`: what a mesh is made of and what is wrong with it.

use crate::common::{
    CliError, is_stdout, print_stdout, read_warned, refuse_overwrite, write_output,
};
use shape_terra::mesh::{EdgeLengths, Validation, validate};
use std::path::PathBuf;

/// Arguments of `info`.
#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    /// The mesh (STL, PLY, OBJ, OFF or Nastran bulk data).
    pub mesh: PathBuf,
    /// Also write the findings as JSON to this file (`-` for standard output, which then holds
    /// only the JSON).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

/// Edge-length statistics over the unique edges, in mesh units.
#[derive(Debug, serde::Serialize)]
struct EdgeStats {
    count: usize,
    min: f64,
    median: f64,
    mean: f64,
    max: f64,
}

fn edge_stats(mesh: &shape_terra::Mesh) -> EdgeStats {
    let l = EdgeLengths::of(mesh);
    EdgeStats {
        count: l.0.len(),
        min: l.0.first().copied().unwrap_or(0.0),
        median: l.median(),
        mean: l.mean(),
        max: l.0.last().copied().unwrap_or(0.0),
    }
}

/// The `info` document.
#[derive(Debug, serde::Serialize)]
struct Info {
    path: String,
    #[serde(flatten)]
    validation: Validation,
    area: f64,
    bbox: serde_json::Value,
    edge_length: EdgeStats,
    warnings: Vec<String>,
}

/// Runs `info`.
pub fn run(args: &InfoArgs) -> Result<(), CliError> {
    if let Some(out) = &args.json {
        refuse_overwrite(&args.mesh, out)?;
    }
    let shape_terra::io::MeshRead {
        mesh,
        warnings: read_warnings,
        ..
    } = read_warned(&args.mesh)?;
    let validation =
        validate(&mesh).map_err(|source| CliError::invalid_mesh(&args.mesh, source))?;
    let bbox = mesh
        .bbox()
        .ok_or_else(|| CliError::invalid_mesh(&args.mesh, shape_terra::mesh::MeshError::Empty))?;
    // What the reader skipped or assumed comes first, as in the report.
    let mut warnings = read_warnings;
    warnings.extend(validation.warnings());
    if let Some(w) = shape_terra::mesh::weld::weld_soup(&mesh) {
        warnings.push(format!(
            "not welded: recognize, heat and spectrum weld it at a tolerance of {:.3e} ({}) into \
             {} vertices, {} boundary edges and {} components",
            w.tol,
            w.resolution,
            w.mesh.n_vertices(),
            w.boundary_edges.1,
            w.components.1
        ));
    }
    let info = Info {
        path: args.mesh.display().to_string(),
        warnings,
        validation,
        area: mesh.area(),
        bbox: serde_json::json!({
            "min": bbox.min, "max": bbox.max, "diagonal": bbox.diagonal(),
        }),
        edge_length: edge_stats(&mesh),
    };
    let json_to_stdout = args.json.as_deref().is_some_and(is_stdout);
    if !json_to_stdout {
        print_stdout(&text(&info, bbox))?;
    }
    if let Some(out) = &args.json {
        let body = serde_json::to_string_pretty(&info).unwrap_or_default();
        write_output(out, |w| writeln!(w, "{body}"))?;
    }
    Ok(())
}

fn text(info: &Info, bbox: shape_terra::mesh::Aabb) -> String {
    let v = &info.validation;
    let e = &info.edge_length;
    let p = |a: [f64; 3]| format!("({}, {}, {})", g(a[0]), g(a[1]), g(a[2]));
    let mut s = String::new();
    let mut line = |k: &str, val: String| s.push_str(&format!("{k:<20}{val}\n"));
    line("file", info.path.clone());
    line("vertices", v.vertices.to_string());
    line("faces", v.faces.to_string());
    line("components", v.components.to_string());
    line("area", g(info.area));
    line(
        "bounding box",
        format!(
            "{} to {}, diagonal {}",
            p(bbox.min),
            p(bbox.max),
            g(bbox.diagonal())
        ),
    );
    line(
        "edge length",
        format!(
            "min {}, median {}, mean {}, max {} ({} edges)",
            g(e.min),
            g(e.median),
            g(e.mean),
            g(e.max),
            e.count
        ),
    );
    line("boundary edges", v.boundary_edges.to_string());
    line("non-manifold edges", v.non_manifold_edges.to_string());
    line("pinched vertices", v.non_manifold_vertices.to_string());
    line("degenerate faces", v.degenerate_faces.to_string());
    line("duplicate faces", v.duplicate_faces.to_string());
    line("unused vertices", v.unused_vertices.to_string());
    if info.warnings.is_empty() {
        s.push_str("findings            none: a clean closed manifold\n");
    } else {
        s.push_str("findings\n");
        for w in &info.warnings {
            s.push_str(&format!("  - {w}\n"));
        }
    }
    s
}

/// A number in at most 6 significant digits, without trailing zeros.
fn g(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (5 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
