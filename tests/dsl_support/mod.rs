//! Helpers shared by the DSL integration tests: reading fixtures and a readable IR summary.

#![allow(dead_code)]

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use yawc_dsl::ir::{self, Expr};

/// The root of the repository.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.yaw` file under `dir` (relative to the repository root), sorted.
pub fn yaw_files(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .unwrap_or_else(|e| panic!("cannot list {dir}: {e}"))
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaw"))
        .collect();
    files.sort();
    files
}

/// A path relative to the repository root with forward slashes, for stable snapshots.
pub fn display_name(path: &Path) -> String {
    path.strip_prefix(root())
        .unwrap_or(path)
        .to_string_lossy()
        .replace('\\', "/")
}

/// Everything the front end says about `bytes`: the rendered diagnostics, or `None` when valid.
pub fn diagnostics_of(name: &str, bytes: &[u8]) -> Option<String> {
    let source = match yawc_dsl::source_from_bytes(bytes) {
        Ok(s) => s,
        Err(d) => return Some(d.render(name, &String::from_utf8_lossy(bytes))),
    };
    yawc_dsl::compile(source)
        .err()
        .map(|d| d.render(name, source))
}

/// An IR expression in the text syntax (fully parenthesised binary operations).
pub fn expr(s: &ir::Strategy, e: &Expr) -> String {
    match e {
        Expr::Const(v) => num(*v),
        Expr::Signal(sig) => sig.name().to_string(),
        Expr::Wheel(w, wheel) => format!("{}.{}", w.name(), wheel.name()),
        Expr::Sum(w) => format!("sum({})", w.name()),
        Expr::Schedule {
            schedule,
            component,
            arg,
        } => {
            let sched = &s.schedules[*schedule];
            let width = sched.values.first().map(|v| v.len()).unwrap_or(1);
            if width == 1 {
                format!("{}({})", sched.name, expr(s, arg))
            } else {
                format!("{}({})[{component}]", sched.name, expr(s, arg))
            }
        }
        Expr::Neg(x) => format!("-{}", expr(s, x)),
        Expr::Binary(op, a, b) => {
            let sym = match op {
                ir::BinOp::Add => "+",
                ir::BinOp::Sub => "-",
                ir::BinOp::Mul => "*",
                ir::BinOp::Div => "/",
                ir::BinOp::Pow => "^",
            };
            format!("({} {sym} {})", expr(s, a), expr(s, b))
        }
        Expr::Call(f, args) => {
            let a: Vec<String> = args.iter().map(|x| expr(s, x)).collect();
            format!("{}({})", format!("{f:?}").to_lowercase(), a.join(", "))
        }
    }
}

/// Numbers as Rust prints them, so `0.1` stays `0.1` and SI conversions are visible.
pub fn num(v: f64) -> String {
    if v.is_infinite() {
        if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else {
        format!("{v}")
    }
}

fn membership(m: &ir::Membership) -> String {
    match *m {
        ir::Membership::Triangle { a, b, c } => {
            format!("triangle({}, {}, {})", num(a), num(b), num(c))
        }
        ir::Membership::Trapezoid { a, b, c, d } => {
            format!("trapezoid({}, {}, {}, {})", num(a), num(b), num(c), num(d))
        }
        ir::Membership::Gaussian { mean, sigma } => {
            format!("gaussian({}, {})", num(mean), num(sigma))
        }
        ir::Membership::ShoulderLeft { a, b } => format!("shoulder_left({}, {})", num(a), num(b)),
        ir::Membership::ShoulderRight { a, b } => {
            format!("shoulder_right({}, {})", num(a), num(b))
        }
    }
}

fn pid(s: &ir::Strategy, p: &ir::Pid) -> String {
    format!(
        "error = {}; kp {}, ki {}, kd {}; integrator_limit {}, derivative_filter {}, output_limit {}",
        expr(s, &p.error),
        num(p.kp),
        num(p.ki),
        num(p.kd),
        num(p.integrator_limit),
        num(p.derivative_filter),
        num(p.output_limit)
    )
}

/// A readable, complete account of a checked strategy (all numbers in SI).
pub fn summary(s: &ir::Strategy) -> String {
    let mut o = String::new();
    let v = &s.vehicle;
    let _ = writeln!(o, "strategy {} \"{}\"", s.name, s.description);
    let _ = writeln!(
        o,
        "vehicle: mass {} kg, yaw_inertia {} kg*m^2, cg_height {} m, a {} m, b {} m, track {} m, R {} m",
        num(v.mass),
        num(v.yaw_inertia),
        num(v.cg_height),
        num(v.cg_to_front),
        num(v.cg_to_rear),
        num(v.track),
        num(v.wheel_radius)
    );
    let _ = writeln!(
        o,
        "  cornering stiffness: front {} N/rad, rear {} N/rad; motor: {} N*m, {} W, {} rad/s",
        num(v.cornering_stiffness_front),
        num(v.cornering_stiffness_rear),
        num(v.motor.peak_torque),
        num(v.motor.peak_power),
        num(v.motor.max_speed)
    );
    let _ = writeln!(o, "road_mu = {}", expr(s, &s.road_mu));
    let lim = |e: &Option<Expr>| match e {
        Some(e) => expr(s, e),
        None => "none".into(),
    };
    let _ = writeln!(
        o,
        "reference: yaw_rate limit {}; sideslip limit {}",
        lim(&s.reference.yaw_rate_limit),
        lim(&s.reference.sideslip_limit)
    );
    for sch in &s.schedules {
        let pts: Vec<String> = sch
            .breakpoints
            .iter()
            .zip(&sch.values)
            .map(|(b, v)| {
                let vs: Vec<String> = v.iter().map(|x| num(*x)).collect();
                format!("{} => [{}]", num(*b), vs.join(", "))
            })
            .collect();
        let _ = writeln!(
            o,
            "schedule {} \"{}\": {}",
            sch.name,
            sch.description,
            pts.join(", ")
        );
    }
    for f in &s.fuzzy {
        let _ = writeln!(
            o,
            "fuzzy {} \"{}\": and {:?}, implication {:?}, aggregation {:?}, defuzzifier {:?}",
            f.name, f.description, f.and, f.implication, f.aggregation, f.defuzzifier
        );
        for i in &f.inputs {
            let terms: Vec<String> = i
                .terms
                .iter()
                .map(|t| format!("{} {}", t.name, membership(&t.membership)))
                .collect();
            let _ = writeln!(
                o,
                "  input {} = {}: range [{}, {}] -> universe [{}, {}]",
                i.name,
                expr(s, &i.expr),
                num(i.range[0]),
                num(i.range[1]),
                num(i.universe[0]),
                num(i.universe[1])
            );
            let _ = writeln!(o, "    terms: {}", terms.join("; "));
        }
        let out = &f.output;
        let terms: Vec<String> = out
            .terms
            .iter()
            .map(|t| format!("{} {}", t.name, membership(&t.membership)))
            .collect();
        let _ = writeln!(
            o,
            "  output {}: universe [{}, {}] -> range [{}, {}]",
            out.name,
            num(out.universe[0]),
            num(out.universe[1]),
            num(out.range[0]),
            num(out.range[1])
        );
        let _ = writeln!(o, "    terms: {}", terms.join("; "));
        let _ = writeln!(o, "  rules ({}):", f.rules.len());
        for r in &f.rules {
            let conds: Vec<String> = r
                .antecedent
                .iter()
                .enumerate()
                .map(|(k, t)| format!("{} is {}", f.inputs[k].name, f.inputs[k].terms[*t].name))
                .collect();
            let _ = writeln!(
                o,
                "    if {} then {} is {}",
                conds.join(" and "),
                out.name,
                out.terms[r.consequent].name
            );
        }
    }
    match &s.speed {
        Some(p) => {
            let _ = writeln!(o, "speed: {}", pid(s, p));
        }
        None => {
            let _ = writeln!(o, "speed: none");
        }
    }
    match &s.yaw_moment {
        Some(y) => {
            let name =
                |i: Option<usize>| i.map(|i| s.fuzzy[i].name.clone()).unwrap_or("none".into());
            let _ = writeln!(
                o,
                "yaw_moment: correction {}, delta_kp {}, delta_ki {}, delta_kd {}",
                name(y.correction),
                name(y.delta_kp),
                name(y.delta_ki),
                name(y.delta_kd)
            );
            let _ = writeln!(o, "  pid: {}", pid(s, &y.pid));
        }
        None => {
            let _ = writeln!(o, "yaw_moment: none");
        }
    }
    match &s.allocation {
        ir::Allocation::Equal => {
            let _ = writeln!(o, "allocation: equal");
        }
        ir::Allocation::Optimal(a) => {
            let _ = writeln!(
                o,
                "allocation: optimal, weights {:?}, friction_in_cost {}, bounds motor {} friction {}, solver {:?}",
                a.weights, a.friction_in_cost, a.bounds.motor, a.bounds.friction, a.solver
            );
            let _ = writeln!(
                o,
                "  demand_weight [{}, {}], xi {}",
                expr(s, &a.demand_weight[0]),
                expr(s, &a.demand_weight[1]),
                expr(s, &a.xi)
            );
        }
    }
    o
}
