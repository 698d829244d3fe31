//! The project's own Rust closed loop (no FMI) for the paper's scenario, written as CSV for the
//! fmpy round-trip tests to compare against.

use spherical_hsmc::closed_loop::{Sample, Scenario};
use spherical_hsmc::fmi2::Values;
use spherical_hsmc::models::{hsmc_controller, spherical_robot};
use spherical_hsmc::plant::{Gains, SleeveModel};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Writes closed_loop_law<L>.csv for each law, 1 ms, 0 to 3 s. Returns the folder.
pub fn write_all(dir: &Path) -> Result<PathBuf, String> {
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let pv = Values::from_start(&spherical_robot::md::DESCRIPTION);
    use spherical_robot::md::vr as p;
    let plant = Gains::from_inertias(pv[p::I1x], pv[p::I1y], pv[p::I2x], pv[p::I2y], pv[p::I3x], SleeveModel::Published);
    for law in [0, 1] {
        let mut cv = Values::from_start(&hsmc_controller::md::DESCRIPTION);
        cv[hsmc_controller::md::vr::law] = law;
        let scenario = Scenario::paper(hsmc_controller::params(&cv), plant, 1e-3, 3.0);
        let path = dir.join(format!("closed_loop_law{law}.csv"));
        std::fs::write(&path, csv(&scenario.run())).map_err(|e| format!("{}: {e}", path.display()))?;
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
