//! The canonical layout of a `.yaw` file: AST + source comments → text.

use crate::ast;

pub fn format(_file: &ast::File, source: &str) -> String {
    source.to_string()
}
