//! Emission of IR expressions as straight-line Rust, evaluated in the interpreter's order.
//!
//! Each [`Expr`] node becomes the same floating-point operation the interpreter performs, with
//! operands in the same order, so the generated value is bit-identical: `+ − × ÷` map to the
//! operators, functions to the runtime's expression kernels (which wrap `libm`, the maths both
//! the interpreter and the generated code link), schedules to the schedule functions the
//! generated file defines.

use std::collections::BTreeMap;

use proc_macro2::{Ident, TokenStream};
use quote::quote;
use yawc_dsl::ir::{BinOp, Expr, Func, Signal, Wheel, WheelSignal};

use crate::constants::float;
use crate::paths;

/// What the names in an expression refer to at the point the expression is evaluated.
pub struct Env<'a> {
    /// Locals holding the intermediates written so far (`mu`, `yaw_rate_des`, …).
    pub intermediates: &'a BTreeMap<Signal, Ident>,
    /// The function emitted for each schedule, by schedule index, and whether it is scalar
    /// (returning an `f64`, not an array).
    pub schedules: &'a [(Ident, bool)],
}

/// The field of `Sensors` that holds a scalar sensor, or `None` for an intermediate.
pub fn sensor_field(signal: Signal) -> Option<TokenStream> {
    Some(match signal {
        Signal::Vx => quote!(vx),
        Signal::Vy => quote!(vy),
        Signal::YawRate => quote!(yaw_rate),
        Signal::Beta => quote!(beta),
        Signal::BetaDot => quote!(beta_dot),
        Signal::Ax => quote!(ax),
        Signal::Ay => quote!(ay),
        Signal::DeltaF => quote!(delta_f),
        Signal::VxDes => quote!(vx_des),
        _ => return None,
    })
}

/// The field of `Sensors` that holds a per-wheel sensor.
pub fn wheel_field(signal: WheelSignal) -> TokenStream {
    match signal {
        WheelSignal::Fz => quote!(fz),
        WheelSignal::Mu => quote!(mu),
        WheelSignal::Omega => quote!(omega),
        WheelSignal::Alpha => quote!(alpha),
    }
}

/// A constant index into a `[f64; 4]` wheel array (checked at compile time, never panics).
pub fn wheel_index(wheel: Wheel) -> TokenStream {
    let index = proc_macro2::Literal::usize_unsuffixed(wheel.index());
    quote!(#index)
}

/// Binding strength of the emitted form, to parenthesise only where Rust would regroup.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Precedence {
    Additive,
    Multiplicative,
    Unary,
    Atom,
}

/// `expr` as a Rust expression of type `f64`, reading sensors from `sensors`.
///
/// The tree shape of the IR is kept exactly (floating-point `+` and `×` are not associative):
/// a right operand of the same precedence is parenthesised, `a - (b - c)` stays as written.
pub fn expr(e: &Expr, env: &Env<'_>) -> TokenStream {
    emit(e, env).0
}

fn wrap((tokens, precedence): (TokenStream, Precedence), at_least: Precedence) -> TokenStream {
    if precedence >= at_least {
        tokens
    } else {
        quote!((#tokens))
    }
}

fn emit(e: &Expr, env: &Env<'_>) -> (TokenStream, Precedence) {
    match e {
        Expr::Const(v) => {
            let precedence = if v.is_sign_negative() && !v.is_nan() {
                Precedence::Unary
            } else {
                Precedence::Atom
            };
            (float(*v), precedence)
        }
        Expr::Signal(signal) => {
            let tokens = match sensor_field(*signal) {
                Some(field) => quote!(sensors.#field),
                None => match env.intermediates.get(signal) {
                    Some(local) => quote!(#local),
                    // The checker rejects reads of signals not yet written; should one slip
                    // through, NaN trips the controller's non-finite fallback.
                    None => quote!(f64::NAN),
                },
            };
            (tokens, Precedence::Atom)
        }
        Expr::Wheel(signal, wheel) => {
            let field = wheel_field(*signal);
            let index = wheel_index(*wheel);
            (quote!(sensors.#field[#index]), Precedence::Atom)
        }
        Expr::Sum(signal) => {
            let field = wheel_field(*signal);
            (
                quote!(sensors.#field[0] + sensors.#field[1] + sensors.#field[2] + sensors.#field[3]),
                Precedence::Additive,
            )
        }
        Expr::Schedule {
            schedule,
            component,
            arg,
        } => {
            let arg = expr(arg, env);
            let tokens = match env.schedules.get(*schedule) {
                Some((function, true)) => quote!(#function(#arg)),
                Some((function, false)) => {
                    let component = proc_macro2::Literal::usize_unsuffixed(*component);
                    quote!(#function(#arg)[#component])
                }
                None => quote!(f64::NAN),
            };
            (tokens, Precedence::Atom)
        }
        Expr::Neg(inner) => {
            let inner = wrap(emit(inner, env), Precedence::Atom);
            (quote!(-#inner), Precedence::Unary)
        }
        Expr::Binary(BinOp::Pow, lhs, rhs) => {
            let (lhs, rhs) = (expr(lhs, env), expr(rhs, env));
            let pow = paths::math("pow");
            (quote!(#pow(#lhs, #rhs)), Precedence::Atom)
        }
        Expr::Binary(op, lhs, rhs) => {
            let precedence = match op {
                BinOp::Add | BinOp::Sub => Precedence::Additive,
                _ => Precedence::Multiplicative,
            };
            let lhs = wrap(emit(lhs, env), precedence);
            let rhs = emit(rhs, env);
            let rhs = if rhs.1 > precedence {
                rhs.0
            } else {
                let inner = rhs.0;
                quote!((#inner))
            };
            let tokens = match op {
                BinOp::Add => quote!(#lhs + #rhs),
                BinOp::Sub => quote!(#lhs - #rhs),
                BinOp::Mul => quote!(#lhs * #rhs),
                BinOp::Div => quote!(#lhs / #rhs),
                BinOp::Pow => quote!(f64::NAN),
            };
            (tokens, precedence)
        }
        Expr::Call(func, args) => (call(*func, args, env), Precedence::Atom),
    }
}
fn call(func: Func, args: &[Expr], env: &Env<'_>) -> TokenStream {
    let args: Vec<TokenStream> = args.iter().map(|a| expr(a, env)).collect();
    if args.len() != func.arity() {
        // Unreachable for checked IR; a wrong arity evaluates to NaN, which trips the
        // controller's non-finite fallback rather than panicking.
        return quote!(f64::NAN);
    }
    let name = match func {
        Func::Min => "min",
        Func::Max => "max",
        Func::Abs => "abs",
        Func::Sgn => "sgn",
        Func::Sqrt => "sqrt",
        Func::Atan => "atan",
        Func::Atan2 => "atan2",
        Func::Sin => "sin",
        Func::Cos => "cos",
        Func::Tan => "tan",
        Func::Exp => "exp",
        Func::Clamp => "clamp",
    };
    let function = paths::math(name);
    quote!(#function(#(#args),*))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `a - (b - c)` is not `a - b - c` in floating point (nor in exact arithmetic): a right
    /// operand of the operator's own precedence keeps its parentheses, for all four operators.
    #[test]
    fn a_right_operand_of_the_same_precedence_keeps_its_parentheses() {
        let intermediates = BTreeMap::new();
        let env = Env {
            intermediates: &intermediates,
            schedules: &[],
        };
        let signal = |s| Box::new(Expr::Signal(s));
        for (op, text) in [
            (BinOp::Add, "+"),
            (BinOp::Sub, "-"),
            (BinOp::Mul, "*"),
            (BinOp::Div, "/"),
        ] {
            let inner = Expr::Binary(op, signal(Signal::Vy), Box::new(Expr::Const(1.0)));
            let nested = Expr::Binary(op, signal(Signal::Vx), Box::new(inner));
            let printed = expr(&nested, &env).to_string();
            assert!(printed.contains(&format!("{text} (")), "{printed}");
            // A left operand of the same precedence needs none.
            let inner = Expr::Binary(op, signal(Signal::Vy), Box::new(Expr::Const(1.0)));
            let left = Expr::Binary(op, Box::new(inner), signal(Signal::Vx));
            assert!(!expr(&left, &env).to_string().contains('('), "{op:?}");
        }
    }
}
