//! Hand-built IR strategies for the interpreter tests: the paper's car and three strategies
//! shaped like `speed-only`, `ordinary` and `adaptive`, independent of the DSL front end.

#![allow(dead_code)]

use yawc_dsl::ir::*;

pub fn c(x: f64) -> Expr {
    Expr::Const(x)
}

pub fn s(signal: Signal) -> Expr {
    Expr::Signal(signal)
}

pub fn bin(op: BinOp, a: Expr, b: Expr) -> Expr {
    Expr::Binary(op, Box::new(a), Box::new(b))
}

/// `sum(mu) / 4`.
pub fn mean_mu() -> Expr {
    bin(BinOp::Div, Expr::Sum(WheelSignal::Mu), c(4.0))
}

/// Seven uniform terms NB … PB on [−3, 3]: shoulders at the ends, triangles inside.
pub fn seven_terms() -> Vec<Term> {
    let names = ["NB", "NM", "NS", "Z", "PS", "PM", "PB"];
    names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let centre = i as f64 - 3.0;
            let membership = match i {
                0 => Membership::ShoulderLeft { a: -3.0, b: -2.0 },
                6 => Membership::ShoulderRight { a: 2.0, b: 3.0 },
                _ => Membership::Triangle {
                    a: centre - 1.0,
                    b: centre,
                    c: centre + 1.0,
                },
            };
            Term {
                name: name.to_string(),
                membership,
            }
        })
        .collect()
}

fn input(name: &str, expr: Expr, range: [f64; 2]) -> FuzzyInput {
    FuzzyInput {
        name: name.to_string(),
        expr,
        range,
        universe: [-3.0, 3.0],
        terms: seven_terms(),
    }
}

/// A 7×7 table `consequent = clamp(3 + sign · (row + col − 6) / 2)`.
fn table(sign: i32) -> Vec<Rule> {
    let mut rules = Vec::new();
    for row in 0..7 {
        for col in 0..7 {
            let v = 3 + sign * (row as i32 + col as i32 - 6) / 2;
            rules.push(Rule {
                antecedent: vec![row, col],
                consequent: v.clamp(0, 6) as usize,
            });
        }
    }
    rules
}

fn system(
    name: &str,
    inputs: Vec<FuzzyInput>,
    range: [f64; 2],
    sign: i32,
    defuzzifier: Defuzzifier,
) -> FuzzySystem {
    FuzzySystem {
        name: name.to_string(),
        description: String::new(),
        inputs,
        output: FuzzyOutput {
            name: name.to_string(),
            universe: [-3.0, 3.0],
            range,
            terms: seven_terms(),
        },
        rules: table(sign),
        and: AndOp::Min,
        implication: Implication::Min,
        aggregation: Aggregation::Max,
        defuzzifier,
    }
}

fn speed_pid() -> Pid {
    Pid {
        error: bin(BinOp::Sub, s(Signal::VxDes), s(Signal::Vx)),
        kp: 800.0,
        ki: 100.0,
        kd: 0.0,
        integrator_limit: 20.0,
        derivative_filter: 0.0,
        output_limit: 4000.0,
    }
}

pub fn speed_only() -> Strategy {
    Strategy {
        name: "speed_only".into(),
        description: "speed control only".into(),
        vehicle: Vehicle::paper(),
        schedules: vec![],
        fuzzy: vec![],
        road_mu: mean_mu(),
        reference: Reference {
            yaw_rate_limit: None,
            sideslip_limit: None,
        },
        speed: Some(speed_pid()),
        yaw_moment: None,
        allocation: Allocation::Equal,
    }
}

/// `0.85 · mu · 9.81 / vx` and `atan(0.02 · mu · 9.81)` (eq 5).
fn paper_limits() -> Reference {
    Reference {
        yaw_rate_limit: Some(bin(
            BinOp::Div,
            bin(BinOp::Mul, c(0.85 * 9.81), s(Signal::Mu)),
            s(Signal::Vx),
        )),
        sideslip_limit: Some(Expr::Call(
            Func::Atan,
            vec![bin(BinOp::Mul, c(0.02 * 9.81), s(Signal::Mu))],
        )),
    }
}

fn tuning_systems(defuzzifier: Defuzzifier) -> Vec<FuzzySystem> {
    let e = || input("e", s(Signal::YawError), [-0.3, 0.3]);
    let ec = || input("ec", s(Signal::YawErrorRate), [-3.0, 3.0]);
    vec![
        system("dkp", vec![e(), ec()], [-2000.0, 2000.0], 1, defuzzifier),
        system("dki", vec![e(), ec()], [-100.0, 100.0], -1, defuzzifier),
        system("dkd", vec![e(), ec()], [-50.0, 50.0], 1, defuzzifier),
    ]
}

fn yaw_pid() -> Pid {
    Pid {
        error: bin(BinOp::Sub, s(Signal::YawRateNominal), s(Signal::YawRateDes)),
        kp: -8000.0,
        ki: -200.0,
        kd: -100.0,
        integrator_limit: 0.5,
        derivative_filter: 0.02,
        output_limit: 3000.0,
    }
}

/// Hierarchical DYC that ignores μ: no K, μ-free limits, equal ψ, Γ without μ.
pub fn ordinary(defuzzifier: Defuzzifier) -> Strategy {
    Strategy {
        name: "ordinary".into(),
        description: "DYC that ignores mu".into(),
        vehicle: Vehicle::paper(),
        schedules: vec![],
        fuzzy: tuning_systems(defuzzifier),
        road_mu: mean_mu(),
        reference: Reference {
            yaw_rate_limit: Some(bin(BinOp::Div, c(0.85 * 9.81), s(Signal::Vx))),
            sideslip_limit: Some(Expr::Call(Func::Atan, vec![c(0.02 * 9.81)])),
        },
        speed: Some(speed_pid()),
        yaw_moment: Some(YawMoment {
            correction: None,
            pid: Pid {
                error: bin(BinOp::Sub, s(Signal::YawRate), s(Signal::YawRateDes)),
                ..yaw_pid()
            },
            delta_kp: Some(0),
            delta_ki: Some(1),
            delta_kd: Some(2),
        }),
        allocation: Allocation::Optimal(OptimalAllocation {
            weights: WorkloadWeights::Equal,
            friction_in_cost: false,
            demand_weight: [c(1.0), c(1.0)],
            xi: c(1.0),
            bounds: Bounds {
                motor: true,
                friction: true,
            },
            solver: Solver::ActiveSet { max_iterations: 20 },
        }),
    }
}

/// The paper's adaptive strategy: K from (β + B1(μ) β̇, μ), μ limits, workload ψ, W_v(μ).
pub fn adaptive(solver: Solver) -> Strategy {
    let mut fuzzy = tuning_systems(Defuzzifier::Centroid { resolution: 100 });
    let b1 = Expr::Schedule {
        schedule: 0,
        component: 0,
        arg: Box::new(s(Signal::Mu)),
    };
    let sideslip_index = bin(
        BinOp::Add,
        s(Signal::Beta),
        bin(BinOp::Mul, b1, s(Signal::BetaDot)),
    );
    fuzzy.push(system(
        "correction",
        vec![
            input("mu", s(Signal::Mu), [0.1, 1.0]),
            input("s", sideslip_index, [-0.1, 0.1]),
        ],
        [0.6, 1.4],
        -1,
        Defuzzifier::Centroid { resolution: 100 },
    ));
    let wv = |component| Expr::Schedule {
        schedule: 1,
        component,
        arg: Box::new(s(Signal::Mu)),
    };
    Strategy {
        name: "adaptive".into(),
        description: "mu-aware DYC and weighted allocation".into(),
        vehicle: Vehicle::paper(),
        schedules: vec![
            Schedule {
                name: "B1".into(),
                description: String::new(),
                breakpoints: vec![0.2, 0.75],
                values: vec![vec![0.15], vec![0.05]],
            },
            Schedule {
                name: "Wv".into(),
                description: String::new(),
                breakpoints: vec![0.2, 0.75],
                values: vec![vec![1.0, 100.0], vec![1.0, 10.0]],
            },
        ],
        fuzzy,
        road_mu: mean_mu(),
        reference: paper_limits(),
        speed: Some(speed_pid()),
        yaw_moment: Some(YawMoment {
            correction: Some(3),
            pid: yaw_pid(),
            delta_kp: Some(0),
            delta_ki: Some(1),
            delta_kd: Some(2),
        }),
        allocation: Allocation::Optimal(OptimalAllocation {
            weights: WorkloadWeights::Workload { floor: 1e-3 },
            friction_in_cost: true,
            demand_weight: [wv(0), wv(1)],
            xi: c(1.0),
            bounds: Bounds {
                motor: true,
                friction: true,
            },
            solver,
        }),
    }
}

/// Steady cornering at 60 km/h on μ 0.75, static loads of the paper's car.
pub fn cornering_sensors() -> yawc_runtime::Sensors {
    let vx = 60.0 / 3.6;
    yawc_runtime::Sensors {
        vx,
        vy: -0.1,
        yaw_rate: 0.25,
        beta: -0.006,
        beta_dot: 0.01,
        ax: 0.0,
        ay: 4.0,
        delta_f: 0.05,
        vx_des: vx,
        fz: [4153.0, 4153.0, 2768.0, 2768.0],
        mu: [0.75; 4],
        omega: [vx / 0.3; 4],
        alpha: [0.02, 0.02, 0.015, 0.015],
    }
}
