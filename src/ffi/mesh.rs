//! `st_mesh`: a validated triangle mesh, read from a file or built from a host's arrays.

use super::{Failure, ffi_guard, st_status};
use crate::mesh::{Mesh, validate};
use std::ffi::{CStr, c_char};
use std::path::PathBuf;

/// An indexed triangle mesh, checked when made (finite coordinates, triangle indices in
/// range, at least one triangle). Opaque to C.
///
/// Thread safety: immutable once made; may be shared by several threads, for instance to run
/// several recognitions at once.
pub struct st_mesh {
    pub(crate) mesh: Mesh,
    /// The file it was read from; empty for a mesh built from arrays.
    pub(crate) path: String,
    /// What the reader skipped or assumed (unknown statements, a header line it does not
    /// know, ...), as the report's `warnings` begin with them; NUL-terminated for C.
    pub(crate) warnings: Vec<std::ffi::CString>,
}

impl st_mesh {
    /// The reader's warnings as text.
    pub(crate) fn warning_texts(&self) -> Vec<String> {
        self.warnings
            .iter()
            .map(|w| w.to_string_lossy().into_owned())
            .collect()
    }
}

/// A path from C: bytes as the OS takes them on Unix, UTF-8 elsewhere.
///
/// # Safety
/// `path` is a NUL-terminated string.
pub(crate) unsafe fn path_from_c(path: *const c_char) -> Result<PathBuf, Failure> {
    let bytes = unsafe { CStr::from_ptr(path) }.to_bytes();
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        Ok(PathBuf::from(std::ffi::OsStr::from_bytes(bytes)))
    }
    #[cfg(not(unix))]
    {
        std::str::from_utf8(bytes)
            .map(PathBuf::from)
            .map_err(|_| Failure::invalid("st_mesh_read: path is not valid UTF-8"))
    }
}

fn checked(mesh: Mesh, path: String, warnings: Vec<String>) -> Result<*mut st_mesh, Failure> {
    validate(&mesh).map_err(|e| Failure::new(st_status::ST_ERR_INVALID_MESH, e.to_string()))?;
    // A warning is our own text: an interior NUL (from a name in the file) becomes U+FFFD.
    let warnings = warnings
        .into_iter()
        .map(|w| std::ffi::CString::new(w.replace('\0', "\u{fffd}")).unwrap_or_default())
        .collect();
    Ok(Box::into_raw(Box::new(st_mesh {
        mesh,
        path,
        warnings,
    })))
}

/// How many warnings the reader gave for `mesh` (what it skipped or assumed: unknown OBJ
/// statements, PLY header lines it does not know, superelement partitions, ...); 0 for a mesh
/// built from arrays, or NULL. Recognizing the mesh puts them first in the report's
/// `warnings`.
///
/// # Safety
/// `mesh` is NULL or a live `st_mesh`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_mesh_warning_count(mesh: *const st_mesh) -> usize {
    if mesh.is_null() {
        return 0;
    }
    unsafe { &*mesh }.warnings.len()
}

/// The reader's warning `i` of `mesh` (UTF-8, NUL-terminated, owned by the mesh: valid until
/// [`st_mesh_free`]); NULL when `mesh` is NULL or `i >= st_mesh_warning_count(mesh)`.
///
/// # Safety
/// `mesh` is NULL or a live `st_mesh`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_mesh_warning(mesh: *const st_mesh, i: usize) -> *const c_char {
    if mesh.is_null() {
        return std::ptr::null();
    }
    unsafe { &*mesh }
        .warnings
        .get(i)
        .map_or(std::ptr::null(), |w| w.as_ptr())
}

/// Reads the mesh in `path` (STL, PLY, OBJ, OFF, Nastran bulk data; told apart by content,
/// then extension) into `*out`.
///
/// Returns `ST_ERR_IO` when the file cannot be read, `ST_ERR_PARSE` when its content is not a
/// mesh (the message names the line or byte), `ST_ERR_INVALID_MESH` when it parses but cannot
/// be analysed. `*out` is NULL on failure; free a result with [`st_mesh_free`].
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `out` is NULL or points to writable storage for
/// one pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_mesh_read(path: *const c_char, out: *mut *mut st_mesh) -> st_status {
    ffi_guard!("st_mesh_read", [path, out], clear[out], {
        let p = unsafe { path_from_c(path) }?;
        let crate::io::MeshRead { mesh, warnings } =
            crate::io::read_mesh_warned(&p, &crate::io::ReadOptions::default())
                .map_err(crate::pipeline::Error::from)?;
        let m = checked(mesh, p.display().to_string(), warnings)?;
        unsafe { *out = m };
        Ok(st_status::ST_OK)
    })
}

/// Builds a mesh from a host's arrays, copying them: `xyz` holds `3 * n_vertices` coordinates
/// (x0, y0, z0, x1, ...) in mesh units, `triangles` holds `3 * n_triangles` 0-based vertex
/// indices, counter-clockwise seen from outside.
///
/// Returns `ST_ERR_INVALID_MESH` (with a message naming the vertex or triangle) for a NaN or
/// infinite coordinate, an index `>= n_vertices`, or no triangles; `ST_ERR_INVALID_ARGUMENT`
/// for a NULL array with a non-zero count. `*out` is NULL on failure; free a result with
/// [`st_mesh_free`].
///
/// # Safety
/// `xyz` is NULL or valid for reading `3 * n_vertices` doubles, `triangles` NULL or valid for
/// `3 * n_triangles` uint32_t; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_mesh_from_arrays(
    xyz: *const f64,
    n_vertices: usize,
    triangles: *const u32,
    n_triangles: usize,
    out: *mut *mut st_mesh,
) -> st_status {
    ffi_guard!("st_mesh_from_arrays", [out], clear[out], {
        if xyz.is_null() && n_vertices > 0 {
            return Err(Failure::invalid(format!(
                "st_mesh_from_arrays: `xyz` is NULL but n_vertices is {n_vertices}"
            )));
        }
        if triangles.is_null() && n_triangles > 0 {
            return Err(Failure::invalid(format!(
                "st_mesh_from_arrays: `triangles` is NULL but n_triangles is {n_triangles}"
            )));
        }
        let too_big = || Failure::invalid("st_mesh_from_arrays: array length overflows size_t");
        let nx = n_vertices.checked_mul(3).ok_or_else(too_big)?;
        let nt = n_triangles.checked_mul(3).ok_or_else(too_big)?;
        let xyz: &[f64] = if nx == 0 {
            &[]
        } else {
            unsafe { std::slice::from_raw_parts(xyz, nx) }
        };
        let tri: &[u32] = if nt == 0 {
            &[]
        } else {
            unsafe { std::slice::from_raw_parts(triangles, nt) }
        };
        let mesh = Mesh::new(
            xyz.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            tri.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        );
        let m = checked(mesh, String::new(), Vec::new())?;
        unsafe { *out = m };
        Ok(st_status::ST_OK)
    })
}

/// Frees a mesh; NULL is allowed and does nothing.
///
/// # Safety
/// `mesh` is NULL or a pointer from `st_mesh_read`/`st_mesh_from_arrays` not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_mesh_free(mesh: *mut st_mesh) {
    ffi_guard!("st_mesh_free", [], {
        if !mesh.is_null() {
            drop(unsafe { Box::from_raw(mesh) });
        }
        Ok(())
    })
}

/// Number of vertices of `mesh` (0 for NULL).
///
/// # Safety
/// `mesh` is NULL or a live mesh.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_mesh_vertex_count(mesh: *const st_mesh) -> usize {
    ffi_guard!("st_mesh_vertex_count", [mesh], {
        Ok(unsafe { &*mesh }.mesh.n_vertices())
    })
}

/// Number of triangles of `mesh` (0 for NULL).
///
/// # Safety
/// `mesh` is NULL or a live mesh.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_mesh_triangle_count(mesh: *const st_mesh) -> usize {
    ffi_guard!("st_mesh_triangle_count", [mesh], {
        Ok(unsafe { &*mesh }.mesh.n_faces())
    })
}

/// The mesh's coordinates, `3 * st_mesh_vertex_count` doubles (x0, y0, z0, x1, ...), owned by
/// the mesh and valid until it is freed; NULL for a NULL mesh. Lets a host display a mesh that
/// the library read.
///
/// # Safety
/// `mesh` is NULL or a live mesh.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_mesh_positions(mesh: *const st_mesh) -> *const f64 {
    ffi_guard!("st_mesh_positions", [mesh], {
        Ok(unsafe { &*mesh }.mesh.positions.as_ptr().cast::<f64>())
    })
}

/// The mesh's triangles, `3 * st_mesh_triangle_count` 0-based vertex indices, owned by the
/// mesh and valid until it is freed; NULL for a NULL mesh.
///
/// # Safety
/// `mesh` is NULL or a live mesh.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_mesh_triangles(mesh: *const st_mesh) -> *const u32 {
    ffi_guard!("st_mesh_triangles", [mesh], {
        Ok(unsafe { &*mesh }.mesh.triangles.as_ptr().cast::<u32>())
    })
}
