//! Transient validation: a small step steer on the plant against the linear 2-DOF bicycle integrated alongside.

mod sim_support;

use sim_support::Baseline;
use yawc_runtime::sim::{self, Overrides, Steering};

const MASS: f64 = 1411.0;
const YAW_INERTIA: f64 = 2031.4;
const A: f64 = 1.04;
const B: f64 = 1.56;
const G: f64 = 9.81;

/// Tyre cornering stiffness of the documented Magic Formula set at load `fz` (N/rad).
fn cornering_stiffness(fz: f64) -> f64 {
    21.9 * 4000.0 * (2.0 * (fz / 6000.0_f64).atan()).sin()
}

/// Linear bicycle rates (v̇_y, γ̇) at speed `vx` with positive axle stiffnesses.
fn bicycle_rates(vx: f64, vy: f64, r: f64, delta: f64, kf: f64, kr: f64) -> (f64, f64) {
    let front = kf * (delta - (vy + A * r) / vx);
    let rear = kr * (-(vy - B * r) / vx);
    (
        (front + rear) / MASS - vx * r,
        (A * front - B * rear) / YAW_INERTIA,
    )
}

#[test]
fn small_step_steer_follows_the_linear_bicycle() {
    let angle = 0.5_f64.to_radians();
    let mut scenario = sim::scenario("step-steer", &Overrides::default()).unwrap();
    scenario.steering = Steering::Step {
        angle,
        time: 1.0,
        ramp: 0.1,
    };
    let run = sim::run(&scenario, &mut Baseline::new());
    let l = A + B;
    let kf = 2.0 * cornering_stiffness(MASS * G * B / (2.0 * l));
    let kr = 2.0 * cornering_stiffness(MASS * G * A / (2.0 * l));
    let vx = scenario.speed;
    let stability_factor = MASS * (B * kr - A * kf) / (l * l * kf * kr);
    let steady = vx / l * angle / (1.0 + stability_factor * vx * vx);

    // RK4 on the linear model with the steer the plant received, held over each period.
    let (mut vy, mut r) = (0.0_f64, 0.0_f64);
    let h = scenario.control_period;
    let mut worst = 0.0_f64;
    let mut peak_plant = 0.0_f64;
    let mut peak_linear = 0.0_f64;
    for pair in run.trace.samples.windows(2) {
        let (now, next) = (&pair[0], &pair[1]);
        let delta = now.steer_applied;
        let f = |vy: f64, r: f64| bicycle_rates(vx, vy, r, delta, kf, kr);
        let k1 = f(vy, r);
        let k2 = f(vy + 0.5 * h * k1.0, r + 0.5 * h * k1.1);
        let k3 = f(vy + 0.5 * h * k2.0, r + 0.5 * h * k2.1);
        let k4 = f(vy + h * k3.0, r + h * k3.1);
        vy += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        r += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        worst = worst.max((next.sensors.yaw_rate - r).abs());
        peak_plant = peak_plant.max(next.sensors.yaw_rate);
        peak_linear = peak_linear.max(r);
    }
    let last = run.trace.samples.last().unwrap().sensors.yaw_rate;
    eprintln!(
        "step 0.5°: steady {last:.5} rad/s (bicycle {steady:.5}), peaks {peak_plant:.5} / {peak_linear:.5}, worst gap {worst:.5}"
    );
    assert!((last / steady - 1.0).abs() < 0.02);
    // The whole transient within 3 % of the steady yaw rate: the plant's extra physics (load
    // transfer, combined slip, drive force, speed change) is second order at 0.08 g.
    assert!(
        worst < 0.03 * steady,
        "worst gap {worst} vs steady {steady}"
    );
}
