//! `Interpreter::step` allocates nothing: checked with a counting global allocator.
//!
//! The counter is per thread (`counting_alloc`); the file still holds a single test.

mod counting_alloc;
mod interp_support;

use counting_alloc::allocations;
use interp_support::*;
use yawc_dsl::ir::{Defuzzifier, Solver};
use yawc_runtime::interp::Interpreter;
use yawc_runtime::Controller;

#[test]
fn step_does_not_allocate() {
    let strategies = [
        speed_only(),
        ordinary(Defuzzifier::WeightedAverage),
        adaptive(Solver::ActiveSet { max_iterations: 20 }),
    ];
    let mut glitch = cornering_sensors();
    glitch.beta = f64::NAN;
    for strategy in &strategies {
        let mut controller = Interpreter::new(strategy);
        let sensors = cornering_sensors();
        let before = allocations();
        let mut torque = 0.0;
        for k in 0..200 {
            let s = if k == 100 { &glitch } else { &sensors };
            torque += controller.step(s, 0.001).torque[0];
        }
        controller.reset();
        let after = allocations();
        assert!(torque.is_finite());
        assert_eq!(after - before, 0, "{} allocated", strategy.name);
    }
    // The counter works: a Vec allocates.
    let before = allocations();
    let v: Vec<u8> = std::hint::black_box(Vec::with_capacity(16));
    assert!(allocations() > before && v.capacity() >= 16);
}
