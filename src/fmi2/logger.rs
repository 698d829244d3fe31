//! Logging through the master's fmi2CallbackLogger, with the instance name, filtered by the log
//! categories of the model description. Messages are formatted into a fixed stack buffer (no heap,
//! bounded length) and passed as the single argument of a "%s" format.

use super::types::*;
use std::ffi::CStr;
use std::fmt::{self, Write};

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
                self.buf[self.len] = if b == 0 { b'?' } else { b };
                self.len += 1;
            }
        }
        Ok(())
    }
}

/// The master's logger and the filter set with fmi2SetDebugLogging.
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: BoundedText<MAX_NAME>,
    categories: &'static [&'static str],
    enabled: u64,
    logging_on: bool,
}

impl Logger {
    /// # Safety
    /// `instance_name` must be NULL or a NUL-terminated string.
    pub unsafe fn new(
        functions: Option<&fmi2CallbackFunctions>,
        instance_name: fmi2String,
        categories: &'static [&'static str],
        logging_on: bool,
    ) -> Self {
        let mut name = BoundedText::new();
        if !instance_name.is_null() {
            let _ = name.write_str(&CStr::from_ptr(instance_name).to_string_lossy());
        }
        let mut l = Logger {
            callback: functions.and_then(|f| f.logger),
            environment: functions.map_or(std::ptr::null_mut(), |f| f.componentEnvironment),
            instance_name: name,
            categories,
            enabled: 0,
            logging_on: false,
        };
        l.set_all(logging_on);
        l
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

    /// Would a message of this category reach the master? (Errors and discards always do.)
    pub fn wants(&self, status: fmi2Status, category: &str) -> bool {
        self.callback.is_some()
            && (matches!(status, fmi2Status::fmi2Error | fmi2Status::fmi2Fatal | fmi2Status::fmi2Discard)
                || self.is_enabled(category))
    }

    #[inline]
    pub fn log(&self, status: fmi2Status, category: &'static str, args: fmt::Arguments) {
        // Fast exit without a call when logging is off (every FMI call traces itself).
        let always = matches!(status, fmi2Status::fmi2Error | fmi2Status::fmi2Fatal | fmi2Status::fmi2Discard);
        if self.callback.is_none() || !(always || self.logging_on) {
            return;
        }
        self.emit(status, category, args);
    }

    #[cold]
    #[inline(never)]
    fn emit(&self, status: fmi2Status, category: &'static str, args: fmt::Arguments) {
        if !self.wants(status, category) {
            return;
        }
        let msg = BoundedText::<{ MAX_MESSAGE + 1 }>::from_fmt(args);
        let cat = BoundedText::<64>::from_fmt(format_args!("{category}"));
        if let Some(cb) = self.callback {
            // SAFETY: the callback is the master's, called with NUL-terminated strings that
            // outlive the call and a format consuming exactly one string argument.
            unsafe {
                cb(
                    self.environment,
                    self.instance_name.as_cstr().as_ptr(),
                    status as libc::c_int,
                    cat.as_cstr().as_ptr(),
                    c"%s".as_ptr(),
                    msg.as_cstr().as_ptr(),
                );
            }
        }
    }

    #[inline]
    pub fn error(&self, args: fmt::Arguments) {
        self.log(fmi2Status::fmi2Error, CAT_ERROR, args)
    }
    #[inline]
    pub fn discard(&self, args: fmt::Arguments) {
        self.log(fmi2Status::fmi2Discard, CAT_DISCARD, args)
    }
    #[inline]
    pub fn warning(&self, args: fmt::Arguments) {
        self.log(fmi2Status::fmi2Warning, CAT_WARNING, args)
    }
    /// A model event (singular attitude, saturation): status OK, category logEvents.
    #[inline]
    pub fn event(&self, args: fmt::Arguments) {
        self.log(fmi2Status::fmi2OK, CAT_EVENTS, args)
    }
    #[inline]
    pub fn trace(&self, args: fmt::Arguments) {
        self.log(fmi2Status::fmi2OK, CAT_ALL, args)
    }
}
