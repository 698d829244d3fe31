//! The native batch master (batch/, issue 34): built for this machine's platform as the linux64
//! FMUs are (by zig against glibc 2.17 on x86_64 Linux), so the one binary also runs on the Dask
//! workers of any Linux host the study's tasks carry it to.

use crate::{cross, fmu, run, setup};
use std::path::{Path, PathBuf};

/// Builds batch-master (release) and returns its path. `py` is the venv, whose libclang wheel
/// the importer's bindings are generated with.
pub fn build(py: &Path) -> Result<PathBuf, String> {
    let host = fmu::targets()[0];
    crate::setup::ensure(&cross::needs(&[host.build]))?;
    let (mut cmd, dir) = cross::command(host.build, host.triple, &["batch-master"])?;
    for (k, mut v) in setup::bindgen_env(py)? {
        if host.build == cross::Build::Zig && k == "BINDGEN_EXTRA_CLANG_ARGS" {
            // cargo-zigbuild appends zig's own options to bindgen's, -nostdinc among them, and
            // they bring no C library headers for a glibc-versioned target: the importer's FMI
            // headers find stdlib.h (for size_t) in this machine's, named explicitly
            v += &format!(" -isystem/usr/include/{} -isystem/usr/include", setup::multiarch()?);
        }
        cmd.env(k, v);
    }
    let started = std::time::Instant::now();
    run(&mut cmd)?;
    eprintln!("xtask: batch-master built in {:.0} s", started.elapsed().as_secs_f64());
    Ok(dir.join(format!("batch-master{}", std::env::consts::EXE_SUFFIX)))
}
