//! The strategies of `strategies/*.yaw`, compiled into Rust controllers by `build.rs`.
