//! The C-ABI suites (tests/abi_conformance.rs, abi_state.rs, abi_fuzz.rs, state_tables.rs,
//! replays.rs) cross-compiled for a platform this machine cannot run natively and run under an
//! emulator against that platform's packed libraries (the suites load them when built for it,
//! tests/common/mod.rs):
//!
//! - win64: x86_64-pc-windows-gnu, linked by MinGW-w64, under wine. wine 8.0 (Debian 12) has no
//!   bcryptprimitives.dll, which Rust's std imports for `ProcessPrng` (the random keys of HashMap)
//!   in the test binaries; the FMU DLLs do not import it. A one-function stand-in
//!   (tests/c/process_prng.c, over RtlGenRandom) is built beside them.
//! - aarch64-linux: aarch64-unknown-linux-gnu, linked by gcc-aarch64-linux-gnu, under
//!   qemu-aarch64 over Debian's aarch64 glibc. The FMI 2.0 archives have no aarch64 folder; the
//!   suites load the library of the FMI 3.0 archive, which exports the FMI 2.0 functions too.
//!
//! Run by `cargo xtask test`.

use crate::{cross, fmu, memcheck, run, setup};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The suites run under emulation: those that load the binaries through tests/common: the
/// conformance suites, every cell of the state tables and the masters' call sequences.
const SUITES: &[&str] = &["abi_conformance", "abi_state", "abi_fuzz", "state_tables", "replays"];

/// How a platform's test programs are linked and run here.
pub enum Emulator<'a> {
    /// win64 under wine, in this prefix.
    Wine(&'a Path),
    /// aarch64 Linux under qemu-user.
    Qemu,
}

impl Emulator<'_> {
    fn target(&self) -> fmu::Target {
        match self {
            Emulator::Wine(_) => fmu::WIN64,
            Emulator::Qemu => fmu::AARCH64_LINUX,
        }
    }

    fn linker(&self) -> &'static str {
        match self {
            Emulator::Wine(_) => cross::MINGW_GCC,
            Emulator::Qemu => cross::AARCH64_GCC,
        }
    }

    /// The command that runs the platform's program `exe` here, with FMU_DIR as it sees `fmus`.
    fn command(&self, exe: &Path, fmus: &Path) -> Command {
        match self {
            Emulator::Wine(prefix) => {
                let mut cmd = Command::new(cross::WINE);
                // wine maps the Unix root to drive Z:, so the suites find the FMUs there.
                let fmu_dir = format!("Z:{}", fmus.display()).replace('/', "\\");
                cmd.arg(exe).env("WINEPREFIX", prefix).env("WINEDEBUG", "-all").env("FMU_DIR", fmu_dir);
                cmd
            }
            Emulator::Qemu => {
                let mut cmd = Command::new(cross::QEMU_AARCH64);
                cmd.args(["-L", cross::AARCH64_SYSROOT]).arg(exe).env("FMU_DIR", fmus);
                // tests/abi_state.rs starts itself again in a child process, which qemu-user
                // cannot do on its own
                cmd.env("ABI_CHILD_RUNNER", format!("{} -L {}", cross::QEMU_AARCH64, cross::AARCH64_SYSROOT));
                cmd
            }
        }
    }

    /// What the platform's test programs need beside them that the emulator lacks.
    fn prepare(&self, deps: &Path) -> Result<(), String> {
        match self {
            Emulator::Wine(_) => {
                let shim = crate::root().join("tests").join("c").join("process_prng.c");
                run(Command::new(cross::MINGW_GCC).args(["-shared", "-O2", "-o"]).arg(deps.join("bcryptprimitives.dll")).arg(&shim).arg("-ladvapi32"))
            }
            Emulator::Qemu => Ok(()),
        }
    }
}

pub fn abi_suites(py: &Path, fmus: &Path, emulator: &Emulator) -> Result<(), String> {
    let target = emulator.target();
    let mut cargo = setup::dev_cargo(py)?;
    let mut options = vec!["--profile".to_string(), "emulated".to_string()];
    options.extend(cross::build_std(&mut cargo, target.triple, emulator.linker()));
    let options: Vec<&str> = options.iter().map(String::as_str).collect();
    let exes: Vec<PathBuf> = memcheck::suite_executables(cargo, &options, SUITES)?;
    let deps = exes[0].parent().ok_or("test binary without a folder")?;
    emulator.prepare(deps)?;
    let started = std::time::Instant::now();
    for exe in &exes {
        run(emulator.command(exe, fmus).args(["--test-threads=1", "-q"]).env("ABI_FUZZ_CASES", "300"))?;
    }
    eprintln!("xtask: {} ABI suites pass against the {} libraries, emulated ({:.0} s)", exes.len(), target.name(), started.elapsed().as_secs_f64());
    Ok(())
}
