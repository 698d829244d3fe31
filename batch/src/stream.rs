//! The workers and the result stream: `threads` workers take the cases in turn, each case on its
//! own instance pair; the main thread writes each finished case to stdout as a header line and
//! its rows.

use crate::job::Job;
use crate::run::{Batch, Outcome};
use serde::Serialize;
use std::io::Write;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The line before each case's rows.
#[derive(Serialize)]
pub struct Header<'a> {
    /// the case's index in the job
    pub case: usize,
    /// rows that follow (0 if an FMU refused the case)
    pub rows: usize,
    /// columns per row
    pub cols: usize,
    /// why the case ended early (the refused call and the FMU's log), or null
    pub error: Option<&'a str>,
    /// time inside the FMUs' functions, instantiate to free [s]
    pub fmu_seconds: f64,
    /// the whole case in its worker, instantiate to free [s]
    pub seconds: f64,
}

/// Runs every case of `job` on `threads` workers and writes the records to `out` as they finish,
/// each worker its own case's header and rows under the lock. A panic in a case (the importer
/// asserts on a status no FMI function returns) is that case's error; the batch goes on. A
/// failed write (the reader has gone) stops every worker after its case.
pub fn run_all(batch: &Batch, job: &Job, threads: usize, out: impl Write + Send) -> std::io::Result<()> {
    let next = AtomicUsize::new(0);
    let cols = batch.cols();
    let out = Mutex::new((out, Ok(())));
    std::thread::scope(|s| {
        for _ in 0..threads.min(job.cases.len().max(1)) {
            s.spawn(|| {
                let mut rows = Vec::new();
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = job.cases.get(i) else { break };
                    let outcome = catch_unwind(AssertUnwindSafe(|| batch.run(i, case, &mut rows))).unwrap_or_else(|p| {
                        rows.clear();
                        Outcome { error: Some(format!("the master panicked: {}", panic_text(&p))), fmu: Default::default(), total: Default::default() }
                    });
                    let header = Header {
                        case: i,
                        rows: rows.len() / cols,
                        cols,
                        error: outcome.error.as_deref(),
                        fmu_seconds: outcome.fmu.as_secs_f64(),
                        seconds: outcome.total.as_secs_f64(),
                    };
                    let line = serde_json::to_string(&header).expect("a header serializes");
                    let mut guard = out.lock().unwrap_or_else(|p| p.into_inner());
                    let (w, status) = &mut *guard;
                    if status.is_err() {
                        break;
                    }
                    *status = writeln!(w, "{line}").and_then(|()| write_f64s(w, &rows)).and_then(|()| w.flush());
                    if status.is_err() {
                        break;
                    }
                }
            });
        }
    });
    out.into_inner().unwrap_or_else(|p| p.into_inner()).1
}

/// `xs` as little-endian f64s: as they are in memory on a little-endian machine, without a copy.
fn write_f64s(w: &mut impl Write, xs: &[f64]) -> std::io::Result<()> {
    if cfg!(target_endian = "little") {
        w.write_all(bytemuck::cast_slice(xs))
    } else {
        xs.iter().try_for_each(|x| w.write_all(&x.to_le_bytes()))
    }
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_default()
}
