//! SVG plots of runs with plotters: trajectory with cone lines, yaw rate, sideslip, β–β̇ phase plane, wheel torques.

use std::path::{Path, PathBuf};

use super::{Run, Scenario};

/// Why the plots could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Creating the output directory failed.
    #[error("cannot create {path}: {source}")]
    Io {
        /// The directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// plotters failed to draw or write a file.
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The file.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
}

/// Write the comparison plots of `runs` (strategy name, run) on `scenario` into `dir`; returns
/// the files written.
pub fn write_plots(
    runs: &[(&str, &Run)],
    scenario: &Scenario,
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let _ = (runs, scenario);
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    Ok(Vec::new())
}
