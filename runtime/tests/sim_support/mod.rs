//! The baseline controller of the simulator tests: a speed PI with equal torque split and an optional traction limit.

// Each test crate uses a different part of the baseline.
#![allow(dead_code)]

use yawc_runtime::{Command, Controller, Sensors};

/// Speed PI on v_x,des − v_x → F_x,des, split equally over the four wheels; no yaw control.
/// With `slip_limit` set, a wheel whose slip ratio exceeds it has its torque cut in proportion
/// to the excess (a plain traction-control loop).
#[derive(Clone, Copy, Debug)]
pub struct Baseline {
    pub mass: f64,
    pub wheel_radius: f64,
    /// Proportional gain (1/s): demanded acceleration per m/s of speed error.
    pub kp: f64,
    /// Integral gain (1/s²).
    pub ki: f64,
    pub slip_limit: Option<f64>,
    integral: f64,
    traction_scale: [f64; 4],
}

impl Baseline {
    pub fn new() -> Self {
        Baseline {
            mass: 1411.0,
            wheel_radius: 0.3,
            kp: 2.0,
            ki: 0.5,
            slip_limit: None,
            integral: 0.0,
            traction_scale: [1.0; 4],
        }
    }

    pub fn with_slip_limit(slip_limit: f64) -> Self {
        Baseline {
            slip_limit: Some(slip_limit),
            ..Baseline::new()
        }
    }
}

impl Controller for Baseline {
    fn reset(&mut self) {
        self.integral = 0.0;
        self.traction_scale = [1.0; 4];
    }

    fn step(&mut self, s: &Sensors, dt: f64) -> Command {
        let error = s.vx_des - s.vx;
        self.integral = (self.integral + error * dt).clamp(-5.0, 5.0);
        let fx_des = self.mass * (self.kp * error + self.ki * self.integral);
        let mut torque = [fx_des * self.wheel_radius / 4.0; 4];
        if let Some(limit) = self.slip_limit {
            let reference = s.vx.abs().max(1.0);
            for ((t, scale), omega) in torque
                .iter_mut()
                .zip(self.traction_scale.iter_mut())
                .zip(s.omega.iter())
            {
                let slip = (omega * self.wheel_radius - s.vx) / reference;
                let excess = slip.abs() - limit;
                let target = if excess > 0.0 {
                    (1.0 - 10.0 * excess / limit).max(0.0)
                } else {
                    1.0
                };
                // Cut fast, recover slowly.
                let rate = if target < *scale { 0.2 } else { 0.01 };
                *scale += rate * (target - *scale);
                *t *= *scale;
            }
        }
        Command {
            torque,
            fx_des,
            mu: 0.25 * s.mu.iter().sum::<f64>(),
            correction: 1.0,
            ..Command::default()
        }
    }
}
