//! Compiles every `strategies/*.yaw` and `strategies/ablation/*.yaw` into Rust controller
//! modules in `OUT_DIR` (prost-build's pattern), so every `cargo build` and `cargo test` proves
//! the generated code compiles.

use std::path::{Path, PathBuf};

fn main() {
    let manifest_dir = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default());
    // A new or removed strategy file changes the directory listing; rerun then too (cargo
    // scans a directory given here recursively, so this covers `ablation/`).
    println!("cargo:rerun-if-changed={}", manifest_dir.display());
    compile_dir(&manifest_dir, &out_dir);
    // The ablation variants (the report's ablation table runs them) in their own module.
    compile_dir(&manifest_dir.join("ablation"), &out_dir.join("ablation"));

    // The code generator's own fixtures (shapes no shipped strategy uses: general fuzzy
    // kernel, weighted average, one-input systems, every stage omitted, input cells shared by
    // some of the Δk systems but not all) are compiled too, so
    // the differential tests cover every form the generator emits.
    let fixtures_dir = manifest_dir.join("../codegen/tests/fixtures");
    println!("cargo:rerun-if-changed={}", fixtures_dir.display());
    compile_dir(&fixtures_dir, &out_dir.join("codegen_fixtures"));
}

/// Compiles the `.yaw` files directly in `dir` into `out` with their boxed registry
/// (`registry.rs`); exits with the error on a strategy that does not compile.
fn compile_dir(dir: &Path, out: &Path) {
    let written = yawc_codegen::compile_strategies(&strategy_files(dir), out)
        .and_then(|compiled| yawc_codegen::write_boxed_registry(&compiled, out, "registry.rs"));
    if let Err(e) = written {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

/// The `.yaw` files directly in `dir`, sorted by name so the output order is fixed; none (or a
/// missing directory) gives an empty crate.
fn strategy_files(dir: &Path) -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|entry| entry.path())
                .filter(|path| path.is_file() && path.extension().is_some_and(|e| e == "yaw"))
                .collect()
        })
        .unwrap_or_default();
    paths.sort();
    paths
}
