//! `yawc report` end to end: a small report on disk, and located errors on bad input.

use std::path::Path;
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

/// A scratch directory, removed when the test ends (pass or fail).
fn scratch() -> tempfile::TempDir {
    tempfile::tempdir().expect("scratch dir")
}

/// `yawc report` of these files of `strategies/` into `out`, which must succeed.
fn successful_report(files: &[&str], out: &Path) -> Output {
    let mut args = vec!["report".to_string()];
    args.extend(files.iter().map(|f| strategy(f)));
    args.extend(["--out".to_string(), out.display().to_string()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let run = yawc(&args);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    run
}

#[test]
fn one_strategy_report_has_every_scenario_and_its_plots() {
    let scratch = scratch();
    let out = scratch.path().join("report");
    let run = successful_report(&["speed-only.yaw"], &out);
    let stdout = String::from_utf8_lossy(&run.stdout);
    // 4 scenarios, each with both preview drivers.
    assert!(stdout.contains("report.md (8 runs"), "{stdout}");
    assert!(
        stdout.contains("no expected ordering applies (they need strategies named ordinary and"),
        "a report without ordinary and adaptive says no ordering applies: {stdout}"
    );
    // One progress line per run on stderr.
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(
        stderr.lines().filter(|l| l.starts_with('[')).count(),
        8,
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
}

#[test]
fn bad_strategy_gives_located_diagnostics_and_exit_1() {
    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/err/allocation_settings.yaw");
    let scratch = scratch();
    let run = yawc(&[
        "report",
        &fixture.display().to_string(),
        "--out",
        &scratch.path().display().to_string(),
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

    let scratch = scratch();
    let file = scratch.path().join("file");
    std::fs::write(&file, "not a directory").expect("scratch file");
    let out = file.join("sub");
    let run = yawc(&[
        "report",
        &strategy("speed-only.yaw"),
        "--out",
        &out.display().to_string(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains(&format!("{} is a file, not a directory", file.display())),
        "{stderr}"
    );
    assert!(
        !stderr.contains("speed-only on"),
        "refused before any run: {stderr}"
    );
}

/// `report.md` without its header (which says which engine ran what) and `report.json` without
/// the per-result engine.
fn engine_free(dir: &Path) -> (String, String) {
    let md = std::fs::read_to_string(dir.join("report.md")).expect("report.md written");
    let body = md
        .split_once("\n## ")
        .map(|(_, rest)| rest.to_owned())
        .expect("report.md has sections");
    let json = std::fs::read_to_string(dir.join("report.json")).expect("report.json written");
    let json: String = json
        .lines()
        .filter(|l| !l.contains("\"engine\""))
        .collect::<Vec<_>>()
        .join("\n");
    (body, json)
}

#[test]
fn generated_and_interpreted_reports_are_identical() {
    let files = [strategy("ordinary.yaw"), strategy("adaptive.yaw")];
    let (generated, interp) = (scratch(), scratch());
    let (generated, interp) = (generated.path(), interp.path());
    let run = |engine: &str, out: &Path| {
        let mut args = vec!["report", "--engine", engine, "--out"];
        let out = out.display().to_string();
        args.push(&out);
        args.extend(files.iter().map(String::as_str));
        let run = yawc(&args);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        String::from_utf8_lossy(&run.stdout).into_owned()
    };
    let stdout = run("generated", generated);
    // The strategies as written (8 main runs, both in the speed and μ rows, ordinary in every K-range row and adaptive in the one at its own range, both
    // at gain × 1 and at their own cornering stiffnesses, ordinary at its own design μ, both
    // again with the other driver on every scenario) have compiled controllers; the other
    // variants run through the interpreter. No ablation variant is given, so no ablation runs.
    assert!(
        stdout.contains("(102 runs, 60 through generated controllers;"),
        "{stdout}"
    );
    assert!(run("interp", interp).contains("(102 runs, 0 through generated controllers;"));
    let md = std::fs::read_to_string(generated.join("report.md")).expect("report.md written");
    assert!(!md.contains("## Ablation"), "{md}");
    assert!(!md.contains("ablation variants does better"), "{md}");
    assert!(
        md.contains("(`strategies/adaptive.yaw`, generated controller)"),
        "{md}"
    );
    // Where adaptive does worse is said in words, one line per scenario.
    let worse = md
        .split("## Where adaptive does worse than ordinary")
        .nth(1)
        .expect("the section on where adaptive does worse");
    for scenario in ["dlc-mu-split", "dlc-joint", "split-mu-braking", "dlc-dry"] {
        assert!(worse.contains(&format!("- **{scenario}**: ")), "{worse}");
    }
    let (a, b) = (engine_free(generated), engine_free(interp));
    assert!(a.0 == b.0, "report.md differs between the engines");
    assert!(a.1 == b.1, "report.json differs between the engines");
    // And the plots, byte for byte (the README says so of the numbers and the plots).
    let mut plots = 0;
    for scenario in ["dlc-mu-split", "dlc-joint", "split-mu-braking", "dlc-dry"] {
        let dir = generated.join(scenario);
        let entries = std::fs::read_dir(&dir).expect("a plot directory per scenario");
        for entry in entries.map(|e| e.expect("readable entry").path()) {
            let name = entry.file_name().expect("a file name");
            let (from_generated, from_interp) = (
                std::fs::read(&entry).expect("plot readable"),
                std::fs::read(interp.join(scenario).join(name)).expect("the same plot"),
            );
            assert!(
                from_generated == from_interp,
                "{} differs between the engines",
                entry.display()
            );
            plots += 1;
        }
    }
    assert!(plots >= 20, "{plots} plots");
}

#[test]
fn an_unknown_report_engine_is_refused() {
    let scratch = scratch();
    let run = yawc(&[
        "report",
        "--engine",
        "jit",
        "--out",
        &scratch.path().display().to_string(),
    ]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("unknown engine `jit`; valid engines: generated, interp"),
        "{stderr}"
    );
}

#[test]
fn a_strategy_given_twice_gets_a_row_of_its_own() {
    let scratch = scratch();
    let out = scratch.path().join("report");
    successful_report(&["speed-only.yaw", "speed-only.yaw"], &out);
    let report = std::fs::read_to_string(out.join("report.md")).expect("report.md written");
    for row in ["| speed_only |", "| speed_only-2 |"] {
        assert_eq!(
            report.lines().filter(|line| line.starts_with(row)).count(),
            4,
            "one `{row}` row per scenario table:\n{report}"
        );
    }
    // Without ordinary and adaptive no expected ordering applies, and the driver table says so
    // rather than counting "0 of 0".
    assert!(report.contains("| none apply |"), "{report}");
    assert!(!report.contains("0 of 0"), "{report}");
}

/// A report of strategies named on the command line says only what it has: with one strategy
/// no percentages, no orderings said to hold and no interpreter runs to explain; `--ablation`
/// gives it an ablation table; and every plot it writes is linked.
#[test]
fn a_report_of_named_files_says_only_what_it_has() {
    let scratch = scratch();
    let out = scratch.path().display().to_string();
    let (adaptive, variant) = (
        strategy("adaptive.yaw"),
        strategy("ablation/no-correction.yaw"),
    );
    let run = yawc(&["report", &adaptive, "--ablation", &variant, "--out", &out]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    // Four main runs, adaptive and the variant on the three ablation scenarios, and adaptive
    // with the other driver on the four scenarios: all compiled in.
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.contains("(14 runs, 14 through generated controllers;"),
        "{stdout}"
    );
    let md = std::fs::read_to_string(scratch.path().join("report.md")).expect("report.md");
    assert!(
        md.contains("all 14 runs use the controllers generated"),
        "{md}"
    );
    assert!(md.contains("## Ablation"), "{md}");
    assert!(md.contains("None applies to this report"), "{md}");
    assert!(!md.contains("The percentages below"), "{md}");
    assert!(
        md.contains("## Sensitivity\n\n### The driver's preview direction"),
        "{md}"
    );
    let mut plots = 0;
    for scenario in ["dlc-mu-split", "dlc-joint", "split-mu-braking", "dlc-dry"] {
        for entry in std::fs::read_dir(scratch.path().join(scenario)).expect("plots") {
            let name = entry.expect("entry").file_name();
            let link = format!("({scenario}/{})", name.to_string_lossy());
            assert!(md.contains(&link), "{link} is not linked");
            plots += 1;
        }
    }
    assert_eq!(plots, 24);
}

/// `--ablation` compares variants with the strategy named `adaptive`: without one, with
/// adaptive itself as a variant, or with a variant given twice, it is bad input (exit 1, a
/// message, no report).
#[test]
fn ablation_variants_need_adaptive_and_must_differ_from_it() {
    let scratch = scratch();
    let out = scratch.path().join("r").display().to_string();
    let (adaptive, ordinary, variant) = (
        strategy("adaptive.yaw"),
        strategy("ordinary.yaw"),
        strategy("ablation/no-correction.yaw"),
    );
    for (args, says) in [
        (
            vec![ordinary.as_str(), "--ablation", &variant],
            "no strategy given is named so",
        ),
        (
            vec![adaptive.as_str(), "--ablation", &adaptive],
            "is the strategy `adaptive` itself",
        ),
        (
            vec![
                adaptive.as_str(),
                "--ablation",
                &variant,
                "--ablation",
                &variant,
            ],
            "is given twice",
        ),
    ] {
        let mut all = vec!["report", "--out", &out];
        all.extend(args);
        let run = yawc(&all);
        assert_eq!(run.status.code(), Some(1), "{all:?}");
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(stderr.contains(says), "{stderr}");
        assert!(!scratch.path().join("r/report.md").exists());
    }
}
