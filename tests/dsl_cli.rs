//! `yawc check` and `yawc fmt` as scripts see them: exit codes, stderr, stdout.

mod dsl_support;

use std::path::Path;
use std::process::{Command, Output};

fn yawc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_yawc"))
        .args(args)
        .output()
        .expect("yawc runs")
}

fn path(p: &str) -> String {
    dsl_support::root().join(p).to_string_lossy().into_owned()
}

/// A fresh scratch directory for files this test writes, removed when the test ends (pass or
/// fail).
fn scratch() -> tempfile::TempDir {
    tempfile::tempdir().expect("scratch dir")
}

fn write(dir: &Path, name: &str, text: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p.to_string_lossy().into_owned()
}

#[test]
fn check_exits_0_on_the_strategies() {
    let out = yawc(&[
        "check",
        &path("strategies/adaptive.yaw"),
        &path("strategies/ordinary.yaw"),
        &path("strategies/speed-only.yaw"),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stderr.is_empty());
}

#[test]
fn check_exits_1_with_located_diagnostics_on_every_error_fixture() {
    for file in dsl_support::yaw_files("tests/fixtures/err") {
        let out = yawc(&["check", &file.to_string_lossy()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{}: {stderr}", file.display());
        assert!(
            stderr.contains(&format!("--> {}:", file.display())),
            "{stderr}"
        );
        assert!(stderr.contains('^'), "a caret under the span: {stderr}");
    }
}

#[test]
fn check_exit_codes_for_mixed_files_and_usage() {
    let good = path("strategies/adaptive.yaw");
    let bad = path("tests/fixtures/err/unknown_signal.yaw");
    assert_eq!(yawc(&["check", &good, &bad]).status.code(), Some(1));
    assert_eq!(
        yawc(&["check"]).status.code(),
        Some(2),
        "no files is a usage error"
    );
    assert_eq!(
        yawc(&["check", "--no-such-flag", &good]).status.code(),
        Some(2)
    );
    // A file that cannot be read is bad input like any other: exit 1, as every subcommand does,
    // and the other files are still checked.
    let missing = yawc(&["check", "/nonexistent/strategy.yaw", &good]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("cannot read"));
    // A directory is named as one, with the glob that gives its strategy files.
    let directory = path("strategies");
    let listed = yawc(&["check", &directory]);
    assert_eq!(listed.status.code(), Some(1));
    let expected = format!(
        "error: {directory} is a directory; give the strategy files in it, e.g. {}",
        Path::new(&directory).join("*.yaw").display()
    );
    assert!(
        String::from_utf8_lossy(&listed.stderr).contains(&expected),
        "{}",
        String::from_utf8_lossy(&listed.stderr)
    );
}

#[test]
fn check_ir_prints_the_checked_ir_as_json() {
    let out = yawc(&["check", "--ir", &path("strategies/adaptive.yaw")]);
    assert_eq!(out.status.code(), Some(0));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(json["name"], "adaptive");
    assert_eq!(json["vehicle"]["track"], 1.48);
    assert_eq!(json["fuzzy"][0]["name"], "correction");
    // The JSON is the IR: it deserialises back into the same strategy.
    let ir: yawc_dsl::ir::Strategy = serde_json::from_value(json).expect("IR JSON");
    let src = std::fs::read_to_string(path("strategies/adaptive.yaw")).unwrap();
    assert_eq!(ir, yawc_dsl::compile(&src).unwrap());
}

#[test]
fn check_reports_invalid_utf8_and_empty_files() {
    let scratch = scratch();
    let dir = scratch.path();
    let bin = write(dir, "bin.yaw", b"strategy x \"\xff\xfe\"\n");
    let out = yawc(&["check", &bin]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not valid UTF-8"));
    let empty = write(dir, "empty.yaw", b"");
    let out = yawc(&["check", &empty]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("empty.yaw:1:1"));
}

#[test]
fn fmt_check_passes_on_the_strategies_and_names_files_that_differ() {
    let out = yawc(&[
        "fmt",
        "--check",
        &path("strategies/adaptive.yaw"),
        &path("strategies/ordinary.yaw"),
        &path("strategies/speed-only.yaw"),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let scratch = scratch();
    let dir = scratch.path();
    let messy = "strategy m \"d\"\nvehicle { mass 1411 kg; track 1.48 m }\n";
    let file = write(dir, "messy.yaw", messy.as_bytes());
    let out = yawc(&["fmt", "--check", &file]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("messy.yaw"));
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        messy,
        "--check never writes"
    );

    let out = yawc(&["fmt", &file]);
    assert_eq!(out.status.code(), Some(0));
    let formatted = std::fs::read_to_string(&file).unwrap();
    assert_eq!(
        formatted,
        "strategy m \"d\"\n\nvehicle {\n    mass  1411 kg\n    track 1.48 m\n}\n"
    );
    assert_eq!(yawc(&["fmt", "--check", &file]).status.code(), Some(0));

    let broken = write(dir, "broken.yaw", b"strategy b \"\"\nvehicle {\n");
    let out = yawc(&["fmt", &broken]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("broken.yaw:"));

    let out = yawc(&[
        "fmt",
        "--check",
        &dir.join("absent.yaw").display().to_string(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "an unreadable file is bad input"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read"));
}

/// Output nobody reads is an error message and exit 1, not a panic: a reader that has gone
/// (`yawc sim … | head`) and a full disk.
#[test]
fn unwritable_output_exits_1_with_a_message() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_yawc"))
        .args([
            "sim",
            &path("strategies/speed-only.yaw"),
            "--scenario",
            "dlc-dry",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("yawc runs");
    // Close the reading end before the run has printed anything.
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("yawc exits");
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("error: cannot write output"), "{stderr}");
    // A full disk, for a subcommand's output and for clap's own (help and version).
    for args in [
        &["scenarios"][..],
        &["--help"],
        &["--version"],
        &["sim", "--help"],
    ] {
        let Ok(full) = std::fs::File::create("/dev/full") else {
            return;
        };
        let out = Command::new(env!("CARGO_BIN_EXE_yawc"))
            .args(args)
            .stdout(full)
            .output()
            .expect("yawc runs");
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains("error: cannot write output"),
            "{args:?}: {stderr}"
        );
    }
    // Help that is read is exit 0; a usage error is clap's exit 2.
    assert_eq!(yawc(&["--help"]).status.code(), Some(0));
    assert_eq!(yawc(&["no-such-command"]).status.code(), Some(2));
}

/// A file that never ends is refused after the size limit, not read into memory.
#[test]
fn an_endless_file_is_too_large_not_read_whole() {
    if !Path::new("/dev/zero").exists() {
        return;
    }
    for command in ["check", "fmt"] {
        let out = yawc(&[command, "/dev/zero"]);
        assert_eq!(out.status.code(), Some(1), "{command}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("file too large"), "{command}: {stderr}");
        assert!(
            stderr.contains("more than 4194304 bytes"),
            "{command}: {stderr}"
        );
    }
}

/// A write that fails part-way leaves the file as it was: the formatted text is written beside
/// it and renamed over it, so a file-size limit (as a full disk) stops the new text, not the
/// old one. Its permissions and a symbolic link to it are kept.
#[test]
fn fmt_replaces_a_file_whole_or_not_at_all() {
    let scratch = scratch();
    let dir = scratch.path();
    let mut messy = String::from("strategy big \"\"\n");
    for i in 0..1000 {
        messy.push_str(&format!("let a{i}=1\n"));
    }
    assert!(messy.len() > 8 * 1024, "longer than the limit below");
    let file = write(dir, "big.yaw", messy.as_bytes());
    // `ulimit -f` counts blocks of 1024 bytes in POSIX shells.
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -f 8 && exec {} fmt \"$0\"",
            env!("CARGO_BIN_EXE_yawc")
        ))
        .arg(&file)
        .output()
        .expect("sh runs");
    assert_ne!(out.status.code(), Some(0), "the limit stops the write");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), messy);

    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let small = write(dir, "small.yaw", b"strategy s \"\"\nlet  a = 1\n");
        std::fs::set_permissions(&small, std::fs::Permissions::from_mode(0o640)).unwrap();
        let link = dir.join("link.yaw");
        std::os::unix::fs::symlink(&small, &link).unwrap();
        let out = yawc(&["fmt", &link.to_string_lossy()]);
        assert_eq!(out.status.code(), Some(0));
        assert_eq!(
            std::fs::read_to_string(&small).unwrap(),
            "strategy s \"\"\n\nlet a = 1\n"
        );
        assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
        let mode = std::fs::metadata(&small).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o640);
        // A file with another hard link is rewritten in place, so both names see the layout.
        let linked = write(dir, "linked.yaw", b"strategy s \"\"\nlet  a = 1\n");
        let other = dir.join("other-name.yaw");
        std::fs::hard_link(&linked, &other).unwrap();
        assert_eq!(yawc(&["fmt", &linked]).status.code(), Some(0));
        assert_eq!(
            std::fs::read_to_string(&other).unwrap(),
            "strategy s \"\"\n\nlet a = 1\n"
        );
    }
}
