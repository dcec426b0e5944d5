//! Local refinement: Levenberg-Marquardt (the `levenberg-marquardt` crate, a MINPACK port)
//! on the model's residuals, from the global search's best point.
//!
//! The crate knows no bounds, so each bounded dimension x in [lo, hi] is searched through
//! x = lo + (hi - lo)(1 + sin u) / 2, which maps every real u into the box smoothly; the
//! Jacobian is chain-ruled with dx/du = (hi - lo) cos(u) / 2. The phase is periodic and needs
//! no bound. The model's Jacobian is by central differences: the residuals are cheap (one
//! block solve per 8 crank angles) and differences keep it exact to the model's own code.
//!
//! The crate has no callback, so the fit's [`FitControl`] is asked at every residual and
//! Jacobian evaluation: when it says stop, the evaluation returns `None`, the solver ends at
//! once, and the best point evaluated so far is the answer (the solver itself would leave its
//! last trial point, which may be worse).

use std::cell::{Cell, RefCell};

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

use super::model::Model;
use super::result::LocalTermination;
use crate::control::{FitControl, StopReason};

/// What a refinement found.
#[derive(Debug, Clone)]
pub(crate) struct Refinement {
    /// The full parameter vector (dimensions, then phase).
    pub params: Vec<f64>,
    pub evaluations: usize,
    pub converged: bool,
    pub termination: LocalTermination,
    /// Set when the control stopped the solver.
    pub stopped: Option<StopReason>,
}

/// Refines the entries of `start` whose index is in `free` (the others stay as given);
/// `bounds` holds the box of every dimension (the phase, last, is unbounded).
pub(crate) fn refine(
    model: &Model,
    bounds: &[(f64, f64)],
    start: &[f64],
    free: &[usize],
    control: &FitControl,
) -> Refinement {
    let mut problem = Problem {
        model,
        bounds,
        full: start.to_vec(),
        free: free.to_vec(),
        u: Vec::new(),
        evaluations: Cell::new(0),
        control,
        stopped: Cell::new(None),
        best: RefCell::new(None),
    };
    // A start on a bound maps to u = +-pi/2, where dx/du = 0 and the solver cannot move that
    // parameter at all; starting a thousandth of the range inside lets it move either way.
    problem.u = free
        .iter()
        .map(|&i| problem.unbounded(i, problem.inside(i, start[i])))
        .collect();
    for (k, &i) in free.iter().enumerate() {
        problem.full[i] = problem.bounded(i, problem.u[k]);
    }
    let (problem, report) = LevenbergMarquardt::new()
        .with_tol(1e-8)
        .with_patience(40)
        .minimize(problem);
    let stopped = problem.stopped.get();
    let params = match (stopped, problem.best.take()) {
        (Some(_), Some((_, best))) => best,
        (Some(_), None) => start.to_vec(),
        (None, _) => problem.full.clone(),
    };
    Refinement {
        params,
        evaluations: problem.evaluations.get(),
        converged: stopped.is_none() && report.termination.was_successful(),
        termination: match stopped {
            Some(_) => LocalTermination::StoppedEarly,
            None => termination(&report.termination),
        },
        stopped,
    }
}

/// The solver's reason in our own terms, so that a stored fit does not depend on how the
/// crate prints its enum.
fn termination(reason: &TerminationReason) -> LocalTermination {
    match reason {
        TerminationReason::ResidualsZero => LocalTermination::ResidualsZero,
        TerminationReason::Orthogonal => LocalTermination::Orthogonal,
        TerminationReason::Converged { .. } => LocalTermination::Converged,
        TerminationReason::NoImprovementPossible(_) => LocalTermination::NoImprovementPossible,
        TerminationReason::LostPatience => LocalTermination::EvaluationLimit,
        TerminationReason::NoParameters => LocalTermination::NothingToRefine,
        TerminationReason::Numerical(_) => LocalTermination::NotFinite,
        TerminationReason::User(_)
        | TerminationReason::NoResiduals
        | TerminationReason::WrongDimensions(_) => LocalTermination::EvaluationFailed,
    }
}

struct Problem<'a> {
    model: &'a Model,
    bounds: &'a [(f64, f64)],
    /// The physical parameter vector for the current `u`.
    full: Vec<f64>,
    free: Vec<usize>,
    u: Vec<f64>,
    evaluations: Cell<usize>,
    control: &'a FitControl,
    /// Why the control stopped the solver, once it has.
    stopped: Cell<Option<StopReason>>,
    /// The evaluated point with the smallest residual norm: the answer if stopped.
    best: RefCell<Option<(f64, Vec<f64>)>>,
}

impl Problem<'_> {
    fn is_bounded(&self, i: usize) -> bool {
        i < self.bounds.len()
    }

    fn inside(&self, i: usize, x: f64) -> f64 {
        if !self.is_bounded(i) {
            return x;
        }
        let (lo, hi) = self.bounds[i];
        let margin = 1e-3 * (hi - lo);
        x.clamp(lo + margin, hi - margin)
    }

    fn unbounded(&self, i: usize, x: f64) -> f64 {
        if !self.is_bounded(i) {
            return x;
        }
        let (lo, hi) = self.bounds[i];
        (2.0 * (x - lo) / (hi - lo) - 1.0).clamp(-1.0, 1.0).asin()
    }

    fn bounded(&self, i: usize, u: f64) -> f64 {
        if !self.is_bounded(i) {
            return u;
        }
        let (lo, hi) = self.bounds[i];
        lo + (hi - lo) * 0.5 * (1.0 + u.sin())
    }

    fn dx_du(&self, i: usize, u: f64) -> f64 {
        if !self.is_bounded(i) {
            return 1.0;
        }
        let (lo, hi) = self.bounds[i];
        0.5 * (hi - lo) * u.cos()
    }

    /// True once the control says stop (and from then on).
    fn must_stop(&self) -> bool {
        if self.stopped.get().is_none() {
            self.stopped.set(self.control.should_stop());
        }
        self.stopped.get().is_some()
    }

    fn residuals_at(&self, params: &[f64]) -> DVector<f64> {
        self.evaluations.set(self.evaluations.get() + 1);
        let mut r = Vec::new();
        self.model.residuals(params, &mut r);
        DVector::from_vec(r)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, u: &DVector<f64>) {
        self.u = u.iter().copied().collect();
        for (k, &i) in self.free.iter().enumerate() {
            self.full[i] = self.bounded(i, self.u[k]);
        }
    }

    fn params(&self) -> DVector<f64> {
        DVector::from_vec(self.u.clone())
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        if self.must_stop() {
            return None;
        }
        let r = self.residuals_at(&self.full);
        let norm = r.norm_squared();
        let mut best = self.best.borrow_mut();
        if best.as_ref().is_none_or(|(b, _)| norm < *b) {
            *best = Some((norm, self.full.clone()));
        }
        Some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        if self.must_stop() {
            return None;
        }
        let rows = Model::residuals_per_leg() * self.model.legs.len();
        let mut j = DMatrix::zeros(rows, self.free.len());
        let mut x = self.full.clone();
        for (k, &i) in self.free.iter().enumerate() {
            // Steps near the cube root of machine epsilon, scaled to the parameter: 1e-5 mm on
            // a link, 1e-5 rad on the phase.
            let h = 1e-5 * self.full[i].abs().max(1.0);
            x[i] = self.full[i] + h;
            let plus = self.residuals_at(&x);
            x[i] = self.full[i] - h;
            let minus = self.residuals_at(&x);
            x[i] = self.full[i];
            let scale = self.dx_du(i, self.u[k]) / (2.0 * h);
            j.set_column(k, &((plus - minus) * scale));
        }
        Some(j)
    }
}
