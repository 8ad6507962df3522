//! The generated `step` allocates nothing: checked with a counting global allocator.
//!
//! The counter is per thread (`runtime/tests/counting_alloc`), so the test harness's own
//! threads cannot make the count flaky; the file still holds a single test.

mod codegen_support;
#[path = "../runtime/tests/counting_alloc/mod.rs"]
mod counting_alloc;

use codegen_support::{random_dt, random_sensors, Rng};
use counting_alloc::allocations;
use yawc_runtime::{Controller, Sensors};

/// Allocations made by 4000 steps of `controller` on random (partly corrupted) sensors; the
/// inputs are drawn before counting starts.
fn allocations_in_steps<C: Controller>(mut controller: C, seed: u64) -> usize {
    let mut rng = Rng(seed);
    let inputs: Vec<(Sensors, f64)> = (0..4000)
        .map(|i| {
            let p_bad = if i % 2 == 0 { 0.0 } else { 0.05 };
            (random_sensors(&mut rng, p_bad), random_dt(&mut rng, p_bad))
        })
        .collect();
    let mut checksum = 0.0;
    let before = allocations();
    for (sensors, dt) in &inputs {
        let command = controller.step(sensors, *dt);
        checksum += command.torque[0];
    }
    let after = allocations();
    assert!(checksum.is_finite());
    after - before
}

#[test]
fn generated_step_does_not_allocate() {
    assert_eq!(
        allocations_in_steps(yawc_strategies::adaptive::Controller::new(), 1),
        0
    );
    assert_eq!(
        allocations_in_steps(yawc_strategies::ordinary::Controller::new(), 2),
        0
    );
    assert_eq!(
        allocations_in_steps(yawc_strategies::speed_only::Controller::new(), 3),
        0
    );
    // The counter works: a boxed controller allocates once.
    let before = allocations();
    let boxed = std::hint::black_box(Box::new(yawc_strategies::adaptive::Controller::new()));
    let after = allocations();
    drop(boxed);
    assert_eq!(after - before, 1);
}
