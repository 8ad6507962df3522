//! Criterion: the active-set allocator against clarabel on the same seeded problems.
//!
//! Both solve the same 256 random problems per iteration (cold start for the active set, so the
//! comparison is solver against solver); divide the two medians for the speed ratio.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use yawc_runtime::allocation::{
    clarabel, effectiveness, solve_active_set, ActiveSetState, Geometry, Problem, WHEELS,
};

/// splitmix64, as in the tests.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        let unit = ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }
}

/// Problems shaped like the paper car's: loads, μ and demands of a lane change.
fn problems(count: usize) -> Vec<Problem> {
    let mut rng = Rng(42);
    let geometry = Geometry {
        cg_to_front: 1.04,
        half_track: 0.74,
        wheel_radius: 0.3,
    };
    (0..count)
        .map(|_| {
            let mut cost = [0.0; WHEELS];
            let mut limit = [0.0; WHEELS];
            for i in 0..WHEELS {
                let load = rng.uniform(2000.0, 5000.0);
                let mu = rng.uniform(0.2, 0.9);
                cost[i] = 0.25 / (mu * load * 0.3);
                limit[i] = (mu * load * 0.3).min(340.0);
            }
            Problem {
                effectiveness: effectiveness(&geometry, rng.uniform(-0.1, 0.1)),
                demand: [rng.uniform(-3000.0, 3000.0), rng.uniform(-2000.0, 2000.0)],
                cost,
                demand_weight: [1.0, rng.uniform(1.0, 100.0)],
                xi: 1.0,
                lower: limit.map(|l| -l),
                upper: limit,
            }
        })
        .collect()
}

fn allocators(c: &mut Criterion) {
    let problems = problems(256);
    let mut group = c.benchmark_group("allocation_256_problems");
    group.bench_function("active_set", |b| {
        b.iter(|| {
            let mut total = 0.0;
            for problem in &problems {
                let mut state = ActiveSetState::new();
                total += solve_active_set(black_box(problem), &mut state, 20).torque[0];
            }
            black_box(total)
        })
    });
    group.bench_function("clarabel", |b| {
        b.iter(|| {
            let mut total = 0.0;
            for problem in &problems {
                total += clarabel::solve(black_box(problem), None).map_or(0.0, |u| u[0]);
            }
            black_box(total)
        })
    });
    group.finish();
}

criterion_group!(benches, allocators);
criterion_main!(benches);
