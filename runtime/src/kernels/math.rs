//! Built-in expression functions (`ir::Func`) with one NaN rule: any NaN argument gives NaN.
//!
//! Propagating NaN (rather than `f64::min`'s "ignore NaN") keeps a bad intermediate visible
//! until the controller's non-finite check, which then takes the safe fallback.

/// The smaller argument; NaN if either is NaN.
pub fn min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else if a < b {
        a
    } else {
        b
    }
}

/// The larger argument; NaN if either is NaN.
pub fn max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else if a > b {
        a
    } else {
        b
    }
}

/// −1, 0 or 1 (0 at ±0, unlike `f64::signum`); NaN for NaN.
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else if x == 0.0 {
        0.0
    } else {
        f64::NAN
    }
}

/// `x` limited to `[lo, hi]` as `max(lo, min(x, hi))`; NaN if any argument is NaN.
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    max(lo, min(x, hi))
}

pub fn abs(x: f64) -> f64 {
    libm::fabs(x)
}

pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}

pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}

pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// `x ^ y` (`BinOp::Pow`).
pub fn pow(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}
