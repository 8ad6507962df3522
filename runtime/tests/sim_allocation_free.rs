//! The simulator step never allocates: a counting global allocator around 10 000 control periods.

mod counting_alloc;
mod sim_support;

use counting_alloc::allocations;
use sim_support::Baseline;
use yawc_runtime::sim::{self, Overrides, Simulation};

#[test]
fn stepping_does_not_allocate() {
    for name in ["dlc-mu-split", "split-mu-braking", "skidpad"] {
        let scenario = sim::scenario(name, &Overrides::default()).unwrap();
        let mut simulation = Simulation::new(&scenario);
        let mut controller = Baseline::with_slip_limit(0.1);
        // The first step may touch lazily initialised statics of the standard library.
        simulation.step(&mut controller);
        let before = allocations();
        let mut steps = 0;
        while !simulation.is_finished() && steps < 10_000 {
            std::hint::black_box(simulation.step(&mut controller));
            steps += 1;
        }
        let metrics = simulation.metrics();
        let after = allocations();
        assert!(steps > 5_000, "{name}: {steps}");
        assert_eq!(
            after - before,
            0,
            "{name}: {} allocations in {steps} steps",
            after - before
        );
        assert!(metrics.duration > 5.0);
    }
    // The counter works: a Vec allocates.
    let before = allocations();
    let v: Vec<u8> = std::hint::black_box(Vec::with_capacity(16));
    assert!(allocations() > before && v.capacity() >= 16);
}
