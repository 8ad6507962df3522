//! Compiles every `strategies/*.yaw` into a Rust controller module in `OUT_DIR` (prost-build's
//! pattern), so every `cargo build` and `cargo test` proves the generated code compiles.

use std::path::{Path, PathBuf};

fn main() {
    let manifest_dir = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default());
    // A new or removed strategy file changes the directory listing; rerun then too.
    println!("cargo:rerun-if-changed={}", manifest_dir.display());
    let paths = strategy_files(&manifest_dir);
    let compiled = match yawc_codegen::compile_strategies(&paths, &out_dir) {
        Ok(compiled) => compiled,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    if let Err(e) = yawc_codegen::write_boxed_registry(&compiled, &out_dir, "registry.rs") {
        eprintln!("error: {e}");
        std::process::exit(1);
    }

    // The code generator's own fixtures (shapes no shipped strategy uses: general fuzzy
    // kernel, weighted average, one-input systems, every stage omitted) are compiled too, so
    // the differential tests cover every form the generator emits.
    let fixtures_dir = manifest_dir.join("../codegen/tests/fixtures");
    println!("cargo:rerun-if-changed={}", fixtures_dir.display());
    let fixtures_out = out_dir.join("codegen_fixtures");
    let fixtures =
        match yawc_codegen::compile_strategies(&strategy_files(&fixtures_dir), &fixtures_out) {
            Ok(compiled) => compiled,
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(1);
            }
        };
    if let Err(e) = yawc_codegen::write_boxed_registry(&fixtures, &fixtures_out, "registry.rs") {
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
