//! Every strategy in `strategies/` runs every built-in scenario through the interpreter.

use std::path::Path;

use yawc_dsl::ir::Strategy;
use yawc_runtime::interp::Interpreter;
use yawc_runtime::sim::{self, Overrides};

fn strategies() -> Vec<Strategy> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../strategies");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("strategies/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaw"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| {
            let source = std::fs::read_to_string(f).unwrap();
            yawc_dsl::compile(&source)
                .unwrap_or_else(|d| panic!("{}", d.render(&f.display().to_string(), &source)))
        })
        .collect()
}

#[test]
fn every_strategy_runs_every_scenario() {
    let strategies = strategies();
    let names: Vec<&str> = strategies.iter().map(|s| s.name.as_str()).collect();
    for expected in ["adaptive", "ordinary", "speed_only"] {
        assert!(names.contains(&expected), "{names:?}");
    }
    let scenarios = sim::scenarios();
    assert!(scenarios.len() >= 4);
    // Two threads: the scenarios split between them, each running every strategy.
    let (left, right) = scenarios.split_at(scenarios.len() / 2);
    std::thread::scope(|scope| {
        for half in [left, right] {
            let strategies = &strategies;
            scope.spawn(move || {
                for spec in half {
                    let scenario = sim::scenario(spec.name, &Overrides::default()).unwrap();
                    for strategy in strategies {
                        let mut controller = Interpreter::new(strategy);
                        let run = sim::run(&scenario, &mut controller);
                        let m = &run.metrics;
                        let context = format!("{} on {}", strategy.name, spec.name);
                        assert!(!run.trace.samples.is_empty(), "{context}");
                        assert!(m.reached_end, "{context}: {m:?}");
                        assert_eq!(m.fallback_steps, 0, "{context}: the fallback fired");
                        assert!(m.yaw_rate_rms_error.is_finite(), "{context}");
                        for sample in &run.trace.samples {
                            let torque = sample.command.torque;
                            assert!(
                                torque
                                    .iter()
                                    .all(|t| t.is_finite() && t.abs() <= 340.0 + 1e-9),
                                "{context}: {torque:?}"
                            );
                        }
                        if strategy.yaw_moment.is_none() {
                            assert!(run.trace.samples.iter().all(|s| s.command.mz_des == 0.0));
                        }
                    }
                }
            });
        }
    });
}
