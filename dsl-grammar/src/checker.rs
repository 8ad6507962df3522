//! AST → IR: name resolution, stage order, dimensions, table shapes, plausibility.
//!
//! The checker walks the whole file and collects every diagnostic it can find; it produces an
//! [`ir::Strategy`] only when there are none. `let` definitions are inlined at each use, so a
//! signal read inside a `let` is checked against the stage of the expression that uses it.

use std::collections::{HashMap, HashSet};

use crate::ast::{self, ExprKind, Span};
use crate::diagnostics::{did_you_mean, did_you_mean_or_list, nearest, Diagnostic};
use crate::ir::{self, Expr, Func, Signal, WheelSignal};
use crate::units::{parse_unit, unit_text, Dim};

/// The smallest workload floor accepted: an idle wheel weighed 1e-6 of a fully used tyre. The
/// allocator's numbers stay in range far below it (a floor of about 1e-70 is where a wheel that
/// loses its load makes the problem overflow), but no smaller floor means anything.
const MIN_WORKLOAD_FLOOR: f64 = 1e-6;
/// The largest workload floor accepted: at 1e6 every ψ is 1/4 to within 1e-6 whatever the
/// workloads (`weights equal` says that), and near 1e308 the sum of the four overflows.
const MAX_WORKLOAD_FLOOR: f64 = 1e6;

/// Most expression nodes lowered in one file (lets count at every use).
const MAX_LOWERED_NODES: usize = 1_000_000;
/// Most points at which an `xi` of schedules is evaluated (see `Checker::xi_witness`); an `xi`
/// that needs more is refused rather than left unchecked.
const MAX_XI_POINTS: usize = 1 << 18;
/// Most expression nodes evaluated in probing an `xi` (points × nodes), so that a long `xi`
/// over large schedules is refused in well under a second rather than checked for minutes.
const MAX_XI_WORK: usize = 1 << 24;

/// What probing an `xi` of schedules found (`Checker::xi_witness`).
enum XiProbe {
    /// The point, written `mu = 0.2, vx = 10 m/s`, and the value there.
    NotPositive(String, f64),
    /// More than [`MAX_XI_POINTS`] combinations of points, or more than [`MAX_XI_WORK`] nodes
    /// to evaluate over them.
    TooMany,
}
/// Deepest IR expression produced (after inlining lets); keeps every later recursive pass safe.
pub const MAX_IR_DEPTH: usize = 128;

/// Standard gravity used for the constant `g` (m/s²).
pub const GRAVITY: f64 = 9.81;

/// Where an expression is evaluated; decides which signals it may read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stage {
    /// Vehicle parameters, schedule breakpoints, membership parameters: no signals at all.
    Const,
    /// Stage 1, the road estimate `mu`.
    Road,
    /// Stage 2, the reference limits.
    Reference,
    /// Stage 3, the speed PID.
    Speed,
    /// Stage 4, the inputs of the K correction fuzzy system.
    Correction,
    /// Stage 4, the yaw-moment PID error (after K and γ0 are known).
    YawError,
    /// Stage 4, the inputs of the Δkp/Δki/Δkd fuzzy systems (after the yaw error is known).
    Tuning,
    /// Stage 5, the allocator (and fuzzy systems no stage uses).
    Allocation,
}

impl Stage {
    fn level(self) -> u8 {
        match self {
            Stage::Const => 0,
            Stage::Road => 10,
            Stage::Reference => 20,
            Stage::Speed => 30,
            Stage::Correction => 40,
            Stage::YawError => 41,
            Stage::Tuning => 42,
            Stage::Allocation => 50,
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Stage::Const => "a constant",
            Stage::Road => "the road estimate (stage 1)",
            Stage::Reference => "the reference (stage 2)",
            Stage::Speed => "speed control (stage 3)",
            Stage::Correction => "the K correction inputs (stage 4)",
            Stage::YawError => "the yaw-moment error (stage 4)",
            Stage::Tuning => "the gain-tuning fuzzy inputs (stage 4)",
            Stage::Allocation => "the allocator (stage 5)",
        }
    }
}

/// The level a signal is written at; it is readable in stages of a strictly higher level.
fn written_at(s: Signal) -> u8 {
    match s {
        Signal::Mu => 10,
        Signal::YawRateDes | Signal::SideslipDes => 20,
        Signal::FxDes => 30,
        Signal::Correction | Signal::YawRateNominal => 40,
        Signal::YawError | Signal::YawErrorRate => 41,
        _ => 0,
    }
}

fn writer(s: Signal) -> &'static str {
    match s {
        Signal::Mu => "the road estimate (stage 1)",
        Signal::YawRateDes | Signal::SideslipDes => "the reference (stage 2)",
        Signal::FxDes => "speed control (stage 3)",
        Signal::Correction | Signal::YawRateNominal => "the K correction (stage 4)",
        _ => "the yaw-moment controller (stage 4)",
    }
}

fn signal_dim(s: Signal) -> Dim {
    match s {
        Signal::Vx | Signal::Vy | Signal::VxDes => Dim::M_PER_S,
        Signal::YawRate
        | Signal::BetaDot
        | Signal::YawRateDes
        | Signal::YawRateNominal
        | Signal::YawError => Dim::PER_S,
        Signal::Beta | Signal::DeltaF | Signal::Mu | Signal::SideslipDes | Signal::Correction => {
            Dim::NONE
        }
        Signal::Ax | Signal::Ay => Dim::M_PER_S2,
        Signal::FxDes => Dim::N,
        Signal::YawErrorRate => Dim::PER_S2,
    }
}

const WHEEL_SIGNALS: [WheelSignal; 4] = [
    WheelSignal::Fz,
    WheelSignal::Mu,
    WheelSignal::Omega,
    WheelSignal::Alpha,
];

fn wheel_signal_dim(s: WheelSignal) -> Dim {
    match s {
        WheelSignal::Fz => Dim::N,
        WheelSignal::Mu | WheelSignal::Alpha => Dim::NONE,
        WheelSignal::Omega => Dim::PER_S,
    }
}

/// The built-in functions by name (`sum` over the wheels is apart: it takes a signal's name).
pub(crate) const FUNCS: [(&str, Func); 12] = [
    ("min", Func::Min),
    ("max", Func::Max),
    ("abs", Func::Abs),
    ("sgn", Func::Sgn),
    ("sqrt", Func::Sqrt),
    ("atan", Func::Atan),
    ("atan2", Func::Atan2),
    ("sin", Func::Sin),
    ("cos", Func::Cos),
    ("tan", Func::Tan),
    ("exp", Func::Exp),
    ("clamp", Func::Clamp),
];

const CONSTANTS: [&str; 2] = ["g", "pi"];

/// The seven terms of the `uniform` helper when no names are given.
pub const DEFAULT_TERMS: [&str; 7] = ["NB", "NM", "NS", "Z", "PS", "PM", "PB"];

struct ScheduleInfo {
    index: usize,
    width: usize,
    param_dim: Dim,
    value_dims: Vec<Dim>,
    /// Breakpoints and values, when the schedule checked without error.
    table: Option<(Vec<f64>, Vec<Vec<f64>>)>,
}

struct FuzzyInfo {
    index: usize,
    output_dim: Dim,
    /// Where its output's range (and unit) is written, for a diagnostic about its dimension.
    output_range: Option<Span>,
    /// The name of its output variable (`dkp` in `fuzzy f { output dkp ... }`).
    output_name: String,
}

struct Checker<'a> {
    errors: Vec<Diagnostic>,
    lets: HashMap<&'a str, &'a ast::Let>,
    let_stack: Vec<&'a str>,
    reported_cycles: HashSet<Vec<String>>,
    /// Expression nodes left to lower; bounds the work of inlining `let`s.
    budget: usize,
    /// The expression written in the file that is being lowered (depth 0).
    outermost: Span,
    /// The budget ran out and that was reported: no further diagnostics (see [`Checker::err`]).
    stopped: bool,
    /// Current depth of the lowered expression, bounded by [`MAX_IR_DEPTH`].
    depth: usize,
    depth_reported: bool,
    schedules: HashMap<&'a str, ScheduleInfo>,
    fuzzy: HashMap<&'a str, FuzzyInfo>,
}

fn r(span: Span) -> std::ops::Range<usize> {
    span.range()
}

/// A diagnostic span covering just the first word of an item (its keyword).
fn head(span: Span, word: &str) -> std::ops::Range<usize> {
    span.start..span.start + word.len()
}

/// Lower a parsed file; `Err` carries every diagnostic found.
pub fn check_file(file: &ast::File) -> Result<ir::Strategy, Vec<Diagnostic>> {
    let mut c = Checker {
        errors: Vec::new(),
        lets: HashMap::new(),
        let_stack: Vec::new(),
        reported_cycles: HashSet::new(),
        budget: MAX_LOWERED_NODES,
        outermost: Span::default(),
        stopped: false,
        depth: 0,
        depth_reported: false,
        schedules: HashMap::new(),
        fuzzy: HashMap::new(),
    };
    let strategy = c.file(file);
    if c.errors.is_empty() {
        Ok(strategy.expect("a strategy when there are no diagnostics"))
    } else {
        Err(c.errors)
    }
}

impl<'a> Checker<'a> {
    /// Record a diagnostic, unless checking has stopped: once the node budget is spent, every
    /// expression lowers to a placeholder 0 with no diagnostic of its own, and the checks that
    /// read those zeros ("`mass` must be positive") would report mistakes the file does not have.
    fn err(&mut self, d: Diagnostic) {
        if !self.stopped {
            self.errors.push(d);
        }
    }

    fn file(&mut self, file: &'a ast::File) -> Option<ir::Strategy> {
        // Pass 1: names of lets, schedules and fuzzy blocks; single items.
        let mut names: HashMap<&str, (Span, &'static str)> = HashMap::new();
        let mut vehicle: Option<(&ast::Block, Span)> = None;
        let mut reference: Option<(&ast::Reference, Span)> = None;
        let mut estimate: Option<(&ast::Estimate, Span)> = None;
        let mut allocate: Option<(&ast::Allocate, Span)> = None;
        let mut speed: Option<(&ast::Controller, Span)> = None;
        let mut yaw: Option<(&ast::Controller, Span)> = None;
        let mut fuzzy_spans: HashMap<&str, Span> = HashMap::new();
        for item in &file.items {
            match item {
                ast::Item::Vehicle(b) => {
                    self.single(&mut vehicle, b, b.span, |_| "vehicle", "`vehicle` block")
                }
                ast::Item::Reference(x) => self.single(
                    &mut reference,
                    x,
                    x.span,
                    |_| "reference",
                    "`reference` block",
                ),
                ast::Item::Estimate(x) => {
                    self.single(&mut estimate, x, x.span, |_| "estimate", "`estimate`")
                }
                ast::Item::Allocate(x) => {
                    self.single(&mut allocate, x, x.span, |_| "allocate", "`allocate` block")
                }
                ast::Item::Controller(x) => match x.stage.name.as_str() {
                    "speed" => self.single(
                        &mut speed,
                        x,
                        x.span,
                        |c| c.kind.keyword(),
                        "speed controller",
                    ),
                    "yaw_moment" => self.single(
                        &mut yaw,
                        x,
                        x.span,
                        |c| c.kind.keyword(),
                        "yaw-moment controller",
                    ),
                    other => {
                        let hint = did_you_mean(other, ["speed", "yaw_moment"])
                            .unwrap_or_else(|| "controllers are `pid speed { .. }` and `fuzzy_pid yaw_moment { .. }`".into());
                        self.err(
                            Diagnostic::new(
                                r(x.stage.span),
                                format!("unknown controller stage `{other}`"),
                            )
                            .with_label("expected `speed` or `yaw_moment`")
                            .with_hint(hint),
                        );
                    }
                },
                ast::Item::Let(l) => {
                    self.declare_name(&mut names, &l.name, "let");
                    self.lets.entry(&l.name.name).or_insert(l);
                }
                ast::Item::Schedule(s) => self.declare_name(&mut names, &s.name, "schedule"),
                ast::Item::Fuzzy(f) => {
                    if let Some(first) = fuzzy_spans.get(f.name.name.as_str()) {
                        self.err(
                            Diagnostic::new(
                                r(f.name.span),
                                format!("duplicate fuzzy block `{}`", f.name.name),
                            )
                            .with_label("defined again here")
                            .with_secondary(r(*first), "first defined here")
                            .with_hint("give each fuzzy block its own name"),
                        );
                    } else {
                        fuzzy_spans.insert(&f.name.name, f.name.span);
                    }
                }
            }
        }

        let vehicle = vehicle.map(|x| x.0);
        let reference = reference.map(|x| x.0);
        let estimate = estimate.map(|x| x.0);
        let allocate = allocate.map(|x| x.0);
        let speed = speed.map(|x| x.0);
        let yaw = yaw.map(|x| x.0);

        // Pass 2: schedules (constants only), so expressions anywhere can call them.
        let mut schedules = Vec::new();
        for item in &file.items {
            if let ast::Item::Schedule(s) = item {
                if let Some(ir) = self.schedule(s, schedules.len()) {
                    schedules.push(ir);
                }
            }
        }

        // Which stage evaluates each fuzzy block (from the yaw-moment controller's references).
        let mut fuzzy_stage: HashMap<&str, Stage> = HashMap::new();
        if let Some(y) = yaw {
            for e in &y.body.entries {
                let stage = match e.key.name.as_str() {
                    "correction" => Stage::Correction,
                    "delta_kp" | "delta_ki" | "delta_kd" => Stage::Tuning,
                    _ => continue,
                };
                if let ast::EntryValue::Expr(ast::Expr {
                    kind: ExprKind::Name(n),
                    ..
                }) = &e.value
                {
                    let slot = fuzzy_stage.entry(&n.name).or_insert(stage);
                    if stage.level() < slot.level() {
                        *slot = stage;
                    }
                }
            }
        }

        // Pass 3: fuzzy systems in definition order.
        let mut fuzzy = Vec::new();
        for item in &file.items {
            if let ast::Item::Fuzzy(f) = item {
                if self.fuzzy.contains_key(f.name.name.as_str()) {
                    continue;
                }
                let stage = fuzzy_stage
                    .get(f.name.name.as_str())
                    .copied()
                    .unwrap_or(Stage::Allocation);
                let index = fuzzy.len();
                let (sys, output_dim) = self.fuzzy_block(f, stage);
                let output_name = sys.output.name.clone();
                let output_range = f.items.iter().find_map(|item| match item {
                    ast::FuzzyItem::Output(v) => Some(v.range.span),
                    _ => None,
                });
                self.fuzzy.insert(
                    &f.name.name,
                    FuzzyInfo {
                        index,
                        output_dim,
                        output_range,
                        output_name,
                    },
                );
                fuzzy.push(sys);
            }
        }

        // Every let once on its own, so problems in unused definitions are reported too.
        for item in &file.items {
            if let ast::Item::Let(l) = item {
                self.let_stack.push(&l.name.name);
                self.expr(&l.expr, Stage::Allocation);
                self.let_stack.pop();
            }
        }

        let vehicle_ir = match vehicle {
            Some(b) => self.vehicle(b),
            None => {
                self.err(
                    Diagnostic::new(r(file.header.span), "missing `vehicle` block")
                        .with_label("this strategy has no vehicle")
                        .with_hint(
                            "add `vehicle { mass 1411 kg  ... }` with the parameters of Table 3",
                        ),
                );
                None
            }
        };
        let road_mu = match estimate {
            Some(e) => {
                if e.target.name != "mu" {
                    self.err(
                        Diagnostic::new(
                            r(e.target.span),
                            format!("cannot estimate `{}`", e.target.name),
                        )
                        .with_label("only the road adhesion `mu` is estimated")
                        .with_hint("write `estimate mu = ...`"),
                    );
                }
                let (x, d) = self.expr(&e.expr, Stage::Road);
                self.expect_dim(&e.expr, d, Dim::NONE, "the road adhesion estimate");
                x
            }
            None => Expr::Binary(
                ir::BinOp::Div,
                Box::new(Expr::Sum(WheelSignal::Mu)),
                Box::new(Expr::Const(4.0)),
            ),
        };
        let reference_ir = match reference {
            Some(x) => self.reference(x),
            None => ir::Reference {
                yaw_rate_limit: None,
                sideslip_limit: None,
            },
        };
        let speed_ir = speed.and_then(|s| self.speed(s));
        let yaw_ir = yaw.and_then(|y| self.yaw_moment(y));
        let allocation = match allocate {
            Some(a) => self.allocation(a),
            None => Some(ir::Allocation::Equal),
        };
        if let (Some(y), Some(_), Some(ir::Allocation::Equal)) = (yaw, &yaw_ir, &allocation) {
            self.yaw_moment_not_allocated(y, allocate);
        }
        if !self.errors.is_empty() {
            return None;
        }
        Some(ir::Strategy {
            name: file.header.name.name.clone(),
            description: file.header.description.text.clone(),
            vehicle: vehicle_ir?,
            schedules,
            fuzzy,
            road_mu,
            reference: reference_ir,
            speed: speed_ir,
            yaw_moment: yaw_ir,
            allocation: allocation?,
        })
    }

    /// A yaw-moment controller with the equal split, which reads only the drive force: the
    /// moment it computes would reach no wheel.
    fn yaw_moment_not_allocated(
        &mut self,
        yaw: &ast::Controller,
        allocate: Option<&ast::Allocate>,
    ) {
        let d = Diagnostic::new(
            head(yaw.span, yaw.kind.keyword()),
            "the yaw moment is never applied",
        );
        let d = match allocate {
            Some(a) => d
                .with_label("this controller's `mz_des` reaches no wheel")
                .with_secondary(head(a.span, "allocate"), "an equal split of the drive force only"),
            None => d.with_label(
                "this controller's `mz_des` reaches no wheel: without `allocate`, the torques are an equal split of the drive force",
            ),
        };
        self.err(d.with_hint(
            "the equal split ignores the yaw moment; apply it with `allocate optimal { demand_weight [1, 1]; xi 0.01; solver active_set }`, or remove the controller",
        ));
    }

    /// Record an item a strategy has at most once; `keyword` gives the word that starts an
    /// item's text (the first and the repeat may differ: `pid` and `fuzzy_pid`).
    fn single<T>(
        &mut self,
        slot: &mut Option<(&'a T, Span)>,
        x: &'a T,
        span: Span,
        keyword: impl Fn(&T) -> &'static str,
        what: &str,
    ) {
        if let Some((first_item, first)) = slot {
            self.err(
                Diagnostic::new(head(span, keyword(x)), format!("duplicate {what}"))
                    .with_label("defined again here")
                    .with_secondary(head(*first, keyword(first_item)), "first defined here")
                    .with_hint(format!("a strategy has at most one {what}; merge them")),
            );
        } else {
            *slot = Some((x, span));
        }
    }

    fn declare_name(
        &mut self,
        names: &mut HashMap<&'a str, (Span, &'static str)>,
        id: &'a ast::Ident,
        kind: &'static str,
    ) {
        let n = id.name.as_str();
        let reserved = if let Some(kind) = builtin_value(n) {
            Some(kind)
        } else if FUNCS.iter().any(|(f, _)| *f == n) || n == "sum" {
            Some("a built-in function")
        } else {
            None
        };
        if let Some(what) = reserved {
            self.err(
                Diagnostic::new(r(id.span), format!("`{n}` is {what}"))
                    .with_label(format!("a {kind} can't take this name"))
                    .with_hint("choose another name"),
            );
            return;
        }
        if let Some((first, first_kind)) = names.get(n) {
            self.err(
                Diagnostic::new(r(id.span), format!("duplicate name `{n}`"))
                    .with_label(format!("this {kind} reuses the name"))
                    .with_secondary(r(*first), format!("first defined here as a {first_kind}"))
                    .with_hint("lets and schedules share one namespace; rename one of them"),
            );
            return;
        }
        names.insert(n, (id.span, kind));
    }

    fn expect_dim(&mut self, e: &ast::Expr, got: Dim, expected: Dim, what: &str) -> bool {
        self.expect_dim_or(e, got, expected, what, None)
    }

    /// The dimension of the constant `x`, with no diagnostic (those of `x` are its setting's
    /// own, reported where it is read).
    fn probe_dim(&mut self, x: &'a ast::Expr) -> Dim {
        let (before, budget) = (self.errors.len(), self.budget);
        let (stopped, depth_reported) = (self.stopped, self.depth_reported);
        let cycles = self.reported_cycles.clone();
        let (_, d) = self.expr(x, Stage::Const);
        // As if not lowered: a cycle, the budget or the depth limit it met, and their
        // reports, are met again where `x` is read.
        self.errors.truncate(before);
        self.budget = budget;
        (self.stopped, self.depth_reported) = (stopped, depth_reported);
        self.reported_cycles = cycles;
        d
    }

    /// [`Checker::expect_dim`] with `hint` for an expression that is not a literal.
    fn expect_dim_or(
        &mut self,
        e: &ast::Expr,
        got: Dim,
        expected: Dim,
        what: &str,
        hint: Option<&str>,
    ) -> bool {
        if got.fits(expected) {
            return true;
        }
        let literal = matches!(&e.kind, ExprKind::Number { .. });
        let with_unit = matches!(&e.kind, ExprKind::Number { unit: Some(_), .. });
        let hint = bare_factor_hint(e, got, expected).unwrap_or_else(|| {
            if expected == Dim::NONE && with_unit {
                format!("{what} is a pure number: drop the unit")
            } else if literal {
                format!(
                    "{what} is in {expected}; write a unit of that dimension after the number, or a bare number in SI"
                )
            } else {
                hint.map_or_else(|| format!("{what} is in {expected}"), str::to_string)
            }
        });
        self.err(
            Diagnostic::new(r(e.span), format!("wrong dimension for {what}"))
                .with_label(format!("this is in {got}, expected {expected}"))
                .with_hint(hint),
        );
        false
    }

    // -----------------------------------------------------------------------------------------
    // Expressions

    /// Lower an expression evaluated in `stage`; on error, a diagnostic and `Const(0)`/`Any`.
    fn expr(&mut self, e: &'a ast::Expr, stage: Stage) -> (Expr, Dim) {
        if self.budget == 0 {
            return (Expr::Const(0.0), Dim::Any);
        }
        self.budget -= 1;
        if self.depth == 0 {
            self.outermost = e.span;
        }
        if self.budget == 0 {
            // The node where the budget ran out is usually a leaf deep inside some let; the
            // expression written in the file that was being lowered says more.
            self.err(
                Diagnostic::new(
                    r(self.outermost),
                    "strategy too large after inlining `let` definitions",
                )
                .with_label("checking stopped in this expression")
                .with_hint(format!(
                    "the expressions of a strategy may hold at most {MAX_LOWERED_NODES} nodes once lets are inlined; \
                     a let that uses another twice (`let b = a + a`) doubles it"
                )),
            );
            self.stopped = true;
            return (Expr::Const(0.0), Dim::Any);
        }
        if self.depth >= MAX_IR_DEPTH {
            if !self.depth_reported {
                self.depth_reported = true;
                self.err(
                    Diagnostic::new(
                        r(e.span),
                        "expression too deep after inlining `let` definitions",
                    )
                    .with_label(format!("more than {MAX_IR_DEPTH} levels deep here"))
                    .with_hint("lets that use lets that use lets...: flatten the chain"),
                );
            }
            return (Expr::Const(0.0), Dim::Any);
        }
        self.depth += 1;
        let out = self.expr_inner(e, stage);
        self.depth -= 1;
        out
    }

    fn expr_inner(&mut self, e: &'a ast::Expr, stage: Stage) -> (Expr, Dim) {
        match &e.kind {
            ExprKind::Number { value, unit, .. } => match unit {
                None => (Expr::Const(*value), Dim::Bare),
                Some(u) => match parse_unit(&u.text) {
                    Some((f, d)) => (Expr::Const(value * f), d),
                    None => {
                        self.unknown_unit(u);
                        (Expr::Const(*value), Dim::Any)
                    }
                },
            },
            ExprKind::Paren(x) => self.expr(x, stage),
            ExprKind::Neg(x) => {
                let (x, d) = self.expr(x, stage);
                (Expr::Neg(Box::new(x)), d)
            }
            ExprKind::Binary(op, a, b) => self.binary(*op, a, b, e.span, stage),
            ExprKind::Name(id) => self.name(id, stage),
            ExprKind::Wheel { signal, wheel } => {
                let ws = WHEEL_SIGNALS
                    .iter()
                    .copied()
                    .find(|s| s.name() == signal.name);
                let w = ir::Wheel::ALL
                    .iter()
                    .copied()
                    .find(|w| w.name() == wheel.name);
                let mut ok = true;
                if ws.is_none() {
                    ok = false;
                    self.err(
                        Diagnostic::new(
                            r(signal.span),
                            format!("`{}` is not a per-wheel signal", signal.name),
                        )
                        .with_label("no such per-wheel signal")
                        .with_hint(
                            did_you_mean(&signal.name, WHEEL_SIGNALS.iter().map(|s| s.name()))
                                .unwrap_or_else(|| {
                                    "per-wheel signals are fz, mu, omega, alpha".into()
                                }),
                        ),
                    );
                }
                if w.is_none() {
                    ok = false;
                    self.err(
                        Diagnostic::new(r(wheel.span), format!("unknown wheel `{}`", wheel.name))
                            .with_label("not a wheel")
                            .with_hint(
                                did_you_mean(&wheel.name, ir::Wheel::ALL.iter().map(|w| w.name()))
                                    .unwrap_or_else(|| "wheels are fl, fr, rl, rr".into()),
                            ),
                    );
                }
                if stage == Stage::Const && ok {
                    self.not_constant(e.span, &format!("{}.{}", signal.name, wheel.name));
                    return (Expr::Const(0.0), Dim::Any);
                }
                match (ws, w) {
                    (Some(s), Some(w)) => (Expr::Wheel(s, w), wheel_signal_dim(s)),
                    _ => (Expr::Const(0.0), Dim::Any),
                }
            }
            ExprKind::Call { func, args } => self.call(func, args, e.span, stage),
            ExprKind::Index {
                base,
                index,
                index_span,
            } => {
                let ExprKind::Call { func, args } = &base.kind else {
                    self.err(
                        Diagnostic::new(r(*index_span), "only a schedule call can be indexed")
                            .with_label("not a vector")
                            .with_hint(
                                "`[i]` picks a component of a vector schedule, e.g. `Wv(mu)[1]`",
                            ),
                    );
                    return (Expr::Const(0.0), Dim::Any);
                };
                match self.schedule_call(func, args, base.span, stage, Some((*index, *index_span)))
                {
                    Some(x) => x,
                    None => (Expr::Const(0.0), Dim::Any),
                }
            }
        }
    }

    fn unknown_unit(&mut self, u: &ast::Unit) {
        let (text, span) = (u.text.as_str(), u.span);
        // The first word that is not a unit (`Nm` in `Nm*s/rad`, `mu` in `3 mu*vx`).
        let word = text
            .split(['*', '/', '(', ')'])
            .map(|w| w.split('^').next().unwrap_or(w))
            .find(|w| !w.is_empty() && parse_unit(w).is_none())
            .unwrap_or(text);
        let name_kind =
            builtin_value(word).or_else(|| self.lets.contains_key(word).then_some("a let"));
        let hint = familiar_unit(text)
            .map(str::to_string)
            .or_else(|| respelt_unit(text).map(|unit| format!("did you mean `{unit}`?")))
            .or_else(|| {
                name_kind.map(|kind| {
                    format!("`{word}` is {kind}, not a unit: put `*` between the number and it")
                })
            })
            .or_else(|| familiar_unit(word).map(str::to_string))
            .or_else(|| {
                RESPELT
                    .iter()
                    .find(|(from, _)| *from == word)
                    .map(|(_, to)| format!("`{word}` is written `{to}`"))
            })
            .or_else(|| did_you_mean(word, crate::units::UNIT_NAMES))
            .or_else(|| {
                // A misspelt name after a unit (`2 N*m*gian` for the let `gain`).
                let mut names: Vec<&str> = Signal::ALL.iter().map(|s| s.name()).collect();
                names.extend(self.lets.keys().copied());
                did_you_mean(word, names)
                    .map(|hint| format!("`{word}` is not a unit; as a name, {hint}"))
            })
            .unwrap_or_else(|| {
                format!(
                    "units are {}, combined without spaces like `N*m` or `kN/rad`",
                    crate::units::UNIT_NAMES.join(", ")
                )
            });
        self.err(
            Diagnostic::new(r(span), format!("unknown unit `{text}`"))
                .with_label("not a unit")
                .with_hint(hint),
        );
    }

    fn not_constant(&mut self, span: Span, what: &str) {
        self.err(
            Diagnostic::new(r(span), format!("`{what}` is not a constant"))
                .with_label("signals can't be read here")
                .with_hint("vehicle parameters, breakpoints, ranges, gains and membership parameters are constants"),
        );
    }

    fn binary(
        &mut self,
        op: ast::BinOp,
        a: &'a ast::Expr,
        b: &'a ast::Expr,
        span: Span,
        stage: Stage,
    ) -> (Expr, Dim) {
        let (x, da) = self.expr(a, stage);
        let before = self.errors.len();
        let (y, db) = self.expr(b, stage);
        // A divisor that failed to lower stands in as 0; that zero is not the user's.
        let divisor_lowered = self.errors.len() == before;
        let (irop, dim) = match op {
            ast::BinOp::Add | ast::BinOp::Sub => {
                if !da.fits(db) {
                    let verb = if op == ast::BinOp::Add {
                        "add"
                    } else {
                        "subtract"
                    };
                    self.err(
                        Diagnostic::new(r(span), format!("cannot {verb} {da} and {db}"))
                            .with_label("the two sides have different dimensions")
                            .with_secondary(r(a.span), format!("this is in {da}"))
                            .with_secondary(r(b.span), format!("this is in {db}"))
                            .with_hint(
                                // Only the added term's number: the left side is usually
                                // the one whose dimension is meant.
                                bare_factor_hint(b, db, da).unwrap_or_else(|| {
                                    "both sides of `+` and `-` must have the same dimension"
                                        .to_string()
                                }),
                            ),
                    );
                }
                let irop = if op == ast::BinOp::Add {
                    ir::BinOp::Add
                } else {
                    ir::BinOp::Sub
                };
                // After a mismatch the sum has no dimension to trust: unknown, so that the
                // rest of a chain `a + b + c + ...` does not repeat the diagnostic.
                let dim = if da.fits(db) { da.join(db) } else { Dim::Any };
                (irop, dim)
            }
            ast::BinOp::Mul => (ir::BinOp::Mul, da.times(db)),
            ast::BinOp::Div => {
                if divisor_lowered && const_eval(&y) == Some(0.0) {
                    self.err(
                        Diagnostic::new(r(b.span), "division by zero")
                            .with_label("this is 0")
                            .with_hint("a quotient by zero is infinite at every step"),
                    );
                }
                (ir::BinOp::Div, da.per(db))
            }
            ast::BinOp::Pow => {
                if !db.is_dimensionless() {
                    self.err(
                        Diagnostic::new(r(b.span), "exponent must be dimensionless")
                            .with_label(format!("this is in {db}"))
                            .with_hint("write the exponent as a plain number"),
                    );
                }
                let dim = match (da, const_eval(&y)) {
                    (Dim::Any | Dim::Bare, _) => da,
                    (d, _) if d == Dim::NONE => Dim::NONE,
                    (d, Some(n)) if n.fract() == 0.0 && n.abs() <= 20.0 => d.powi(n as i32),
                    (d, Some(0.5)) => self.checked_sqrt(d, span),
                    (d, _) => {
                        self.err(
                            Diagnostic::new(r(span), format!("cannot raise {d} to this power"))
                                .with_label("a dimensioned base needs a constant integer exponent")
                                .with_hint("divide by a reference quantity first to make the base dimensionless"),
                        );
                        Dim::Any
                    }
                };
                (ir::BinOp::Pow, dim)
            }
        };
        // A division by a constant zero is reported above; any other operation of finite
        // constants that gives infinity or NaN is one here, at the operation.
        let zero_divisor = irop == ir::BinOp::Div && const_eval(&y) == Some(0.0);
        let negative_base = irop == ir::BinOp::Pow && const_eval(&x).is_some_and(|v| v < 0.0);
        let out = Expr::Binary(irop, Box::new(x), Box::new(y));
        if let (false, Expr::Binary(_, x, y)) = (zero_divisor, &out) {
            let hint = if negative_base {
                "a negative number to a fractional power is not a number (NaN); take the power \
                 of its size, or write the root of a square"
            } else {
                "the result is beyond the largest number (about 1.8e308)"
            };
            self.finite_operation(&out, &[x, y], span, hint);
        }
        (out, dim)
    }

    /// `e`, an operation on `operands`, as a constant that is infinite or NaN although its
    /// operands are finite constants: an error at `span` (it would be so at every step).
    fn finite_operation(&mut self, e: &Expr, operands: &[&Expr], span: Span, hint: &str) {
        let finite = |x: &Expr| const_eval(x).is_some_and(f64::is_finite);
        if !operands.iter().all(|x| finite(x)) {
            return;
        }
        if let Some(v) = const_eval(e).filter(|v| !v.is_finite()) {
            let (what, value) = if v.is_nan() {
                ("not a number", "NaN")
            } else {
                ("infinite", "infinity")
            };
            self.err(
                Diagnostic::new(r(span), format!("constant expression is {what}"))
                    .with_label(format!("evaluates to {value} at every step"))
                    .with_hint(hint),
            );
        }
    }

    fn name(&mut self, id: &'a ast::Ident, stage: Stage) -> (Expr, Dim) {
        let n = id.name.as_str();
        if let Some(l) = self.lets.get(n).copied() {
            if let Some(pos) = self.let_stack.iter().position(|x| *x == n) {
                let mut cycle: Vec<String> = self.let_stack[pos..]
                    .iter()
                    .map(|s| s.to_string())
                    .collect();
                let mut key = cycle.clone();
                key.sort();
                if self.reported_cycles.insert(key) {
                    cycle.push(n.to_string());
                    self.err(
                        Diagnostic::new(
                            r(id.span),
                            format!("definition cycle: {}", cycle.join(" -> ")),
                        )
                        .with_label(format!("`{n}` is used while it is being defined"))
                        .with_secondary(r(l.name.span), format!("`{n}` is defined here"))
                        .with_hint(
                            "a `let` can't depend on itself, directly or through other lets",
                        ),
                    );
                }
                return (Expr::Const(0.0), Dim::Any);
            }
            self.let_stack.push(&l.name.name);
            let out = self.expr(&l.expr, stage);
            self.let_stack.pop();
            return out;
        }
        if let Some(s) = Signal::ALL.iter().copied().find(|s| s.name() == n) {
            if stage == Stage::Const {
                self.not_constant(id.span, n);
                return (Expr::Const(0.0), Dim::Any);
            }
            if written_at(s) >= stage.level() {
                self.err(
                    Diagnostic::new(r(id.span), format!("`{n}` is read before it is written"))
                        .with_label(format!("read in {}", stage.describe()))
                        .with_hint(format!(
                            "`{n}` is written by {}; stages run in order and read only what earlier stages wrote",
                            writer(s)
                        )),
                );
                return (Expr::Const(0.0), signal_dim(s));
            }
            return (Expr::Signal(s), signal_dim(s));
        }
        match n {
            "g" => return (Expr::Const(GRAVITY), Dim::M_PER_S2),
            "pi" => return (Expr::Const(std::f64::consts::PI), Dim::NONE),
            _ => {}
        }
        if let Some(ws) = WHEEL_SIGNALS.iter().find(|s| s.name() == n) {
            self.err(
                Diagnostic::new(r(id.span), format!("`{n}` is a per-wheel signal"))
                    .with_label("needs a wheel")
                    .with_hint(format!(
                        "pick one wheel like `{}.fl` or add them up with `sum({})`",
                        ws.name(),
                        ws.name()
                    )),
            );
            return (Expr::Const(0.0), wheel_signal_dim(*ws));
        }
        if self.schedules.contains_key(n) {
            self.err(
                Diagnostic::new(r(id.span), format!("schedule `{n}` needs an argument"))
                    .with_label("a schedule is a function")
                    .with_hint(format!("call it, e.g. `{n}(mu)`")),
            );
            return (Expr::Const(0.0), Dim::Any);
        }
        let mut candidates: Vec<&str> = Signal::ALL.iter().map(|s| s.name()).collect();
        candidates.extend(CONSTANTS);
        candidates.extend(WHEEL_SIGNALS.iter().map(|s| s.name()));
        let lets: Vec<&str> = self.lets.keys().copied().collect();
        candidates.extend(lets);
        let hint = if crate::units::UNIT_NAMES.contains(&n) {
            format!(
                "`{n}` is a unit: a unit is one token joined to its number, without spaces, e.g. `340 N*m`, and a word in it that is no unit ends it there"
            )
        } else {
            did_you_mean(n, candidates).unwrap_or_else(|| {
                "names are signals (vx, yaw_rate, beta, mu, ...), constants (g, pi) and `let` definitions".into()
            })
        };
        let label = if self.fuzzy.contains_key(n) {
            "a fuzzy block, not a value"
        } else {
            "not a signal, constant or let"
        };
        self.err(
            Diagnostic::new(r(id.span), format!("unknown name `{n}`"))
                .with_label(label)
                .with_hint(hint),
        );
        (Expr::Const(0.0), Dim::Any)
    }

    fn call(
        &mut self,
        func: &'a ast::Ident,
        args: &'a [ast::Expr],
        span: Span,
        stage: Stage,
    ) -> (Expr, Dim) {
        let n = func.name.as_str();
        if n == "sum" {
            if args.len() != 1 {
                self.arity(func, span, 1, args.len());
                return (Expr::Const(0.0), Dim::Any);
            }
            let ExprKind::Name(arg) = &args[0].kind else {
                self.err(
                    Diagnostic::new(
                        r(args[0].span),
                        "`sum` takes the name of a per-wheel signal",
                    )
                    .with_label("not a per-wheel signal name")
                    .with_hint("write e.g. `sum(fz)` for the sum over the four wheels"),
                );
                return (Expr::Const(0.0), Dim::Any);
            };
            let Some(ws) = WHEEL_SIGNALS.iter().copied().find(|s| s.name() == arg.name) else {
                self.err(
                    Diagnostic::new(
                        r(arg.span),
                        format!("`{}` is not a per-wheel signal", arg.name),
                    )
                    .with_label("can't sum this over the wheels")
                    .with_hint(
                        did_you_mean(&arg.name, WHEEL_SIGNALS.iter().map(|s| s.name()))
                            .unwrap_or_else(|| "per-wheel signals are fz, mu, omega, alpha".into()),
                    ),
                );
                return (Expr::Const(0.0), Dim::Any);
            };
            if stage == Stage::Const {
                self.not_constant(span, &format!("sum({})", arg.name));
                return (Expr::Const(0.0), Dim::Any);
            }
            return (Expr::Sum(ws), wheel_signal_dim(ws));
        }
        if let Some((_, f)) = FUNCS.iter().find(|(name, _)| *name == n) {
            let f = *f;
            let before = self.errors.len();
            let lowered: Vec<(Expr, Dim)> = args.iter().map(|a| self.expr(a, stage)).collect();
            let args_lowered = self.errors.len() == before;
            if lowered.len() != f.arity() {
                self.arity(func, span, f.arity(), lowered.len());
                return (Expr::Const(0.0), Dim::Any);
            }
            let dims: Vec<Dim> = lowered.iter().map(|(_, d)| *d).collect();
            let dim = match f {
                Func::Min | Func::Max | Func::Clamp | Func::Atan2 => {
                    let mut joined = Dim::Bare;
                    for (i, d) in dims.iter().enumerate() {
                        if !joined.fits(*d) {
                            self.err(
                                Diagnostic::new(
                                    r(args[i].span),
                                    format!("arguments of `{n}` have different dimensions"),
                                )
                                .with_label(format!("this is in {d}, the ones before in {joined}"))
                                .with_hint(format!(
                                    "every argument of `{n}` must have the same dimension"
                                )),
                            );
                        }
                        joined = joined.join(*d);
                    }
                    if f == Func::Atan2 {
                        Dim::NONE
                    } else {
                        joined
                    }
                }
                Func::Abs => dims[0],
                Func::Sgn => Dim::NONE,
                Func::Sqrt => {
                    if let Some(v) = const_eval(&lowered[0].0).filter(|v| args_lowered && *v < 0.0)
                    {
                        self.err(
                            Diagnostic::new(r(args[0].span), "square root of a negative number")
                                .with_label(format!("this is {}", show(v)))
                                .with_hint(
                                    "the square root of a negative number is not a number (NaN)",
                                ),
                        );
                    }
                    self.checked_sqrt(dims[0], args[0].span)
                }
                Func::Atan | Func::Sin | Func::Cos | Func::Tan | Func::Exp => {
                    if !dims[0].is_dimensionless() {
                        self.err(
                            Diagnostic::new(
                                r(args[0].span),
                                format!("`{n}` needs a dimensionless argument"),
                            )
                            .with_label(format!("this is in {}", dims[0]))
                            .with_hint(
                                bare_factor_hint(&args[0], dims[0], Dim::NONE).unwrap_or_else(
                                    || {
                                        "divide by a reference quantity, or use `atan2(y, x)` for a ratio"
                                            .to_string()
                                    },
                                ),
                            ),
                        );
                    }
                    Dim::NONE
                }
            };
            let negative_root =
                f == Func::Sqrt && const_eval(&lowered[0].0).is_some_and(|v| v < 0.0);
            let out = Expr::Call(f, lowered.into_iter().map(|(e, _)| e).collect());
            if let (false, Expr::Call(_, operands)) = (negative_root, &out) {
                let operands: Vec<&Expr> = operands.iter().collect();
                self.finite_operation(
                    &out,
                    &operands,
                    span,
                    &format!(
                        "`{n}` of these arguments is beyond the largest number (about 1.8e308)"
                    ),
                );
            }
            return (out, dim);
        }
        if self.schedules.contains_key(n) {
            return self
                .schedule_call(func, args, span, stage, None)
                .unwrap_or((Expr::Const(0.0), Dim::Any));
        }
        let mut candidates: Vec<&str> = FUNCS.iter().map(|(f, _)| *f).collect();
        candidates.push("sum");
        let scheds: Vec<&str> = self.schedules.keys().copied().collect();
        candidates.extend(scheds);
        // A per-wheel signal as the only argument (`mean(mu)` in the road estimate, `peak(fz)`
        // anywhere): the call was meant over the wheels, so say how to write that, and do not
        // read the name as a scalar, which would add a second, misleading diagnostic (`fz`
        // needs a wheel, `mu` read before the estimate writes it). After the road estimate a
        // bare `mu` is the estimate, a scalar (`B2(mu)` is a schedule call).
        let wheel_argument = match args {
            [ast::Expr {
                kind: ExprKind::Name(arg),
                ..
            }] => WHEEL_SIGNALS
                .iter()
                .any(|s| s.name() == arg.name && (s.name() != "mu" || stage == Stage::Road))
                .then_some(arg.name.as_str()),
            _ => None,
        };
        let hint = match (did_you_mean(n, candidates), wheel_argument) {
            (Some(hint), _) => hint,
            (None, Some(signal)) if matches!(n, "mean" | "avg" | "average") => format!(
                "for the mean over the four wheels write `sum({signal}) / 4`"
            ),
            (None, Some(signal)) => format!(
                "`sum({signal})` is the one function over the four wheels; the others \
                 (min, max, abs, sgn, sqrt, atan, atan2, sin, cos, tan, exp, clamp) and the \
                 schedules take scalars"
            ),
            (None, None) => "functions are min, max, abs, sgn, sqrt, atan, atan2, sin, cos, tan, exp, clamp, sum, and the schedules".into(),
        };
        self.err(
            Diagnostic::new(r(func.span), format!("unknown function or schedule `{n}`"))
                .with_label("not defined")
                .with_hint(hint),
        );
        if wheel_argument.is_none() {
            for a in args {
                self.expr(a, stage);
            }
        }
        (Expr::Const(0.0), Dim::Any)
    }

    fn arity(&mut self, func: &ast::Ident, span: Span, expected: usize, found: usize) {
        let plural = |n: usize| if n == 1 { "argument" } else { "arguments" };
        self.err(
            Diagnostic::new(
                r(span),
                format!(
                    "`{}` takes {expected} {}, found {found}",
                    func.name,
                    plural(expected)
                ),
            )
            .with_label(format!("called with {found} {}", plural(found)))
            .with_hint(match func.name.as_str() {
                "min" | "max" => "nest calls for more values, e.g. `min(a, min(b, c))`".to_string(),
                "clamp" => "write `clamp(x, lo, hi)`".to_string(),
                _ => format!("pass exactly {expected} {}", plural(expected)),
            }),
        );
    }

    /// A schedule call `S(arg)` or `S(arg)[i]`; `index` is `None` for a plain call.
    fn schedule_call(
        &mut self,
        func: &'a ast::Ident,
        args: &'a [ast::Expr],
        span: Span,
        stage: Stage,
        index: Option<(usize, Span)>,
    ) -> Option<(Expr, Dim)> {
        let n = func.name.as_str();
        let Some(info) = self.schedules.get(n) else {
            self.err(
                Diagnostic::new(r(func.span), format!("unknown schedule `{n}`"))
                    .with_label("only schedules have components")
                    .maybe_hint(did_you_mean(n, self.schedules.keys().copied())),
            );
            return None;
        };
        let (sched, width, param_dim) = (info.index, info.width, info.param_dim);
        let value_dims = info.value_dims.clone();
        if stage == Stage::Const {
            // One diagnostic for the call: its argument is a signal too, as a rule, and
            // saying so again adds nothing.
            self.err(
                Diagnostic::new(r(span), format!("schedule `{n}` can't be called here"))
                    .with_label("a schedule is read at run time; a constant is needed here")
                    .with_hint("vehicle parameters, breakpoints, ranges, gains and membership parameters are constants; a gain that varies is a fuzzy `delta_k*` block, or written into the `error`"),
            );
            return None;
        }
        if args.len() != 1 {
            self.arity(func, span, 1, args.len());
            return None;
        }
        let (arg, d) = self.expr(&args[0], stage);
        if !d.fits(param_dim) {
            self.err(
                Diagnostic::new(
                    r(args[0].span),
                    format!("wrong dimension for the argument of `{n}`"),
                )
                .with_label(format!(
                    "this is in {d}, the breakpoints are in {param_dim}"
                ))
                .with_hint("pass the quantity the schedule's breakpoints are written in"),
            );
        }
        let component = match index {
            Some((i, ispan)) => {
                if i >= width {
                    self.err(
                        Diagnostic::new(r(ispan), format!("schedule `{n}` has no component {i}"))
                            .with_label(format!(
                                "`{n}` has {width} component{}",
                                if width == 1 { "" } else { "s" }
                            ))
                            .with_hint(format!(
                                "components count from 0 to {}",
                                width.saturating_sub(1)
                            )),
                    );
                    return None;
                }
                i
            }
            None if width == 1 => 0,
            None => {
                self.err(
                    Diagnostic::new(r(span), format!("schedule `{n}` has {width} components"))
                        .with_label("a vector where a number is needed")
                        .with_hint(format!(
                            "pick one component, e.g. `{n}({})[0]`",
                            source_hint(&args[0])
                        )),
                );
                return None;
            }
        };
        Some((
            Expr::Schedule {
                schedule: sched,
                component,
                arg: Box::new(arg),
            },
            // Bare breakpoint values are SI of whatever dimension the call's place needs, as
            // a bare parameter value is: the schedule's block stands apart from the formula.
            match value_dims.get(component).copied() {
                Some(Dim::Known(d)) => Dim::Known(d),
                _ => Dim::Any,
            },
        ))
    }

    /// A constant expression: value in SI and its dimension (checked against `expected`).
    fn constant(&mut self, e: &'a ast::Expr, expected: Dim, what: &str) -> Option<(f64, Dim)> {
        let before = self.errors.len();
        let (x, d) = self.expr(e, Stage::Const);
        if self.errors.len() > before {
            return None;
        }
        if !self.expect_dim(e, d, expected, what) {
            return None;
        }
        match const_eval(&x) {
            Some(v) if v.is_finite() => Some((v, d)),
            _ => {
                self.err(
                    Diagnostic::new(r(e.span), format!("{what} is not a finite number"))
                        .with_label("evaluates to infinity or NaN")
                        .with_hint("check for a division by zero"),
                );
                None
            }
        }
    }

    // -----------------------------------------------------------------------------------------
    // Vehicle

    fn vehicle(&mut self, b: &'a ast::Block) -> Option<ir::Vehicle> {
        const TOP: [(&str, Dim, f64, f64, &str); 9] = [
            ("mass", Dim::KG, 50.0, 1e5, "1411 kg"),
            ("yaw_inertia", Dim::KG_M2, 10.0, 1e6, "2031.4 kg*m^2"),
            ("cg_height", Dim::M, 0.05, 5.0, "0.54 m"),
            ("cg_to_front", Dim::M, 0.05, 10.0, "1.04 m"),
            ("cg_to_rear", Dim::M, 0.05, 10.0, "1.56 m"),
            ("track", Dim::M, 0.3, 5.0, "1.48 m"),
            ("wheel_radius", Dim::M, 0.05, 2.0, "0.3 m"),
            (
                "cornering_stiffness",
                Dim::NONE,
                0.0,
                0.0,
                "{ front 110 kN/rad; rear 95 kN/rad }",
            ),
            (
                "motor",
                Dim::NONE,
                0.0,
                0.0,
                "{ peak_torque 340 N*m; peak_power 28 kW; max_speed 1200 rpm }",
            ),
        ];
        const STIFF: [(&str, Dim, f64, f64, &str); 2] = [
            ("front", Dim::N, 1e3, 1e7, "110 kN/rad"),
            ("rear", Dim::N, 1e3, 1e7, "95 kN/rad"),
        ];
        const MOTOR: [(&str, Dim, f64, f64, &str); 3] = [
            ("peak_torque", Dim::NM, 1.0, 1e5, "340 N*m"),
            ("peak_power", Dim::W, 100.0, 1e7, "28 kW"),
            ("max_speed", Dim::PER_S, 1.0, 1e4, "1200 rpm"),
        ];
        let top = self.params(b, "vehicle", &TOP);
        let mut stiff = HashMap::new();
        let mut motor = HashMap::new();
        for e in &b.entries {
            if let ast::EntryValue::Block(inner) = &e.value {
                match e.key.name.as_str() {
                    "cornering_stiffness" => {
                        stiff = self.params(inner, "cornering_stiffness", &STIFF)
                    }
                    "motor" => motor = self.params(inner, "motor", &MOTOR),
                    _ => {}
                }
            }
        }
        let get = |m: &HashMap<&str, f64>, k: &str| m.get(k).copied();
        let v = ir::Vehicle {
            mass: get(&top, "mass")?,
            yaw_inertia: get(&top, "yaw_inertia")?,
            cg_height: get(&top, "cg_height")?,
            cg_to_front: get(&top, "cg_to_front")?,
            cg_to_rear: get(&top, "cg_to_rear")?,
            track: get(&top, "track")?,
            wheel_radius: get(&top, "wheel_radius")?,
            cornering_stiffness_front: get(&stiff, "front")?,
            cornering_stiffness_rear: get(&stiff, "rear")?,
            motor: ir::Motor {
                peak_torque: get(&motor, "peak_torque")?,
                peak_power: get(&motor, "peak_power")?,
                max_speed: get(&motor, "max_speed")?,
            },
        };
        self.vehicle_consistency(b, &v);
        Some(v)
    }

    /// Parameters plausible one by one but not together: a wheelbase no car has, a motor
    /// speed limit no road speed matches (`1200 rad/s` meant as `1200 rpm`).
    fn vehicle_consistency(&mut self, b: &'a ast::Block, v: &ir::Vehicle) {
        let value = |block: &'a ast::Block, key: &str| {
            block.entries.iter().find_map(|e| match &e.value {
                ast::EntryValue::Expr(x) if e.key.name == key => Some(x),
                _ => None,
            })
        };
        let wheelbase = v.cg_to_front + v.cg_to_rear;
        if !(0.5..=6.0).contains(&wheelbase) {
            if let (Some(front), Some(rear)) = (value(b, "cg_to_front"), value(b, "cg_to_rear")) {
                self.err(
                    Diagnostic::new(r(rear.span), "implausible wheelbase")
                        .with_label(format!(
                            "cg_to_front + cg_to_rear = {} m",
                            show(wheelbase)
                        ))
                        .with_secondary(r(front.span), "cg_to_front")
                        .with_hint("the two are the distances from the centre of gravity to each axle (a passenger car's wheelbase is 2-3.5 m); check the units"),
                );
            }
        }
        let road_speed = v.motor.max_speed * v.wheel_radius;
        if !(2.0..=150.0).contains(&road_speed) {
            let motor = b.entries.iter().find_map(|e| match &e.value {
                ast::EntryValue::Block(inner) if e.key.name == "motor" => Some(inner),
                _ => None,
            });
            if let Some(x) = motor.and_then(|m| value(m, "max_speed")) {
                let rpm = std::f64::consts::PI / 30.0;
                let hint = match &x.kind {
                    ExprKind::Number { text, unit, .. }
                        if unit.as_ref().is_none_or(|u| u.text != "rpm")
                            && (2.0..=150.0).contains(
                                &(text.parse::<f64>().unwrap_or(0.0) * rpm * v.wheel_radius),
                            ) =>
                    {
                        format!("`max_speed` is the motor's top speed, and the wheel's; did you mean `{text} rpm`?")
                    }
                    _ => "`max_speed` is the motor's top speed, and the wheel's; check the unit"
                        .to_string(),
                };
                self.err(
                    Diagnostic::new(r(x.span), "implausible motor speed limit")
                        .with_label(format!(
                            "{} rad/s at wheel_radius {} m is {} km/h of road speed",
                            show(v.motor.max_speed),
                            show(v.wheel_radius),
                            // One decimal: the bounds are 7.2 and 540 km/h.
                            show((road_speed * 36.0).round() / 10.0)
                        ))
                        .with_hint(hint),
                );
            }
        }
    }

    /// Read `key value` entries against a parameter table: unknown, duplicate, missing, wrong
    /// dimension, implausible. Blocks named in the table are only checked for presence here.
    fn params(
        &mut self,
        b: &'a ast::Block,
        what: &str,
        table: &[(&'static str, Dim, f64, f64, &str)],
    ) -> HashMap<&'static str, f64> {
        let mut seen: HashMap<&str, Span> = HashMap::new();
        let mut out = HashMap::new();
        for e in &b.entries {
            let k = e.key.name.as_str();
            let Some(&(name, dim, lo, hi, example)) = table.iter().find(|p| p.0 == k) else {
                let hint = did_you_mean(k, table.iter().map(|p| p.0)).unwrap_or_else(|| {
                    format!(
                        "`{what}` takes {}",
                        table
                            .iter()
                            .map(|p| format!("`{}`", p.0))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                });
                self.err(
                    Diagnostic::new(r(e.key.span), format!("unknown {what} parameter `{k}`"))
                        .with_label("not a parameter here")
                        .with_hint(hint),
                );
                continue;
            };
            if let Some(first) = seen.get(k) {
                self.err(
                    Diagnostic::new(r(e.key.span), format!("duplicate {what} parameter `{k}`"))
                        .with_label("given again here")
                        .with_secondary(r(*first), "first given here")
                        .with_hint("give each parameter once"),
                );
                continue;
            }
            seen.insert(name, e.key.span);
            let is_block = example.starts_with('{');
            match (&e.value, is_block) {
                (ast::EntryValue::Block(_), true) => {}
                (ast::EntryValue::Expr(x), true) => self.err(
                    Diagnostic::new(r(x.span), format!("`{k}` takes a block"))
                        .with_label("expected `{ ... }`")
                        .with_hint(format!("write `{k} {example}`")),
                ),
                (ast::EntryValue::Block(inner), false) => self.err(
                    Diagnostic::new(r(inner.span), format!("`{k}` takes a value, not a block"))
                        .with_label("unexpected block")
                        .with_hint(format!("write `{k} {example}`")),
                ),
                (ast::EntryValue::Expr(x), false) => {
                    let label = format!("`{k}`");
                    if let Some((v, _)) = self.constant(x, dim, &label) {
                        if v <= 0.0 {
                            let mut d =
                                Diagnostic::new(r(x.span), format!("`{k}` must be positive"))
                                    .with_label(format!("this is {}", as_written(x, v, dim)));
                            d = if what == "cornering_stiffness" {
                                d.with_hint("cornering stiffnesses are taken positive: N/rad per axle, both tyres together")
                            } else {
                                d.with_hint(format!("a typical value is `{k} {example}`"))
                            };
                            self.err(d);
                        } else if v < lo || v > hi {
                            self.err(
                                Diagnostic::new(
                                    r(x.span),
                                    format!("implausible {what} parameter `{k}`"),
                                )
                                .with_label(format!(
                                    "{} is outside [{}, {}] {}",
                                    as_written(x, v, dim),
                                    show(lo),
                                    show(hi),
                                    si_unit(dim)
                                ))
                                .with_hint(format!(
                                    "check the unit; a typical value is `{k} {example}`"
                                )),
                            );
                        } else {
                            out.insert(name, v);
                        }
                    }
                }
            }
        }
        let missing: Vec<(&str, &str)> = table
            .iter()
            .filter(|p| !seen.contains_key(p.0))
            .map(|p| (p.0, p.4))
            .collect();
        if !missing.is_empty() {
            let kw_span = if what == "vehicle" {
                head(b.span, "vehicle")
            } else {
                r(b.span)
            };
            let names: Vec<String> = missing.iter().map(|(n, _)| format!("`{n}`")).collect();
            let adds: Vec<String> = missing.iter().map(|(n, e)| format!("`{n} {e}`")).collect();
            self.err(
                Diagnostic::new(
                    kw_span,
                    format!(
                        "missing {what} parameter{} {}",
                        if missing.len() == 1 { "" } else { "s" },
                        names.join(", ")
                    ),
                )
                .with_label("required here")
                .with_hint(format!("add {}", adds.join(", "))),
            );
        }
        out
    }

    // -----------------------------------------------------------------------------------------
    // Reference, schedules

    fn reference(&mut self, x: &'a ast::Reference) -> ir::Reference {
        let mut out = ir::Reference {
            yaw_rate_limit: None,
            sideslip_limit: None,
        };
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for l in &x.limits {
            let t = l.target.name.as_str();
            let (dim, what) = match t {
                "yaw_rate" => (Dim::PER_S, "the yaw-rate limit"),
                "sideslip" => (Dim::NONE, "the sideslip limit"),
                _ => {
                    self.err(
                        Diagnostic::new(r(l.target.span), format!("unknown limit `{t}`"))
                            .with_label("the reference limits `yaw_rate` and `sideslip`")
                            .maybe_hint(did_you_mean(t, ["yaw_rate", "sideslip"])),
                    );
                    self.expr(&l.expr, Stage::Reference);
                    continue;
                }
            };
            if let Some(first) = seen.get(t) {
                self.err(
                    Diagnostic::new(r(l.target.span), format!("duplicate limit `{t}`"))
                        .with_label("limited again here")
                        .with_secondary(r(*first), "first limit here")
                        .with_hint("give each limit once"),
                );
                continue;
            }
            seen.insert(t, l.target.span);
            let (e, d) = self.expr(&l.expr, Stage::Reference);
            self.expect_dim(&l.expr, d, dim, what);
            if t == "yaw_rate" {
                out.yaw_rate_limit = Some(e);
            } else {
                out.sideslip_limit = Some(e);
            }
        }
        out
    }

    fn schedule(&mut self, s: &'a ast::Schedule, index: usize) -> Option<ir::Schedule> {
        let param = s.param.name.as_str();
        let param_dim = Signal::ALL
            .iter()
            .find(|x| x.name() == param)
            .map(|x| signal_dim(*x))
            .or_else(|| {
                WHEEL_SIGNALS
                    .iter()
                    .find(|x| x.name() == param)
                    .map(|x| wheel_signal_dim(*x))
            })
            .unwrap_or(Dim::Any);
        // A parameter that names no signal (`schedule B(speed)`) takes the dimension of the
        // breakpoints written with a unit: they must agree, and a call's argument must fit it.
        let param_is_signal = param_dim != Dim::Any;
        let mut param_dim = param_dim;
        let mut unit_set_by: Option<Span> = None;
        let before = self.errors.len();
        if s.entries.is_empty() {
            self.err(
                Diagnostic::new(
                    head(s.span, "schedule"),
                    format!("schedule `{}` has no breakpoints", s.name.name),
                )
                .with_label("empty schedule")
                .with_hint("write at least one `x => value` entry"),
            );
        }
        let mut breakpoints: Vec<f64> = Vec::new();
        let mut values: Vec<Vec<f64>> = Vec::new();
        let mut dims: Vec<Dim> = Vec::new();
        let mut width: Option<(usize, Span)> = None;
        let mut last: Option<(f64, &'a ast::Expr)> = None;
        for e in &s.entries {
            let expected = if param_is_signal { param_dim } else { Dim::Any };
            let at = self
                .constant(&e.at, expected, "a breakpoint")
                .filter(|&(_, d)| {
                    param_is_signal
                        || self.breakpoint_dim(
                            param,
                            e.at.span,
                            d,
                            &mut param_dim,
                            &mut unit_set_by,
                        )
                });
            if let Some((x, _)) = at {
                if let Some((prev, previous)) = last {
                    if x <= prev {
                        self.err(
                            Diagnostic::new(r(e.at.span), "schedule breakpoints must increase")
                                .with_label(format!(
                                    "{} is not greater than {}",
                                    as_written(&e.at, x, param_dim),
                                    as_written(previous, prev, param_dim)
                                ))
                                .with_secondary(r(previous.span), "previous breakpoint")
                                .with_hint(
                                    "list breakpoints in strictly increasing order, each once",
                                ),
                        );
                    }
                }
                last = Some((x, &e.at));
                breakpoints.push(x);
            }
            let comps: Vec<&'a ast::Expr> = match &e.value {
                ast::Value::Scalar(x) => vec![x],
                ast::Value::Vector(xs, _) => xs.iter().collect(),
            };
            match width {
                None => width = Some((comps.len(), e.value.span())),
                Some((w, first)) if w != comps.len() => {
                    self.err(
                        Diagnostic::new(
                            r(e.value.span()),
                            format!("schedule `{}` mixes value sizes", s.name.name),
                        )
                        .with_label(format!(
                            "{} component{} here",
                            comps.len(),
                            if comps.len() == 1 { "" } else { "s" }
                        ))
                        .with_secondary(r(first), format!("{w} here"))
                        .with_hint("every value of a schedule has the same number of components"),
                    );
                    continue;
                }
                _ => {}
            }
            let mut row = Vec::new();
            for (i, c) in comps.iter().enumerate() {
                let expected = dims.get(i).copied().unwrap_or(Dim::Any);
                if let Some((v, d)) = self.constant(c, expected, "a schedule value") {
                    row.push(v);
                    if i >= dims.len() {
                        dims.push(d);
                    } else {
                        dims[i] = dims[i].join(d);
                    }
                }
            }
            values.push(row);
        }
        let width = width.map(|w| w.0).unwrap_or(1);
        dims.resize(width, Dim::Any);
        let table = (self.errors.len() == before).then(|| (breakpoints.clone(), values.clone()));
        self.schedules.entry(&s.name.name).or_insert(ScheduleInfo {
            index,
            width,
            param_dim,
            value_dims: dims,
            table,
        });
        if self.errors.len() > before {
            return None;
        }
        Some(ir::Schedule {
            name: s.name.name.clone(),
            description: s
                .description
                .as_ref()
                .map(|d| d.text.clone())
                .unwrap_or_default(),
            breakpoints,
            values,
        })
    }

    /// The dimension check of a breakpoint of a schedule whose parameter names no signal: the
    /// first breakpoint written with a unit sets the dimension (`param_dim`), the later ones
    /// must fit it. False, with a diagnostic, when this one does not.
    fn breakpoint_dim(
        &mut self,
        param: &str,
        span: Span,
        d: Dim,
        param_dim: &mut Dim,
        unit_set_by: &mut Option<Span>,
    ) -> bool {
        match *unit_set_by {
            Some(first) if !d.fits(*param_dim) => {
                self.err(
                    Diagnostic::new(r(span), "wrong dimension for a breakpoint")
                        .with_label(format!("this is in {d}"))
                        .with_secondary(r(first), format!("this sets {param_dim}"))
                        .with_hint(format!(
                            "`{param}` names no signal, so the breakpoints are in the dimension \
                             of the first one with a unit; write them all in it"
                        )),
                );
                return false;
            }
            None if matches!(d, Dim::Known(_)) => *unit_set_by = Some(span),
            _ => {}
        }
        *param_dim = param_dim.join(d);
        true
    }

    /// A point where `xi`, read through schedule calls whose arguments are signals, is not
    /// positive: the expression is evaluated at every combination of those schedules'
    /// [`probe_points`] (at most [`MAX_XI_POINTS`]), and the point is written
    /// `mu = 0.2, vx = 10 m/s`. A check, not a proof: between the points a product of
    /// schedules can still dip.
    /// `None` when it is positive at all of them, when it is constant (checked as such), or
    /// when it reads a signal in any other way, which leaves its value unknown;
    /// [`XiProbe::TooMany`] when there are more than [`MAX_XI_POINTS`] combinations.
    fn xi_witness(&self, e: &Expr) -> Option<XiProbe> {
        let table = |index: usize| {
            self.schedules
                .values()
                .find(|info| info.index == index)
                .and_then(|info| info.table.as_ref())
        };
        // Each signal read as a schedule's argument, with the breakpoints it is read at.
        let mut axes: Vec<(&Expr, Vec<f64>)> = Vec::new();
        let mut unknown = false;
        let mut nodes = 0usize;
        let mut stack = vec![e];
        while let Some(x) = stack.pop() {
            nodes += 1;
            match x {
                Expr::Schedule { schedule, arg, .. }
                    if matches!(**arg, Expr::Signal(_) | Expr::Wheel(..) | Expr::Sum(_)) =>
                {
                    let (breakpoints, values) = table(*schedule)?;
                    let at = probe_points(breakpoints, values);
                    match axes.iter_mut().find(|(leaf, _)| **leaf == **arg) {
                        Some((_, points)) => points.extend(at),
                        None => axes.push((&**arg, at)),
                    }
                }
                Expr::Signal(_) | Expr::Wheel(..) | Expr::Sum(_) => unknown = true,
                Expr::Const(_) => {}
                Expr::Schedule { arg, .. } | Expr::Neg(arg) => stack.push(arg),
                // Right to left, so that the point names its signals in the order written.
                Expr::Binary(_, a, b) => stack.extend([&**b, &**a]),
                Expr::Call(_, args) => stack.extend(args.iter().rev()),
            }
        }
        if unknown || axes.is_empty() {
            return None;
        }
        for (_, at) in &mut axes {
            at.sort_by(f64::total_cmp);
            at.dedup();
        }
        let points = axes
            .iter()
            .try_fold(1usize, |n, (_, at)| n.checked_mul(at.len()))
            .filter(|n| *n <= MAX_XI_POINTS)
            .filter(|n| n.saturating_mul(nodes) <= MAX_XI_WORK);
        let Some(points) = points else {
            return Some(XiProbe::TooMany);
        };
        let interpolate = |index: usize, component: usize, at: f64| {
            let (breakpoints, values) = table(index)?;
            let value = |i: usize| values.get(i)?.get(component).copied();
            let above = breakpoints.iter().position(|b| *b > at);
            match above {
                Some(0) => value(0),
                None => value(breakpoints.len() - 1),
                Some(k) => {
                    let (b0, b1) = (breakpoints[k - 1], breakpoints[k]);
                    let (v0, v1) = (value(k - 1)?, value(k)?);
                    Some(v0 + (at - b0) / (b1 - b0) * (v1 - v0))
                }
            }
        };
        let mut least: Option<(String, f64)> = None;
        for n in 0..points {
            // Mixed-radix digits of `n`: one breakpoint per axis.
            let mut rest = n;
            let point: Vec<(&Expr, f64)> = axes
                .iter()
                .map(|(leaf, at)| {
                    let v = at[rest % at.len()];
                    rest /= at.len();
                    (*leaf, v)
                })
                .collect();
            let signal = |leaf: &Expr| point.iter().find(|(l, _)| *l == leaf).map(|(_, v)| *v);
            let Some(v) = eval_at(e, &signal, &interpolate) else {
                continue;
            };
            // The least value, or the first that is not a number, is the one reported.
            let worse = match &least {
                _ if !v.is_finite() => true,
                Some((_, w)) => v < *w,
                None => v <= 0.0,
            };
            if worse {
                let written: Vec<String> = point
                    .iter()
                    .map(|(leaf, v)| {
                        format!("{} = {}", leaf_name(leaf), show_in(*v, leaf_dim(leaf)))
                    })
                    .collect();
                least = Some((written.join(", "), v));
                if !v.is_finite() {
                    break;
                }
            }
        }
        least.map(|(point, v)| XiProbe::NotPositive(point, v))
    }

    // -----------------------------------------------------------------------------------------
    // Fuzzy systems

    fn fuzzy_block(&mut self, f: &'a ast::Fuzzy, stage: Stage) -> (ir::FuzzySystem, Dim) {
        let block = f.name.name.as_str();
        let mut inputs: Vec<&ast::Variable> = Vec::new();
        let mut output: Option<&ast::Variable> = None;
        let mut default_terms: Option<&ast::Terms> = None;
        let mut own_terms: HashMap<&str, &ast::Terms> = HashMap::new();
        let mut var_names: HashMap<&str, Span> = HashMap::new();
        let mut settings: HashMap<&'static str, Span> = HashMap::new();
        let mut and = ir::AndOp::Min;
        let mut implication = ir::Implication::Min;
        let aggregation = ir::Aggregation::Max;
        let mut defuzzifier = ir::Defuzzifier::Centroid { resolution: 100 };
        for item in &f.items {
            match item {
                ast::FuzzyItem::Input(v) | ast::FuzzyItem::Output(v) => {
                    if let Some(first) = var_names.get(v.name.name.as_str()) {
                        self.err(
                            Diagnostic::new(
                                r(v.name.span),
                                format!(
                                    "duplicate variable `{}` in fuzzy block `{block}`",
                                    v.name.name
                                ),
                            )
                            .with_label("declared again here")
                            .with_secondary(r(*first), "first declared here")
                            .with_hint(
                                "inputs and the output of a fuzzy block need distinct names",
                            ),
                        );
                        continue;
                    }
                    var_names.insert(&v.name.name, v.name.span);
                    if matches!(item, ast::FuzzyItem::Input(_)) {
                        inputs.push(v);
                    } else if let Some(first) = output {
                        self.err(
                            Diagnostic::new(
                                head(v.span, "output"),
                                format!("fuzzy block `{block}` has two outputs"),
                            )
                            .with_label("second output")
                            .with_secondary(r(first.name.span), "first output")
                            .with_hint("a fuzzy system has one output; split it into two blocks"),
                        );
                    } else {
                        output = Some(v);
                    }
                }
                ast::FuzzyItem::Terms(t) => match &t.target {
                    None => {
                        if self.once(&mut settings, "terms", t.span) {
                            default_terms = Some(t);
                        }
                    }
                    Some(target) => {
                        if let Some(first) = own_terms.get(target.name.as_str()) {
                            let first: &ast::Terms = first;
                            self.err(
                                Diagnostic::new(
                                    r(target.span),
                                    format!("duplicate terms for `{}`", target.name),
                                )
                                .with_label("given again here")
                                .with_secondary(head(first.span, "terms"), "first given here")
                                .with_hint("give each variable's terms once"),
                            );
                        } else {
                            own_terms.insert(&target.name, t);
                        }
                    }
                },
                ast::FuzzyItem::Setting(s) => {
                    let kw = s.kind.keyword();
                    if !self.once(&mut settings, kw, s.span) {
                        continue;
                    }
                    let v = s.value.name.as_str();
                    let options: &[&str] = match s.kind {
                        ast::SettingKind::And | ast::SettingKind::Implication => {
                            &["min", "product"]
                        }
                        ast::SettingKind::Aggregation => &["max"],
                    };
                    if !options.contains(&v) {
                        self.err(
                            Diagnostic::new(
                                r(s.value.span),
                                format!("unknown `{kw}` operator `{v}`"),
                            )
                            .with_label(format!("expected {}", options.join(" or ")))
                            .maybe_hint(
                                matlab_operator_hint(s.kind, v)
                                    .or_else(|| did_you_mean(v, options.iter().copied())),
                            ),
                        );
                        continue;
                    }
                    match (s.kind, v) {
                        (ast::SettingKind::And, "product") => and = ir::AndOp::Product,
                        (ast::SettingKind::Implication, "product") => {
                            implication = ir::Implication::Product
                        }
                        _ => {}
                    }
                }
                ast::FuzzyItem::Defuzzifier(d) => {
                    if !self.once(&mut settings, "defuzzifier", d.span) {
                        continue;
                    }
                    match d.method.name.as_str() {
                        "centroid" => {
                            let mut resolution = 100;
                            if let Some(e) = &d.resolution {
                                if let Some((v, _)) = self.constant(e, Dim::NONE, "the resolution")
                                {
                                    let most = ir::MAX_CENTROID_RESOLUTION;
                                    if v.fract() != 0.0 || !(2.0..=f64::from(most)).contains(&v) {
                                        self.err(
                                            Diagnostic::new(r(e.span), format!("resolution must be a whole number from 2 to {most}"))
                                                .with_label(format!("this is {}", show(v)))
                                                .with_hint("fuzzylite's default is 100 samples"),
                                        );
                                    } else {
                                        resolution = v as u32;
                                    }
                                }
                            }
                            defuzzifier = ir::Defuzzifier::Centroid { resolution };
                        }
                        "weighted_average" => {
                            if let Some(e) = &d.resolution {
                                self.err(
                                    Diagnostic::new(
                                        r(e.span),
                                        "`weighted_average` takes no resolution",
                                    )
                                    .with_label("only `centroid` samples the universe")
                                    .with_hint("remove `resolution ...`"),
                                );
                            }
                            defuzzifier = ir::Defuzzifier::WeightedAverage;
                        }
                        other => self.err(
                            Diagnostic::new(
                                r(d.method.span),
                                format!("unknown defuzzifier `{other}`"),
                            )
                            .with_label("expected centroid or weighted_average")
                            .maybe_hint(match other {
                                "cog" | "coa" | "centre" | "center" => Some(
                                    "the centre of gravity of the output set is `centroid`"
                                        .to_string(),
                                ),
                                "wtaver" => Some(
                                    "MATLAB's Sugeno `wtaver` is `weighted_average`".to_string(),
                                ),
                                _ => did_you_mean(other, ["centroid", "weighted_average"]),
                            }),
                        ),
                    }
                }
                ast::FuzzyItem::Table(_) | ast::FuzzyItem::If(_) => {}
            }
        }
        if inputs.is_empty() {
            self.err(
                Diagnostic::new(
                    r(f.name.span),
                    format!("fuzzy block `{block}` has no inputs"),
                )
                .with_label("no `input` declared")
                .with_hint("declare `input NAME = EXPR over [lo, hi]`"),
            );
        }
        if output.is_none() {
            self.err(
                Diagnostic::new(
                    r(f.name.span),
                    format!("fuzzy block `{block}` has no output"),
                )
                .with_label("no `output` declared")
                .with_hint("declare `output NAME over [lo, hi]`"),
            );
        }

        for (name, t) in &own_terms {
            if !var_names.contains_key(name) {
                let target = t.target.as_ref().expect("own terms have a target");
                self.err(
                    Diagnostic::new(
                        r(target.span),
                        format!("`{name}` is not a variable of `{block}`"),
                    )
                    .with_label("no input or output of this name")
                    .with_hint({
                        let mut names: Vec<&str> = var_names.keys().copied().collect();
                        names.sort_unstable();
                        did_you_mean_or_list(name, names, "inputs and the output")
                    }),
                );
            }
        }
        let ir_inputs: Vec<ir::FuzzyInput> = inputs
            .iter()
            .map(|v| {
                let terms = own_terms
                    .get(v.name.name.as_str())
                    .copied()
                    .or(default_terms);
                self.fuzzy_input(v, terms, stage)
            })
            .collect();
        let (ir_output, output_dim) = match output {
            Some(v) => {
                let terms = own_terms
                    .get(v.name.name.as_str())
                    .copied()
                    .or(default_terms);
                self.fuzzy_output(v, terms)
            }
            None => (
                ir::FuzzyOutput {
                    name: String::new(),
                    universe: [0.0, 1.0],
                    range: [0.0, 1.0],
                    terms: Vec::new(),
                },
                Dim::Any,
            ),
        };

        // Rules.
        let mut rules: Vec<ir::Rule> = Vec::new();
        let mut seen: HashMap<Vec<usize>, Span> = HashMap::new();
        let input_names: Vec<&str> = inputs.iter().map(|v| v.name.name.as_str()).collect();
        for item in &f.items {
            match item {
                ast::FuzzyItem::Table(t) => self.table(
                    t,
                    block,
                    &input_names,
                    &ir_inputs,
                    output,
                    &ir_output,
                    &mut rules,
                    &mut seen,
                ),
                ast::FuzzyItem::If(rule) => self.if_rule(
                    rule,
                    &input_names,
                    &ir_inputs,
                    output,
                    &ir_output,
                    &mut rules,
                    &mut seen,
                ),
                _ => {}
            }
        }
        let has_rule_items = f
            .items
            .iter()
            .any(|i| matches!(i, ast::FuzzyItem::Table(_) | ast::FuzzyItem::If(_)));
        if !has_rule_items {
            self.err(
                Diagnostic::new(
                    r(f.name.span),
                    format!("fuzzy block `{block}` has no rules"),
                )
                .with_label("no `rules` table and no `if` rule")
                .with_hint("add a `rules OUT[ROW, COLUMN] { ... }` table"),
            );
        }
        (
            ir::FuzzySystem {
                name: block.to_string(),
                description: f
                    .description
                    .as_ref()
                    .map(|d| d.text.clone())
                    .unwrap_or_default(),
                inputs: ir_inputs,
                output: ir_output,
                rules,
                and,
                implication,
                aggregation,
                defuzzifier,
            },
            output_dim,
        )
    }

    /// Records a once-only setting; reports a duplicate and returns false.
    fn once(
        &mut self,
        seen: &mut HashMap<&'static str, Span>,
        what: &'static str,
        span: Span,
    ) -> bool {
        if let Some(first) = seen.get(what) {
            self.err(
                Diagnostic::new(head(span, what), format!("duplicate `{what}`"))
                    .with_label("given again here")
                    .with_secondary(head(*first, what), "first given here")
                    .with_hint(format!("give `{what}` once per block")),
            );
            return false;
        }
        seen.insert(what, span);
        true
    }

    fn fuzzy_input(
        &mut self,
        v: &'a ast::Variable,
        default_terms: Option<&'a ast::Terms>,
        stage: Stage,
    ) -> ir::FuzzyInput {
        let (expr, dim) = match &v.expr {
            Some(e) => self.expr(e, stage),
            None => self.name(&v.name, stage),
        };
        let span_of_expr = v.expr.as_ref().map(|e| e.span).unwrap_or(v.name.span);
        let (range, rdim) = self
            .range_lit(&v.range, "input range")
            .unwrap_or(([0.0, 1.0], Dim::Any));
        if !rdim.fits(dim) {
            self.err(
                Diagnostic::new(
                    r(v.range.span),
                    format!("wrong dimension for the range of input `{}`", v.name.name),
                )
                .with_label(format!("this range is in {rdim}"))
                .with_secondary(r(span_of_expr), format!("the input is in {dim}"))
                .with_hint("give the range in the unit of the input's quantity"),
            );
        }
        let universe = self.universe(v).unwrap_or(range);
        // The input's own dimension first: after a wrong range unit (already reported) the
        // terms are still checked against what the input is.
        let on_range = v.universe.is_none().then(|| dim.join(rdim));
        let terms = self.terms_for(v, default_terms, universe, on_range, true);
        ir::FuzzyInput {
            name: v.name.name.clone(),
            expr,
            range,
            universe,
            terms,
        }
    }

    fn fuzzy_output(
        &mut self,
        v: &'a ast::Variable,
        default_terms: Option<&'a ast::Terms>,
    ) -> (ir::FuzzyOutput, Dim) {
        let (range, rdim) = self
            .range_lit(&v.range, "output range")
            .unwrap_or(([0.0, 1.0], Dim::Any));
        let universe = self.universe(v).unwrap_or(range);
        let on_range = v.universe.is_none().then_some(rdim);
        let terms = self.terms_for(v, default_terms, universe, on_range, false);
        (
            ir::FuzzyOutput {
                name: v.name.name.clone(),
                universe,
                range,
                terms,
            },
            rdim,
        )
    }

    fn universe(&mut self, v: &'a ast::Variable) -> Option<[f64; 2]> {
        let u = v.universe.as_ref()?;
        let (x, d) = self.range_lit(u, "universe")?;
        if !d.is_dimensionless() {
            self.err(
                Diagnostic::new(r(u.span), "the universe takes no unit")
                    .with_label(format!("this is in {d}"))
                    .with_hint("the universe is the normalised scale the terms live on, e.g. `universe [-3, 3]`; put the physical unit on `over`"),
            );
        }
        Some(x)
    }

    /// `[lo, hi] unit` → SI values, checking emptiness, order and that the width is a finite
    /// number; `what` names it (`input range`, `output range`, `universe`).
    fn range_lit(&mut self, rl: &'a ast::RangeLit, what: &str) -> Option<([f64; 2], Dim)> {
        let what = &format!("the {what}");
        let unit = match &rl.unit {
            Some(u) => match parse_unit(&u.text) {
                Some(x) => Some((x, u.span)),
                None => {
                    self.unknown_unit(u);
                    return None;
                }
            },
            None => None,
        };
        let mut vals = [0.0; 2];
        let mut dim = Dim::Any;
        for (i, e) in [&rl.lo, &rl.hi].into_iter().enumerate() {
            let (v, d) = self.constant(e, dim, what)?;
            if let Some(((f, ud), uspan)) = unit {
                if d.is_known() {
                    self.err(
                        Diagnostic::new(r(e.span), "unit given twice")
                            .with_label("this bound has its own unit")
                            .with_secondary(r(uspan), "and the range has one")
                            .with_hint("write the unit once, after the closing `]`"),
                    );
                    return None;
                }
                vals[i] = v * f;
                dim = ud;
            } else {
                vals[i] = v;
                dim = dim.join(d);
            }
        }
        let name = what.trim_start_matches("the ");
        if vals[0] == vals[1] {
            self.err(
                Diagnostic::new(r(rl.span), format!("empty {name}"))
                    .with_label(format!("both ends are {}", show(vals[0])))
                    .with_hint("a range needs lo < hi"),
            );
            return None;
        }
        if vals[0] > vals[1] {
            self.err(
                Diagnostic::new(r(rl.span), format!("inverted {name}"))
                    .with_label(format!(
                        "{} is greater than {}",
                        show(vals[0]),
                        show(vals[1])
                    ))
                    .with_hint(format!(
                        "write it as [{}, {}]",
                        show(vals[1]),
                        show(vals[0])
                    )),
            );
            return None;
        }
        if !(vals[1] - vals[0]).is_finite() {
            self.err(
                Diagnostic::new(r(rl.span), format!("{name} too wide"))
                    .with_label(format!(
                        "its width {} - ({}) is beyond the largest number",
                        show(vals[1]),
                        show(vals[0])
                    ))
                    .with_hint(
                        "scaling onto it would give infinities: narrow it to the values met",
                    ),
            );
            return None;
        }
        Some((vals, dim))
    }

    /// The terms of a variable over `universe`; `on_range` is the dimension of the physical
    /// range when the variable has no `universe` of its own, so that its terms live on the
    /// range, in SI, and their parameters may carry units.
    fn terms_for(
        &mut self,
        v: &'a ast::Variable,
        default_terms: Option<&'a ast::Terms>,
        universe: [f64; 2],
        on_range: Option<Dim>,
        is_input: bool,
    ) -> Vec<ir::Term> {
        let Some(t) = default_terms else {
            self.err(
                Diagnostic::new(r(v.name.span), format!("no terms for `{}`", v.name.name))
                    .with_label("this variable has no linguistic terms")
                    .with_hint(
                        "add `terms uniform` (the seven NB..PB) to the variable or to the block",
                    ),
            );
            return Vec::new();
        };
        let mut out: Vec<ir::Term> = Vec::new();
        let mut names: HashMap<&str, Span> = HashMap::new();
        let mut dup = |c: &mut Checker<'a>, id: &'a ast::Ident| -> bool {
            if let Some(first) = names.get(id.name.as_str()) {
                c.err(
                    Diagnostic::new(r(id.span), format!("duplicate term `{}`", id.name))
                        .with_label("defined again here")
                        .with_secondary(r(*first), "first defined here")
                        .with_hint("each term of a variable needs its own name"),
                );
                return true;
            }
            names.insert(&id.name, id.span);
            false
        };
        match &t.kind {
            ast::TermsKind::Uniform(ids) => {
                let list: Vec<(String, Option<&ast::Ident>)> = if ids.is_empty() {
                    DEFAULT_TERMS
                        .iter()
                        .map(|s| (s.to_string(), None))
                        .collect()
                } else {
                    ids.iter().map(|i| (i.name.clone(), Some(i))).collect()
                };
                if list.len() < 2 {
                    self.err(
                        Diagnostic::new(r(t.span), "`uniform` needs at least two terms")
                            .with_label("one term can't partition a universe")
                            .with_hint("list two or more names, or none for the seven NB..PB"),
                    );
                    return Vec::new();
                }
                for (_, id) in &list {
                    if let Some(id) = id {
                        dup(self, id);
                    }
                }
                let n = list.len();
                let step = (universe[1] - universe[0]) / (n - 1) as f64;
                let c = |i: usize| universe[0] + step * i as f64;
                for (i, (name, _)) in list.into_iter().enumerate() {
                    let membership = if i == 0 {
                        ir::Membership::ShoulderLeft { a: c(0), b: c(1) }
                    } else if i == n - 1 {
                        ir::Membership::ShoulderRight {
                            a: c(n - 2),
                            b: c(n - 1),
                        }
                    } else {
                        ir::Membership::Triangle {
                            a: c(i - 1),
                            b: c(i),
                            c: c(i + 1),
                        }
                    };
                    out.push(ir::Term { name, membership });
                }
            }
            ast::TermsKind::Explicit { terms, .. } => {
                if terms.is_empty() {
                    self.err(
                        Diagnostic::new(r(t.span), "empty term set")
                            .with_label("no terms inside `{ }`")
                            .with_hint("define terms like `Z triangle(-1, 0, 1)`"),
                    );
                }
                let mut all_valid = true;
                for td in terms {
                    if dup(self, &td.name) {
                        continue;
                    }
                    // A term whose shape was refused keeps its name, with a stand-in shape
                    // over the whole universe, so that its uses in the rules raise nothing more.
                    let membership = self.membership(td, universe, on_range).unwrap_or_else(|| {
                        all_valid = false;
                        ir::Membership::Triangle {
                            a: universe[0],
                            b: 0.5 * (universe[0] + universe[1]),
                            c: universe[1],
                        }
                    });
                    out.push(ir::Term {
                        name: td.name.name.clone(),
                        membership,
                    });
                }
                // An input value no term covers fires no rule. (A gap in the output universe
                // only narrows what the output can reach, which may be intended.)
                if is_input && all_valid && out.len() == terms.len() {
                    if let Some((a, b)) = coverage_gap(&out, universe) {
                        self.err(
                            Diagnostic::new(r(t.span), format!("the terms of `{}` leave a gap", v.name.name))
                                .with_label(format!("no term covers ({}, {})", show(a), show(b)))
                                .with_hint("no rule can fire for inputs in the gap; widen a neighbouring term or add one"),
                        );
                    }
                }
            }
        }
        out
    }

    fn membership(
        &mut self,
        td: &'a ast::TermDef,
        universe: [f64; 2],
        on_range: Option<Dim>,
    ) -> Option<ir::Membership> {
        const SHAPES: [(&str, usize, &str); 5] = [
            ("triangle", 3, "triangle(a, b, c)"),
            ("trapezoid", 4, "trapezoid(a, b, c, d)"),
            ("gaussian", 2, "gaussian(mean, sigma)"),
            ("shoulder_left", 2, "shoulder_left(a, b)"),
            ("shoulder_right", 2, "shoulder_right(a, b)"),
        ];
        let shape = td.shape.name.as_str();
        let Some(&(_, arity, usage)) = SHAPES.iter().find(|s| s.0 == shape) else {
            self.err(
                Diagnostic::new(r(td.shape.span), format!("unknown membership function `{shape}`"))
                    .with_label("not a membership shape")
                    .with_hint(did_you_mean(shape, SHAPES.iter().map(|s| s.0)).unwrap_or_else(|| {
                        "shapes are triangle, trapezoid, gaussian, shoulder_left, shoulder_right".into()
                    })),
            );
            return None;
        };
        if td.args.len() != arity {
            self.err(
                Diagnostic::new(
                    r(td.span),
                    format!(
                        "`{shape}` takes {arity} parameters, found {}",
                        td.args.len()
                    ),
                )
                .with_label("wrong number of parameters")
                .with_hint(format!("write `{usage}`")),
            );
            return None;
        }
        let mut p = Vec::new();
        for a in &td.args {
            if let Some(d) = on_range.filter(|d| d.is_known()) {
                p.push(self.constant(a, d, "a membership parameter")?.0);
                continue;
            }
            // On a universe a parameter is a pure number; on a range without a unit, of a
            // variable whose dimension is not known here (an output's comes from where it is
            // used), it takes no unit either.
            let (v, d) = self.constant(a, Dim::Any, "a membership parameter")?;
            let (refused, message, hint) = match on_range {
                Some(_) => (
                    d.is_known(),
                    "a unit on a term of a range without one",
                    "the range has no unit, so its terms' parameters take none: write the unit on the range (`over [lo, hi] UNIT`) or drop it here",
                ),
                None => (
                    !d.is_dimensionless(),
                    "wrong dimension for a membership parameter",
                    "on a `universe` the terms' parameters are pure numbers: drop the unit, or drop the `universe` to write the terms on the range in its unit",
                ),
            };
            if refused {
                self.err(
                    Diagnostic::new(r(a.span), message)
                        .with_label(format!("this is in {d}"))
                        .with_hint(hint),
                );
                return None;
            }
            p.push(v);
        }
        // Where the parameters live, for the messages below.
        let shown = |u: [f64; 2]| match on_range {
            Some(d) => format!("[{}, {}]", show(u[0]), show_in(u[1], d)),
            None => format!("[{}, {}]", show(u[0]), show(u[1])),
        };
        let hint = match on_range {
            Some(d) if !d.is_dimensionless() => format!(
                "with no `universe`, the terms live on the range itself, in SI ({d}): write a unit on each parameter (`20 km/h`), or give the variable a `universe`"
            ),
            Some(_) => "with no `universe`, the terms live on the range itself".to_string(),
            None => {
                "membership parameters are on the normalised universe, not the physical range"
                    .to_string()
            }
        };
        let bad = |c: &mut Checker, msg: &str| {
            c.err(
                Diagnostic::new(
                    r(td.span),
                    format!("invalid `{shape}` for term `{}`", td.name.name),
                )
                .with_label(msg.to_string())
                .with_hint(format!("write `{usage}`")),
            );
        };
        let (m, support) = match shape {
            "triangle" => {
                if !(p[0] <= p[1] && p[1] <= p[2] && p[0] < p[2]) {
                    bad(self, "needs a <= b <= c and a < c");
                    return None;
                }
                (
                    ir::Membership::Triangle {
                        a: p[0],
                        b: p[1],
                        c: p[2],
                    },
                    (p[0], p[2]),
                )
            }
            "trapezoid" => {
                if !(p[0] <= p[1] && p[1] <= p[2] && p[2] <= p[3] && p[0] < p[3]) {
                    bad(self, "needs a <= b <= c <= d and a < d");
                    return None;
                }
                (
                    ir::Membership::Trapezoid {
                        a: p[0],
                        b: p[1],
                        c: p[2],
                        d: p[3],
                    },
                    (p[0], p[3]),
                )
            }
            "gaussian" => {
                if p[1] <= 0.0 {
                    bad(self, "sigma must be positive");
                    return None;
                }
                (
                    ir::Membership::Gaussian {
                        mean: p[0],
                        sigma: p[1],
                    },
                    (p[0] - 4.0 * p[1], p[0] + 4.0 * p[1]),
                )
            }
            "shoulder_left" => {
                if p[0] >= p[1] {
                    bad(self, "needs a < b");
                    return None;
                }
                (
                    ir::Membership::ShoulderLeft { a: p[0], b: p[1] },
                    (f64::NEG_INFINITY, p[1]),
                )
            }
            _ => {
                if p[0] >= p[1] {
                    bad(self, "needs a < b");
                    return None;
                }
                (
                    ir::Membership::ShoulderRight { a: p[0], b: p[1] },
                    (p[0], f64::INFINITY),
                )
            }
        };
        if support.1 <= universe[0] || support.0 >= universe[1] {
            self.err(
                Diagnostic::new(
                    r(td.span),
                    format!("term `{}` lies outside the universe", td.name.name),
                )
                .with_label(format!("no membership inside {}", shown(universe)))
                .with_hint(hint),
            );
            return None;
        }
        // Where the term is fully true: a core beyond the universe leaves the term at a
        // fraction of its height everywhere it is used, the mark of range values written on the
        // universe (`shoulder_right(2, 30)` on [-3, 3]).
        let core = match m {
            ir::Membership::Triangle { b, .. } => (b, b),
            ir::Membership::Trapezoid { b, c, .. } => (b, c),
            ir::Membership::Gaussian { mean, .. } => (mean, mean),
            ir::Membership::ShoulderLeft { a, .. } => (f64::NEG_INFINITY, a),
            ir::Membership::ShoulderRight { b, .. } => (b, f64::INFINITY),
        };
        if core.1 < universe[0] || core.0 > universe[1] {
            let at = if core.0 > universe[1] { core.0 } else { core.1 };
            self.err(
                Diagnostic::new(
                    r(td.span),
                    format!(
                        "term `{}` is nowhere fully true inside the universe",
                        td.name.name
                    ),
                )
                .with_label(format!(
                    "its membership reaches 1 only at {}, outside {}",
                    show(at),
                    shown(universe)
                ))
                .with_hint(hint),
            );
            return None;
        }
        Some(m)
    }

    #[allow(clippy::too_many_arguments)]
    fn table(
        &mut self,
        t: &'a ast::RuleTable,
        block: &str,
        input_names: &[&str],
        inputs: &[ir::FuzzyInput],
        output: Option<&'a ast::Variable>,
        ir_output: &ir::FuzzyOutput,
        rules: &mut Vec<ir::Rule>,
        seen: &mut HashMap<Vec<usize>, Span>,
    ) {
        let before = self.errors.len();
        if let Some(o) = output {
            if t.output.name != o.name.name {
                self.err(
                    Diagnostic::new(
                        r(t.output.span),
                        format!("`{}` is not the output of `{block}`", t.output.name),
                    )
                    .with_label("rules conclude on the block's output")
                    .with_secondary(r(o.name.span), format!("the output is `{}`", o.name.name))
                    .with_hint(format!("write `rules {}[...]`", o.name.name)),
                );
            }
        }
        if t.axes.len() != 2 {
            self.err(
                Diagnostic::new(
                    head(t.span, "rules"),
                    format!("a rule table needs two inputs, found {}", t.axes.len()),
                )
                .with_label("expected `[ROW_INPUT, COLUMN_INPUT]`")
                .with_hint(
                    "write single-input or three-input rules as `if x is A and ... then out is B`",
                ),
            );
            return;
        }
        let mut axis = [0usize; 2];
        for (i, a) in t.axes.iter().enumerate() {
            match input_names.iter().position(|n| *n == a.name) {
                Some(k) => axis[i] = k,
                None => {
                    self.err(
                        Diagnostic::new(
                            r(a.span),
                            format!("`{}` is not an input of `{block}`", a.name),
                        )
                        .with_label("unknown input")
                        .with_hint(did_you_mean_or_list(
                            &a.name,
                            input_names.iter().copied(),
                            "inputs",
                        )),
                    );
                }
            }
        }
        if self.errors.len() > before {
            return;
        }
        if axis[0] == axis[1] {
            self.err(
                Diagnostic::new(
                    r(t.axes[1].span),
                    format!("the table uses input `{}` twice", t.axes[1].name),
                )
                .with_label("rows and columns need different inputs")
                .with_hint("name the row input first and the column input second"),
            );
            return;
        }
        if input_names.len() != 2 {
            self.err(
                Diagnostic::new(
                    r(t.axes[0].span.to(t.axes[1].span)),
                    format!("fuzzy block `{block}` has {} inputs", input_names.len()),
                )
                .with_label("a table covers exactly two")
                .with_hint("use `if ... then ...` rules for blocks with other than two inputs"),
            );
            return;
        }
        let (row_in, col_in) = (&inputs[axis[0]], &inputs[axis[1]]);
        let term_index = |v: &ir::FuzzyInput, n: &str| v.terms.iter().position(|t| t.name == n);
        // A first row without its `:` reads as more header: say so once, not a repeat per cell.
        let width = col_in.terms.len();
        if let Some(label) = t.header.get(width).filter(|h| {
            t.header.len() == 2 * width + 1
                && t.header[..width]
                    .iter()
                    .all(|c| term_index(col_in, &c.name).is_some())
                && term_index(row_in, &h.name).is_some()
        }) {
            self.missing_row_colon(label, "more of the header");
            return;
        }
        // A header of the right terms in the wrong case (`nb nm ns z ...`): one diagnostic,
        // not one per term.
        let unknown: Vec<&ast::Ident> = t
            .header
            .iter()
            .filter(|h| term_index(col_in, &h.name).is_none())
            .collect();
        let cased = |h: &&ast::Ident| {
            col_in
                .terms
                .iter()
                .any(|t| t.name.eq_ignore_ascii_case(&h.name))
        };
        if unknown.len() > 1 && unknown.iter().all(cased) {
            let names: Vec<&str> = col_in.terms.iter().map(|t| t.name.as_str()).collect();
            let span = Span::new(unknown[0].span.start, unknown[unknown.len() - 1].span.end);
            self.err(
                Diagnostic::new(
                    r(span),
                    format!("terms of `{}` in the wrong case", col_in.name),
                )
                .with_label(format!("{} of the header's terms", unknown.len()))
                .with_hint(format!(
                    "term names are case-sensitive: write them as declared, {}",
                    names.join(" ")
                )),
            );
            return;
        }
        // Header: the column input's terms, each once.
        let mut unknown_heads: Vec<&ast::Ident> = Vec::new();
        let mut cols: Vec<Option<usize>> = Vec::new();
        let mut col_seen: HashMap<usize, Span> = HashMap::new();
        for h in &t.header {
            match term_index(col_in, &h.name) {
                Some(k) => {
                    if let Some(first) = col_seen.get(&k) {
                        self.err(
                            Diagnostic::new(
                                r(h.span),
                                format!("column `{}` appears twice", h.name),
                            )
                            .with_label("repeated column")
                            .with_secondary(r(*first), "first here")
                            .with_hint("each term of the column input heads one column"),
                        );
                        // Its cells would repeat the first column's rules: not read.
                        cols.push(None);
                        continue;
                    }
                    col_seen.insert(k, h.span);
                    cols.push(Some(k));
                }
                None => {
                    unknown_heads.push(h);
                    cols.push(None);
                }
            }
        }
        self.unknown_terms(
            &unknown_heads,
            &col_in.name,
            &col_in.terms,
            "the header uses",
        );
        if col_in.terms.len() != t.header.len() && self.errors.len() == before {
            let missing: Vec<&str> = col_in
                .terms
                .iter()
                .enumerate()
                .filter(|(k, _)| !col_seen.contains_key(k))
                .map(|(_, t)| t.name.as_str())
                .collect();
            let span = t
                .header
                .first()
                .map(|h| h.span.to(t.header.last().expect("last").span))
                .unwrap_or(t.span);
            self.err(
                Diagnostic::new(
                    r(span),
                    format!(
                        "table has {} column{} but input `{}` has {} terms",
                        t.header.len(),
                        if t.header.len() == 1 { "" } else { "s" },
                        col_in.name,
                        col_in.terms.len()
                    ),
                )
                .with_label("header row")
                .with_hint(if missing.is_empty() {
                    "the header lists each term of the column input once".to_string()
                } else {
                    format!(
                        "add column{} {}",
                        if missing.len() == 1 { "" } else { "s" },
                        missing.join(", ")
                    )
                }),
            );
        }
        let mut row_seen: HashMap<usize, Span> = HashMap::new();
        let mut unknown_outputs: HashSet<&str> = HashSet::new();
        // The first cell of each output name the output does not have, and the row labels the
        // row input does not have.
        let mut unknown_cells: Vec<&ast::Ident> = Vec::new();
        let mut unknown_rows: Vec<&ast::Ident> = Vec::new();
        for row in &t.rows {
            let rk = match term_index(row_in, &row.label.name) {
                Some(k) => {
                    if let Some(first) = row_seen.get(&k) {
                        self.err(
                            Diagnostic::new(
                                r(row.label.span),
                                format!("row `{}` appears twice", row.label.name),
                            )
                            .with_label("repeated row")
                            .with_secondary(r(*first), "first here")
                            .with_hint("each term of the row input labels one row"),
                        );
                        continue;
                    }
                    row_seen.insert(k, row.label.span);
                    Some(k)
                }
                None => {
                    unknown_rows.push(&row.label);
                    None
                }
            };
            let n = t.header.len();
            if row.cells.len() > n && n == col_in.terms.len() {
                if let Some(Some(label)) = row.cells.get(n) {
                    if (row.cells.len() - n).is_multiple_of(n + 1)
                        && term_index(row_in, &label.name).is_some()
                    {
                        self.missing_row_colon(label, "more cells of the row above");
                        continue;
                    }
                }
            }
            if row.cells.len() != t.header.len() && t.header.len() == col_in.terms.len() {
                let what = if row.cells.len() < t.header.len() {
                    "a hole"
                } else {
                    "too many cells"
                };
                let span = row
                    .cell_spans
                    .last()
                    .map(|s| row.label.span.to(*s))
                    .unwrap_or(row.label.span);
                self.err(
                    Diagnostic::new(r(span), format!(
                        "row `{}` has {} cell{} but the table has {} columns",
                        row.label.name,
                        row.cells.len(),
                        if row.cells.len() == 1 { "" } else { "s" },
                        t.header.len()
                    ))
                    .with_label(format!("{what} in the rule table"))
                    .with_hint("fill every cell with an output term; write `_` for a deliberately empty cell"),
                );
                continue;
            }
            for (ci, cell) in row.cells.iter().enumerate() {
                let Some(cell) = cell else { continue };
                let Some(out) = ir_output.terms.iter().position(|t| t.name == cell.name) else {
                    // Once per name: a term set that lacks it is one mistake, not one a cell.
                    if unknown_outputs.insert(cell.name.as_str()) {
                        unknown_cells.push(cell);
                    }
                    continue;
                };
                let (Some(rk), Some(ck)) = (rk, cols.get(ci).copied().flatten()) else {
                    continue;
                };
                let mut antecedent = vec![0; 2];
                antecedent[axis[0]] = rk;
                antecedent[axis[1]] = ck;
                if let Some(first) = seen.get(&antecedent) {
                    self.err(
                        Diagnostic::new(r(row.cell_spans[ci]), "two rules for the same inputs")
                            .with_label(format!(
                                "{} is {} and {} is {} again",
                                row_in.name, row.label.name, col_in.name, col_in.terms[ck].name
                            ))
                            .with_secondary(r(*first), "first rule here")
                            .with_hint("each combination of input terms concludes once"),
                    );
                    continue;
                }
                seen.insert(antecedent.clone(), row.cell_spans[ci]);
                rules.push(ir::Rule {
                    antecedent,
                    consequent: out,
                });
            }
        }
        self.unknown_terms(
            &unknown_rows,
            &row_in.name,
            &row_in.terms,
            "the row labels use",
        );
        self.unknown_terms(
            &unknown_cells,
            &ir_output.name,
            &ir_output.terms,
            "the cells use",
        );
        let missing: Vec<&str> = row_in
            .terms
            .iter()
            .enumerate()
            .filter(|(k, _)| !row_seen.contains_key(k))
            .map(|(_, t)| t.name.as_str())
            .collect();
        if !missing.is_empty() && self.errors.len() == before {
            self.err(
                Diagnostic::new(
                    t.close.start..t.close.end,
                    format!(
                        "rule table is missing row{} for `{}`: {}",
                        if missing.len() == 1 { "" } else { "s" },
                        row_in.name,
                        missing.join(", ")
                    ),
                )
                .with_label("the table ends here")
                .with_hint(format!(
                    "add a row for each term of `{}`; write `_` cells for no rule",
                    row_in.name
                )),
            );
        }
    }

    /// The square root's dimension, or a diagnostic where it has none in whole powers
    /// (`sqrt(vx)`: m^0.5/s^0.5).
    fn checked_sqrt(&mut self, d: Dim, span: Span) -> Dim {
        let root = d.sqrt();
        if d.is_known() && !root.is_known() {
            self.err(
                Diagnostic::new(r(span), format!("the square root of {d} has no dimension"))
                    .with_label("an odd power of kg, m or s under the root")
                    .with_hint("take the root of a squared quantity, or divide by a reference quantity first"),
            );
        }
        root
    }

    fn missing_row_colon(&mut self, label: &ast::Ident, read_as: &str) {
        self.err(
            Diagnostic::new(
                r(label.span),
                format!("expected `:` after the row label `{}`", label.name),
            )
            .with_label(format!("without it, this row is read as {read_as}"))
            .with_hint(format!("write `{}:` at the start of the row", label.name)),
        );
    }

    /// The names of `ids` (first uses, one per name) that `var` has no term of: one of them
    /// is [`Checker::unknown_term`]; several are one mistake in the term set (three terms
    /// declared for a table written with seven), so one diagnostic names them all, at the
    /// first, saying where in the table they are (`part`: `the header uses`).
    fn unknown_terms(&mut self, ids: &[&ast::Ident], var: &str, terms: &[ir::Term], part: &str) {
        let [first, rest @ ..] = ids else {
            return;
        };
        if rest.is_empty() || terms.is_empty() {
            self.unknown_term(first, var, terms);
            return;
        }
        let names: Vec<String> = ids.iter().map(|id| format!("`{}`", id.name)).collect();
        let declared: Vec<&str> = terms.iter().map(|t| t.name.as_str()).collect();
        // A misspelling among them still gets its correction (`ZZ` may be `Z`).
        let near: Vec<String> = ids
            .iter()
            // One letter is one edit from every other: no guess for those.
            .filter(|id| id.name.chars().count() > 1)
            .filter_map(|id| {
                nearest(&id.name, declared.iter().copied())
                    .map(|t| format!("`{}` may be `{t}`", id.name))
            })
            .collect();
        let near = if near.is_empty() {
            String::new()
        } else {
            format!(" ({})", near.join(", "))
        };
        let mut d = Diagnostic::new(
            r(first.span),
            format!(
                "{part} {} terms `{var}` does not have: {}",
                names.len(),
                names.join(", ")
            ),
        )
        .with_label(format!("not a term of `{var}`"))
        .with_hint(format!(
            "the terms of `{var}` are {}: declare the others, or use these{near}",
            declared.join(" ")
        ));
        for id in rest {
            d = d.with_secondary(r(id.span), format!("nor is `{}`", id.name));
        }
        self.err(d);
    }

    fn unknown_term(&mut self, id: &ast::Ident, var: &str, terms: &[ir::Term]) {
        if terms.is_empty() {
            // The variable has no terms at all, which is reported once already.
            return;
        }
        let hint =
            did_you_mean(&id.name, terms.iter().map(|t| t.name.as_str())).unwrap_or_else(|| {
                format!(
                    "the terms of `{var}` are {}",
                    terms
                        .iter()
                        .map(|t| t.name.as_str())
                        .collect::<Vec<_>>()
                        .join(" ")
                )
            });
        self.err(
            Diagnostic::new(r(id.span), format!("unknown term `{}` of `{var}`", id.name))
                .with_label("not a term of this variable")
                .with_hint(hint),
        );
    }

    #[allow(clippy::too_many_arguments)]
    fn if_rule(
        &mut self,
        rule: &'a ast::IfRule,
        input_names: &[&str],
        inputs: &[ir::FuzzyInput],
        output: Option<&'a ast::Variable>,
        ir_output: &ir::FuzzyOutput,
        rules: &mut Vec<ir::Rule>,
        seen: &mut HashMap<Vec<usize>, Span>,
    ) {
        let before = self.errors.len();
        let mut antecedent: Vec<Option<usize>> = vec![None; inputs.len()];
        for c in &rule.conditions {
            let Some(k) = input_names.iter().position(|n| *n == c.variable.name) else {
                self.err(
                    Diagnostic::new(
                        r(c.variable.span),
                        format!("`{}` is not an input", c.variable.name),
                    )
                    .with_label("unknown input")
                    .with_hint(did_you_mean_or_list(
                        &c.variable.name,
                        input_names.iter().copied(),
                        "inputs",
                    )),
                );
                continue;
            };
            if antecedent[k].is_some() {
                self.err(
                    Diagnostic::new(
                        r(c.span),
                        format!("input `{}` appears twice in one rule", c.variable.name),
                    )
                    .with_label("second condition on the same input")
                    .with_hint("a rule names one term per input"),
                );
                continue;
            }
            match inputs[k].terms.iter().position(|t| t.name == c.term.name) {
                Some(t) => antecedent[k] = Some(t),
                None => self.unknown_term(&c.term, &inputs[k].name, &inputs[k].terms),
            }
        }
        let concl = &rule.conclusion;
        if let Some(o) = output {
            if concl.variable.name != o.name.name {
                self.err(
                    Diagnostic::new(
                        r(concl.variable.span),
                        format!("`{}` is not the output", concl.variable.name),
                    )
                    .with_label("rules conclude on the block's output")
                    .with_hint(format!("write `then {} is ...`", o.name.name)),
                );
            }
        }
        let consequent = ir_output
            .terms
            .iter()
            .position(|t| t.name == concl.term.name);
        if consequent.is_none() && !ir_output.terms.is_empty() {
            self.unknown_term(&concl.term, &ir_output.name, &ir_output.terms);
        }
        if self.errors.len() > before {
            return;
        }
        let missing: Vec<&str> = antecedent
            .iter()
            .enumerate()
            .filter(|(_, a)| a.is_none())
            .map(|(k, _)| input_names[k])
            .collect();
        if !missing.is_empty() {
            self.err(
                Diagnostic::new(
                    r(rule.span),
                    format!(
                        "rule doesn't say which term of {} applies",
                        missing
                            .iter()
                            .map(|m| format!("`{m}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
                .with_label("incomplete rule")
                .with_hint("a rule names one term of every input"),
            );
            return;
        }
        let antecedent: Vec<usize> = antecedent
            .into_iter()
            .map(|a| a.expect("checked"))
            .collect();
        if let Some(first) = seen.get(&antecedent) {
            self.err(
                Diagnostic::new(r(rule.span), "two rules for the same inputs")
                    .with_label("this combination already has a rule")
                    .with_secondary(r(*first), "first rule here")
                    .with_hint("each combination of input terms concludes once"),
            );
            return;
        }
        seen.insert(antecedent.clone(), rule.span);
        if let Some(consequent) = consequent {
            rules.push(ir::Rule {
                antecedent,
                consequent,
            });
        }
    }

    // -----------------------------------------------------------------------------------------
    // Controllers

    fn speed(&mut self, c: &'a ast::Controller) -> Option<ir::Pid> {
        if c.kind == ast::ControllerKind::FuzzyPid {
            self.err(
                Diagnostic::new(head(c.span, "fuzzy_pid"), "speed control is a plain `pid`")
                    .with_label("no fuzzy tuning for speed")
                    .with_hint("write `pid speed { ... }`"),
            );
            return None;
        }
        let entries = self.controller_entries(c, &[]);
        self.pid(c, &entries, Stage::Speed, Dim::N)
    }

    fn yaw_moment(&mut self, c: &'a ast::Controller) -> Option<ir::YawMoment> {
        let extra: &[&str] = &["correction", "delta_kp", "delta_ki", "delta_kd"];
        let entries = self.controller_entries(c, extra);
        let before = self.errors.len();
        let pid = self.pid(c, &entries, Stage::YawError, Dim::NM);
        let error_dim = Dim::PER_S;
        let gain_dims = [
            ("delta_kp", Dim::NM.per(error_dim)),
            ("delta_ki", Dim::NM.per(error_dim.times(Dim::S))),
            ("delta_kd", Dim::NM.times(Dim::S).per(error_dim)),
        ];
        let fuzzy_ref = |c2: &mut Checker<'a>, key: &str, expected: Dim| -> Option<usize> {
            let e = entries.get(key)?;
            let ast::EntryValue::Expr(x) = &e.value else {
                return None;
            };
            let ExprKind::Name(id) = &x.kind else {
                c2.err(
                    Diagnostic::new(
                        r(x.span),
                        format!("`{key}` takes the name of a fuzzy block"),
                    )
                    .with_label("not a name")
                    .with_hint(format!(
                        "write `{key} NAME` with a `fuzzy NAME {{ ... }}` block"
                    )),
                );
                return None;
            };
            let Some(info) = c2.fuzzy.get(id.name.as_str()) else {
                let names: Vec<&str> = c2.fuzzy.keys().copied().collect();
                // The output's name for the block's (`delta_kp dkp` for `fuzzy f { output dkp }`).
                // The first such block in the file, whatever the map's order.
                let owner = c2
                    .fuzzy
                    .iter()
                    .filter(|(_, info)| info.output_name == id.name)
                    .min_by_key(|(_, info)| info.index)
                    .map(|(block, _)| *block);
                let hint = match owner {
                    Some(block) => format!(
                        "`{}` is the output of fuzzy block `{block}`; name the block: `{block}`",
                        id.name
                    ),
                    None => did_you_mean(&id.name, names)
                        .unwrap_or_else(|| format!("define `fuzzy {} {{ ... }}`", id.name)),
                };
                c2.err(
                    Diagnostic::new(r(id.span), format!("unknown fuzzy block `{}`", id.name))
                        .with_label("no fuzzy block of this name")
                        .with_hint(hint),
                );
                return None;
            };
            let (index, out_dim) = (info.index, info.output_dim);
            if !out_dim.fits(expected) {
                let hint = if key == "correction" {
                    "K is a pure number: give the correction block's output range without a unit"
                } else {
                    "give the fuzzy block's output range in the unit of the gain it tunes"
                };
                let mut d = Diagnostic::new(
                    r(id.span),
                    format!("wrong dimension for the output of `{}`", id.name),
                )
                .with_label(format!(
                    "its output range is in {out_dim}, `{key}` needs {expected}"
                ))
                .with_hint(hint);
                if let Some(range) = info.output_range {
                    d = d.with_secondary(r(range), format!("the output range, in {out_dim}"));
                }
                c2.err(d);
            }
            Some(index)
        };
        let correction = fuzzy_ref(self, "correction", Dim::NONE);
        let delta_kp = fuzzy_ref(self, "delta_kp", gain_dims[0].1);
        let delta_ki = fuzzy_ref(self, "delta_ki", gain_dims[1].1);
        let delta_kd = fuzzy_ref(self, "delta_kd", gain_dims[2].1);
        if c.kind == ast::ControllerKind::Pid {
            // One mistake, the block's keyword: one diagnostic, on the keyword, with every
            // tuning setting it rules out.
            let tuned: Vec<(&str, Span)> = ["delta_kp", "delta_ki", "delta_kd"]
                .into_iter()
                .filter_map(|key| entries.get(key).map(|e| (key, e.key.span)))
                .collect();
            if let Some(((first, _), rest)) = tuned.split_first() {
                let settings = if rest.is_empty() {
                    format!("`{first}`")
                } else {
                    "gain tuning".to_string()
                };
                let mut d = Diagnostic::new(
                    head(c.span, c.kind.keyword()),
                    format!("{settings} needs `fuzzy_pid`"),
                )
                .with_label("a plain `pid` has fixed gains")
                .with_hint("write `fuzzy_pid yaw_moment { ... }`");
                for (key, span) in &tuned {
                    d = d.with_secondary(r(*span), format!("`{key}` tunes a gain"));
                }
                self.err(d);
            }
        }
        if self.errors.len() > before {
            return None;
        }
        Some(ir::YawMoment {
            correction,
            pid: pid?,
            delta_kp,
            delta_ki,
            delta_kd,
        })
    }

    /// Entries by key, reporting unknown and duplicate keys.
    fn controller_entries(
        &mut self,
        c: &'a ast::Controller,
        extra: &[&'static str],
    ) -> HashMap<&'static str, &'a ast::Entry> {
        let mut keys: Vec<&'static str> = vec![
            "error",
            "kp",
            "ki",
            "kd",
            "integrator_limit",
            "derivative_filter",
            "output_limit",
        ];
        keys.extend_from_slice(extra);
        let mut out: HashMap<&'static str, &'a ast::Entry> = HashMap::new();
        for e in &c.body.entries {
            let Some(k) = keys.iter().copied().find(|k| *k == e.key.name) else {
                self.err(
                    Diagnostic::new(
                        r(e.key.span),
                        format!("unknown {} setting `{}`", c.kind.keyword(), e.key.name),
                    )
                    .with_label("not a setting here")
                    .with_hint(
                        did_you_mean(&e.key.name, keys.iter().copied())
                            .unwrap_or_else(|| format!("settings are {}", keys.join(", "))),
                    ),
                );
                continue;
            };
            if let Some(first) = out.get(k) {
                self.err(
                    Diagnostic::new(r(e.key.span), format!("duplicate setting `{k}`"))
                        .with_label("given again here")
                        .with_secondary(r(first.key.span), "first given here")
                        .with_hint("give each setting once"),
                );
                continue;
            }
            if let ast::EntryValue::Block(b) = &e.value {
                self.err(
                    Diagnostic::new(r(b.span), format!("`{k}` takes a value, not a block"))
                        .with_label("unexpected block")
                        .with_hint(format!("write `{k} VALUE`")),
                );
                continue;
            }
            out.insert(k, e);
        }
        out
    }

    fn pid(
        &mut self,
        c: &'a ast::Controller,
        entries: &HashMap<&'static str, &'a ast::Entry>,
        stage: Stage,
        out_dim: Dim,
    ) -> Option<ir::Pid> {
        let before = self.errors.len();
        let expr_of = |k: &str| match entries.get(k).map(|e| &e.value) {
            Some(ast::EntryValue::Expr(x)) => Some(x),
            _ => None,
        };
        let keyword_span = head(c.span, c.kind.keyword());
        let (error, error_dim) = match expr_of("error") {
            Some(x) => {
                let before = self.errors.len();
                let (e, d) = self.expr(x, stage);
                // A wrong error makes every gain look wrong: its diagnostic is the one, and
                // the gains are not checked against it. The yaw-rate error is in 1/s. A speed
                // error may carry a gain (`(vx_des - vx) * G(vx)`, LANGUAGE.md): it is wrong
                // only when `kp` is written for a speed difference and not for it.
                let wrong = if self.errors.len() > before {
                    true
                } else if stage == Stage::YawError {
                    !self.expect_dim_or(
                        x,
                        d,
                        Dim::PER_S,
                        "the yaw-rate error",
                        Some("the yaw-rate error compares yaw rates, e.g. `yaw_rate_des - yaw_rate_nominal`"),
                    )
                } else {
                    let kp = expr_of("kp").map(|k| self.probe_dim(k));
                    let for_speed = kp.is_some_and(|k| {
                        k.is_known() && k.fits(out_dim.per(Dim::M_PER_S)) && !k.fits(out_dim.per(d))
                    });
                    for_speed
                        && !self.expect_dim_or(
                            x,
                            d,
                            Dim::M_PER_S,
                            "the speed error",
                            Some("`kp` is written for a speed difference, e.g. `vx_des - vx`"),
                        )
                };
                if wrong {
                    (e, Dim::Any)
                } else {
                    (e, d)
                }
            }
            None => {
                let example = if stage == Stage::Speed {
                    "vx_des - vx"
                } else {
                    "yaw_rate_des - yaw_rate_nominal"
                };
                self.err(
                    Diagnostic::new(keyword_span.clone(), "missing setting `error`")
                        .with_label("the controller needs an error to drive to zero")
                        .with_hint(format!("add `error {example}`")),
                );
                (Expr::Const(0.0), Dim::Any)
            }
        };
        let get = |c2: &mut Checker<'a>, k: &str, dim: Dim, default: Option<f64>| -> Option<f64> {
            match expr_of(k) {
                Some(x) => c2.constant(x, dim, &format!("`{k}`")).map(|(v, _)| v),
                None => {
                    if default.is_none() {
                        c2.err(
                            Diagnostic::new(keyword_span.clone(), format!("missing setting `{k}`"))
                                .with_label(format!("`{k}` is required"))
                                .with_hint(format!("add `{k} VALUE`")),
                        );
                    }
                    default
                }
            }
        };
        let kp = get(self, "kp", out_dim.per(error_dim), None);
        let ki = get(self, "ki", out_dim.per(error_dim.times(Dim::S)), Some(0.0));
        let kd = get(self, "kd", out_dim.times(Dim::S).per(error_dim), Some(0.0));
        let integrator_limit = get(
            self,
            "integrator_limit",
            error_dim.times(Dim::S),
            Some(f64::INFINITY),
        );
        let derivative_filter = get(self, "derivative_filter", Dim::S, Some(0.0));
        let output_limit = get(self, "output_limit", out_dim, Some(f64::INFINITY));
        let positive = |c2: &mut Checker<'a>, k: &str, v: Option<f64>, allow_zero: bool| {
            if let (Some(v), Some(x)) = (v, expr_of(k)) {
                if v < 0.0 || (v == 0.0 && !allow_zero) {
                    c2.err(
                        Diagnostic::new(
                            r(x.span),
                            format!(
                                "`{k}` must be {}",
                                if allow_zero {
                                    "zero or positive"
                                } else {
                                    "positive"
                                }
                            ),
                        )
                        .with_label(format!("this is {}", show(v)))
                        .with_hint(if k == "derivative_filter" {
                            "it is the filter's time constant; leave it out (or 0 s) for the raw difference quotient"
                                .to_string()
                        } else {
                            format!("leave `{k}` out for no limit")
                        }),
                    );
                }
            }
        };
        positive(self, "integrator_limit", integrator_limit, false);
        positive(self, "derivative_filter", derivative_filter, true);
        positive(self, "output_limit", output_limit, false);
        if self.errors.len() > before {
            return None;
        }
        Some(ir::Pid {
            error,
            kp: kp?,
            ki: ki?,
            kd: kd?,
            integrator_limit: integrator_limit?,
            derivative_filter: derivative_filter?,
            output_limit: output_limit?,
        })
    }

    // -----------------------------------------------------------------------------------------
    // Allocation

    fn allocation(&mut self, a: &'a ast::Allocate) -> Option<ir::Allocation> {
        let ast::AllocateKind::Optimal { items, .. } = &a.kind else {
            return Some(ir::Allocation::Equal);
        };
        let before = self.errors.len();
        let mut seen: HashMap<&'static str, Span> = HashMap::new();
        let mut weights = ir::WorkloadWeights::Equal;
        let mut friction_in_cost = false;
        let mut demand_weight: Option<[Expr; 2]> = None;
        let mut xi: Option<Expr> = None;
        let mut bounds = ir::Bounds {
            motor: true,
            friction: true,
        };
        let mut solver: Option<ir::Solver> = None;
        for item in items {
            let key = match &item.kind {
                ast::AllocItemKind::WeightsEqual | ast::AllocItemKind::WeightsWorkload { .. } => {
                    "weights"
                }
                ast::AllocItemKind::FrictionInCost(_) => "friction_in_cost",
                ast::AllocItemKind::DemandWeight(_) => "demand_weight",
                ast::AllocItemKind::Xi(_) => "xi",
                ast::AllocItemKind::Bounds(_) => "bounds",
                ast::AllocItemKind::ActiveSet { .. } | ast::AllocItemKind::Clarabel { .. } => {
                    "solver"
                }
            };
            if !self.once(&mut seen, key, item.span) {
                continue;
            }
            match &item.kind {
                ast::AllocItemKind::WeightsEqual => weights = ir::WorkloadWeights::Equal,
                ast::AllocItemKind::WeightsWorkload { floor } => {
                    let mut f = 1e-3;
                    if let Some(x) = floor {
                        if let Some((v, _)) = self.constant(x, Dim::NONE, "the workload floor") {
                            if v <= 0.0 {
                                self.err(
                                    Diagnostic::new(r(x.span), "the workload floor must be positive")
                                        .with_label(format!("this is {}", show(v)))
                                        .with_hint("the floor keeps ψ = Ω/ΣΩ from being 0/0 when no wheel works; 1e-3 is typical"),
                                );
                            } else if v > MAX_WORKLOAD_FLOOR {
                                self.err(
                                    Diagnostic::new(r(x.span), format!("the workload floor must be at most {MAX_WORKLOAD_FLOOR:e}"))
                                        .with_label(format!("this is {}", show(v)))
                                        .with_hint("with a floor this large every ψ is 1/4 whatever the workload; write `weights equal` for that, or a floor such as 1e-3"),
                                );
                            } else if v < MIN_WORKLOAD_FLOOR {
                                self.err(
                                    Diagnostic::new(r(x.span), format!("the workload floor must be at least {}", show(MIN_WORKLOAD_FLOOR)))
                                        .with_label(format!("this is {}", show(v)))
                                        .with_hint("ψ = (Ω + floor)/Σ(Ω + floor) weighs an idle wheel by the floor against a fully used tyre's 1, so a smaller floor means nothing; far below it (about 1e-70) a wheel that loses its load leaves a problem f64 cannot hold, and every step falls back to the equal split; 1e-3 is typical"),
                                );
                            }
                            f = v;
                        }
                    }
                    weights = ir::WorkloadWeights::Workload { floor: f };
                }
                ast::AllocItemKind::FrictionInCost(on) => friction_in_cost = *on,
                ast::AllocItemKind::DemandWeight(v) => demand_weight = self.demand_weight(v),
                ast::AllocItemKind::Xi(x) => {
                    let before = self.errors.len();
                    let (e, d) = self.expr(x, Stage::Allocation);
                    // The placeholder value of a failed expression is not the user's.
                    let failed = self.errors.len() > before;
                    if !failed {
                        self.expect_dim(x, d, Dim::NONE, "`xi`");
                    }
                    // An expression of schedules (`xi_of_mu(mu)`, `2 * X(mu) - 0.01`): not
                    // positive at some combination of their probe points.
                    match self.xi_witness(&e).filter(|_| !failed) {
                        Some(XiProbe::NotPositive(point, v)) => self.err(
                            Diagnostic::new(r(x.span), "`xi` must be positive")
                                .with_label(format!("this is {} at {point}", show(v)))
                                .with_hint(
                                    "ξ weighs the demand residual against the tyre workload; an expression of schedules is checked at their breakpoints, segment midpoints and zero crossings",
                                ),
                        ),
                        Some(XiProbe::TooMany) => self.err(
                            Diagnostic::new(r(x.span), "`xi` has too many schedule points to check")
                                .with_label(format!(
                                    "its schedules' breakpoints, midpoints and zero crossings make more than {MAX_XI_POINTS} combinations, or more than {MAX_XI_WORK} operations over its expression"
                                ))
                                .with_hint(
                                    "yawc checks that ξ is positive at every combination of its schedules' points; write ξ as one schedule, or over fewer breakpoints",
                                ),
                        ),
                        None => {}
                    }
                    if let Some(v) = const_eval(&e).filter(|_| !failed) {
                        if v <= 0.0 || !v.is_finite() {
                            self.err(
                                Diagnostic::new(r(x.span), "`xi` must be positive")
                                    .with_label(format!("this is {}", show(v)))
                                    .with_hint(
                                        "ξ weighs the demand residual against the tyre workload",
                                    ),
                            );
                        }
                    }
                    xi = Some(e);
                }
                ast::AllocItemKind::Bounds(list) => {
                    bounds = ir::Bounds {
                        motor: false,
                        friction: false,
                    };
                    for (k, span) in list {
                        let slot = match k {
                            ast::BoundKind::Motor => &mut bounds.motor,
                            ast::BoundKind::Friction => &mut bounds.friction,
                        };
                        if *slot {
                            self.err(
                                Diagnostic::new(r(*span), "bound listed twice")
                                    .with_label("already listed")
                                    .with_hint("list each bound once"),
                            );
                        }
                        *slot = true;
                    }
                }
                ast::AllocItemKind::ActiveSet { max_iterations } => {
                    let mut n = 20;
                    if let Some(x) = max_iterations {
                        if let Some((v, _)) = self.constant(x, Dim::NONE, "`max_iterations`") {
                            if v.fract() != 0.0 || !(1.0..=1000.0).contains(&v) {
                                self.err(
                                    Diagnostic::new(r(x.span), "`max_iterations` must be a whole number from 1 to 1000")
                                        .with_label(format!("this is {}", show(v)))
                                        .with_hint("an active-set method on 4 wheels needs a handful; 20 is plenty"),
                                );
                            } else {
                                n = v as u32;
                            }
                        }
                    }
                    solver = Some(ir::Solver::ActiveSet { max_iterations: n });
                }
                ast::AllocItemKind::Clarabel { power_limit } => {
                    let mut p = None;
                    if let Some(x) = power_limit {
                        if let Some((v, _)) = self.constant(x, Dim::W, "the power limit") {
                            if v <= 0.0 {
                                self.err(
                                    Diagnostic::new(r(x.span), "the power limit must be positive")
                                        .with_label(format!("this is {}", show(v)))
                                        .with_hint("leave `power_limit` out for no limit"),
                                );
                            }
                            p = Some(v);
                        }
                    }
                    solver = Some(ir::Solver::Clarabel { power_limit: p });
                }
            }
        }
        let kw = head(a.span, "allocate");
        let missing = |c2: &mut Checker, what: &str, example: &str| {
            c2.err(
                Diagnostic::new(
                    kw.clone(),
                    format!("missing `{what}` in the optimal allocation"),
                )
                .with_label(format!("`{what}` is required"))
                .with_hint(format!("add `{what} {example}`")),
            );
        };
        if demand_weight.is_none() && !seen.contains_key("demand_weight") {
            missing(self, "demand_weight", "[1, 1]");
        }
        if xi.is_none() {
            missing(self, "xi", "0.01");
        }
        if solver.is_none() {
            missing(self, "solver", "active_set max_iterations 20");
        }
        if self.errors.len() > before {
            return None;
        }
        Some(ir::Allocation::Optimal(ir::OptimalAllocation {
            weights,
            friction_in_cost,
            demand_weight: demand_weight?,
            xi: xi?,
            bounds,
            solver: solver?,
        }))
    }

    /// `[w_fx, w_mz]`, or a call of a two-component schedule.
    fn demand_weight(&mut self, v: &'a ast::Value) -> Option<[Expr; 2]> {
        match v {
            ast::Value::Vector(xs, span) => {
                if xs.len() != 2 {
                    self.err(
                        Diagnostic::new(
                            r(*span),
                            format!("`demand_weight` needs 2 components, found {}", xs.len()),
                        )
                        .with_label("W_v is the diagonal for [fx_des, mz_des]")
                        .with_hint(decimal_comma(xs).unwrap_or_else(|| {
                            "write `[traction weight, yaw-moment weight]`".to_string()
                        })),
                    );
                    return None;
                }
                // Weights of residuals already in their own units: pure numbers.
                let weight = |c: &mut Checker<'a>, x: &'a ast::Expr| {
                    let (e, d) = c.expr(x, Stage::Allocation);
                    c.expect_dim(x, d, Dim::NONE, "a demand weight");
                    e
                };
                let a = weight(self, &xs[0]);
                let b = weight(self, &xs[1]);
                Some([a, b])
            }
            ast::Value::Scalar(x) => {
                let mut inner = x;
                while let ExprKind::Paren(p) = &inner.kind {
                    inner = p;
                }
                if let ExprKind::Call { func, args } = &inner.kind {
                    if let Some(info) = self.schedules.get(func.name.as_str()) {
                        if info.width != 2 {
                            let width = info.width;
                            self.err(
                                Diagnostic::new(
                                    r(inner.span),
                                    format!(
                                        "`demand_weight` needs 2 components, `{}` has {width}",
                                        func.name
                                    ),
                                )
                                .with_label("W_v is the diagonal for [fx_des, mz_des]")
                                .with_hint("use a schedule whose values are `[w_fx, w_mz]`"),
                            );
                            return None;
                        }
                        let a = self.schedule_call(
                            func,
                            args,
                            inner.span,
                            Stage::Allocation,
                            Some((0, inner.span)),
                        )?;
                        let b = self.schedule_call(
                            func,
                            args,
                            inner.span,
                            Stage::Allocation,
                            Some((1, inner.span)),
                        )?;
                        // Pure numbers, as written inline: a unit on a schedule value is
                        // checked here, where the schedule is read as the weights.
                        for (what, d) in [("traction", a.1), ("yaw-moment", b.1)] {
                            if !d.is_dimensionless() {
                                self.err(
                                    Diagnostic::new(r(inner.span), format!("wrong dimension for the {what} weight"))
                                        .with_label(format!("`{}` gives it in {d}", func.name))
                                        .with_hint(format!(
                                            "demand weights are pure numbers: drop the units from the values of `{}`",
                                            func.name
                                        )),
                                );
                            }
                        }
                        return Some([a.0, b.0]);
                    }
                }
                self.expr(x, Stage::Allocation);
                self.err(
                    Diagnostic::new(r(x.span), "`demand_weight` needs 2 components")
                        .with_label("a single value")
                        .with_hint(
                            "write `[w_fx, w_mz]` or call a schedule with two-component values",
                        ),
                );
                None
            }
        }
    }
}

/// The first stretch of the universe where every membership is zero, if any (single points
/// between two shoulders do not count).
fn coverage_gap(terms: &[ir::Term], universe: [f64; 2]) -> Option<(f64, f64)> {
    let mut supports: Vec<(f64, f64)> = terms
        .iter()
        .map(|t| match t.membership {
            ir::Membership::Triangle { a, c, .. } => (a, c),
            ir::Membership::Trapezoid { a, d, .. } => (a, d),
            ir::Membership::Gaussian { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            ir::Membership::ShoulderLeft { b, .. } => (f64::NEG_INFINITY, b),
            ir::Membership::ShoulderRight { a, .. } => (a, f64::INFINITY),
        })
        .collect();
    supports.sort_by(|x, y| x.0.total_cmp(&y.0));
    let eps = 1e-9 * (universe[1] - universe[0]);
    let mut covered = universe[0];
    for (lo, hi) in supports {
        if lo > covered + eps && covered < universe[1] {
            return Some((covered, lo.min(universe[1])));
        }
        covered = covered.max(hi);
    }
    (covered < universe[1] - eps).then_some((covered, universe[1]))
}

/// A short rendering of an argument for hints.
fn source_hint(e: &ast::Expr) -> String {
    match &e.kind {
        ExprKind::Name(n) => n.name.clone(),
        ExprKind::Number { text, .. } => text.clone(),
        _ => "...".into(),
    }
}

/// What to write instead of a unit an engineer might reach for that the language has no
/// spelling of (spelling suggestions would mislead here: `g` is nearest to `J`). Units it
/// spells otherwise are in [`RESPELT`].
fn familiar_unit(text: &str) -> Option<&'static str> {
    Some(match text {
        "g" => "`g` is the gravity constant, not a unit: put `*` between the number and it (a mass is given in kg, e.g. `1.411 kg`)",
        "hp" | "bhp" | "PS" => "horsepower is not a unit here: give the power in kW, e.g. `28 kW`",
        "t" => "tonnes are not a unit here: give the mass in kg, e.g. `1411 kg`",
        "lb" | "lbs" => "pounds are not a unit here: give the mass in kg",
        "min" => "minutes are not a unit here: give the time in s",
        "mph" => "miles per hour are not a unit here: give the speed in km/h or m/s",
        _ => return None,
    })
}

/// Familiar spellings of units and how the language writes them.
const RESPELT: [(&str, &str); 7] = [
    ("Nm", "N*m"),
    ("kNm", "kN*m"),
    ("Nms", "N*m*s"),
    ("sec", "s"),
    ("kph", "km/h"),
    ("kmh", "km/h"),
    ("mps", "m/s"),
];

/// A compound unit with its familiar misspellings written out (`Nm*s/rad` → `N*m*s/rad`,
/// `kph` → `km/h`, `N/kph` → `N/(km/h)`), when that makes it a unit. A replacement of more than
/// one factor is bracketed where a `/` before it or a `^` after it would split it.
fn respelt_unit(text: &str) -> Option<String> {
    let is_word = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut out = String::new();
    let mut rest = text;
    while !rest.is_empty() {
        let end = rest.find(|c: char| !is_word(c)).unwrap_or(rest.len());
        if end == 0 {
            let c = rest.chars().next().unwrap_or(' ');
            out.push(c);
            rest = &rest[c.len_utf8()..];
            continue;
        }
        let (word, after) = rest.split_at(end);
        match RESPELT.iter().find(|(from, _)| *from == word) {
            Some((_, to))
                if to.contains(['*', '/']) && (out.ends_with('/') || after.starts_with('^')) =>
            {
                out.push('(');
                out.push_str(to);
                out.push(')');
            }
            Some((_, to)) => out.push_str(to),
            None => out.push_str(word),
        }
        rest = after;
    }
    (out != text && parse_unit(&out).is_some()).then_some(out)
}

/// The first bare number that is a factor of `e`'s product (through `*`, `/`, `-` and
/// parentheses), such as eq 5's `0.02` in `0.02 * mu * g`, and whether it divides (`3` in
/// `vx / 3`). A multiplying factor is preferred to a divisor.
fn bare_factor(e: &ast::Expr) -> Option<(&ast::Expr, bool)> {
    match &e.kind {
        ExprKind::Number { unit: None, .. } => Some((e, false)),
        ExprKind::Paren(x) | ExprKind::Neg(x) => bare_factor(x),
        ExprKind::Binary(ast::BinOp::Mul, a, b) => bare_factor(a).or_else(|| bare_factor(b)),
        ExprKind::Binary(ast::BinOp::Div, a, b) => {
            bare_factor(a).or_else(|| bare_factor(b).map(|(n, divides)| (n, !divides)))
        }
        _ => None,
    }
}

/// For a product of the wrong dimension with a bare number among its factors: the unit that
/// number would need to carry to make it right, as a hint.
fn bare_factor_hint(e: &ast::Expr, got: Dim, expected: Dim) -> Option<String> {
    let (number, divides) = bare_factor(e)?;
    let ExprKind::Number { text, .. } = &number.kind else {
        return None;
    };
    let needed = if divides {
        got.per(expected)
    } else {
        expected.per(got)
    };
    let Dim::Known(needed) = needed else {
        return None;
    };
    let unit = unit_text(needed)?;
    Some(format!(
        "a bare number is a pure number in a product: check the `*` and `/`, or, if `{text}` carries a unit, write it: `{text} {unit}`"
    ))
}

fn si_unit(d: Dim) -> String {
    match d {
        Dim::Known([0, 0, 0]) => String::new(),
        Dim::Known(_) => {
            let s = d.to_string();
            s.split(' ').next().unwrap_or("").to_string()
        }
        Dim::Bare | Dim::Any => String::new(),
    }
}

/// Numbers in messages: short, no trailing zeros.
fn show(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else if v.is_finite() && (v.abs() < 1e-4 || v.abs() >= 1e15) {
        // Six decimals would show 1e-9 as 0: small and huge numbers in exponent form.
        let s = format!("{v:.5e}");
        let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        format!("{mantissa}e{exponent}")
    } else {
        let s = format!("{v:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    }
}

/// What a built-in value name is: `a signal`, `a per-wheel signal`, `a built-in constant`.
fn builtin_value(n: &str) -> Option<&'static str> {
    if Signal::ALL.iter().any(|s| s.name() == n) {
        Some("a signal")
    } else if WHEEL_SIGNALS.iter().any(|s| s.name() == n) {
        Some("a per-wheel signal")
    } else if CONSTANTS.contains(&n) {
        Some("a built-in constant")
    } else {
        None
    }
}

/// Where a schedule's own shape can make an expression of it least: its breakpoints, the
/// middle of each segment, and where a component crosses zero inside one (a product of two
/// schedules changes sign there, `abs` of one is least there).
fn probe_points(breakpoints: &[f64], values: &[Vec<f64>]) -> Vec<f64> {
    let mut at = breakpoints.to_vec();
    for (k, pair) in breakpoints.windows(2).enumerate() {
        let (b0, b1) = (pair[0], pair[1]);
        at.push(0.5 * (b0 + b1));
        let (Some(v0), Some(v1)) = (values.get(k), values.get(k + 1)) else {
            continue;
        };
        for (y0, y1) in v0.iter().zip(v1) {
            if y0 * y1 < 0.0 {
                at.push(b0 + (b1 - b0) * y0 / (y0 - y1));
            }
        }
    }
    at
}

/// A value in a dimension for messages: `10 m/s`, or the bare number when dimensionless.
/// Two bare numbers of a vector with nothing but the separator between them (`[0,5, 1]`): a
/// decimal comma read as two components, and the hint to write the number with a point.
fn decimal_comma(xs: &[ast::Expr]) -> Option<String> {
    xs.windows(2)
        .find_map(|pair| match (&pair[0].kind, &pair[1].kind) {
            (
                ExprKind::Number {
                    text: whole,
                    unit: None,
                    ..
                },
                ExprKind::Number {
                    text: fraction,
                    unit: None,
                    ..
                },
            ) if pair[0].span.end + 1 == pair[1].span.start
                && whole.bytes().all(|b| b.is_ascii_digit())
                && fraction.bytes().all(|b| b.is_ascii_digit()) =>
            {
                Some(format!("decimal comma? write `{whole}.{fraction}`"))
            }
            _ => None,
        })
}

/// A literal with a unit as the user wrote it (`60 km/h`, `-95 kN/rad`); `None` for anything
/// else (a bare number or an expression, whose SI value says as much).
fn written(x: &ast::Expr) -> Option<String> {
    match &x.kind {
        ExprKind::Number {
            text,
            unit: Some(unit),
            ..
        } => Some(format!("{text} {}", unit.text)),
        ExprKind::Neg(inner) => written(inner).map(|w| format!("-{w}")),
        _ => None,
    }
}

/// `v` (SI, of dimension `d`) for a label: as written, with its SI value beside it where the
/// two differ (`30 km/h (8.333333 m/s)`), else the SI value with its unit.
fn as_written(x: &ast::Expr, v: f64, d: Dim) -> String {
    let si = format!("{} {}", show(v), si_unit(d)).trim_end().to_string();
    match written(x) {
        Some(text) if text != si => format!("{text} ({si})"),
        _ => si,
    }
}

fn show_in(v: f64, d: Dim) -> String {
    if d.is_dimensionless() {
        show(v)
    } else {
        format!("{} {d}", show(v))
    }
}

/// How a signal leaf of the IR is written: `mu`, `mu.fl`, `sum(fz)`.
fn leaf_name(e: &Expr) -> String {
    match e {
        Expr::Signal(s) => s.name().to_string(),
        Expr::Wheel(s, w) => format!("{}.{}", s.name(), w.name()),
        Expr::Sum(s) => format!("sum({})", s.name()),
        _ => "?".into(),
    }
}

/// The dimension of a signal leaf of the IR.
fn leaf_dim(e: &Expr) -> Dim {
    match e {
        Expr::Signal(s) => signal_dim(*s),
        Expr::Wheel(s, _) | Expr::Sum(s) => wheel_signal_dim(*s),
        _ => Dim::Any,
    }
}

/// Evaluate an expression without signals; `None` if it reads any.
pub fn const_eval(e: &Expr) -> Option<f64> {
    eval_at(e, &|_| None, &|_, _, _| None)
}

/// Evaluate `e` with `signal` giving the value of a signal leaf (`Signal`, `Wheel`, `Sum`) and
/// `schedule(index, component, at)` a schedule's value; `None` from either makes the whole
/// value unknown.
fn eval_at(
    e: &Expr,
    signal: &dyn Fn(&Expr) -> Option<f64>,
    schedule: &dyn Fn(usize, usize, f64) -> Option<f64>,
) -> Option<f64> {
    let eval = |x: &Expr| eval_at(x, signal, schedule);
    Some(match e {
        Expr::Const(v) => *v,
        Expr::Signal(_) | Expr::Wheel(..) | Expr::Sum(_) => return signal(e),
        Expr::Schedule {
            schedule: index,
            component,
            arg,
        } => return schedule(*index, *component, eval(arg)?),
        Expr::Neg(x) => -eval(x)?,
        Expr::Binary(op, a, b) => {
            let (a, b) = (eval(a)?, eval(b)?);
            match op {
                ir::BinOp::Add => a + b,
                ir::BinOp::Sub => a - b,
                ir::BinOp::Mul => a * b,
                ir::BinOp::Div => a / b,
                ir::BinOp::Pow => a.powf(b),
            }
        }
        Expr::Call(f, args) => {
            let v: Option<Vec<f64>> = args.iter().map(eval).collect();
            let v = v?;
            match f {
                Func::Min => v[0].min(v[1]),
                Func::Max => v[0].max(v[1]),
                Func::Abs => v[0].abs(),
                Func::Sgn => {
                    if v[0] > 0.0 {
                        1.0
                    } else if v[0] < 0.0 {
                        -1.0
                    } else {
                        0.0
                    }
                }
                Func::Sqrt => v[0].sqrt(),
                Func::Atan => v[0].atan(),
                Func::Atan2 => v[0].atan2(v[1]),
                Func::Sin => v[0].sin(),
                Func::Cos => v[0].cos(),
                Func::Tan => v[0].tan(),
                Func::Exp => v[0].exp(),
                Func::Clamp => v[0].max(v[1]).min(v[2]),
            }
        }
    })
}

/// What a MATLAB Fuzzy Logic Toolbox user who wrote MATLAB's name for a fuzzy operator should
/// write instead, or why there is no equivalent.
fn matlab_operator_hint(kind: ast::SettingKind, value: &str) -> Option<String> {
    match (kind, value) {
        (ast::SettingKind::And | ast::SettingKind::Implication, "prod") => {
            Some("MATLAB's `prod` is written `product`".into())
        }
        (ast::SettingKind::Aggregation, "sum" | "probor") => Some(format!(
            "systems aggregate by `max` only; MATLAB's `{value}` has no equivalent"
        )),
        (ast::SettingKind::And, "probor") => {
            Some("`and` is `min` or `product`; there is no `or` connective".into())
        }
        (ast::SettingKind::Implication, "max") => Some(
            "implication shapes each rule's consequent by its strength: `min` clips it, \
             `product` scales it; `max` is how the shaped sets are combined (`aggregation max`)"
                .into(),
        ),
        _ => None,
    }
}
