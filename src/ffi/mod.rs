//! The C ABI: opaque handles, a status enum and the last error's message, for FreeCAD's ctypes
//! binding and any C or C++ host (`include/shape_terra.h` is generated from this module by
//! `scripts/gen_header.sh`).
//!
//! Conventions, after rure, rustls-ffi and libimagequant:
//! - every symbol starts with `st_`; handles are opaque and come in `*_new`/`*_read`/... and
//!   `*_free` pairs, where `*_free` accepts NULL;
//! - a function that can fail returns [`st_status`], writes its result through an out pointer
//!   (set to NULL first, so a host never frees garbage), and leaves a message for
//!   [`st_last_error`] on the calling thread;
//! - every exported body runs inside [`ffi_guard!`], which checks the pointer arguments for NULL
//!   and catches panics, so a Rust panic never unwinds into FreeCAD or a C++ host (it becomes
//!   [`st_status::ST_ERR_INTERNAL`]). With `panic = "abort"` nothing could be caught: the crate
//!   keeps the default unwinding.
//!
//! Thread safety: [`st_mesh`] and [`st_report`] are immutable once made and may be shared
//! between threads; an [`st_params`] may be read by several threads at once (several
//! recognitions with the same parameters) but not written while it is read. The last error is
//! per thread.

#![allow(non_camel_case_types)]
// The safety contract of every export is the C header's: pointers are NULL or valid for the
// documented length; each function says what it needs under "Safety".

use crate::pipeline::Error;
use std::cell::RefCell;
use std::ffi::{CString, c_char};

pub mod index;
pub mod mesh;
pub mod params;
pub mod recognize;
pub mod report;

pub use index::*;
pub use mesh::*;
pub use params::*;
pub use recognize::*;
pub use report::*;

/// Version of this ABI: raised whenever a symbol changes meaning or signature (additions keep
/// it). A host can compare it with the value its header was built with.
pub const ST_ABI_VERSION: u32 = 1;

/// Outcome of a call. Every value other than `ST_OK` leaves a message for [`st_last_error`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum st_status {
    /// Success.
    ST_OK = 0,
    /// A NULL pointer where an object is required, an index out of range, or a parameter out
    /// of its domain.
    ST_ERR_INVALID_ARGUMENT = 1,
    /// A file could not be opened or read.
    ST_ERR_IO = 2,
    /// A file was read but is not a valid mesh of its format (the message names the line or
    /// byte).
    ST_ERR_PARSE = 3,
    /// The mesh cannot be analysed: non-finite coordinates, triangle indices out of range, no
    /// triangles, zero area, an inconsistent orientation where the refinement needs one (the
    /// message names the input's vertex or edge), ... (Non-manifold vertices and edges are
    /// split, not refused: the report's warnings say so.)
    ST_ERR_INVALID_MESH = 4,
    /// A numerical stage failed (the eigen solver did not converge, a factorisation failed).
    ST_ERR_NUMERICAL = 5,
    /// The progress callback asked to stop.
    ST_ERR_CANCELLED = 6,
    /// A bug: a panic inside the library was caught at the boundary.
    ST_ERR_INTERNAL = 7,
}

/// Why an exported call failed: the status to return and the message for [`st_last_error`].
#[derive(Debug)]
pub(crate) struct Failure {
    pub(crate) status: st_status,
    pub(crate) message: String,
}

impl Failure {
    pub(crate) fn new(status: st_status, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
        }
    }
    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        Self::new(st_status::ST_ERR_INVALID_ARGUMENT, message)
    }
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        use crate::io::ReadError;
        let status = match &e {
            Error::Read(ReadError::Io { .. }) => st_status::ST_ERR_IO,
            Error::Read(ReadError::Parse { .. }) => st_status::ST_ERR_PARSE,
            e if e.is_invalid_mesh() => st_status::ST_ERR_INVALID_MESH,
            Error::Spectrum(_) | Error::Heat(_) | Error::Remesh(_) => st_status::ST_ERR_NUMERICAL,
            Error::InvalidParams(_) => st_status::ST_ERR_INVALID_ARGUMENT,
            Error::Cancelled => st_status::ST_ERR_CANCELLED,
            // A variant added later and not yet mapped is still reported, as a bug.
            #[allow(unreachable_patterns)]
            _ => st_status::ST_ERR_INTERNAL,
        };
        Self::new(status, e.to_string())
    }
}

/// What an export returns when it fails: a status, NULL, or zero.
pub(crate) trait FailValue {
    fn fail_value(status: st_status) -> Self;
}

impl FailValue for st_status {
    fn fail_value(status: st_status) -> Self {
        status
    }
}

impl<T> FailValue for *mut T {
    fn fail_value(_: st_status) -> Self {
        std::ptr::null_mut()
    }
}

impl<T> FailValue for *const T {
    fn fail_value(_: st_status) -> Self {
        std::ptr::null()
    }
}

impl FailValue for usize {
    fn fail_value(_: st_status) -> Self {
        0
    }
}

impl FailValue for () {
    fn fail_value(_: st_status) -> Self {}
}

thread_local! {
    /// Message of the last failure on this thread, NUL-terminated for C.
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

/// Stores `message` as this thread's last error (interior NULs become spaces).
pub(crate) fn set_last_error(message: &str) {
    let c = CString::new(message.replace('\0', " ")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

/// Text of a caught panic's payload.
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// The one boundary of every export: checks the named pointer arguments for NULL, runs the
/// body (which returns `Result<T, Failure>`) under `catch_unwind`, and turns a failure or a
/// panic into the function's fail value (a status, NULL or 0) plus a last-error message.
///
/// `ffi_guard!(fn_name, [ptr_a, ptr_b], { body })`; pointers listed in the brackets must not
/// be NULL (the message names the first that is). `ffi_guard!(fn_name, [..], clear [out],
/// { body })` first sets each non-NULL out pointer `*out` to NULL, so that a host never finds
/// a stale handle there after a failure, whichever check fails.
macro_rules! ffi_guard {
    ($name:literal, [$($ptr:ident),*], clear [$($out:ident),*], $body:block) => {{
        $(
            if !$out.is_null() {
                // Safety: the caller passes NULL or a writable pointer (the header's contract).
                unsafe { *$out = ::std::ptr::null_mut() };
            }
        )*
        $crate::ffi::ffi_guard!($name, [$($ptr),*], $body)
    }};
    ($name:literal, [$($ptr:ident),*], $body:block) => {{
        let run = || -> ::std::result::Result<_, $crate::ffi::Failure> {
            $(
                if $ptr.is_null() {
                    return Err($crate::ffi::Failure::invalid(concat!(
                        $name, ": argument `", stringify!($ptr), "` is NULL"
                    )));
                }
            )*
            $body
        };
        match ::std::panic::catch_unwind(::std::panic::AssertUnwindSafe(run)) {
            Ok(Ok(value)) => value,
            Ok(Err(failure)) => {
                $crate::ffi::set_last_error(&failure.message);
                $crate::ffi::FailValue::fail_value(failure.status)
            }
            Err(payload) => {
                $crate::ffi::set_last_error(&format!(
                    "{}: internal error (caught panic: {})",
                    $name,
                    $crate::ffi::panic_message(&*payload)
                ));
                $crate::ffi::FailValue::fail_value($crate::ffi::st_status::ST_ERR_INTERNAL)
            }
        }
    }};
}
pub(crate) use ffi_guard;

/// Message of the last failure on the calling thread, or "" when nothing has failed yet.
///
/// The text is UTF-8, owned by the library and valid until the next failing call on the same
/// thread; successful calls leave it unchanged. Never NULL.
#[unsafe(no_mangle)]
pub extern "C" fn st_last_error() -> *const c_char {
    // Reading a thread-local cannot panic short of the thread being torn down; the guard
    // still applies, and then answers NULL.
    let p = ffi_guard!("st_last_error", [], {
        Ok(LAST_ERROR.with(|e| e.borrow().as_ptr()))
    });
    if p.is_null() { c"".as_ptr() } else { p }
}

/// Version of the library, "MAJOR.MINOR.PATCH" (static storage, never NULL).
#[unsafe(no_mangle)]
pub extern "C" fn st_version() -> *const c_char {
    const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "\0");
    VERSION.as_ptr().cast()
}

/// Proves the panic boundary to a host's test suite: panics inside the library, catches it,
/// and returns `ST_ERR_INTERNAL` with a message. Never has another effect.
#[unsafe(no_mangle)]
pub extern "C" fn st_test_panic_boundary() -> st_status {
    ffi_guard!("st_test_panic_boundary", [], {
        let depth: Option<u32> = std::hint::black_box(None);
        let _ = depth.expect("deliberate panic to test the boundary");
        Ok(st_status::ST_OK)
    })
}
