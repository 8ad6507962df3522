//! `yawc sim`: the comparison table, the JSON contract, CSV and SVG output, and errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn strategies() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("strategies");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaw"))
        .collect();
    files.sort();
    files
}

fn yawc(args: &[&str], files: &[PathBuf]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_yawc"))
        .arg("sim")
        .args(files)
        .args(args)
        .output()
        .expect("yawc runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn strategy_names(files: &[PathBuf]) -> Vec<String> {
    files
        .iter()
        .map(|f| {
            yawc_dsl::compile(&std::fs::read_to_string(f).unwrap())
                .unwrap()
                .name
        })
        .collect()
}

const REQUIRED: [&str; 14] = [
    "yaw_rate_rms_error",
    "yaw_rate_max_error",
    "sideslip_rms_error",
    "sideslip_max_error",
    "path_rms_error",
    "path_max_error",
    "max_abs_sideslip",
    "cone_violations",
    "max_lateral_deviation",
    "completed",
    "yaw_rate_rms_error_intent",
    "yaw_rate_max_error_intent",
    "sideslip_rms_error_intent",
    "sideslip_max_error_intent",
];

#[test]
fn json_follows_the_design_contract() {
    let files = strategies();
    assert!(files.len() >= 3, "{files:?}");
    let output = yawc(&["--scenario", "dlc-mu-split", "--json"], &files);
    assert!(output.status.success(), "{}", text(&output.stderr));
    let value: serde_json::Value = serde_json::from_slice(&output.stdout).expect("stdout is JSON");
    assert_eq!(value["scenario"], "dlc-mu-split");
    let results = value["results"].as_array().unwrap();
    let names: Vec<&str> = results
        .iter()
        .map(|r| r["strategy"].as_str().unwrap())
        .collect();
    assert_eq!(names, strategy_names(&files));
    for result in results {
        let metrics = result["metrics"].as_object().unwrap();
        for key in REQUIRED {
            assert!(metrics.contains_key(key), "missing {key}");
        }
        assert!(metrics["completed"].is_boolean());
        assert!(metrics["yaw_rate_rms_error"].as_f64().unwrap() >= 0.0);
    }
}

#[test]
fn table_and_output_directory() {
    let files = strategies();
    let scratch = tempfile::tempdir().expect("scratch dir");
    let out = scratch.path().join("out");
    let output = yawc(
        &["--scenario", "dlc-dry", "--out", out.to_str().unwrap()],
        &files,
    );
    assert!(output.status.success(), "{}", text(&output.stderr));
    let stdout = text(&output.stdout);
    let header = stdout.lines().next().unwrap();
    for name in strategy_names(&files) {
        assert!(header.contains(&name), "{header}");
        let csv = std::fs::read_to_string(out.join(format!("{name}.csv"))).unwrap();
        assert!(csv.lines().count() > 100);
    }
    for key in ["yaw_rate_rms_error", "completed", "cone_violations"] {
        assert!(stdout.lines().any(|l| l.starts_with(key)), "{stdout}");
    }
    // Each metric's SI unit stands beside its name.
    for (key, unit) in [("yaw_rate_rms_error", "rad/s"), ("path_max_error", "m")] {
        let row = stdout.lines().find(|l| l.starts_with(key)).unwrap_or("");
        assert_eq!(row.split_whitespace().nth(1), Some(unit), "{stdout}");
    }
    let svgs: Vec<PathBuf> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    assert!(!svgs.is_empty());
    for svg in svgs {
        assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    }
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["scenario"], "dlc-dry");
}

#[test]
fn overrides_change_the_run() {
    let files = &strategies()[..1];
    let slow = yawc(
        &["--scenario", "dlc-dry", "--json", "--speed", "40km/h"],
        files,
    );
    let fast = yawc(
        &["--scenario", "dlc-dry", "--json", "--speed", "20m/s"],
        files,
    );
    assert!(
        slow.status.success() && fast.status.success(),
        "{}",
        text(&slow.stderr)
    );
    let speed = |o: &Output| {
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["results"][0]["metrics"]["final_speed"].as_f64().unwrap()
    };
    assert!(speed(&slow) < speed(&fast));
    let wet = yawc(
        &["--scenario", "dlc-mu-split", "--json", "--mu-low", "0.1"],
        files,
    );
    assert!(wet.status.success(), "{}", text(&wet.stderr));
}

#[test]
fn errors_exit_1_with_a_message() {
    let files = &strategies()[..1];
    let unknown = yawc(&["--scenario", "moon-landing"], files);
    assert_eq!(unknown.status.code(), Some(1));
    let stderr = text(&unknown.stderr);
    assert!(
        stderr.contains("moon-landing") && stderr.contains("dlc-mu-split"),
        "{stderr}"
    );

    let unitless = yawc(&["--scenario", "dlc-dry", "--speed", "70"], files);
    assert_eq!(unitless.status.code(), Some(1));
    assert!(text(&unitless.stderr).contains("give a unit"));
    let wrong_unit = yawc(&["--scenario", "dlc-dry", "--speed", "70kg"], files);
    assert_eq!(wrong_unit.status.code(), Some(1));
    // Negative values reach yawc's range check (not clap's "unexpected argument", exit 2), and
    // the speed is named as typed.
    let reverse = yawc(&["--scenario", "dlc-dry", "--speed", "-5km/h"], files);
    assert_eq!(reverse.status.code(), Some(1));
    assert!(
        text(&reverse.stderr)
            .contains("invalid --speed `-5km/h`: expected 1 m/s (3.6 km/h) or more"),
        "{}",
        text(&reverse.stderr)
    );
    // Faster than the motors can drive the car: refused with the reason.
    let fast = yawc(&["--scenario", "dlc-dry", "--speed", "150km/h"], files);
    assert_eq!(fast.status.code(), Some(1));
    assert!(
        text(&fast.stderr).contains(
            "invalid --speed `150km/h`: above 35.8 m/s (129 km/h), where the in-wheel motors' \
             torque fades out"
        ),
        "{}",
        text(&fast.stderr)
    );
    // A missing value lets the next option through: the message says so.
    let missing = yawc(&["--scenario", "dlc-dry", "--speed", "--json"], files);
    assert_eq!(missing.status.code(), Some(1));
    assert!(
        text(&missing.stderr).contains(
            "--speed needs a value, e.g. --speed 70km/h; it got the option `--json` instead"
        ),
        "{}",
        text(&missing.stderr)
    );
    let too_fast = yawc(&["--scenario", "dlc-dry", "--speed", "300km/h"], files);
    assert!(text(&too_fast.stderr).contains("`300km/h`"));
    for flag in ["--mu-low", "--mu-high"] {
        let negative = yawc(&["--scenario", "dlc-mu-split", flag, "-0.2"], files);
        assert_eq!(negative.status.code(), Some(1), "{flag}");
        assert!(
            text(&negative.stderr).contains(&format!(
                "error: invalid {flag} `-0.2`: expected 0.05 to 1.5"
            )),
            "{}",
            text(&negative.stderr)
        );
        // Not a number (a decimal comma, with or without a sign): yawc's message and exit
        // code, as for a number out of range, not clap's usage error.
        for value in ["0,2", "-0,2"] {
            let comma = yawc(&["--scenario", "dlc-mu-split", flag, value], files);
            assert_eq!(comma.status.code(), Some(1), "{flag} {value}");
            assert!(
                text(&comma.stderr).contains(&format!(
                    "error: invalid {flag} `{value}`: expected a number such as 0.2"
                )),
                "{}",
                text(&comma.stderr)
            );
        }
        let missing = yawc(&["--scenario", "dlc-mu-split", flag, "--json"], files);
        assert_eq!(missing.status.code(), Some(1), "{flag}");
        assert!(
            text(&missing.stderr).contains(&format!(
                "{flag} needs a value, e.g. {flag} 0.2; it got the option `--json` instead"
            )),
            "{}",
            text(&missing.stderr)
        );
    }

    let engine = yawc(&["--scenario", "dlc-dry", "--engine", "warp"], files);
    assert_eq!(engine.status.code(), Some(1));
    assert!(text(&engine.stderr).contains("interp, generated"));
    let driver = yawc(&["--scenario", "dlc-dry", "--driver", "blind"], files);
    assert_eq!(driver.status.code(), Some(1));
    assert!(
        text(&driver.stderr).contains("unknown driver `blind`; valid drivers: heading, velocity"),
        "{}",
        text(&driver.stderr)
    );
    // The step steer is open loop: a driver choice is said to have no effect, and it runs.
    let open_loop = yawc(&["--scenario", "step-steer", "--driver", "velocity"], files);
    assert_eq!(open_loop.status.code(), Some(0));
    assert!(
        text(&open_loop.stderr)
            .contains("warning: --driver has no effect on `step-steer`: its steering is open loop"),
        "{}",
        text(&open_loop.stderr)
    );
    // One μ on the dry lane change: a low μ is said to have no effect, and it runs; on the
    // joint road a low μ above the high one is refused.
    let one_mu = yawc(&["--scenario", "dlc-dry", "--mu-low", "0.3"], files);
    assert_eq!(one_mu.status.code(), Some(0));
    assert!(
        text(&one_mu.stderr).contains(
            "warning: --mu-low has no effect on `dlc-dry`: its road has one μ, which --mu-high sets"
        ),
        "{}",
        text(&one_mu.stderr)
    );
    let swapped = yawc(
        &[
            "--scenario",
            "dlc-joint",
            "--mu-low",
            "0.8",
            "--mu-high",
            "0.3",
        ],
        files,
    );
    assert_eq!(swapped.status.code(), Some(1));
    assert!(
        text(&swapped.stderr).contains("error: mu-low 0.8 is above mu-high 0.3"),
        "{}",
        text(&swapped.stderr)
    );

    let scratch = tempfile::tempdir().expect("scratch dir");
    let dir = scratch.path();
    let bad = dir.join("bad.yaw");
    std::fs::write(&bad, "strategy bad \"oops\"\nvehicle { mass 12 parsecs }\n").unwrap();
    let mut with_bad = files.to_vec();
    with_bad.push(bad.clone());
    let output = yawc(&["--scenario", "dlc-dry"], &with_bad);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        text(&output.stderr).contains("bad.yaw:"),
        "{}",
        text(&output.stderr)
    );
    assert!(
        output.stdout.is_empty(),
        "nothing runs when a file has errors"
    );
    let missing = yawc(&["--scenario", "dlc-dry"], &[dir.join("absent.yaw")]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(text(&missing.stderr).contains("cannot read"));

    // An --out that is a file is refused before anything runs, naming the path.
    let out_file = dir.join("bad.yaw");
    let output = yawc(
        &["--scenario", "dlc-dry", "--out", out_file.to_str().unwrap()],
        files,
    );
    assert_eq!(output.status.code(), Some(1));
    assert!(
        text(&output.stderr).contains(&format!(
            "--out {} is a file, not a directory",
            out_file.display()
        )),
        "{}",
        text(&output.stderr)
    );
    assert!(output.stdout.is_empty(), "nothing runs");
}

#[test]
fn generated_engine_matches_the_interpreter() {
    // The strategies and the ablation variants are all compiled in.
    let mut files = strategies();
    files.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("strategies/ablation/no-correction.yaw"));
    let interp = yawc(&["--scenario", "dlc-mu-split", "--json"], &files);
    let generated = yawc(
        &[
            "--scenario",
            "dlc-mu-split",
            "--json",
            "--engine",
            "generated",
        ],
        &files,
    );
    assert!(generated.status.success(), "{}", text(&generated.stderr));
    assert_eq!(text(&interp.stdout), text(&generated.stdout));

    // A file whose bytes differ from every compiled-in strategy has no generated controller.
    let scratch = tempfile::tempdir().expect("scratch dir");
    let dir = scratch.path();
    let edited = dir.join("edited.yaw");
    let mut source = std::fs::read_to_string(&files[0]).unwrap();
    source.push_str("\n# an edit the compiled-in copy does not have\n");
    std::fs::write(&edited, source).unwrap();
    let output = yawc(
        &["--scenario", "dlc-dry", "--engine", "generated"],
        &[edited],
    );
    assert_eq!(output.status.code(), Some(1));
    assert!(text(&output.stderr).contains("no compiled-in controller for"));
}
