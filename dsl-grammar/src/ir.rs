//! The typed intermediate representation of a checked strategy: plain data, SI units, no behaviour.
//!
//! # What a strategy means
//!
//! A [`Strategy`] is a sampled-data controller for a four in-wheel-motor electric vehicle. Once
//! per control period `dt` it reads one [`Signal`] vector (the sensors: `vx, vy, yaw_rate, beta,
//! beta_dot, ax, ay, delta_f, vx_des` and, per wheel `fl fr rl rr`, `fz, mu, omega, alpha`) and
//! returns four wheel torques plus the intermediates it computed on the way. Everything in the IR
//! is in SI units (m, s, rad, kg, N, N·m, W); the checker converted every literal.
//!
//! The stages run in this fixed order; each may read the sensors and what earlier stages wrote,
//! never what a later stage writes (the checker enforces it, see [`Signal::available_after`]):
//!
//! 1. **Road estimate** — `mu` = [`Strategy::road_mu`] (by default the mean of the wheel μ).
//! 2. **Reference** (paper eqs 4–6) — the linear 2-DOF bicycle model of [`Vehicle`] gives the
//!    steady-state yaw rate γ' and sideslip β' for `vx` and `delta_f`. With cornering stiffnesses
//!    taken *positive* (N/rad per axle) the stability factor is
//!    `A = m (b K_r − a K_f) / (l² K_f K_r)` (positive = understeer), `γ' = vx δ / (l (1 + A vx²))`
//!    and `β' = (b/l) (1 − m a vx² / (l b K_r)) δ / (1 + A vx²)`. The optional limits of
//!    [`Reference`] are expressions (eq 5); the desired values are `min(|x'|, |limit|) · sgn(x')`
//!    (eq 6). A missing limit means no limit. Writes `yaw_rate_des`, `sideslip_des`.
//! 3. **Speed control** — PID on [`Pid::error`] (usually `vx_des - vx`) → `fx_des` (N).
//!    Missing stage: `fx_des = 0`.
//! 4. **Yaw moment control** (eq 7, Tables 1–2) — the correction fuzzy system gives `K`
//!    (missing: `K = 1`); `yaw_rate_nominal = K · yaw_rate` (γ0, eq 7); `yaw_error` = the stage's
//!    error expression; `yaw_error_rate` = its filtered time derivative; the three tuning fuzzy
//!    systems give Δkp, Δki, Δkd and the PID gains are `k = k_base + Δk`; the PID output is
//!    `mz_des` (N·m). Missing stage: `mz_des = 0`.
//! 5. **Torque allocation** (eqs 8–17) — turns `v = [fx_des, mz_des]` into four torques, see
//!    [`Allocation`].
//!
//! # Fuzzy systems
//!
//! A [`FuzzySystem`] is a Mamdani system with one output. Each input is an expression mapped
//! affinely from its physical `range` onto its `universe` and clamped to the universe. Rule
//! firing strength is the AND (min or product) of the input memberships; implication (min or
//! product) shapes the output term; aggregation is max; the defuzzifier is `centroid` (midpoint
//! rule over `resolution` samples of the output universe, `x_i = min + (i + ½)·dx`, as fuzzylite
//! does; its two sums are accumulated in four interleaved partial sums, sample `i` into
//! `i mod 4`, combined as `(s₀ + s₂) + (s₁ + s₃)`, an order every engine shares so that they
//! agree bit for bit) or `weighted_average` (Σ wᵢ cᵢ / Σ wᵢ over the rules' consequent-term centres). The
//! crisp output in the universe is mapped affinely back onto the output's physical `range`. When
//! no rule fires the output is the centre of the output universe mapped to the range.
//!
//! # Expressions
//!
//! [`Expr`] is a side-effect-free tree over `f64`. `let` definitions of the text are inlined by
//! the checker, so the IR holds no names to resolve. Division by zero and the like follow IEEE
//! 754; a non-finite result reaching the allocator triggers the controller's safe fallback.
//!
//! # Identity
//!
//! Schedules and fuzzy systems are referred to by index into [`Strategy::schedules`] and
//! [`Strategy::fuzzy`]; their order is the order of definition in the text.

use serde::{Deserialize, Serialize};

/// A checked strategy, ready for the interpreter or the code generator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Strategy {
    /// The identifier after `strategy`.
    pub name: String,
    /// The quoted description after the name.
    pub description: String,
    /// The vehicle the controller is designed for (its reference model and allocator geometry).
    pub vehicle: Vehicle,
    /// Piecewise-linear schedules, referred to by index from [`Expr::Schedule`].
    pub schedules: Vec<Schedule>,
    /// Fuzzy systems, referred to by index from the stages.
    pub fuzzy: Vec<FuzzySystem>,
    /// The road adhesion estimate `mu`; by default `sum(mu) / 4`.
    pub road_mu: Expr,
    /// Stage 2: desired yaw rate and sideslip.
    pub reference: Reference,
    /// Stage 3: speed control; `None` gives `fx_des = 0`.
    pub speed: Option<Pid>,
    /// Stage 4: yaw moment control; `None` gives `mz_des = 0`.
    pub yaw_moment: Option<YawMoment>,
    /// Stage 5: torque allocation.
    pub allocation: Allocation,
}

/// Vehicle parameters in SI units (paper Table 3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Vehicle {
    /// Total mass m (kg).
    pub mass: f64,
    /// Yaw moment of inertia I_z (kg·m²).
    pub yaw_inertia: f64,
    /// Height of the centre of gravity h_g (m).
    pub cg_height: f64,
    /// Distance from the centre of gravity to the front axle a (m).
    pub cg_to_front: f64,
    /// Distance from the centre of gravity to the rear axle b (m).
    pub cg_to_rear: f64,
    /// Track width (m); eq 8's d is half of it.
    pub track: f64,
    /// Tyre rolling radius R (m).
    pub wheel_radius: f64,
    /// Front axle cornering stiffness K_f, both tyres, positive (N/rad).
    pub cornering_stiffness_front: f64,
    /// Rear axle cornering stiffness K_r, both tyres, positive (N/rad).
    pub cornering_stiffness_rear: f64,
    /// The in-wheel motor envelope, the same for all four wheels.
    pub motor: Motor,
}

impl Vehicle {
    /// The paper's car, Table 3, as `strategies/*.yaw` transcribe it: 1411 kg, I_z 2031.4 kg·m²,
    /// h_g 0.54 m, a 1.04 m, b 1.56 m, track 1.48 m, R 0.3 m, K_f 110 000 and K_r 95 000 N/rad,
    /// motors of 340 N·m, 28 kW and 1200 rpm (the DSL's `rpm` conversion, 2π/60 rad/s each).
    /// The one copy of these numbers for code that builds a strategy or a plant by hand.
    pub fn paper() -> Vehicle {
        Vehicle {
            mass: 1411.0,
            yaw_inertia: 2031.4,
            cg_height: 0.54,
            cg_to_front: 1.04,
            cg_to_rear: 1.56,
            track: 1.48,
            wheel_radius: 0.3,
            cornering_stiffness_front: 110_000.0,
            cornering_stiffness_rear: 95_000.0,
            motor: Motor {
                peak_torque: 340.0,
                peak_power: 28_000.0,
                max_speed: 1200.0 * (2.0 * core::f64::consts::PI / 60.0),
            },
        }
    }
}

/// In-wheel motor envelope: constant torque up to the power limit, then P/ω, none above max speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Motor {
    /// Peak torque T_m (N·m).
    pub peak_torque: f64,
    /// Peak power P_m (W).
    pub peak_power: f64,
    /// Maximum rotor speed (rad/s).
    pub max_speed: f64,
}

/// Reference model limits (eq 5). `None` means the linear 2-DOF value is used unlimited.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// Upper bound on |γ_des| (rad/s).
    pub yaw_rate_limit: Option<Expr>,
    /// Upper bound on |β_des| (rad).
    pub sideslip_limit: Option<Expr>,
}

/// A piecewise-linear function of one argument, clamped at the end breakpoints.
///
/// Each value is a vector of `width` components (width 1 for a scalar schedule, 2 for a diagonal
/// weight such as W_v); [`Expr::Schedule`] picks one component.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Schedule {
    pub name: String,
    pub description: String,
    /// Strictly increasing breakpoints, at least one.
    pub breakpoints: Vec<f64>,
    /// `values[i]` belongs to `breakpoints[i]`; every entry has the same length `width`.
    pub values: Vec<Vec<f64>>,
}

/// A Mamdani fuzzy system with one output, evaluated as described in the module docs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FuzzySystem {
    pub name: String,
    pub description: String,
    pub inputs: Vec<FuzzyInput>,
    pub output: FuzzyOutput,
    /// Every rule; a 7×7 table gives 49. Order: row-major as written in the text.
    pub rules: Vec<Rule>,
    pub and: AndOp,
    pub implication: Implication,
    pub aggregation: Aggregation,
    pub defuzzifier: Defuzzifier,
}

/// One input of a fuzzy system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FuzzyInput {
    pub name: String,
    /// The physical quantity fed to this input.
    pub expr: Expr,
    /// Physical range `[lo, hi]` mapped onto `universe`; equal to `universe` when unscaled.
    pub range: [f64; 2],
    /// Normalised universe `[lo, hi]`, `lo < hi`; mapped inputs are clamped to it.
    pub universe: [f64; 2],
    pub terms: Vec<Term>,
}

/// The output of a fuzzy system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FuzzyOutput {
    pub name: String,
    /// Normalised universe `[lo, hi]` the terms live on.
    pub universe: [f64; 2],
    /// Physical range the defuzzified value is mapped onto; equal to `universe` when unscaled.
    pub range: [f64; 2],
    pub terms: Vec<Term>,
}

/// A linguistic term with its membership function.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Term {
    pub name: String,
    pub membership: Membership,
}

/// Membership functions, all with values in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Membership {
    /// Rises from `a` to a peak at `b`, falls to `c` (`a ≤ b ≤ c`).
    Triangle { a: f64, b: f64, c: f64 },
    /// Rises from `a` to `b`, 1 on `[b, c]`, falls to `d`.
    Trapezoid { a: f64, b: f64, c: f64, d: f64 },
    /// `exp(−(x − mean)² / (2 sigma²))`.
    Gaussian { mean: f64, sigma: f64 },
    /// 1 for `x ≤ a`, falls linearly to 0 at `b` (the left end of a partition).
    ShoulderLeft { a: f64, b: f64 },
    /// 0 for `x ≤ a`, rises linearly to 1 at `b` and stays 1 (the right end of a partition).
    ShoulderRight { a: f64, b: f64 },
}

impl Membership {
    /// The representative value used by the `weighted_average` defuzzifier: the peak of a
    /// triangle, the middle of a trapezoid's plateau, a gaussian's mean, a shoulder's corner.
    pub fn centre(&self) -> f64 {
        match *self {
            Membership::Triangle { b, .. } => b,
            Membership::Trapezoid { b, c, .. } => 0.5 * (b + c),
            Membership::Gaussian { mean, .. } => mean,
            Membership::ShoulderLeft { a, .. } => a,
            Membership::ShoulderRight { b, .. } => b,
        }
    }
}

/// `IF input_0 IS t_0 AND input_1 IS t_1 … THEN output IS consequent`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rule {
    /// One term index per input, in input order.
    pub antecedent: Vec<usize>,
    /// Index into the output's terms.
    pub consequent: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum AndOp {
    Min,
    Product,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Implication {
    Min,
    Product,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Aggregation {
    Max,
}

/// The most samples a centroid may take: the checker refuses a larger `resolution`.
pub const MAX_CENTROID_RESOLUTION: u32 = 100_000;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Defuzzifier {
    /// Midpoint rule over `resolution` samples of the output universe (default 100, 2 to
    /// [`MAX_CENTROID_RESOLUTION`]).
    Centroid { resolution: u32 },
    /// Σ wᵢ cᵢ / Σ wᵢ over fired rules, cᵢ = [`Membership::centre`] of the consequent term.
    WeightedAverage,
}

/// A PID controller with clamped integrator (anti-windup) and a first-order filtered derivative.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pid {
    /// The error the controller drives to zero.
    pub error: Expr,
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    /// |∫e dt| is clamped to this (error units · s); `f64::INFINITY` when unlimited
    /// (`null` in JSON).
    #[serde(with = "unlimited")]
    pub integrator_limit: f64,
    /// Time constant of the derivative filter (s); 0 means the raw backward difference.
    pub derivative_filter: f64,
    /// |output| is clamped to this; `f64::INFINITY` when unlimited (`null` in JSON).
    #[serde(with = "unlimited")]
    pub output_limit: f64,
}

/// Stage 4: yaw moment control, a fuzzy-tuned PID on the yaw-rate error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct YawMoment {
    /// Index of the fuzzy system giving the correction coefficient K; `None` means K = 1.
    pub correction: Option<usize>,
    /// The base PID; its `error` may read `yaw_rate_nominal`, `yaw_rate_des`, `correction`.
    pub pid: Pid,
    /// Indices of the fuzzy systems giving Δkp, Δki, Δkd (physical gain units); `None` = 0.
    pub delta_kp: Option<usize>,
    pub delta_ki: Option<usize>,
    pub delta_kd: Option<usize>,
}

/// Stage 5: how `v = [fx_des, mz_des]` becomes four wheel torques.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Allocation {
    /// `T_i = fx_des · R / 4`, clamped to the motor envelope; ignores `mz_des`.
    Equal,
    /// The weighted optimal allocation of eqs 8–17.
    Optimal(OptimalAllocation),
}

/// min ‖Γu‖² + ξ‖W_v(Bu − v)‖² subject to per-wheel bounds (eqs 14–17).
///
/// `B = (1/R) [[cos δ, cos δ, 1, 1], [−d cos δ + a sin δ, d cos δ + a sin δ, −d, d]]` with
/// `d = track / 2` (eq 8). `Γ = diag(ψᵢ / (μᵢ Fzᵢ R))` (eq 14).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OptimalAllocation {
    /// How the per-wheel weights ψ are chosen.
    pub weights: WorkloadWeights,
    /// Whether Γ divides by μᵢ (eq 14); `false` uses μ = 1, the μ-blind baseline.
    pub friction_in_cost: bool,
    /// Diagonal of W_v: priority of the `[fx_des, mz_des]` residuals (may call schedules).
    pub demand_weight: [Expr; 2],
    /// The allocation weight coefficient ξ (may call schedules).
    pub xi: Expr,
    /// Which per-wheel bounds apply.
    pub bounds: Bounds,
    pub solver: Solver,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum WorkloadWeights {
    /// ψ = 1/4 for every wheel.
    Equal,
    /// ψᵢ = (Ωᵢ + floor) / Σ(Ωⱼ + floor), Ω from the previous step's torques (eqs 12–13);
    /// `floor > 0` keeps 0/0 from happening.
    Workload { floor: f64 },
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    /// The motor envelope: |T| ≤ min(T_peak, P_peak / |ω|), 0 above max speed.
    pub motor: bool,
    /// The friction ellipse |Fx| ≤ √((μFz)² − Fy²) (eq 9), Fy estimated with eq 10.
    pub friction: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Solver {
    /// Härkegård's bounded weighted-least-squares active-set method.
    ActiveSet { max_iterations: u32 },
    /// The same QP through clarabel's interior-point solver (std only), optionally with a total
    /// electric power limit Σ Tᵢ ωᵢ ≤ P (W).
    Clarabel { power_limit: Option<f64> },
}

/// A side-effect-free expression over `f64`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Expr {
    Const(f64),
    /// A scalar sensor or an intermediate written by an earlier stage.
    Signal(Signal),
    /// One wheel's value of a per-wheel signal.
    Wheel(WheelSignal, Wheel),
    /// The sum over the four wheels of a per-wheel signal.
    Sum(WheelSignal),
    /// Component `component` of schedule `schedule` at `arg`.
    Schedule {
        schedule: usize,
        component: usize,
        arg: Box<Expr>,
    },
    Neg(Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    Call(Func, Vec<Expr>),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    /// `x ^ y` = `powf`.
    Pow,
}

/// Built-in functions; the checker fixes their arity (see [`Func::arity`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Func {
    Min,
    Max,
    Abs,
    /// −1, 0 or 1 (0 at 0, unlike `f64::signum`).
    Sgn,
    Sqrt,
    Atan,
    Atan2,
    Sin,
    Cos,
    Tan,
    Exp,
    /// `clamp(x, lo, hi)`.
    Clamp,
}

impl Func {
    /// Number of arguments the function takes.
    pub fn arity(self) -> usize {
        match self {
            Func::Min | Func::Max | Func::Atan2 => 2,
            Func::Clamp => 3,
            _ => 1,
        }
    }
}

/// Scalar signals: sensors first, then intermediates in the order the stages write them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Signal {
    /// Longitudinal velocity V_x (m/s).
    Vx,
    /// Lateral velocity V_y (m/s).
    Vy,
    /// Yaw rate γ (rad/s).
    YawRate,
    /// Sideslip angle β (rad).
    Beta,
    /// Sideslip rate β̇ (rad/s).
    BetaDot,
    /// Longitudinal acceleration (m/s²).
    Ax,
    /// Lateral acceleration (m/s²).
    Ay,
    /// Front-wheel steering angle δ_f (rad).
    DeltaF,
    /// Driver's speed demand (m/s).
    VxDes,
    /// Road adhesion estimate μ (stage 1).
    Mu,
    /// Desired yaw rate γ_des (stage 2, eq 6).
    YawRateDes,
    /// Desired sideslip β_des (stage 2, eq 6).
    SideslipDes,
    /// Traction force demand F_x,des (stage 3).
    FxDes,
    /// Correction coefficient K (stage 4, eq 7).
    Correction,
    /// Nominal yaw rate γ0 = K γ (stage 4, eq 7).
    YawRateNominal,
    /// Yaw-rate control error e (stage 4).
    YawError,
    /// Filtered rate of the yaw-rate control error ec (stage 4).
    YawErrorRate,
}

impl Signal {
    /// Every signal, in stage order.
    pub const ALL: [Signal; 17] = [
        Signal::Vx,
        Signal::Vy,
        Signal::YawRate,
        Signal::Beta,
        Signal::BetaDot,
        Signal::Ax,
        Signal::Ay,
        Signal::DeltaF,
        Signal::VxDes,
        Signal::Mu,
        Signal::YawRateDes,
        Signal::SideslipDes,
        Signal::FxDes,
        Signal::Correction,
        Signal::YawRateNominal,
        Signal::YawError,
        Signal::YawErrorRate,
    ];

    /// The name used in `.yaw` text.
    pub fn name(self) -> &'static str {
        match self {
            Signal::Vx => "vx",
            Signal::Vy => "vy",
            Signal::YawRate => "yaw_rate",
            Signal::Beta => "beta",
            Signal::BetaDot => "beta_dot",
            Signal::Ax => "ax",
            Signal::Ay => "ay",
            Signal::DeltaF => "delta_f",
            Signal::VxDes => "vx_des",
            Signal::Mu => "mu",
            Signal::YawRateDes => "yaw_rate_des",
            Signal::SideslipDes => "sideslip_des",
            Signal::FxDes => "fx_des",
            Signal::Correction => "K",
            Signal::YawRateNominal => "yaw_rate_nominal",
            Signal::YawError => "yaw_error",
            Signal::YawErrorRate => "yaw_error_rate",
        }
    }

    /// The stage (1–4, see the module docs) after which the signal has a value; sensors are 0.
    /// An expression evaluated in stage `n` may read a signal only if `available_after < n`,
    /// except inside stage 4, where `K` is written before the yaw error is evaluated and the yaw
    /// error (and its rate) before the tuning fuzzy systems are.
    pub fn available_after(self) -> u8 {
        match self {
            Signal::Mu => 1,
            Signal::YawRateDes | Signal::SideslipDes => 2,
            Signal::FxDes => 3,
            Signal::Correction
            | Signal::YawRateNominal
            | Signal::YawError
            | Signal::YawErrorRate => 4,
            _ => 0,
        }
    }
}

/// Per-wheel sensor signals.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum WheelSignal {
    /// Vertical load F_z (N).
    Fz,
    /// Adhesion coefficient μ under the wheel.
    Mu,
    /// Wheel spin ω (rad/s).
    Omega,
    /// Tyre slip angle α (rad).
    Alpha,
}

impl WheelSignal {
    pub fn name(self) -> &'static str {
        match self {
            WheelSignal::Fz => "fz",
            WheelSignal::Mu => "mu",
            WheelSignal::Omega => "omega",
            WheelSignal::Alpha => "alpha",
        }
    }
}

/// Wheel positions, in the order of every `[f64; 4]`: front-left, front-right, rear-left,
/// rear-right.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Wheel {
    Fl,
    Fr,
    Rl,
    Rr,
}

impl Wheel {
    pub const ALL: [Wheel; 4] = [Wheel::Fl, Wheel::Fr, Wheel::Rl, Wheel::Rr];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        match self {
            Wheel::Fl => "fl",
            Wheel::Fr => "fr",
            Wheel::Rl => "rl",
            Wheel::Rr => "rr",
        }
    }
}

/// Serde for limits where `f64::INFINITY` means "no limit": JSON has no infinity, so it is
/// written as `null` and `null` is read back as infinity.
mod unlimited {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(limit: &f64, serializer: S) -> Result<S::Ok, S::Error> {
        if limit.is_infinite() && *limit > 0.0 {
            serializer.serialize_none()
        } else {
            serializer.serialize_some(limit)
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(deserializer)?.unwrap_or(f64::INFINITY))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The weighted average's representative value of each shape, as the doc comment gives it.
    #[test]
    fn each_shape_has_its_documented_centre() {
        let cases = [
            (
                Membership::Triangle {
                    a: -1.0,
                    b: 0.25,
                    c: 2.0,
                },
                0.25,
            ),
            (
                Membership::Trapezoid {
                    a: -1.0,
                    b: -1.0,
                    c: -0.5,
                    d: 0.0,
                },
                -0.75,
            ),
            (
                Membership::Gaussian {
                    mean: 0.3,
                    sigma: 1.0,
                },
                0.3,
            ),
            (Membership::ShoulderLeft { a: -2.0, b: -1.0 }, -2.0),
            (Membership::ShoulderRight { a: 1.0, b: 2.0 }, 2.0),
        ];
        for (shape, centre) in cases {
            assert_eq!(shape.centre(), centre, "{shape:?}");
        }
    }

    #[test]
    fn unlimited_pid_limits_round_trip_through_json() {
        let pid = Pid {
            error: Expr::Signal(Signal::Vx),
            kp: 1.0,
            ki: 0.0,
            kd: 0.0,
            integrator_limit: f64::INFINITY,
            derivative_filter: 0.0,
            output_limit: 4500.0,
        };
        let json = serde_json::to_string(&pid).expect("serialises");
        assert!(json.contains("\"integrator_limit\":null"), "{json}");
        let back: Pid = serde_json::from_str(&json).expect("deserialises");
        assert_eq!(back, pid);
    }
}
