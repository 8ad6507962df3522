//! The IR interpreter: runs any checked strategy as a [`crate::Controller`]; defines the semantics.
//!
//! Generated controllers must give the same numbers bit for bit, so this module is also the
//! recipe they follow. Every arithmetic step lives in a `no_std` kernel ([`crate::kernels`],
//! [`crate::allocation`]); what is here is the order of the calls and the bookkeeping.
//!
//! # One control period ([`Interpreter::step`])
//!
//! Signals live in one slot per [`Signal`] (sensors, then intermediates). Expressions are
//! evaluated as trees over `f64` with the [`crate::kernels::math`] functions, `+ − × ÷` as
//! plain operators and `^` as [`crate::kernels::math::pow`]; `sum(x)` adds the wheels left to
//! right (`((fl + fr) + rl) + rr`).
//!
//! 1. **Road estimate**: `mu = road_mu`.
//! 2. **Reference**: each present limit is evaluated (a missing one is `+∞`), then
//!    [`crate::kernels::reference::desired`] gives `yaw_rate_des`, `sideslip_des`.
//! 3. **Speed**: `fx_des = Pid::step(gains, error, dt)`; no stage: `fx_des = 0`.
//! 4. **Yaw moment**: `K` = the correction system (or 1); `yaw_rate_nominal = K · yaw_rate`;
//!    `yaw_error` = the error expression; `yaw_error_rate = DerivativeFilter::update(yaw_error,
//!    dt, derivative_filter)`; Δkp, Δki, Δkd from their systems (or 0), in that order;
//!    `(kp, ki, kd) = tuned_gains(...)`; `integral = Integrator::update(yaw_error, dt,
//!    integrator_limit)`; `mz_des = pid_output(...)`. No stage: `K = 1`,
//!    `yaw_rate_nominal = yaw_rate`, `yaw_error = yaw_error_rate = 0`, `mz_des = 0`.
//!    A fuzzy system's inputs are evaluated in input order, then [`fuzzy::evaluate`].
//! 5. **Allocation**: `Equal` → [`allocation::equal_split`]. `Optimal` → `B =`
//!    [`allocation::effectiveness`]`(δ_f)`, bounds from [`allocation::wheel_bounds`], ψ from
//!    [`allocation::workload_weights`] on the previous period's torques, Γ from
//!    [`allocation::cost_weights`], `W_v` (both entries, in order) and ξ evaluated, then
//!    [`allocation::try_solve_active_set`] (warm-started) or [`allocation::clarabel::solve`]
//!    (which allocates: the std reference path, not the ECU path); either refuses a problem
//!    that is not well formed. `allocation_residual = ‖B u − v‖`
//!    with `v = [fx_des, mz_des]`.
//!
//! # Safe fallback
//!
//! The step is *good* when `dt` is finite and positive, every sensor is finite, every signal and
//! `mz_des` are finite, the solver accepts the allocation problem (it is well formed), and the
//! torques are finite. Otherwise the command is the fallback: torques
//! [`allocation::fallback_torques`]`(fx_des)`, the equal split of `fx_des` (0 if not finite)
//! within each wheel's motor envelope and, when the strategy uses it, friction bound (zero on a
//! wheel whose inputs are not finite), `mz_des = 0`, `allocation_residual = 0`, `fallback = true`, the
//! other intermediates as computed. Only a good step updates the controller state (PID
//! integrators and filters, previous torques, active-set warm start); a fallback step leaves
//! it as it was.
//!
//! # The μ seam
//!
//! The controller reads the adhesion under each wheel from [`Sensors::mu`]; the simulator puts
//! the true value there: an ideal estimator, as the paper assumes its second-order observer
//! \[17\] to be. A real estimator plugs in upstream of [`Controller::step`] by filling
//! `Sensors::mu` (see [`MuSource`] and [`Interpreter::with_mu_source`]), nothing inside the
//! strategy changes.
//!
//! # Allocation
//!
//! [`Interpreter::new`] sizes every buffer; [`Interpreter::step`] allocates nothing (with the
//! active-set solver) and never panics.

use yawc_dsl::ir::{
    self, Allocation, BinOp, Expr, Func, Signal, Solver, Strategy, WheelSignal, WorkloadWeights,
};

use crate::allocation::{
    self, clarabel, ActiveSetState, BoundsConfig, Geometry, MotorEnvelope, Problem, Weights,
    WheelInputs,
};
use crate::kernels::fuzzy::{self, FuzzySystem, MembershipFn, Scaling};
use crate::kernels::pid::{self, DerivativeFilter, Integrator, Pid, PidGains};
use crate::kernels::reference::{self, BicycleParams};
use crate::kernels::{math, schedule};
use crate::{Command, Controller, Sensors};

/// Where the per-wheel adhesion comes from: the seam where a real μ estimator plugs in.
pub trait MuSource {
    /// The adhesion under each wheel for this step, given the raw sensors.
    fn estimate(&mut self, sensors: &Sensors) -> [f64; 4];
    /// Forget internal state.
    fn reset(&mut self) {}
}

/// The ideal estimator: passes `Sensors::mu` (the simulator's true μ) through.
#[derive(Clone, Copy, Debug, Default)]
pub struct IdealMu;

impl MuSource for IdealMu {
    fn estimate(&mut self, sensors: &Sensors) -> [f64; 4] {
        sensors.mu
    }
}

/// A fuzzy system's tables, owned, in the flat layout of [`FuzzySystem`].
#[derive(Clone, Debug)]
struct FuzzyTables {
    input_exprs: Vec<Expr>,
    inputs: Vec<Scaling>,
    input_terms: Vec<MembershipFn>,
    output: Scaling,
    output_terms: Vec<MembershipFn>,
    antecedents: Vec<u16>,
    consequents: Vec<u16>,
    and: fuzzy::AndOp,
    implication: fuzzy::Implication,
    defuzzifier: fuzzy::Defuzzifier,
}

impl FuzzyTables {
    fn new(system: &ir::FuzzySystem) -> Self {
        let mut input_terms = Vec::new();
        let mut offsets = Vec::new();
        for input in &system.inputs {
            offsets.push(input_terms.len());
            input_terms.extend(input.terms.iter().map(|t| membership(&t.membership)));
        }
        let mut antecedents = Vec::with_capacity(system.rules.len() * system.inputs.len());
        for rule in &system.rules {
            for (k, &offset) in offsets.iter().enumerate() {
                let term = rule.antecedent.get(k).map_or(usize::MAX, |&t| {
                    let within = system.inputs[k].terms.len();
                    if t < within {
                        offset + t
                    } else {
                        usize::MAX
                    }
                });
                antecedents.push(index(term));
            }
        }
        FuzzyTables {
            input_exprs: system.inputs.iter().map(|i| i.expr.clone()).collect(),
            inputs: system
                .inputs
                .iter()
                .map(|i| Scaling {
                    range: i.range,
                    universe: i.universe,
                })
                .collect(),
            input_terms,
            output: Scaling {
                range: system.output.range,
                universe: system.output.universe,
            },
            output_terms: system
                .output
                .terms
                .iter()
                .map(|t| membership(&t.membership))
                .collect(),
            antecedents,
            consequents: system.rules.iter().map(|r| index(r.consequent)).collect(),
            and: match system.and {
                ir::AndOp::Min => fuzzy::AndOp::Min,
                ir::AndOp::Product => fuzzy::AndOp::Product,
            },
            implication: match system.implication {
                ir::Implication::Min => fuzzy::Implication::Min,
                ir::Implication::Product => fuzzy::Implication::Product,
            },
            defuzzifier: match system.defuzzifier {
                ir::Defuzzifier::Centroid { resolution } => {
                    fuzzy::Defuzzifier::Centroid { resolution }
                }
                ir::Defuzzifier::WeightedAverage => fuzzy::Defuzzifier::WeightedAverage,
            },
        }
    }

    fn view(&self) -> FuzzySystem<'_> {
        FuzzySystem {
            inputs: &self.inputs,
            input_terms: &self.input_terms,
            output: self.output,
            output_terms: &self.output_terms,
            antecedents: &self.antecedents,
            consequents: &self.consequents,
            and: self.and,
            implication: self.implication,
            defuzzifier: self.defuzzifier,
        }
    }
}

/// A term index as the kernels store it; out of range saturates (and then matches nothing).
fn index(i: usize) -> u16 {
    u16::try_from(i).unwrap_or(u16::MAX)
}

/// The kernel mirror of an IR membership function.
pub fn membership(m: &ir::Membership) -> MembershipFn {
    match *m {
        ir::Membership::Triangle { a, b, c } => MembershipFn::Triangle { a, b, c },
        ir::Membership::Trapezoid { a, b, c, d } => MembershipFn::Trapezoid { a, b, c, d },
        ir::Membership::Gaussian { mean, sigma } => MembershipFn::Gaussian { mean, sigma },
        ir::Membership::ShoulderLeft { a, b } => MembershipFn::ShoulderLeft { a, b },
        ir::Membership::ShoulderRight { a, b } => MembershipFn::ShoulderRight { a, b },
    }
}

/// A schedule's values flattened row-major.
#[derive(Clone, Debug)]
struct ScheduleTables {
    breakpoints: Vec<f64>,
    values: Vec<f64>,
    width: usize,
}

impl ScheduleTables {
    fn new(s: &ir::Schedule) -> Self {
        let width = s.values.first().map_or(0, Vec::len);
        let mut values = Vec::with_capacity(width * s.values.len());
        for row in &s.values {
            for k in 0..width {
                values.push(row.get(k).copied().unwrap_or(f64::NAN));
            }
        }
        ScheduleTables {
            breakpoints: s.breakpoints.clone(),
            values,
            width,
        }
    }
}

/// The PID gains of an IR stage.
pub fn gains(p: &ir::Pid) -> PidGains {
    PidGains {
        kp: p.kp,
        ki: p.ki,
        kd: p.kd,
        integrator_limit: p.integrator_limit,
        derivative_filter: p.derivative_filter,
        output_limit: p.output_limit,
    }
}

/// Everything a step may change; copied at the start of a step, committed only if it is good.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct State {
    speed: Pid,
    yaw_derivative: DerivativeFilter,
    yaw_integrator: Integrator,
    previous_torque: [f64; 4],
    warm_start: ActiveSetState,
}

/// The values read by expressions: one slot per [`Signal`], plus the wheel sensors.
struct Env<'a> {
    signals: &'a Signals,
    sensors: &'a Sensors,
    wheel_mu: &'a [f64; 4],
    schedules: &'a [ScheduleTables],
}

impl Env<'_> {
    fn wheel(&self, signal: WheelSignal) -> &[f64; 4] {
        match signal {
            WheelSignal::Fz => &self.sensors.fz,
            WheelSignal::Mu => self.wheel_mu,
            WheelSignal::Omega => &self.sensors.omega,
            WheelSignal::Alpha => &self.sensors.alpha,
        }
    }

    fn eval(&self, expr: &Expr) -> f64 {
        match expr {
            Expr::Const(x) => *x,
            Expr::Signal(s) => self.signals[*s as usize],
            Expr::Wheel(s, w) => self.wheel(*s)[w.index()],
            Expr::Sum(s) => {
                let v = self.wheel(*s);
                ((v[0] + v[1]) + v[2]) + v[3]
            }
            Expr::Schedule {
                schedule,
                component,
                arg,
            } => {
                let x = self.eval(arg);
                match self.schedules.get(*schedule) {
                    Some(t) => schedule::Schedule {
                        breakpoints: &t.breakpoints,
                        values: &t.values,
                        width: t.width,
                    }
                    .eval(*component, x),
                    None => f64::NAN,
                }
            }
            Expr::Neg(e) => -self.eval(e),
            Expr::Binary(op, a, b) => {
                let (a, b) = (self.eval(a), self.eval(b));
                match op {
                    BinOp::Add => a + b,
                    BinOp::Sub => a - b,
                    BinOp::Mul => a * b,
                    BinOp::Div => a / b,
                    BinOp::Pow => math::pow(a, b),
                }
            }
            Expr::Call(f, args) => {
                let arg = |i: usize| args.get(i).map_or(f64::NAN, |e| self.eval(e));
                match f {
                    Func::Min => math::min(arg(0), arg(1)),
                    Func::Max => math::max(arg(0), arg(1)),
                    Func::Abs => math::abs(arg(0)),
                    Func::Sgn => math::sgn(arg(0)),
                    Func::Sqrt => math::sqrt(arg(0)),
                    Func::Atan => math::atan(arg(0)),
                    Func::Atan2 => math::atan2(arg(0), arg(1)),
                    Func::Sin => math::sin(arg(0)),
                    Func::Cos => math::cos(arg(0)),
                    Func::Tan => math::tan(arg(0)),
                    Func::Exp => math::exp(arg(0)),
                    Func::Clamp => math::clamp(arg(0), arg(1), arg(2)),
                }
            }
        }
    }
}

/// The immutable part of an interpreter: the strategy and its tables in kernel form.
struct Model {
    strategy: Strategy,
    bicycle: BicycleParams,
    geometry: Geometry,
    bounds: BoundsConfig,
    fuzzy: Vec<FuzzyTables>,
    schedules: Vec<ScheduleTables>,
}

/// Buffers sized once in [`Interpreter::new`].
struct Scratch {
    /// Per-output-term activation, sized for the largest system.
    activation: Vec<f64>,
    /// Physical inputs of one fuzzy system, sized for the largest system.
    fuzzy_inputs: Vec<f64>,
}

/// Runs a checked [`Strategy`] as a [`Controller`].
pub struct Interpreter {
    model: Model,
    scratch: Scratch,
    state: State,
    mu_source: Box<dyn MuSource + Send>,
}

impl Interpreter {
    /// Prepares `strategy` for stepping; sizes every buffer so [`Controller::step`] allocates
    /// nothing.
    pub fn new(strategy: &Strategy) -> Self {
        let v = &strategy.vehicle;
        let fuzzy: Vec<FuzzyTables> = strategy.fuzzy.iter().map(FuzzyTables::new).collect();
        let max_terms = fuzzy
            .iter()
            .map(|f| f.output_terms.len())
            .max()
            .unwrap_or(0);
        let max_inputs = fuzzy.iter().map(|f| f.inputs.len()).max().unwrap_or(0);
        let (motor_bound, friction_bound) = match &strategy.allocation {
            Allocation::Optimal(o) => (o.bounds.motor, o.bounds.friction),
            Allocation::Equal => (true, false),
        };
        let model = Model {
            bicycle: BicycleParams::from(v),
            geometry: Geometry {
                cg_to_front: v.cg_to_front,
                half_track: v.track / 2.0,
                wheel_radius: v.wheel_radius,
            },
            bounds: BoundsConfig {
                motor: motor_envelope(&v.motor),
                motor_bound,
                friction_bound,
                tyre_stiffness: [
                    v.cornering_stiffness_front / 2.0,
                    v.cornering_stiffness_front / 2.0,
                    v.cornering_stiffness_rear / 2.0,
                    v.cornering_stiffness_rear / 2.0,
                ],
                wheel_radius: v.wheel_radius,
            },
            schedules: strategy.schedules.iter().map(ScheduleTables::new).collect(),
            fuzzy,
            strategy: strategy.clone(),
        };
        Interpreter {
            model,
            scratch: Scratch {
                activation: vec![0.0; max_terms],
                fuzzy_inputs: vec![0.0; max_inputs],
            },
            state: State::default(),
            mu_source: Box::new(IdealMu),
        }
    }

    /// Replaces the ideal μ estimator (the default) with `source`.
    pub fn with_mu_source(mut self, source: Box<dyn MuSource + Send>) -> Self {
        self.mu_source = source;
        self
    }

    /// The strategy this interpreter runs.
    pub fn strategy(&self) -> &Strategy {
        &self.model.strategy
    }

    /// Evaluates fuzzy system `index` on explicit physical inputs, in input order (for
    /// `yawc eval`); `None` if there is no such system or the number of inputs differs.
    pub fn evaluate_fuzzy(&mut self, index: usize, inputs: &[f64]) -> Option<f64> {
        let tables = self.model.fuzzy.get(index)?;
        if inputs.len() != tables.inputs.len() {
            return None;
        }
        Some(fuzzy::evaluate(
            &tables.view(),
            inputs,
            &mut self.scratch.activation,
        ))
    }
}

/// The kernel mirror of the IR motor envelope.
pub fn motor_envelope(m: &ir::Motor) -> MotorEnvelope {
    MotorEnvelope {
        peak_torque: m.peak_torque,
        peak_power: m.peak_power,
        max_speed: m.max_speed,
    }
}

fn sensors_finite(s: &Sensors) -> bool {
    let scalars = [
        s.vx, s.vy, s.yaw_rate, s.beta, s.beta_dot, s.ax, s.ay, s.delta_f, s.vx_des,
    ];
    scalars.iter().all(|x| x.is_finite())
        && [s.fz, s.mu, s.omega, s.alpha]
            .iter()
            .all(|w| w.iter().all(|x| x.is_finite()))
}

type Signals = [f64; Signal::ALL.len()];

impl Controller for Interpreter {
    fn reset(&mut self) {
        self.state = State::default();
        self.mu_source.reset();
    }

    fn step(&mut self, sensors: &Sensors, dt: f64) -> Command {
        let wheel_mu = self.mu_source.estimate(sensors);
        let model = &self.model;
        let scratch = &mut self.scratch;
        let strategy = &model.strategy;
        let mut state = self.state;
        let mut signals: Signals = [0.0; Signal::ALL.len()];
        signals[Signal::Vx as usize] = sensors.vx;
        signals[Signal::Vy as usize] = sensors.vy;
        signals[Signal::YawRate as usize] = sensors.yaw_rate;
        signals[Signal::Beta as usize] = sensors.beta;
        signals[Signal::BetaDot as usize] = sensors.beta_dot;
        signals[Signal::Ax as usize] = sensors.ax;
        signals[Signal::Ay as usize] = sensors.ay;
        signals[Signal::DeltaF as usize] = sensors.delta_f;
        signals[Signal::VxDes as usize] = sensors.vx_des;
        let mut good = dt.is_finite()
            && dt > 0.0
            && sensors_finite(sensors)
            && wheel_mu.iter().all(|m| m.is_finite());

        // Stage 1: road estimate.
        let mu = model
            .env(&signals, sensors, &wheel_mu)
            .eval(&strategy.road_mu);
        signals[Signal::Mu as usize] = mu;

        // Stage 2: reference (eqs 4–6).
        let (yaw_rate_des, sideslip_des) = {
            let env = model.env(&signals, sensors, &wheel_mu);
            let yaw_limit = strategy
                .reference
                .yaw_rate_limit
                .as_ref()
                .map_or(f64::INFINITY, |e| env.eval(e));
            let sideslip_limit = strategy
                .reference
                .sideslip_limit
                .as_ref()
                .map_or(f64::INFINITY, |e| env.eval(e));
            reference::desired(
                &model.bicycle,
                sensors.vx,
                sensors.delta_f,
                yaw_limit,
                sideslip_limit,
            )
        };
        signals[Signal::YawRateDes as usize] = yaw_rate_des;
        signals[Signal::SideslipDes as usize] = sideslip_des;

        // Stage 3: speed control.
        let fx_des = match &strategy.speed {
            Some(p) => {
                let error = model.env(&signals, sensors, &wheel_mu).eval(&p.error);
                state.speed.step(&gains(p), error, dt)
            }
            None => 0.0,
        };
        signals[Signal::FxDes as usize] = fx_des;

        // Stage 4: yaw moment control (eq 7, Tables 1–2).
        let mz_des = match &strategy.yaw_moment {
            Some(ym) => model.yaw_moment(
                ym,
                scratch,
                &mut signals,
                &mut state,
                sensors,
                &wheel_mu,
                dt,
            ),
            None => {
                signals[Signal::Correction as usize] = 1.0;
                signals[Signal::YawRateNominal as usize] = sensors.yaw_rate;
                0.0
            }
        };
        good = good && signals.iter().all(|x| x.is_finite()) && mz_des.is_finite();

        let mut command = Command {
            torque: [0.0; 4],
            mu,
            yaw_rate_des,
            sideslip_des,
            correction: signals[Signal::Correction as usize],
            fx_des,
            mz_des,
            allocation_residual: 0.0,
            fallback: false,
        };

        // Stage 5: torque allocation (eqs 8–17).
        if good {
            let wheels = WheelInputs {
                fz: sensors.fz,
                mu: wheel_mu,
                omega: sensors.omega,
                alpha: sensors.alpha,
            };
            match model.allocate(&signals, &mut state, sensors, &wheels, fx_des, mz_des) {
                Some((torque, residual)) => {
                    command.torque = torque;
                    command.allocation_residual = residual;
                    state.previous_torque = torque;
                }
                None => good = false,
            }
        }

        if good {
            self.state = state;
        } else {
            let wheels = WheelInputs {
                fz: sensors.fz,
                mu: wheel_mu,
                omega: sensors.omega,
                alpha: sensors.alpha,
            };
            command.torque = allocation::fallback_torques(fx_des, &model.bounds, &wheels);
            command.mz_des = 0.0;
            command.allocation_residual = 0.0;
            command.fallback = true;
        }
        command
    }
}

impl Model {
    fn env<'a>(
        &'a self,
        signals: &'a Signals,
        sensors: &'a Sensors,
        wheel_mu: &'a [f64; 4],
    ) -> Env<'a> {
        Env {
            signals,
            sensors,
            wheel_mu,
            schedules: &self.schedules,
        }
    }

    /// Fuzzy system `index` with its inputs evaluated (in input order) from the current signals.
    fn fuzzy_output(&self, index: usize, scratch: &mut Scratch, env: &Env<'_>) -> f64 {
        let Some(tables) = self.fuzzy.get(index) else {
            return f64::NAN;
        };
        for (slot, expr) in scratch.fuzzy_inputs.iter_mut().zip(&tables.input_exprs) {
            *slot = env.eval(expr);
        }
        let n = tables.input_exprs.len().min(scratch.fuzzy_inputs.len());
        fuzzy::evaluate(
            &tables.view(),
            &scratch.fuzzy_inputs[..n],
            &mut scratch.activation,
        )
    }

    /// Stage 4; writes K, γ0, e, ec into `signals` and returns `mz_des`.
    #[allow(clippy::too_many_arguments)]
    fn yaw_moment(
        &self,
        ym: &ir::YawMoment,
        scratch: &mut Scratch,
        signals: &mut Signals,
        state: &mut State,
        sensors: &Sensors,
        wheel_mu: &[f64; 4],
        dt: f64,
    ) -> f64 {
        let correction = match ym.correction {
            Some(i) => self.fuzzy_output(i, scratch, &self.env(signals, sensors, wheel_mu)),
            None => 1.0,
        };
        signals[Signal::Correction as usize] = correction;
        signals[Signal::YawRateNominal as usize] = correction * sensors.yaw_rate;
        let error = self.env(signals, sensors, wheel_mu).eval(&ym.pid.error);
        signals[Signal::YawError as usize] = error;
        let base = gains(&ym.pid);
        let rate = state
            .yaw_derivative
            .update(error, dt, base.derivative_filter);
        signals[Signal::YawErrorRate as usize] = rate;
        let mut delta = [0.0; 3];
        for (slot, system) in delta
            .iter_mut()
            .zip([ym.delta_kp, ym.delta_ki, ym.delta_kd])
        {
            if let Some(i) = system {
                *slot = self.fuzzy_output(i, scratch, &self.env(signals, sensors, wheel_mu));
            }
        }
        let (kp, ki, kd) = pid::tuned_gains(&base, delta[0], delta[1], delta[2]);
        let integral = state
            .yaw_integrator
            .update(error, dt, base.integrator_limit);
        pid::pid_output(kp, ki, kd, error, integral, rate, base.output_limit)
    }

    /// Stage 5; `None` when the problem is ill formed or the solver fails.
    fn allocate(
        &self,
        signals: &Signals,
        state: &mut State,
        sensors: &Sensors,
        wheels: &WheelInputs,
        fx_des: f64,
        mz_des: f64,
    ) -> Option<([f64; 4], f64)> {
        let effectiveness = allocation::effectiveness(&self.geometry, sensors.delta_f);
        let radius = self.geometry.wheel_radius;
        let torque = match &self.strategy.allocation {
            Allocation::Equal => {
                allocation::equal_split(fx_des, &self.bounds.motor, &sensors.omega, radius)
            }
            Allocation::Optimal(o) => {
                let env = self.env(signals, sensors, &wheels.mu);
                let (lower, upper) = allocation::wheel_bounds(&self.bounds, wheels);
                let weights = match o.weights {
                    WorkloadWeights::Equal => Weights::Equal,
                    WorkloadWeights::Workload { floor } => Weights::Workload { floor },
                };
                let psi =
                    allocation::workload_weights(weights, &state.previous_torque, wheels, radius);
                let cost = allocation::cost_weights(&psi, wheels, radius, o.friction_in_cost);
                let demand_weight = [env.eval(&o.demand_weight[0]), env.eval(&o.demand_weight[1])];
                let xi = env.eval(&o.xi);
                let problem = Problem {
                    effectiveness,
                    demand: [fx_des, mz_des],
                    cost,
                    demand_weight,
                    xi,
                    lower,
                    upper,
                };
                match o.solver {
                    Solver::ActiveSet { max_iterations } => {
                        allocation::try_solve_active_set(
                            &problem,
                            &mut state.warm_start,
                            max_iterations,
                        )?
                        .torque
                    }
                    Solver::Clarabel { power_limit } => {
                        let power = power_limit.map(|limit| clarabel::PowerLimit {
                            limit,
                            omega: sensors.omega,
                        });
                        clarabel::solve(&problem, power.as_ref()).ok()?
                    }
                }
            }
        };
        if !torque.iter().all(|t| t.is_finite()) {
            return None;
        }
        Some((
            torque,
            allocation::demand_residual(&effectiveness, &[fx_des, mz_des], &torque),
        ))
    }
}
