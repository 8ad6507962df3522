//! Simulator throughput: a 10 s ISO 3888-1 double lane change with a baseline controller (target ≤ 5 ms, 2000× real time), and the plant alone under each integrator.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use yawc_runtime::sim::{self, End, Overrides, Simulation};
use yawc_runtime::{Command, Controller, Sensors};

/// Speed PI with equal torque split, as in the simulator tests.
struct Baseline {
    integral: f64,
}

impl Controller for Baseline {
    fn reset(&mut self) {
        self.integral = 0.0;
    }
    fn step(&mut self, s: &Sensors, dt: f64) -> Command {
        let error = s.vx_des - s.vx;
        self.integral = (self.integral + error * dt).clamp(-5.0, 5.0);
        let fx_des = 1411.0 * (2.0 * error + 0.5 * self.integral);
        Command {
            torque: [fx_des * 0.3 / 4.0; 4],
            fx_des,
            ..Command::default()
        }
    }
}

fn dlc_10s(c: &mut Criterion) {
    let mut scenario = sim::scenario("dlc-mu-split", &Overrides::default()).unwrap();
    scenario.end = End::Time(10.0);
    let mut group = c.benchmark_group("sim");
    group.bench_function("dlc_10s_step", |b| {
        b.iter(|| {
            let mut controller = Baseline { integral: 0.0 };
            let mut simulation = Simulation::new(&scenario);
            while !simulation.is_finished() {
                black_box(simulation.step(&mut controller));
            }
            black_box(simulation.metrics())
        })
    });
    group.bench_function("dlc_10s_run_with_trace", |b| {
        b.iter(|| {
            let mut controller = Baseline { integral: 0.0 };
            black_box(sim::run(&scenario, &mut controller).metrics)
        })
    });
    for (name, integrator) in [
        ("plant_heun_10000_steps", sim::Integrator::Heun),
        ("plant_rk4_10000_steps", sim::Integrator::Rk4),
    ] {
        group.bench_function(name, |b| {
            let plant = sim::Plant::new(scenario.plant);
            let input = sim::PlantInput {
                delta_f: 0.02,
                torque: [20.0; 4],
                mu: [0.75; 4],
                fz: scenario.plant.static_wheel_loads(),
            };
            b.iter(|| {
                let mut state = sim::PlantState::rolling(16.0, 0.3);
                for _ in 0..10_000 {
                    state = plant.integrate(integrator, &state, &input, 1e-3).0;
                }
                black_box(state)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, dlc_10s);
criterion_main!(benches);
