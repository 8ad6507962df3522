//! `yawc report` end to end: a small report on disk, and located errors on bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn yawc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_yawc"))
        .args(args)
        .output()
        .expect("yawc runs")
}

fn strategy(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("strategies")
        .join(name)
        .display()
        .to_string()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("yawc-cli-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn one_strategy_report_has_every_scenario_and_its_plots() {
    let out = scratch("one");
    let run = yawc(&[
        "report",
        &strategy("speed-only.yaw"),
        "--out",
        &out.display().to_string(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("report.md (4 runs"), "{stdout}");
    // One progress line per run on stderr.
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(
        stderr.lines().filter(|l| l.starts_with('[')).count(),
        4,
        "{stderr}"
    );
    let report = std::fs::read_to_string(out.join("report.md")).expect("report.md written");
    for scenario in ["dlc-mu-split", "dlc-joint", "split-mu-braking", "dlc-dry"] {
        assert!(
            report.contains(&format!("## {scenario}")),
            "{scenario} section"
        );
        let plot = out
            .join(scenario)
            .join(format!("{scenario}-phase-plane.svg"));
        assert!(plot.exists(), "{} written", plot.display());
        assert!(report.contains(&format!("{scenario}/{scenario}-phase-plane.svg")));
    }
    // Without ordinary and adaptive there is nothing to compare or check.
    assert!(!report.contains("Adaptive against ordinary"));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).expect("report.json"))
            .expect("valid JSON");
    assert_eq!(json["scenarios"].as_array().map(Vec::len), Some(4));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_strategy_gives_located_diagnostics_and_exit_1() {
    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/err/allocation_settings.yaw");
    let run = yawc(&[
        "report",
        &fixture.display().to_string(),
        "--out",
        &scratch("bad").display().to_string(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("allocation_settings.yaw:15:1"), "{stderr}");
}

#[test]
fn missing_file_and_unwritable_output_exit_1() {
    let run = yawc(&["report", "/nonexistent/strategy.yaw"]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("cannot read /nonexistent/strategy.yaw"));

    let file = scratch("file");
    std::fs::write(&file, "not a directory").expect("scratch file");
    let out = file.join("sub");
    let run = yawc(&[
        "report",
        &strategy("speed-only.yaw"),
        "--out",
        &out.display().to_string(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("cannot write"));
    let _ = std::fs::remove_file(&file);
}
