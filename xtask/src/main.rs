//! `cargo xtask`: builds the FMUs, packs them, runs the test suites and the paper's study.
//!
//! - `dist`:  release build of both cdylibs; writes target/fmu/<Model>.fmu.
//! - `test`:  cargo tests, dist, the Rust reference runs, then the pytest suite in a venv with
//!   pinned packages (fmpy round trips).
//! - `study`: dist, then the paper's scenario through fmpy for every law and the arc experiment
//!   (study/arc.py, ArcExperiment.ssp); writes target/study/.
//! - `bench`: dist, `cargo bench` (benches/fmu.rs), then benches/fmpy_loop.py in the venv.
//! - `montecarlo`: the Monte Carlo robustness study (study/montecarlo.py) on the native batch
//!   master (batch/), or on fmpy; on Dask with --scheduler.
//! - `hold-bound`: what any law could hold at the end of those runs (study/hold_bound.py).
//! - `fuzz`: the coverage-guided fuzzers for as long as wanted; `asan`: the ABI suites under
//!   AddressSanitizer; `emulated`: the ABI suites under wine and qemu (all also parts of `test`).

mod asan;
mod batch;
mod bench;
mod cross;
mod emulated;
mod fmi3;
mod fmu;
mod hold_bound;
mod fuzz;
mod memcheck;
mod montecarlo;
mod python;
mod reference;
mod setup;
mod ssp;
mod ssp_arc;

use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

#[derive(Parser)]
#[command(name = "cargo xtask", about = "Build, pack, test and study the SphericalRobot and HsmcController FMUs")]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Release build of the FMUs: target/fmu/<Model>.fmu (FMI 2.0) and target/fmu/fmi3/<Model>.fmu,
    /// built on x86_64 Linux for linux64 (glibc 2.17), win64, aarch64 Linux and macOS (README,
    /// "Platforms").
    Dist {
        /// Build only these platforms (linux64, win64, aarch64-linux, darwin64); default: all.
        #[arg(long = "platform")]
        platforms: Vec<String>,
    },
    /// Everything: cargo tests, dist, reference runs, pytest round trips through fmpy.
    Test {
        /// Extra arguments for pytest (e.g. -k closed_loop).
        #[arg(trailing_var_arg = true)]
        pytest_args: Vec<String>,
    },
    /// The paper's scenario through fmpy for every law: target/study/report.md and plots.
    Study,
    /// Performance: dist, the Rust benchmarks of the FMUs through the C ABI (criterion), then the
    /// fmpy closed loop. docs/performance.md records the figures.
    Bench {
        /// Extra arguments for the criterion benchmark binary (e.g. a name filter).
        #[arg(trailing_var_arg = true)]
        bench_args: Vec<String>,
    },
    /// Monte Carlo robustness study on the native batch master (or fmpy, or a Dask cluster):
    /// target/study/montecarlo.md, montecarlo.csv, plots.
    Montecarlo(montecarlo::Options),
    /// What any law could hold at the end of the Monte Carlo's runs (a linear-programme bound):
    /// target/study/hold_bound.md, hold_bound.csv.
    HoldBound(hold_bound::Options),
    /// Coverage-guided fuzzing (cargo-fuzz, libFuzzer, AddressSanitizer) of crafted FMU states and
    /// of random call sequences: dist for this machine, the seed corpus, then each target.
    Fuzz {
        /// How long to fuzz each target, in seconds.
        #[arg(long, default_value_t = 1800)]
        seconds: u64,
    },
    /// The ABI suites under AddressSanitizer against instrumented FMU libraries (x86_64 Linux;
    /// `cargo xtask test` runs them too).
    Asan,
    /// dist, then the ABI suites cross-compiled and run under wine against the win64 DLLs and
    /// under qemu against the aarch64 libraries (x86_64 Linux; `cargo xtask test` runs them too).
    Emulated,
}

/// The workspace root (the parent of xtask/).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("workspace root").to_path_buf()
}

pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root().join("target"))
}

/// Runs a command, failing with its name if it does not succeed.
pub fn run(cmd: &mut Command) -> Result<(), String> {
    eprintln!("xtask: {:?}", cmd);
    let status = cmd.status().map_err(|e| format!("{:?}: {e}", cmd.get_program()))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{:?} failed ({status})", cmd.get_program()))
    }
}

pub fn cargo() -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.current_dir(root());
    c
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Cmd::Dist { platforms } => dist(&platforms),
        Cmd::Test { pytest_args } => test(&pytest_args),
        Cmd::Study => study(),
        Cmd::Bench { bench_args } => bench::bench(&bench_args),
        Cmd::Montecarlo(opts) => montecarlo::run_study(&opts),
        Cmd::HoldBound(opts) => hold_bound::run(&opts),
        Cmd::Fuzz { seconds } => fuzz_only(seconds),
        Cmd::Asan => python::venv().and_then(|py| asan::abi_suites(&py)),
        Cmd::Emulated => emulated_only(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn dist(platforms: &[String]) -> Result<(), String> {
    let all = fmu::targets();
    let chosen: Vec<fmu::Target> = all.iter().copied().filter(|t| platforms.is_empty() || platforms.iter().any(|p| p == t.name())).collect();
    if let Some(p) = platforms.iter().find(|p| !all.iter().any(|t| t.name() == p.as_str())) {
        let names: Vec<&str> = all.iter().map(|t| t.name()).collect();
        return Err(format!("no platform {p} here (this machine builds {})", names.join(", ")));
    }
    fmu::dist_for(&chosen).map(|_| ())
}

/// How long `cargo xtask test` fuzzes each target (crafted FMU states, random call sequences).
const FUZZ_SECONDS: u64 = 45;

fn fuzz_only(seconds: u64) -> Result<(), String> {
    setup::ensure(&[&setup::C_COMPILER, &setup::CXX_COMPILER, &setup::PYTHON_VENV])?;
    let py = python::venv()?;
    let host: Vec<fmu::Target> = fmu::targets().into_iter().filter(|t| t.name() == "linux64").collect();
    let fmus = fmu::dist_for(&host)?;
    fuzz::all(&py, &fmus, seconds)
}

fn emulated_only() -> Result<(), String> {
    setup::ensure(&[&setup::PYTHON_VENV, &cross::RUSTC_WEB, &cross::MINGW, &cross::WINE64, &cross::QEMU_USER, &cross::AARCH64_GCC_NEED])?;
    let py = python::venv()?;
    let fmus = fmu::dist()?;
    emulated::abi_suites(&py, &fmus, &emulated::Emulator::Wine(&cross::wine_prefix()?))?;
    emulated::abi_suites(&py, &fmus, &emulated::Emulator::Qemu)
}

fn test(pytest_args: &[String]) -> Result<(), String> {
    // What the machine lacks first, before any long build; then the venv, which also brings
    // libclang for the importer's bindings. On x86_64 Linux the tests also run the win64 DLLs
    // under wine and the aarch64 libraries under qemu, from a C master they cross-compile
    // (tests/platforms.rs), and check the macOS libraries statically.
    let targets = fmu::targets();
    let builds: Vec<cross::Build> = targets.iter().map(|t| t.build).collect();
    let mut needs = vec![&setup::C_COMPILER, &setup::CXX_COMPILER, &setup::PYTHON_VENV, &setup::VALGRIND];
    needs.extend(cross::needs(&builds));
    let windows = targets.contains(&fmu::WIN64);
    if windows {
        needs.push(&cross::WINE64);
    }
    let aarch64 = targets.contains(&fmu::AARCH64_LINUX);
    if aarch64 {
        needs.extend([&cross::QEMU_USER, &cross::AARCH64_GCC_NEED]);
    }
    setup::ensure(&needs)?;
    let py = python::venv()?;
    setup::write_cargo_env(&py)?;
    // The FMUs next: the Rust C-ABI tests load the packed FMUs from FMU_DIR.
    let fmus = fmu::dist_for(&targets)?;
    let mut tests = setup::dev_cargo(&py)?;
    tests.args(["test", "--workspace", "--all-targets", "--features", setup::TEST_FEATURES]).env("FMU_DIR", &fmus);
    let prefix = if windows { Some(cross::wine_prefix()?) } else { None };
    if let Some(prefix) = &prefix {
        tests.env("WINEPREFIX", prefix).env("WINE", cross::WINE).env("WINEDEBUG", "-all").env("MINGW_CC", cross::MINGW_GCC);
    }
    if aarch64 {
        tests.env("QEMU_AARCH64", cross::QEMU_AARCH64).env("AARCH64_SYSROOT", cross::AARCH64_SYSROOT).env("AARCH64_CC", cross::AARCH64_GCC);
    }
    run(&mut tests)?;
    // Issue 37: the FFI-facing layer has nothing that panics on a master's input (src/fmi/mod.rs
    // denies unwrap, expect, panic, unreachable and unchecked indexing; clippy enforces it)
    // (-A clippy::all: only those denials, not the style lints elsewhere, which the source's
    // own #![deny] overrides for src/fmi)
    run(setup::dev_cargo(&py)?.args(["clippy", "--quiet", "--lib", "-p", "spherical-hsmc", "--", "-A", "clippy::all"]))?;
    let refs = reference::write_all(&target_dir().join("reference"))?;
    crosscheck(&py, &fmus)?;
    // The native batch master: the Monte Carlo targets run on it, and it is checked against fmpy.
    let master = batch::build(&py)?;
    let mut pytest = Command::new(&py);
    pytest
        .current_dir(root())
        // --durations: the slowest tests' times in the log, where CI's minutes go
        .args(["-m", "pytest", "tests/python", "-q", "-p", "no:cacheprovider", "--durations=12"])
        .args(pytest_args)
        .env("FMU_DIR", &fmus)
        .env("REFERENCE_DIR", &refs)
        .env("BATCH_MASTER", &master);
    // valgrind, the fuzzers and the fmpy round trips mostly keep one core busy, for minutes each;
    // the instrumented and the cross builds of the suites take the other meanwhile. None waits
    // on another's cargo lock: valgrind runs test binaries already built, the fuzzers and ASan
    // build in target directories of their own, pytest runs no cargo.
    let valgrind_suites = memcheck::test_executables(&py)?;
    std::thread::scope(|s| {
        let single_core = s.spawn(|| -> Result<(), String> {
            memcheck::memcheck(&valgrind_suites, &fmus)?;
            run(&mut pytest)?;
            // Crafted FMU states through a coverage-guided fuzzer, bounded (issue 37; `cargo
            // xtask fuzz` for a long run).
            fuzz::all(&py, &fmus, FUZZ_SECONDS)
        });
        let builds = (|| -> Result<(), String> {
            if targets.contains(&fmu::LINUX64) {
                asan::abi_suites(&py)?;
            }
            if let Some(prefix) = &prefix {
                emulated::abi_suites(&py, &fmus, &emulated::Emulator::Wine(prefix))?;
            }
            if aarch64 {
                emulated::abi_suites(&py, &fmus, &emulated::Emulator::Qemu)?;
            }
            Ok(())
        })();
        let single_core = single_core.join().unwrap_or_else(|_| Err("the valgrind, pytest and fuzzing thread panicked".into()));
        builds.and(single_core)
    })?;
    // Issue 22's targets, benchmark-style figures that pytest -q keeps to itself: the report the
    // run wrote (tests/python/test_targets.py removes the previous one when it is collected)
    let report = root().join("target").join("study").join("targets.md");
    if let Ok(text) = std::fs::read_to_string(&report) {
        println!("xtask: law 2's Monte Carlo targets of issue 22 ({}):", report.display());
        print!("{text}");
    }
    Ok(())
}

/// The FMI cross-check artifacts beside each FMU (<Model>_in.csv, _ref.csv, _ref.opt), simulated
/// from the packed FMUs by study/crosscheck.py.
fn crosscheck(py: &Path, fmus: &Path) -> Result<(), String> {
    run(&mut python::script(py, "study/crosscheck.py", fmus))
}

fn study() -> Result<(), String> {
    let py = python::venv()?;
    let fmus = fmu::dist()?;
    crosscheck(&py, &fmus)?;
    let out = target_dir().join("study");
    for script in ["study/study.py", "study/law2_requirements.py", "study/arc.py"] {
        run(python::script(&py, script, &fmus).arg("--out").arg(&out))?;
    }
    eprintln!("xtask: study written to {} (and law2.md, arc.md beside it)", out.join("report.md").display());
    Ok(())
}
