//! `no_std` control kernels shared by the interpreter and by generated controllers.
//!
//! Every kernel is a pure function or a small `Copy` state machine over `f64`: no allocation,
//! no panics, bounded loops. The interpreter and generated code call the same kernels in the
//! same order, which is what makes their outputs bit-identical. Data types are const-
//! constructible (plain fields, `&'static` slices), so generated code bakes them in as `const`.
//!
//! # Kernel API overview (what generated code targets)
//!
//! | stage (ir.rs) | kernel |
//! | --- | --- |
//! | expressions | [`math`]: `min`, `max`, `abs`, `sgn`, `clamp`, `pow` and friends, NaN-propagating; `+ − × ÷` are plain `f64` operators |
//! | schedules | [`schedule::Schedule`] `{ breakpoints, values (row-major), width }`, `.eval(component, x)` |
//! | 2 reference | [`reference::BicycleParams::steady_state`] then [`reference::limited`] per output (eq 6) — [`reference::desired`] does both |
//! | 3 speed PID | [`pid::Pid`] state + [`pid::PidGains`], `Pid::step(&gains, error, dt)` |
//! | 4 fuzzy | [`fuzzy::FuzzySystem`] (flat slices of [`fuzzy::MembershipFn`], [`fuzzy::Scaling`], `u16` rule indices), [`fuzzy::evaluate`]`(&system, &inputs, &mut activation)` |
//! | 4 fuzzy-PID | [`pid::DerivativeFilter::update`] → Δk systems → [`pid::tuned_gains`] → [`pid::Integrator::update`] → [`pid::pid_output`] |
//! | 5 allocation | [`crate::allocation`]: [`crate::allocation::effectiveness`], [`crate::allocation::wheel_bounds`], [`crate::allocation::workload_weights`], [`crate::allocation::cost_weights`], [`crate::allocation::solve_active_set`] with [`crate::allocation::ActiveSetState`]; [`crate::allocation::equal_split`] for `Equal`; [`crate::allocation::fallback_torques`] for the safe fallback |
//!
//! The stage order, the fallback rule and the state update rule are those of
//! `yawc_runtime::interp` (its module docs are the step-by-step recipe generated code follows).

pub mod fuzzy;
pub mod math;
pub mod pid;
pub mod reference;
pub mod schedule;
