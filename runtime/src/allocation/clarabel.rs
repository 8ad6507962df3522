//! The allocation QP through clarabel's interior-point solver (std): the reference solution for
//! the active-set method, plus a total electric power limit `Σ Tᵢ ωᵢ ≤ P` a box cannot express.
//!
//! The QP is posed in clarabel's standard form `min ½ xᵀPx + qᵀx` s.t. `Ax + s = b`, `s ∈ K` in
//! the stacked least-squares form of eq 17: `x = [u, y]`, minimise `‖y‖²` subject to
//! `[√ξ W_v B; Γ] u − y = [√ξ W_v v; 0]` (a zero cone), one row per finite bound (`u ≤ upper`,
//! `−u ≤ −lower`) and, when given, one row `ωᵀ u ≤ P` (nonnegative cone). The objective is then
//! the allocation cost itself rather than a large constant minus it, so clarabel's tolerances
//! apply to the cost. Torques are scaled by their box half-width (or [`TORQUE_SCALE`] when
//! unbounded) and the cost by a normaliser (see [`solve`]) so every number is of order one. This path allocates
//! (clarabel builds sparse matrices); it is the std reference, not the ECU path.

// Index loops over wheels and matrix rows read like the equations; iterators would not.
#![allow(clippy::needless_range_loop)]

use ::clarabel::algebra::CscMatrix;
use ::clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};

use super::{Problem, WHEELS};

/// Torque unit inside the solver (N·m).
pub const TORQUE_SCALE: f64 = 100.0;

/// Why clarabel did not return a solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ClarabelError {
    #[error("the allocation problem holds a non-finite number or crossed bounds")]
    IllFormed,
    #[error("clarabel rejected the problem data")]
    Setup,
    #[error("clarabel stopped without a solution")]
    NotSolved,
    #[error("the power limit cannot be met within the torque bounds")]
    Infeasible,
}

/// A total electric power limit: `Σ Tᵢ ωᵢ ≤ limit` (W).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerLimit {
    pub limit: f64,
    pub omega: [f64; WHEELS],
}

/// Solves `problem` (optionally with `power`) and returns the torques (N·m).
///
/// Clarabel's gap test is relative only for objectives above 1, so the objective is normalised
/// twice: first by the cost of the clamped zero torque (an upper bound of the optimum), then,
/// if the first optimum is much smaller, by that optimum, and solved again.
pub fn solve(
    problem: &Problem,
    power: Option<&PowerLimit>,
) -> Result<[f64; WHEELS], ClarabelError> {
    if !problem.is_well_formed() {
        return Err(ClarabelError::IllFormed);
    }
    if let Some(p) = power {
        if !p.limit.is_finite() || p.omega.iter().any(|w| !w.is_finite()) {
            return Err(ClarabelError::IllFormed);
        }
    }
    let mut start = [0.0; WHEELS];
    for i in 0..WHEELS {
        start[i] = crate::kernels::fuzzy::clamp(0.0, problem.lower[i], problem.upper[i]);
    }
    let initial_cost = problem.objective(&start);
    let mut scale = if initial_cost > 0.0 {
        initial_cost
    } else {
        1.0
    };
    let mut torque = solve_scaled(problem, power, scale)?;
    let cost = problem.objective(&torque);
    if cost > 0.0 && cost < 1e-3 * scale {
        scale = cost;
        if let Ok(refined) = solve_scaled(problem, power, scale) {
            torque = refined;
        }
    }
    Ok(torque)
}

/// One clarabel solve of `J(u) / cost_scale`.
fn solve_scaled(
    problem: &Problem,
    power: Option<&PowerLimit>,
    cost_scale: f64,
) -> Result<[f64; WHEELS], ClarabelError> {
    // Per-torque scale: the half-width of the box where it is finite, so every x_i is O(1).
    let mut unit = [TORQUE_SCALE; WHEELS];
    for i in 0..WHEELS {
        let (lo, hi) = (problem.lower[i], problem.upper[i]);
        if lo.is_finite() && hi.is_finite() {
            let width = lo.abs().max(hi.abs());
            if width > 1e-3 {
                unit[i] = width;
            } else {
                unit[i] = 1e-3;
            }
        }
    }
    let (stacked, target) = problem.stacked();
    // y = (A u − c) / σ with σ = √cost_scale, so ‖y‖² = J / cost_scale.
    let sigma = libm::sqrt(cost_scale);
    // Variables x = [u / unit (4), y (6)]; minimise ‖y‖² subject to A u − σ y = c.
    let n = WHEELS + 6;
    let mut colptr = vec![0usize; WHEELS + 1];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for k in WHEELS..n {
        rowval.push(k);
        nzval.push(2.0);
        colptr.push(rowval.len());
    }
    let p = CscMatrix::new(n, n, colptr, rowval, nzval);
    let linear = vec![0.0; n];

    // Constraint rows, stored densely then compressed by column: 6 equalities, then bounds.
    let mut rows: Vec<[f64; WHEELS + 6]> = Vec::new();
    let mut rhs = Vec::new();
    for (r, row) in stacked.iter().enumerate() {
        let mut dense = [0.0; WHEELS + 6];
        for i in 0..WHEELS {
            dense[i] = row[i] * unit[i] / sigma;
        }
        dense[WHEELS + r] = -1.0;
        rows.push(dense);
        rhs.push(target[r] / sigma);
    }
    for i in 0..WHEELS {
        if problem.upper[i].is_finite() {
            let mut row = [0.0; WHEELS + 6];
            row[i] = 1.0;
            rows.push(row);
            rhs.push(problem.upper[i] / unit[i]);
        }
        if problem.lower[i].is_finite() {
            let mut row = [0.0; WHEELS + 6];
            row[i] = -1.0;
            rows.push(row);
            rhs.push(-problem.lower[i] / unit[i]);
        }
    }
    if let Some(power) = power {
        let mut row = [0.0; WHEELS + 6];
        let mut largest = 1e-9_f64;
        for i in 0..WHEELS {
            row[i] = power.omega[i] * unit[i];
            largest = largest.max(row[i].abs());
        }
        for x in row.iter_mut() {
            *x /= largest;
        }
        rows.push(row);
        rhs.push(power.limit / largest);
    }
    let mut colptr = vec![0usize];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for k in 0..n {
        for (r, row) in rows.iter().enumerate() {
            if row[k] != 0.0 {
                rowval.push(r);
                nzval.push(row[k]);
            }
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(rows.len(), n, colptr, rowval, nzval);
    let mut cones: Vec<SupportedConeT<f64>> = vec![ZeroConeT(6)];
    if rows.len() > 6 {
        cones.push(NonnegativeConeT(rows.len() - 6));
    }
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .max_iter(200)
        .build()
        .map_err(|_| ClarabelError::Setup)?;
    let mut solver = DefaultSolver::new(&p, &linear, &a, &rhs, &cones, settings)
        .map_err(|_| ClarabelError::Setup)?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            return Err(ClarabelError::Infeasible)
        }
        _ => return Err(ClarabelError::NotSolved),
    }
    let mut torque = [0.0; WHEELS];
    for i in 0..WHEELS {
        torque[i] = solver.solution.x.get(i).copied().unwrap_or(f64::NAN) * unit[i];
    }
    // Interior-point iterates sit a hair inside or outside the box: project onto it.
    for i in 0..WHEELS {
        torque[i] = crate::kernels::fuzzy::clamp(torque[i], problem.lower[i], problem.upper[i]);
    }
    if torque.iter().all(|t| t.is_finite()) {
        Ok(torque)
    } else {
        Err(ClarabelError::NotSolved)
    }
}
