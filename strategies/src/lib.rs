//! The strategies of `strategies/*.yaw`, compiled into Rust controllers by `build.rs`.
//!
//! Every `.yaw` file next to this crate's manifest becomes a module named after its strategy
//! (`adaptive`, `ordinary`, `speed_only`, …) holding a `Controller` that implements
//! [`yawc_runtime::Controller`]. The crate is `no_std` (with `alloc` only for the boxed
//! lookup), which proves the generated code needs nothing from `std`.
//!
//! The CLI uses [`by_source_hash`] to run the compiled controller of a strategy file whose
//! content matches one compiled in (`yawc sim --engine generated`), and [`compiled`] to say
//! which ones are.

#![no_std]
#![forbid(unsafe_code)]

extern crate alloc;

include!(concat!(env!("OUT_DIR"), "/yawc_strategies.rs"));
include!(concat!(env!("OUT_DIR"), "/registry.rs"));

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

/// Every strategy compiled into this crate, in file-name order.
pub fn compiled() -> impl Iterator<Item = Compiled> {
    STRATEGIES.iter().map(|&(name, source_sha256)| Compiled {
        name,
        source_sha256,
    })
}
