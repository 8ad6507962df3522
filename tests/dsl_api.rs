//! The library API other crates rely on: `compile`, `check` with its proof object, the names
//! later tools look up, and the differences between the three strategies.

mod dsl_support;

use yawc_dsl::ir::{self, Allocation, Signal, WorkloadWeights};

fn strategy(name: &str) -> (String, ir::Strategy) {
    let src = std::fs::read_to_string(dsl_support::root().join("strategies").join(name))
        .expect("strategy file");
    let s = yawc_dsl::compile(&src).unwrap_or_else(|d| panic!("{}", d.render(name, &src)));
    (src, s)
}

fn fuzzy<'a>(s: &'a ir::Strategy, name: &str) -> &'a ir::FuzzySystem {
    s.fuzzy
        .iter()
        .find(|f| f.name == name)
        .unwrap_or_else(|| panic!("no fuzzy block {name}"))
}

#[test]
fn checked_carries_the_sha256_of_the_source_bytes() {
    let (src, _) = strategy("adaptive.yaw");
    let (_, checked) = yawc_dsl::check(&src).unwrap();
    assert_eq!(checked.source_hash(), yawc_dsl::sha256_hex(src.as_bytes()));
    assert_eq!(checked.source_hash().len(), 64);
    assert!(checked
        .source_hash()
        .chars()
        .all(|c| c.is_ascii_hexdigit() && !c.is_ascii_uppercase()));
    assert_eq!(
        yawc_dsl::sha256_hex(b"abc"),
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    );
}

#[test]
fn adaptive_has_the_names_later_tools_look_up() {
    let (_, s) = strategy("adaptive.yaw");
    let k = fuzzy(&s, "correction");
    let names: Vec<&str> = k.inputs.iter().map(|i| i.name.as_str()).collect();
    assert_eq!(names, ["stability", "mu"]);
    assert_eq!(k.output.name, "K");
    assert_eq!(k.output.range, [0.8, 1.2]);
    for name in ["dkp", "dki", "dkd"] {
        let f = fuzzy(&s, name);
        let names: Vec<&str> = f.inputs.iter().map(|i| i.name.as_str()).collect();
        assert_eq!(names, ["e", "ec"], "{name}");
        assert_eq!(f.inputs[0].expr, ir::Expr::Signal(Signal::YawError));
        assert_eq!(f.inputs[1].expr, ir::Expr::Signal(Signal::YawErrorRate));
        assert_eq!(f.rules.len(), 49);
    }
    let y = s.yaw_moment.as_ref().unwrap();
    assert_eq!(
        y.correction.map(|i| s.fuzzy[i].name.as_str()),
        Some("correction")
    );
    assert_eq!(y.delta_kp.map(|i| s.fuzzy[i].name.as_str()), Some("dkp"));
}

#[test]
fn adaptive_transcribes_table_3_and_eq_5() {
    let (_, s) = strategy("adaptive.yaw");
    // Every number of the vehicle block, bit for bit: `Vehicle::paper()` is the copy the
    // hand-built test strategies and the plant's defaults take theirs from.
    assert_eq!(s.vehicle, yawc_dsl::ir::Vehicle::paper());
    assert!(s.reference.yaw_rate_limit.is_some() && s.reference.sideslip_limit.is_some());
}

/// Table 1's first row and Table 2's Δki last row, read back from the IR.
#[test]
fn adaptive_rule_tables_are_the_papers() {
    let (_, s) = strategy("adaptive.yaw");
    let row = |f: &ir::FuzzySystem, row_input: usize, row_term: &str| -> Vec<String> {
        let col_input = 1 - row_input;
        let rt = f.inputs[row_input]
            .terms
            .iter()
            .position(|t| t.name == row_term)
            .unwrap();
        let mut cells: Vec<(usize, String)> = f
            .rules
            .iter()
            .filter(|r| r.antecedent[row_input] == rt)
            .map(|r| {
                (
                    r.antecedent[col_input],
                    f.output.terms[r.consequent].name.clone(),
                )
            })
            .collect();
        cells.sort();
        cells.into_iter().map(|(_, t)| t).collect()
    };
    // Table 1, row μ = NB; correction's inputs are [stability, mu], so μ is input 1.
    assert_eq!(
        row(fuzzy(&s, "correction"), 1, "NB"),
        ["PB", "PB", "PB", "PM", "PB", "PB", "PB"]
    );
    // Table 2, Δki, row Δe = PB (as printed); inputs are [e, ec], rows are ec = input 1.
    assert_eq!(
        row(fuzzy(&s, "dki"), 1, "PB"),
        ["NB", "NB", "NM", "NM", "NM", "Z", "Z"]
    );
    assert_eq!(
        row(fuzzy(&s, "dkd"), 1, "NM"),
        ["NB", "NM", "NM", "NS", "PM", "PB", "PM"]
    );
}

#[test]
fn ordinary_differs_from_adaptive_only_in_the_mu_adaptations() {
    let (_, a) = strategy("adaptive.yaw");
    let (_, o) = strategy("ordinary.yaw");
    assert_eq!(a.vehicle, o.vehicle);
    assert_eq!(a.speed, o.speed);
    let (ya, yo) = (
        a.yaw_moment.as_ref().unwrap(),
        o.yaw_moment.as_ref().unwrap(),
    );
    assert_eq!(ya.pid, yo.pid, "same base gains");
    assert!(yo.correction.is_none(), "ordinary has K = 1");
    for name in ["dkp", "dki", "dkd"] {
        assert_eq!(fuzzy(&a, name), fuzzy(&o, name), "same {name} table");
    }
    let (Allocation::Optimal(aa), Allocation::Optimal(oa)) = (&a.allocation, &o.allocation) else {
        panic!("both allocate optimally");
    };
    assert!(matches!(aa.weights, WorkloadWeights::Workload { .. }));
    assert_eq!(oa.weights, WorkloadWeights::Equal);
    assert!(aa.friction_in_cost && !oa.friction_in_cost);
    assert_eq!(aa.bounds, oa.bounds);
    assert_eq!(aa.solver, oa.solver);
    assert!(
        oa.demand_weight
            .iter()
            .all(|w| matches!(w, ir::Expr::Const(_))),
        "constant W_v"
    );
    // The limits read no μ estimate.
    fn reads_mu(e: &ir::Expr) -> bool {
        match e {
            ir::Expr::Signal(Signal::Mu) => true,
            ir::Expr::Wheel(w, _) | ir::Expr::Sum(w) => *w == ir::WheelSignal::Mu,
            ir::Expr::Const(_) | ir::Expr::Signal(_) => false,
            ir::Expr::Schedule { arg, .. } => reads_mu(arg),
            ir::Expr::Neg(x) => reads_mu(x),
            ir::Expr::Binary(_, a, b) => reads_mu(a) || reads_mu(b),
            ir::Expr::Call(_, args) => args.iter().any(reads_mu),
        }
    }
    assert!(reads_mu(a.reference.yaw_rate_limit.as_ref().unwrap()));
    assert!(!reads_mu(o.reference.yaw_rate_limit.as_ref().unwrap()));
    assert!(!reads_mu(o.reference.sideslip_limit.as_ref().unwrap()));
}

#[test]
fn speed_only_has_speed_control_and_an_equal_split() {
    let (_, s) = strategy("speed-only.yaw");
    let (_, a) = strategy("adaptive.yaw");
    assert_eq!(s.speed, a.speed);
    assert!(s.yaw_moment.is_none());
    assert_eq!(s.allocation, Allocation::Equal);
}

#[test]
fn diagnostics_implement_error_and_miette() {
    let d = yawc_dsl::compile("strategy x \"\"\nlet a = yaw_rat\n").unwrap_err();
    let e: &dyn std::error::Error = &d;
    assert!(e.to_string().contains("and 1 more"), "{e}");
    let m: &dyn miette::Diagnostic = &d;
    assert_eq!(m.related().map(|r| r.count()), Some(2));
    let unknown = d
        .iter()
        .find(|x| x.message == "unknown name `yaw_rat`")
        .expect("reported");
    assert_eq!(unknown.hint.as_deref(), Some("did you mean `yaw_rate`?"));
    assert!(d.iter().any(|x| x.message == "missing `vehicle` block"));
}
