//! `Interpreter::step` allocates nothing: checked with a counting global allocator.
//!
//! This file holds a single test so no other test allocates concurrently.

mod interp_support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use interp_support::*;
use yawc_dsl::ir::{Defuzzifier, Solver};
use yawc_runtime::interp::Interpreter;
use yawc_runtime::Controller;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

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
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        let mut torque = 0.0;
        for k in 0..200 {
            let s = if k == 100 { &glitch } else { &sensors };
            torque += controller.step(s, 0.001).torque[0];
        }
        controller.reset();
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert!(torque.is_finite());
        assert_eq!(after - before, 0, "{} allocated", strategy.name);
    }
    // The counter works: a Vec allocates.
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let v: Vec<u8> = Vec::with_capacity(16);
    assert!(ALLOCATIONS.load(Ordering::SeqCst) > before && v.capacity() >= 16);
}
