//! Prints the faces, rim loops and features the feature stage finds in a mesh:
//! `cargo run --release --example debug_patches MESH`.
use shape_terra::features::{FeatureParams, patches::Patches, rims};

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: debug_patches MESH");
        std::process::exit(2);
    };
    let m = match shape_terra::read_mesh(std::path::Path::new(&path)) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let fp = FeatureParams::default();
    let p = Patches::new(&m, fp.smooth_angle_deg, fp.planar_tolerance_deg);
    println!("{} faces", p.patches.len());
    for (i, q) in p.patches.iter().enumerate() {
        println!(
            "face {i}: area {:.2}, {} triangles, planar {}, normal {:?}, surface {}",
            q.area,
            q.triangles.len(),
            q.planar,
            q.normal.map(|x| (x * 1000.0).round() / 1000.0),
            q.surface.map_or("none".to_string(), |s| match s {
                shape_terra::features::surfaces::Surface::Plane { .. } => "plane".into(),
                other => format!("{} r {:.3}", other.name(), other.radius().unwrap_or(0.0)),
            })
        );
    }
    for l in rims::inner_loops(&m, &p) {
        println!(
            "rim loop on face {} ({} edges), normal {:?}",
            l.patch,
            l.halfedges.len(),
            l.normal.map(|x| (x * 1000.0).round() / 1000.0)
        );
    }
    let found = rims::find(&m, &p, &fp, m.area());
    let regions = shape_terra::features::ambiguity::unexplained_regions(&m, &p, &found);
    let edge = shape_terra::mesh::adjacency::EdgeLengths::of(&m).median();
    let ap = shape_terra::features::ambiguity::AmbiguityParams::default();
    let open =
        shape_terra::features::ambiguity::open_regions(&regions, &ap, edge, m.area()).count();
    println!(
        "unexplained: {} regions, {} open, {:.3}% of the area",
        regions.len(),
        open,
        100.0 * regions.iter().map(|r| r.area).sum::<f64>() / m.area()
    );
    for r in regions.iter().take(4) {
        println!(
            "unexplained region: {} triangles, area {:.2} ({:.3}% of the part), thickness {:.2} = {:.2} edges",
            r.triangles.len(),
            r.area,
            100.0 * r.area / m.area(),
            r.thickness,
            r.thickness / edge
        );
    }
    for f in found {
        println!(
            "{:?} through {} height {:.4} profile {} ({} vertices) on face {} direction {:?}",
            f.kind,
            f.through,
            f.height,
            f.profile.shape,
            f.vertices.len(),
            f.host_patch,
            f.direction.map(|x| (x * 1000.0).round() / 1000.0)
        );
    }
}
