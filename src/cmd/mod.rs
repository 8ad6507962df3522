//! One module per subcommand; each turns parsed arguments into library calls and an exit code.

pub mod build;
pub mod check;
pub mod eval;
pub mod fmt;
pub mod load;
pub mod report;
pub mod scenarios;
pub mod sim;
