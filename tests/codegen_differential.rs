//! Differential tests: every generated controller against the interpreter, bit for bit.
//!
//! The interpreter defines the semantics (`yawc_runtime::interp`); the generated code must give
//! the same bits for every field of every command: on every built-in scenario (run in
//! lockstep, so both see exactly the sensors the closed loop produces), on seeded random sensor
//! sequences including NaN, infinite and absurd values and odd control periods, and, per fuzzy
//! system, on dense input grids that hit every term peak and cell boundary.

mod codegen_support;

use codegen_support::*;
use yawc_runtime::interp::Interpreter;
use yawc_runtime::sim::{self, scenario, scenarios, Overrides};
use yawc_runtime::{Command, Controller, Sensors};

/// The interpreter and the compiled-in generated controller of one strategy text.
fn pair(source: &str) -> (Interpreter, Box<dyn Controller + Send>) {
    let strategy = yawc_dsl::compile(source).expect("shipped strategies check");
    let hash = yawc_dsl::sha256_hex(source.as_bytes());
    let generated = yawc_strategies::by_source_hash(&hash)
        .or_else(|| yawc_strategies::codegen_fixtures::by_source_hash(&hash))
        .expect(
            "every strategies/*.yaw, strategies/ablation/*.yaw and codegen fixture is compiled \
             into yawc-strategies",
        );
    (Interpreter::new(&strategy), generated())
}

/// Steps both controllers; the simulator gets the interpreter's command, and the first step
/// where the two differ in any bit is remembered.
struct Lockstep {
    interpreter: Interpreter,
    generated: Box<dyn Controller + Send>,
    steps: usize,
    fallbacks: usize,
    first_mismatch: Option<(usize, Sensors, Command, Command)>,
}

impl Controller for Lockstep {
    fn reset(&mut self) {
        self.interpreter.reset();
        self.generated.reset();
    }

    fn step(&mut self, sensors: &Sensors, dt: f64) -> Command {
        let expected = self.interpreter.step(sensors, dt);
        let actual = self.generated.step(sensors, dt);
        if self.first_mismatch.is_none() && command_bits(&expected) != command_bits(&actual) {
            self.first_mismatch = Some((self.steps, *sensors, expected, actual));
        }
        self.steps += 1;
        self.fallbacks += usize::from(expected.fallback);
        expected
    }
}

#[test]
fn every_strategy_matches_the_interpreter_on_every_scenario() {
    let sources = strategy_sources();
    assert!(sources.len() >= 3, "the paper's three strategies exist");
    let ablations = ablation_sources();
    assert!(ablations.len() >= 4, "the four ablation variants exist");
    let fixtures = fixture_sources();
    assert!(fixtures.len() >= 2, "the codegen fixtures exist");
    for (file, source) in sources.iter().chain(&ablations).chain(&fixtures) {
        for spec in scenarios() {
            let scenario = scenario(spec.name, &Overrides::default()).expect("built-in scenario");
            let (interpreter, generated) = pair(source);
            let mut lockstep = Lockstep {
                interpreter,
                generated,
                steps: 0,
                fallbacks: 0,
                first_mismatch: None,
            };
            let run = sim::run(&scenario, &mut lockstep);
            assert!(
                lockstep.steps > 1000,
                "{file} on {}: ran {} steps",
                spec.name,
                lockstep.steps
            );
            assert_eq!(run.trace.samples.len(), lockstep.steps);
            if let Some((step, sensors, expected, actual)) = lockstep.first_mismatch {
                panic!(
                    "{file} on {}: step {step} differs\nsensors {sensors:?}\ninterpreter {expected:?}\ngenerated   {actual:?}",
                    spec.name
                );
            }
        }
    }
}

#[test]
fn every_strategy_matches_the_interpreter_on_random_sensor_sequences() {
    for (file, source) in compiled_sources() {
        for seed in 0..8u64 {
            let (mut interpreter, mut generated) = pair(&source);
            let mut rng = Rng(0xd1ff_0000 + seed);
            // Seeds 0–3 are clean sequences; 4–7 corrupt about one value in twenty.
            let p_bad = if seed < 4 { 0.0 } else { 0.05 };
            let mut fallbacks = 0;
            for step in 0..3000 {
                let sensors = random_sensors(&mut rng, p_bad);
                let dt = random_dt(&mut rng, p_bad);
                let expected = interpreter.step(&sensors, dt);
                let actual = generated.step(&sensors, dt);
                assert_eq!(
                    command_bits(&expected),
                    command_bits(&actual),
                    "{file}, seed {seed}, step {step}: sensors {sensors:?}, dt {dt}\ninterpreter {expected:?}\ngenerated   {actual:?}"
                );
                fallbacks += usize::from(expected.fallback);
                if step % 500 == 499 {
                    interpreter.reset();
                    generated.reset();
                }
            }
            if p_bad > 0.0 {
                assert!(
                    fallbacks > 0,
                    "{file}, seed {seed}: the corrupted sequence never fell back"
                );
            }
        }
    }
}

/// Inputs for one fuzzy input: a dense grid over a margin beyond its physical range, every
/// term-peak neighbourhood to the last bit, and non-finite values.
fn probe_values(range: [f64; 2], peaks: &[f64]) -> Vec<f64> {
    let (lo, hi) = (range[0], range[1]);
    let span = hi - lo;
    let mut values: Vec<f64> = (0..=160)
        .map(|i| lo - 0.25 * span + 1.5 * span * f64::from(i) / 160.0)
        .collect();
    for &p in peaks {
        values.extend([
            p,
            f64::from_bits(p.to_bits() + 1),
            f64::from_bits(p.to_bits().wrapping_sub(1)),
            -p,
        ]);
    }
    values.extend([
        lo,
        hi,
        0.0,
        -0.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        1e300,
        -1e300,
    ]);
    values
}

/// Physical values at the term peaks of input `k` (the affine range → universe map inverted).
fn physical_peaks(system: &yawc_dsl::ir::FuzzySystem, k: usize) -> Vec<f64> {
    let input = &system.inputs[k];
    input
        .terms
        .iter()
        .map(|t| t.membership.centre())
        .map(|u| {
            input.range[0]
                + (u - input.universe[0]) * (input.range[1] - input.range[0])
                    / (input.universe[1] - input.universe[0])
        })
        .collect()
}

/// The strategy of `source` and the index of its fuzzy system `name`.
fn find_system(source: &str, name: &str) -> (yawc_dsl::ir::Strategy, usize) {
    let strategy = yawc_dsl::compile(source).expect("shipped strategies check");
    let index = strategy
        .fuzzy
        .iter()
        .position(|s| s.name == name)
        .expect("the system exists");
    (strategy, index)
}

/// Compares a generated one-input `infer` with the interpreter's general kernel.
fn check_one_input_system(source: &str, system_name: &str, infer: fn(f64) -> f64) {
    let (strategy, index) = find_system(source, system_name);
    let system = &strategy.fuzzy[index];
    assert_eq!(system.inputs.len(), 1);
    let mut interpreter = Interpreter::new(&strategy);
    let mut xs = probe_values(system.inputs[0].range, &physical_peaks(system, 0));
    let mut rng = Rng(0x0e1e_0001);
    let r = system.inputs[0].range;
    xs.extend((0..20_000).map(|_| rng.uniform(r[0], r[1])));
    for x in xs {
        let expected = interpreter.evaluate_fuzzy(index, &[x]).expect("one input");
        let actual = infer(x);
        assert_eq!(
            expected.to_bits(),
            actual.to_bits(),
            "{system_name}({x:e}): interpreter {expected:e}, generated {actual:e}"
        );
    }
}

/// Compares a generated two-input `infer` with the interpreter's general kernel on the cross
/// product of probe values of both inputs, and on random pairs.
fn check_two_input_system(source: &str, system_name: &str, infer: fn(f64, f64) -> f64) {
    let (strategy, index) = find_system(source, system_name);
    let system = &strategy.fuzzy[index];
    assert_eq!(system.inputs.len(), 2);
    let physical_peaks = |k: usize| physical_peaks(system, k);
    let xs = probe_values(system.inputs[0].range, &physical_peaks(0));
    let ys = probe_values(system.inputs[1].range, &physical_peaks(1));
    let mut interpreter = Interpreter::new(&strategy);
    let mut compared = 0;
    for &x in &xs {
        for &y in &ys {
            let expected = interpreter
                .evaluate_fuzzy(index, &[x, y])
                .expect("two inputs");
            let actual = infer(x, y);
            assert_eq!(
                expected.to_bits(),
                actual.to_bits(),
                "{system_name}({x:e}, {y:e}): interpreter {expected:e}, generated {actual:e}"
            );
            compared += 1;
        }
    }
    let mut rng = Rng(0xf022_7000);
    for _ in 0..20_000 {
        let r0 = system.inputs[0].range;
        let r1 = system.inputs[1].range;
        let x = rng.uniform(r0[0], r0[1]);
        let y = rng.uniform(r1[0], r1[1]);
        let expected = interpreter
            .evaluate_fuzzy(index, &[x, y])
            .expect("two inputs");
        assert_eq!(
            expected.to_bits(),
            infer(x, y).to_bits(),
            "{system_name}({x:e}, {y:e})"
        );
        compared += 1;
    }
    assert!(compared > 40_000);
}

#[test]
fn adaptive_fuzzy_systems_match_the_general_kernel() {
    let source = std::fs::read_to_string(strategy_path("adaptive.yaw")).expect("adaptive.yaw");
    check_two_input_system(
        &source,
        "correction",
        yawc_strategies::adaptive::correction::infer,
    );
    check_two_input_system(&source, "dkp", yawc_strategies::adaptive::dkp::infer);
    check_two_input_system(&source, "dki", yawc_strategies::adaptive::dki::infer);
    check_two_input_system(&source, "dkd", yawc_strategies::adaptive::dkd::infer);
}

#[test]
fn ordinary_fuzzy_systems_match_the_general_kernel() {
    let source = std::fs::read_to_string(strategy_path("ordinary.yaw")).expect("ordinary.yaw");
    check_two_input_system(&source, "dkp", yawc_strategies::ordinary::dkp::infer);
    check_two_input_system(&source, "dki", yawc_strategies::ordinary::dki::infer);
    check_two_input_system(&source, "dkd", yawc_strategies::ordinary::dkd::infer);
}

#[test]
fn fixture_fuzzy_systems_match_the_general_kernel() {
    let source = std::fs::read_to_string(fixture_path("shapes.yaw")).expect("shapes.yaw");
    use yawc_strategies::codegen_fixtures::shapes;
    // `correction` has gaussian terms, so its generated `infer` calls the general kernel
    // (the path the interpreter takes too) on the `SYSTEM` tables the generator emitted:
    // here the comparison checks those tables, not a second implementation.
    check_one_input_system(&source, "correction", shapes::correction::infer);
    check_one_input_system(&source, "dkp", shapes::dkp::infer);
    check_two_input_system(&source, "dkd", shapes::dkd::infer);
}
