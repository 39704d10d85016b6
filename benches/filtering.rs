//! Prints how long stages 3 and 4 take on a 20k-vertex grid carrying a synthetic retention
//! field (five bumps, one basin, 1% deterministic noise): one persistence clustering at the
//! report level, and the whole multiscale filtering (6 levels, hot and cold searches), median
//! of five runs. Run with `cargo bench --bench filtering`.

use shape_terra::filtering::{FilterParams, filter};
use shape_terra::mesh::{Adjacency, primitives};
use shape_terra::persistence::{ClusterParams, cluster};
use std::time::Instant;

fn median_ms(mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..5)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[2]
}

fn main() {
    let n = 140; // (n + 1)^2 = 19881 vertices
    let mesh = primitives::grid(100.0, 100.0, n, n);
    let adj = Adjacency::new(&mesh);
    let bumps = [
        ([20.0, 20.0], 6.0, 0.5),
        ([70.0, 25.0], 4.0, 0.4),
        ([45.0, 60.0], 8.0, 0.6),
        ([80.0, 80.0], 5.0, 0.3),
        ([20.0, 75.0], 3.0, 0.5),
        ([50.0, 30.0], 6.0, -0.3),
    ];
    let mut state = 0x2545F4914F6CDD1Du64;
    let retention: Vec<f64> = mesh
        .positions
        .iter()
        .map(|p| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let noise = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            1.0 + 0.02 * noise
                + bumps
                    .iter()
                    .map(|(c, s, a)| {
                        let d2 = (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2);
                        a * (-d2 / (2.0 * s * s)).exp()
                    })
                    .sum::<f64>()
        })
        .collect();
    let cp = ClusterParams::default();
    let mut clusters = 0;
    let t_cluster = median_ms(|| {
        clusters = cluster(&adj, &mesh.positions, &retention, &cp)
            .clusters
            .len();
    });
    let fp = FilterParams::default();
    let mut found = (0, 0);
    let t_filter = median_ms(|| {
        let (c, _) = filter(&adj, &mesh.positions, &retention, &fp);
        found = (
            c.iter().filter(|c| !c.cold).count(),
            c.iter().filter(|c| c.cold).count(),
        );
    });
    println!(
        "{} vertices: cluster at 0.85 {t_cluster:.1} ms ({clusters} clusters); filter, {} levels hot + cold, {t_filter:.1} ms ({} hot, {} cold candidates)",
        mesh.n_vertices(),
        fp.levels.len(),
        found.0,
        found.1
    );
}
