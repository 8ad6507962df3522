//! Print one strategy file in the canonical layout (a development aid; the CLI is `yawc fmt`).

fn main() {
    let path = std::env::args().nth(1).expect("usage: fmt_file FILE");
    let src = std::fs::read_to_string(&path).expect("readable UTF-8 file");
    match yawc_dsl::format(&src) {
        Ok(text) => print!("{text}"),
        Err(d) => {
            eprint!("{}", d.render(&path, &src));
            std::process::exit(1)
        }
    }
}
