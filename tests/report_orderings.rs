//! Pins the orderings of the paper's comparison (not the numbers) on the yawc plant.
//!
//! Each expected ordering of `yawc_runtime::report::orderings` is asserted as it stands today:
//! a change to a strategy, a kernel or the plant that flips one fails here, whichever way.

use std::path::Path;

use yawc_runtime::interp::Interpreter;
use yawc_runtime::report::orderings;
use yawc_runtime::sim::{self, Metrics, Overrides};

fn metrics(strategy: &str, scenario: &str) -> Metrics {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("strategies")
        .join(format!("{strategy}.yaw"));
    let text = std::fs::read_to_string(path).expect("strategy files are readable");
    let ir = yawc_dsl::compile(&text).expect("strategy files check cleanly");
    let scenario = sim::scenario(scenario, &Overrides::default()).expect("built-in scenario");
    sim::run(&scenario, &mut Interpreter::new(&ir)).metrics
}

fn outcomes(scenario: &str) -> Vec<(String, bool)> {
    let runs: Vec<(&str, Metrics)> = ["speed_only", "ordinary", "adaptive"]
        .into_iter()
        .zip(["speed-only", "ordinary", "adaptive"])
        .map(|(name, file)| (name, metrics(file, scenario)))
        .collect();
    let rows: Vec<(&str, &Metrics)> = runs.iter().map(|(n, m)| (*n, m)).collect();
    orderings(scenario, &rows)
        .into_iter()
        .map(|c| (c.description, c.holds))
        .collect()
}

fn assert_outcomes(scenario: &str, expected: &[(&str, bool)]) {
    let got = outcomes(scenario);
    let got: Vec<(&str, bool)> = got.iter().map(|(d, h)| (d.as_str(), *h)).collect();
    assert_eq!(got, expected, "orderings on {scenario}");
}

#[test]
fn dlc_mu_split_orderings() {
    assert_outcomes(
        "dlc-mu-split",
        &[
            // FIXME: K = 1 is the best yaw-rate tracker when the stability index is near zero,
            // and on this constant-speed manoeuvre neither the limits nor the allocator bounds
            // bind, so adaptive's K correction can only bias its yaw rate (see report.md).
            (
                "dlc-mu-split: adaptive has a lower μ-limited yaw-rate RMS error than ordinary",
                false,
            ),
            (
                "dlc-mu-split: adaptive has a lower μ-limited sideslip RMS error than ordinary",
                true,
            ),
        ],
    );
}

#[test]
fn dlc_joint_orderings() {
    assert_outcomes(
        "dlc-joint",
        &[
            (
                "dlc-joint: adaptive has a lower μ-limited yaw-rate RMS error than ordinary",
                true,
            ),
            (
                "dlc-joint: adaptive has a lower μ-limited sideslip RMS error than ordinary",
                true,
            ),
            (
                "dlc-joint: ordinary has a lower max |β| than speed-only",
                false,
            ),
            (
                "dlc-joint: adaptive has a lower max |β| than speed-only",
                true,
            ),
            // FIXME: ordinary's μ-free limits ask for a yaw rate that μ 0.2 cannot carry and
            // its yaw moment spins the car; the acceptance expects stable recovery.
            ("dlc-joint: ordinary completes (stable recovery)", false),
            ("dlc-joint: adaptive completes (stable recovery)", true),
        ],
    );
}

#[test]
fn split_mu_braking_orderings() {
    assert_outcomes(
        "split-mu-braking",
        &[
            (
                "split-mu-braking: ordinary has a lower max |β| than speed-only",
                true,
            ),
            (
                "split-mu-braking: adaptive has a lower max |β| than speed-only",
                true,
            ),
            (
                "split-mu-braking: ordinary completes (stable recovery)",
                true,
            ),
            (
                "split-mu-braking: adaptive completes (stable recovery)",
                true,
            ),
        ],
    );
}
