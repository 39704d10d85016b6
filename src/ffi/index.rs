//! The feature index (index-v1) through the C ABI: the batch's selection of input files
//! (`st_inputs_*`), one part recognized into a row that travels as JSON (`st_part_*`), and
//! the database those rows are written to (`st_index_*`).
//!
//! Why: a batch spread over other processes or machines (the Python package's Dask batch)
//! lists its inputs, recognizes each part and writes each row with the very code of
//! `shape-terra batch` (`crate::index`), so the two produce the same index. The split is the
//! batch's own: listing and writing happen where the database is, recognition anywhere.

use super::mesh::path_from_c;
use super::{Failure, ffi_guard, st_params, st_status};
use crate::index::{self, Input, PartRow};
use crate::io::ReadOptions;
use crate::pipeline::Params;
use std::ffi::{CStr, CString, c_char};
use std::path::PathBuf;
use std::sync::Mutex;

fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

/// UTF-8 text from C, naming the argument when it is not UTF-8.
///
/// # Safety
/// `s` is a NUL-terminated string.
unsafe fn text_from_c<'a>(name: &str, s: *const c_char) -> Result<&'a str, Failure> {
    unsafe { CStr::from_ptr(s) }
        .to_str()
        .map_err(|_| Failure::invalid(format!("{name} is not valid UTF-8")))
}

fn db_failure(e: index::Error) -> Failure {
    Failure::new(st_status::ST_ERR_IO, e.to_string())
}

/// The input files of a batch, in the order `shape-terra batch` takes them. Opaque to C; made
/// by [`st_inputs_list`], freed by [`st_inputs_free`]. Immutable: may be shared by threads.
pub struct st_inputs {
    inputs: Vec<Input>,
    files: Vec<CString>,
    paths: Vec<CString>,
    warnings: Vec<CString>,
}

/// Lists the mesh files that `paths` (`n` NUL-terminated strings) name, exactly as `shape-terra
/// batch PATH...` selects them: folders searched recursively, in name order, for `.stl .ply
/// .obj .off .bdf .nas .dat` (any case; links to files followed, links to folders not), files
/// taken whatever their name, glob patterns expanded. Each input has the file to open
/// ([`st_inputs_file`]) and the path the index records ([`st_inputs_path`]: as given, or
/// relative to the folder given). A pattern that matches nothing is a warning
/// ([`st_inputs_warning`]).
///
/// Fails with `ST_ERR_IO` naming a path that is neither a file, a folder nor a pattern, a
/// folder that cannot be listed, or a bad pattern. `*out` is NULL on failure.
///
/// # Safety
/// `paths` is NULL (with `n = 0`) or valid for reading `n` pointers to NUL-terminated strings;
/// `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_inputs_list(
    paths: *const *const c_char,
    n: usize,
    out: *mut *mut st_inputs,
) -> st_status {
    ffi_guard!("st_inputs_list", [out], clear[out], {
        if paths.is_null() && n > 0 {
            return Err(Failure::invalid(
                "st_inputs_list: `paths` is NULL with n > 0",
            ));
        }
        let mut args = Vec::with_capacity(n);
        for k in 0..n {
            let p = unsafe { *paths.add(k) };
            if p.is_null() {
                return Err(Failure::invalid(format!(
                    "st_inputs_list: paths[{k}] is NULL"
                )));
            }
            args.push(unsafe { path_from_c(p) }?.to_string_lossy().into_owned());
        }
        let (mut inputs, mut warnings) = (Vec::new(), Vec::new());
        index::for_each_input(
            &args,
            &mut |arg| warnings.push(c_text(&format!("{arg}: the pattern matches no file"))),
            &mut |i| {
                inputs.push(i);
                true
            },
        )
        .map_err(db_failure)?;
        let list = st_inputs {
            files: inputs
                .iter()
                .map(|i| c_text(&i.file.to_string_lossy()))
                .collect(),
            paths: inputs.iter().map(|i| c_text(&i.shown)).collect(),
            inputs,
            warnings,
        };
        unsafe { *out = Box::into_raw(Box::new(list)) };
        Ok(st_status::ST_OK)
    })
}

/// Number of inputs listed; 0 for NULL.
///
/// # Safety
/// `inputs` is NULL or a live list.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_inputs_count(inputs: *const st_inputs) -> usize {
    ffi_guard!("st_inputs_count", [inputs], {
        Ok(unsafe { &*inputs }.inputs.len())
    })
}

/// The file to open of input `k`, owned by the list; NULL when `k` is out of range.
///
/// # Safety
/// `inputs` is NULL or a live list.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_inputs_file(inputs: *const st_inputs, k: usize) -> *const c_char {
    ffi_guard!("st_inputs_file", [inputs], {
        let l = unsafe { &*inputs };
        l.files
            .get(k)
            .map(|s| s.as_ptr())
            .ok_or_else(|| Failure::invalid(format!("st_inputs_file: input {k} does not exist")))
    })
}

/// The path the index records for input `k` (index-v1's `parts.path`), owned by the list;
/// NULL when `k` is out of range.
///
/// # Safety
/// `inputs` is NULL or a live list.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_inputs_path(inputs: *const st_inputs, k: usize) -> *const c_char {
    ffi_guard!("st_inputs_path", [inputs], {
        let l = unsafe { &*inputs };
        l.paths
            .get(k)
            .map(|s| s.as_ptr())
            .ok_or_else(|| Failure::invalid(format!("st_inputs_path: input {k} does not exist")))
    })
}

/// Number of warnings (patterns that matched no file); 0 for NULL.
///
/// # Safety
/// `inputs` is NULL or a live list.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_inputs_warning_count(inputs: *const st_inputs) -> usize {
    ffi_guard!("st_inputs_warning_count", [inputs], {
        Ok(unsafe { &*inputs }.warnings.len())
    })
}

/// Warning `k`, owned by the list; NULL when `k` is out of range.
///
/// # Safety
/// `inputs` is NULL or a live list.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_inputs_warning(inputs: *const st_inputs, k: usize) -> *const c_char {
    ffi_guard!("st_inputs_warning", [inputs], {
        let l = unsafe { &*inputs };
        l.warnings.get(k).map(|s| s.as_ptr()).ok_or_else(|| {
            Failure::invalid(format!("st_inputs_warning: warning {k} does not exist"))
        })
    })
}

/// Frees an input list; NULL is allowed and does nothing.
///
/// # Safety
/// `inputs` is NULL or a pointer from `st_inputs_list` not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_inputs_free(inputs: *mut st_inputs) {
    ffi_guard!("st_inputs_free", [], {
        if !inputs.is_null() {
            drop(unsafe { Box::from_raw(inputs) });
        }
        Ok(())
    })
}

/// One part of a batch, recognized: its row of the index (report or error) as JSON. Opaque to
/// C; made by [`st_part_recognize`], freed by [`st_part_free`]. Immutable.
pub struct st_part {
    json: CString,
}

/// Recognizes the mesh in `file` as `shape-terra batch` does one part, and writes its row to
/// `*out`: `path` is what the index records (see [`st_inputs_path`]; it becomes the report's
/// `input.path`), `sha256` the file's hex SHA-256 (NULL: computed here), `params` the
/// parameters (NULL for the defaults). A file that cannot be read or analysed, or a panic
/// inside recognition, is not a failure of this call: the row records the one-line error that
/// `shape-terra batch` records. [`st_part_json`] gives the row, [`st_index_insert_part`]
/// writes it.
///
/// Fails (`*out` NULL) with `ST_ERR_IO` only when `sha256` is NULL and the file cannot be
/// opened to hash it (`shape-terra batch` reports such a file and does not index it), and
/// `ST_ERR_INVALID_ARGUMENT` for a NULL `file`/`path` or a malformed `sha256`.
///
/// # Safety
/// `file` and `path` are NULL or NUL-terminated strings, `sha256` NULL or a NUL-terminated
/// string, `params` NULL or a live handle, `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_part_recognize(
    file: *const c_char,
    path: *const c_char,
    sha256: *const c_char,
    params: *const st_params,
    out: *mut *mut st_part,
) -> st_status {
    ffi_guard!("st_part_recognize", [file, path, out], clear[out], {
        let file: PathBuf = unsafe { path_from_c(file) }?;
        let shown = unsafe { text_from_c("st_part_recognize: `path`", path) }?.to_string();
        let sha = if sha256.is_null() {
            index::sha256_file(&file).map_err(|e| {
                Failure::new(
                    st_status::ST_ERR_IO,
                    format!("{}: cannot read: {e}", file.display()),
                )
            })?
        } else {
            let s = unsafe { text_from_c("st_part_recognize: `sha256`", sha256) }?;
            if s.len() != 64 || !s.bytes().all(|b| b.is_ascii_hexdigit()) {
                return Err(Failure::invalid(format!(
                    "st_part_recognize: `sha256` must be 64 hex digits, got {s:?}"
                )));
            }
            s.to_ascii_lowercase()
        };
        let p = unsafe { super::params::params_or_default(params) };
        let p: &Params = &p;
        let input = Input { file, shown };
        let row = index::recognize_part(&input, sha, p, &ReadOptions::default());
        let part = st_part {
            json: c_text(&row.to_json()),
        };
        unsafe { *out = Box::into_raw(Box::new(part)) };
        Ok(st_status::ST_OK)
    })
}

/// The part's row as JSON (UTF-8, owned by the part): `{"path", "sha256", "seconds", "status":
/// "ok" | "error", "error", "report"}` with the whole report-v1 document in `report` (null on
/// error) and the one-line message in `error` (null when ok). NULL for a NULL part.
///
/// # Safety
/// `part` is NULL or a live part.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_part_json(part: *const st_part) -> *const c_char {
    ffi_guard!("st_part_json", [part], {
        Ok(unsafe { &*part }.json.as_ptr())
    })
}

/// Frees a part; NULL is allowed and does nothing.
///
/// # Safety
/// `part` is NULL or a pointer from `st_part_recognize` not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_part_free(part: *mut st_part) {
    ffi_guard!("st_part_free", [], {
        if !part.is_null() {
            drop(unsafe { Box::from_raw(part) });
        }
        Ok(())
    })
}

/// A feature index (index-v1) open for writing. Opaque to C; made by [`st_index_open`], freed
/// by [`st_index_free`]. Calls on one index are serialised (a lock), so threads may share it.
pub struct st_index {
    conn: Mutex<rusqlite::Connection>,
    path: PathBuf,
}

/// Opens the SQLite feature index `db` for writing, creating it with the schema of index-v1 if
/// it does not exist, as `shape-terra batch --db` does (WAL, `synchronous = NORMAL`). Fails
/// with `ST_ERR_IO` naming the file when it cannot be opened or is not an index-v1 database.
///
/// # Safety
/// `db` is NULL or a NUL-terminated string, `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_index_open(db: *const c_char, out: *mut *mut st_index) -> st_status {
    ffi_guard!("st_index_open", [db, out], clear[out], {
        let path = unsafe { path_from_c(db) }?;
        let conn = index::open_write(&path).map_err(db_failure)?;
        let idx = st_index {
            conn: Mutex::new(conn),
            path,
        };
        unsafe { *out = Box::into_raw(Box::new(idx)) };
        Ok(st_status::ST_OK)
    })
}

impl st_index {
    fn with<T>(
        &self,
        f: impl FnOnce(&mut rusqlite::Connection) -> rusqlite::Result<T>,
    ) -> Result<T, Failure> {
        let mut conn = self.conn.lock().unwrap_or_else(|e| e.into_inner());
        f(&mut conn).map_err(|e| db_failure(index::db::db_error(&self.path, e)))
    }
}

/// Writes `*out` = whether a part with these bytes (hex SHA-256) is indexed, as a batch asks
/// before recognizing a file. Fails with `ST_ERR_IO` when the database cannot be read.
///
/// # Safety
/// `index` is NULL or a live index, `sha256` NULL or a NUL-terminated string, `out` NULL or
/// writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_index_contains(
    index: *const st_index,
    sha256: *const c_char,
    out: *mut bool,
) -> st_status {
    ffi_guard!("st_index_contains", [index, sha256, out], {
        let sha = unsafe { text_from_c("st_index_contains: `sha256`", sha256) }?;
        let found = unsafe { &*index }.with(|c| index::is_indexed(c, sha))?;
        unsafe { *out = found };
        Ok(st_status::ST_OK)
    })
}

/// Writes the part row `part_json` (as [`st_part_json`] gives it) with its features in one
/// transaction, exactly as `shape-terra batch` writes a part; `*inserted` (when not NULL) is
/// false when a part with the same bytes was indexed already (nothing is written then).
/// Fails with `ST_ERR_INVALID_ARGUMENT` for text that is not a part row, `ST_ERR_IO` when the
/// database cannot be written.
///
/// # Safety
/// `index` is NULL or a live index, `part_json` NULL or a NUL-terminated string, `inserted`
/// NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_index_insert_part(
    index: *const st_index,
    part_json: *const c_char,
    inserted: *mut bool,
) -> st_status {
    ffi_guard!("st_index_insert_part", [index, part_json], {
        let text = unsafe { text_from_c("st_index_insert_part: `part_json`", part_json) }?;
        let row = PartRow::from_json(text)
            .map_err(|e| Failure::invalid(format!("st_index_insert_part: {e}")))?;
        let done = unsafe { &*index }.with(|c| index::insert_part(c, &row))?;
        if !inserted.is_null() {
            unsafe { *inserted = done };
        }
        Ok(st_status::ST_OK)
    })
}

/// Deletes the parts recorded as failed, so that they are recognized again (`shape-terra batch
/// --retry-errors`); `*deleted` (when not NULL) is how many.
///
/// # Safety
/// `index` is NULL or a live index, `deleted` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_index_delete_errors(
    index: *const st_index,
    deleted: *mut usize,
) -> st_status {
    ffi_guard!("st_index_delete_errors", [index], {
        let n = unsafe { &*index }.with(|c| index::db::delete_errors(c))?;
        if !deleted.is_null() {
            unsafe { *deleted = n };
        }
        Ok(st_status::ST_OK)
    })
}

/// Writes `*out` = whether the parts indexed before were recognized with other parameters than
/// `params` (NULL: the defaults), the solver's `threads` and the region aside: `shape-terra
/// batch` then warns that those parts are skipped, not recognized again. False for an index
/// with no report yet.
///
/// # Safety
/// `index` is NULL or a live index, `params` NULL or a live handle, `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_index_params_differ(
    index: *const st_index,
    params: *const st_params,
    out: *mut bool,
) -> st_status {
    ffi_guard!("st_index_params_differ", [index, out], {
        let p = unsafe { super::params::params_or_default(params) };
        let p: &Params = &p;
        let differ = unsafe { &*index }.with(|c| index::db::params_differ(c, p))?;
        unsafe { *out = differ };
        Ok(st_status::ST_OK)
    })
}

/// Closes an index; NULL is allowed and does nothing.
///
/// # Safety
/// `index` is NULL or a pointer from `st_index_open` not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_index_free(index: *mut st_index) {
    ffi_guard!("st_index_free", [], {
        if !index.is_null() {
            drop(unsafe { Box::from_raw(index) });
        }
        Ok(())
    })
}
