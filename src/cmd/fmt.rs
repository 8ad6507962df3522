//! `yawc fmt [--check] FILE...`: rewrite strategies in the canonical layout.
//!
//! Without `--check` each file is rewritten in place when its layout differs (and left
//! untouched otherwise). With `--check` nothing is written; every file whose layout differs is
//! named on stderr. Exit codes: 0 all canonical (or rewritten), 1 a file differs under
//! `--check` or has a syntax error, 2 a file cannot be read or written.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::load::{self, LoadError};

#[derive(clap::Args)]
pub struct Args {
    /// Strategy files to format.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Do not write; exit 1 and name every file whose layout differs.
    #[arg(long)]
    pub check: bool,
}

pub fn run(args: Args) -> ExitCode {
    let mut worst = 0u8;
    for path in &args.files {
        worst = worst.max(format_one(path, args.check));
    }
    ExitCode::from(worst)
}

fn format_one(path: &Path, check: bool) -> u8 {
    let name = path.display().to_string();
    let source = match load::source(path) {
        Ok(text) => text,
        Err(LoadError::Unreadable) => return 2,
        Err(LoadError::Invalid) => return 1,
    };
    let source = source.as_str();
    let formatted = match yawc_dsl::format(source) {
        Ok(f) => f,
        Err(d) => {
            eprint!("{}", d.render(&name, source));
            return 1;
        }
    };
    if formatted == source {
        return 0;
    }
    if check {
        eprintln!("{name}: not in canonical layout (run `yawc fmt {name}`)");
        return 1;
    }
    match std::fs::write(path, formatted) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: cannot write {name}: {e}");
            2
        }
    }
}
