//! The formatter round trip over every fixture and strategy: `parse(fmt(x)) == parse(x)`
//! (syntax trees compare without spans), `fmt(fmt(x)) == fmt(x)`, and for valid files the IR
//! of the formatted text equals the IR of the original.

mod dsl_support;

use dsl_support::{display_name, yaw_files};

fn every_text_file() -> Vec<std::path::PathBuf> {
    let mut files = yaw_files("strategies");
    files.extend(yaw_files("tests/fixtures/ok"));
    files.extend(yaw_files("tests/fixtures/err"));
    files
}

#[test]
fn formatting_preserves_meaning_and_is_idempotent() {
    let mut formatted_count = 0;
    for path in every_text_file() {
        let name = display_name(&path);
        let bytes = std::fs::read(&path).expect("readable");
        let Ok(src) = std::str::from_utf8(&bytes) else {
            continue;
        };
        let Ok(ast) = yawc_dsl::parse(src) else {
            // Files with syntax errors cannot be formatted, and say so.
            assert!(yawc_dsl::format(src).is_err(), "{name}");
            continue;
        };
        let once = yawc_dsl::format(src).unwrap_or_else(|d| panic!("{name}: {d}"));
        let reparsed = yawc_dsl::parse(&once).unwrap_or_else(|d| {
            panic!(
                "{name}: formatted text does not parse:\n{}",
                d.render(&name, &once)
            )
        });
        assert_eq!(reparsed, ast, "{name}: formatting changed the syntax tree");
        let twice = yawc_dsl::format(&once).expect("formatted text formats");
        assert_eq!(twice, once, "{name}: formatting is not idempotent");
        match (yawc_dsl::compile(src), yawc_dsl::compile(&once)) {
            (Ok(a), Ok(b)) => assert_eq!(a, b, "{name}: formatting changed the IR"),
            (Err(a), Err(b)) => assert_eq!(
                a.iter().map(|d| d.message.clone()).collect::<Vec<_>>(),
                b.iter().map(|d| d.message.clone()).collect::<Vec<_>>(),
                "{name}: formatting changed the diagnostics"
            ),
            (a, b) => panic!(
                "{name}: valid before formatting: {}, after: {}",
                a.is_ok(),
                b.is_ok()
            ),
        }
        formatted_count += 1;
    }
    assert!(
        formatted_count >= 10,
        "only {formatted_count} files were formatted"
    );
}

#[test]
fn the_strategies_are_in_canonical_layout() {
    for path in yaw_files("strategies") {
        let src = std::fs::read_to_string(&path).expect("readable");
        let formatted = yawc_dsl::format(&src).expect("strategies parse");
        assert_eq!(formatted, src, "{} is not formatted", display_name(&path));
    }
}

#[test]
fn comments_survive_formatting_in_place() {
    let src = "# file comment\nstrategy x \"d\"   # header\n\n\n# before vehicle\nvehicle {  # opening\n  mass 1 kg   # trailing\n\n  # own line\n  track 1.5 m\n  # before close\n}  # after close\n# at the end\n";
    let out = yawc_dsl::format(src).unwrap();
    assert_eq!(
        out,
        "# file comment\nstrategy x \"d\"  # header\n\n# before vehicle\nvehicle {  # opening\n    mass  1 kg  # trailing\n\n    # own line\n    track 1.5 m\n    # before close\n}  # after close\n# at the end\n"
    );
}

/// A trailing comment joins its line's code, but never a line that already has a comment: two
/// comments from two source lines stay two comments.
#[test]
fn comments_from_different_lines_stay_apart() {
    for (source, expected) in [
        (
            "strategy m \"\"\nlet a = 1 + # first part\n    2       # second part\n",
            "strategy m \"\"\n\nlet a = 1 + 2  # first part\n# second part\n",
        ),
        (
            "strategy m \"\"\nlet a = 1 # one\n# own\n+ 2 # two\n",
            "strategy m \"\"\n\nlet a = 1 + 2  # one\n# own\n# two\n",
        ),
        (
            "strategy m \"\"\nschedule B1(mu) # name\n \"weight\" { # brace\n 0.2 => 1,\n 0.7 => 2,\n}\n",
            "strategy m \"\"\n\nschedule B1(mu) \"weight\" {  # name\n    # brace\n    0.2 => 1,\n    0.7 => 2,\n}\n",
        ),
    ] {
        let formatted = yawc_dsl::format(source).expect("parses");
        assert_eq!(formatted, expected);
        assert_eq!(yawc_dsl::format(&formatted).expect("parses"), formatted);
    }
}

/// `2 m ^ 2` is (2 m)², 4 m², and `2 m^2` is 2 m²: the space is part of the meaning, and the
/// layout keeps it (and the value).
#[test]
fn a_power_of_a_number_with_a_unit_keeps_its_spacing() {
    let path = format!("{}/strategies/ordinary.yaw", env!("CARGO_MANIFEST_DIR"));
    let canonical = std::fs::read_to_string(path).expect("ordinary.yaw");
    let line = canonical
        .lines()
        .find(|l| l.trim_start().starts_with("limit yaw_rate"))
        .expect("a yaw-rate limit");
    let powered = format!("{line} * (2 m ^ 2) / (4 m^2)");
    let source = canonical.replacen(line, &powered, 1);
    let formatted = yawc_dsl::format(&source).expect("parses");
    assert!(formatted.contains("(2 m ^ 2) / (4 m^2)"), "{formatted}");
    let (before, after) = (
        yawc_dsl::compile(&source).expect("checks"),
        yawc_dsl::compile(&formatted).expect("checks"),
    );
    assert_eq!(before, after);
}

/// A byte-order mark at the start (some Windows editors write one) is kept, as CRLF is.
#[test]
fn a_byte_order_mark_is_kept() {
    let path = format!("{}/strategies/ordinary.yaw", env!("CARGO_MANIFEST_DIR"));
    let canonical = std::fs::read_to_string(path).expect("ordinary.yaw");
    let marked = format!("\u{feff}{canonical}");
    assert_eq!(yawc_dsl::format(&marked).expect("parses"), marked);
    let messy = marked.replacen("mass         1411 kg", "mass 1411 kg", 1);
    assert_eq!(yawc_dsl::format(&messy).expect("parses"), marked);
}

/// A file the parser reads but whose canonical layout would be longer than it reads (the
/// layout adds spaces and blank lines) is refused, not formatted into a file no command can
/// open again.
#[test]
fn a_layout_longer_than_the_size_limit_is_refused() {
    let line = "let a=1\n";
    let count = yawc_dsl::MAX_SOURCE_BYTES * 4 / 5 / line.len();
    let source = format!("strategy big \"\"\n{}", line.repeat(count));
    assert!(source.len() <= yawc_dsl::MAX_SOURCE_BYTES);
    assert!(yawc_dsl::parse(&source).is_ok());
    let refused = yawc_dsl::format(&source).expect_err("too long when laid out");
    let text = refused.render("big.yaw", &source);
    assert!(text.contains("formatted file too large"), "{text}");
}

#[test]
fn a_crlf_file_keeps_its_line_endings() {
    let path = format!("{}/strategies/adaptive.yaw", env!("CARGO_MANIFEST_DIR"));
    let lf = std::fs::read_to_string(path).expect("adaptive.yaw");
    let crlf = lf.replace('\n', "\r\n");
    // The canonical file written with CRLF is canonical as it is, and formats to the same
    // layout as with LF.
    assert_eq!(yawc_dsl::format(&crlf).expect("parses"), crlf);
    assert_eq!(yawc_dsl::format(&lf).expect("parses"), lf);
    // A CRLF file out of layout is laid out with CRLF throughout.
    let messy = crlf.replacen("mass         1411 kg", "mass 1411 kg", 1);
    let formatted = yawc_dsl::format(&messy).expect("parses");
    assert_eq!(formatted, crlf);
    assert_eq!(
        formatted.matches('\n').count(),
        formatted.matches("\r\n").count()
    );
}
