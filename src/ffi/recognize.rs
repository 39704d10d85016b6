//! `st_recognize`: the whole method behind one call, with a progress callback that can cancel.

use super::{Failure, ffi_guard, st_mesh, st_params, st_report, st_status};
use crate::pipeline::{Params, Progress};
use std::ffi::{CString, c_char, c_int, c_void};

/// Progress callback: `stage` names the stage ("laplacian", "eigen", "heat", "cluster",
/// "features", ...; a NUL-terminated string valid during the call only), `fraction` in [0, 1]
/// is how far it is. Return 0 to go on, non-zero to cancel: `st_recognize` then returns
/// `ST_ERR_CANCELLED` within a fraction of a second.
///
/// It is called on the thread that called `st_recognize`, and must not unwind (throw a C++
/// exception or longjmp) through the library.
pub type st_progress_fn =
    Option<unsafe extern "C" fn(user: *mut c_void, stage: *const c_char, fraction: f64) -> c_int>;

/// Forwards the pipeline's progress to a C callback.
struct CProgress {
    callback: unsafe extern "C" fn(*mut c_void, *const c_char, f64) -> c_int,
    user: *mut c_void,
    /// NUL-terminated copies of the stage names seen so far (a handful).
    names: Vec<(String, CString)>,
}

impl Progress for CProgress {
    fn update(&mut self, stage: &str, fraction: f64) -> bool {
        let i = match self.names.iter().position(|(s, _)| s == stage) {
            Some(i) => i,
            None => {
                let c = CString::new(stage.replace('\0', " ")).unwrap_or_default();
                self.names.push((stage.to_string(), c));
                self.names.len() - 1
            }
        };
        let name = self.names[i].1.as_ptr();
        // Safety: the host promised a callable function; `name` lives across the call.
        unsafe { (self.callback)(self.user, name, fraction) == 0 }
    }
}

/// Recognizes the features of `mesh` with `params` (NULL for the defaults) and writes the
/// report to `*out` (NULL on failure; free it with `st_report_free`).
///
/// `progress` may be NULL; `user` is passed to it unchanged. Fails with
/// `ST_ERR_INVALID_ARGUMENT` for a region naming a vertex outside the mesh,
/// `ST_ERR_INVALID_MESH`, `ST_ERR_NUMERICAL`, or `ST_ERR_CANCELLED` when the callback returned
/// non-zero. Blocks the calling thread; distinct calls may run on distinct threads at once.
///
/// # Safety
/// `mesh` and `params` are NULL or live handles, `out` is NULL or writable, `progress` is NULL
/// or a function that can be called with `user`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_recognize(
    mesh: *const st_mesh,
    params: *const st_params,
    progress: st_progress_fn,
    user: *mut c_void,
    out: *mut *mut st_report,
) -> st_status {
    ffi_guard!("st_recognize", [mesh, out], clear[out], {
        let m = unsafe { &*mesh };
        let p = unsafe { super::params::params_or_default(params) };
        let p: &Params = &p;
        let result = match progress {
            Some(callback) => {
                let mut cb = CProgress {
                    callback,
                    user,
                    names: Vec::new(),
                };
                crate::pipeline::recognize(&m.mesh, p, &mut cb)
            }
            None => crate::pipeline::recognize(&m.mesh, p, &mut crate::pipeline::Silent),
        };
        let mut report = result.map_err(Failure::from)?;
        report.input.path = m.path.clone();
        // What the reader skipped or assumed comes first, as `recognize` on a file gives it.
        report.warnings.splice(0..0, m.warning_texts());
        let r = st_report::new(report)?;
        unsafe { *out = Box::into_raw(Box::new(r)) };
        Ok(st_status::ST_OK)
    })
}
