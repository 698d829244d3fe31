//! The Python environment for the fmpy round trips and the study: a venv under target/ with the
//! pinned packages of python/requirements.txt, recreated when that file changes.

use crate::{root, run, target_dir};
use std::path::{Path, PathBuf};
use std::process::Command;

/// `<py> <script> --fmu-dir <fmus>`, run from the repository root: how every study, cross-check
/// and benchmark script is started (callers add their own arguments).
pub fn script(py: &Path, script: &str, fmus: &Path) -> Command {
    let mut cmd = model_script(py, script);
    cmd.arg("--fmu-dir").arg(fmus);
    cmd
}

/// `<py> <script>`, run from the repository root: a study script that needs no FMU.
pub fn model_script(py: &Path, script: &str) -> Command {
    let mut cmd = Command::new(py);
    cmd.current_dir(root()).arg(script);
    cmd
}

pub fn venv() -> Result<PathBuf, String> {
    let venv = target_dir().join("venv");
    let python = venv.join("bin").join("python");
    let req = root().join("python").join("requirements.txt");
    let wanted = std::fs::read_to_string(&req).map_err(|e| format!("{}: {e}", req.display()))?;
    let stamp = venv.join("requirements.installed");
    if python.exists() && std::fs::read_to_string(&stamp).ok().as_deref() == Some(wanted.as_str()) {
        return Ok(python);
    }
    crate::setup::ensure(&[&crate::setup::PYTHON_VENV])?;
    let base = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    run(Command::new(&base).args(["-m", "venv", "--clear"]).arg(&venv))?;
    run(Command::new(&python).args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "-r"]).arg(&req))?;
    std::fs::write(&stamp, wanted).map_err(|e| e.to_string())?;
    Ok(python)
}
