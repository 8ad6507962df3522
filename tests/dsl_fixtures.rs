//! Snapshot tests over `tests/fixtures/{ok,err}/*.yaw` and the strategies: every valid file gets
//! a readable IR summary, every invalid one its rendered diagnostics.

mod dsl_support;

use dsl_support::{diagnostics_of, summary};

/// Source text as shown in a snapshot (lossy for the deliberately non-UTF-8 fixtures).
/// Control characters other than newlines and tabs are shown as U+FFFD, as the renderer does.
fn shown(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes)
        .chars()
        .map(|c| {
            if c.is_control() && c != '\n' && c != '\t' {
                '\u{FFFD}'
            } else {
                c
            }
        })
        .collect()
}

#[test]
fn valid_fixtures_lower_to_the_expected_ir() {
    insta::glob!("fixtures/ok/*.yaw", |path| {
        let bytes = std::fs::read(path).expect("fixture readable");
        let name = format!(
            "fixtures/ok/{}",
            path.file_name().unwrap().to_string_lossy()
        );
        if let Some(d) = diagnostics_of(&name, &bytes) {
            panic!("{name} should be valid:\n{d}");
        }
        let src = std::str::from_utf8(&bytes).expect("valid fixtures are UTF-8");
        let strategy = yawc_dsl::compile(src).expect("valid");
        insta::assert_snapshot!(format!(
            "# source\n\n{}\n# checked IR\n\n{}",
            src,
            summary(&strategy)
        ));
    });
}

#[test]
fn invalid_fixtures_get_located_diagnostics() {
    insta::glob!("fixtures/err/*.yaw", |path| {
        let bytes = std::fs::read(path).expect("fixture readable");
        let name = format!(
            "fixtures/err/{}",
            path.file_name().unwrap().to_string_lossy()
        );
        let Some(d) = diagnostics_of(&name, &bytes) else {
            panic!("{name} should have diagnostics");
        };
        // Every diagnostic is located: `--> file:line:col` follows each `error:` headline.
        assert!(d.contains(&format!("--> {name}:")), "{d}");
        insta::assert_snapshot!(format!(
            "# source\n\n{}\n# diagnostics\n\n{}",
            shown(&bytes),
            d
        ));
    });
}

#[test]
fn the_strategies_are_valid_and_lower_to_the_expected_ir() {
    for path in dsl_support::yaw_files("strategies") {
        let name = dsl_support::display_name(&path);
        let bytes = std::fs::read(&path).expect("strategy readable");
        if let Some(d) = diagnostics_of(&name, &bytes) {
            panic!("{name} should be valid:\n{d}");
        }
        let strategy = yawc_dsl::compile(std::str::from_utf8(&bytes).unwrap()).unwrap();
        let snap = path.file_stem().unwrap().to_string_lossy().into_owned();
        insta::assert_snapshot!(format!("strategy_{snap}"), summary(&strategy));
    }
}
