//! Problems: decision variables, constraints, objective, and the solve driver.

use std::time::Instant;

use clarabel::solver::SolverStatus;
use nalgebra::DMatrix;

use crate::assemble::{self, AssemblyOptions};
use crate::backend::{Clarabel, ConicSolver, RawSolution};
use crate::certificate::Certificate;
use crate::error::{BlockShare, InfeasibilityReport, LmiError};
use crate::expr::Expr;
use crate::farkas;
use crate::settings::SolverSettings;
use crate::solution::Solution;
use crate::var::{ProblemId, Var, VarKind};

/// Identifies a constraint of a [`Problem`] (its position in the order the
/// constraints were added, 0-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ConstraintId(pub usize);

/// Direction of a matrix inequality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Sense {
    /// `E ≻ m·I` / `E ⪰ 0`.
    Greater,
    /// `E ≺ -m·I` / `E ⪯ 0`.
    Less,
}

#[derive(Clone, Debug)]
pub(crate) enum ConstraintKind {
    /// A matrix inequality on the user's expression `expr`: with
    /// `H = expr` (Greater) or `H = -expr` (Less), `H ⪰ margin·I`, strict or not.
    Matrix { expr: Expr, sense: Sense, strict: bool, margin: f64 },
    /// `expr = 0` entrywise (only the upper triangle if `symmetric`).
    Equal { expr: Expr, symmetric: bool },
    /// `expr ≥ 0` entrywise.
    Nonneg { expr: Expr },
    /// `‖vec(v)‖₂ ≤ bound`, `v` a column, `bound` 1×1.
    NormLe { v: Expr, bound: Expr },
}

#[derive(Clone, Debug)]
pub(crate) struct Constraint {
    pub(crate) name: String,
    pub(crate) kind: ConstraintKind,
}

impl Constraint {
    /// The matrix `H` with `H ⪰ margin·I` for matrix inequalities.
    pub(crate) fn oriented(&self) -> Option<(Expr, bool, f64)> {
        match &self.kind {
            ConstraintKind::Matrix { expr, sense, strict, margin } => {
                let h = match sense {
                    Sense::Greater => expr.clone(),
                    Sense::Less => -expr,
                };
                Some((h, *strict, *margin))
            }
            _ => None,
        }
    }

    /// The unknowns the constraint depends on.
    pub(crate) fn unknowns(&self) -> Vec<usize> {
        let exprs: Vec<&Expr> = match &self.kind {
            ConstraintKind::Matrix { expr, .. }
            | ConstraintKind::Equal { expr, .. }
            | ConstraintKind::Nonneg { expr } => vec![expr],
            ConstraintKind::NormLe { v, bound } => vec![v, bound],
        };
        let mut k: Vec<usize> = exprs.iter().flat_map(|e| e.terms().map(|t| t.0)).collect();
        k.sort_unstable();
        k.dedup();
        k
    }

    pub(crate) fn is_strict(&self) -> bool {
        matches!(self.kind, ConstraintKind::Matrix { strict: true, .. })
    }
}

/// The objective of a [`Problem`].
#[derive(Clone, Debug, Default)]
pub enum Objective {
    /// Find any feasible point (the default).
    #[default]
    Feasibility,
    /// Minimise a 1×1 expression.
    Minimize(Expr),
    /// Maximise a 1×1 expression.
    Maximize(Expr),
}

/// A constraint just added to a [`Problem`]; give it a name for the reports
/// with [`name`](ConstraintRef::name), or take its [`id`](ConstraintRef::id).
///
/// ```
/// # use gimbal_lmi::Problem;
/// let mut p = Problem::new();
/// let x = p.symmetric("X", 4);
/// let id = p.gt(x, 1e-3)?.name("X > 0");
/// assert_eq!(p.constraint_name(id), Some("X > 0"));
/// # Ok::<(), gimbal_lmi::LmiError>(())
/// ```
pub struct ConstraintRef<'a> {
    problem: &'a mut Problem,
    id: ConstraintId,
}

impl ConstraintRef<'_> {
    /// Name the constraint (used in certificates and infeasibility reports).
    pub fn name(self, name: impl Into<String>) -> ConstraintId {
        self.problem.constraints[self.id.0].name = name.into();
        self.id
    }

    /// The constraint's id (unnamed constraints are reported as `#<id>`).
    pub fn id(&self) -> ConstraintId {
        self.id
    }
}

#[derive(Clone, Debug)]
struct VarEntry {
    name: String,
    var: Var,
}

/// An LMI problem: decision variables, constraints and an objective.
///
/// A clone shares the variables of the original: build the common part once,
/// then `clone()` it for each point of a line search (over a decay rate, say)
/// and add the point's constraints to the clone.
///
/// ```
/// use gimbal_lmi::{Expr, Problem, SolverSettings};
/// use nalgebra::DMatrix;
///
/// // The largest eigenvalue of X0 as an SDP: min λ s.t. X0 ⪯ λ·I.
/// let x0 = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
/// let mut p = Problem::new();
/// let lam = p.scalar("lambda");
/// let eye_lam = Expr::identity_times(2, &lam.into())?;
/// p.le(Expr::constant(x0) - eye_lam)?.name("X <= lambda I");
/// p.minimize(lam)?;
/// let sol = p.solve(&SolverSettings::default())?;
/// assert!((sol.scalar(&lam) - 3.0).abs() < 1e-6);
/// # Ok::<(), gimbal_lmi::LmiError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Problem {
    id: ProblemId,
    vars: Vec<VarEntry>,
    n_unknowns: usize,
    pub(crate) constraints: Vec<Constraint>,
    objective: Objective,
    regularization: f64,
}

impl Default for Problem {
    fn default() -> Self {
        Self::new()
    }
}

/// Solve the conic form and map the solver's unknowns back to `x`.
fn run(
    backend: &dyn ConicSolver,
    form: &assemble::ConicForm,
    settings: &SolverSettings,
) -> Result<RawSolution, LmiError> {
    let mut raw = backend.solve(form, settings)?;
    raw.x.iter_mut().for_each(|v| *v *= form.rhs_scale);
    Ok(raw)
}

/// Relative asymmetry accepted for matrix inequalities (round-off of products).
const SYMMETRY_RTOL: f64 = 1e-9;

impl Problem {
    /// An empty problem.
    pub fn new() -> Self {
        Problem {
            id: ProblemId::fresh(),
            vars: Vec::new(),
            n_unknowns: 0,
            constraints: Vec::new(),
            objective: Objective::Feasibility,
            regularization: 0.0,
        }
    }

    // ----------------------------------------------------------------
    // variables
    // ----------------------------------------------------------------

    fn add_var(&mut self, name: impl Into<String>, rows: usize, cols: usize, kind: VarKind) -> Var {
        let var = Var { problem: self.id, index: self.vars.len(), offset: self.n_unknowns, rows, cols, kind };
        self.n_unknowns += var.num_unknowns();
        self.vars.push(VarEntry { name: name.into(), var });
        var
    }

    /// A scalar decision variable (one unknown).
    pub fn scalar(&mut self, name: impl Into<String>) -> Var {
        self.add_var(name, 1, 1, VarKind::Scalar)
    }

    /// A symmetric n×n decision variable (n(n+1)/2 unknowns). Panics if `n == 0`.
    pub fn symmetric(&mut self, name: impl Into<String>, n: usize) -> Var {
        assert!(n > 0, "Problem::symmetric: size must be positive");
        self.add_var(name, n, n, VarKind::Symmetric)
    }

    /// A full rows×cols decision variable (rows·cols unknowns). Panics on a zero size.
    pub fn full(&mut self, name: impl Into<String>, rows: usize, cols: usize) -> Var {
        assert!(rows > 0 && cols > 0, "Problem::full: sizes must be positive");
        self.add_var(name, rows, cols, VarKind::Full)
    }

    /// Name of a variable of this problem.
    pub fn var_name(&self, v: &Var) -> Option<&str> {
        self.vars.get(v.index).filter(|e| e.var == *v).map(|e| e.name.as_str())
    }

    /// All variables with their names, in declaration order.
    pub fn vars(&self) -> impl Iterator<Item = (&str, Var)> {
        self.vars.iter().map(|e| (e.name.as_str(), e.var))
    }

    /// Total number of scalar unknowns.
    pub fn num_unknowns(&self) -> usize {
        self.n_unknowns
    }

    /// Number of constraints.
    pub fn num_constraints(&self) -> usize {
        self.constraints.len()
    }

    /// Name of a constraint (`#<id>` if it was not named).
    pub fn constraint_name(&self, id: ConstraintId) -> Option<&str> {
        self.constraints.get(id.0).map(|c| c.name.as_str())
    }

    // ----------------------------------------------------------------
    // constraints
    // ----------------------------------------------------------------

    fn check_expr(&self, e: &Expr, what: &str) -> Result<(), LmiError> {
        if let Some(owner) = e.owner
            && owner != self.id
        {
            return Err(LmiError::ForeignVariable);
        }
        if !e.is_finite() {
            return Err(LmiError::InvalidInput(format!(
                "{what}: the expression contains a NaN or infinite number"
            )));
        }
        Ok(())
    }

    fn push(&mut self, kind: ConstraintKind) -> ConstraintRef<'_> {
        let id = ConstraintId(self.constraints.len());
        self.constraints.push(Constraint { name: format!("#{}", id.0), kind });
        ConstraintRef { problem: self, id }
    }

    fn matrix_constraint(
        &mut self,
        expr: Expr,
        sense: Sense,
        strict: bool,
        margin: f64,
    ) -> Result<ConstraintRef<'_>, LmiError> {
        let label = format!("#{}", self.constraints.len());
        self.check_expr(&expr, &format!("constraint '{label}'"))?;
        if !margin.is_finite() {
            return Err(LmiError::InvalidInput(format!(
                "constraint '{label}': margin must be finite, got {margin}"
            )));
        }
        if expr.rows() != expr.cols() {
            return Err(LmiError::NotSquare { constraint: label, rows: expr.rows(), cols: expr.cols() });
        }
        let scale = expr.max_abs();
        let asym = expr.asymmetry();
        if asym > SYMMETRY_RTOL * scale {
            return Err(LmiError::NotSymmetric { constraint: label, asymmetry: asym, scale });
        }
        Ok(self.push(ConstraintKind::Matrix { expr, sense, strict, margin }))
    }

    /// Strict LMI `E ≻ margin·I` (all eigenvalues of the symmetric `E` above
    /// `margin`). The usual "`E > 0`" is `gt(e, small_positive_margin)`;
    /// `margin = 0.0` asks for `λ_min(E) > 0` (certified with the slack the
    /// solver actually leaves, about the tightening `δ·s`).
    ///
    /// Errors if `E` is not square and symmetric, or mixes problems.
    pub fn gt(&mut self, e: impl Into<Expr>, margin: f64) -> Result<ConstraintRef<'_>, LmiError> {
        self.matrix_constraint(e.into(), Sense::Greater, true, margin)
    }

    /// Strict LMI `E ≺ -margin·I` (all eigenvalues of `E` below `-margin`).
    pub fn lt(&mut self, e: impl Into<Expr>, margin: f64) -> Result<ConstraintRef<'_>, LmiError> {
        self.matrix_constraint(e.into(), Sense::Less, true, margin)
    }

    /// Non-strict LMI `E ⪰ 0`.
    pub fn ge(&mut self, e: impl Into<Expr>) -> Result<ConstraintRef<'_>, LmiError> {
        self.matrix_constraint(e.into(), Sense::Greater, false, 0.0)
    }

    /// Non-strict LMI `E ⪯ 0`.
    pub fn le(&mut self, e: impl Into<Expr>) -> Result<ConstraintRef<'_>, LmiError> {
        self.matrix_constraint(e.into(), Sense::Less, false, 0.0)
    }

    /// Two-sided form of [`gt`](Self::gt): `L - R ≻ margin·I`, i.e. `L ≻ R`.
    pub fn gt2(
        &mut self,
        lhs: impl Into<Expr>,
        rhs: impl Into<Expr>,
        margin: f64,
    ) -> Result<ConstraintRef<'_>, LmiError> {
        let d = lhs.into().try_sub(&rhs.into())?;
        self.gt(d, margin)
    }

    /// Two-sided form of [`lt`](Self::lt): `L - R ≺ -margin·I`, i.e. `L ≺ R`.
    pub fn lt2(
        &mut self,
        lhs: impl Into<Expr>,
        rhs: impl Into<Expr>,
        margin: f64,
    ) -> Result<ConstraintRef<'_>, LmiError> {
        let d = lhs.into().try_sub(&rhs.into())?;
        self.lt(d, margin)
    }

    /// Two-sided form of [`ge`](Self::ge): `L ⪰ R`.
    pub fn ge2(&mut self, lhs: impl Into<Expr>, rhs: impl Into<Expr>) -> Result<ConstraintRef<'_>, LmiError> {
        let d = lhs.into().try_sub(&rhs.into())?;
        self.ge(d)
    }

    /// Two-sided form of [`le`](Self::le): `L ⪯ R`.
    pub fn le2(&mut self, lhs: impl Into<Expr>, rhs: impl Into<Expr>) -> Result<ConstraintRef<'_>, LmiError> {
        let d = lhs.into().try_sub(&rhs.into())?;
        self.le(d)
    }

    /// Entrywise equality `L = R` (any shape; for a symmetric difference only
    /// the upper triangle is imposed, so no row is redundant).
    pub fn eq(&mut self, lhs: impl Into<Expr>, rhs: impl Into<Expr>) -> Result<ConstraintRef<'_>, LmiError> {
        let d = lhs.into().try_sub(&rhs.into())?;
        self.check_expr(&d, "equality")?;
        let symmetric = d.rows() == d.cols() && d.asymmetry() <= SYMMETRY_RTOL * d.max_abs();
        Ok(self.push(ConstraintKind::Equal { expr: d, symmetric }))
    }

    /// Entrywise inequality `E ≥ 0` (any shape; for a scalar this is the same
    /// as [`ge`](Self::ge)).
    pub fn nonneg(&mut self, e: impl Into<Expr>) -> Result<ConstraintRef<'_>, LmiError> {
        let e = e.into();
        self.check_expr(&e, "entrywise inequality")?;
        Ok(self.push(ConstraintKind::Nonneg { expr: e }))
    }

    /// Second-order cone `‖E‖_F ≤ bound` (Frobenius norm of any-shaped `E`;
    /// `bound` is a number or a 1×1 expression).
    pub fn norm_le(
        &mut self,
        e: impl Into<Expr>,
        bound: impl Into<Expr>,
    ) -> Result<ConstraintRef<'_>, LmiError> {
        let e = e.into();
        let bound = bound.into();
        self.check_expr(&e, "norm bound")?;
        self.check_expr(&bound, "norm bound")?;
        if bound.shape() != (1, 1) {
            return Err(LmiError::NotScalar {
                context: "Problem::norm_le bound".into(),
                rows: bound.rows(),
                cols: bound.cols(),
            });
        }
        // Flatten column-major into a column.
        let n = e.rows() * e.cols();
        let flat = |m: &DMatrix<f64>| DMatrix::from_column_slice(n, 1, m.as_slice());
        let v = Expr {
            owner: e.owner,
            constant: flat(&e.constant),
            terms: e.terms.iter().map(|(k, c)| (*k, flat(c))).collect(),
        };
        Ok(self.push(ConstraintKind::NormLe { v, bound }))
    }

    /// LMI Lab-style bound `‖x‖₂ ≤ radius` on the vector of the scalar
    /// unknowns owned by `vars` (for a symmetric variable each off-diagonal
    /// pair counts once; see [`Var::unknowns`]).
    pub fn norm_bound(&mut self, vars: &[Var], radius: f64) -> Result<ConstraintRef<'_>, LmiError> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(LmiError::InvalidInput(format!(
                "Problem::norm_bound: radius must be positive and finite, got {radius}"
            )));
        }
        let mut idx: Vec<usize> = Vec::new();
        for v in vars {
            if v.problem != self.id {
                return Err(LmiError::ForeignVariable);
            }
            idx.extend(v.unknowns());
        }
        idx.sort_unstable();
        idx.dedup();
        let n = idx.len();
        let terms = idx
            .iter()
            .enumerate()
            .map(|(row, &k)| {
                let mut c = DMatrix::zeros(n, 1);
                c[(row, 0)] = 1.0;
                (k, c)
            })
            .collect();
        let v = Expr { owner: Some(self.id), constant: DMatrix::zeros(n, 1), terms };
        Ok(self.push(ConstraintKind::NormLe { v, bound: Expr::scalar_constant(radius) }))
    }

    // ----------------------------------------------------------------
    // objective
    // ----------------------------------------------------------------

    fn scalar_objective(&self, e: Expr, what: &str) -> Result<Expr, LmiError> {
        self.check_expr(&e, what)?;
        if e.shape() != (1, 1) {
            return Err(LmiError::NotScalar { context: what.into(), rows: e.rows(), cols: e.cols() });
        }
        Ok(e)
    }

    /// Minimise a 1×1 expression (e.g. `gamma2`, `p_var.trace()`).
    pub fn minimize(&mut self, e: impl Into<Expr>) -> Result<(), LmiError> {
        self.objective = Objective::Minimize(self.scalar_objective(e.into(), "Problem::minimize")?);
        Ok(())
    }

    /// Maximise a 1×1 expression.
    pub fn maximize(&mut self, e: impl Into<Expr>) -> Result<(), LmiError> {
        self.objective = Objective::Maximize(self.scalar_objective(e.into(), "Problem::maximize")?);
        Ok(())
    }

    /// Back to a pure feasibility problem (the default).
    pub fn feasibility(&mut self) {
        self.objective = Objective::Feasibility;
    }

    /// The objective.
    pub fn objective(&self) -> &Objective {
        &self.objective
    }

    /// Add `(eps/2)·‖y‖₂²` to the objective the solver minimises, where `y`
    /// are the unknowns as Clarabel sees them (`x / β` after the right-hand-side
    /// scaling β ≤ 1, usually `β = 1`) and the linear part has been normalised
    /// to largest coefficient 1. `0` (default) switches it off; the reported
    /// objective never includes this term.
    ///
    /// * In an optimisation problem a tiny `eps` (1e-8 .. 1e-6) makes the
    ///   solution unique where the optimal set is not a point.
    /// * In a feasibility problem it selects the feasible point of smallest
    ///   norm, whatever `eps > 0`; choose `eps ≈ 1/‖y‖²` so that the term is
    ///   of order one at the solution, because Clarabel stops once the
    ///   duality gap is below `tol_gap_abs` in absolute terms.
    pub fn regularize(&mut self, eps: f64) -> Result<(), LmiError> {
        if !(eps.is_finite() && eps >= 0.0) {
            return Err(LmiError::InvalidInput(format!(
                "Problem::regularize: eps must be >= 0 and finite, got {eps}"
            )));
        }
        self.regularization = eps;
        Ok(())
    }

    pub(crate) fn regularization(&self) -> f64 {
        self.regularization
    }

    // ----------------------------------------------------------------
    // solving
    // ----------------------------------------------------------------

    /// Solve with Clarabel and certify the answer.
    ///
    /// Returns `Ok` **only** if the returned point passes the independent
    /// eigenvalue certificate for every constraint (so
    /// [`Solution::is_feasible`] is always true here). Otherwise:
    ///
    /// | Clarabel status | result |
    /// |---|---|
    /// | `Solved` | certificate decides: `Ok` or [`LmiError::NotCertified`] |
    /// | `AlmostSolved` | `Ok` only if the certificate passes, else `NotCertified` |
    /// | `PrimalInfeasible`, `AlmostPrimalInfeasible` | [`LmiError::Infeasible`] with the constraints involved |
    /// | `DualInfeasible`, `AlmostDualInfeasible` | [`LmiError::Unbounded`] |
    /// | `MaxIterations`, `MaxTime`, `NumericalError`, `InsufficientProgress`, ... | [`LmiError::Numerical`] |
    ///
    /// If a strict constraint fails the certificate after `Solved`/`AlmostSolved`,
    /// the problem is re-solved with a larger tightening (see
    /// [`SolverSettings::max_retightenings`]).
    pub fn solve(&self, settings: &SolverSettings) -> Result<Solution, LmiError> {
        self.solve_with(&Clarabel, settings)
    }

    pub(crate) fn solve_with(
        &self,
        backend: &dyn ConicSolver,
        settings: &SolverSettings,
    ) -> Result<Solution, LmiError> {
        let start = Instant::now();
        settings.validate()?;
        self.check_solvable()?;
        let mut tightening = settings.tightening();
        let mut attempt = 0;
        loop {
            let opts = AssemblyOptions { tightening, normalize: settings.normalize, max_margin_radius: None };
            let form = assemble::assemble(self, &opts)?;
            let raw = run(backend, &form, settings)?;
            let sol = self.make_solution(&raw, settings, tightening, start);
            match raw.status {
                SolverStatus::Solved | SolverStatus::AlmostSolved => {
                    if sol.certificate.passed() {
                        return Ok(sol);
                    }
                    let strict_only = sol
                        .certificate
                        .rows
                        .iter()
                        .filter(|r| !r.passed)
                        .all(|r| self.constraints[r.constraint.0].is_strict());
                    if strict_only && attempt < settings.max_retightenings && tightening > 0.0 {
                        attempt += 1;
                        tightening *= 100.0;
                        continue;
                    }
                    return Err(LmiError::NotCertified(Box::new(sol)));
                }
                _ => return Err(self.failure(raw, &form, sol, tightening, settings)),
            }
        }
    }

    /// LMI Lab `feasp`-style **max-margin** solve: add one scalar `t`, impose
    /// every strict constraint as `H_i(x) ⪰ (margin_i + t·s_i)·I` (`s_i` the
    /// block's scale, so `t` is a relative, dimensionless margin), keep the
    /// non-strict constraints as they are, bound the unknowns by
    /// `‖x‖₂ ≤ settings.feasibility_radius`, and maximise `t`. Any objective of
    /// the problem is ignored (but still evaluated in the solution).
    ///
    /// The solution's [`tmin`](Solution::tmin) is `-t*`: **negative means the
    /// strict constraints are strictly feasible** (with their margins), as in
    /// LMI Lab. The result is `Ok` whenever Clarabel solves the auxiliary
    /// problem, feasible or not; [`Solution::is_feasible`] tells whether the
    /// point passes the certificate for the original constraints. Errors as in
    /// [`solve`](Self::solve) otherwise (infeasibility is then due to the
    /// non-strict constraints or the radius), plus
    /// [`LmiError::NoStrictConstraints`].
    pub fn solve_max_margin(&self, settings: &SolverSettings) -> Result<Solution, LmiError> {
        self.solve_max_margin_with(&Clarabel, settings)
    }

    pub(crate) fn solve_max_margin_with(
        &self,
        backend: &dyn ConicSolver,
        settings: &SolverSettings,
    ) -> Result<Solution, LmiError> {
        let start = Instant::now();
        settings.validate()?;
        self.check_solvable()?;
        if !self.constraints.iter().any(|c| c.is_strict()) {
            return Err(LmiError::NoStrictConstraints);
        }
        let opts = AssemblyOptions {
            tightening: 0.0,
            normalize: settings.normalize,
            max_margin_radius: Some(settings.feasibility_radius),
        };
        let form = assemble::assemble(self, &opts)?;
        let raw = run(backend, &form, settings)?;
        let mut sol = self.make_solution(&raw, settings, 0.0, start);
        match raw.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                let t = form.t_index.map(|i| raw.x[i]).unwrap_or(f64::NAN);
                sol.tmin = Some(-t);
                Ok(sol)
            }
            _ => Err(self.failure(raw, &form, sol, 0.0, settings)),
        }
    }

    fn check_solvable(&self) -> Result<(), LmiError> {
        if self.n_unknowns == 0 {
            return Err(LmiError::InvalidInput("the problem has no decision variables".into()));
        }
        Ok(())
    }

    fn make_solution(
        &self,
        raw: &RawSolution,
        settings: &SolverSettings,
        tightening: f64,
        start: Instant,
    ) -> Solution {
        let x: Vec<f64> = raw.x[..self.n_unknowns].to_vec();
        let certificate = Certificate::check(self, &x, settings.nonstrict_tol);
        let objective = match &self.objective {
            Objective::Feasibility => None,
            Objective::Minimize(e) | Objective::Maximize(e) => Some(e.eval(&x)[(0, 0)]),
        };
        Solution {
            status: raw.status,
            iterations: raw.iterations,
            solve_time: raw.solve_time,
            total_time: start.elapsed().as_secs_f64(),
            objective,
            tmin: None,
            tightening,
            certificate,
            x,
            problem: self.id,
        }
    }

    fn failure(
        &self,
        raw: RawSolution,
        form: &assemble::ConicForm,
        sol: Solution,
        tightening: f64,
        settings: &SolverSettings,
    ) -> LmiError {
        match raw.status {
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                let mut report = self.infeasibility_report(&raw, form, tightening);
                report.radius = form.rhs_scale * farkas::certified_radius(form, &raw.z);
                report.conclusive = report.radius >= settings.feasibility_radius;
                LmiError::Infeasible(Box::new(report))
            }
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                LmiError::Unbounded { status: raw.status }
            }
            _ => {
                // The solver stopped without a verdict (NumericalError, InsufficientProgress, an
                // iteration or time limit). Near an infeasible problem its last dual iterate is
                // often a valid Farkas certificate already, with the homogeneous embedding's
                // infeasibility test not yet met: check it independently, exactly like a reported
                // one, and give the verdict only if it proves infeasibility within the radius.
                let radius = form.rhs_scale * farkas::certified_radius(form, &raw.z);
                if radius >= settings.feasibility_radius {
                    let mut report = self.infeasibility_report(&raw, form, tightening);
                    report.radius = radius;
                    report.conclusive = true;
                    LmiError::Infeasible(Box::new(report))
                } else {
                    LmiError::Numerical(Box::new(sol))
                }
            }
        }
    }

    /// Attribute the infeasibility certificate `z` to the constraints.
    ///
    /// An interior-point certificate (`z ∈ K*`, `A'z = 0`, `b'z < 0`) is
    /// "central": it usually also has weight on constraints that take no part
    /// in the contradiction. Constraints that share no unknowns fall apart into
    /// independent groups, and each group satisfies `A'z = 0` on its own; a
    /// group with `b'z ≥ 0` contributes nothing to `b'z < 0` and is dropped
    /// from the certificate (what remains is still a valid certificate).
    fn infeasibility_report(
        &self,
        raw: &RawSolution,
        form: &assemble::ConicForm,
        tightening: f64,
    ) -> InfeasibilityReport {
        // Union-find of the cone blocks over shared unknowns.
        let nb = form.blocks.len();
        let mut parent: Vec<usize> = (0..nb).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        let mut owner_of_unknown: Vec<Option<usize>> = vec![None; self.n_unknowns];
        for (bi, b) in form.blocks.iter().enumerate() {
            let unknowns: Vec<usize> = match b.constraint {
                Some(ci) => self.constraints[ci].unknowns(),
                None => (0..self.n_unknowns).collect(),
            };
            for k in unknowns {
                match owner_of_unknown[k] {
                    None => owner_of_unknown[k] = Some(bi),
                    Some(other) => {
                        let (ra, rb) = (root(&mut parent, bi), root(&mut parent, other));
                        parent[ra] = rb;
                    }
                }
            }
        }
        let mut group_bz = vec![0.0; nb];
        for (bi, b) in form.blocks.iter().enumerate() {
            let bz: f64 = b.range.clone().map(|r| form.b[r] * raw.z[r]).sum();
            let g = root(&mut parent, bi);
            group_bz[g] += bz;
        }
        let any_negative = group_bz.iter().any(|v| *v < 0.0);
        let keep: Vec<bool> =
            (0..nb).map(|bi| !any_negative || group_bz[root(&mut parent, bi)] < 0.0).collect();
        let part = |bi: usize| -> f64 {
            if keep[bi] { raw.z[form.blocks[bi].range.clone()].iter().map(|v| v * v).sum() } else { 0.0 }
        };
        let total: f64 = (0..nb).map(part).sum();
        let mut blocks: Vec<BlockShare> = form
            .blocks
            .iter()
            .enumerate()
            .map(|(bi, b)| {
                let part = part(bi);
                let (name, constraint) = match b.constraint {
                    Some(i) => (self.constraints[i].name.clone(), Some(ConstraintId(i))),
                    None => ("norm bound (feasibility radius)".to_string(), None),
                };
                BlockShare { name, constraint, share: if total > 0.0 { part / total } else { 0.0 } }
            })
            .collect();
        blocks.sort_by(|a, b| b.share.total_cmp(&a.share));
        InfeasibilityReport {
            status: raw.status,
            blocks,
            tightening,
            iterations: raw.iterations,
            radius: 0.0,
            conclusive: false,
        }
    }
}

#[cfg(test)]
mod tests {
    //! The outcome mapping, with a fake backend that returns whatever it is told.
    use super::*;
    use std::cell::Cell;

    struct Fake {
        status: SolverStatus,
        x: Vec<f64>,
        calls: Cell<u32>,
    }

    impl ConicSolver for Fake {
        fn solve(
            &self,
            form: &assemble::ConicForm,
            _settings: &SolverSettings,
        ) -> Result<RawSolution, LmiError> {
            self.calls.set(self.calls.get() + 1);
            let mut x: Vec<f64> = self.x.iter().map(|v| v / form.rhs_scale).collect();
            x.resize(form.q.len(), 0.0);
            Ok(RawSolution {
                x,
                z: vec![0.0; form.b.len()],
                status: self.status,
                iterations: 1,
                solve_time: 0.0,
            })
        }
    }

    fn fake(status: SolverStatus, x: Vec<f64>) -> Fake {
        Fake { status, x, calls: Cell::new(0) }
    }

    /// X ≻ 0.5·I for a 2×2 X (unknowns x00, x01, x11).
    fn problem() -> Problem {
        let mut p = Problem::new();
        let x = p.symmetric("X", 2);
        p.gt(x, 0.5).unwrap().name("X > 0.5 I");
        p
    }

    #[test]
    fn problems_and_solutions_can_cross_threads() {
        fn send_sync<T: Send + Sync>() {}
        send_sync::<Problem>();
        send_sync::<Solution>();
        send_sync::<LmiError>();
        send_sync::<Expr>();
    }

    #[test]
    fn clones_share_variables() {
        let mut base = Problem::new();
        let x = base.symmetric("X", 2);
        base.gt(x, 0.5).unwrap();
        let mut p = base.clone();
        p.lt2(x, Expr::identity(2), 0.0).unwrap().name("X < I");
        assert_eq!(base.num_constraints(), 1);
        assert_eq!(p.num_constraints(), 2);
        assert_eq!(p.var_name(&x), Some("X"));
    }

    #[test]
    fn a_solved_claim_with_a_bad_point_is_not_certified() {
        let p = problem();
        let backend = fake(SolverStatus::Solved, vec![0.4, 0.0, 1.0]);
        let err = p.solve_with(&backend, &SolverSettings::default()).unwrap_err();
        let LmiError::NotCertified(sol) = &err else {
            panic!("expected NotCertified, got {err}");
        };
        assert!(!sol.is_feasible());
        assert!((sol.certificate.rows[0].value - 0.4).abs() < 1e-12);
        assert!(err.to_string().contains("X > 0.5 I"));
        // Re-tightened twice before giving up.
        assert_eq!(backend.calls.get(), 3);
    }

    #[test]
    fn almost_solved_counts_only_with_a_passing_certificate() {
        let p = problem();
        let good = fake(SolverStatus::AlmostSolved, vec![0.6, 0.05, 0.7]);
        let sol = p.solve_with(&good, &SolverSettings::default()).unwrap();
        assert!(sol.is_feasible());
        assert_eq!(sol.status, SolverStatus::AlmostSolved);
        let bad = fake(SolverStatus::AlmostSolved, vec![0.5, 0.0, 0.7]);
        // λ_min = 0.5 exactly: the strict margin is not met.
        assert!(matches!(p.solve_with(&bad, &SolverSettings::default()), Err(LmiError::NotCertified(_))));
    }

    #[test]
    fn solver_failures_map_to_errors() {
        let p = problem();
        for (status, check) in [
            (SolverStatus::PrimalInfeasible, "infeasible"),
            (SolverStatus::AlmostPrimalInfeasible, "infeasible"),
            (SolverStatus::DualInfeasible, "unbounded"),
            (SolverStatus::AlmostDualInfeasible, "unbounded"),
            (SolverStatus::MaxIterations, "numerical"),
            (SolverStatus::MaxTime, "numerical"),
            (SolverStatus::NumericalError, "numerical"),
            (SolverStatus::InsufficientProgress, "numerical"),
        ] {
            // Even with a point that would pass the certificate.
            let backend = fake(status, vec![1.0, 0.0, 1.0]);
            let err = p.solve_with(&backend, &SolverSettings::default()).unwrap_err();
            let got = match err {
                LmiError::Infeasible(_) => "infeasible",
                LmiError::Unbounded { .. } => "unbounded",
                LmiError::Numerical(_) => "numerical",
                ref e => panic!("{status:?}: unexpected {e}"),
            };
            assert_eq!(got, check, "{status:?}");
        }
    }
}
