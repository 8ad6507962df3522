//! The strategies of `strategies/*.yaw` and their ablation variants, compiled into Rust
//! controllers by `build.rs`.
//!
//! Every `.yaw` file next to this crate's manifest becomes a module named after its strategy
//! (`adaptive`, `ordinary`, `speed_only`, …) holding a `Controller` that implements
//! [`yawc_runtime::Controller`]; every `strategies/ablation/*.yaw` becomes one in [`ablation`]
//! (`ablation::no_correction`, …). The crate is `no_std` (with `alloc` only for the boxed
//! lookup), which proves the generated code needs nothing from `std`.
//!
//! The CLI uses [`by_source_hash`] to run the compiled controller of a strategy file whose
//! content matches one compiled in (`yawc sim --engine generated`), and [`compiled`] to say
//! which ones are.

#![no_std]
#![forbid(unsafe_code)]

extern crate alloc;

include!(concat!(env!("OUT_DIR"), "/yawc_strategies.rs"));

/// The boxed constructors of the modules above, by source hash ([`by_source_hash`] joins them
/// with [`ablation`]'s).
mod registry {
    use super::*;
    include!(concat!(env!("OUT_DIR"), "/registry.rs"));
}

/// The ablation variants of `strategies/ablation/*.yaw` (each is `adaptive.yaw` with one μ
/// adaptation switched off), compiled the same way, so that `yawc report`'s ablation table
/// runs generated code too.
pub mod ablation {
    include!(concat!(env!("OUT_DIR"), "/ablation/yawc_strategies.rs"));
    include!(concat!(env!("OUT_DIR"), "/ablation/registry.rs"));
}

/// The compiled controller whose strategy text has SHA-256 `sha256_hex` (lowercase hex),
/// among the strategies and the [`ablation`] variants, as a boxed constructor; `None` when no
/// compiled strategy has that text.
pub fn by_source_hash(
    sha256_hex: &str,
) -> Option<fn() -> alloc::boxed::Box<dyn yawc_runtime::Controller + Send>> {
    registry::by_source_hash(sha256_hex).or_else(|| ablation::by_source_hash(sha256_hex))
}

/// The code generator's test fixtures (`codegen/tests/fixtures/*.yaw`), compiled the same way:
/// forms of generated code no shipped strategy needs, kept here so every `cargo test` compiles
/// them and the differential tests can run them. Not for use by the CLI.
#[doc(hidden)]
pub mod codegen_fixtures {
    include!(concat!(
        env!("OUT_DIR"),
        "/codegen_fixtures/yawc_strategies.rs"
    ));
    include!(concat!(env!("OUT_DIR"), "/codegen_fixtures/registry.rs"));
}

/// One strategy compiled into this crate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Compiled {
    /// The strategy's name, as written after `strategy`.
    pub name: &'static str,
    /// SHA-256 of its source text, lowercase hex.
    pub source_sha256: &'static str,
}

/// Every strategy compiled into this crate, in file-name order: the strategies, then the
/// [`ablation`] variants.
pub fn compiled() -> impl Iterator<Item = Compiled> {
    STRATEGIES
        .iter()
        .chain(&ablation::STRATEGIES)
        .map(|&(name, source_sha256)| Compiled {
            name,
            source_sha256,
        })
}
