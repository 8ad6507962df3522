//! `yawc check FILE... [--ir]`: parse and check strategies, render diagnostics.
//!
//! Exit codes: 0 when every file is valid, 1 when any file has a diagnostic, 2 when a file
//! cannot be read (like clap's usage errors: the command could not do its job at all).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::load::{self, LoadError};

#[derive(clap::Args)]
pub struct Args {
    /// Strategy files to check.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Print the checked IR of each file as JSON on stdout.
    #[arg(long)]
    pub ir: bool,
}

/// The outcome of reading and checking one file.
enum Outcome {
    Valid,
    Diagnostics,
    Unreadable,
}

pub fn run(args: Args) -> ExitCode {
    let mut worst = 0u8;
    for path in &args.files {
        let code = match check_one(path, args.ir) {
            Outcome::Valid => 0,
            Outcome::Diagnostics => 1,
            Outcome::Unreadable => 2,
        };
        worst = worst.max(code);
    }
    ExitCode::from(worst)
}

fn check_one(path: &Path, print_ir: bool) -> Outcome {
    let strategy = match load::strategy(path) {
        Ok(strategy) => strategy,
        Err(LoadError::Unreadable) => return Outcome::Unreadable,
        Err(LoadError::Invalid) => return Outcome::Diagnostics,
    };
    if print_ir {
        match serde_json::to_string_pretty(&strategy) {
            Ok(json) => println!("{json}"),
            Err(e) => {
                eprintln!(
                    "error: cannot print the IR of {} as JSON: {e}",
                    path.display()
                );
                return Outcome::Diagnostics;
            }
        }
    }
    Outcome::Valid
}
