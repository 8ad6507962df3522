//! Check one strategy file and print its diagnostics, or with `--ir` its IR as JSON (a
//! development aid that needs only this crate; the CLI is `yawc check`).

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let ir = args.iter().any(|a| a == "--ir");
    let Some(path) = args.iter().find(|a| !a.starts_with("--")) else {
        eprintln!("usage: check_file [--ir] FILE");
        std::process::exit(2);
    };
    let bytes = std::fs::read(path).unwrap_or_else(|e| {
        eprintln!("error: cannot read {path}: {e}");
        std::process::exit(2)
    });
    let src = match yawc_dsl::source_from_bytes(&bytes) {
        Ok(s) => s,
        Err(d) => {
            eprint!("{}", d.render(path, &String::from_utf8_lossy(&bytes)));
            std::process::exit(1)
        }
    };
    match yawc_dsl::compile(src) {
        Ok(s) if ir => println!(
            "{}",
            serde_json::to_string_pretty(&s).expect("IR serialises")
        ),
        Ok(s) => println!(
            "ok: {} ({} fuzzy, {} schedules)",
            s.name,
            s.fuzzy.len(),
            s.schedules.len()
        ),
        Err(d) => {
            eprint!("{}", d.render(path, src));
            std::process::exit(1)
        }
    }
}
