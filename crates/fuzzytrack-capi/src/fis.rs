//! Fuzzy inference system handles: a rule base with its own workspace.

use std::ffi::c_char;
use std::sync::Arc;

use fuzzytrack_fis::{Fis, FisData};

use crate::error::{
    FT_ERROR_INVALID_ARGUMENT, Failure, FtStatus, deref_mut, emit, expect_len, free, guard, quiet,
    slice, slice_mut, string,
};

/// A fuzzy inference system (opaque) with its evaluation workspace. Made by
/// [`ft_fis_from_file`] or [`ft_fis_from_string`]; freed by [`ft_fis_free`].
pub struct FtFis {
    pub(crate) fis: Arc<Fis>,
    data: FisData,
}

impl FtFis {
    fn new(fis: Fis) -> Self {
        let data = fis.make_data();
        Self {
            fis: Arc::new(fis),
            data,
        }
    }
}

/// Text format of [`ft_fis_from_string`]: MATLAB's `.fis`.
pub const FT_FIS_FORMAT_MATLAB: i32 = 0;
/// Text format of [`ft_fis_from_string`]: fuzzytrack's TOML form.
pub const FT_FIS_FORMAT_TOML: i32 = 1;

/// Reads a rule base from a MATLAB `.fis` file or its TOML form (`.toml`), as
/// `fuzzytrack fis show FILE` does, with MATLAB's semantics.
///
/// # Safety
/// `path` is a NUL-terminated string; `out` points to a writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_fis_from_file(path: *const c_char, out: *mut *mut FtFis) -> FtStatus {
    guard(|| {
        // SAFETY: forwarded caller promises.
        let out = unsafe { deref_mut(out, "out") }?;
        let path = unsafe { string(path, "path") }?;
        let fis = Fis::load(path).map_err(Failure::bad_input)?;
        emit(out, FtFis::new(fis));
        Ok(())
    })
}

/// Reads a rule base from text in `format` ([`FT_FIS_FORMAT_MATLAB`] or
/// [`FT_FIS_FORMAT_TOML`]).
///
/// # Safety
/// `text` is a NUL-terminated string; `out` points to a writable pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_fis_from_string(
    text: *const c_char,
    format: i32,
    out: *mut *mut FtFis,
) -> FtStatus {
    guard(|| {
        // SAFETY: forwarded caller promises.
        let out = unsafe { deref_mut(out, "out") }?;
        let text = unsafe { string(text, "text") }?;
        let fis = match format {
            FT_FIS_FORMAT_MATLAB => Fis::from_fis_str(text),
            FT_FIS_FORMAT_TOML => Fis::from_toml_str(text),
            other => {
                return Err(Failure::new(
                    FT_ERROR_INVALID_ARGUMENT,
                    format!(
                        "format = {other}: must be FT_FIS_FORMAT_MATLAB (0) or FT_FIS_FORMAT_TOML (1)"
                    ),
                ));
            }
        }
        .map_err(Failure::bad_input)?;
        emit(out, FtFis::new(fis));
        Ok(())
    })
}

/// Frees a rule base; `NULL` is ignored. Controllers made from it keep their own reference.
///
/// # Safety
/// `fis` is null or a handle from this library, not freed yet.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_fis_free(fis: *mut FtFis) {
    // SAFETY: forwarded caller promise.
    quiet((), || unsafe { free(fis) });
}

/// Number of inputs (0 for `NULL`).
///
/// # Safety
/// `fis` is null or a valid handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_fis_num_inputs(fis: *const FtFis) -> usize {
    // SAFETY: forwarded caller promise.
    quiet(0, || {
        unsafe { fis.as_ref() }.map_or(0, |f| f.fis.num_inputs())
    })
}

/// Number of outputs (0 for `NULL`).
///
/// # Safety
/// `fis` is null or a valid handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_fis_num_outputs(fis: *const FtFis) -> usize {
    // SAFETY: forwarded caller promise.
    quiet(0, || {
        unsafe { fis.as_ref() }.map_or(0, |f| f.fis.num_outputs())
    })
}

/// Evaluates the rule base at one input vector (MATLAB's `evalfis`): `inputs` has
/// `num_inputs` entries, `outputs` `num_outputs`. Inputs out of range are clamped unless the
/// file says `OutOfRange='extend'`; a NaN input gives NaN outputs. Allocates nothing.
///
/// # Safety
/// `fis` is a valid handle; the arrays have the stated lengths.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn ft_fis_eval(
    fis: *mut FtFis,
    inputs: *const f64,
    num_inputs: usize,
    outputs: *mut f64,
    num_outputs: usize,
) -> FtStatus {
    guard(|| {
        // SAFETY: forwarded caller promises.
        let f = unsafe { deref_mut(fis, "fis") }?;
        expect_len("num_inputs", num_inputs, f.fis.num_inputs())?;
        expect_len("num_outputs", num_outputs, f.fis.num_outputs())?;
        let x = unsafe { slice(inputs, num_inputs, "inputs") }?;
        let y = unsafe { slice_mut(outputs, num_outputs, "outputs") }?;
        f.fis.evaluate(&mut f.data, x, y);
        Ok(())
    })
}
