//! Piecewise-linear schedules (e.g. B1(μ), W_v(μ), ξ(μ)), clamped at the end breakpoints.

/// A schedule as borrowed data: `values` is row-major, `values[i * width + component]` belongs
/// to `breakpoints[i]`; breakpoints strictly increasing, at least one.
#[derive(Clone, Copy, Debug)]
pub struct Schedule<'a> {
    pub breakpoints: &'a [f64],
    pub values: &'a [f64],
    pub width: usize,
}

impl Schedule<'_> {
    /// Component `component` at `x`.
    ///
    /// Below the first breakpoint the first value, above the last the last value; in between,
    /// with `x0 ≤ x ≤ x1` the first segment (scanning from the left) that holds `x`,
    /// `v0 + (v1 − v0) · ((x − x0) / (x1 − x0))`. NaN gives NaN; malformed data gives NaN, never
    /// a panic.
    pub fn eval(&self, component: usize, x: f64) -> f64 {
        let value = |i: usize| {
            self.values
                .get(i * self.width + component)
                .copied()
                .unwrap_or(f64::NAN)
        };
        let n = self.breakpoints.len();
        if x.is_nan() || n == 0 || component >= self.width {
            return f64::NAN;
        }
        if x <= self.breakpoints[0] {
            return value(0);
        }
        for i in 1..n {
            let x1 = self.breakpoints[i];
            if x <= x1 {
                let x0 = self.breakpoints[i - 1];
                let (v0, v1) = (value(i - 1), value(i));
                return v0 + (v1 - v0) * ((x - x0) / (x1 - x0));
            }
        }
        value(n - 1)
    }
}
