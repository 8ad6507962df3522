//! `yawc sim FILE... --scenario NAME`: simulate strategies side by side.

use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Strategy files to simulate.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Built-in scenario (see `yawc scenarios`).
    #[arg(long)]
    pub scenario: String,
    /// Write CSV time series and SVG plots here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Override the scenario speed, with a unit (e.g. 70km/h).
    #[arg(long)]
    pub speed: Option<String>,
    /// Override the low adhesion coefficient of the scenario.
    #[arg(long)]
    pub mu_low: Option<f64>,
    /// Override the high adhesion coefficient of the scenario.
    #[arg(long)]
    pub mu_high: Option<f64>,
    /// Run the interpreter (`interp`) or the compiled-in generated controller (`generated`).
    #[arg(long, default_value = "interp")]
    pub engine: String,
}

pub fn run(_args: Args) -> ExitCode {
    eprintln!("error: `yawc sim` is not built yet");
    ExitCode::from(1)
}
