//! The yawc strategy language front end: text → AST (with spans) → checked, typed IR.

pub mod ir;
