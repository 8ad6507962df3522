//! The allocation QP through clarabel's interior-point solver (std): the reference solution for
//! the active-set method, plus a total electric power limit `Σ Tᵢ ωᵢ ≤ P` a box cannot express.
//!
//! The QP is posed in clarabel's standard form `min ½ uᵀPu + qᵀu` s.t. `Au + s = b`, `s ≥ 0`:
//! `P = 2 (Γ² + ξ Bᵀ W_v² B)` (upper triangle), `q = −2 ξ Bᵀ W_v² v`, one row per finite bound
//! (`u ≤ upper`, `−u ≤ −lower`) and, when given, one row `ωᵀ u ≤ P`. Torques are scaled by
//! [`TORQUE_SCALE`] inside the solver so the variables are of order one. This path allocates
//! (clarabel builds sparse matrices); it is the std reference, not the ECU path.

// Index loops over wheels and matrix rows read like the equations; iterators would not.
#![allow(clippy::needless_range_loop)]

use ::clarabel::algebra::CscMatrix;
use ::clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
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
    let s = TORQUE_SCALE;
    let b = &problem.effectiveness;
    let mut hessian = [[0.0; WHEELS]; WHEELS];
    let mut linear = vec![0.0; WHEELS];
    for i in 0..WHEELS {
        for k in 0..WHEELS {
            let mut h = 0.0;
            for j in 0..2 {
                let w2 = problem.demand_weight[j] * problem.demand_weight[j];
                h += problem.xi * w2 * b[j][i] * b[j][k];
            }
            if i == k {
                h += problem.cost[i] * problem.cost[i];
            }
            hessian[i][k] = 2.0 * h * s * s;
        }
        let mut g = 0.0;
        for j in 0..2 {
            let w2 = problem.demand_weight[j] * problem.demand_weight[j];
            g += problem.xi * w2 * b[j][i] * problem.demand[j];
        }
        linear[i] = -2.0 * g * s;
    }
    // Upper triangle of P, column by column.
    let mut colptr = vec![0usize];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for k in 0..WHEELS {
        for (i, row) in hessian.iter().enumerate().take(k + 1) {
            rowval.push(i);
            nzval.push(row[k]);
        }
        colptr.push(rowval.len());
    }
    let p = CscMatrix::new(WHEELS, WHEELS, colptr, rowval, nzval);

    // Constraint rows, stored densely then compressed by column.
    let mut rows: Vec<[f64; WHEELS]> = Vec::new();
    let mut rhs = Vec::new();
    for i in 0..WHEELS {
        if problem.upper[i].is_finite() {
            let mut row = [0.0; WHEELS];
            row[i] = 1.0;
            rows.push(row);
            rhs.push(problem.upper[i] / s);
        }
        if problem.lower[i].is_finite() {
            let mut row = [0.0; WHEELS];
            row[i] = -1.0;
            rows.push(row);
            rhs.push(-problem.lower[i] / s);
        }
    }
    if let Some(power) = power {
        rows.push(power.omega);
        rhs.push(power.limit / s);
    }
    let mut colptr = vec![0usize];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for k in 0..WHEELS {
        for (r, row) in rows.iter().enumerate() {
            if row[k] != 0.0 {
                rowval.push(r);
                nzval.push(row[k]);
            }
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(rows.len(), WHEELS, colptr, rowval, nzval);
    let cones: Vec<SupportedConeT<f64>> = if rows.is_empty() {
        Vec::new()
    } else {
        vec![NonnegativeConeT(rows.len())]
    };
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-12)
        .tol_feas(1e-12)
        .tol_ktratio(1e-10)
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
    for (t, x) in torque.iter_mut().zip(solver.solution.x.iter()) {
        *t = x * s;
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
