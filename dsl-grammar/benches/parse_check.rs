//! Parse + check of `strategies/adaptive.yaw` (target: at most 1 ms), and its parts.

use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn adaptive() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../strategies/adaptive.yaw");
    std::fs::read_to_string(path).expect("strategies/adaptive.yaw")
}

fn bench(c: &mut Criterion) {
    let src = adaptive();
    c.bench_function("parse+check adaptive.yaw", |b| {
        b.iter(|| yawc_dsl::check(black_box(&src)).expect("valid"))
    });
    c.bench_function("parse adaptive.yaw", |b| {
        b.iter(|| yawc_dsl::parse(black_box(&src)).expect("valid"))
    });
    c.bench_function("format adaptive.yaw", |b| {
        b.iter(|| yawc_dsl::format(black_box(&src)).expect("valid"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
