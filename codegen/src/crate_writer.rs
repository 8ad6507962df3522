//! A standalone controller crate on disk: `Cargo.toml` (with its own `[workspace]`) and
//! `src/lib.rs`, for `yawc build`.

use std::path::{Path, PathBuf};

use yawc_dsl::ir::Strategy;
use yawc_dsl::Checked;

use crate::format::{GENERATED_MARKER, GENERATOR_VERSION};
use crate::namer::{Case, Namer};
use crate::write::GeneratedFile;
use crate::Error;

/// How the generated crate finds its one dependency.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CrateOptions {
    /// Directory of the `yawc-runtime` crate (written into `Cargo.toml` as a path dependency
    /// with `default-features = false`, so the controller stays `no_std`).
    pub runtime_path: PathBuf,
}

/// The package name of the crate generated for `strategy`: its name in kebab case plus
/// `-controller` (`adaptive` → `adaptive-controller`, library `adaptive_controller`).
pub fn package_name(strategy: &Strategy) -> String {
    let ident = Namer::new().ident(&strategy.name, Case::Snake).to_string();
    format!("{}-controller", ident.trim_matches('_').replace('_', "-"))
}

/// A TOML basic string: quotes, backslashes and control characters escaped.
fn toml_string(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// `Cargo.toml` of the generated crate. It carries its own empty `[workspace]` table so that
/// generating into a directory inside another workspace does not make cargo adopt it.
pub fn cargo_toml(strategy: &Strategy, checked: &Checked, options: &CrateOptions) -> String {
    let description = if strategy.description.is_empty() {
        format!("yawc strategy `{}` as a no_std controller", strategy.name)
    } else {
        strategy.description.clone()
    };
    format!(
        "# {GENERATED_MARKER} {GENERATOR_VERSION} from strategy `{name}` (source sha256 {hash}).\n\
         # Do not edit: change the strategy text and run `yawc build` again.\n\
         \n\
         [package]\n\
         name = {package}\n\
         version = \"0.1.0\"\n\
         edition = \"2021\"\n\
         description = {description}\n\
         publish = false\n\
         \n\
         [lib]\n\
         path = \"src/lib.rs\"\n\
         \n\
         [dependencies]\n\
         yawc-runtime = {{ path = {runtime}, default-features = false }}\n\
         \n\
         # A standalone crate, never a member of an enclosing workspace.\n\
         [workspace]\n",
        name = strategy.name,
        hash = checked.source_hash(),
        package = toml_string(&package_name(strategy)),
        description = toml_string(&description),
        runtime = toml_string(&options.runtime_path.to_string_lossy()),
    )
}

/// Both files of the standalone crate for `strategy`, relative to the crate directory.
pub fn crate_files(
    strategy: &Strategy,
    checked: &Checked,
    options: &CrateOptions,
) -> Result<Vec<GeneratedFile>, Error> {
    Ok(vec![
        GeneratedFile {
            path: Path::new("Cargo.toml").to_path_buf(),
            contents: cargo_toml(strategy, checked, options),
        },
        GeneratedFile {
            path: Path::new("src").join("lib.rs"),
            contents: crate::generate(strategy, checked)?,
        },
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A strategy's description may hold `"` and `\\` (the language escapes them): the manifest's
    /// string escapes them again, so the `Cargo.toml` stays valid TOML.
    #[test]
    fn toml_strings_escape_quotes_backslashes_and_controls() {
        assert_eq!(toml_string(r#"the "x" one \ a"#), r#""the \"x\" one \\ a""#);
        assert_eq!(toml_string("tab\there\n"), r#""tab\there\n""#);
        assert_eq!(toml_string("\u{7}"), r#""\u0007""#);
    }
}
