//! Criterion: the generated `adaptive` controller against the interpreter, step for step on the
//! same closed-loop sensor trace, and the code generator itself (strategy text → formatted Rust).
//!
//! The sensor trace is recorded once from the interpreter driving `dlc-mu-split` (the paper's
//! Fig 4 manoeuvre), so both controllers see realistic states — fuzzy cells change, bounds bind
//! sometimes — rather than one repeated vector. Each iteration steps through 1000 consecutive
//! samples; divide the medians by 1000 for the time per step, and the two by each other for
//! the speed ratio.

use std::path::Path;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use yawc_runtime::interp::Interpreter;
use yawc_runtime::sim::{scenario, Overrides, Simulation};
use yawc_runtime::{Controller, Sensors};

const TRACE_LEN: usize = 1000;

fn adaptive_source() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../strategies/adaptive.yaw");
    std::fs::read_to_string(path).expect("strategies/adaptive.yaw")
}

/// `TRACE_LEN` sensor vectors from the middle of the μ-split lane change.
fn sensor_trace(source: &str) -> Vec<Sensors> {
    let strategy = yawc_dsl::compile(source).expect("adaptive.yaw checks");
    let scenario = scenario("dlc-mu-split", &Overrides::default()).expect("built-in scenario");
    let mut controller = Interpreter::new(&strategy);
    let mut simulation = Simulation::new(&scenario);
    let mut trace = Vec::with_capacity(TRACE_LEN);
    let mut step = 0;
    while !simulation.is_finished() && trace.len() < TRACE_LEN {
        let sensors = simulation.sensors();
        simulation.step(&mut controller);
        // Skip the straight entry; keep the lane change.
        if step >= 4000 {
            trace.push(sensors);
        }
        step += 1;
    }
    assert_eq!(trace.len(), TRACE_LEN, "the scenario is long enough");
    trace
}

fn steps(c: &mut Criterion) {
    let source = adaptive_source();
    let trace = sensor_trace(&source);
    let strategy = yawc_dsl::compile(&source).expect("adaptive.yaw checks");
    let mut group = c.benchmark_group("adaptive_step_x1000");
    group.bench_function("generated", |b| {
        let mut controller = yawc_strategies::adaptive::Controller::new();
        b.iter(|| {
            for sensors in &trace {
                black_box(controller.step(black_box(sensors), 0.001));
            }
        })
    });
    group.bench_function("interpreter", |b| {
        let mut controller = Interpreter::new(&strategy);
        b.iter(|| {
            for sensors in &trace {
                black_box(controller.step(black_box(sensors), 0.001));
            }
        })
    });
    group.finish();
}

fn generation(c: &mut Criterion) {
    let source = adaptive_source();
    c.bench_function("adaptive_text_to_formatted_rust", |b| {
        b.iter(|| {
            let (strategy, checked) = yawc_dsl::check(black_box(&source)).expect("checks");
            black_box(yawc_codegen::generate(&strategy, &checked).expect("generates"))
        })
    });
}

criterion_group!(benches, steps, generation);
criterion_main!(benches);
