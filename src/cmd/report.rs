//! `yawc report [--out DIR] [FILE...]`: the paper's comparison as a Markdown report with plots.
//!
//! Without files it reports on `strategies/{speed-only,ordinary,adaptive}.yaw` and the ablation
//! variants in `strategies/ablation/` of this checkout. With files, the ablation table runs
//! the variants given with `--ablation` (each compared with the strategy named `adaptive`).
//!
//! With `--engine generated` (the default) a strategy file whose text matches one compiled into
//! this binary (`yawc-strategies`, by SHA-256) runs through its generated controller, and every
//! other strategy or in-memory variant through the interpreter; `--engine interp` runs
//! everything through the interpreter. The two give the same report, bit for bit.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use yawc_runtime::report::{self, Entry, ReportInput};

use super::load;

#[derive(clap::Args)]
pub struct Args {
    /// Strategy files (default: the three strategies in strategies/, with the variants in
    /// strategies/ablation/ as the ablation).
    pub files: Vec<PathBuf>,
    /// A variant of the strategy named `adaptive` for the ablation table (repeatable; with
    /// FILEs, no ablation runs without it).
    #[arg(long = "ablation", value_name = "FILE")]
    pub ablation: Vec<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// `generated`: the compiled-in controller of every strategy file that has one, the
    /// interpreter for the rest; `interp`: the interpreter for everything.
    #[arg(long, default_value = "generated")]
    pub engine: String,
}

/// The checkout's `strategies/` directory (the CLI package lives at the workspace root).
fn strategies_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("strategies")
}

fn entry(path: &Path, generated: bool) -> Result<Entry, load::LoadError> {
    let source = load::source(path)?;
    let strategy = load::compile(path, &source)?;
    let compiled = if generated {
        yawc_strategies::by_source_hash(&yawc_dsl::sha256_hex(source.as_bytes()))
    } else {
        None
    };
    // The report names default strategies by their place in the checkout, not this machine.
    let shown = path
        .strip_prefix(env!("CARGO_MANIFEST_DIR"))
        .unwrap_or(path)
        .to_path_buf();
    Ok(Entry {
        label: strategy.name.clone(),
        source: shown,
        strategy,
        compiled,
    })
}

/// The `.yaw` files of `dir`, sorted by name; none if the directory does not exist.
fn yaw_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "yaw"))
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

pub fn run(args: Args) -> ExitCode {
    let generated = match args.engine.as_str() {
        "generated" => true,
        "interp" => false,
        other => {
            super::say!("error: unknown engine `{other}`; valid engines: generated, interp");
            return ExitCode::from(1);
        }
    };
    if let Err(message) = super::check_out_dir(&args.out) {
        super::say!("error: {message}");
        return ExitCode::from(1);
    }
    let (files, ablation_files) = if args.files.is_empty() {
        let dir = strategies_dir();
        let main = ["speed-only", "ordinary", "adaptive"]
            .iter()
            .map(|n| dir.join(format!("{n}.yaw")))
            .collect();
        let ablation = if args.ablation.is_empty() {
            yaw_files(&dir.join("ablation"))
        } else {
            args.ablation.clone()
        };
        (main, ablation)
    } else {
        (args.files.clone(), args.ablation.clone())
    };
    let mut failed = false;
    let mut load_all = |paths: &[PathBuf]| -> Vec<Entry> {
        paths
            .iter()
            .filter_map(|p| entry(p, generated).map_err(|_| failed = true).ok())
            .collect()
    };
    let mut strategies = load_all(&files);
    let mut ablations = load_all(&ablation_files);
    // A strategy given twice gets a row of its own, as in `yawc sim`.
    for k in 1..strategies.len() {
        let label = super::unique_name(&strategies[k].label, |name| {
            strategies[..k].iter().any(|e| e.label == name)
        });
        strategies[k].label = label;
    }
    if failed {
        return ExitCode::from(1);
    }
    // The ablation compares each variant with the strategy named `adaptive`: one must be
    // given, and a variant must not be it, nor be given twice.
    if !args.ablation.is_empty() {
        let Some(adaptive) = strategies.iter().find(|e| e.label == "adaptive") else {
            super::say!(
                "error: --ablation compares variants with the strategy named `adaptive`, and no \
                 strategy given is named so"
            );
            return ExitCode::from(1);
        };
        for (k, variant) in ablations.iter().enumerate() {
            let shown = variant.source.display();
            if variant.strategy == adaptive.strategy {
                super::say!(
                    "error: --ablation {shown} is the strategy `adaptive` itself, not a variant \
                     of it"
                );
                return ExitCode::from(1);
            }
            if ablations[..k]
                .iter()
                .any(|e| e.strategy == variant.strategy)
            {
                super::say!("error: --ablation {shown} is given twice");
                return ExitCode::from(1);
            }
        }
        for k in 0..ablations.len() {
            let label = super::unique_name(&ablations[k].label, |name| {
                name == "adaptive" || ablations[..k].iter().any(|e| e.label == name)
            });
            ablations[k].label = label;
        }
    }
    let input = ReportInput {
        strategies,
        ablations,
    };
    let progress = |line: &str| super::say!("{line}");
    match report::write_report(&input, &args.out, &progress) {
        Ok(summary) => {
            let held = summary.checks.iter().filter(|c| c.holds).count();
            let orderings = if summary.checks.is_empty() {
                "no expected ordering applies (they need strategies named ordinary and \
                 adaptive)"
                    .to_string()
            } else {
                format!("{held} of {} expected orderings hold", summary.checks.len())
            };
            let mut text = format!(
                "wrote {} ({} runs, {} through generated controllers; {} plots); {orderings}\n",
                summary.markdown.display(),
                summary.runs,
                summary.generated_runs,
                summary.plots.len(),
            );
            for c in summary.checks.iter().filter(|c| !c.holds) {
                text.push_str(&format!("  does not hold: {}\n", c.description));
            }
            match super::to_stdout(&text) {
                Ok(()) => ExitCode::SUCCESS,
                Err(_) => ExitCode::from(1),
            }
        }
        Err(e) => {
            super::say!("error: {e}");
            ExitCode::from(1)
        }
    }
}
