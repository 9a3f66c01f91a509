//! A real card through comedilib (Debian `libcomedi-dev`; the PCI-DAS6014 is Comedi's
//! `cb_pcidas64` driver): the few functions this backend needs, declared by hand from
//! `comedilib.h` (0.11), linked against `libcomedi`.

use std::ffi::{CStr, CString, c_char, c_double, c_int, c_uint};
use std::ptr::NonNull;

use super::{Daq, PhysRange, SubdeviceKind};

/// `comedi_t`: opaque.
#[repr(C)]
struct ComediT {
    _private: [u8; 0],
}

/// `comedi_range`.
#[repr(C)]
struct ComediRange {
    min: c_double,
    max: c_double,
    unit: c_uint,
}

#[link(name = "comedi")]
unsafe extern "C" {
    fn comedi_open(filename: *const c_char) -> *mut ComediT;
    fn comedi_close(it: *mut ComediT) -> c_int;
    fn comedi_errno() -> c_int;
    fn comedi_strerror(errnum: c_int) -> *const c_char;
    fn comedi_get_driver_name(it: *mut ComediT) -> *const c_char;
    fn comedi_get_board_name(it: *mut ComediT) -> *const c_char;
    fn comedi_get_n_subdevices(it: *mut ComediT) -> c_int;
    fn comedi_get_subdevice_type(it: *mut ComediT, subdevice: c_uint) -> c_int;
    fn comedi_get_n_channels(it: *mut ComediT, subdevice: c_uint) -> c_int;
    fn comedi_get_n_ranges(it: *mut ComediT, subdevice: c_uint, chan: c_uint) -> c_int;
    fn comedi_get_range(
        it: *mut ComediT,
        subdevice: c_uint,
        chan: c_uint,
        range: c_uint,
    ) -> *mut ComediRange;
    fn comedi_get_maxdata(it: *mut ComediT, subdevice: c_uint, chan: c_uint) -> c_uint;
    fn comedi_lock(it: *mut ComediT, subdevice: c_uint) -> c_int;
    fn comedi_unlock(it: *mut ComediT, subdevice: c_uint) -> c_int;
    fn comedi_data_read(
        it: *mut ComediT,
        subd: c_uint,
        chan: c_uint,
        range: c_uint,
        aref: c_uint,
        data: *mut c_uint,
    ) -> c_int;
    fn comedi_data_write(
        it: *mut ComediT,
        subd: c_uint,
        chan: c_uint,
        range: c_uint,
        aref: c_uint,
        data: c_uint,
    ) -> c_int;
}

/// `COMEDI_SUBD_AI`, `COMEDI_SUBD_AO` (comedi.h, enum comedi_subdevice_type).
const SUBD_AI: c_int = 1;
const SUBD_AO: c_int = 2;

/// comedilib's message for an error number.
fn message(code: c_int) -> String {
    // SAFETY: comedi_strerror returns a static NUL-terminated string (or null) for any number.
    let text = unsafe { comedi_strerror(code) };
    if text.is_null() {
        format!("comedilib error {code}")
    } else {
        // SAFETY: non-null, NUL-terminated, static.
        unsafe { CStr::from_ptr(text) }
            .to_string_lossy()
            .into_owned()
    }
}

/// comedilib's message for its last error, with the call that failed.
fn last_error(call: &str) -> String {
    // SAFETY: a plain call.
    let code = unsafe { comedi_errno() };
    format!("{call}: {}", message(code))
}

fn name(text: *const c_char) -> String {
    if text.is_null() {
        "?".into()
    } else {
        // SAFETY: comedilib's names are NUL-terminated strings owned by the open handle.
        unsafe { CStr::from_ptr(text) }
            .to_string_lossy()
            .into_owned()
    }
}

/// A Comedi device.
#[derive(Debug, Default)]
pub struct Comedilib {
    it: Option<NonNull<ComediT>>,
}

// SAFETY: the handle is used by one thread at a time (`&mut self` for I/O, and `Comedilib`
// is not `Sync`); comedilib's handles are not tied to the thread that opened them.
unsafe impl Send for Comedilib {}

impl Comedilib {
    /// Not open yet.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    fn it(&self) -> Result<*mut ComediT, String> {
        self.it
            .map(NonNull::as_ptr)
            .ok_or_else(|| "the device is not open".to_owned())
    }

    fn count(&self, call: &str, n: c_int) -> Result<u32, String> {
        u32::try_from(n).map_err(|_| last_error(call))
    }
}

impl Daq for Comedilib {
    fn open(&mut self, device: &str) -> Result<(), String> {
        self.close();
        let path = CString::new(device).map_err(|_| "a NUL byte in the name".to_owned())?;
        // SAFETY: a valid C string.
        let it = unsafe { comedi_open(path.as_ptr()) };
        self.it = Some(NonNull::new(it).ok_or_else(|| last_error("comedi_open"))?);
        Ok(())
    }

    fn names(&self) -> (String, String) {
        match self.it() {
            // SAFETY: an open handle.
            Ok(it) => unsafe {
                (
                    name(comedi_get_driver_name(it)),
                    name(comedi_get_board_name(it)),
                )
            },
            Err(_) => ("?".into(), "?".into()),
        }
    }

    fn subdevices(&self) -> Result<u32, String> {
        // SAFETY: an open handle.
        let n = unsafe { comedi_get_n_subdevices(self.it()?) };
        self.count("comedi_get_n_subdevices", n)
    }

    fn kind(&self, subdevice: u32) -> Result<SubdeviceKind, String> {
        // SAFETY: an open handle.
        let t = unsafe { comedi_get_subdevice_type(self.it()?, subdevice) };
        match t {
            SUBD_AI => Ok(SubdeviceKind::AnalogInput),
            SUBD_AO => Ok(SubdeviceKind::AnalogOutput),
            t if t < 0 => Err(last_error("comedi_get_subdevice_type")),
            t => Ok(SubdeviceKind::Other(t)),
        }
    }

    fn channels(&self, subdevice: u32) -> Result<u32, String> {
        // SAFETY: an open handle.
        let n = unsafe { comedi_get_n_channels(self.it()?, subdevice) };
        self.count("comedi_get_n_channels", n)
    }

    fn ranges(&self, subdevice: u32, channel: u32) -> Result<u32, String> {
        // SAFETY: an open handle.
        let n = unsafe { comedi_get_n_ranges(self.it()?, subdevice, channel) };
        self.count("comedi_get_n_ranges", n)
    }

    fn range(&self, subdevice: u32, channel: u32, range: u32) -> Result<PhysRange, String> {
        // SAFETY: an open handle; the range table belongs to the handle and outlives the
        // read of its fields.
        unsafe {
            let r = comedi_get_range(self.it()?, subdevice, channel, range);
            if r.is_null() {
                return Err(last_error("comedi_get_range"));
            }
            Ok(PhysRange {
                min: (*r).min,
                max: (*r).max,
                unit: (*r).unit,
            })
        }
    }

    fn maxdata(&self, subdevice: u32, channel: u32) -> Result<u32, String> {
        // SAFETY: an open handle.
        let m = unsafe { comedi_get_maxdata(self.it()?, subdevice, channel) };
        if m == 0 {
            Err(last_error("comedi_get_maxdata"))
        } else {
            Ok(m)
        }
    }

    fn lock(&mut self, subdevice: u32) -> Result<(), String> {
        // SAFETY: an open handle.
        if unsafe { comedi_lock(self.it()?, subdevice) } < 0 {
            return Err(last_error("comedi_lock"));
        }
        Ok(())
    }

    fn unlock(&mut self, subdevice: u32) {
        if let Ok(it) = self.it() {
            // SAFETY: an open handle.
            unsafe {
                comedi_unlock(it, subdevice);
            }
        }
    }

    fn read(&mut self, subdevice: u32, channel: u32, range: u32, aref: u32) -> Result<u32, i32> {
        let it = self.it.ok_or(libc::EBADF)?.as_ptr();
        let mut data: c_uint = 0;
        // SAFETY: an open handle and a valid output pointer.
        let r = unsafe { comedi_data_read(it, subdevice, channel, range, aref, &raw mut data) };
        if r < 0 {
            // SAFETY: a plain call.
            return Err(unsafe { comedi_errno() });
        }
        Ok(data)
    }

    fn write(
        &mut self,
        subdevice: u32,
        channel: u32,
        range: u32,
        aref: u32,
        value: u32,
    ) -> Result<(), i32> {
        let it = self.it.ok_or(libc::EBADF)?.as_ptr();
        // SAFETY: an open handle.
        let r = unsafe { comedi_data_write(it, subdevice, channel, range, aref, value) };
        if r < 0 {
            // SAFETY: a plain call.
            return Err(unsafe { comedi_errno() });
        }
        Ok(())
    }

    fn close(&mut self) {
        if let Some(it) = self.it.take() {
            // SAFETY: an open handle, closed once.
            unsafe {
                comedi_close(it.as_ptr());
            }
        }
    }
}

impl Drop for Comedilib {
    fn drop(&mut self) {
        self.close();
    }
}

/// comedilib's message for a driver error number (a [`Fault::Device`](super::Fault) code).
#[must_use]
pub fn strerror(code: i32) -> String {
    message(code)
}
