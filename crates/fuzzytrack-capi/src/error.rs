//! Status codes, the thread-local last error, and the guard that keeps panics and bad
//! pointers from crossing the boundary.

use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Result of every fallible call: `FT_OK` (0) or one of the `FT_ERROR_*` codes.
pub type FtStatus = i32;

/// Success.
pub const FT_OK: FtStatus = 0;
/// A required pointer argument is `NULL`.
pub const FT_ERROR_NULL_POINTER: FtStatus = 1;
/// An array length does not match the handle (joints, inputs, outputs).
pub const FT_ERROR_LENGTH: FtStatus = 2;
/// An argument is malformed: a string that is not UTF-8, a non-finite number where a finite
/// one is needed, an unknown option.
pub const FT_ERROR_INVALID_ARGUMENT: FtStatus = 3;
/// A file, scenario, rule base, robot or gain was rejected (what makes the command line exit
/// with code 2); the message names the file, the key and the rule.
pub const FT_ERROR_BAD_INPUT: FtStatus = 4;
/// A computation met numerical trouble (a mass matrix that is not positive definite).
pub const FT_ERROR_NUMERICAL: FtStatus = 5;
/// A bug inside the library (a caught panic); the message says what.
pub const FT_ERROR_INTERNAL: FtStatus = 6;

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

/// The message of the last failing call on this thread (empty if none failed yet). The
/// pointer is valid until the next failing call on this thread; copy it to keep it.
#[unsafe(no_mangle)]
pub extern "C" fn ft_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// An error on its way out: a status and its message.
pub(crate) struct Failure {
    pub status: FtStatus,
    pub message: String,
}

impl Failure {
    pub fn new(status: FtStatus, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
        }
    }

    pub fn bad_input(e: impl std::fmt::Display) -> Self {
        Self::new(FT_ERROR_BAD_INPUT, e.to_string())
    }
}

fn set_last_error(message: &str) {
    let c = CString::new(message.replace('\0', " ")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

/// Runs `f`, turning its failure or panic into a status and the last-error message.
pub(crate) fn guard(f: impl FnOnce() -> Result<(), Failure>) -> FtStatus {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => FT_OK,
        Ok(Err(failure)) => {
            set_last_error(&failure.message);
            failure.status
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_owned());
            set_last_error(&format!("internal error in fuzzytrack: {what}"));
            FT_ERROR_INTERNAL
        }
    }
}

/// Runs `f` where nothing can be reported (the `ft_*_free` and query functions): a panic is
/// caught and `fallback` returned.
pub(crate) fn quiet<T>(fallback: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(fallback)
}

/// `ptr` as a reference, or a null-pointer failure naming the argument.
///
/// # Safety
/// `ptr` is null or points to a valid `T` for the duration of the call.
pub(crate) unsafe fn deref<'a, T>(ptr: *const T, name: &str) -> Result<&'a T, Failure> {
    // SAFETY: the caller promises a valid pointer or null; null is checked here.
    unsafe { ptr.as_ref() }.ok_or_else(|| null(name))
}

/// `ptr` as a mutable reference, or a null-pointer failure naming the argument.
///
/// # Safety
/// `ptr` is null or points to a valid `T`, not aliased, for the duration of the call.
pub(crate) unsafe fn deref_mut<'a, T>(ptr: *mut T, name: &str) -> Result<&'a mut T, Failure> {
    // SAFETY: as above.
    unsafe { ptr.as_mut() }.ok_or_else(|| null(name))
}

pub(crate) fn null(name: &str) -> Failure {
    Failure::new(FT_ERROR_NULL_POINTER, format!("{name} is NULL"))
}

/// A caller's array of `len` doubles.
///
/// # Safety
/// `ptr` is null or points to `len` readable doubles.
pub(crate) unsafe fn slice<'a>(
    ptr: *const f64,
    len: usize,
    name: &str,
) -> Result<&'a [f64], Failure> {
    if ptr.is_null() {
        return Err(null(name));
    }
    // SAFETY: non-null, and the caller promises `len` elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
}

/// A caller's writable array of `len` doubles.
///
/// # Safety
/// `ptr` is null or points to `len` writable doubles not aliased by any other argument.
pub(crate) unsafe fn slice_mut<'a>(
    ptr: *mut f64,
    len: usize,
    name: &str,
) -> Result<&'a mut [f64], Failure> {
    if ptr.is_null() {
        return Err(null(name));
    }
    // SAFETY: non-null, and the caller promises `len` writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
}

/// A NUL-terminated UTF-8 string argument.
///
/// # Safety
/// `ptr` is null or points to a NUL-terminated string.
pub(crate) unsafe fn string<'a>(ptr: *const c_char, name: &str) -> Result<&'a str, Failure> {
    if ptr.is_null() {
        return Err(null(name));
    }
    // SAFETY: non-null and NUL-terminated by the caller's promise.
    unsafe { CStr::from_ptr(ptr) }.to_str().map_err(|_| {
        Failure::new(
            FT_ERROR_INVALID_ARGUMENT,
            format!("{name} is not valid UTF-8"),
        )
    })
}

/// Checks that an array has the length the handle expects.
pub(crate) fn expect_len(name: &str, got: usize, want: usize) -> Result<(), Failure> {
    if got == want {
        Ok(())
    } else {
        Err(Failure::new(
            FT_ERROR_LENGTH,
            format!("{name}: {got} values given, {want} expected"),
        ))
    }
}

/// Writes a new handle into `*out` (checked non-null first by the caller's `deref_mut`).
pub(crate) fn emit<T>(out: &mut *mut T, value: T) {
    *out = Box::into_raw(Box::new(value));
}

/// Frees a handle made by [`emit`].
///
/// # Safety
/// `ptr` is null or was returned by this library for this type and not freed yet.
pub(crate) unsafe fn free<T>(ptr: *mut T) {
    if !ptr.is_null() {
        // SAFETY: made by Box::into_raw in `emit`, freed once by the caller's promise.
        drop(unsafe { Box::from_raw(ptr) });
    }
}
