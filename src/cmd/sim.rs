//! `yawc sim FILE... --scenario NAME`: simulate strategies side by side.
//!
//! Every file is compiled first (all diagnostics are rendered before anything runs), then each
//! strategy drives the built-in scenario from rest to finish, through the interpreter or, with
//! `--engine generated`, through the controller generated from the same text and compiled into
//! this binary (looked up by the SHA-256 of the file's bytes). Output: a metrics table with one
//! column per strategy on stdout (or, with `--json`, DESIGN.md's
//! `{"scenario": NAME, "results": [{"strategy": NAME, "metrics": {...}}]}`); with `--out DIR`,
//! one CSV time series per strategy, `metrics.json`, and SVG plots with all strategies
//! overlaid.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use yawc_dsl::ir::Strategy;
use yawc_runtime::interp::Interpreter;
use yawc_runtime::sim::{self, Overrides, PreviewAxis, Run, Scenario};
use yawc_runtime::Controller;

use super::load;

#[derive(clap::Args)]
pub struct Args {
    /// Strategy files to simulate.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Built-in scenario (see `yawc scenarios`).
    #[arg(long)]
    pub scenario: String,
    /// Write CSV time series, metrics.json and SVG plots here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Override the scenario speed, with a unit (e.g. 70km/h).
    // Hyphen values pass through so that `-5km/h` gets yawc's range message, not clap's
    // "unexpected argument".
    #[arg(long, allow_hyphen_values = true)]
    pub speed: Option<String>,
    /// Override the low adhesion coefficient of the scenario.
    // Text, parsed and range-checked by yawc, so that bad input (`0,2`, `-0.2`, `-0,2`) gets
    // yawc's message and exit code rather than clap's; hyphen values pass through as for
    // `--speed`.
    #[arg(long, allow_hyphen_values = true)]
    pub mu_low: Option<String>,
    /// Override the high adhesion coefficient of the scenario.
    #[arg(long, allow_hyphen_values = true)]
    pub mu_high: Option<String>,
    /// Run the interpreter (`interp`) or the compiled-in generated controller (`generated`).
    #[arg(long, default_value = "interp")]
    pub engine: String,
    /// Where the preview driver looks: along the car's body (`heading`, the default, which
    /// counter-steers a slide) or along its velocity (`velocity`, which does not).
    #[arg(long)]
    pub driver: Option<String>,
}

/// Which implementation of a strategy runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Engine {
    Interpreter,
    Generated,
}

/// A compiled strategy ready to run.
struct Entry {
    file: PathBuf,
    /// Unique among the entries (a repeated strategy name gets `-2`, `-3`, …).
    name: String,
    strategy: Strategy,
    source_hash: String,
}

pub fn run(args: Args) -> ExitCode {
    match execute(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            if !message.is_empty() {
                super::say!("error: {message}");
            }
            ExitCode::from(1)
        }
    }
}

fn execute(args: &Args) -> Result<(), String> {
    let engine = match args.engine.as_str() {
        "interp" => Engine::Interpreter,
        "generated" => Engine::Generated,
        other => {
            return Err(format!(
                "unknown engine `{other}`; valid engines: interp, generated"
            ))
        }
    };
    let driver = args
        .driver
        .as_deref()
        .map(|name| {
            PreviewAxis::from_name(name).ok_or_else(|| {
                let valid: Vec<&str> = PreviewAxis::ALL.iter().map(|a| a.name()).collect();
                format!(
                    "unknown driver `{name}`; valid drivers: {}",
                    valid.join(", ")
                )
            })
        })
        .transpose()?;
    let overrides = Overrides {
        speed: args.speed.as_deref().map(parse_speed).transpose()?,
        mu_low: args
            .mu_low
            .as_deref()
            .map(|t| parse_mu("mu-low", t))
            .transpose()?,
        mu_high: args
            .mu_high
            .as_deref()
            .map(|t| parse_mu("mu-high", t))
            .transpose()?,
        driver,
    };
    let scenario =
        sim::scenario(&args.scenario, &overrides).map_err(|e| match (e, &args.speed) {
            // Name the speed as it was typed; the scenario only sees m/s.
            (
                sim::ScenarioError::InvalidOverride {
                    what: "speed",
                    expected,
                    ..
                },
                Some(text),
            ) => {
                format!("invalid --speed `{text}`: {expected}")
            }
            (e @ sim::ScenarioError::BeyondMotors { .. }, Some(text)) => {
                format!(
                    "invalid --speed `{text}`: {}",
                    e.beyond_motors().unwrap_or_default()
                )
            }
            // The μ overrides as they were typed; any other in a short form (`5`, `0.2`,
            // `1e308` rather than its 309 digits).
            (
                sim::ScenarioError::InvalidOverride {
                    what,
                    value,
                    expected,
                },
                _,
            ) => {
                let typed = match what {
                    "mu-low" => args.mu_low.clone(),
                    "mu-high" => args.mu_high.clone(),
                    _ => None,
                };
                let shown = typed.unwrap_or_else(|| short_number(value));
                format!("invalid --{what} `{shown}`: {expected}")
            }
            (e, _) => e.to_string(),
        })?;
    if driver.is_some() && !matches!(scenario.steering, sim::Steering::Preview(_)) {
        super::say!(
            "warning: --driver has no effect on `{}`: its steering is open loop",
            args.scenario
        );
    }
    if args.mu_low.is_some() && matches!(scenario.road, sim::Road::Uniform { .. }) {
        super::say!(
            "warning: --mu-low has no effect on `{}`: its road has one μ, which --mu-high sets",
            args.scenario
        );
    }
    if let Some(dir) = &args.out {
        super::check_out_dir(dir)?;
    }
    let entries = compile_all(&args.files)?;

    let mut runs: Vec<(String, Run)> = Vec::with_capacity(entries.len());
    for entry in &entries {
        let mut controller = controller(entry, engine)?;
        let result = sim::run(&scenario, controller.as_mut());
        runs.push((entry.name.clone(), result));
    }

    if let Some(dir) = &args.out {
        write_outputs(dir, &args.scenario, &scenario, &runs)?;
    }
    if args.json {
        let results: Vec<(&str, &sim::Metrics)> = runs
            .iter()
            .map(|(name, run)| (name.as_str(), &run.metrics))
            .collect();
        let value = sim::summary_json(&args.scenario, &results);
        let text = serde_json::to_string_pretty(&value).map_err(|e| e.to_string())?;
        // The message of a failed write is already on stderr: the empty error adds none.
        super::to_stdout(&format!("{text}\n")).map_err(|_| String::new())?;
    } else {
        super::to_stdout(&table(&args.scenario, &runs)).map_err(|_| String::new())?;
    }
    Ok(())
}

/// `x` as a user would type it: whole numbers without a decimal point (`5`), others in the
/// shortest form that reads back (`0.2`, `1e308`, `NaN`).
fn short_number(x: f64) -> String {
    if x == x.trunc() && x.abs() < 1e15 {
        format!("{x:.0}")
    } else {
        format!("{x:?}")
    }
}

/// Parses the value of `--mu-low` or `--mu-high` (`what`); the scenario checks its range.
fn parse_mu(what: &str, text: &str) -> Result<f64, String> {
    // Hyphen values pass through, so a forgotten value lets the next option through.
    if text.starts_with("--") {
        return Err(format!(
            "--{what} needs a value, e.g. --{what} 0.2; it got the option `{text}` instead"
        ));
    }
    text.trim()
        .parse()
        .map_err(|_| format!("invalid --{what} `{text}`: expected a number such as 0.2"))
}

/// Parses `70km/h`, `70 km/h` or `19.4m/s` into m/s.
fn parse_speed(text: &str) -> Result<f64, String> {
    let text = text.trim();
    // `--speed` takes hyphen values (for yawc's range message on `-5km/h`), so a forgotten
    // value lets the next option through as the speed.
    if text.starts_with("--") {
        return Err(format!(
            "--speed needs a value, e.g. --speed 70km/h; it got the option `{text}` instead"
        ));
    }
    let split = text
        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == '+' || c == 'e'))
        .unwrap_or(text.len());
    let (number, unit) = (text[..split].trim(), text[split..].trim());
    let value: f64 = number.parse().map_err(|_| {
        format!("invalid --speed `{text}`: expected a number with a unit, e.g. 70km/h")
    })?;
    if unit.is_empty() {
        return Err(format!(
            "invalid --speed `{text}`: give a unit, e.g. 70km/h or 19.4m/s"
        ));
    }
    match yawc_dsl::units::parse_unit(unit) {
        Some((factor, dim)) if dim == yawc_dsl::units::Dim::M_PER_S => Ok(value * factor),
        _ => Err(format!(
            "invalid --speed `{text}`: `{unit}` is not a unit of speed (use km/h or m/s)"
        )),
    }
}

/// Compiles every file, rendering all diagnostics; fails if any file fails.
fn compile_all(files: &[PathBuf]) -> Result<Vec<Entry>, String> {
    let mut entries = Vec::with_capacity(files.len());
    let mut failed = false;
    for file in files {
        let Ok(text) = load::source(file) else {
            failed = true;
            continue;
        };
        let source = text.as_str();
        match load::compile(file, source) {
            Ok(strategy) => {
                let name = super::unique_name(&strategy.name, |name| {
                    entries.iter().any(|e: &Entry| e.name == name)
                });
                entries.push(Entry {
                    file: file.clone(),
                    name,
                    strategy,
                    source_hash: yawc_dsl::sha256_hex(source.as_bytes()),
                });
            }
            Err(_) => failed = true,
        }
    }
    if failed {
        Err(String::new())
    } else {
        Ok(entries)
    }
}

/// The controller for one entry.
fn controller(entry: &Entry, engine: Engine) -> Result<Box<dyn Controller>, String> {
    match engine {
        Engine::Interpreter => Ok(Box::new(Interpreter::new(&entry.strategy))),
        Engine::Generated => match yawc_strategies::by_source_hash(&entry.source_hash) {
            Some(constructor) => Ok(constructor()),
            None => Err(format!(
                "no compiled-in controller for {}; the generated engine runs only the strategies \
                 compiled into this binary (yawc-strategies), byte for byte: {}",
                entry.file.display(),
                compiled_names()
            )),
        },
    }
}

/// The strategies compiled into this binary, for the error message.
fn compiled_names() -> String {
    let names: Vec<&str> = yawc_strategies::compiled().map(|c| c.name).collect();
    if names.is_empty() {
        "none".to_string()
    } else {
        names.join(", ")
    }
}

/// CSV per strategy, `metrics.json`, and the overlaid SVG plots.
fn write_outputs(
    dir: &Path,
    scenario_name: &str,
    scenario: &Scenario,
    runs: &[(String, Run)],
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut written = Vec::new();
    for (name, run) in runs {
        let path = dir.join(format!("{name}.csv"));
        sim::write_csv(run, &path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        written.push(path);
    }
    let results: Vec<(&str, &sim::Metrics)> = runs
        .iter()
        .map(|(name, run)| (name.as_str(), &run.metrics))
        .collect();
    let json = dir.join("metrics.json");
    sim::write_json(scenario_name, &results, &json)
        .map_err(|e| format!("cannot write {}: {e}", json.display()))?;
    written.push(json);
    let overlaid: Vec<(&str, &Run)> = runs
        .iter()
        .map(|(name, run)| (name.as_str(), run))
        .collect();
    let plots = sim::write_plots(&overlaid, scenario, dir).map_err(|e| e.to_string())?;
    written.extend(plots);
    super::say!("wrote {} files to {}", written.len(), dir.display());
    Ok(())
}

/// The metrics DESIGN.md requires, first and in its order; every other metric follows
/// alphabetically.
const LEADING: [&str; 16] = [
    "completed",
    "yaw_rate_rms_error",
    "yaw_rate_max_error",
    "sideslip_rms_error",
    "sideslip_max_error",
    "yaw_rate_rms_error_intent",
    "yaw_rate_max_error_intent",
    "sideslip_rms_error_intent",
    "sideslip_max_error_intent",
    "path_rms_error",
    "path_max_error",
    "path_rms_error_intent",
    "path_max_error_intent",
    "max_abs_sideslip",
    "cone_violations",
    "max_lateral_deviation",
];

/// The side-by-side table: one row per metric with its SI unit, one column per strategy.
fn table(scenario: &str, runs: &[(String, Run)]) -> String {
    let columns: Vec<serde_json::Map<String, serde_json::Value>> = runs
        .iter()
        .map(|(_, run)| match serde_json::to_value(run.metrics) {
            Ok(serde_json::Value::Object(map)) => map,
            _ => serde_json::Map::new(),
        })
        .collect();
    let mut keys: Vec<String> = LEADING
        .iter()
        .filter(|k| columns.iter().any(|c| c.contains_key(**k)))
        .map(|k| k.to_string())
        .collect();
    let mut rest: Vec<String> = columns
        .iter()
        .flat_map(|c| c.keys().cloned())
        .filter(|k| !keys.contains(k))
        .collect();
    rest.sort();
    rest.dedup();
    keys.extend(rest);

    let mut rows: Vec<Vec<String>> = Vec::with_capacity(keys.len() + 1);
    let mut header = vec![format!("scenario {scenario}"), "unit".to_string()];
    header.extend(runs.iter().map(|(name, _)| name.clone()));
    rows.push(header);
    for key in &keys {
        let unit = sim::Metrics::unit(key).unwrap_or("");
        let mut row = vec![key.clone(), unit.to_string()];
        for column in &columns {
            row.push(column.get(key).map_or_else(|| "-".to_string(), cell));
        }
        rows.push(row);
    }
    let widths: Vec<usize> = (0..runs.len() + 2)
        .map(|i| rows.iter().map(|r| r[i].chars().count()).max().unwrap_or(0))
        .collect();
    let mut out = String::new();
    for (n, row) in rows.iter().enumerate() {
        for (i, text) in row.iter().enumerate() {
            match i {
                0 => out.push_str(&format!("{text:<width$}", width = widths[0])),
                1 => out.push_str(&format!("  {text:<width$}", width = widths[1])),
                _ => out.push_str(&format!("  {text:>width$}", width = widths[i])),
            }
        }
        let trimmed = out.trim_end_matches(' ').len();
        out.truncate(trimmed);
        out.push('\n');
        if n == 0 {
            let total: usize = widths.iter().sum::<usize>() + 2 * (runs.len() + 1);
            out.push_str(&"-".repeat(total));
            out.push('\n');
        }
    }
    out
}

/// One table cell: booleans and integers as they are, reals with 4 significant digits.
fn cell(value: &serde_json::Value) -> String {
    match value {
        serde_json::Value::Number(n) if n.is_f64() => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            if x == 0.0 {
                "0".to_string()
            } else if x.abs() >= 1e4 || x.abs() < 1e-3 {
                format!("{x:.3e}")
            } else {
                let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
                format!("{x:.digits$}")
            }
        }
        serde_json::Value::Null => "NaN".to_string(),
        other => other.to_string(),
    }
}
