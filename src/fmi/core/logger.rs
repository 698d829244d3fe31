//! Logging through the master's logger callback, with the instance name, filtered by the log
//! categories of the model description. Messages are formatted into a fixed stack buffer (no heap,
//! bounded length). The filter is common to every interface; only the [`Sink`], the callback's C
//! shape, differs between FMI 2.0 and 3.0.

use super::state::Status;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::fmt::{self, Write};

/// FMI 2.0's fmi2CallbackLogger: (environment, instance name, status, category, printf format,
/// ...). This layer always passes "%s" and the text as its one argument, so no '%' in a message
/// can be misread.
pub type Fmi2LogFn = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);
/// FMI 3.0's fmi3LogMessageCallback: (instance environment, status, category, message). It has no
/// instance name, so the message starts with it ("[name] ...").
pub type Fmi3LogFn = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// Where messages go: the master's callback of one FMI version, with its environment pointer.
#[derive(Clone, Copy)]
pub enum Sink {
    None,
    Fmi2(Fmi2LogFn, *mut c_void),
    Fmi3(Fmi3LogFn, *mut c_void),
}

/// Longest message handed to the master, in bytes, without the terminating NUL.
pub const MAX_MESSAGE: usize = 500;
/// Longest instance name kept, in bytes.
pub const MAX_NAME: usize = 200;

pub const CAT_EVENTS: &str = "logEvents";
pub const CAT_WARNING: &str = "logStatusWarning";
pub const CAT_DISCARD: &str = "logStatusDiscard";
pub const CAT_ERROR: &str = "logStatusError";
pub const CAT_ALL: &str = "logAll";

/// A NUL-terminated text of bounded length, built without allocation.
pub struct BoundedText<const N: usize> {
    buf: [u8; N],
    len: usize,
}

impl<const N: usize> BoundedText<N> {
    pub fn new() -> Self {
        BoundedText { buf: [0; N], len: 0 }
    }
    /// The text, NUL-terminated.
    pub fn as_cstr(&self) -> &CStr {
        CStr::from_bytes_until_nul(&self.buf[..=self.len]).unwrap_or(c"")
    }
    pub fn as_str(&self) -> &str {
        std::str::from_utf8(&self.buf[..self.len]).unwrap_or("")
    }
    pub fn from_fmt(args: fmt::Arguments) -> Self {
        let mut t = Self::new();
        let _ = t.write_fmt(args);
        t
    }
}

impl<const N: usize> Default for BoundedText<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Write for BoundedText<N> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        // Keep one byte for the NUL; cut at a character boundary; NUL bytes become '?'.
        for ch in s.chars() {
            let mut tmp = [0u8; 4];
            let bytes = ch.encode_utf8(&mut tmp).as_bytes();
            if self.len + bytes.len() > N - 1 {
                return Ok(());
            }
            for &b in bytes {
                // in bounds: len + bytes.len() <= N - 1 was checked above
                if let Some(slot) = self.buf.get_mut(self.len) {
                    *slot = if b == 0 { b'?' } else { b };
                    self.len += 1;
                }
            }
        }
        Ok(())
    }
}

/// The master's logger and the filter set with fmi2SetDebugLogging / fmi3SetDebugLogging.
pub struct Logger {
    sink: Sink,
    instance_name: BoundedText<MAX_NAME>,
    categories: &'static [&'static str],
    enabled: u64,
    logging_on: bool,
}

impl Logger {
    /// # Safety
    /// `instance_name` must be NULL or a NUL-terminated string.
    pub unsafe fn new(sink: Sink, instance_name: *const c_char, categories: &'static [&'static str], logging_on: bool) -> Self {
        let mut name = BoundedText::new();
        if !instance_name.is_null() {
            let _ = name.write_str(&CStr::from_ptr(instance_name).to_string_lossy());
        }
        let mut l = Logger {
            sink,
            instance_name: name,
            categories,
            enabled: 0,
            logging_on: false,
        };
        l.set_all(logging_on);
        l
    }

    /// A logger that logs nothing (for in-process use of a model, without a master).
    pub fn silent() -> Self {
        // SAFETY: a NULL instance name.
        unsafe { Self::new(Sink::None, std::ptr::null(), &[], false) }
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.as_str()
    }

    pub fn set_all(&mut self, on: bool) {
        self.logging_on = on;
        self.enabled = if on { u64::MAX } else { 0 };
    }

    /// Enable exactly these categories (by index in the description's list).
    pub fn set_only(&mut self, indices: u64) {
        self.logging_on = true;
        self.enabled = indices;
    }

    fn is_enabled(&self, category: &str) -> bool {
        self.logging_on
            && self
                .categories
                .iter()
                .position(|c| *c == category)
                .is_some_and(|i| i < 64 && self.enabled & (1 << i) != 0)
    }

    fn has_sink(&self) -> bool {
        !matches!(self.sink, Sink::None)
    }

    /// Would a message of this category reach the master? (Errors and discards always do.)
    pub fn wants(&self, status: Status, category: &str) -> bool {
        self.has_sink() && (status >= Status::Discard || self.is_enabled(category))
    }

    #[inline]
    pub fn log(&self, status: Status, category: &'static str, args: fmt::Arguments) {
        // Fast exit without a call when logging is off (every FMI call traces itself).
        if !self.has_sink() || !(status >= Status::Discard || self.logging_on) {
            return;
        }
        self.emit(status, category, args);
    }

    #[cold]
    #[inline(never)]
    fn emit(&self, status: Status, category: &'static str, args: fmt::Arguments) {
        if !self.wants(status, category) {
            return;
        }
        let cat = BoundedText::<64>::from_fmt(format_args!("{category}"));
        match self.sink {
            Sink::None => {}
            Sink::Fmi2(cb, env) => {
                let msg = BoundedText::<{ MAX_MESSAGE + 1 }>::from_fmt(args);
                // SAFETY: the callback is the master's, called with NUL-terminated strings that
                // outlive the call and a format consuming exactly one string argument.
                unsafe {
                    cb(env, self.instance_name.as_cstr().as_ptr(), status as c_int, cat.as_cstr().as_ptr(), c"%s".as_ptr(), msg.as_cstr().as_ptr());
                }
            }
            Sink::Fmi3(cb, env) => {
                let msg = BoundedText::<{ MAX_MESSAGE + 1 }>::from_fmt(format_args!("[{}] {args}", self.instance_name.as_str()));
                // SAFETY: the master's callback, with NUL-terminated strings that outlive the call.
                unsafe { cb(env, status as c_int, cat.as_cstr().as_ptr(), msg.as_cstr().as_ptr()) }
            }
        }
    }

    #[inline]
    pub fn error(&self, args: fmt::Arguments) {
        self.log(Status::Error, CAT_ERROR, args)
    }
    #[inline]
    pub fn discard(&self, args: fmt::Arguments) {
        self.log(Status::Discard, CAT_DISCARD, args)
    }
    #[inline]
    pub fn warning(&self, args: fmt::Arguments) {
        self.log(Status::Warning, CAT_WARNING, args)
    }
    /// A model event (singular attitude, saturation): status OK, category logEvents.
    #[inline]
    pub fn event(&self, args: fmt::Arguments) {
        self.log(Status::Ok, CAT_EVENTS, args)
    }
    #[inline]
    pub fn trace(&self, args: fmt::Arguments) {
        self.log(Status::Ok, CAT_ALL, args)
    }
}
