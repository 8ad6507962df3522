//! `write_report` on ordinary, adaptive and one ablation: every section, and tables that agree
//! with the metrics the report itself records in `report.json`.

use std::path::{Path, PathBuf};

use yawc_runtime::report::{reduction, write_report, Entry, ReportInput, SCENARIOS};

fn entry(file: &str) -> Entry {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("strategies")
        .join(file);
    let text = std::fs::read_to_string(&path).expect("strategy files are readable");
    let strategy = yawc_dsl::compile(&text).expect("strategy files check cleanly");
    Entry {
        label: strategy.name.clone(),
        source: PathBuf::from(file),
        strategy,
        compiled: None,
    }
}

#[test]
fn comparison_report_has_reductions_ablation_and_sensitivity() {
    let scratch = tempfile::tempdir().expect("scratch dir");
    let out = scratch.path().join("report");
    let input = ReportInput {
        strategies: vec![entry("ordinary.yaw"), entry("adaptive.yaw")],
        ablations: vec![entry("ablation/no-correction.yaw")],
    };
    let summary = write_report(&input, &out, &|_| {}).expect("report written");
    // 2 × 4 main runs, (adaptive + 1 ablation) × 3, and the sensitivity rows:
    // 4 speeds + 3 μ on one scenario, 3 K ranges + 3 gain factors on three, 2 cornering
    // stiffnesses on all 4, two strategies each; ordinary at 5 design μ on all 4 scenarios; and
    // both with the other driver on all 4.
    assert_eq!(
        summary.runs,
        8 + 6 + 2 * (4 + 3) + 2 * 3 * (3 + 3) + 2 * 4 * 2 + 5 * 4 + 2 * 4
    );
    // Without speed-only only the adaptive-vs-ordinary and completion orderings apply.
    assert_eq!(summary.checks.len(), 8);

    let md = std::fs::read_to_string(&summary.markdown).expect("report.md");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&summary.json).expect("report.json")).expect("JSON");
    for (s, scenario) in SCENARIOS.iter().enumerate() {
        let results = &json["scenarios"][s]["results"];
        assert_eq!(json["scenarios"][s]["scenario"], *scenario);
        let metric = |k: usize, key: &str| results[k]["metrics"][key].as_f64().expect(key);
        assert_eq!(results[0]["strategy"], "ordinary");
        assert_eq!(results[1]["strategy"], "adaptive");
        let row = format!(
            "| μ-limited | {:.1} % | {:.1} % |",
            reduction(
                metric(0, "yaw_rate_rms_error"),
                metric(1, "yaw_rate_rms_error")
            ),
            reduction(
                metric(0, "sideslip_rms_error"),
                metric(1, "sideslip_rms_error")
            ),
        );
        let section = md
            .split(&format!("## {scenario}\n"))
            .nth(1)
            .expect("a section per scenario");
        assert!(section.contains(&row), "{scenario}: expected the row {row}");
    }
    assert!(md.contains("## Ablation"));
    // The header: what is held equal, from the IR, and the regime of the main runs.
    assert!(md.contains(
        "compared in the two strategies' IR: the same vehicle model, yaw-moment base gains, Δk \
         fuzzy systems, allocator solver and bounds; not the same workload weights, residual \
         priority W_v, ξ."
    ));
    assert!(md.contains("The main runs stay near the linear range"));
    // The design-μ table: ordinary as written (μ 1.0) reproduces the main run's numbers.
    let design = md
        .split("### Ordinary control's design μ\n")
        .nth(1)
        .expect("a design-μ table");
    let as_written = design
        .lines()
        .find(|l| l.starts_with("| ordinary, design μ 1.00 |"))
        .expect("the row of ordinary as written");
    let main_joint = md
        .split("## dlc-joint\n")
        .nth(1)
        .and_then(|s| s.lines().find(|l| l.starts_with("| ordinary |")))
        .expect("ordinary's dlc-joint row");
    let yaw_rms = main_joint.split(" | ").nth(1).expect("γ RMS cell");
    assert!(
        as_written.contains(&format!("| {yaw_rms} |")),
        "{as_written} against {main_joint}"
    );
    // Its last cell counts the orderings with that ordinary: the main run's, here 8 in all.
    let held = summary.checks.iter().filter(|c| c.holds).count();
    assert!(
        as_written.contains(&format!("| {held} of 8")),
        "{as_written}: {held} of 8 hold in the main run"
    );
    // The driver table: its `heading` rows are the main runs (the report's own driver), and
    // the first row of each driver counts the orderings under it.
    let drivers = md
        .split("### The driver's preview direction\n")
        .nth(1)
        .expect("a driver table");
    let heading_ordinary = drivers
        .lines()
        .find(|l| l.starts_with("| heading | ordinary |"))
        .expect("ordinary's row with the report's driver");
    assert!(
        heading_ordinary.contains(&format!("| {yaw_rms} |"))
            && heading_ordinary.contains(&format!("| {held} of 8")),
        "{heading_ordinary} against {main_joint}"
    );
    assert!(
        drivers
            .lines()
            .any(|l| l.starts_with("| velocity | ordinary |") && l.contains(" of 8")),
        "the velocity driver's rows count their orderings"
    );
    assert!(md.contains("| no_correction | "));
    for (kind, rows) in [
        ("speed", 4),
        ("low-side μ", 3),
        ("K range", 3),
        ("yaw-moment gains", 3),
        ("cornering stiffness K_f / K_r", 2),
    ] {
        let table = md
            .split(&format!("\n| {kind} |"))
            .nth(1)
            .unwrap_or_else(|| panic!("a {kind} table"));
        let body: Vec<&str> = table
            .lines()
            .skip(2)
            .take_while(|l| l.starts_with('|'))
            .collect();
        assert_eq!(body.len(), rows, "{kind} rows");
    }
    // The cornering-stiffness row as written reruns the main runs: the same numbers.
    let mu_split = md
        .split("## dlc-mu-split\n")
        .nth(1)
        .expect("the μ-split section");
    let cell = |label: &str| {
        let row = mu_split
            .lines()
            .find(|l| l.starts_with(&format!("| {label} |")))
            .unwrap_or_else(|| panic!("{label}'s μ-split row"));
        row.split(" | ").nth(1).expect("γ RMS cell").to_string()
    };
    let expected = format!("| {} → {} (", cell("ordinary"), cell("adaptive"));
    let as_written = md
        .lines()
        .find(|l| l.starts_with("| as written: "))
        .expect("the cornering-stiffness row as written");
    assert!(as_written.contains(&expected), "{as_written}: {expected}");
    // Every ordering that does not hold gets a measured explanation, and only those do.
    let failing: Vec<_> = summary.checks.iter().filter(|c| !c.holds).collect();
    let why = md
        .split("## Why the orderings that do not hold do not\n")
        .nth(1);
    if failing.is_empty() {
        assert!(why.is_none(), "no explanations when everything holds");
    } else {
        let bullets: Vec<&str> = why
            .expect("an explanation section")
            .lines()
            .take_while(|l| !l.starts_with("## "))
            .filter(|l| l.starts_with("- **"))
            .collect();
        assert_eq!(bullets.len(), failing.len(), "{bullets:#?}");
        for (bullet, check) in bullets.iter().zip(&failing) {
            assert!(
                bullet.starts_with(&format!("- **{}: ", check.scenario)),
                "{bullet}"
            );
        }
    }
}

/// The header's "held equal" paragraph and the cornering-stiffness row as written come from
/// the strategies themselves: an `ordinary` with another vehicle model is said to differ, and
/// the row runs each strategy with its own stiffnesses.
#[test]
fn held_equal_and_the_stiffness_row_follow_the_strategies() {
    let scratch = tempfile::tempdir().expect("scratch dir");
    let mut ordinary = entry("ordinary.yaw");
    ordinary.strategy.vehicle.cornering_stiffness_front = 150e3;
    let input = ReportInput {
        strategies: vec![ordinary, entry("adaptive.yaw")],
        ablations: Vec::new(),
    };
    let summary = write_report(&input, &scratch.path().join("r"), &|_| {}).expect("report");
    let md = std::fs::read_to_string(&summary.markdown).expect("report.md");
    assert!(
        md.contains("the same yaw-moment base gains, Δk fuzzy systems, allocator solver and bounds; not the same vehicle model, workload weights, residual priority W_v, ξ."),
        "{md}"
    );
    assert!(
        md.contains("Ordinary's yaw-rate limit is fixed, whatever the road; adaptive's yaw-rate limit reads the μ estimate"),
        "{md}"
    );
    assert!(
        md.contains("| as written: ordinary 150 / 95, adaptive 110 / 95 kN/rad |"),
        "{md}"
    );
    // This ordinary slides to more than 2° on the joint road: no claim of a near-linear regime.
    assert!(
        md.contains("For scale: the largest max |β| of a main run"),
        "{md}"
    );
    assert!(!md.contains("near the linear range"), "{md}");
}

// The report's tables checked against their own printed numbers (from a mutation review: a
// cell from the wrong run, or a reduction with its sign flipped, passed every other test).

fn cells(row: &str) -> Vec<&str> {
    row.trim_matches('|').split(" | ").map(str::trim).collect()
}

fn row<'a>(section: &'a str, prefix: &str) -> &'a str {
    section
        .lines()
        .find(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("row {prefix}"))
}

fn section<'a>(md: &'a str, head: &str) -> &'a str {
    md.split(head)
        .nth(1)
        .unwrap_or_else(|| panic!("section {head}"))
}

/// `x` of a cell `x (…)` or `x`.
fn value(cell: &str) -> f64 {
    cell.split_whitespace().next().unwrap().parse().unwrap()
}

/// The sign character of the bracket of a cell `… (+12 %)`: '+', '-' or '0'.
fn bracket_sign(cell: &str) -> char {
    cell.split('(').nth(1).unwrap().chars().next().unwrap()
}

#[test]
fn the_report_tables_agree_with_their_own_numbers() {
    let scratch = tempfile::tempdir().unwrap();
    let input = ReportInput {
        strategies: vec![
            entry("speed-only.yaw"),
            entry("ordinary.yaw"),
            entry("adaptive.yaw"),
        ],
        ablations: vec![
            entry("ablation/no-correction.yaw"),
            entry("ablation/no-mu-limits.yaw"),
        ],
    };
    let summary = write_report(&input, &scratch.path().join("r"), &|_| {}).unwrap();
    let md = std::fs::read_to_string(&summary.markdown).unwrap();

    // Driver table: the heading rows are the main runs, scenario by scenario, in place.
    let drivers = section(&md, "### The driver's preview direction\n");
    for label in ["speed_only", "ordinary", "adaptive"] {
        let d = cells(row(drivers, &format!("| heading | {label} |")));
        for (s, name) in SCENARIOS.iter().enumerate() {
            let main = cells(row(
                section(&md, &format!("## {name}\n")),
                &format!("| {label} |"),
            ));
            assert_eq!(d[2 + 4 * s], main[1], "{label} on {name}");
        }
    }

    // Ablation: the bracket is positive when the variant's error is above adaptive's.
    let ablation = section(&md, "## Ablation");
    let base = cells(row(ablation, "| adaptive |"));
    let mut signed = 0;
    for variant in ["no_correction", "no_mu_limits"] {
        let v = cells(row(ablation, &format!("| {variant} |")));
        for s in 0..3 {
            for k in [1, 2] {
                let (x, b) = (value(v[k + 4 * s]), value(base[k + 4 * s]));
                if (x - b).abs() > 0.01 * b {
                    let expected = if x > b { '+' } else { '-' };
                    assert_eq!(
                        bracket_sign(v[k + 4 * s]),
                        expected,
                        "{variant}: {}",
                        v[k + 4 * s]
                    );
                    signed += 1;
                }
            }
        }
    }
    assert!(signed > 0);

    // Sensitivity: `o → a (r)`, r positive when adaptive is below ordinary.
    let sensitivity = section(&md, "## Sensitivity\n");
    let mut signed = 0;
    for line in sensitivity
        .lines()
        .filter(|l| l.starts_with("| ") && l.contains('→'))
    {
        for cell in cells(line).into_iter().filter(|c| c.contains('→')) {
            let (o, rest) = cell.split_once(" → ").unwrap();
            let (o, a) = (o.parse::<f64>().unwrap(), value(rest));
            if (o - a).abs() > 0.01 * o {
                let expected = if a < o { '+' } else { '-' };
                assert_eq!(bracket_sign(rest), expected, "{line}");
                signed += 1;
            }
        }
    }
    assert!(signed > 0);

    // Where adaptive does worse: every entry's adaptive value is at least ordinary's.
    let worse = section(&md, "## Where adaptive does worse than ordinary\n");
    for bullet in worse.lines().filter(|l| l.starts_with("- **")) {
        let (_, listed) = bullet.split_once("**: ").unwrap();
        for item in listed
            .trim_end_matches('.')
            .split("; ")
            .filter(|i| *i != "none")
        {
            let (before, after) = item.split_once(" against ").unwrap();
            let va: f64 = before
                .rsplit(' ')
                .next()
                .unwrap()
                .trim_end_matches('°')
                .parse()
                .unwrap();
            let vo: f64 = after
                .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
                .next()
                .unwrap()
                .parse()
                .unwrap();
            assert!(va >= vo, "{item}");
        }
    }
}
