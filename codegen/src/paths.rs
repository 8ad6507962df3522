//! Paths of the runtime kernels the generated code calls, in one place.

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// An expression function of `yawc_runtime::kernels::math` (the NaN-propagating wrappers of
/// `libm` the interpreter evaluates `ir::Func` and `BinOp::Pow` with).
pub fn math(name: &str) -> TokenStream {
    let name = format_ident!("{}", name);
    quote!(math::#name)
}
