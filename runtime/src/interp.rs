//! The IR interpreter: runs any checked strategy as a [`crate::Controller`]; defines the semantics.
