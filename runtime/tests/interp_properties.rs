//! Property tests: random (also NaN and infinite) sensor vectors never break a strategy.

mod interp_support;

use interp_support::*;
use proptest::prelude::*;
use yawc_dsl::ir::{Allocation, Defuzzifier, Solver, Strategy};
use yawc_runtime::allocation::{friction_torque_limit, MotorEnvelope};
use yawc_runtime::interp::{motor_envelope, Interpreter};
use yawc_runtime::{Controller, Sensors};

/// Mostly plausible values, sometimes wild, sometimes not finite.
fn value(lo: f64, hi: f64) -> impl proptest::strategy::Strategy<Value = f64> {
    prop_oneof![
        8 => lo..hi,
        1 => -1e6..1e6f64,
        1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY), Just(0.0)],
    ]
}

fn wheels(lo: f64, hi: f64) -> impl proptest::strategy::Strategy<Value = [f64; 4]> {
    [value(lo, hi), value(lo, hi), value(lo, hi), value(lo, hi)]
}

prop_compose! {
    fn sensors()(
        scalars in proptest::collection::vec(value(-2.0, 40.0), 9),
        fz in wheels(0.0, 8000.0),
        mu in wheels(0.05, 1.2),
        omega in wheels(-10.0, 150.0),
        alpha in wheels(-0.3, 0.3),
    ) -> Sensors {
        Sensors {
            vx: scalars[0],
            vy: scalars[1],
            yaw_rate: scalars[2],
            beta: scalars[3],
            beta_dot: scalars[4],
            ax: scalars[5],
            ay: scalars[6],
            delta_f: scalars[7],
            vx_des: scalars[8],
            fz,
            mu,
            omega,
            alpha,
        }
    }
}

/// The hand-built strategies and every strategy in `strategies/`.
fn strategies() -> Vec<Strategy> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../strategies");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("strategies/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaw"))
        .collect();
    files.sort();
    let mut all: Vec<Strategy> = files
        .iter()
        .map(|f| {
            yawc_dsl::compile(&std::fs::read_to_string(f).unwrap()).expect("strategy compiles")
        })
        .collect();
    all.extend(hand_built());
    all
}

fn hand_built() -> Vec<Strategy> {
    vec![
        speed_only(),
        ordinary(Defuzzifier::WeightedAverage),
        ordinary(Defuzzifier::Centroid { resolution: 100 }),
        adaptive(Solver::ActiveSet { max_iterations: 20 }),
        adaptive(Solver::Clarabel {
            power_limit: Some(40_000.0),
        }),
    ]
}

fn motor_of(strategy: &Strategy) -> MotorEnvelope {
    motor_envelope(&strategy.vehicle.motor)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn torques_are_finite_and_within_the_motor_envelope(trace in proptest::collection::vec(sensors(), 1..6)) {
        for strategy in strategies() {
            let mut controller = Interpreter::new(&strategy);
            for s in &trace {
                let command = controller.step(s, 0.001);
                for (i, t) in command.torque.iter().enumerate() {
                    prop_assert!(t.is_finite(), "{}: {:?}", strategy.name, command);
                    prop_assert!(t.abs() <= motor_of(&strategy).torque_limit(s.omega[i]) + 1e-9,
                        "{}: wheel {i} {t} at omega {}", strategy.name, s.omega[i]);
                }
                if command.fallback {
                    prop_assert_eq!(command.mz_des, 0.0);
                }
                if let Allocation::Optimal(o) = &strategy.allocation {
                    if o.bounds.friction {
                        // The friction ellipse (eq 9) holds, also in the fallback (a wheel with
                        // non-finite inputs gets a zero limit).
                        let v = &strategy.vehicle;
                        for i in 0..4 {
                            let axle = if i < 2 { v.cornering_stiffness_front } else { v.cornering_stiffness_rear };
                            let limit = friction_torque_limit(s.mu[i], s.fz[i], s.alpha[i], axle / 2.0, v.wheel_radius);
                            prop_assert!(command.torque[i].abs() <= limit + 1e-9,
                                "{}: wheel {i} {} above friction limit {limit}", strategy.name, command.torque[i]);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn speed_only_never_asks_for_a_yaw_moment(trace in proptest::collection::vec(sensors(), 1..6)) {
        let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../strategies/speed-only.yaw");
        let compiled = yawc_dsl::compile(&std::fs::read_to_string(file).unwrap()).unwrap();
        for strategy in [speed_only(), compiled] {
            prop_assert!(strategy.yaw_moment.is_none());
            let mut controller = Interpreter::new(&strategy);
            for s in &trace {
                let command = controller.step(s, 0.001);
                prop_assert_eq!(command.mz_des, 0.0);
                // Equal torques wherever the motors allow the share.
                let share = command.torque.iter().cloned().fold(0.0f64, |m, t| if t.abs() > m.abs() { t } else { m });
                for (i, t) in command.torque.iter().enumerate() {
                    let limit = motor_of(&strategy).torque_limit(s.omega[i]);
                    prop_assert!(*t == share || t.abs() == limit, "{:?}", command.torque);
                }
            }
        }
    }
}
