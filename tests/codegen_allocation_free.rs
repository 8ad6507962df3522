//! The generated `step` allocates nothing: checked with a counting global allocator.
//!
//! The counter is per thread, so the test harness's own threads (output capture, timers)
//! cannot make the count flaky; the file still holds a single test.

mod codegen_support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use codegen_support::{random_dt, random_sensors, Rng};
use yawc_runtime::{Controller, Sensors};

struct Counting;

thread_local! {
    /// Allocations made by this thread (const-initialised, no destructor: reading it never
    /// allocates).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    // During thread teardown the slot may be gone; such allocations are not the test's.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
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
    let boxed = Box::new(yawc_strategies::adaptive::Controller::new());
    let after = allocations();
    drop(boxed);
    assert_eq!(after - before, 1);
}
