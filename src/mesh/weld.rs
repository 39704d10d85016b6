//! Welding of triangle soups (STL) into indexed meshes.
//!
//! Exact welding is what report-v1 fixes for STL: vertices are equal when their coordinates
//! are bit-for-bit equal (with `-0.0 == 0.0`), numbered in order of first appearance. The
//! tolerance weld merges vertices closer than `tol` (mesh units) for soups written with
//! rounding, using a uniform hash grid of cell `tol` so it stays O(n).

use super::Mesh;
use std::collections::HashMap;

fn key(p: [f64; 3]) -> [u64; 3] {
    // Adding 0.0 turns -0.0 into +0.0, so the two zeros weld.
    [
        (p[0] + 0.0).to_bits(),
        (p[1] + 0.0).to_bits(),
        (p[2] + 0.0).to_bits(),
    ]
}

/// Welds a soup of triangles (three corners each) by exact coordinate equality, numbering
/// vertices in order of first appearance.
pub fn weld_exact(soup: &[[[f64; 3]; 3]]) -> Mesh {
    let mut index: HashMap<[u64; 3], u32> = HashMap::with_capacity(soup.len() / 2 + 3);
    let mut positions = Vec::new();
    let mut triangles = Vec::with_capacity(soup.len());
    for tri in soup {
        let mut t = [0u32; 3];
        for k in 0..3 {
            let p = tri[k];
            t[k] = *index.entry(key(p)).or_insert_with(|| {
                positions.push(p);
                (positions.len() - 1) as u32
            });
        }
        triangles.push(t);
    }
    Mesh::new(positions, triangles)
}

/// Merges the vertices of `mesh` that lie within `tol` (mesh units) of an earlier kept vertex;
/// returns the welded mesh and, for each input vertex, its new index. A vertex joins the first
/// kept vertex (in input order) within `tol`, so the result does not depend on hash order.
pub fn weld_tolerance(mesh: &Mesh, tol: f64) -> (Mesh, Vec<u32>) {
    assert!(
        tol > 0.0 && tol.is_finite(),
        "weld tolerance must be positive"
    );
    let cell = |p: [f64; 3]| -> [i64; 3] {
        [
            (p[0] / tol).floor() as i64,
            (p[1] / tol).floor() as i64,
            (p[2] / tol).floor() as i64,
        ]
    };
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut map = Vec::with_capacity(mesh.n_vertices());
    for &p in &mesh.positions {
        let c = cell(p);
        let mut found: Option<u32> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        for &q in list {
                            let d = crate::geom::norm(crate::geom::sub(p, positions[q as usize]));
                            if d <= tol && found.is_none_or(|f| q < f) {
                                found = Some(q);
                            }
                        }
                    }
                }
            }
        }
        let id = found.unwrap_or_else(|| {
            positions.push(p);
            let id = (positions.len() - 1) as u32;
            grid.entry(c).or_default().push(id);
            id
        });
        map.push(id);
    }
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| [map[t[0] as usize], map[t[1] as usize], map[t[2] as usize]])
        .collect();
    (Mesh::new(positions, triangles), map)
}

/// How finely the coordinates of a mesh are written: the spacing of representable values at
/// the part's scale (the largest coordinate magnitude), read from the values themselves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    /// Spacing of the coordinates at the part's scale, in mesh units.
    pub spacing: f64,
    /// The largest coordinate magnitude, in mesh units.
    pub scale: f64,
    /// How the coordinates are written.
    pub precision: Precision,
}

/// How coordinates are written, as [`Resolution`] reads it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// Decimal text with this many significant digits (at most 15).
    Decimal(u32),
    /// Single-precision floats (binary STL, `float` PLY properties).
    Float32,
    /// Double-precision values with no shorter form.
    Float64,
}

impl std::fmt::Display for Resolution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = match self.precision {
            Precision::Decimal(d) => format!("{d} significant digits"),
            Precision::Float32 => "single-precision floats".into(),
            Precision::Float64 => "double-precision floats".into(),
        };
        write!(
            f,
            "coordinates written as {what}: a spacing of {:.3e} at the part's scale {:.4e}",
            self.spacing, self.scale
        )
    }
}

/// The resolution of `positions`: the coarsest grid their values lie on, each spacing taken
/// at the largest magnitude: their decimal spacing (the fewest significant digits that
/// reproduce 99.9% of a deterministic sample of up to 3000 values, up to 15), else their
/// single-precision spacing (when every value is a single-precision float), else the
/// double-precision spacing. `None` when every coordinate is 0.
pub fn resolution(positions: &[[f64; 3]]) -> Option<Resolution> {
    let values: Vec<f64> = positions.iter().flatten().copied().collect();
    let scale = values.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    // The spacing of a binary float of `mantissa` bits at `scale`.
    let binary = |mantissa: i32| 2f64.powi(scale.log2().floor() as i32 - mantissa);
    let mut best = Resolution {
        spacing: binary(52),
        scale,
        precision: Precision::Float64,
    };
    if values.iter().all(|&x| (x as f32) as f64 == x) {
        best.spacing = binary(23);
        best.precision = Precision::Float32;
    }
    let step = (values.len() / 3000).max(1);
    let sample: Vec<f64> = values
        .iter()
        .step_by(step)
        .copied()
        .filter(|x| *x != 0.0)
        .collect();
    let needed = sample.len() - sample.len() / 1000;
    for d in 1..=15u32 {
        let exact = sample
            .iter()
            .filter(|&&x| {
                format!("{:.*e}", (d - 1) as usize, x)
                    .parse::<f64>()
                    .is_ok_and(|y| y == x)
            })
            .count();
        if exact >= needed {
            let spacing = 10f64.powi(scale.log10().floor() as i32 - d as i32 + 1);
            if spacing > best.spacing {
                best.spacing = spacing;
                best.precision = Precision::Decimal(d);
            }
            break;
        }
    }
    Some(best)
}

/// What [`weld_soup`] did.
#[derive(Debug, Clone)]
pub struct SoupWeld {
    /// The welded mesh.
    pub mesh: Mesh,
    /// For each input vertex, its vertex in [`Self::mesh`].
    pub map: Vec<u32>,
    /// The tolerance used, in mesh units.
    pub tol: f64,
    /// The coordinates' resolution it was derived from.
    pub resolution: Resolution,
    /// Boundary edges before and after.
    pub boundary_edges: (usize, usize),
    /// Connected components before and after.
    pub components: (usize, usize),
}

impl SoupWeld {
    /// One line for the report's `warnings`.
    pub fn warning(&self, n_input: usize) -> String {
        format!(
            "the input is not welded ({} boundary edges, {} components): its {n_input} vertices \
             were welded into {} at a tolerance of {:.3e} (4 spacings of its {}), leaving {} \
             boundary edges and {} components; every vertex of a weld is reported with it",
            self.boundary_edges.0,
            self.components.0,
            self.mesh.n_vertices(),
            self.tol,
            self.resolution,
            self.boundary_edges.1,
            self.components.1,
        )
    }
}

/// Welds `mesh` when it is an unwelded soup: when it has boundary edges and merging the
/// vertices closer than 4 spacings of its coordinates' [`resolution`] (capped at a tenth of
/// the shortest percentile of its triangles' edges, so no triangle collapses) removes some of
/// them. A vertex written twice with the same text is the same value, so the exact copies of
/// a soup weld at any tolerance; the 4 spacings take the copies that a writer rounded apart
/// (a last digit, a float's last bit, in each coordinate). `None` when nothing is to be
/// welded. O(n) in the vertices (a hash grid).
pub fn weld_soup(mesh: &Mesh) -> Option<SoupWeld> {
    let adj = super::Adjacency::new(mesh);
    let boundary = adj.boundary_edges();
    if boundary == 0 {
        return None;
    }
    let resolution = resolution(&mesh.positions)?;
    let mut edges: Vec<f64> = mesh
        .triangles
        .iter()
        .enumerate()
        .flat_map(|(f, _)| {
            let [a, b, c] = mesh.corners(f);
            [(a, b), (b, c), (c, a)].map(|(p, q)| crate::geom::norm(crate::geom::sub(p, q)))
        })
        .filter(|&l| l > 0.0)
        .collect();
    if edges.is_empty() {
        return None;
    }
    let k = edges.len() / 100;
    let (_, &mut q01, _) = edges.select_nth_unstable_by(k, f64::total_cmp);
    let tol = (4.0 * resolution.spacing).min(0.1 * q01);
    if !(tol > 0.0) {
        return None;
    }
    let (welded, map) = weld_tolerance(mesh, tol);
    if welded.n_vertices() == mesh.n_vertices() {
        return None;
    }
    let after = super::Adjacency::new(&welded).boundary_edges();
    if after >= boundary {
        return None;
    }
    Some(SoupWeld {
        boundary_edges: (boundary, after),
        components: (super::components(mesh).1, super::components(&welded).1),
        mesh: welded,
        map,
        tol,
        resolution,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_weld_shares_corners_and_merges_signed_zero() {
        let soup = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [[1.0, 0.0, -0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
        ];
        let m = weld_exact(&soup);
        assert_eq!(m.n_vertices(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [1, 3, 2]]);
    }

    #[test]
    fn resolution_reads_decimal_digits_and_floats() {
        let p = vec![[12.3456, -0.5, 100.0], [3.25159, 2.0, 7.25]];
        let r = resolution(&p).unwrap();
        assert_eq!(r.precision, Precision::Decimal(6));
        assert!((r.spacing - 1e-3).abs() < 1e-12, "{r}");
        let f: Vec<[f64; 3]> = (0..50)
            .map(|i| [(i as f32 / 7.0) as f64, 1.0, (i as f32 * 0.1) as f64])
            .collect();
        let r = resolution(&f).unwrap();
        assert_eq!(r.precision, Precision::Float32);
        assert_eq!(r.spacing, 2f64.powi(2 - 23), "scale 7: 2^2 to 2^3");
        assert!(resolution(&[[0.0; 3]]).is_none());
    }

    #[test]
    fn a_soup_welds_at_its_precision_and_a_welded_mesh_is_left_alone() {
        let m = crate::mesh::primitives::icosphere(50.0, 2);
        assert!(weld_soup(&m).is_none(), "closed: nothing to weld");
        // Every triangle its own corners, written at 6 significant digits, one copy of each
        // corner nudged by one unit of the last digit.
        let round = |x: f64| format!("{x:.5e}").parse::<f64>().unwrap();
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for (f, t) in m.triangles.iter().enumerate() {
            let base = positions.len() as u32;
            for (k, &v) in t.iter().enumerate() {
                let mut p = m.positions[v as usize].map(round);
                if (f + k) % 5 == 0 {
                    // One unit of the last of 6 digits at this value's magnitude.
                    let unit = 10f64.powi(p[0].abs().max(1e-3).log10().floor() as i32 - 5);
                    p[0] += unit;
                    p[0] = round(p[0]);
                }
                positions.push(p);
            }
            triangles.push([base, base + 1, base + 2]);
        }
        let soup = Mesh::new(positions, triangles);
        let w = weld_soup(&soup).expect("a soup");
        assert_eq!(
            w.mesh.n_vertices(),
            m.n_vertices(),
            "{}",
            w.warning(soup.n_vertices())
        );
        assert_eq!(w.boundary_edges.1, 0);
        assert_eq!(w.components, (m.n_faces(), 1));
        assert_eq!(w.resolution.precision, Precision::Decimal(6));
        assert!(w.tol < 0.01 && w.tol > 1e-4, "{}", w.tol);
    }

    #[test]
    fn tolerance_weld_merges_near_vertices_only() {
        let m = Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0 + 1e-7, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0 - 1e-7, 0.0],
            ],
            vec![[0, 1, 2], [3, 4, 5]],
        );
        let (w, map) = weld_tolerance(&m, 1e-6);
        assert_eq!(w.n_vertices(), 4);
        assert_eq!(map, vec![0, 1, 2, 1, 3, 2]);
        let (w, _) = weld_tolerance(&m, 1e-9);
        assert_eq!(w.n_vertices(), 6);
    }
}
