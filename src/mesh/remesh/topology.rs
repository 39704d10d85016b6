//! The working mesh of the remesher: a corner table (halfedge `3 f + k` runs from corner `k` to
//! corner `k + 1` of triangle `f`) with twins, feature-line labels on halfedges, and the three
//! local operations (split, collapse, flip) written as one "replace these triangles by those"
//! primitive, so that twin links and feature labels are rebuilt the same way for all three.

use crate::geom::{cross, dot, norm, scale, sub};
use crate::mesh::Mesh;
use crate::mesh::halfedges::{next, prev};

/// "No such element" in every index array.
pub(crate) const NONE: u32 = u32::MAX;

/// How a vertex may move.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// Never moves, never removed: a corner, or an input vertex the caller asked to keep.
    Fixed,
    /// On a feature line (sharp edge or open boundary): moves along it only.
    Crease,
    /// Free on its surface patch.
    Smooth,
}

/// The triangle mesh being remeshed.
#[derive(Debug, Clone, Default)]
pub(crate) struct Work {
    pub pos: Vec<[f64; 3]>,
    pub kind: Vec<Kind>,
    /// Feature line of a crease vertex (`NONE` otherwise).
    pub vline: Vec<u32>,
    pub valive: Vec<bool>,
    /// One outgoing halfedge per live vertex.
    pub vhe: Vec<u32>,
    /// For a vertex removed by a collapse, the vertex it was merged into.
    pub merged: Vec<u32>,
    pub tri: Vec<[u32; 3]>,
    /// Input surface patch of each triangle (patches are bounded by feature lines).
    pub fpatch: Vec<u32>,
    pub falive: Vec<bool>,
    pub twin: Vec<u32>,
    /// Feature line of each halfedge's edge, `NONE` for an ordinary edge. Open-boundary
    /// halfedges (no twin) always carry a line.
    pub hline: Vec<u32>,
    free: Vec<u32>,
}

#[inline]
pub(crate) fn face(h: u32) -> u32 {
    h / 3
}

/// Twice the area vector of a triangle.
#[inline]
pub(crate) fn area_vec(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    cross(sub(b, a), sub(c, a))
}

impl Work {
    /// Working mesh from the positions and the (manifold, consistently oriented) triangles.
    /// Returns the directed edge `(a, b)` that two triangles share in the same direction, or
    /// the vertex around which the triangles do not form one fan, as the error.
    pub(crate) fn build(mesh: &Mesh) -> Result<Self, BuildError> {
        let nv = mesh.n_vertices();
        let nf = mesh.n_faces();
        let mut w = Work {
            pos: mesh.positions.clone(),
            kind: vec![Kind::Smooth; nv],
            vline: vec![NONE; nv],
            valive: vec![false; nv],
            vhe: vec![NONE; nv],
            merged: vec![NONE; nv],
            tri: mesh.triangles.clone(),
            fpatch: vec![0; nf],
            falive: vec![true; nf],
            twin: vec![NONE; 3 * nf],
            hline: vec![NONE; 3 * nf],
            free: Vec::new(),
        };
        // The halfedges leaving each vertex (counting sort by origin): a halfedge's twin is
        // among the few leaving its destination, found without a sort or a search over all
        // of them (on a 1M-vertex mesh, a sort and a binary search per halfedge were a tenth
        // of the whole recognition).
        let mut start = vec![0u32; nv + 1];
        for t in &mesh.triangles {
            for &v in t {
                start[v as usize + 1] += 1;
            }
        }
        for v in 0..nv {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut out = vec![0u32; 3 * nf];
        for h in 0..3 * nf as u32 {
            let a = w.org(h) as usize;
            out[fill[a] as usize] = h;
            fill[a] += 1;
        }
        let leaving = |v: u32| &out[start[v as usize] as usize..start[v as usize + 1] as usize];
        // Two halfedges along the same directed edge: the smallest such edge, as a sort of
        // them all would meet it first.
        let mut same: Option<(u32, u32)> = None;
        for h in 0..3 * nf as u32 {
            let (a, b) = (w.org(h), w.dst(h));
            if leaving(a).iter().any(|&g| g != h && w.dst(g) == b)
                && same.is_none_or(|x| (a, b) < x)
            {
                same = Some((a, b));
            }
        }
        if let Some((a, b)) = same {
            return Err(BuildError::SameDirection(a, b));
        }
        for h in 0..3 * nf as u32 {
            let (a, b) = (w.org(h), w.dst(h));
            if let Some(&g) = leaving(b).iter().find(|&&g| w.dst(g) == a) {
                w.twin[h as usize] = g;
            }
        }
        let mut incident = vec![0u32; nv];
        for h in 0..3 * nf as u32 {
            let v = w.org(h);
            incident[v as usize] += 1;
            w.vhe[v as usize] = h;
            w.valive[v as usize] = true;
        }
        let mut ring = Vec::new();
        for (v, &count) in incident.iter().enumerate() {
            if w.valive[v] {
                w.ring(v as u32, &mut ring);
                if ring.len() != count as usize {
                    return Err(BuildError::NotAFan(v as u32));
                }
            }
        }
        Ok(w)
    }

    #[inline]
    pub(crate) fn org(&self, h: u32) -> u32 {
        self.tri[(h / 3) as usize][(h % 3) as usize]
    }
    #[inline]
    pub(crate) fn dst(&self, h: u32) -> u32 {
        self.tri[(h / 3) as usize][((h % 3 + 1) % 3) as usize]
    }
    #[inline]
    pub(crate) fn p(&self, v: u32) -> [f64; 3] {
        self.pos[v as usize]
    }
    #[inline]
    pub(crate) fn is_feature(&self, h: u32) -> bool {
        self.hline[h as usize] != NONE
    }
    #[inline]
    pub(crate) fn len2(&self, h: u32) -> f64 {
        let d = sub(self.p(self.dst(h)), self.p(self.org(h)));
        dot(d, d)
    }

    /// The outgoing halfedges of `v` in counter-clockwise order into `out`; returns whether
    /// `v` is on an open boundary (then `out` starts at the boundary halfedge leaving `v`, and
    /// the last neighbour, `org(prev(last))`, has no outgoing halfedge from `v`).
    pub(crate) fn ring(&self, v: u32, out: &mut Vec<u32>) -> bool {
        out.clear();
        let h0 = self.vhe[v as usize];
        if h0 == NONE {
            return false;
        }
        // Inside the surface (the common case) one walk counter-clockwise from `h0` gives the
        // ring in the order the two-pass walk below gives it: from the halfedge after `h0`
        // round to `h0` itself.
        let mut h = h0;
        loop {
            let t = self.twin[prev(h) as usize];
            if t == NONE || out.len() > self.twin.len() {
                break;
            }
            out.push(t);
            if t == h0 {
                return false;
            }
            h = t;
        }
        out.clear();
        let mut h = h0;
        let mut boundary = false;
        let mut guard = 0usize;
        loop {
            let t = self.twin[h as usize];
            if t == NONE {
                boundary = true;
                break;
            }
            let hn = next(t);
            if hn == h0 {
                break;
            }
            h = hn;
            guard += 1;
            if guard > self.twin.len() {
                break;
            }
        }
        let start = h;
        loop {
            out.push(h);
            let t = self.twin[prev(h) as usize];
            if t == NONE || t == start || out.len() > self.twin.len() {
                break;
            }
            h = t;
        }
        boundary
    }

    /// The neighbours of `v` into `nb` (with `ring` as scratch); returns whether `v` is on a
    /// boundary.
    pub(crate) fn neighbours(&self, v: u32, ring: &mut Vec<u32>, nb: &mut Vec<u32>) -> bool {
        let b = self.ring(v, ring);
        nb.clear();
        nb.extend(ring.iter().map(|&h| self.dst(h)));
        if b {
            if let Some(&last) = ring.last() {
                nb.push(self.org(prev(last)));
            }
        }
        b
    }

    /// Number of edges at `v`, and whether it is on a boundary.
    pub(crate) fn valence(&self, v: u32, ring: &mut Vec<u32>) -> (usize, bool) {
        let b = self.ring(v, ring);
        (ring.len() + b as usize, b)
    }

    /// Third vertex of the triangle of `h`.
    #[inline]
    pub(crate) fn opposite(&self, h: u32) -> u32 {
        self.dst(next(h))
    }

    /// Replaces the triangles `old` by `new` (corners, patch), relinking twins inside the new
    /// set and to the unchanged triangles around it. Each new edge takes its feature line from
    /// `lines` if listed there (undirected), else from the unchanged twin across it, else from
    /// the same edge among the old triangles, else none. Updates the outgoing halfedge of
    /// every corner of a new triangle.
    pub(crate) fn replace(
        &mut self,
        old: &[u32],
        new: &[([u32; 3], u32)],
        lines: &[([u32; 2], u32)],
    ) {
        let mut outer: Vec<([u32; 2], u32)> = Vec::with_capacity(3 * old.len());
        let mut old_lines: Vec<([u32; 2], u32)> = Vec::with_capacity(3 * old.len());
        for &f in old {
            for k in 0..3 {
                let h = 3 * f + k;
                let (a, b) = (self.org(h), self.dst(h));
                let t = self.twin[h as usize];
                if t != NONE && !old.contains(&face(t)) {
                    outer.push(([a, b], t));
                    self.twin[t as usize] = NONE;
                }
                if self.hline[h as usize] != NONE {
                    old_lines.push(([a.min(b), a.max(b)], self.hline[h as usize]));
                }
            }
            self.falive[f as usize] = false;
        }
        let mut slots: Vec<u32> = Vec::with_capacity(new.len());
        for i in 0..new.len() {
            let f = if i < old.len() {
                old[i]
            } else if let Some(f) = self.free.pop() {
                f
            } else {
                self.tri.push([0; 3]);
                self.fpatch.push(0);
                self.falive.push(false);
                self.twin.extend_from_slice(&[NONE; 3]);
                self.hline.extend_from_slice(&[NONE; 3]);
                (self.tri.len() - 1) as u32
            };
            slots.push(f);
        }
        for &f in old.iter().skip(new.len()) {
            self.free.push(f);
        }
        for (i, &(t, patch)) in new.iter().enumerate() {
            let f = slots[i] as usize;
            self.tri[f] = t;
            self.fpatch[f] = patch;
            self.falive[f] = true;
            for k in 0..3 {
                self.twin[3 * f + k] = NONE;
            }
        }
        for (i, &f) in slots.iter().enumerate() {
            for k in 0..3u32 {
                let h = 3 * f + k;
                let (a, b) = (self.org(h), self.dst(h));
                let key = [a.min(b), a.max(b)];
                if self.twin[h as usize] == NONE {
                    let mut found = NONE;
                    'search: for &g in &slots[i..] {
                        for j in 0..3u32 {
                            let hh = 3 * g + j;
                            if hh != h && self.org(hh) == b && self.dst(hh) == a {
                                found = hh;
                                break 'search;
                            }
                        }
                    }
                    if found == NONE {
                        if let Some(&(_, t)) = outer.iter().find(|o| o.0 == [a, b]) {
                            found = t;
                        }
                    }
                    if found != NONE {
                        self.twin[h as usize] = found;
                        self.twin[found as usize] = h;
                    }
                }
                let line = if let Some(&(_, l)) = lines.iter().find(|e| e.0 == key) {
                    l
                } else if let Some(&(_, t)) = outer.iter().find(|o| o.0 == [a, b]) {
                    self.hline[t as usize]
                } else if let Some(&(_, l)) = old_lines.iter().find(|e| e.0 == key) {
                    l
                } else {
                    NONE
                };
                self.hline[h as usize] = line;
                let t = self.twin[h as usize];
                if t != NONE {
                    self.hline[t as usize] = line;
                }
                self.vhe[a as usize] = h;
            }
        }
    }

    /// Splits the edge of `h` at `pos`; returns the new vertex.
    pub(crate) fn split(&mut self, h: u32, pos: [f64; 3], kind: Kind, line: u32) -> u32 {
        let (a, b, c) = (self.org(h), self.dst(h), self.opposite(h));
        let m = self.pos.len() as u32;
        self.pos.push(pos);
        self.kind.push(kind);
        self.vline.push(line);
        self.valive.push(true);
        self.vhe.push(NONE);
        self.merged.push(NONE);
        let f0 = face(h);
        let p0 = self.fpatch[f0 as usize];
        let el = self.hline[h as usize];
        let t = self.twin[h as usize];
        let mut old = vec![f0];
        let mut new = vec![([a, m, c], p0), ([m, b, c], p0)];
        if t != NONE {
            let d = self.opposite(t);
            let f1 = face(t);
            let p1 = self.fpatch[f1 as usize];
            old.push(f1);
            new.push(([b, m, d], p1));
            new.push(([m, a, d], p1));
        }
        let lines = [([a.min(m), a.max(m)], el), ([b.min(m), b.max(m)], el)];
        self.replace(&old, &new, &lines);
        m
    }

    /// Removes `rem`, merging it into its neighbour `keep` (which keeps its position). The
    /// caller has checked that this is allowed
    /// ([`Remesher::collapse_ok`](super::Remesher::collapse_ok)), and gives the ring of `rem`
    /// as [`Self::ring`] lists it (that check has just walked it).
    pub(crate) fn collapse(&mut self, rem: u32, keep: u32, ring: &[u32]) {
        let mut old = Vec::with_capacity(ring.len());
        let mut new = Vec::with_capacity(ring.len());
        let mut lines = Vec::new();
        for &h in ring.iter() {
            let f = face(h);
            old.push(f);
            let t = self.tri[f as usize];
            if !t.contains(&keep) {
                let r = t.map(|v| if v == rem { keep } else { v });
                new.push((r, self.fpatch[f as usize]));
            }
            for hh in [h, prev(h)] {
                let l = self.hline[hh as usize];
                let x = if hh == h { self.dst(hh) } else { self.org(hh) };
                if l != NONE && x != keep {
                    lines.push(([x.min(keep), x.max(keep)], l));
                }
            }
        }
        self.replace(&old, &new, &lines);
        self.valive[rem as usize] = false;
        self.vhe[rem as usize] = NONE;
        self.merged[rem as usize] = keep;
    }

    /// Flips the (interior) edge of `h`.
    pub(crate) fn flip(&mut self, h: u32) {
        let t = self.twin[h as usize];
        let (a, b, c, d) = (self.org(h), self.dst(h), self.opposite(h), self.opposite(t));
        let p = self.fpatch[face(h) as usize];
        let q = self.fpatch[face(t) as usize];
        self.replace(&[face(h), face(t)], &[([c, a, d], p), ([d, b, c], q)], &[]);
    }

    /// The halfedge from `a` to `b`, or one from `b` to `a` if the edge is on a boundary with
    /// only that direction; `None` when they are not neighbours.
    pub(crate) fn find_edge(&self, a: u32, b: u32, ring: &mut Vec<u32>) -> Option<u32> {
        if !self.valive[a as usize] {
            return None;
        }
        let bd = self.ring(a, ring);
        if let Some(&h) = ring.iter().find(|&&h| self.dst(h) == b) {
            return Some(h);
        }
        if bd {
            let last = *ring.last()?;
            if self.org(prev(last)) == b {
                return Some(prev(last));
            }
        }
        None
    }

    /// Area vector of triangle `f` with vertex `v` moved to `q`.
    pub(crate) fn moved_area_vec(&self, f: u32, v: u32, q: [f64; 3]) -> [f64; 3] {
        let t = self.tri[f as usize];
        let p = |i: usize| if t[i] == v { q } else { self.p(t[i]) };
        area_vec(p(0), p(1), p(2))
    }

    /// Unit normal at `v` from the area-weighted normals of its triangles.
    pub(crate) fn vertex_normal(&self, ring: &[u32]) -> [f64; 3] {
        let mut n = [0.0; 3];
        for &h in ring {
            let t = self.tri[face(h) as usize];
            let a = area_vec(self.p(t[0]), self.p(t[1]), self.p(t[2]));
            n = crate::geom::add(n, a);
        }
        let l = norm(n);
        if l > 0.0 { scale(n, 1.0 / l) } else { n }
    }
}

/// Why the working mesh could not be built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum BuildError {
    /// Two triangles run along edge `(a, b)` in the same direction.
    SameDirection(u32, u32),
    /// The triangles around this vertex form more than one fan.
    NotAFan(u32),
}
