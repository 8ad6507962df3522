//! `yawc fmt [--check] FILE...`: rewrite strategies in the canonical layout.
//!
//! Without `--check` each file is rewritten in place when its layout differs (and left
//! untouched otherwise). With `--check` nothing is written; every file whose layout differs is
//! named on stderr. A file is replaced whole (a new file renamed over it), so a write that
//! fails leaves it as it was; a file with other hard links, or one whose owner cannot be kept,
//! is rewritten in place. Exit codes: 0 all canonical (or rewritten), 1 a file differs under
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
        Err(Failed::Untouched(e)) => {
            super::say!("error: cannot write {name}: {e}; the file is left as it was");
            false
        }
        Err(Failed::InPlace(e)) => {
            super::say!(
                "error: cannot write {name}: {e}; it was being rewritten in place and may be \
                 cut short: check it against your copy"
            );
            false
        }
    }
}

/// How [`replace`] failed: before the file was touched, or while it was rewritten in place.
enum Failed {
    Untouched(std::io::Error),
    InPlace(std::io::Error),
}

/// Replaces the text of the file at `path` so that a write that fails part-way (a full disk,
/// a file-size limit) leaves the old text whole: the new text goes to a temporary file beside
/// the file (beside a symbolic link's target), gets the file's permissions, owner and group,
/// and is renamed over it. A file that cannot be opened for writing is refused as an in-place
/// write would refuse it. The file is rewritten in place (as editors do then) only where a
/// new file could not stand for it: no file may be created beside it (a directory that is not
/// writable, a read-only file system), it has other hard links, or its owner or group cannot
/// be given to the new file.
fn replace(path: &Path, text: &str) -> Result<(), Failed> {
    use std::io::{ErrorKind, Write};
    let untouched = Failed::Untouched;
    let target = std::fs::canonicalize(path).map_err(untouched)?;
    drop(
        std::fs::OpenOptions::new()
            .write(true)
            .open(&target)
            .map_err(untouched)?,
    );
    let metadata = std::fs::metadata(&target).map_err(untouched)?;
    let in_place = || std::fs::write(&target, text).map_err(Failed::InPlace);
    #[cfg(unix)]
    let (owner, linked) = {
        use std::os::unix::fs::MetadataExt;
        ((metadata.uid(), metadata.gid()), metadata.nlink() > 1)
    };
    #[cfg(not(unix))]
    let linked = false;
    if linked {
        return in_place();
    }
    let beside = target.parent().unwrap_or(Path::new("."));
    let mut temporary = match tempfile::Builder::new()
        .prefix(".yawc-fmt-")
        .tempfile_in(beside)
    {
        Ok(file) => file,
        Err(e)
            if matches!(
                e.kind(),
                ErrorKind::PermissionDenied | ErrorKind::ReadOnlyFilesystem
            ) =>
        {
            return in_place();
        }
        Err(e) => return Err(untouched(e)),
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let created = temporary.as_file().metadata().map_err(untouched)?;
        if (created.uid(), created.gid()) != owner
            && std::os::unix::fs::chown(temporary.path(), Some(owner.0), Some(owner.1)).is_err()
        {
            drop(temporary);
            return in_place();
        }
    }
    temporary.write_all(text.as_bytes()).map_err(untouched)?;
    temporary.as_file().sync_all().map_err(untouched)?;
    std::fs::set_permissions(temporary.path(), metadata.permissions()).map_err(untouched)?;
    temporary.persist(&target).map_err(|e| untouched(e.error))?;
    Ok(())
}
