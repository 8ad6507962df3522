//! The simulator step never allocates: a counting global allocator around 10 000 control periods.

mod sim_support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use sim_support::Baseline;
use yawc_runtime::sim::{self, Overrides, Simulation};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Only the test thread's allocations count: the test harness's own threads may allocate
    /// while the test runs.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    }
}

// SAFETY: forwards to the system allocator and only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same layout contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: forwarded unchanged.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_does_not_allocate() {
    for name in ["dlc-mu-split", "split-mu-braking", "skidpad"] {
        let scenario = sim::scenario(name, &Overrides::default()).unwrap();
        let mut simulation = Simulation::new(&scenario);
        let mut controller = Baseline::with_slip_limit(0.1);
        // The first step may touch lazily initialised statics of the standard library.
        simulation.step(&mut controller);
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        COUNTING.with(|c| c.set(true));
        let mut steps = 0;
        while !simulation.is_finished() && steps < 10_000 {
            std::hint::black_box(simulation.step(&mut controller));
            steps += 1;
        }
        let metrics = simulation.metrics();
        COUNTING.with(|c| c.set(false));
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert!(steps > 5_000, "{name}: {steps}");
        assert_eq!(
            after - before,
            0,
            "{name}: {} allocations in {steps} steps",
            after - before
        );
        assert!(metrics.duration > 5.0);
    }
}
