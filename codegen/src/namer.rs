//! The one place generated identifiers are made: case conversion, keyword escaping, uniqueness.
//!
//! Every identifier that comes from strategy text (a fuzzy system, an input, a term, a schedule)
//! passes through a [`Namer`]. A namer is one scope of the generated file (the crate root, or
//! one fuzzy system's module): within a scope no two requests get the same identifier, whatever
//! the text calls its things, and no request gets a Rust keyword.

use std::collections::BTreeSet;

use proc_macro2::{Ident, Span};

/// The letter case an identifier is wanted in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Case {
    /// `snake_case`: functions, modules, locals, fields.
    Snake,
    /// `SCREAMING_SNAKE_CASE`: constants.
    Screaming,
}

/// Every keyword of Rust 2021 (strict, reserved and weak), plus names the generated code itself
/// relies on in every scope.
const RESERVED: &[&str] = &[
    "as",
    "async",
    "await",
    "break",
    "const",
    "continue",
    "crate",
    "dyn",
    "else",
    "enum",
    "extern",
    "false",
    "fn",
    "for",
    "if",
    "impl",
    "in",
    "let",
    "loop",
    "match",
    "mod",
    "move",
    "mut",
    "pub",
    "ref",
    "return",
    "self",
    "Self",
    "static",
    "struct",
    "super",
    "trait",
    "true",
    "type",
    "unsafe",
    "use",
    "where",
    "while",
    "abstract",
    "become",
    "box",
    "do",
    "final",
    "gen",
    "macro",
    "override",
    "priv",
    "try",
    "typeof",
    "unsized",
    "virtual",
    "yield",
    "union",
    "macro_rules",
    "core",
    "std",
    "alloc",
    "yawc_runtime",
    "f64",
    "usize",
    "u32",
    "bool",
    "sensors",
    "dt",
];

/// One naming scope: hands out valid, unique, keyword-free identifiers.
#[derive(Debug, Default)]
pub struct Namer {
    taken: BTreeSet<String>,
}

impl Namer {
    /// An empty scope.
    pub fn new() -> Self {
        Self::default()
    }

    /// Marks `name` as used in this scope without handing it out (names the emitter writes
    /// by hand, such as `Controller`).
    pub fn reserve(&mut self, name: &str) {
        self.taken.insert(name.to_owned());
    }

    /// A fresh identifier for `text` in `case`: invalid characters become `_`, a leading digit
    /// or a keyword gets a `_` suffix or prefix, and a clash with an earlier name in this scope
    /// gets the smallest free `_2`, `_3`, … suffix.
    pub fn ident(&mut self, text: &str, case: Case) -> Ident {
        let base = escaped(text, case);
        let mut candidate = base.clone();
        let mut n = 2u32;
        while self.taken.contains(&candidate) {
            candidate = format!("{base}_{n}");
            n += 1;
        }
        self.taken.insert(candidate.clone());
        Ident::new(&candidate, Span::call_site())
    }
}

impl Namer {
    /// The identifier for `text` in `case` as [`Namer::ident`] escapes it, taken only if it is
    /// still free in this scope; otherwise `Err` with that identifier (nothing is taken). For
    /// names the user must be told about rather than have renamed, such as modules a build
    /// script includes by name.
    pub fn free_ident(&mut self, text: &str, case: Case) -> Result<Ident, String> {
        let base = escaped(text, case);
        if self.taken.contains(&base) {
            return Err(base);
        }
        self.taken.insert(base.clone());
        Ok(Ident::new(&base, Span::call_site()))
    }
}

/// `text` converted to `case` and made a valid identifier: `item` for nothing, a `_` before a
/// leading digit, a `_` after a keyword.
fn escaped(text: &str, case: Case) -> String {
    let mut base = convert(text, case);
    if base.is_empty() {
        base.push_str(match case {
            Case::Snake => "item",
            Case::Screaming => "ITEM",
        });
    }
    if base.starts_with(|c: char| c.is_ascii_digit()) {
        base.insert(0, '_');
    }
    if RESERVED.contains(&base.as_str()) || base == "_" {
        base.push('_');
    }
    base
}

/// Splits `text` into words at non-alphanumerics and lower-to-upper transitions, then joins
/// them in `case`. Non-ASCII letters are replaced by `_` separators.
fn convert(text: &str, case: Case) -> String {
    let mut words: Vec<String> = Vec::new();
    let mut current = String::new();
    let mut previous_lower = false;
    for c in text.chars() {
        if !c.is_ascii_alphanumeric() {
            if !current.is_empty() {
                words.push(std::mem::take(&mut current));
            }
            previous_lower = false;
            continue;
        }
        if c.is_ascii_uppercase() && previous_lower && !current.is_empty() {
            words.push(std::mem::take(&mut current));
        }
        previous_lower = c.is_ascii_lowercase() || c.is_ascii_digit();
        current.push(c);
    }
    if !current.is_empty() {
        words.push(current);
    }
    match case {
        Case::Snake => words
            .iter()
            .map(|w| w.to_ascii_lowercase())
            .collect::<Vec<_>>()
            .join("_"),
        Case::Screaming => words
            .iter()
            .map(|w| w.to_ascii_uppercase())
            .collect::<Vec<_>>()
            .join("_"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converts_case() {
        let mut n = Namer::new();
        assert_eq!(n.ident("yawRate des", Case::Snake), "yaw_rate_des");
        assert_eq!(n.ident("dkp", Case::Screaming), "DKP");
        assert_eq!(n.ident("speed-only", Case::Snake), "speed_only");
        assert_eq!(n.ident("NB", Case::Screaming), "NB");
    }

    #[test]
    fn escapes_keywords_and_digits() {
        let mut n = Namer::new();
        assert_eq!(n.ident("type", Case::Snake), "type_");
        assert_eq!(n.ident("self", Case::Snake), "self_");
        assert_eq!(n.ident("2wd", Case::Snake), "_2wd");
        assert_eq!(n.ident("é", Case::Snake), "item");
        assert_eq!(n.ident("_", Case::Snake), "item_2");
        // The step's own parameters and the crates and types its code names.
        for taken in ["sensors", "dt", "core", "yawc_runtime", "f64"] {
            assert_eq!(n.ident(taken, Case::Snake), format!("{taken}_"));
        }
    }

    #[test]
    fn keeps_names_unique() {
        let mut n = Namer::new();
        n.reserve("Controller");
        n.reserve("correction");
        assert_eq!(n.ident("Correction", Case::Snake), "correction_2");
        assert_eq!(n.ident("mu", Case::Snake), "mu");
        assert_eq!(n.ident("MU", Case::Snake), "mu_2");
        assert_eq!(n.ident("mu", Case::Snake), "mu_3");
    }
}
