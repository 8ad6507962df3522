//! One module per subcommand; each turns parsed arguments into library calls and an exit code.

pub mod build;
pub mod check;
pub mod eval;
pub mod fmt;
pub mod load;
pub mod report;
pub mod scenarios;
pub mod sim;

use std::path::Path;

/// Refuses an output directory that is a file, or lies under one, before any work is done: the
/// operating system's own words for it ("File exists", "Not a directory") would come only after
/// the runs and would not say which path is wrong.
pub fn check_out_dir(out: &Path) -> Result<(), String> {
    let Some(file) = out.ancestors().find(|p| p.exists()) else {
        return Ok(());
    };
    if file.is_dir() {
        Ok(())
    } else if file == out {
        Err(format!(
            "--out {} is a file, not a directory",
            out.display()
        ))
    } else {
        Err(format!(
            "--out {}: {} is a file, not a directory",
            out.display(),
            file.display()
        ))
    }
}

/// `base`, or `base-2`, `base-3`, … : the first that `taken` does not already hold. Strategies
/// given twice (or two files naming the same strategy) get columns, rows and file names of
/// their own this way in `yawc sim` and `yawc report`.
pub fn unique_name(base: &str, taken: impl Fn(&str) -> bool) -> String {
    let mut name = base.to_string();
    let mut n = 1;
    while taken(&name) {
        n += 1;
        name = format!("{base}-{n}");
    }
    name
}
