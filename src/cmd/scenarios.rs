//! `yawc scenarios`: list the built-in scenarios, one line each.

use std::process::ExitCode;

use yawc_runtime::sim;

/// Print `NAME  SUMMARY` for every built-in scenario, names padded to one column.
pub fn run() -> ExitCode {
    let specs = sim::scenarios();
    let width = specs.iter().map(|spec| spec.name.len()).max().unwrap_or(0);
    for spec in specs {
        println!("{:width$}  {}", spec.name, spec.summary);
    }
    ExitCode::SUCCESS
}
