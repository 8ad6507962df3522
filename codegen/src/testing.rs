//! Hand-built IR for the code generator's unit tests: a strategy shaped like the paper's.

use yawc_dsl::ir::*;

/// Seven uniform terms NB..PB over `[lo, hi]`: shoulders at the ends, triangles between.
pub fn uniform_terms(lo: f64, hi: f64) -> Vec<Term> {
    let names = ["NB", "NM", "NS", "Z", "PS", "PM", "PB"];
    let step = (hi - lo) / 6.0;
    let peak = |j: usize| lo + step * j as f64;
    names
        .iter()
        .enumerate()
        .map(|(j, name)| Term {
            name: (*name).to_owned(),
            membership: match j {
                0 => Membership::ShoulderLeft {
                    a: peak(0),
                    b: peak(1),
                },
                6 => Membership::ShoulderRight {
                    a: peak(5),
                    b: peak(6),
                },
                _ => Membership::Triangle {
                    a: peak(j - 1),
                    b: peak(j),
                    c: peak(j + 1),
                },
            },
        })
        .collect()
}

fn table(rows: &[[usize; 7]; 7]) -> Vec<Rule> {
    let mut rules = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        for (j, &c) in row.iter().enumerate() {
            rules.push(Rule {
                antecedent: vec![i, j],
                consequent: c,
            });
        }
    }
    rules
}

fn tuning(name: &str, rows: &[[usize; 7]; 7], range: [f64; 2]) -> FuzzySystem {
    FuzzySystem {
        name: name.to_owned(),
        description: format!("Δ gain table {name}"),
        inputs: vec![
            FuzzyInput {
                name: "e".into(),
                expr: Expr::Signal(Signal::YawError),
                range: [-0.2, 0.2],
                universe: [-3.0, 3.0],
                terms: uniform_terms(-3.0, 3.0),
            },
            FuzzyInput {
                name: "ec".into(),
                expr: Expr::Signal(Signal::YawErrorRate),
                range: [-2.0, 2.0],
                universe: [-3.0, 3.0],
                terms: uniform_terms(-3.0, 3.0),
            },
        ],
        output: FuzzyOutput {
            name: "out".into(),
            universe: [-3.0, 3.0],
            range,
            terms: uniform_terms(-3.0, 3.0),
        },
        rules: table(rows),
        and: AndOp::Min,
        implication: Implication::Min,
        aggregation: Aggregation::Max,
        defuzzifier: Defuzzifier::Centroid { resolution: 100 },
    }
}

/// A strategy with every stage: μ-limited reference, speed PID, K correction, fuzzy-PID with
/// three tables, workload-weighted optimal allocation with scheduled W_v and ξ.
pub fn paper_like() -> Strategy {
    let mu = || Box::new(Expr::Signal(Signal::Mu));
    let g = 9.81;
    let pattern = [
        [6, 6, 5, 5, 4, 3, 3],
        [6, 6, 5, 4, 4, 3, 2],
        [5, 5, 5, 4, 3, 2, 2],
        [5, 5, 4, 3, 2, 1, 1],
        [4, 4, 3, 2, 1, 1, 1],
        [4, 3, 2, 1, 1, 1, 0],
        [3, 3, 1, 1, 1, 0, 0],
    ];
    let correction = FuzzySystem {
        name: "correction".into(),
        description: "correction coefficient K from (β + B1·β̇, μ), Table 1".into(),
        inputs: vec![
            FuzzyInput {
                name: "stability".into(),
                expr: Expr::Binary(
                    BinOp::Add,
                    Box::new(Expr::Signal(Signal::Beta)),
                    Box::new(Expr::Binary(
                        BinOp::Mul,
                        Box::new(Expr::Schedule {
                            schedule: 0,
                            component: 0,
                            arg: mu(),
                        }),
                        Box::new(Expr::Signal(Signal::BetaDot)),
                    )),
                ),
                range: [-0.1, 0.1],
                universe: [-0.1, 0.1],
                terms: uniform_terms(-0.1, 0.1),
            },
            FuzzyInput {
                name: "mu".into(),
                expr: Expr::Signal(Signal::Mu),
                range: [0.1, 1.0],
                universe: [0.1, 1.0],
                terms: uniform_terms(0.1, 1.0),
            },
        ],
        output: FuzzyOutput {
            name: "K".into(),
            universe: [0.6, 1.4],
            range: [0.6, 1.4],
            terms: uniform_terms(0.6, 1.4),
        },
        rules: {
            // The text writes rows = μ, columns = s: antecedent [s, μ] in input order.
            let mut rules = Vec::new();
            for (i, row) in pattern.iter().enumerate() {
                for (j, &c) in row.iter().enumerate() {
                    rules.push(Rule {
                        antecedent: vec![j, i],
                        consequent: c,
                    });
                }
            }
            rules
        },
        and: AndOp::Min,
        implication: Implication::Min,
        aggregation: Aggregation::Max,
        defuzzifier: Defuzzifier::Centroid { resolution: 100 },
    };
    Strategy {
        name: "paper_like".into(),
        description: "hand-built test strategy".into(),
        vehicle: Vehicle::paper(),
        schedules: vec![
            Schedule {
                name: "B1".into(),
                description: "sideslip-rate weight".into(),
                breakpoints: vec![0.2, 0.75],
                values: vec![vec![0.15], vec![0.05]],
            },
            Schedule {
                name: "W_v".into(),
                description: String::new(),
                breakpoints: vec![0.2, 0.75],
                values: vec![vec![1.0, 100.0], vec![1.0, 10.0]],
            },
        ],
        fuzzy: vec![
            correction,
            tuning("dkp", &pattern, [-20000.0, 20000.0]),
            tuning("dki", &pattern, [-2000.0, 2000.0]),
            tuning("dkd", &pattern, [-500.0, 500.0]),
        ],
        road_mu: Expr::Binary(
            BinOp::Div,
            Box::new(Expr::Sum(WheelSignal::Mu)),
            Box::new(Expr::Const(4.0)),
        ),
        reference: Reference {
            yaw_rate_limit: Some(Expr::Binary(
                BinOp::Div,
                Box::new(Expr::Binary(
                    BinOp::Mul,
                    Box::new(Expr::Binary(BinOp::Mul, Box::new(Expr::Const(0.85)), mu())),
                    Box::new(Expr::Const(g)),
                )),
                Box::new(Expr::Signal(Signal::Vx)),
            )),
            sideslip_limit: Some(Expr::Call(
                Func::Atan,
                vec![Expr::Binary(
                    BinOp::Mul,
                    Box::new(Expr::Binary(BinOp::Mul, Box::new(Expr::Const(0.02)), mu())),
                    Box::new(Expr::Const(g)),
                )],
            )),
        },
        speed: Some(Pid {
            error: Expr::Binary(
                BinOp::Sub,
                Box::new(Expr::Signal(Signal::VxDes)),
                Box::new(Expr::Signal(Signal::Vx)),
            ),
            kp: 800.0,
            ki: 50.0,
            kd: 0.0,
            integrator_limit: 100.0,
            derivative_filter: 0.0,
            output_limit: f64::INFINITY,
        }),
        yaw_moment: Some(YawMoment {
            correction: Some(0),
            pid: Pid {
                error: Expr::Binary(
                    BinOp::Sub,
                    Box::new(Expr::Signal(Signal::YawRateNominal)),
                    Box::new(Expr::Signal(Signal::YawRateDes)),
                ),
                kp: 40000.0,
                ki: 1000.0,
                kd: 100.0,
                integrator_limit: 0.5,
                derivative_filter: 0.02,
                output_limit: 4000.0,
            },
            delta_kp: Some(1),
            delta_ki: Some(2),
            delta_kd: Some(3),
        }),
        allocation: Allocation::Optimal(OptimalAllocation {
            weights: WorkloadWeights::Workload { floor: 1e-3 },
            friction_in_cost: true,
            demand_weight: [
                Expr::Schedule {
                    schedule: 1,
                    component: 0,
                    arg: mu(),
                },
                Expr::Schedule {
                    schedule: 1,
                    component: 1,
                    arg: mu(),
                },
            ],
            xi: Expr::Const(1.0),
            bounds: Bounds {
                motor: true,
                friction: true,
            },
            solver: Solver::ActiveSet { max_iterations: 20 },
        }),
    }
}
