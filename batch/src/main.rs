//! `batch-master`: a native co-simulation master for batches of cases. It loads two FMI 2.0
//! Co-Simulation archives as shipped (rust-fmi's importer unpacks each once and loads the
//! platform's binary; the model code is never linked in), and runs every case of a job on its own
//! instance pair, instantiate to free, in the Gauss-Seidel order of `python/cosim.py`'s
//! `closed_loop`, call for call, so that the two masters give the same numbers bit for bit.
//!
//! The job comes as JSON on stdin (see [`job::Job`]; `python/batch.py` writes it); the results go
//! to stdout as a stream, one record per case in the order the cases finish: a JSON header line
//! ([`stream::Header`]) then `rows x cols` little-endian f64, the columns `time`, the plant's
//! record, the controller's Real record and its Integer record (as f64), as `closed_loop`
//! returns them. A case an FMU refuses is a header with its error and no rows.
//!
//! Workers: `--threads` (default: one per core), each with its own instance pair per case.

mod capture;
mod job;
mod run;
mod stream;

use clap::Parser;
use std::io::Read;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "batch-master", about = "Runs a batch of two-FMU co-simulations (job JSON on stdin, records on stdout)")]
struct Cli {
    /// Worker threads, one instance pair each (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    capture::install();
    let mut text = String::new();
    if let Err(e) = std::io::stdin().read_to_string(&mut text) {
        eprintln!("batch-master: reading the job from stdin: {e}");
        return ExitCode::from(2);
    }
    let job = match job::Job::parse(&text) {
        Ok(job) => job,
        Err(e) => {
            eprintln!("batch-master: the job: {e}");
            return ExitCode::from(2);
        }
    };
    let threads = cli.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
    let batch = match run::Batch::load(&job) {
        Ok(batch) => batch,
        Err(e) => {
            eprintln!("batch-master: {e}");
            return ExitCode::from(2);
        }
    };
    match stream::run_all(&batch, &job, threads, std::io::stdout()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // stdout closed by the reader (it stopped early) or the like: the batch cannot go on
            eprintln!("batch-master: writing the results: {e}");
            ExitCode::from(1)
        }
    }
}
