//! Emission of stage 2, the reference model (paper eqs 4–6), and of its bicycle constants.

use proc_macro2::TokenStream;
use quote::quote;
use yawc_dsl::ir::Reference;

use crate::expr::{expr, Env};

/// The `BicycleParams` constant of the reference kernel, from the vehicle constants.
pub fn bicycle_const() -> TokenStream {
    quote! {
        /// The linear 2-DOF bicycle model of the reference (eq 4), cornering stiffnesses
        /// positive (the stability factor is then positive for an understeering car).
        const BICYCLE: BicycleParams = BicycleParams {
            mass: MASS,
            cg_to_front: CG_TO_FRONT,
            cg_to_rear: CG_TO_REAR,
            cornering_stiffness_front: CORNERING_STIFFNESS_FRONT,
            cornering_stiffness_rear: CORNERING_STIFFNESS_REAR,
        };
    }
}

/// `let (yaw_rate_des, sideslip_des) = …;` — the kernel's `desired` (steady state of eq 4,
/// limited by eq 6) with the strategy's limits of eq 5, a missing limit being `+∞`.
pub fn reference_stage(reference: &Reference, env: &Env<'_>) -> TokenStream {
    let limit = |limit: &Option<yawc_dsl::ir::Expr>| match limit {
        Some(e) => expr(e, env),
        None => quote!(f64::INFINITY),
    };
    let yaw_rate_limit = limit(&reference.yaw_rate_limit);
    let sideslip_limit = limit(&reference.sideslip_limit);
    quote! {
        // Stage 2 (eqs 4–6): desired yaw rate and sideslip, limited by eq 5.
        let yaw_rate_limit = #yaw_rate_limit;
        let sideslip_limit = #sideslip_limit;
        let (yaw_rate_des, sideslip_des) = desired(
            &BICYCLE,
            sensors.vx,
            sensors.delta_f,
            yaw_rate_limit,
            sideslip_limit,
        );
    }
}
