//! Emission of the PID stages: speed control (stage 3) and the fuzzy-tuned yaw-moment PID
//! (stage 4, eq 7 and Tables 1–2), with gains and limits baked in as `PidGains` constants.

use proc_macro2::{Ident, TokenStream};
use quote::quote;
use yawc_dsl::ir::Pid;

use crate::constants::float;

/// A `PidGains` constant named `name`.
pub fn gains_const(pid: &Pid, name: &Ident, doc: &str) -> TokenStream {
    let kp = float(pid.kp);
    let ki = float(pid.ki);
    let kd = float(pid.kd);
    let integrator_limit = float(pid.integrator_limit);
    let derivative_filter = float(pid.derivative_filter);
    let output_limit = float(pid.output_limit);
    quote! {
        #[doc = #doc]
        const #name: PidGains = PidGains {
            kp: #kp,
            ki: #ki,
            kd: #kd,
            integrator_limit: #integrator_limit,
            derivative_filter: #derivative_filter,
            output_limit: #output_limit,
        };
    }
}
