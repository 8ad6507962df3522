//! Emission of numeric literals and of the vehicle constants (paper Table 3) as `const` items.

use proc_macro2::{Span, TokenStream};
use quote::quote;
use yawc_dsl::ir::Vehicle;

/// A bit-exact `f64` expression: the shortest decimal that round-trips (Rust's float `Display`,
/// or exponent form for very large or very small magnitudes), with the sign as a separate `-`
/// so that `-0.0` survives, and the named constants for the non-finite values.
pub fn float(value: f64) -> TokenStream {
    if value.is_nan() {
        return quote!(f64::NAN);
    }
    if value.is_infinite() {
        return if value > 0.0 {
            quote!(f64::INFINITY)
        } else {
            quote!(f64::NEG_INFINITY)
        };
    }
    let magnitude = value.abs();
    // Rust's float `Display` is the shortest decimal that round-trips; proc-macro2 prints the
    // same (adding `.0` to integral values). Exponent form keeps extreme magnitudes short.
    let literal = if magnitude != 0.0 && !(1e-5..1e16).contains(&magnitude) {
        syn::LitFloat::new(&format!("{magnitude:e}"), Span::call_site()).token()
    } else {
        proc_macro2::Literal::f64_unsuffixed(magnitude)
    };
    if value.is_sign_negative() {
        quote!(-#literal)
    } else {
        quote!(#literal)
    }
}

/// A `[f64; N]` array expression.
pub fn float_array(values: &[f64]) -> TokenStream {
    let items = values.iter().map(|&v| float(v));
    quote!([#(#items),*])
}

/// The vehicle block as documented `pub const` items, and the bicycle-model parameters of the
/// reference kernel built from them.
pub fn vehicle_constants(vehicle: &Vehicle) -> TokenStream {
    let mass = float(vehicle.mass);
    let yaw_inertia = float(vehicle.yaw_inertia);
    let cg_height = float(vehicle.cg_height);
    let cg_to_front = float(vehicle.cg_to_front);
    let cg_to_rear = float(vehicle.cg_to_rear);
    let track = float(vehicle.track);
    let wheel_radius = float(vehicle.wheel_radius);
    let kf = float(vehicle.cornering_stiffness_front);
    let kr = float(vehicle.cornering_stiffness_rear);
    let peak_torque = float(vehicle.motor.peak_torque);
    let peak_power = float(vehicle.motor.peak_power);
    let max_speed = float(vehicle.motor.max_speed);
    quote! {
        /// Vehicle mass m (kg), paper Table 3.
        pub const MASS: f64 = #mass;
        /// Yaw moment of inertia I_z (kg·m²), paper Table 3.
        pub const YAW_INERTIA: f64 = #yaw_inertia;
        /// Height of the centre of gravity h_g (m).
        pub const CG_HEIGHT: f64 = #cg_height;
        /// Centre of gravity to front axle a (m).
        pub const CG_TO_FRONT: f64 = #cg_to_front;
        /// Centre of gravity to rear axle b (m).
        pub const CG_TO_REAR: f64 = #cg_to_rear;
        /// Track width (m); eq 8's d is half of it.
        pub const TRACK: f64 = #track;
        /// Tyre rolling radius R (m).
        pub const WHEEL_RADIUS: f64 = #wheel_radius;
        /// Front axle cornering stiffness K_f, both tyres, positive (N/rad).
        pub const CORNERING_STIFFNESS_FRONT: f64 = #kf;
        /// Rear axle cornering stiffness K_r, both tyres, positive (N/rad).
        pub const CORNERING_STIFFNESS_REAR: f64 = #kr;
        /// Motor peak torque T_m (N·m), paper Table 3.
        pub const MOTOR_PEAK_TORQUE: f64 = #peak_torque;
        /// Motor peak power P_m (W), paper Table 3.
        pub const MOTOR_PEAK_POWER: f64 = #peak_power;
        /// Maximum motor speed (rad/s); no torque above it.
        pub const MOTOR_MAX_SPEED: f64 = #max_speed;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip(v: f64) -> f64 {
        let tokens = float(v);
        let expr: syn::Expr = syn::parse2(tokens).expect("a float expression parses");
        match expr {
            syn::Expr::Lit(lit) => match lit.lit {
                syn::Lit::Float(f) => f.base10_parse::<f64>().expect("a float literal"),
                _ => panic!("not a float literal"),
            },
            syn::Expr::Unary(u) => match *u.expr {
                syn::Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Float(f),
                    ..
                }) => -f.base10_parse::<f64>().expect("a float literal"),
                _ => panic!("not a negated literal"),
            },
            _ => panic!("unexpected expression"),
        }
    }

    #[test]
    fn floats_round_trip_bit_exactly() {
        for v in [
            0.0,
            -0.0,
            1411.0,
            0.1,
            -0.85,
            1.0 / 3.0,
            2031.4,
            1e-300,
            -6.02e23,
            f64::MIN_POSITIVE,
            f64::MAX,
            5e-324,
        ] {
            assert_eq!(round_trip(v).to_bits(), v.to_bits(), "{v:e}");
        }
    }

    #[test]
    fn non_finite_values_use_named_constants() {
        assert_eq!(float(f64::INFINITY).to_string(), "f64 :: INFINITY");
        assert_eq!(float(f64::NEG_INFINITY).to_string(), "f64 :: NEG_INFINITY");
        assert_eq!(float(f64::NAN).to_string(), "f64 :: NAN");
    }
}
