//! `yawc sim --engine generated` and `--engine interp` print the same metrics, byte for byte,
//! and the generated engine refuses a text that is not compiled in.

use std::process::Command;

fn sim(args: &[&str]) -> (i32, String, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_yawc"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("sim")
        .args(args)
        .output()
        .expect("yawc runs");
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

#[test]
fn generated_and_interpreted_engines_give_the_same_metrics() {
    for scenario in ["dlc-mu-split", "split-mu-braking"] {
        let files = [
            "strategies/adaptive.yaw",
            "strategies/ordinary.yaw",
            "strategies/speed-only.yaw",
        ];
        let run = |engine: &str| {
            let mut args: Vec<&str> = files.to_vec();
            args.extend(["--scenario", scenario, "--json", "--engine", engine]);
            sim(&args)
        };
        let (interp_code, interp, interp_err) = run("interp");
        let (generated_code, generated, generated_err) = run("generated");
        assert_eq!(interp_code, 0, "{interp_err}");
        assert_eq!(generated_code, 0, "{generated_err}");
        assert!(interp.contains("\"yaw_rate_rms_error\""), "{interp}");
        assert!(
            interp == generated,
            "{scenario}: the engines' metrics differ"
        );
    }
}

#[test]
fn the_generated_engine_refuses_a_text_that_is_not_compiled_in() {
    let scratch = tempfile::tempdir().expect("scratch dir");
    let dir = scratch.path();
    let edited = dir.join("adaptive-edited.yaw");
    let source = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("strategies/adaptive.yaw"),
    )
    .expect("adaptive.yaw");
    std::fs::write(&edited, format!("{source}\n# one more comment\n")).expect("written");
    let path = edited.to_string_lossy().into_owned();
    let (code, _, stderr) = sim(&[&path, "--scenario", "dlc-dry", "--engine", "generated"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("compiled"), "{stderr}");
    let (code, _, stderr) = sim(&[
        &path,
        "--scenario",
        "dlc-dry",
        "--engine",
        "interp",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
}
