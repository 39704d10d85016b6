//! `st_params`: the recognition's parameters, one setter each, checked as they are set.

use super::{Failure, ffi_guard, st_status};
use crate::pipeline::{Method, Params, Refine};
use std::ffi::{CStr, CString, c_char};

/// The parameters of a recognition (see `shape_terra::pipeline::Params` for each one's meaning
/// and default). Opaque to C; made by [`st_params_default`], freed by [`st_params_free`].
///
/// Thread safety: several threads may pass the same parameters to `st_recognize` at once, but
/// a setter must not run while another thread uses the object.
pub struct st_params {
    pub(crate) params: Params,
    /// [`Params::to_json`] of `params`, NUL-terminated, refreshed by every setter: what
    /// [`st_params_json`] hands out.
    json: CString,
}

/// The parameters behind `params`, or the defaults for NULL (every entry point that takes
/// parameters accepts NULL for the defaults).
///
/// # Safety
/// `params` is NULL or a live `st_params`.
pub(crate) unsafe fn params_or_default<'a>(
    params: *const st_params,
) -> std::borrow::Cow<'a, Params> {
    if params.is_null() {
        std::borrow::Cow::Owned(Params::default())
    } else {
        std::borrow::Cow::Borrowed(unsafe { &(*params).params })
    }
}

impl st_params {
    /// Wraps `params`.
    fn new(params: Params) -> Self {
        let mut p = Self {
            params: Params::default(),
            json: CString::default(),
        };
        p.set_params(params);
        p
    }

    /// Replaces the parameters and their JSON text.
    fn set_params(&mut self, params: Params) {
        let text = serde_json::Value::Object(params.to_json()).to_string();
        // JSON text escapes control characters, so it holds no NUL.
        self.json = CString::new(text).unwrap_or_default();
        self.params = params;
    }

    /// The parameters held, for Rust code that receives an `st_params` (tests, embedders).
    pub fn params(&self) -> &Params {
        &self.params
    }
}

/// When to refine the mesh before the heat stage.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum st_refine {
    /// Refine raw, coarse or irregular tessellations (the default).
    ST_REFINE_AUTO = 0,
    /// Always remesh to the target edge length.
    ST_REFINE_ALWAYS = 1,
    /// Analyse the mesh as given (the paper's behaviour).
    ST_REFINE_NEVER = 2,
}

/// New parameters holding the defaults (300 eigenpairs, times 0.001 to 1 by 0.001, mu 4,
/// similarity 0.85 with levels 0.70 to 0.95, automatic refinement, intrinsic Delaunay on, seed
/// 0x5EED, whole mesh). NULL only if the library failed internally (see `st_last_error`).
#[unsafe(no_mangle)]
pub extern "C" fn st_params_default() -> *mut st_params {
    ffi_guard!("st_params_default", [], {
        Ok(Box::into_raw(Box::new(st_params::new(Params::default()))))
    })
}

/// Frees parameters; NULL is allowed and does nothing.
///
/// # Safety
/// `params` is NULL or a pointer from [`st_params_default`] not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_free(params: *mut st_params) {
    ffi_guard!("st_params_free", [], {
        if !params.is_null() {
            drop(unsafe { Box::from_raw(params) });
        }
        Ok(())
    })
}

/// Applies `change` to a copy of the parameters and keeps it only if the whole set is still
/// valid, so a rejected value leaves `params` as it was.
///
/// # Safety
/// `params` is a live, non-NULL `st_params` not used by another thread.
unsafe fn set(
    params: *mut st_params,
    change: impl FnOnce(&mut Params) -> Result<(), Failure>,
) -> Result<st_status, Failure> {
    let p = unsafe { &mut *params };
    let mut next = p.params.clone();
    change(&mut next)?;
    next.check().map_err(|e| Failure::invalid(e.0))?;
    p.set_params(next);
    Ok(st_status::ST_OK)
}

/// Number of smallest eigenpairs of the heat kernel, at least 1 (default 300).
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_eigenpairs(params: *mut st_params, n: usize) -> st_status {
    ffi_guard!("st_params_set_eigenpairs", [params], {
        unsafe {
            set(params, |p| {
                p.spectrum.k = n;
                Ok(())
            })
        }
    })
}

/// Relative residual tolerance of the eigenpairs, in (0, 1) (default 1e-6: the retention of a
/// spectrum converged to 1e-10, to about 1e-8; see `Params::eigen_tol`).
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_eigen_tol(params: *mut st_params, tol: f64) -> st_status {
    ffi_guard!("st_params_set_eigen_tol", [params], {
        unsafe {
            set(params, |p| {
                p.spectrum.tol = tol;
                Ok(())
            })
        }
    })
}

/// Times of the retention record at unit surface area: from `t_min` to `t_max` by `t_step`,
/// with `0 < t_min < t_max` and `t_step > 0` (default 0.001, 1, 0.001).
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_time_range(
    params: *mut st_params,
    t_min: f64,
    t_max: f64,
    t_step: f64,
) -> st_status {
    ffi_guard!("st_params_set_time_range", [params], {
        unsafe {
            set(params, |p| {
                p.heat.t_min = t_min;
                p.heat.t_max = t_max;
                p.heat.t_step = t_step;
                Ok(())
            })
        }
    })
}

/// Retention threshold mu, positive (default 4).
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_mu(params: *mut st_params, mu: f64) -> st_status {
    ffi_guard!("st_params_set_mu", [params], {
        unsafe {
            set(params, |p| {
                p.heat.mu = mu;
                Ok(())
            })
        }
    })
}

/// Similarity at which features are reported, in (0, 1] (default 0.85).
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_similarity(
    params: *mut st_params,
    similarity: f64,
) -> st_status {
    ffi_guard!("st_params_set_similarity", [params], {
        unsafe {
            set(params, |p| {
                p.filtering.report_level = similarity;
                Ok(())
            })
        }
    })
}

/// Similarity levels scanned by the multiscale filtering: `n` values in (0, 1], copied
/// (default 0.70, 0.75, ..., 0.95). `levels` may be NULL only when `n` is 0.
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread; `levels` is NULL or
/// valid for reading `n` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_similarity_levels(
    params: *mut st_params,
    levels: *const f64,
    n: usize,
) -> st_status {
    ffi_guard!("st_params_set_similarity_levels", [params], {
        if levels.is_null() && n > 0 {
            return Err(Failure::invalid(format!(
                "st_params_set_similarity_levels: `levels` is NULL but n is {n}"
            )));
        }
        let v = if n == 0 {
            Vec::new()
        } else {
            unsafe { std::slice::from_raw_parts(levels, n) }.to_vec()
        };
        unsafe {
            set(params, |p| {
                p.filtering.levels = v;
                Ok(())
            })
        }
    })
}

/// Target edge length of the refinement, in mesh units; 0 picks 1/50 of the bounding-box
/// diagonal (the default). Negative, infinite or NaN values are refused.
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_edge_length(
    params: *mut st_params,
    edge_length: f64,
) -> st_status {
    ffi_guard!("st_params_set_edge_length", [params], {
        unsafe {
            set(params, |p| {
                p.refine.edge_length = if edge_length == 0.0 {
                    None
                } else {
                    Some(edge_length)
                };
                Ok(())
            })
        }
    })
}

/// When to refine the mesh: one of [`st_refine`], passed as an int so that a value outside
/// the enum is refused rather than undefined.
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_refine(params: *mut st_params, refine: i32) -> st_status {
    ffi_guard!("st_params_set_refine", [params], {
        let r = match refine {
            0 => Refine::Auto,
            1 => Refine::Always,
            2 => Refine::Never,
            other => {
                return Err(Failure::invalid(format!(
                    "st_params_set_refine: {other} is not an st_refine value (0, 1 or 2)"
                )));
            }
        };
        unsafe {
            set(params, |p| {
                p.refine.mode = r;
                Ok(())
            })
        }
    })
}

/// Whether to flip to the intrinsic Delaunay triangulation before building the operator
/// (default true).
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_intrinsic_delaunay(
    params: *mut st_params,
    on: bool,
) -> st_status {
    ffi_guard!("st_params_set_intrinsic_delaunay", [params], {
        unsafe {
            set(params, |p| {
                p.operator.intrinsic_delaunay = on;
                Ok(())
            })
        }
    })
}

/// Seed of the eigen solver's random start (default 0x5EED): equal seeds give equal reports.
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_seed(params: *mut st_params, seed: u64) -> st_status {
    ffi_guard!("st_params_set_seed", [params], {
        unsafe {
            set(params, |p| {
                p.spectrum.seed = seed;
                Ok(())
            })
        }
    })
}

/// Restricts the analysis to `n` input vertices (a user's selection), copied; `vertices` NULL
/// with `n` 0 clears the restriction (the default: the whole mesh). Indices are checked
/// against the mesh by `st_recognize`.
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread; `vertices` is NULL or
/// valid for reading `n` uint32_t.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_region(
    params: *mut st_params,
    vertices: *const u32,
    n: usize,
) -> st_status {
    ffi_guard!("st_params_set_region", [params], {
        let region = match (vertices.is_null(), n) {
            (true, 0) => None,
            (true, _) => {
                return Err(Failure::invalid(format!(
                    "st_params_set_region: `vertices` is NULL but n is {n}"
                )));
            }
            (false, 0) => {
                return Err(Failure::invalid(
                    "st_params_set_region: an empty region selects nothing; pass NULL, 0 for the whole mesh",
                ));
            }
            (false, _) => Some(unsafe { std::slice::from_raw_parts(vertices, n) }.to_vec()),
        };
        unsafe {
            set(params, |p| {
                p.region = region;
                Ok(())
            })
        }
    })
}

/// Which stage 5 forms the features: `ST_METHOD_RIMS` (the default: rims of planar host faces,
/// confirmed by the heat islands) or `ST_METHOD_PAPER` (the paper's stage 5 as written).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum st_method {
    /// Rims of planar host faces (the default).
    ST_METHOD_RIMS = 0,
    /// The paper's stage 5: the heat islands, SVD axis through their cluster centroids.
    ST_METHOD_PAPER = 1,
}

/// How stage 5 forms features: one of [`st_method`], passed as an int so that a value outside
/// the enum is refused rather than undefined.
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_method(params: *mut st_params, method: i32) -> st_status {
    ffi_guard!("st_params_set_method", [params], {
        let m = match method {
            0 => Method::Rims,
            1 => Method::Paper,
            other => {
                return Err(Failure::invalid(format!(
                    "st_params_set_method: {other} is not an st_method value (0 or 1)"
                )));
            }
        };
        unsafe {
            set(params, |p| {
                p.method = m;
                Ok(())
            })
        }
    })
}

/// Skip the heat stages 1 to 4 (features from the part's faces alone; ignored by
/// `ST_METHOD_PAPER`, which needs them). Default false.
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_skip_heat(params: *mut st_params, skip: bool) -> st_status {
    ffi_guard!("st_params_set_skip_heat", [params], {
        unsafe {
            set(params, |p| {
                p.skip_heat = skip;
                Ok(())
            })
        }
    })
}

/// Sets any of the parameters from a JSON object of names and values, the names of the
/// report's `params` object, e.g. `{"eigenpairs": 100, "refine": "never", "t_min": 0.002}`.
/// Names not given keep their values. The whole object is applied or, on any error (not
/// UTF-8, not a JSON object, an unknown name, a value of the wrong type or out of range),
/// nothing is, and the message names the parameter. Every parameter that recognition uses can
/// be set this way; [`st_params_json`] lists them with their values.
///
/// # Safety
/// `params` is NULL or a live `st_params` not used by another thread; `json` is NULL or a
/// NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_set_json(
    params: *mut st_params,
    json: *const c_char,
) -> st_status {
    ffi_guard!("st_params_set_json", [params, json], {
        let text = unsafe { CStr::from_ptr(json) }.to_str().map_err(|e| {
            Failure::invalid(format!(
                "st_params_set_json: the text is not UTF-8 (byte {})",
                e.valid_up_to()
            ))
        })?;
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            Failure::invalid(format!(
                "st_params_set_json: not JSON: {e} (line {}, column {})",
                e.line(),
                e.column()
            ))
        })?;
        unsafe {
            set(params, |p| {
                p.set_json(&value)
                    .map_err(|e| Failure::invalid(format!("st_params_set_json: {e}")))
            })
        }
    })
}

/// The parameters as JSON (UTF-8, NUL-terminated): an object of every parameter by name with
/// its value, as in the report's `params` (with `region_vertices`, the region's size or null).
/// Read it from `st_params_default()` for the library's defaults. The text is owned by
/// `params` and valid until the next setter or `st_params_free` on it; NULL for NULL `params`.
///
/// # Safety
/// `params` is NULL or a live `st_params`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_params_json(params: *const st_params) -> *const c_char {
    ffi_guard!("st_params_json", [params], {
        Ok(unsafe { &*params }.json.as_ptr())
    })
}
