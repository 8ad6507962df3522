//! The yawc strategy language front end: text → AST (with spans) → checked, typed IR.
//!
//! ```text
//! source ──parse──▶ ast::File ──check──▶ (ir::Strategy, Checked)
//!                       └──────format──▶ canonical text
//! ```
//!
//! [`compile`] is what the interpreter and the code generator call; [`check`] also returns the
//! [`Checked`] proof that the IR came out of the checker. Every failure is a [`Diagnostics`]
//! value carrying *all* problems found, each with a byte span, message, labels and hint; render
//! it with [`Diagnostics::render`].
//!
//! The language reference (syntax, units, stage order, fuzzy semantics, diagnostics, layout) is
//! `dsl-grammar/LANGUAGE.md`.

pub mod ast;
mod checker;
pub mod diagnostics;
mod formatter;
pub mod ir;
mod parser;
pub mod units;

pub use diagnostics::{Diagnostic, Diagnostics, Label};

use sha2::{Digest, Sha256};

/// Largest source accepted, in bytes.
pub const MAX_SOURCE_BYTES: usize = 4 * 1024 * 1024;

/// Proof that an [`ir::Strategy`] was produced by the checker (naga's `ModuleInfo` idea): only
/// [`check`] can make one, so a consumer that takes `(&Strategy, &Checked)` cannot be handed
/// unchecked IR.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Checked {
    source_hash: String,
}

impl Checked {
    /// SHA-256 of the source bytes, lowercase hex.
    pub fn source_hash(&self) -> &str {
        &self.source_hash
    }
}

/// SHA-256 of `bytes`, lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    let mut s = String::with_capacity(64);
    for b in digest {
        s.push_str(&format!("{b:02x}"));
    }
    s
}

/// Parse only: the syntax tree, or the first syntax error.
pub fn parse(source: &str) -> Result<ast::File, Diagnostics> {
    if source.len() > MAX_SOURCE_BYTES {
        return Err(Diagnostics::single(
            Diagnostic::new(0..0, "file too large")
                .with_label(format!("{} bytes", source.len()))
                .with_hint(format!(
                    "a strategy file is at most {MAX_SOURCE_BYTES} bytes"
                )),
        ));
    }
    parser::parse(source)
}

/// Parse and check: the IR plus the proof object, or every diagnostic.
pub fn check(source: &str) -> Result<(ir::Strategy, Checked), Diagnostics> {
    let file = parse(source)?;
    let strategy = checker::check_file(&file).map_err(Diagnostics::new)?;
    Ok((
        strategy,
        Checked {
            source_hash: sha256_hex(source.as_bytes()),
        },
    ))
}

/// Parse and check: the IR, or every diagnostic.
pub fn compile(source: &str) -> Result<ir::Strategy, Diagnostics> {
    check(source).map(|(s, _)| s)
}

/// The canonical layout of a syntactically valid file (comments kept, tables aligned).
///
/// Line endings follow the file's first line, as rustfmt's default does: a file written with
/// CRLF (an editor on Windows) stays CRLF, every other file gets LF. A byte-order mark at the
/// start is kept. A layout longer than [`MAX_SOURCE_BYTES`] is refused (the alignment can
/// lengthen a file), since no later [`parse`] would read it.
pub fn format(source: &str) -> Result<String, Diagnostics> {
    let file = parse(source)?;
    let formatted = formatter::format(&file, source);
    let crlf = source
        .find('\n')
        .is_some_and(|end| source[..end].ends_with('\r'));
    let formatted = if crlf {
        formatted.replace('\n', "\r\n")
    } else {
        formatted
    };
    const BOM: char = '\u{feff}';
    let formatted = if source.starts_with(BOM) {
        format!("{BOM}{formatted}")
    } else {
        formatted
    };
    if formatted.len() > MAX_SOURCE_BYTES {
        return Err(Diagnostics::single(
            Diagnostic::new(0..0, "formatted file too large")
                .with_label(format!(
                    "{} bytes in the canonical layout, {} as written",
                    formatted.len(),
                    source.len()
                ))
                .with_hint(format!(
                    "a strategy file is at most {MAX_SOURCE_BYTES} bytes; the file is left as it is"
                )),
        ));
    }
    Ok(formatted)
}

/// The bytes of the file at `path`, but no more than one past [`MAX_SOURCE_BYTES`]: a file
/// that never ends (`/dev/zero`, a pipe) must not fill the memory before
/// [`source_from_bytes`] refuses it as too large.
pub fn read_source_file(path: &std::path::Path) -> std::io::Result<Vec<u8>> {
    read_bounded(path, MAX_SOURCE_BYTES + 1)
}

/// The first `limit` bytes of the file at `path` (all of it if it is shorter): for reading a
/// file whose size nothing bounds (a manifest, a file in the way of an output) without
/// filling the memory when it turns out to be `/dev/zero`.
pub fn read_bounded(path: &std::path::Path, limit: usize) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(limit as u64)
        .read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// The text of a file read as bytes, or a diagnostic: the file is larger than
/// [`MAX_SOURCE_BYTES`], or at the first byte that is not UTF-8.
pub fn source_from_bytes(bytes: &[u8]) -> Result<&str, Diagnostics> {
    if bytes.len() > MAX_SOURCE_BYTES {
        return Err(Diagnostics::single(
            Diagnostic::new(0..0, "file too large")
                .with_label(format!("more than {MAX_SOURCE_BYTES} bytes"))
                .with_hint(format!(
                    "a strategy file is at most {MAX_SOURCE_BYTES} bytes"
                )),
        ));
    }
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let len = e.error_len().unwrap_or(1);
        Diagnostics::single(
            Diagnostic::new(at..at + len, "file is not valid UTF-8")
                .with_label(format!("invalid byte 0x{:02x} at offset {at}", bytes[at]))
                .with_hint("strategy files are UTF-8 text"),
        )
    })
}
