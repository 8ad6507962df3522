//! The paper's comparison as a Markdown report: every strategy on every scenario, ablation, sensitivity.
//!
//! [`write_report`] runs each strategy on the paper's manoeuvres and writes `report.md`,
//! `report.json` and the SVG plots of the paper's Figs 5 and 7 into one directory. A run whose
//! strategy equals an [`Entry`] with a compiled controller uses that generated controller;
//! every other run, the [`Interpreter`] (the two are bit-identical). Every number in the
//! report is measured in that run; the text around the tables states which strategy is better
//! only by comparing those numbers.
//!
//! Strategies are graded against two references computed from the plant's own parameters (see
//! [`crate::sim::metrics`]): the paper's μ-limited 2-DOF values (eqs 4–6 with the true μ) and the
//! driver's intent (the unlimited 2-DOF values). A strategy that uses the μ-limited reference
//! internally (the adaptive one) is favoured by the first, so both are always shown.
//!
//! The sensitivity part varies parameters of the checked IR (speeds and μ of the scenario, the
//! range of the correction coefficient K, the shared yaw-moment gains, and ordinary control's
//! fixed design μ), and the driver ([`PreviewAxis`]), to show that a comparison is not one tuned
//! point. It never tunes: the strategies themselves are only ever changed as text.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use yawc_dsl::ir::{self, BinOp, Expr, Func, Signal, Strategy, WheelSignal};

use crate::interp::Interpreter;
use crate::sim::{self, Metrics, Overrides, PreviewAxis, Run, Scenario};
use crate::Controller;

/// The scenarios of the report, in the order they appear.
pub const SCENARIOS: [&str; 4] = ["dlc-mu-split", "dlc-joint", "split-mu-braking", "dlc-dry"];

/// The scenarios the ablation and the gain sensitivity are run on.
pub const ABLATION_SCENARIOS: [&str; 3] = ["dlc-mu-split", "dlc-joint", "split-mu-braking"];

/// Speeds (km/h) of the speed sensitivity on `dlc-mu-split`.
pub const SENSITIVITY_SPEEDS_KMH: [f64; 4] = [50.0, 60.0, 70.0, 80.0];

/// Low-side adhesion coefficients of the μ sensitivity on `dlc-mu-split`.
pub const SENSITIVITY_MU_LOW: [f64; 3] = [0.1, 0.2, 0.3];

/// Half-widths of the K output range `[1 − w, 1 + w]` of the K sensitivity.
pub const SENSITIVITY_K_HALF_WIDTH: [f64; 3] = [0.1, 0.2, 0.4];

/// Factors on the shared yaw-moment gains (base gains and Δk ranges) of the gain sensitivity.
pub const SENSITIVITY_GAIN_FACTOR: [f64; 3] = [0.5, 1.0, 2.0];

/// Design adhesion coefficients of the ordinary-control sensitivity: `ordinary.yaw` limits its
/// reference (eq 5) with a fixed μ of 1.0; the rows replace it by each of these, from the dry
/// road down to the joint road's low side.
pub const SENSITIVITY_DESIGN_MU: [f64; 5] = [1.0, 0.75, 0.5, 0.3, 0.2];

/// The paper's reported error reductions of adaptive against ordinary control (section 3.1):
/// "reduced by up to 55 and 58.8 %" for yaw rate and sideslip on the μ-split road. For the joint
/// road (section 3.2) the paper gives no figure, only that adaptive is best.
pub const PAPER_MU_SPLIT_REDUCTION: (f64, f64) = (55.0, 58.8);

/// Eq 5's fraction of the road's steady-cornering yaw rate that the limited reference allows,
/// `0.85 μ g / vx`: a peak γ_des / road below it means the yaw-rate limit never bound.
pub const EQ5_YAW_RATE_FRACTION: f64 = 0.85;

/// Whether a run's peak γ_des / road ([`peak_yaw_demand_ratio`]) stayed below the eq 5 limit,
/// with a margin for the rounding of a demand sitting on it.
pub fn yaw_rate_limit_never_bound(peak_demand: f64) -> bool {
    peak_demand < EQ5_YAW_RATE_FRACTION * (1.0 - 1e-6)
}

/// A constructor of a controller generated from a strategy text and compiled into the binary
/// (what `yawc_strategies::by_source_hash` returns).
pub type CompiledController = fn() -> Box<dyn Controller + Send>;

/// A strategy to compare, under the label the report uses for it.
#[derive(Clone, Debug)]
pub struct Entry {
    /// The strategy's name (its `strategy` header) or, for a variant, a description.
    pub label: String,
    /// The file it came from, shown in the report.
    pub source: PathBuf,
    /// The checked strategy.
    pub strategy: Strategy,
    /// The controller generated from the same text, if one is compiled in: every run of a
    /// strategy equal to this one (the strategy as written, on any scenario) uses it; variants
    /// built in memory that differ from it (K range, gain factor, design μ) run through the
    /// interpreter. The two are bit-identical (`tests/codegen_differential.rs`; for the report,
    /// `tests/cli_report.rs`).
    pub compiled: Option<CompiledController>,
}

/// What to report on.
#[derive(Clone, Debug)]
pub struct ReportInput {
    /// The strategies compared side by side (by default speed-only, ordinary, adaptive).
    pub strategies: Vec<Entry>,
    /// Variants of adaptive with one μ adaptation switched off each (`strategies/ablation/`).
    pub ablations: Vec<Entry>,
}

/// Why the report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("no strategies to report on")]
    NoStrategies,
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot draw the plots: {0}")]
    Plot(#[from] sim::PlotError),
    #[error("{0}")]
    Scenario(#[from] sim::ScenarioError),
}

/// What was written, for the CLI to print.
#[derive(Clone, Debug)]
pub struct ReportSummary {
    /// `DIR/report.md`.
    pub markdown: PathBuf,
    /// `DIR/report.json`.
    pub json: PathBuf,
    /// Every plot written.
    pub plots: Vec<PathBuf>,
    /// The number of simulations run.
    pub runs: usize,
    /// How many of them used a compiled controller (the rest, the interpreter).
    pub generated_runs: usize,
    /// The outcome of each acceptance check of the comparison.
    pub checks: Vec<Check>,
}

/// One ordering the comparison is expected to show, and whether it did.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    pub description: String,
    pub holds: bool,
    /// The scenario it is about.
    pub scenario: String,
    /// What it expects.
    pub expectation: Expectation,
}

impl Check {
    /// A few words naming the check, for a table cell: `dlc-joint: ordinary completes`.
    pub fn short(&self) -> String {
        let what = match self.expectation {
            Expectation::AdaptiveTracksYawRate => "adaptive's γ error".to_string(),
            Expectation::AdaptiveTracksSideslip => "adaptive's β error".to_string(),
            Expectation::BelowSpeedOnlySideslip(label) => format!("{label}'s max |β|"),
            Expectation::Completes(label) => format!("{label} completes"),
        };
        format!("{}: {what}", self.scenario)
    }
}

/// The kinds of ordering the issue's acceptance lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Expectation {
    /// Adaptive's μ-limited yaw-rate RMS error is below ordinary's.
    AdaptiveTracksYawRate,
    /// Adaptive's μ-limited sideslip RMS error is below ordinary's.
    AdaptiveTracksSideslip,
    /// The strategy's max |β| is below speed-only's.
    BelowSpeedOnlySideslip(&'static str),
    /// The strategy completes (stable recovery).
    Completes(&'static str),
}

/// One simulation to run.
struct Job {
    /// Progress and table label.
    label: String,
    strategy: Strategy,
    scenario: Scenario,
}

/// The compiled controller for `strategy`, if one of `compiled` was generated from it.
fn compiled_for(
    compiled: &[(&Strategy, CompiledController)],
    strategy: &Strategy,
) -> Option<CompiledController> {
    compiled
        .iter()
        .find(|(s, _)| *s == strategy)
        .map(|(_, constructor)| *constructor)
}

/// Runs `jobs` on all cores, each through its entry of `constructors` (one per job) if it has
/// one and through the interpreter otherwise; `progress` is called once per finished run with
/// a line to print.
fn run_jobs(
    jobs: &[Job],
    constructors: &[Option<CompiledController>],
    progress: &(dyn Fn(&str) + Sync),
) -> Vec<Run> {
    let results: Vec<Mutex<Option<Run>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    std::thread::scope(|scope| {
        for _ in 0..workers.min(jobs.len()) {
            scope.spawn(|| loop {
                let index = next.fetch_add(1, Ordering::Relaxed);
                let Some(job) = jobs.get(index) else { break };
                let started = std::time::Instant::now();
                let (mut controller, engine): (Box<dyn Controller + Send>, &str) =
                    match constructors.get(index).copied().flatten() {
                        Some(constructor) => (constructor(), "generated"),
                        None => (Box::new(Interpreter::new(&job.strategy)), "interpreter"),
                    };
                let run = sim::run(&job.scenario, controller.as_mut());
                let finished = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(&format!(
                    "[{finished}/{}] {} on {} ({engine}): {:.2} s{}",
                    jobs.len(),
                    job.label,
                    job.scenario.name,
                    started.elapsed().as_secs_f64(),
                    if run.metrics.completed {
                        ""
                    } else {
                        " (not completed)"
                    }
                ));
                if let Ok(mut slot) = results[index].lock() {
                    *slot = Some(run);
                }
            });
        }
    });
    results
        .into_iter()
        .map(|slot| {
            slot.into_inner()
                .ok()
                .flatten()
                .expect("every job index is claimed by exactly one worker, which fills its slot")
        })
        .collect()
}

/// Relative reduction of `adaptive` against `ordinary` in percent (positive = adaptive smaller).
pub fn reduction(ordinary: f64, adaptive: f64) -> f64 {
    if ordinary > 0.0 {
        100.0 * (ordinary - adaptive) / ordinary
    } else {
        0.0
    }
}

/// `v` % with a sign and no decimals, `0 %` for what rounds to zero (not `-0 %` or `+0 %`).
fn signed_percent(v: f64) -> String {
    let rounded = v.round();
    if rounded == 0.0 {
        "0 %".to_string()
    } else {
        format!("{rounded:+.0} %")
    }
}

/// `v` % with one decimal, `0.0 %` for what rounds to zero (not `-0.0 %`).
fn percent(v: f64) -> String {
    let rounded = (v * 10.0).round() / 10.0;
    if rounded == 0.0 {
        "0.0 %".to_string()
    } else {
        format!("{rounded:.1} %")
    }
}

/// The strategy with the K output range `[1 − w, 1 + w]`, or `None` if it has no K correction.
pub fn with_correction_range(strategy: &Strategy, half_width: f64) -> Option<Strategy> {
    let index = strategy.yaw_moment.as_ref()?.correction?;
    let mut varied = strategy.clone();
    varied.fuzzy[index].output.range = [1.0 - half_width, 1.0 + half_width];
    Some(varied)
}

/// `strategy` with its vehicle block's axle cornering stiffnesses set to `front` and `rear`
/// (N/rad, positive): its reference model, and the tyre stiffness its friction bounds use,
/// then describe a car with those tyres.
pub fn with_cornering_stiffness(strategy: &Strategy, front: f64, rear: f64) -> Strategy {
    let mut varied = strategy.clone();
    varied.vehicle.cornering_stiffness_front = front;
    varied.vehicle.cornering_stiffness_rear = rear;
    varied
}

/// The strategy with its yaw-moment base gains and Δk ranges multiplied by `factor`, or `None`
/// if it has no yaw moment control.
pub fn with_gain_factor(strategy: &Strategy, factor: f64) -> Option<Strategy> {
    let mut varied = strategy.clone();
    let yaw = varied.yaw_moment.as_mut()?;
    yaw.pid.kp *= factor;
    yaw.pid.ki *= factor;
    yaw.pid.kd *= factor;
    let deltas = [yaw.delta_kp, yaw.delta_ki, yaw.delta_kd];
    for index in deltas.into_iter().flatten() {
        let range = &mut varied.fuzzy[index].output.range;
        *range = [range[0] * factor, range[1] * factor];
    }
    Some(varied)
}

/// Whether `expr` reads the adhesion coefficient (the estimate or any wheel's μ).
fn reads_mu(expr: &Expr) -> bool {
    match expr {
        Expr::Signal(Signal::Mu) | Expr::Wheel(WheelSignal::Mu, _) | Expr::Sum(WheelSignal::Mu) => {
            true
        }
        Expr::Const(_) | Expr::Signal(_) | Expr::Wheel(..) | Expr::Sum(_) => false,
        Expr::Schedule { arg, .. } => reads_mu(arg),
        Expr::Neg(x) => reads_mu(x),
        Expr::Binary(_, a, b) => reads_mu(a) || reads_mu(b),
        Expr::Call(_, args) => args.iter().any(reads_mu),
    }
}

/// The strategy with the limits of its reference replaced by eq 5 at the fixed adhesion `mu`
/// (`0.85 · μ · g / vx` and `atan(0.02 · μ · g)`, the same expression trees as
/// `ordinary.yaw`'s, so `mu = 1.0` reproduces it bit for bit), or `None` if the strategy has
/// no limits or its limits already read the μ estimate (it adapts to the road).
pub fn with_design_mu(strategy: &Strategy, mu: f64) -> Option<Strategy> {
    let reference = &strategy.reference;
    let limits = [&reference.yaw_rate_limit, &reference.sideslip_limit];
    if limits.iter().all(|l| l.is_none()) || limits.iter().any(|l| l.as_ref().is_some_and(reads_mu))
    {
        return None;
    }
    let mul = |a: Expr, b: Expr| Expr::Binary(BinOp::Mul, Box::new(a), Box::new(b));
    let scaled = |c: f64| {
        mul(
            mul(Expr::Const(c), Expr::Const(mu)),
            Expr::Const(sim::GRAVITY),
        )
    };
    let mut varied = strategy.clone();
    let reference = &mut varied.reference;
    if reference.yaw_rate_limit.is_some() {
        reference.yaw_rate_limit = Some(Expr::Binary(
            BinOp::Div,
            Box::new(scaled(0.85)),
            Box::new(Expr::Signal(Signal::Vx)),
        ));
    }
    if reference.sideslip_limit.is_some() {
        reference.sideslip_limit = Some(Expr::Call(Func::Atan, vec![scaled(0.02)]));
    }
    Some(varied)
}

/// The fixed adhesion of `strategy`'s eq 5 limits: the μ for which [`with_design_mu`] gives
/// back its reference exactly, or `None` when its limits are not eq 5 at one fixed μ (they
/// read the estimate, are missing, or have another form).
pub fn design_mu(strategy: &Strategy) -> Option<f64> {
    // The μ of `c · μ · g`, as `with_design_mu` writes it.
    let scaled_mu = |expr: &Expr, c: f64| match expr {
        Expr::Binary(BinOp::Mul, left, g) if **g == Expr::Const(sim::GRAVITY) => match &**left {
            Expr::Binary(BinOp::Mul, k, mu) if **k == Expr::Const(c) => match **mu {
                Expr::Const(mu) => Some(mu),
                _ => None,
            },
            _ => None,
        },
        _ => None,
    };
    let reference = &strategy.reference;
    let candidate = match (&reference.yaw_rate_limit, &reference.sideslip_limit) {
        (Some(Expr::Binary(BinOp::Div, scaled, vx)), _) if **vx == Expr::Signal(Signal::Vx) => {
            scaled_mu(scaled, 0.85)
        }
        (None, Some(Expr::Call(Func::Atan, args))) => match args.as_slice() {
            [scaled] => scaled_mu(scaled, 0.02),
            _ => None,
        },
        _ => None,
    }?;
    let rebuilt = with_design_mu(strategy, candidate)?;
    (rebuilt.reference == strategy.reference).then_some(candidate)
}

/// The largest yaw-rate demand of a run relative to what the road can carry in steady
/// cornering: max over time of `|γ_des| · vx / (μ g)` with the true mean μ under the wheels.
/// Above 1 the controller asks for more yaw rate than the tyres can give at that speed.
pub fn peak_yaw_demand_ratio(run: &Run) -> f64 {
    run.trace
        .samples
        .iter()
        .filter(|s| s.mu_mean > 0.0)
        .map(|s| yaw_demand_g(s) / s.mu_mean)
        .fold(0.0, f64::max)
}

/// The largest lateral acceleration a run's yaw-rate demand implies, `max |γ_des| vx / g`:
/// eq 5's limit `0.85 μ g / vx` binds at a (design) μ below this over 0.85.
pub fn peak_yaw_demand_g(run: &Run) -> f64 {
    run.trace
        .samples
        .iter()
        .map(yaw_demand_g)
        .fold(0.0, f64::max)
}

/// `|γ_des| vx / g` of one sample: the lateral acceleration (in g) its yaw-rate demand implies.
fn yaw_demand_g(s: &sim::Sample) -> f64 {
    (s.command.yaw_rate_des * s.sensors.vx).abs() / sim::GRAVITY
}

fn find<'a>(entries: &'a [Entry], name: &str) -> Option<&'a Entry> {
    entries.iter().find(|e| e.strategy.name == name)
}

/// Runs the comparison and writes `report.md`, `report.json` and the plots into `dir`.
pub fn write_report(
    input: &ReportInput,
    dir: &Path,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<ReportSummary, ReportError> {
    if input.strategies.is_empty() {
        return Err(ReportError::NoStrategies);
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ReportError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;

    let ordinary = find(&input.strategies, "ordinary");
    let adaptive = find(&input.strategies, "adaptive");
    let pair: Vec<&Entry> = ordinary.into_iter().chain(adaptive).collect();

    // Every simulation of the report, collected first so that they run in parallel.
    let mut jobs = Vec::new();
    let mut plan = Plan::default();
    for name in SCENARIOS {
        let scenario = sim::scenario(name, &Overrides::default())?;
        for entry in &input.strategies {
            plan.main.push(jobs.len());
            jobs.push(Job {
                label: entry.label.clone(),
                strategy: entry.strategy.clone(),
                scenario: scenario.clone(),
            });
        }
    }
    // The ablation table's runs: adaptive and its variants, adaptive first (none without
    // either: the table compares the variants with adaptive).
    let ablated = adaptive.is_some() && !input.ablations.is_empty();
    for name in ABLATION_SCENARIOS.iter().filter(|_| ablated) {
        let scenario = sim::scenario(name, &Overrides::default())?;
        for entry in adaptive.into_iter().chain(&input.ablations) {
            plan.ablation.push(jobs.len());
            jobs.push(Job {
                label: entry.label.clone(),
                strategy: entry.strategy.clone(),
                scenario: scenario.clone(),
            });
        }
    }
    let mut sensitivity_cases: Vec<SensitivityCase> = Vec::new();
    if pair.len() == 2 {
        let strategies: Vec<Strategy> = pair.iter().map(|e| e.strategy.clone()).collect();
        for kmh in SENSITIVITY_SPEEDS_KMH {
            sensitivity_cases.push(SensitivityCase {
                kind: "speed",
                value: format!("{kmh:.0} km/h"),
                overrides: Overrides {
                    speed: Some(kmh / 3.6),
                    ..Overrides::default()
                },
                strategies: strategies.clone(),
                scenarios: &["dlc-mu-split"],
            });
        }
        for mu_low in SENSITIVITY_MU_LOW {
            sensitivity_cases.push(SensitivityCase {
                kind: "low-side μ",
                value: format!("{mu_low:.1}"),
                overrides: Overrides {
                    mu_low: Some(mu_low),
                    ..Overrides::default()
                },
                strategies: strategies.clone(),
                scenarios: &["dlc-mu-split"],
            });
        }
        for w in SENSITIVITY_K_HALF_WIDTH {
            if let Some(varied) = with_correction_range(&pair[1].strategy, w) {
                sensitivity_cases.push(SensitivityCase {
                    kind: "K range",
                    value: format!("[{:.1}, {:.1}]", 1.0 - w, 1.0 + w),
                    overrides: Overrides::default(),
                    strategies: vec![pair[0].strategy.clone(), varied],
                    scenarios: &ABLATION_SCENARIOS,
                });
            }
        }
        for factor in SENSITIVITY_GAIN_FACTOR {
            let varied: Option<Vec<Strategy>> = strategies
                .iter()
                .map(|s| with_gain_factor(s, factor))
                .collect();
            if let Some(varied) = varied {
                sensitivity_cases.push(SensitivityCase {
                    kind: "yaw-moment gains",
                    value: format!("× {factor}"),
                    overrides: Overrides::default(),
                    strategies: varied,
                    scenarios: &ABLATION_SCENARIOS,
                });
            }
        }
    }
    if pair.len() == 2 {
        // The strategies' own vehicle model against the plant's: their cornering stiffnesses
        // as written, then the plant tyres' at the static loads (its linear bicycle model).
        let plant = sim::PlantParams::default().bicycle();
        let kn = |v: &yawc_dsl::ir::Vehicle| {
            format!(
                "{:.0} / {:.0}",
                v.cornering_stiffness_front / 1e3,
                v.cornering_stiffness_rear / 1e3
            )
        };
        let (o, a) = (&pair[0].strategy.vehicle, &pair[1].strategy.vehicle);
        let written = if kn(o) == kn(a) {
            format!("as written: {} kN/rad", kn(a))
        } else {
            format!(
                "as written: {} {}, {} {} kN/rad",
                pair[0].label,
                kn(o),
                pair[1].label,
                kn(a)
            )
        };
        sensitivity_cases.push(SensitivityCase {
            kind: "cornering stiffness K_f / K_r",
            value: written,
            overrides: Overrides::default(),
            strategies: pair.iter().map(|e| e.strategy.clone()).collect(),
            scenarios: &SCENARIOS,
        });
        sensitivity_cases.push(SensitivityCase {
            kind: "cornering stiffness K_f / K_r",
            value: format!(
                "the plant's: {:.0} / {:.0} kN/rad",
                plant.cornering_stiffness_front / 1e3,
                plant.cornering_stiffness_rear / 1e3
            ),
            overrides: Overrides::default(),
            strategies: pair
                .iter()
                .map(|e| {
                    with_cornering_stiffness(
                        &e.strategy,
                        plant.cornering_stiffness_front,
                        plant.cornering_stiffness_rear,
                    )
                })
                .collect(),
            scenarios: &SCENARIOS,
        });
    }
    if let Some(ordinary) = ordinary {
        for mu in SENSITIVITY_DESIGN_MU {
            let Some(varied) = with_design_mu(&ordinary.strategy, mu) else {
                break;
            };
            let mut indices = Vec::new();
            for name in SCENARIOS {
                indices.push(jobs.len());
                jobs.push(Job {
                    label: format!("ordinary (design μ {mu})"),
                    strategy: varied.clone(),
                    scenario: sim::scenario(name, &Overrides::default())?,
                });
            }
            plan.design_mu.push((mu, indices));
        }
    }
    // The report's strategies again with each other preview driver, on every scenario.
    for axis in PreviewAxis::ALL.into_iter().skip(1) {
        let overrides = Overrides {
            driver: Some(axis),
            ..Overrides::default()
        };
        let mut indices = Vec::new();
        for name in SCENARIOS {
            let scenario = sim::scenario(name, &overrides)?;
            for entry in &input.strategies {
                indices.push(jobs.len());
                jobs.push(Job {
                    label: format!("{} ({} driver)", entry.label, axis.name()),
                    strategy: entry.strategy.clone(),
                    scenario: scenario.clone(),
                });
            }
        }
        plan.drivers.push((axis, indices));
    }
    for case in &sensitivity_cases {
        let mut indices = Vec::new();
        for name in case.scenarios {
            let scenario = sim::scenario(name, &case.overrides)?;
            for (strategy, label) in case.strategies.iter().zip(["ordinary", "adaptive"]) {
                indices.push(jobs.len());
                jobs.push(Job {
                    label: format!("{label} ({})", case.kind),
                    strategy: strategy.clone(),
                    scenario: scenario.clone(),
                });
            }
        }
        plan.sensitivity.push(indices);
    }

    let compiled: Vec<(&Strategy, CompiledController)> = input
        .strategies
        .iter()
        .chain(&input.ablations)
        .filter_map(|e| e.compiled.map(|c| (&e.strategy, c)))
        .collect();
    let constructors: Vec<Option<CompiledController>> = jobs
        .iter()
        .map(|job| compiled_for(&compiled, &job.strategy))
        .collect();
    let generated_runs = constructors.iter().flatten().count();
    let runs = run_jobs(&jobs, &constructors, progress);

    // Plots, one set per scenario with every strategy overlaid.
    let mut plots = Vec::new();
    let per_scenario = input.strategies.len();
    for (s, name) in SCENARIOS.iter().enumerate() {
        let scenario = &jobs[plan.main[s * per_scenario]].scenario;
        let overlaid: Vec<(&str, &Run)> = (0..per_scenario)
            .map(|k| {
                let job = plan.main[s * per_scenario + k];
                (jobs[job].label.as_str(), &runs[job])
            })
            .collect();
        plots.extend(sim::write_plots(&overlaid, scenario, &dir.join(name))?);
    }

    let metrics_of = |job: usize| &runs[job].metrics;
    let mut md = String::new();
    let mut checks = Vec::new();
    let regime = Regime {
        max_sideslip: plan
            .main
            .iter()
            .map(|j| runs[*j].metrics.max_abs_sideslip)
            .fold(0.0, f64::max),
        // `plan.main` is scenario-major, strategy-minor.
        max_demand_g: plan
            .main
            .iter()
            .enumerate()
            .filter(|(i, _)| {
                input.strategies[i % per_scenario]
                    .strategy
                    .yaw_moment
                    .is_some()
            })
            .map(|(_, j)| peak_yaw_demand_g(&runs[*j]))
            .reduce(f64::max),
    };
    let contents = Contents {
        reductions: pair.len() == 2,
        variants_in_memory: !sensitivity_cases.is_empty() || !plan.design_mu.is_empty(),
    };
    write_header(
        &mut md,
        input,
        (generated_runs, jobs.len()),
        &regime,
        &contents,
    );
    for (s, name) in SCENARIOS.iter().enumerate() {
        let rows: Vec<(&str, &Metrics)> = (0..per_scenario)
            .map(|k| {
                let job = plan.main[s * per_scenario + k];
                (input.strategies[k].label.as_str(), metrics_of(job))
            })
            .collect();
        // A strategy without yaw-moment control computes a reference it never acts on.
        let demand: Vec<Option<f64>> = (0..per_scenario)
            .map(|k| {
                let run = &runs[plan.main[s * per_scenario + k]];
                let acts = input.strategies[k].strategy.yaw_moment.is_some();
                acts.then(|| peak_yaw_demand_ratio(run))
            })
            .collect();
        // How the delivered direct yaw moment went with the demanded one, per strategy that
        // demands one.
        let agreement: Vec<Option<f64>> = (0..per_scenario)
            .map(|k| {
                let run = &runs[plan.main[s * per_scenario + k]];
                let acts = input.strategies[k].strategy.yaw_moment.is_some();
                acts.then(|| yaw_moment_agreement(run)).flatten()
            })
            .collect();
        write_scenario(&mut md, name, &rows, &demand, &agreement, dir);
        checks.extend(orderings(name, &rows));
    }
    if ablated {
        let per = 1 + input.ablations.len();
        let labels: Vec<&str> = adaptive
            .into_iter()
            .chain(&input.ablations)
            .map(|e| e.label.as_str())
            .collect();
        let sources: Vec<&Path> = adaptive
            .into_iter()
            .chain(&input.ablations)
            .map(|e| e.source.as_path())
            .collect();
        let table: Vec<Vec<&Metrics>> = (0..ABLATION_SCENARIOS.len())
            .map(|s| {
                (0..per)
                    .map(|k| metrics_of(plan.ablation[s * per + k]))
                    .collect()
            })
            .collect();
        write_ablation(&mut md, &labels, &sources, &table);
    }
    // The section of the tables that vary one thing: the sensitivity cases (with ordinary
    // and adaptive), ordinary's design μ (with ordinary) and the preview driver (always).
    let _ = writeln!(md, "## Sensitivity\n");
    if !sensitivity_cases.is_empty() {
        write_sensitivity(&mut md, &sensitivity_cases, &plan.sensitivity, &runs);
    }
    let main_job = |scenario: &str, strategy: &str| {
        let s = SCENARIOS.iter().position(|n| *n == scenario)?;
        let k = input.strategies.iter().position(|e| e.label == strategy)?;
        Some(plan.main[s * per_scenario + k])
    };
    // Ordinary's design μ, per row: the μ and its metrics on each ablation scenario.
    let design: Vec<(f64, Vec<Metrics>)> = plan
        .design_mu
        .iter()
        .map(|(mu, idx)| (*mu, idx.iter().map(|j| runs[*j].metrics).collect()))
        .collect();
    if !design.is_empty() {
        let reference = |label: &str| -> Option<Vec<Metrics>> {
            SCENARIOS
                .iter()
                .map(|name| main_job(name, label).map(|j| runs[j].metrics))
                .collect()
        };
        // What ordinary as written asks for at most, over the report's scenarios.
        let ordinary_peak_g = SCENARIOS
            .iter()
            .filter_map(|name| main_job(name, "ordinary"))
            .map(|job| peak_yaw_demand_g(&runs[job]))
            .reduce(f64::max);
        write_design_mu(
            &mut md,
            ordinary.map(|o| (o.source.as_path(), design_mu(&o.strategy))),
            &design,
            reference("speed_only").as_deref(),
            reference("adaptive").as_deref(),
            ordinary_peak_g,
        );
    }
    // Per preview driver, the report's strategies' metrics: scenario-major, strategy-minor.
    let labels: Vec<&str> = input.strategies.iter().map(|e| e.label.as_str()).collect();
    let drivers: Vec<(PreviewAxis, Vec<Metrics>)> = std::iter::once((
        PreviewAxis::default(),
        plan.main.iter().map(|j| runs[*j].metrics).collect(),
    ))
    .chain(
        plan.drivers
            .iter()
            .map(|(axis, idx)| (*axis, idx.iter().map(|j| runs[*j].metrics).collect())),
    )
    .collect();
    write_drivers(&mut md, &labels, &drivers);
    write_checks(&mut md, &checks);
    // The job of ablation variant `k` on ablation scenario `s` (adaptive comes first in each).
    let ablation_job = |s: usize, k: usize| {
        plan.ablation
            .get(s * (1 + input.ablations.len()) + 1 + k)
            .copied()
    };
    let differences: Vec<&'static str> = match (ordinary, adaptive) {
        (Some(o), Some(a)) => shared_parts(&o.strategy, &a.strategy)
            .iter()
            .filter(|(_, same)| !same)
            .map(|(part, _)| *part)
            .collect(),
        _ => Vec::new(),
    };
    {
        let facts = |scenario: &str, strategy: &str| {
            main_job(scenario, strategy).map(|job| RunFacts::of(&runs[job], &jobs[job].scenario))
        };
        let ablation = |scenario: &str, variant: &str| {
            let s = ABLATION_SCENARIOS.iter().position(|n| *n == scenario)?;
            let k = input.ablations.iter().position(|e| e.label == variant)?;
            ablation_job(s, k).map(|job| runs[job].metrics)
        };
        let other_driver = |scenario: &str, strategy: &str| {
            let s = SCENARIOS.iter().position(|n| *n == scenario)?;
            let k = labels.iter().position(|l| *l == strategy)?;
            let (axis, metrics) = drivers.get(1)?;
            metrics.get(s * labels.len() + k).map(|m| (*axis, *m))
        };
        write_explanations(
            &mut md,
            &checks,
            &Evidence {
                facts: &facts,
                ablation: &ablation,
                other_driver: &other_driver,
                design: &design,
                differences: &differences,
            },
        );
    }

    {
        let main = |scenario: &str, strategy: &str| main_job(scenario, strategy).map(metrics_of);
        let ablation = |scenario: &str| -> Vec<(&str, &Metrics)> {
            let Some(s) = ABLATION_SCENARIOS.iter().position(|n| *n == scenario) else {
                return Vec::new();
            };
            input
                .ablations
                .iter()
                .enumerate()
                .filter_map(|(k, e)| Some((e.label.as_str(), metrics_of(ablation_job(s, k)?))))
                .collect()
        };
        write_adaptive_worse(&mut md, &main, &ablation, ablated);
    }

    let markdown = dir.join("report.md");
    std::fs::write(&markdown, md).map_err(io(&markdown))?;
    let json_value = serde_json::json!({
        "scenarios": SCENARIOS.iter().enumerate().map(|(s, name)| serde_json::json!({
            "scenario": name,
            "results": (0..per_scenario).map(|k| serde_json::json!({
                "strategy": input.strategies[k].label,
                "engine": if input.strategies[k].compiled.is_some() { "generated" } else { "interpreter" },
                "metrics": metrics_of(plan.main[s * per_scenario + k]),
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "checks": checks.iter().map(|c| serde_json::json!({
            "check": c.description, "holds": c.holds,
        })).collect::<Vec<_>>(),
    });
    let json = dir.join("report.json");
    let text = serde_json::to_string_pretty(&json_value).unwrap_or_default();
    std::fs::write(&json, text).map_err(io(&json))?;
    Ok(ReportSummary {
        markdown,
        json,
        plots,
        runs: jobs.len(),
        generated_runs,
        checks,
    })
}

/// One row of the sensitivity tables: ordinary and adaptive (in that order), varied alike or
/// one of them alone, on the scenarios the row is run on.
struct SensitivityCase {
    /// The table the row belongs to (its first column's heading).
    kind: &'static str,
    /// What was varied, as shown in the row.
    value: String,
    overrides: Overrides,
    /// `[ordinary, adaptive]`.
    strategies: Vec<Strategy>,
    scenarios: &'static [&'static str],
}

/// Indices into the job list, by part of the report.
#[derive(Default)]
struct Plan {
    /// Scenario-major, strategy-minor.
    main: Vec<usize>,
    /// Ablation scenario-major; adaptive first, then each ablation.
    ablation: Vec<usize>,
    /// Per sensitivity case: scenario-major, [ordinary, adaptive] minor.
    sensitivity: Vec<Vec<usize>>,
    /// Per design μ of [`SENSITIVITY_DESIGN_MU`]: ordinary with that μ, per report scenario.
    design_mu: Vec<(f64, Vec<usize>)>,
    /// Per preview driver other than the default: like `main`.
    drivers: Vec<(PreviewAxis, Vec<usize>)>,
}

/// What the report's main runs reached at most: max |β| (rad), and `|γ_des| vx / g` of the
/// strategies with yaw-moment control (`None` without one), for the header's sentence on the
/// regime.
struct Regime {
    max_sideslip: f64,
    max_demand_g: Option<f64>,
}

/// Below this max |β| (rad) of every main run, the header calls the runs near-linear: 2°.
const NEAR_LINEAR_SIDESLIP: f64 = 2.0 * core::f64::consts::PI / 180.0;

/// What the report can say is held equal between `ordinary` and `adaptive`, from their IR:
/// which of the vehicle model, the yaw-moment base gains, the Δk systems and the allocator's
/// solver and bounds are the same, and whether each one's eq 5 limits read the μ estimate.
fn held_equal(ordinary: &Strategy, adaptive: &Strategy) -> String {
    let checks = shared_parts(ordinary, adaptive);
    let list = |same: bool| -> String {
        let names: Vec<&str> = checks.iter().filter(|c| c.1 == same).map(|c| c.0).collect();
        names.join(", ")
    };
    let mut text = String::from("What is held equal, compared in the two strategies' IR: ");
    let (same, different) = (list(true), list(false));
    text.push_str(&match (same.is_empty(), different.is_empty()) {
        (false, true) => format!("the same {same}"),
        (false, false) => format!("the same {same}; not the same {different}"),
        _ => format!("not the same {different}"),
    });
    text.push_str(
        ". `ordinary` is a reconstruction: the paper does not specify the controller of its ref \
         [1]. ",
    );
    let tracks = |name: &str, s: &Strategy| match s.reference.yaw_rate_limit.as_ref().map(reads_mu)
    {
        None => format!("{name} tracks the unlimited 2-DOF yaw rate"),
        Some(true) => {
            format!("{name}'s yaw-rate limit reads the μ estimate (here the true mean μ)")
        }
        Some(false) => format!("{name}'s yaw-rate limit is fixed, whatever the road"),
    };
    text.push_str(&format!(
        "{}; {}. The driver closes the loop, so each strategy is steered differently.",
        tracks("Ordinary", ordinary),
        tracks("adaptive", adaptive)
    ));
    text
}

/// The parts of `ordinary` and `adaptive` that [`held_equal`] compares, each with whether the
/// two strategies have the same one: the vehicle model, the yaw-moment base gains, the Δk
/// systems, the allocator's solver and bounds, and its weights: the workload weights (and
/// whether Γ divides by μ), the residual priority W_v and ξ.
fn shared_parts(ordinary: &Strategy, adaptive: &Strategy) -> [(&'static str, bool); 7] {
    let gains = |s: &Strategy| {
        s.yaw_moment.as_ref().map(|y| {
            let p = &y.pid;
            [
                p.kp,
                p.ki,
                p.kd,
                p.integrator_limit,
                p.derivative_filter,
                p.output_limit,
            ]
        })
    };
    let deltas = |s: &Strategy| {
        s.yaw_moment.as_ref().map(|y| {
            [y.delta_kp, y.delta_ki, y.delta_kd].map(|k| k.and_then(|i| s.fuzzy.get(i)).cloned())
        })
    };
    let solver = |s: &Strategy| match &s.allocation {
        ir::Allocation::Optimal(o) => Some((o.solver, o.bounds)),
        ir::Allocation::Equal => None,
    };
    let optimal = |s: &Strategy| match &s.allocation {
        ir::Allocation::Optimal(o) => Some(o.clone()),
        ir::Allocation::Equal => None,
    };
    let (o, a) = (optimal(ordinary), optimal(adaptive));
    let same = |part: &dyn Fn(&ir::OptimalAllocation) -> String| {
        o.as_ref().map(part) == a.as_ref().map(part)
    };
    [
        ("vehicle model", ordinary.vehicle == adaptive.vehicle),
        ("yaw-moment base gains", gains(ordinary) == gains(adaptive)),
        ("Δk fuzzy systems", deltas(ordinary) == deltas(adaptive)),
        (
            "allocator solver and bounds",
            solver(ordinary) == solver(adaptive),
        ),
        (
            "workload weights",
            same(&|o| format!("{:?} {}", o.weights, o.friction_in_cost)),
        ),
        (
            "residual priority W_v",
            same(&|o| format!("{:?}", o.demand_weight)),
        ),
        ("ξ", same(&|o| format!("{:?}", o.xi))),
    ]
}

/// What a report has, for the header's sentences about it.
struct Contents {
    /// The adaptive-against-ordinary reductions (both strategies are in the report).
    reductions: bool,
    /// Strategies built in memory (the sensitivity and design-μ variants).
    variants_in_memory: bool,
}

/// `(generated, total)`: how many runs used a compiled controller, out of all.
fn write_header(
    md: &mut String,
    input: &ReportInput,
    (generated, total): (usize, usize),
    regime: &Regime,
    contents: &Contents,
) {
    let _ = writeln!(
        md,
        "# yawc report: the paper's strategies on the yawc plant\n"
    );
    // Why a run goes through the interpreter: only the reasons this report has.
    let uncompiled = input
        .strategies
        .iter()
        .chain(&input.ablations)
        .any(|e| e.compiled.is_none());
    let reasons: Vec<&str> = [
        (uncompiled, "strategy texts not compiled in"),
        (
            contents.variants_in_memory,
            "the variants the sensitivity and design-μ tables build in memory",
        ),
    ]
    .iter()
    .filter(|(has, _)| *has)
    .map(|(_, reason)| *reason)
    .collect();
    let engines = if generated == 0 {
        "each strategy runs through the IR interpreter".to_string()
    } else if generated == total {
        format!(
            "all {total} runs use the controllers generated from the strategy texts and \
             compiled into `yawc` (bit-identical to the IR interpreter)"
        )
    } else {
        format!(
            "{generated} of the {total} runs use the controllers generated from the strategy \
             texts and compiled into `yawc` (bit-identical to the IR interpreter, which runs the \
             other {}: {})",
            total - generated,
            reasons.join(", and ")
        )
    };
    let _ = writeln!(
        md,
        "Every number below was measured by `yawc report` in this run: {engines}, on the yawc \
         7-DOF plant (Magic Formula tyres, in-wheel motors with the Table 3 envelope, preview \
         driver looking along the car's body) at a 1 ms control period. The controller sees the \
         true μ under each wheel (an ideal estimator, as the paper assumes of its observer).\n"
    );
    let _ = writeln!(md, "Strategies:\n");
    for e in &input.strategies {
        let engine = if e.compiled.is_some() {
            "generated controller"
        } else {
            "interpreter"
        };
        let _ = writeln!(
            md,
            "- **{}** (`{}`, {engine}): {}",
            e.label,
            e.source.display(),
            e.strategy.description
        );
    }
    let _ = writeln!(
        md,
        "\nErrors are graded against two references computed from the plant's own parameters: \
         *μ-limited* is the paper's eqs 4–6 with the true mean μ under the wheels, *intent* is \
         the unlimited 2-DOF value (what the driver asked for). A strategy that uses the \
         μ-limited reference itself is favoured by the first, so both are shown. `completed` \
         means stable recovery (end reached, |β| < 10°, lateral deviation < 5 m), not course \
         compliance: cone hits are counted apart.\n"
    );
    let by_label = |label: &str| input.strategies.iter().find(|e| e.label == label);
    if let (Some(o), Some(a)) = (by_label("ordinary"), by_label("adaptive")) {
        let _ = writeln!(md, "{}\n", held_equal(&o.strategy, &a.strategy));
    }
    let worst = format!(
        "the largest max |β| of a main run (the scenario tables) is {:.2}°",
        regime.max_sideslip.to_degrees()
    );
    let demand = regime.max_demand_g.map_or(String::new(), |g| {
        format!(", and the largest lateral acceleration a yaw-rate demand implies (`|γ_des| vx / g`) is {g:.2} g")
    });
    let _ = if regime.max_sideslip < NEAR_LINEAR_SIDESLIP {
        writeln!(
            md,
            "The main runs stay near the linear range: {worst}{demand}.{}\n",
            if contents.reductions {
                " The percentages below compare small errors; the tables give the absolute \
                 values beside them."
            } else {
                ""
            }
        )
    } else {
        writeln!(md, "For scale: {worst}{demand}.\n")
    };
    let _ = writeln!(
        md,
        "Columns of the scenario tables: errors are RMS or max over the whole run, γ in rad/s \
         and β in rad, max |β| in degrees; *path* is the CG's distance from the course centre \
         line over the graded span (m); *cones* counts excursions of the body outline across a \
         cone line, one per excursion however many cones it passes; *outside β–β̇ region* is \
         the time outside the dry-road stability band `|2.49 β̇ + 9.55 β| ≤ 1` (He et al. \
         2006), a fixed yardstick on every road; *RMS Mz* is the direct yaw moment the wheels' \
         longitudinal forces put on the body (a split-μ road makes one without any control); \
         *peak γ_des / road* is the largest yaw rate the strategy asked for over what the road \
         carries in steady cornering at that speed (`|γ_des| vx / (μ g)`, true mean μ): above \
         1 the controller demands more than the tyres can give; eq 5's limit holds a strategy \
         that reads the μ estimate at {EQ5_YAW_RATE_FRACTION}, and one written for a fixed μ \
         only where the road has that μ; the plant's tyres peak a few per cent above μ (p_Dy1 = 1.05), \
         so near 1 the ratio overstates the demand a little. A dash there: a strategy without \
         yaw-moment control, which asks for no yaw rate.\n"
    );
}

fn fmt_bool(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "**no**"
    }
}

/// The correlation over the run between the yaw moment a strategy demanded (`mz_des`) and
/// the direct yaw moment the wheels' longitudinal forces put on the body; `None` when either
/// does not vary (no demand, or no run).
pub fn yaw_moment_agreement(run: &Run) -> Option<f64> {
    let pairs: Vec<(f64, f64)> = run
        .trace
        .samples
        .iter()
        .map(|s| (s.command.mz_des, s.direct_yaw_moment))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect();
    let n = pairs.len() as f64;
    let (ma, mb) = pairs
        .iter()
        .fold((0.0, 0.0), |(sa, sb), (a, b)| (sa + a / n, sb + b / n));
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (a, b) in &pairs {
        sab += (a - ma) * (b - mb);
        saa += (a - ma) * (a - ma);
        sbb += (b - mb) * (b - mb);
    }
    (saa > 0.0 && sbb > 0.0).then(|| sab / (saa * sbb).sqrt())
}

fn write_scenario(
    md: &mut String,
    name: &str,
    rows: &[(&str, &Metrics)],
    demand: &[Option<f64>],
    agreement: &[Option<f64>],
    dir: &Path,
) {
    let _ = writeln!(md, "## {name}\n");
    if let Some(spec) = sim::scenarios().iter().find(|spec| spec.name == name) {
        let _ = writeln!(md, "*{}.*\n", spec.summary);
    }
    let _ = writeln!(
        md,
        "| strategy | γ RMS μ-lim (rad/s) | γ max μ-lim | β RMS μ-lim (rad) | β max μ-lim | \
         γ RMS intent | β RMS intent | path RMS (m) | path max (m) | cones | max \\|β\\| (°) | \
         outside β–β̇ region (s) | RMS Mz (N·m) | peak γ_des / road | completed |"
    );
    let _ = writeln!(md, "|{}", "---|".repeat(15));
    for ((label, m), demand) in rows.iter().zip(demand) {
        let _ = writeln!(
            md,
            "| {label} | {:.5} | {:.4} | {:.5} | {:.5} | {:.5} | {:.5} | {:.3} | {:.3} | {} | {:.2} | {:.2} | {:.0} | {} | {} |",
            m.yaw_rate_rms_error,
            m.yaw_rate_max_error,
            m.sideslip_rms_error,
            m.sideslip_max_error,
            m.yaw_rate_rms_error_intent,
            m.sideslip_rms_error_intent,
            m.path_rms_error,
            m.path_max_error,
            m.cone_violations,
            m.max_abs_sideslip.to_degrees(),
            m.time_outside_stability_region,
            m.rms_yaw_moment,
            demand.map_or("—".to_string(), |d| format!("{d:.2}")),
            fmt_bool(m.completed),
        );
    }
    // A moment against the demand is still a moment: say where RMS Mz measures one.
    let opposed: Vec<String> = rows
        .iter()
        .zip(agreement)
        .filter_map(|((label, _), r)| r.filter(|r| *r < 0.0).map(|r| format!("{label} {r:.2}")))
        .collect();
    if !opposed.is_empty() {
        let _ = writeln!(
            md,
            "\nThe direct yaw moment went against the one demanded over this run (correlation of \
             the two: {}), so RMS Mz here is the size of a moment that opposed the demand; the \
             allocation's residual, what the wheels could not give of the force and moment \
             asked for, is the `cmd_allocation_residual` column of `yawc sim --out`.",
            opposed.join(", ")
        );
    }
    let by = |n: &str| rows.iter().find(|(l, _)| *l == n).map(|(_, m)| *m);
    if let (Some(o), Some(a)) = (by("ordinary"), by("adaptive")) {
        let paper = if name == "dlc-mu-split" {
            format!(
                "{:.1} % / {:.1} %",
                PAPER_MU_SPLIT_REDUCTION.0, PAPER_MU_SPLIT_REDUCTION.1
            )
        } else if name == "dlc-joint" {
            "no figure; \"best\"".to_string()
        } else {
            "not in the paper".to_string()
        };
        let _ = writeln!(
            md,
            "\nAdaptive against ordinary (reduction of the error; negative = adaptive worse):\n"
        );
        let _ = writeln!(
            md,
            "| reference | yaw rate RMS | sideslip RMS | yaw rate max | sideslip max | paper (yaw rate / sideslip) |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|");
        let _ = writeln!(
            md,
            "| μ-limited | {} | {} | {} | {} | {paper} |",
            percent(reduction(o.yaw_rate_rms_error, a.yaw_rate_rms_error)),
            percent(reduction(o.sideslip_rms_error, a.sideslip_rms_error)),
            percent(reduction(o.yaw_rate_max_error, a.yaw_rate_max_error)),
            percent(reduction(o.sideslip_max_error, a.sideslip_max_error)),
        );
        let _ = writeln!(
            md,
            "| intent | {} | {} | {} | {} | |",
            percent(reduction(
                o.yaw_rate_rms_error_intent,
                a.yaw_rate_rms_error_intent
            )),
            percent(reduction(
                o.sideslip_rms_error_intent,
                a.sideslip_rms_error_intent
            )),
            percent(reduction(
                o.yaw_rate_max_error_intent,
                a.yaw_rate_max_error_intent
            )),
            percent(reduction(
                o.sideslip_max_error_intent,
                a.sideslip_max_error_intent
            )),
        );
        let _ = writeln!(
            md,
            "| path | {} (RMS) | {} (max) | | | |",
            percent(reduction(o.path_rms_error, a.path_rms_error)),
            percent(reduction(o.path_max_error, a.path_max_error)),
        );
    }
    let _ = writeln!(md);
    let plot_dir = dir.join(name);
    for (suffix, title) in [
        (
            "trajectory",
            "trajectory, cone lines and offset from the centre line",
        ),
        ("yaw-rate", "yaw rate"),
        ("sideslip", "sideslip"),
        ("phase-plane", "β–β̇ phase plane"),
        ("torques", "wheel torques"),
    ] {
        let file = format!("{name}/{name}-{suffix}.svg");
        if plot_dir.join(format!("{name}-{suffix}.svg")).exists() {
            let _ = writeln!(md, "![{name}: {title}]({file})");
        }
    }
    if plot_dir.join(format!("{name}-overview.svg")).exists() {
        let _ = writeln!(
            md,
            "\nThe plots on one page: [{name}-overview.svg]({name}/{name}-overview.svg)."
        );
    }
    let _ = writeln!(md);
}

/// The orderings the paper's comparison is expected to show on scenario `name`, given the
/// metrics of the strategies by name (`speed_only`, `ordinary`, `adaptive`): adaptive's
/// μ-limited yaw-rate and sideslip RMS errors below ordinary's on `dlc-mu-split` and
/// `dlc-joint`; on `dlc-joint` and `split-mu-braking` both DYC strategies below speed-only in
/// max |β| and both completing.
pub fn orderings(name: &str, rows: &[(&str, &Metrics)]) -> Vec<Check> {
    let by = |n: &str| rows.iter().find(|(l, _)| *l == n).map(|(_, m)| *m);
    let mut checks = Vec::new();
    let (Some(o), Some(a)) = (by("ordinary"), by("adaptive")) else {
        return checks;
    };
    let check = |description: String, holds: bool, expectation: Expectation| Check {
        description,
        holds,
        scenario: name.to_string(),
        expectation,
    };
    if name == "dlc-mu-split" || name == "dlc-joint" {
        checks.push(check(
            format!("{name}: adaptive has a lower μ-limited yaw-rate RMS error than ordinary"),
            a.yaw_rate_rms_error < o.yaw_rate_rms_error,
            Expectation::AdaptiveTracksYawRate,
        ));
        checks.push(check(
            format!("{name}: adaptive has a lower μ-limited sideslip RMS error than ordinary"),
            a.sideslip_rms_error < o.sideslip_rms_error,
            Expectation::AdaptiveTracksSideslip,
        ));
    }
    if name == "dlc-joint" || name == "split-mu-braking" {
        if let Some(s) = by("speed_only") {
            for (label, m) in [("ordinary", o), ("adaptive", a)] {
                checks.push(check(
                    format!("{name}: {label} has a lower max |β| than speed-only"),
                    m.max_abs_sideslip < s.max_abs_sideslip,
                    Expectation::BelowSpeedOnlySideslip(label),
                ));
            }
        }
        for (label, m) in [("ordinary", o), ("adaptive", a)] {
            checks.push(check(
                format!("{name}: {label} completes (stable recovery)"),
                m.completed,
                Expectation::Completes(label),
            ));
        }
    }
    checks
}

/// `sources`: adaptive's, then each variant's.
fn write_ablation(md: &mut String, labels: &[&str], sources: &[&Path], table: &[Vec<&Metrics>]) {
    let _ = writeln!(md, "## Ablation: each μ adaptation switched off alone\n");
    let adaptive = sources
        .first()
        .map_or(String::new(), |p| p.display().to_string());
    let _ = writeln!(
        md,
        "Each variant is `{adaptive}` with one adaptation removed in its text:\n"
    );
    let sources = sources.get(1..).unwrap_or_default();
    for (label, source) in labels.iter().skip(1).zip(sources) {
        let _ = writeln!(md, "- **{label}**: `{}`", source.display());
    }
    let _ = writeln!(
        md,
        "\nμ-limited yaw-rate RMS / sideslip RMS error, max |β| and completion; in brackets the \
         change against adaptive (positive = the variant is worse, i.e. the adaptation helps).\n"
    );
    let _ = write!(md, "| variant |");
    for name in ABLATION_SCENARIOS {
        let _ = write!(md, " {name}: γ RMS | β RMS | max \\|β\\| (°) | done |");
    }
    let _ = writeln!(md);
    let _ = writeln!(
        md,
        "|---|{}",
        "---|---|---|---|".repeat(ABLATION_SCENARIOS.len())
    );
    for (k, label) in labels.iter().enumerate() {
        let _ = write!(md, "| {label} |");
        for row in table {
            let base = row[0];
            let m = row[k];
            let change = |x: f64, b: f64| {
                if k == 0 {
                    String::new()
                } else {
                    format!(" ({})", signed_percent(-reduction(b, x)))
                }
            };
            let _ = write!(
                md,
                " {:.5}{} | {:.5}{} | {:.2} | {} |",
                m.yaw_rate_rms_error,
                change(m.yaw_rate_rms_error, base.yaw_rate_rms_error),
                m.sideslip_rms_error,
                change(m.sideslip_rms_error, base.sideslip_rms_error),
                m.max_abs_sideslip.to_degrees(),
                fmt_bool(m.completed),
            );
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(md);
}

fn write_sensitivity(
    md: &mut String,
    cases: &[SensitivityCase],
    indices: &[Vec<usize>],
    runs: &[Run],
) {
    let _ = writeln!(
        md,
        "Adaptive against ordinary when one thing changes. Speed and low-side μ vary the \
         `dlc-mu-split` scenario; the K range varies adaptive's correction output; the gain \
         factor multiplies the yaw-moment base gains and Δk ranges of both strategies alike; \
         the cornering stiffness sets both strategies' vehicle model, as written or to the \
         plant's own (the graded references always use the plant's). \
         Cells: the μ-limited yaw-rate and sideslip RMS errors, ordinary → adaptive, with the \
         reduction in brackets (positive = adaptive better, as in the scenario tables and the \
         ablation), and whether both completed.\n"
    );
    let mut kind_seen = "";
    for (case, idx) in cases.iter().zip(indices) {
        if case.kind != kind_seen {
            let _ = writeln!(md);
            let _ = write!(md, "| {} |", case.kind);
            for s in case.scenarios {
                let _ = write!(md, " {s}: γ RMS | β RMS | completed |");
            }
            let _ = writeln!(md);
            let _ = writeln!(md, "|---|{}", "---|---|---|".repeat(case.scenarios.len()));
            kind_seen = case.kind;
        }
        let _ = write!(md, "| {} |", case.value);
        for pair in idx.chunks(2) {
            let (o, a) = (&runs[pair[0]].metrics, &runs[pair[1]].metrics);
            let _ = write!(
                md,
                " {:.5} → {:.5} ({}) | {:.5} → {:.5} ({}) | {} / {} |",
                o.yaw_rate_rms_error,
                a.yaw_rate_rms_error,
                signed_percent(reduction(o.yaw_rate_rms_error, a.yaw_rate_rms_error)),
                o.sideslip_rms_error,
                a.sideslip_rms_error,
                signed_percent(reduction(o.sideslip_rms_error, a.sideslip_rms_error)),
                fmt_bool(o.completed),
                fmt_bool(a.completed),
            );
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(md);
}

/// The ordinary-control design-μ table: speed-only and adaptive as the reference rows, then
/// ordinary with its eq 5 limits at each fixed μ, on every scenario of the report.
fn write_design_mu(
    md: &mut String,
    written: Option<(&Path, Option<f64>)>,
    design: &[(f64, Vec<Metrics>)],
    speed_only: Option<&[Metrics]>,
    adaptive: Option<&[Metrics]>,
    ordinary_peak_g: Option<f64>,
) {
    let _ = writeln!(md, "### Ordinary control's design μ\n");
    // What ordinary as written assumes, read from its IR.
    let assumed = match written {
        Some((source, Some(mu))) => {
            let road = if mu >= 0.9 { " (dry asphalt)" } else { "" };
            format!("`{}` assumes μ = {mu:.2}{road}", source.display())
        }
        Some((source, None)) => format!(
            "the limits of `{}` do not read the road but are not eq 5 at one fixed μ",
            source.display()
        ),
        None => "ordinary's are fixed".to_string(),
    };
    let compared = match (speed_only.is_some(), adaptive.is_some()) {
        (true, true) => {
            " speed-only and adaptive (which uses the μ estimate) are shown for \
                         comparison."
        }
        (true, false) => " speed-only is shown for comparison.",
        (false, true) => " adaptive (which uses the μ estimate) is shown for comparison.",
        (false, false) => "",
    };
    let counted = if adaptive.is_some() {
        "the last column counts the report's expected orderings with that ordinary in place of \
         the one as written"
    } else {
        "the last column is empty: the expected orderings compare ordinary with a strategy \
         named `adaptive`, which this report does not have"
    };
    let _ = writeln!(
        md,
        "A controller that ignores the road must assume an adhesion for its eq 5 limits; \
         {assumed}. Each row below runs ordinary with its limits at a fixed μ (eq 5's form), \
         the strategy unchanged otherwise;{compared} Cells: μ-limited yaw-rate and sideslip \
         RMS error, max |β| and completion; {counted}.\n"
    );
    write_scenario_table_head(md, &["strategy"]);
    let mut row = |label: String, metrics: &[Metrics], held: String| {
        let _ = write!(md, "| {label} |");
        for m in metrics {
            write_metric_cells(md, m);
        }
        let _ = writeln!(md, " {held} |");
    };
    if let Some(m) = speed_only {
        row("speed_only".to_string(), m, String::new());
    }
    // Per design μ, how many of the orderings hold, and of how many.
    let mut held_at: Vec<(f64, usize, usize)> = Vec::new();
    for (mu, metrics) in design {
        // The report's orderings with this ordinary in place of the one as written.
        let checks: Vec<Check> = SCENARIOS
            .iter()
            .enumerate()
            .flat_map(|(s, name)| {
                let mut rows = Vec::new();
                if let Some(m) = speed_only.and_then(|m| m.get(s)) {
                    rows.push(("speed_only", m));
                }
                if let Some(m) = metrics.get(s) {
                    rows.push(("ordinary", m));
                }
                if let Some(m) = adaptive.and_then(|m| m.get(s)) {
                    rows.push(("adaptive", m));
                }
                orderings(name, &rows)
            })
            .collect();
        let held = checks.iter().filter(|c| c.holds).count();
        held_at.push((*mu, held, checks.len()));
        row(
            format!("ordinary, design μ {mu:.2}"),
            metrics,
            held_cell(&checks),
        );
    }
    if let Some(m) = adaptive {
        row("adaptive".to_string(), m, String::new());
    }
    let _ = writeln!(md);
    if let Some(peak) = ordinary_peak_g {
        let binds_below = peak / EQ5_YAW_RATE_FRACTION;
        // Reaching the limit of the μ it was written for (to rounding): it binds as written.
        let as_written = written.and_then(|(_, mu)| mu);
        let _ = match as_written {
            Some(mu) if binds_below >= mu * (1.0 - 1e-9) => writeln!(
                md,
                "Ordinary as written asks for at most {peak:.2} g (`|γ_des| vx / g`) on these \
                 scenarios: its eq 5 yaw-rate limit `{EQ5_YAW_RATE_FRACTION} μ g / vx` binds at \
                 the μ it was written for ({mu:.2}), and so at every design μ tried.\n"
            ),
            _ => writeln!(
                md,
                "Ordinary as written asks for at most {peak:.2} g (`|γ_des| vx / g`) on these \
                 scenarios, so its eq 5 yaw-rate limit `{EQ5_YAW_RATE_FRACTION} μ g / vx` binds \
                 only at a design μ below {binds_below:.2}: the rows above that are the same \
                 runs as ordinary as written.\n"
            ),
        };
    }
    let most = held_at.iter().map(|(_, held, _)| *held).max();
    let total = held_at.first().map_or(0, |(_, _, total)| *total);
    if let (Some(most), true) = (most, total > 0) {
        let at: Vec<String> = held_at
            .iter()
            .filter(|(_, held, _)| *held == most)
            .map(|(mu, _, _)| format!("{mu:.2}"))
            .collect();
        let at = if at.len() == held_at.len() {
            "at every design μ tried".to_string()
        } else if at.len() == 1 {
            format!("at μ {}", at[0])
        } else {
            format!("at μ {}", at.join(", "))
        };
        let _ = if most == total {
            writeln!(md, "All {total} orderings hold {at}.\n")
        } else {
            writeln!(
                md,
                "With none of the design μ tried do all {total} orderings hold; the most is \
                 {most} of {total}, {at}.\n"
            )
        };
    }
}

/// The head of a table with, after the `leading` columns, four cells per report scenario
/// ([`write_metric_cells`]) and a last column counting the expected orderings that hold.
fn write_scenario_table_head(md: &mut String, leading: &[&str]) {
    let _ = write!(md, "|");
    for column in leading {
        let _ = write!(md, " {column} |");
    }
    for s in SCENARIOS {
        let _ = write!(md, " {s}: γ RMS | β RMS | max \\|β\\| (°) | done |");
    }
    let _ = writeln!(md, " expected orderings that hold |");
    let _ = writeln!(
        md,
        "|{}{}---|",
        "---|".repeat(leading.len()),
        "---|".repeat(4 * SCENARIOS.len())
    );
}

/// One run's cells of a [`write_scenario_table_head`] table: μ-limited yaw-rate and sideslip
/// RMS error, max |β| and completion.
fn write_metric_cells(md: &mut String, m: &Metrics) {
    let _ = write!(
        md,
        " {:.5} | {:.5} | {:.2} | {} |",
        m.yaw_rate_rms_error,
        m.sideslip_rms_error,
        m.max_abs_sideslip.to_degrees(),
        fmt_bool(m.completed)
    );
}

/// A table cell counting the `checks` that hold and naming those that do not.
fn held_cell(checks: &[Check]) -> String {
    let held = checks.iter().filter(|c| c.holds).count();
    let failing: Vec<String> = checks
        .iter()
        .filter(|c| !c.holds)
        .map(Check::short)
        .collect();
    if checks.is_empty() {
        // A report without both ordinary and adaptive has no ordering to count.
        "none apply".to_string()
    } else if failing.is_empty() {
        format!("{held} of {}", checks.len())
    } else {
        // Escaped: a bare `|` would end the Markdown table cell.
        let failing = failing.join(", ").replace('|', "\\|");
        format!("{held} of {}; not: {failing}", checks.len())
    }
}

/// The driver table: per preview driver (the report's own first), each of the report's
/// strategies (`labels`) on every scenario, and the expected orderings under that driver.
/// `drivers` holds per driver the metrics scenario-major, strategy-minor.
fn write_drivers(md: &mut String, labels: &[&str], drivers: &[(PreviewAxis, Vec<Metrics>)]) {
    if drivers.len() < 2 {
        return;
    }
    let _ = writeln!(md, "### The driver's preview direction\n");
    let _ = writeln!(
        md,
        "Every run above is driven by a preview driver looking along the car's body \
         (`heading`): when the car yaws away from its path the preview point swings with the \
         body and the driver counter-steers. The rows below run the same strategies with a \
         driver looking along the velocity vector instead (`velocity`, also `yawc sim --driver \
         velocity`), which does not see the body rotate and keeps steering towards the path in a \
         slide. Cells: μ-limited yaw-rate and sideslip RMS error, max |β| and completion; {}.\n",
        if labels.contains(&"ordinary") && labels.contains(&"adaptive") {
            "the last column counts the report's expected orderings under each driver"
        } else {
            "the last column is empty: the expected orderings compare `ordinary` with `adaptive`"
        }
    );
    write_scenario_table_head(md, &["driver", "strategy"]);
    for (axis, metrics) in drivers {
        let per_scenario = |s: usize| -> Vec<(&str, &Metrics)> {
            labels
                .iter()
                .enumerate()
                .filter_map(|(k, l)| metrics.get(s * labels.len() + k).map(|m| (*l, m)))
                .collect()
        };
        let checks: Vec<Check> = SCENARIOS
            .iter()
            .enumerate()
            .flat_map(|(s, name)| orderings(name, &per_scenario(s)))
            .collect();
        for (k, label) in labels.iter().enumerate() {
            let _ = write!(md, "| {} | {label} |", axis.name());
            for s in 0..SCENARIOS.len() {
                if let Some(m) = metrics.get(s * labels.len() + k) {
                    write_metric_cells(md, m);
                }
            }
            let held = if k == 0 {
                held_cell(&checks)
            } else {
                String::new()
            };
            let _ = writeln!(md, " {held} |");
        }
    }
    let _ = writeln!(md);
}

/// What ordinary's design-μ rows say about `scenario`: without `speed_only_beta`, the largest
/// design μ at which it completes; with it, the largest at which its max |β| is below it; with
/// the dry-road yaw-rate error that costs (what a lower fixed μ gives away where the road is
/// good). `None` if the table was not run.
fn design_mu_finding(
    design: &[(f64, Vec<Metrics>)],
    scenario: &str,
    speed_only_beta: Option<f64>,
) -> Option<String> {
    let s = SCENARIOS.iter().position(|n| *n == scenario)?;
    let dry = SCENARIOS.iter().position(|n| *n == "dlc-dry")?;
    // The row with the largest design μ: ordinary as written (1.0) in the report's order.
    let (top_mu, top) = design.iter().max_by(|a, b| a.0.total_cmp(&b.0))?;
    let as_written = top.get(dry)?.yaw_rate_rms_error;
    let largest = |holds: &dyn Fn(&Metrics) -> bool, what: &str| -> String {
        let found = design
            .iter()
            .filter(|(_, m)| m.get(s).is_some_and(holds))
            .max_by(|a, b| a.0.total_cmp(&b.0));
        match found {
            Some((mu, m)) => format!(
                "of the design μ tried, the largest at which ordinary {what} is {mu:.2} (its \
                 dlc-dry yaw-rate error then {:.5}; at {top_mu:.1}: {as_written:.5})",
                m.get(dry).map_or(f64::NAN, |m| m.yaw_rate_rms_error)
            ),
            None => format!("ordinary {what} at none of the design μ tried"),
        }
    };
    let finding = match speed_only_beta {
        None => largest(&|m| m.completed, "completes"),
        Some(limit) => largest(
            &|m| m.completed && m.max_abs_sideslip < limit,
            "beats speed-only's max |β|",
        ),
    };
    Some(format!(
        " With its limits at a lower fixed μ (the design-μ table): {finding}."
    ))
}

/// What one run did, as the report's explanations of the orderings that do not hold give it
/// (and `tests/report_orderings.rs` pins): the correction K, the lowest μ under the car and the
/// rear slip angles over the graded span, and the peak yaw-rate demand over what the road
/// carries over the whole run.
pub struct RunFacts<'a> {
    /// The run's grading.
    pub metrics: &'a Metrics,
    /// Mean of the correction K over the graded span (1 when the span has no sample).
    pub k_mean: f64,
    /// Smallest K over the graded span.
    pub k_min: f64,
    /// Largest K over the graded span.
    pub k_max: f64,
    /// [`peak_yaw_demand_ratio`] of the run.
    pub peak_demand: f64,
    /// Lowest mean μ under the wheels over the graded span.
    pub mu_min: f64,
    /// Largest rear slip angle |α| (rad) over the graded span.
    pub rear_slip_max: f64,
}

impl<'a> RunFacts<'a> {
    /// The facts of `run`, a run of `scenario`.
    pub fn of(run: &'a Run, scenario: &Scenario) -> Self {
        let (x0, x1) = scenario.course.graded_span();
        let graded = || {
            run.trace
                .samples
                .iter()
                .filter(move |s| s.x >= x0 && s.x <= x1)
        };
        let (mut sum, mut count) = (0.0, 0usize);
        let (mut k_min, mut k_max) = (f64::INFINITY, f64::NEG_INFINITY);
        for s in graded() {
            let k = s.command.correction;
            sum += k;
            count += 1;
            k_min = k_min.min(k);
            k_max = k_max.max(k);
        }
        RunFacts {
            metrics: &run.metrics,
            k_mean: if count > 0 { sum / count as f64 } else { 1.0 },
            k_min,
            k_max,
            peak_demand: peak_yaw_demand_ratio(run),
            mu_min: graded().map(|s| s.mu_mean).fold(f64::INFINITY, f64::min),
            rear_slip_max: graded()
                .map(|s| s.sensors.alpha[2].abs().max(s.sensors.alpha[3].abs()))
                .fold(0.0, f64::max),
        }
    }
}

/// `(scenario, strategy)` → that main run with the other preview driver, and the driver.
type OtherDriver<'e> = &'e dyn Fn(&str, &str) -> Option<(PreviewAxis, Metrics)>;

/// What the explanations of the orderings that do not hold draw on.
struct Evidence<'e, 'r> {
    /// `facts(scenario, strategy)`: a main run.
    facts: &'e dyn Fn(&str, &str) -> Option<RunFacts<'r>>,
    /// `ablation(scenario, variant)`: an ablation variant's metrics.
    ablation: &'e dyn Fn(&str, &str) -> Option<Metrics>,
    /// `other_driver(scenario, strategy)`: the same run with the other preview driver.
    other_driver: OtherDriver<'e>,
    /// Ordinary's design-μ rows.
    design: &'e [(f64, Vec<Metrics>)],
    /// The parts [`held_equal`] compares in which ordinary and adaptive differ.
    differences: &'e [&'static str],
}

/// A data-driven explanation of every ordering that does not hold: what the runs, the
/// ablation and the other tables measured about its mechanism.
fn write_explanations(md: &mut String, checks: &[Check], evidence: &Evidence<'_, '_>) {
    let Evidence {
        facts,
        ablation,
        other_driver,
        design,
        differences,
    } = *evidence;
    let failing: Vec<&Check> = checks.iter().filter(|c| !c.holds).collect();
    if failing.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "## Why the orderings that do not hold do not
"
    );
    let _ = writeln!(
        md,
        "Measured in this run; the strategies are not tuned per scenario, so these are results, \
         not defects to tune away.\n"
    );
    for c in failing {
        let name = c.scenario.as_str();
        let (Some(o), Some(a)) = (facts(name, "ordinary"), facts(name, "adaptive")) else {
            continue;
        };
        let variant = |v: &str| ablation(name, v);
        match c.expectation {
            Expectation::AdaptiveTracksYawRate | Expectation::AdaptiveTracksSideslip => {
                let yaw = c.expectation == Expectation::AdaptiveTracksYawRate;
                let (what, error): (&str, fn(&Metrics) -> f64) = if yaw {
                    ("yaw-rate", |m| m.yaw_rate_rms_error)
                } else {
                    ("sideslip", |m| m.sideslip_rms_error)
                };
                let (eo, ea) = (error(o.metrics), error(a.metrics));
                let _ = write!(
                    md,
                    "- **{name}: adaptive's μ-limited {what} RMS error is {:.1} % above \
                     ordinary's** ({ea:.5} against {eo:.5}). ",
                    -reduction(eo, ea)
                );
                if yaw_rate_limit_never_bound(o.peak_demand)
                    && yaw_rate_limit_never_bound(a.peak_demand)
                {
                    // What K accounts for: measured with it fixed at 1 where that variant ran,
                    // else read from what else the two strategies' IR differ in.
                    let others = differences.join(", ");
                    let cause = match (variant("no_correction"), differences.is_empty()) {
                        (Some(v), _) if (error(&v) - eo).abs() <= 0.01 * eo => format!(
                            "the correction K accounts for the difference: with K fixed at 1 \
                             (`no_correction`, adaptive otherwise as written) the error is \
                             {:.5}, ordinary's {eo:.5}",
                            error(&v)
                        ),
                        (Some(v), true) => format!(
                            "with K fixed at 1 (`no_correction`) the error is {:.5}, ordinary's \
                             {eo:.5}",
                            error(&v)
                        ),
                        (Some(v), false) => format!(
                            "with K fixed at 1 (`no_correction`) the error is {:.5}, ordinary's \
                             {eo:.5}, so K is not the whole difference: the two differ in their \
                             {others} too",
                            error(&v)
                        ),
                        (None, true) => "the difference is the correction K".to_string(),
                        (None, false) => format!(
                            "the correction K is not the only difference: the two differ in \
                             their {others} too (see above)"
                        ),
                    };
                    let _ = write!(
                        md,
                        "The yaw-rate limits never bind here (peak γ_des / road {:.2} for \
                         ordinary, {:.2} for adaptive, below eq 5's {EQ5_YAW_RATE_FRACTION}), so \
                         both track the same reference and {cause}. ",
                        o.peak_demand, a.peak_demand
                    );
                } else {
                    let _ = write!(
                        md,
                        "Peak γ_des / road: {:.2} for ordinary, {:.2} for adaptive. ",
                        o.peak_demand, a.peak_demand
                    );
                }
                if (a.k_min < 1.0 || a.k_max > 1.0) && yaw {
                    let _ = write!(
                        md,
                        "Adaptive's K averaged {:.3} over the graded course (from {:.3} to \
                         {:.3}), so it tracks γ_des / K rather than γ_des: K is off 1 even \
                         where the stability index is near zero, unless μ sits on the \
                         correction table's middle row.",
                        a.k_mean, a.k_min, a.k_max
                    );
                } else if a.k_min < 1.0 || a.k_max > 1.0 {
                    let _ = write!(
                        md,
                        "Adaptive's K averaged {:.3} over the graded course (from {:.3} to \
                         {:.3}).",
                        a.k_mean, a.k_min, a.k_max
                    );
                } else {
                    let _ = write!(md, "Adaptive's K stayed at 1 over the graded course.");
                }
                // Said in the cause above where the limits never bound.
                let limits_bound = !(yaw_rate_limit_never_bound(o.peak_demand)
                    && yaw_rate_limit_never_bound(a.peak_demand));
                if let Some(v) = variant("no_correction").filter(|_| limits_bound) {
                    let _ = write!(
                        md,
                        " With K fixed at 1 (`no_correction`) the error is {:.5}.",
                        error(&v)
                    );
                }
                let _ = writeln!(md);
            }
            Expectation::Completes(label) | Expectation::BelowSpeedOnlySideslip(label) => {
                let Some(f) = facts(name, label) else {
                    continue;
                };
                let m = f.metrics;
                if let Expectation::Completes(_) = c.expectation {
                    let _ = write!(
                        md,
                        "- **{name}: {label} does not complete.** Its largest |β| is {:.1}° \
                         ({:.2} s outside the β–β̇ region). ",
                        m.max_abs_sideslip.to_degrees(),
                        m.time_outside_stability_region
                    );
                } else {
                    let s = facts(name, "speed_only");
                    let _ = write!(
                        md,
                        "- **{name}: {label}'s max |β| ({:.2}°) is not below speed-only's \
                         ({:.2}°).** Speed-only applies no yaw moment, and on this plant the car \
                         understeers at the limit without it; a yaw-moment control can beat \
                         that by asking for less yaw rate than the driver's steer implies, as a \
                         μ-limited reference does. ",
                        m.max_abs_sideslip.to_degrees(),
                        s.map_or(f64::NAN, |s| s.metrics.max_abs_sideslip.to_degrees())
                    );
                }
                let _ = write!(
                    md,
                    "{label} asked for up to {:.2} times the yaw rate the road carries at its \
                     lowest μ of {:.2}",
                    f.peak_demand, f.mu_min
                );
                if label != "adaptive" {
                    let _ = write!(md, " (adaptive: {:.2} times)", a.peak_demand);
                }
                if label == "ordinary" {
                    // Whether a lower design μ (the design-μ rows) gives ordinary the ordering:
                    // only then is its limit, written for another road, the lever.
                    let speed_beta = facts(name, "speed_only").map(|s| s.metrics.max_abs_sideslip);
                    let ordered = |m: &Metrics| match (c.expectation, speed_beta) {
                        (Expectation::BelowSpeedOnlySideslip(_), Some(limit)) => {
                            m.completed && m.max_abs_sideslip < limit
                        }
                        _ => m.completed,
                    };
                    let s = SCENARIOS.iter().position(|n| *n == name);
                    let lower_mu_orders = design
                        .iter()
                        .any(|(_, rows)| s.and_then(|s| rows.get(s)).is_some_and(ordered));
                    let slip = format!(
                        "rear slip angles up to {:.1}°, adaptive {:.1}°",
                        f.rear_slip_max.to_degrees(),
                        a.rear_slip_max.to_degrees()
                    );
                    let _ = if lower_mu_orders || design.is_empty() {
                        write!(
                            md,
                            ": its reference is limited for the design road, not this one, and \
                             the yaw moment that tracks it works the rear axle harder ({slip})"
                        )
                    } else {
                        write!(
                            md,
                            "; its reference is limited for the design road, not this one, but \
                             the design-μ table finds no fixed μ at which the ordering holds, so \
                             that limit does not explain it ({slip})"
                        )
                    };
                }
                let _ = write!(md, ".");
                let alone: Vec<String> = ["no_mu_limits", "no_correction"]
                    .iter()
                    .filter_map(|v| {
                        variant(v).map(|m| {
                            format!(
                                "`{v}` max |β| {:.2}°, {}",
                                m.max_abs_sideslip.to_degrees(),
                                if m.completed {
                                    "completes"
                                } else {
                                    "does not complete"
                                }
                            )
                        })
                    })
                    .collect();
                if label == "ordinary" && !alone.is_empty() {
                    let _ = write!(
                        md,
                        " Adaptive with one of its two μ adaptations of the yaw-rate loop \
                         removed: {}; ordinary has neither (nor adaptive's allocation \
                         weights and priority schedule).",
                        alone.join("; ")
                    );
                    // Which of the two, removed, loses the ordering adaptive keeps: said only
                    // when adaptive keeps it and both variants ran.
                    let speed_beta = facts(name, "speed_only").map(|s| s.metrics.max_abs_sideslip);
                    let variants = [variant("no_mu_limits"), variant("no_correction")];
                    if let (
                        Expectation::BelowSpeedOnlySideslip(_),
                        Some(limit),
                        [Some(l), Some(k)],
                    ) = (c.expectation, speed_beta, variants)
                    {
                        let above = |m: &Metrics| m.max_abs_sideslip >= limit;
                        if a.metrics.max_abs_sideslip < limit {
                            let _ = match (above(&l), above(&k)) {
                                (true, false) => write!(
                                    md,
                                    " Without its μ limits, adaptive too is above speed-only; \
                                     without its K correction it is not: the μ limits keep it \
                                     below."
                                ),
                                (false, true) => write!(
                                    md,
                                    " Without its K correction, adaptive too is above \
                                     speed-only; without its μ limits it is not: the K \
                                     correction keeps it below."
                                ),
                                (true, true) => write!(
                                    md,
                                    " Without either one of them, adaptive too is above \
                                     speed-only."
                                ),
                                (false, false) => write!(
                                    md,
                                    " Adaptive stays below speed-only with either one of them \
                                     removed."
                                ),
                            };
                        }
                    }
                }
                if label == "ordinary" {
                    let speed_only_beta = match c.expectation {
                        Expectation::BelowSpeedOnlySideslip(_) => {
                            facts(name, "speed_only").map(|s| s.metrics.max_abs_sideslip)
                        }
                        _ => None,
                    };
                    if let Some(finding) = design_mu_finding(design, name, speed_only_beta) {
                        let _ = write!(md, "{finding}");
                    }
                }
                if let Some((axis, other)) = other_driver(name, label) {
                    let _ = write!(
                        md,
                        " With the `{}` driver {label}'s max |β| is {:.2}° and it {}",
                        axis.name(),
                        other.max_abs_sideslip.to_degrees(),
                        if other.completed {
                            "completes"
                        } else {
                            "does not complete"
                        }
                    );
                    match other_driver(name, "speed_only") {
                        Some((_, s)) => {
                            let _ = write!(
                                md,
                                " (speed-only: {:.2}°).",
                                s.max_abs_sideslip.to_degrees()
                            );
                        }
                        None => {
                            let _ = write!(md, ".");
                        }
                    }
                }
                let _ = writeln!(md);
            }
        }
    }
    let _ = writeln!(md);
}

/// A metric as [`WORSE_METRICS`] lists it: name, value against the μ-limited reference (or
/// the only value), the same against the intent reference for an error graded against both,
/// decimals shown, unit.
type NamedMetric = (
    &'static str,
    fn(&Metrics) -> f64,
    Option<fn(&Metrics) -> f64>,
    usize,
    &'static str,
);

/// The error and stability metrics of the scenario tables and the reduction tables, on which a
/// lower value is better, with how they are named and shown (decimals, unit). Not among them:
/// RMS Mz (the effort) and peak γ_des / road (the demand).
const WORSE_METRICS: [NamedMetric; 10] = [
    (
        "yaw-rate RMS",
        |m| m.yaw_rate_rms_error,
        Some(|m| m.yaw_rate_rms_error_intent),
        5,
        " rad/s",
    ),
    (
        "sideslip RMS",
        |m| m.sideslip_rms_error,
        Some(|m| m.sideslip_rms_error_intent),
        5,
        " rad",
    ),
    (
        "yaw-rate max",
        |m| m.yaw_rate_max_error,
        Some(|m| m.yaw_rate_max_error_intent),
        4,
        " rad/s",
    ),
    (
        "sideslip max",
        |m| m.sideslip_max_error,
        Some(|m| m.sideslip_max_error_intent),
        5,
        " rad",
    ),
    ("path RMS", |m| m.path_rms_error, None, 3, " m"),
    ("path max", |m| m.path_max_error, None, 3, " m"),
    ("cones", |m| f64::from(m.cone_violations), None, 0, ""),
    ("max |β|", |m| m.max_abs_sideslip.to_degrees(), None, 2, "°"),
    (
        "time outside the β–β̇ region",
        |m| m.time_outside_stability_region,
        None,
        2,
        " s",
    ),
    ("speed RMS", |m| m.speed_rms_error, None, 2, " m/s"),
];

/// Every scenario-table metric on which adaptive does worse than ordinary, per scenario, with
/// the ablation variant that does best on it where one beats adaptive: what the issue asks
/// the report to say rather than leave to the tables.
fn write_adaptive_worse<'r>(
    md: &mut String,
    main: &dyn Fn(&str, &str) -> Option<&'r Metrics>,
    ablation: &dyn Fn(&str) -> Vec<(&'r str, &'r Metrics)>,
    ablated: bool,
) {
    let pairs: Vec<(&str, &Metrics, &Metrics)> = SCENARIOS
        .iter()
        .filter_map(|name| Some((*name, main(name, "ordinary")?, main(name, "adaptive")?)))
        .collect();
    if pairs.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "## Where adaptive does worse than ordinary
"
    );
    let variants_said = if ablated {
        " and, where one of the ablation variants does better than adaptive on the metric, the \
         best of them: the difference goes with the adaptation that variant removes (a hint, \
         not a measured cause, where the difference is small). The ablation runs only on \
         dlc-mu-split, dlc-joint and split-mu-braking"
    } else {
        ""
    };
    let _ = writeln!(
        md,
        "Every error and stability metric of the scenario and reduction tables on which \
         adaptive's value is above ordinary's in this run (adaptive first; RMS Mz, the effort, \
         and peak γ_des / road, the demand, are not among them), with the reduction as in \
         those tables{variants_said}. *speed RMS* is not in the tables: the error of the speed \
         control against the scenario's speed demand.\n"
    );
    for (name, o, a) in pairs {
        let variants = ablation(name);
        let mut found = Vec::new();
        // Each error graded against both references is one entry where the two agree for
        // both strategies (the limit never bound), named for both; else one per reference.
        let graded = WORSE_METRICS
            .into_iter()
            .flat_map(|(what, limited, intent, d, unit)| {
                let one = |name: String, metric: fn(&Metrics) -> f64| (name, metric, d, unit);
                match intent {
                    Some(intent) if limited(o) == intent(o) && limited(a) == intent(a) => {
                        vec![one(format!("μ-limited = intent {what}"), limited)]
                    }
                    Some(intent) => vec![
                        one(format!("μ-limited {what}"), limited),
                        one(format!("intent {what}"), intent),
                    ],
                    None => vec![one(what.to_string(), limited)],
                }
            });
        for (what, metric, decimals, unit) in graded {
            let (vo, va) = (metric(o), metric(a));
            // Worse by at least what the one-decimal percentage shows, and in the digits
            // shown.
            let shown = |v: f64| format!("{v:.decimals$}");
            let worse = if decimals == 0 {
                va > vo
            } else {
                reduction(vo, va) <= -0.05 && shown(va) != shown(vo)
            };
            if !worse {
                continue;
            }
            let mut notes = Vec::new();
            if vo > 0.0 {
                notes.push(percent(reduction(vo, va)));
            }
            let best = variants
                .iter()
                .map(|(label, m)| (*label, metric(m)))
                .filter(|(_, v)| *v < va)
                .min_by(|x, y| x.1.total_cmp(&y.1));
            if let Some((label, v)) = best {
                notes.push(format!("`{label}` {v:.decimals$}"));
            }
            let notes = if notes.is_empty() {
                String::new()
            } else {
                format!(" ({})", notes.join(", "))
            };
            found.push(format!(
                "{what} {va:.decimals$} against {vo:.decimals$}{unit}{notes}"
            ));
        }
        let listed = if found.is_empty() {
            "none".to_string()
        } else {
            found.join("; ")
        };
        let _ = writeln!(md, "- **{name}**: {listed}.");
    }
    let _ = writeln!(md);
}

fn write_checks(md: &mut String, checks: &[Check]) {
    let _ = writeln!(md, "## Orderings the comparison is expected to show\n");
    if checks.is_empty() {
        let _ = writeln!(
            md,
            "None applies to this report: they compare the strategies named `ordinary` and \
             `adaptive` (and `speed_only`), and it does not have both of the first two.\n"
        );
        return;
    }
    for c in checks {
        let mark = if c.holds {
            "holds"
        } else {
            "**does not hold**"
        };
        let _ = writeln!(md, "- {}: {mark}", c.description);
    }
    let _ = writeln!(md);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A completed run's metrics, zero but for what `set` changes.
    fn metrics(set: impl Fn(&mut Metrics)) -> Metrics {
        let mut m = Metrics {
            completed: true,
            ..Metrics::default()
        };
        set(&mut m);
        m
    }

    fn facts(m: &Metrics) -> RunFacts<'_> {
        RunFacts {
            metrics: m,
            k_mean: 0.98,
            k_min: 0.9,
            k_max: 1.03,
            peak_demand: 0.5,
            mu_min: 0.2,
            rear_slip_max: 0.01,
        }
    }

    #[test]
    fn where_adaptive_does_worse_lists_max_errors_but_not_what_prints_equal() {
        let o = metrics(|m| {
            m.yaw_rate_max_error = 0.0187;
            m.yaw_rate_max_error_intent = 0.0187;
            m.max_abs_sideslip = 0.2100_f64.to_radians();
            m.rms_yaw_moment = 100.0;
        });
        let a = metrics(|m| {
            m.yaw_rate_max_error = 0.0218;
            m.yaw_rate_max_error_intent = 0.0218;
            m.max_abs_sideslip = 0.2102_f64.to_radians();
            m.rms_yaw_moment = 200.0;
        });
        let main = |_: &str, strategy: &str| match strategy {
            "ordinary" => Some(&o),
            "adaptive" => Some(&a),
            _ => None,
        };
        let mut md = String::new();
        write_adaptive_worse(&mut md, &main, &|_| Vec::new(), false);
        let dry = md
            .lines()
            .find(|l| l.starts_with("- **dlc-dry**"))
            .expect("a line per scenario");
        assert!(
            dry.contains("μ-limited = intent yaw-rate max 0.0218 against 0.0187 rad/s"),
            "{dry}"
        );
        // 0.21° against 0.21°, and the yaw moment is effort, not error.
        assert!(!dry.contains("max |β|") && !dry.contains("Mz"), "{dry}");
        // No ablation ran: none is mentioned.
        assert!(!md.contains("ablation"), "{md}");
    }

    #[test]
    fn design_mu_says_when_rows_tie_and_when_the_limit_binds_as_written() {
        let row = vec![metrics(|_| {}); SCENARIOS.len()];
        let design: Vec<(f64, Vec<Metrics>)> = [1.0, 0.5].map(|mu| (mu, row.clone())).to_vec();
        let written = Some((Path::new("ordinary.yaw"), Some(1.0)));
        let mut md = String::new();
        write_design_mu(
            &mut md,
            written,
            &design,
            Some(&row),
            Some(&row),
            Some(0.85),
        );
        assert!(md.contains(", at every design μ tried."), "{md}");
        assert!(
            md.contains("binds at the μ it was written for (1.00)"),
            "{md}"
        );
        // Without adaptive no ordering is counted, and none is said to hold.
        let mut md = String::new();
        write_design_mu(&mut md, written, &design, None, None, Some(0.28));
        assert!(!md.contains("orderings hold"), "{md}");
        assert!(md.contains("which this report does not have"), "{md}");
        assert!(!md.contains("shown for comparison"), "{md}");
        assert!(md.contains("binds only at a design μ below 0.33"), "{md}");
    }

    /// A run whose demanded and delivered yaw moments are `moments`.
    fn run_of(moments: &[(f64, f64)]) -> Run {
        let samples = moments
            .iter()
            .map(|&(demanded, delivered)| {
                let mut s = sim::Sample::default();
                s.command.mz_des = demanded;
                s.direct_yaw_moment = delivered;
                s
            })
            .collect();
        Run {
            trace: sim::Trace { samples },
            metrics: Metrics::default(),
        }
    }

    #[test]
    fn the_yaw_moment_agreement_is_the_correlation_of_demand_and_delivery() {
        let along = run_of(&[(0.0, 1.0), (100.0, 90.0), (200.0, 210.0)]);
        assert!(yaw_moment_agreement(&along).is_some_and(|r| r > 0.99));
        let against = run_of(&[(0.0, 0.0), (100.0, -90.0), (200.0, -210.0)]);
        assert!(yaw_moment_agreement(&against).is_some_and(|r| r < -0.99));
        // No demand: nothing to agree with.
        assert_eq!(
            yaw_moment_agreement(&run_of(&[(0.0, 5.0), (0.0, 7.0)])),
            None
        );
        let rows = [
            ("ordinary", &Metrics::default()),
            ("adaptive", &Metrics::default()),
        ];
        let mut md = String::new();
        let dir = std::env::temp_dir().join("yawc-no-plots-here");
        write_scenario(
            &mut md,
            "dlc-dry",
            &rows,
            &[None, None],
            &[Some(0.9), Some(-0.88)],
            &dir,
        );
        assert!(
            md.contains("correlation of the two: adaptive -0.88)"),
            "{md}"
        );
        assert!(!md.contains("ordinary 0.90"), "{md}");
    }

    #[test]
    fn explanations_name_every_difference_and_never_compare_adaptive_with_itself() {
        let o = metrics(|m| m.yaw_rate_rms_error = 0.007);
        let a = metrics(|m| {
            m.yaw_rate_rms_error = 0.010;
            m.max_abs_sideslip = 0.02;
        });
        let s = metrics(|m| m.max_abs_sideslip = 0.01);
        let by_name = |_: &str, strategy: &str| match strategy {
            "ordinary" => Some(facts(&o)),
            "adaptive" => Some(facts(&a)),
            "speed_only" => Some(facts(&s)),
            _ => None,
        };
        let check = |scenario: &str, expectation| Check {
            description: String::new(),
            holds: false,
            scenario: scenario.to_string(),
            expectation,
        };
        let checks = [
            check("dlc-mu-split", Expectation::AdaptiveTracksYawRate),
            check("dlc-joint", Expectation::BelowSpeedOnlySideslip("adaptive")),
        ];
        let explain = |differences: &[&'static str]| {
            let mut md = String::new();
            let evidence = Evidence {
                facts: &by_name,
                ablation: &|_, _| None,
                other_driver: &|_, _| None,
                design: &[],
                differences,
            };
            write_explanations(&mut md, &checks, &evidence);
            md
        };
        let md = explain(&[]);
        assert!(md.contains("the difference is the correction K"), "{md}");
        assert!(!md.contains("(adaptive: "), "{md}");
        let md = explain(&["yaw-moment base gains"]);
        assert!(!md.contains("the difference is the correction K"), "{md}");
        assert!(
            md.contains("differ in their yaw-moment base gains too"),
            "{md}"
        );
    }
}
