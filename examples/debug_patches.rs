use shape_terra::features::patches::Patches;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let m = shape_terra::read_mesh(std::path::Path::new(&path)).unwrap();
    let p = Patches::new(&m, 50.0, 12.0);
    let mut v: Vec<_> = p.patches.iter().collect();
    v.sort_by(|a, b| b.area.total_cmp(&a.area));
    println!("{} patches", v.len());
    let loops = shape_terra::features::rims::inner_loops(&m, &p);
    for l in &loops {
        println!(
            "inner loop on patch {} ({} edges)",
            l.patch,
            l.halfedges.len()
        );
    }
    let f = shape_terra::features::rims::find(&m, &p, &Default::default(), m.area());
    println!("{} features", f.len());
    for q in v.iter().take(12) {
        println!(
            "area {:8.2} tris {:5} planar {} n {:?}",
            q.area,
            q.triangles.len(),
            q.planar,
            q.normal.map(|x| (x * 1000.0).round() / 1000.0)
        );
    }
}
