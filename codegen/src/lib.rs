//! yawc code generator: checked strategy IR → formatted Rust source of a `no_std` controller crate.
