//! The project's own Rust closed loop (no FMI) for the paper's scenario, written as CSV for the
//! fmpy round-trip tests to compare against.

use spherical_hsmc::closed_loop::{Sample, Scenario};
use spherical_hsmc::models::hsmc_controller;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Writes closed_loop_law<L>.csv for each law of the controller, 1 ms, 0 to 3 s. Returns the folder.
pub fn write_all(dir: &Path) -> Result<PathBuf, String> {
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let law = hsmc_controller::md::DESCRIPTION.variables[hsmc_controller::md::vr::law.0 as usize];
    for law in law.min as i32..=law.max as i32 {
        let samples = Scenario::paper(law, 1e-3, 3.0).run().map_err(|e| format!("law {law}: {e:?}"))?;
        let path = dir.join(format!("closed_loop_law{law}.csv"));
        std::fs::write(&path, csv(&samples)).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(dir.to_path_buf())
}

pub fn csv(samples: &[Sample]) -> String {
    let mut s = Sample::HEADER.map(|h| format!("\"{h}\"")).join(",");
    s.push('\n');
    for x in samples {
        let row = x.row();
        for (i, v) in row.iter().enumerate() {
            let _ = write!(s, "{}{v:e}", if i > 0 { "," } else { "" });
        }
        s.push('\n');
    }
    s
}
