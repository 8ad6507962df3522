//! `friction_tightened` (the friction bound without `atan` when the ellipse cannot bind) equals
//! the full comparison with `friction_torque_limit` bit for bit, near the boundary and far off.

use proptest::prelude::*;
use yawc_runtime::allocation::{friction_tightened, friction_torque_limit};

/// The definition: the full friction limit, then the comparison `wheel_bounds` always made.
fn full(limit: f64, mu: f64, fz: f64, alpha: f64, stiffness: f64, radius: f64) -> f64 {
    let friction = friction_torque_limit(mu, fz, alpha, stiffness, radius);
    if friction < limit {
        friction
    } else {
        limit
    }
}

/// Mostly what a car gives, sometimes anything a `f64` can hold.
fn value(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => lo..hi,
        1 => any::<f64>(),
        1 => prop_oneof![
            Just(0.0),
            Just(-0.0),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(f64::NAN),
            Just(f64::MIN_POSITIVE),
            Just(1e-100),
            Just(1e100),
            Just(f64::MAX),
        ],
    ]
}

fn assert_same(limit: f64, mu: f64, fz: f64, alpha: f64, stiffness: f64, radius: f64) {
    let fast = friction_tightened(limit, mu, fz, alpha, stiffness, radius);
    let reference = full(limit, mu, fz, alpha, stiffness, radius);
    assert_eq!(
        fast.to_bits(),
        reference.to_bits(),
        "limit {limit:e}, mu {mu:e}, fz {fz:e}, alpha {alpha:e}, stiffness {stiffness:e}, \
         radius {radius:e}: {fast:e} against {reference:e}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    /// Any inputs, including non-finite ones and motor limits far from the friction limit.
    #[test]
    fn equals_the_full_comparison(
        limit in value(0.0, 3000.0),
        mu in value(0.0, 1.2),
        fz in value(0.0, 10_000.0),
        alpha in value(-0.6, 0.6),
        stiffness in value(1e3, 1e5),
        radius in value(0.2, 0.4),
    ) {
        assert_same(limit, mu, fz, alpha, stiffness, radius);
    }

    /// Limits a few units in the last place (and a few parts in 10⁹) away from the friction
    /// limit itself and from the shortcut's own bound `R √((μF_z)² − min(|K_α α|, μF_z)²)`:
    /// where a too small margin would show. Small slip angles put the two within rounding of
    /// each other.
    #[test]
    fn equals_the_full_comparison_at_the_boundary(
        mu in 0.01..1.2f64,
        fz in 1.0..10_000.0f64,
        alpha in prop_oneof![-0.6..0.6f64, -1e-6..1e-6f64, Just(0.0)],
        stiffness in 1e3..1e5f64,
        radius in 0.2..0.4f64,
        ulps in -64i64..64,
        parts in -3000i64..3000,
    ) {
        let friction = friction_torque_limit(mu, fz, alpha, stiffness, radius);
        let capacity = mu * fz;
        let lateral = (stiffness * alpha).abs().min(capacity);
        let bound = radius * (capacity * capacity - lateral * lateral).max(0.0).sqrt();
        for at in [friction, bound] {
            assert_same(moved(at, ulps), mu, fz, alpha, stiffness, radius);
            assert_same(at * (1.0 + parts as f64 * 1e-12), mu, fz, alpha, stiffness, radius);
        }
    }
}

/// `x` (positive) moved by `ulps` units in the last place.
fn moved(x: f64, ulps: i64) -> f64 {
    f64::from_bits((x.to_bits() as i64 + ulps) as u64)
}

/// A loaded passenger-car wheel cornering gently: on dry ground the motor's 500 N·m is the
/// answer (the ellipse allows about 1190 N·m), at μ 0.1 the ellipse's 120 N·m is.
#[test]
fn passenger_car_wheel_limits() {
    let (fz, alpha, stiffness, radius) = (4000.0, 0.02, 30_000.0, 0.3);
    assert_eq!(
        friction_tightened(500.0, 1.0, fz, alpha, stiffness, radius),
        500.0
    );
    let low = friction_tightened(500.0, 0.1, fz, alpha, stiffness, radius);
    assert_eq!(
        low,
        friction_torque_limit(0.1, fz, alpha, stiffness, radius)
    );
    assert!(low < 500.0);
}
