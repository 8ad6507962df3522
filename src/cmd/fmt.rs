//! `yawc fmt [--check] FILE...`: rewrite strategies in the canonical layout.
//!
//! Without `--check` each file is rewritten in place when its layout differs (and left
//! untouched otherwise). With `--check` nothing is written; every file whose layout differs is
//! named on stderr. A file is replaced whole (a new file renamed over it), so a write that
//! fails leaves it as it was. Exit codes: 0 all canonical (or rewritten), 1 a file differs under
//! `--check`, has a syntax error or cannot be read or written, 2 a usage error (clap's).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::load;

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
    let mut all_canonical = true;
    for path in &args.files {
        all_canonical &= format_one(path, args.check);
    }
    ExitCode::from(if all_canonical { 0 } else { 1 })
}

/// Formats one file (or checks it under `--check`): true when it is canonical or was rewritten;
/// false, with the message on stderr, when `--check` finds it differs or it cannot be read,
/// parsed or written.
fn format_one(path: &Path, check: bool) -> bool {
    let name = path.display().to_string();
    let Ok(source) = load::source(path) else {
        return false;
    };
    let source = source.as_str();
    let formatted = match yawc_dsl::format(source) {
        Ok(f) => f,
        Err(d) => {
            super::to_stderr(&d.render(&name, source));
            return false;
        }
    };
    if formatted == source {
        return true;
    }
    if check {
        super::say!("{name}: not in canonical layout (run `yawc fmt {name}`)");
        return false;
    }
    match replace(path, &formatted) {
        Ok(()) => true,
        Err(e) => {
            super::say!("error: cannot write {name}: {e}; the file is left as it was");
            false
        }
    }
}

/// Replaces the text of the file at `path` so that a write that fails part-way (a full disk,
/// a file-size limit) leaves the old text whole: the new text goes to a temporary file beside
/// the file (beside a symbolic link's target), gets the file's permissions, and is renamed
/// over it. A file that cannot be opened for writing is refused as an in-place write would
/// refuse it; where no file can be created beside it (a directory that is not writable), it
/// is rewritten in place.
fn replace(path: &Path, text: &str) -> std::io::Result<()> {
    use std::io::Write;
    let target = std::fs::canonicalize(path)?;
    drop(std::fs::OpenOptions::new().write(true).open(&target)?);
    let permissions = std::fs::metadata(&target)?.permissions();
    let beside = target.parent().unwrap_or(Path::new("."));
    let Ok(mut temporary) = tempfile::Builder::new()
        .prefix(".yawc-fmt-")
        .tempfile_in(beside)
    else {
        return std::fs::write(&target, text);
    };
    temporary.write_all(text.as_bytes())?;
    temporary.as_file().sync_all()?;
    std::fs::set_permissions(temporary.path(), permissions)?;
    temporary.persist(&target).map_err(|e| e.error)?;
    Ok(())
}
