//! Parse + check a file many times (for profiling the front end with `perf`).

fn main() {
    let path = std::env::args().nth(1).expect("usage: parse_loop FILE [N]");
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|n| n.parse().ok())
        .unwrap_or(1000);
    let src = std::fs::read_to_string(&path).expect("readable file");
    let start = std::time::Instant::now();
    for _ in 0..n {
        std::hint::black_box(yawc_dsl::check(&src).is_ok());
    }
    println!("{:?} per parse+check", start.elapsed() / n as u32);
}
