//! Criterion: one interpreter step of `strategies/adaptive.yaw` on sensors recorded in a run.

use std::path::Path;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use yawc_runtime::interp::Interpreter;
use yawc_runtime::sim::{self, Overrides};
use yawc_runtime::{Controller, Sensors};

fn recorded_sensors(strategy: &yawc_dsl::ir::Strategy) -> Vec<Sensors> {
    let scenario = sim::scenario("dlc-mu-split", &Overrides::default()).expect("built-in scenario");
    let mut controller = Interpreter::new(strategy);
    let run = sim::run(&scenario, &mut controller);
    run.trace.samples.iter().map(|s| s.sensors).collect()
}

fn interpreter_step(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../strategies/adaptive.yaw");
    let source = std::fs::read_to_string(&path).expect("adaptive.yaw");
    let strategy = yawc_dsl::compile(&source).expect("adaptive.yaw compiles");
    let trace = recorded_sensors(&strategy);
    let mut controller = Interpreter::new(&strategy);
    let mut k = 0;
    c.bench_function("interp_step_adaptive", |b| {
        b.iter(|| {
            let command = controller.step(black_box(&trace[k]), 0.001);
            k = (k + 1) % trace.len();
            black_box(command)
        })
    });
}

criterion_group!(benches, interpreter_step);
criterion_main!(benches);
