//! Reading and compiling strategy files for the subcommands, with diagnostics rendered to stderr.

use std::path::Path;

use yawc_dsl::ir::Strategy;

/// A strategy file could not be loaded (unreadable, not UTF-8, or with diagnostics); the message
/// is already on stderr. Every subcommand exits 1 on it, like on any other bad input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoadError;

/// The bytes of `path` decoded as UTF-8 source, or the diagnostic rendered to stderr.
pub fn source(path: &Path) -> Result<String, LoadError> {
    let name = path.display().to_string();
    if path.is_dir() {
        eprintln!(
            "error: {name} is a directory; give the strategy files in it, e.g. {}",
            path.join("*.yaw").display()
        );
        return Err(LoadError);
    }
    let bytes = std::fs::read(path).map_err(|e| {
        eprintln!("error: cannot read {name}: {e}");
        LoadError
    })?;
    match yawc_dsl::source_from_bytes(&bytes) {
        Ok(text) => Ok(text.to_owned()),
        Err(d) => {
            eprint!("{}", d.render(&name, &String::from_utf8_lossy(&bytes)));
            Err(LoadError)
        }
    }
}

/// `text` (the source of `path`) checked, or its diagnostics rendered to stderr.
pub fn compile(path: &Path, text: &str) -> Result<Strategy, LoadError> {
    yawc_dsl::compile(text).map_err(|d| {
        eprint!("{}", d.render(&path.display().to_string(), text));
        LoadError
    })
}

/// The checked strategy of `path`, or its diagnostics rendered to stderr.
pub fn strategy(path: &Path) -> Result<Strategy, LoadError> {
    compile(path, &source(path)?)
}
