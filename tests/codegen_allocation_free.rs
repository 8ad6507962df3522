//! The generated `step` allocates nothing: checked with a counting global allocator.
//!
//! This file holds a single test so no other test allocates concurrently.

mod codegen_support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use codegen_support::{random_dt, random_sensors, Rng};
use yawc_runtime::{Controller, Sensors};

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
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for (sensors, dt) in &inputs {
        let command = controller.step(sensors, *dt);
        checksum += command.torque[0];
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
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
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let boxed = Box::new(yawc_strategies::adaptive::Controller::new());
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    drop(boxed);
    assert_eq!(after - before, 1);
}
