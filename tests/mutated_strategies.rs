//! Strategies with their numbers replaced by extreme values, run closed loop: any text that
//! checks drives the simulator through a whole manoeuvre without a panic, with finite torques
//! within its own motor envelope at every step and finite metrics; and the code generator
//! turns it into the same Rust twice, or says why it cannot, without a panic.
//!
//! The checker's limits on values are the first line of defence; this test covers what passes
//! them (zero gains, huge ranges, tiny weights), where the interpreter's safe fallback and the
//! allocator's bounds have to hold.

use std::path::Path;

use proptest::prelude::*;
use yawc_runtime::interp::{motor_envelope, Interpreter};
use yawc_runtime::sim::{self, Overrides};

const FILES: [&str; 2] = ["adaptive.yaw", "ordinary.yaw"];
const SCENARIOS: [&str; 3] = ["dlc-joint", "split-mu-braking", "dlc-mu-split"];
/// What a number literal is replaced by: zeros, signs, the ends of `f64` and plain odd values.
const EXTREMES: [&str; 10] = [
    "0", "-0", "-1", "1e308", "1e-300", "3", "-3", "1e9", "100000", "0.5",
];

fn source(file: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("strategies")
        .join(file);
    std::fs::read_to_string(path).expect("strategy files are readable")
}

/// Byte spans of the number literals of `text` outside comments and strings, as the grammar's
/// `number` rule reads them: a digit not preceded by a letter, digit, `_` or `.`, then digits
/// with an optional fraction and exponent.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let digits_from = |mut i: usize| {
        while i < bytes.len() && bytes[i].is_ascii_digit() {
            i += 1;
        }
        i
    };
    let mut spans = Vec::new();
    let (mut i, mut in_comment, mut in_string) = (0, false, false);
    while i < bytes.len() {
        let b = bytes[i];
        match b {
            b'\n' => (in_comment, in_string) = (false, false),
            b'#' if !in_string => in_comment = true,
            b'"' if !in_comment => in_string = !in_string,
            _ => {}
        }
        let starts = !in_comment
            && !in_string
            && b.is_ascii_digit()
            && (i == 0
                || !(bytes[i - 1].is_ascii_alphanumeric() || matches!(bytes[i - 1], b'_' | b'.')));
        if !starts {
            i += 1;
            continue;
        }
        let start = i;
        i = digits_from(i);
        if bytes.get(i) == Some(&b'.') {
            i = digits_from(i + 1);
        }
        if matches!(bytes.get(i), Some(b'e' | b'E')) {
            let sign = usize::from(matches!(bytes.get(i + 1), Some(b'+' | b'-')));
            if bytes.get(i + 1 + sign).is_some_and(u8::is_ascii_digit) {
                i = digits_from(i + 1 + sign);
            }
        }
        spans.push((start, i));
    }
    spans
}

/// `text` with the literals picked by `picks` (indices modulo their count) replaced, then the
/// line `drop` (modulo the line count) removed if it is `Some`: a bound, a limit, a schedule
/// point or a rule row gone.
fn mutate(text: &str, picks: &[(usize, usize)], drop: Option<usize>) -> String {
    let spans = numbers(text);
    let mut chosen: Vec<((usize, usize), &str)> = picks
        .iter()
        .map(|&(n, v)| (spans[n % spans.len()], EXTREMES[v % EXTREMES.len()]))
        .collect();
    chosen.sort_by_key(|((start, _), _)| std::cmp::Reverse(*start));
    chosen.dedup_by_key(|((start, _), _)| *start);
    let mut out = text.to_owned();
    for ((start, end), value) in chosen {
        out.replace_range(start..end, value);
    }
    match drop {
        Some(line) => {
            let mut lines: Vec<&str> = out.lines().collect();
            lines.remove(line % lines.len());
            lines.join("\n") + "\n"
        }
        None => out,
    }
}

#[test]
fn the_strategies_have_numbers_to_mutate() {
    for file in FILES {
        let text = source(file);
        let spans = numbers(&text);
        assert!(spans.len() > 50, "{file}: {} literals", spans.len());
        for (start, end) in spans {
            let literal = &text[start..end];
            assert!(
                literal.parse::<f64>().is_ok(),
                "{file}: `{literal}` is not a number"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("YAWC_FUZZ_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(64)
    ))]

    #[test]
    fn checked_mutants_run_closed_loop_within_their_motor_envelope(
        file in 0..FILES.len(),
        scenario in 0..SCENARIOS.len(),
        picks in proptest::collection::vec((any::<usize>(), any::<usize>()), 1..4),
        drop in proptest::option::of(any::<usize>()),
    ) {
        let text = mutate(&source(FILES[file]), &picks, drop);
        let strategy = match yawc_dsl::compile(&text) {
            Ok(strategy) => strategy,
            Err(diagnostics) => {
                prop_assert!(!diagnostics.is_empty());
                return Ok(());
            }
        };
        let motor = motor_envelope(&strategy.vehicle.motor);
        let scenario = sim::scenario(SCENARIOS[scenario], &Overrides::default())
            .expect("built-in scenario");
        let run = sim::run(&scenario, &mut Interpreter::new(&strategy));
        prop_assert!(!run.trace.samples.is_empty());
        for sample in &run.trace.samples {
            for wheel in 0..4 {
                let torque = sample.command.torque[wheel];
                let limit = motor.torque_limit(sample.sensors.omega[wheel]);
                prop_assert!(
                    torque.is_finite() && torque.abs() <= limit * (1.0 + 1e-12),
                    "t = {} s, wheel {wheel}: torque {torque}, envelope {limit}\n{text}",
                    sample.time
                );
            }
        }
        let m = &run.metrics;
        for (name, value) in [
            ("max |β|", m.max_abs_sideslip),
            ("max |γ|", m.max_abs_yaw_rate),
            ("path RMS error", m.path_rms_error),
            ("RMS yaw moment", m.rms_yaw_moment),
        ] {
            prop_assert!(value.is_finite(), "{name} is {value}\n{text}");
        }
    }

    #[test]
    fn checked_mutants_generate_deterministic_rust(
        file in 0..FILES.len(),
        picks in proptest::collection::vec((any::<usize>(), any::<usize>()), 1..4),
        drop in proptest::option::of(any::<usize>()),
    ) {
        let text = mutate(&source(FILES[file]), &picks, drop);
        let Ok((strategy, checked)) = yawc_dsl::check(&text) else {
            return Ok(());
        };
        let first = yawc_codegen::generate(&strategy, &checked);
        let second = yawc_codegen::generate(&strategy, &checked);
        match (first, second) {
            (Ok(a), Ok(b)) => {
                prop_assert_eq!(&a, &b, "generation is not deterministic\n{}", text);
                prop_assert!(a.starts_with("// @generated by yawc"));
            }
            (Err(a), Err(b)) => prop_assert_eq!(a.to_string(), b.to_string()),
            (a, b) => prop_assert!(false, "{:?} then {:?}\n{}", a.is_ok(), b.is_ok(), text),
        }
    }
}
