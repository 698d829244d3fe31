//! The FMUs' log messages. rust-fmi's importer hands each message an FMU logs to the `log` crate
//! (target: the instance name, module path "logger"), on the thread that called the FMU. This
//! logger keeps the last few of each thread, so that a refused call's error names the FMU's own
//! reason.

use std::cell::RefCell;
use std::collections::VecDeque;

/// How many messages a thread keeps (the reason of a refusal is the last one or two).
const KEEP: usize = 4;

thread_local! {
    static MESSAGES: RefCell<VecDeque<String>> = const { RefCell::new(VecDeque::new()) };
}

struct Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }

    fn log(&self, record: &log::Record) {
        if record.module_path() != Some("logger") {
            return; // the importer's own tracing
        }
        let text = format!("{}: {}", record.target(), record.args());
        MESSAGES.with(|m| {
            let mut m = m.borrow_mut();
            if m.len() == KEEP {
                m.pop_front();
            }
            m.push_back(text);
        });
    }

    fn flush(&self) {}
}

pub fn install() {
    // set_logger fails only if a logger is already set (it is not: this is the binary's only one)
    let _ = log::set_logger(&Capture);
    log::set_max_level(log::LevelFilter::Trace); // Discard is logged at Trace by the importer
}

/// Forgets this thread's messages (a new case starts).
pub fn clear() {
    MESSAGES.with(|m| m.borrow_mut().clear());
}

/// This thread's messages since [`clear`], oldest first, joined.
pub fn recent() -> String {
    MESSAGES.with(|m| m.borrow().iter().cloned().collect::<Vec<_>>().join("; "))
}
