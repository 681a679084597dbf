//! The independent check of an FTB certificate, in plain `f64`: every condition (39)-(45) (and the
//! optional gain bound and stability conditions) is rebuilt from `Q1`, `Q2`, the lambdas and the
//! gains `K_j`, using `K_j X` in place of the solver's `L_j`, and its smallest eigenvalue is
//! computed with a symmetric eigen-decomposition. Nothing here comes from the LMI layer, so a
//! design is accepted only when two independent computations agree.
//!
//! Every condition is written as `F > 0` (a "< 0" condition `Theta < 0` as `F = -Theta`); its
//! margin is `lambda_min(F)`. A strict condition passes when its margin exceeds the rounding error
//! of forming and decomposing `F`, bounded by `1e-12` times the sum of the Frobenius norms of the
//! terms that make it up (about 4500 machine epsilons). LMI Lab's `tmin` is the negated smallest
//! margin: negative means strictly feasible.

use super::spec::{FtbSpec, Hinf, PoleRegion, Scheduling, Stability};
use nalgebra::{DMatrix, SymmetricEigen};
use serde::{Deserialize, Serialize};

/// Relative rounding allowance of a strict condition (see the module docs).
pub(crate) const ROUNDING_REL: f64 = 1e-12;

/// One vertex of the plant: `x_dot = A x + B u + G w`, with `A` n x n, `B` n x m, `G` n x l.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantVertex {
    /// System matrix.
    pub a: DMatrix<f64>,
    /// Input matrix.
    pub b: DMatrix<f64>,
    /// Disturbance matrix.
    pub g: DMatrix<f64>,
}

impl PlantVertex {
    /// From a vertex of an LPV polytope.
    pub(crate) fn from_vertex(v: &crate::lpv::Vertex) -> Self {
        PlantVertex {
            a: DMatrix::from_fn(4, 4, |i, j| v.a[(i, j)]),
            b: DMatrix::from_fn(4, 2, |i, j| v.b[(i, j)]),
            g: DMatrix::from_fn(4, 2, |i, j| v.g[(i, j)]),
        }
    }
}

/// The certificate's unknowns (other than the gains).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CertificateValues {
    /// Q1 (n x n): `X = R^{-1/2} Q1 R^{-1/2}`, `V = x' X^{-1} x`.
    pub q1: DMatrix<f64>,
    /// Q2 (l x l): the disturbance weight, `V_dot < alpha V + w' Q2^{-1} w`.
    pub q2: DMatrix<f64>,
    /// lambda_1 of (39), (41).
    pub lambda1: f64,
    /// lambda_2 of (40), (41).
    pub lambda2: f64,
    /// lambda_3 of (40) (unused by (41)).
    pub lambda3: f64,
}

/// One checked condition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConditionCheck {
    /// Human name, e.g. `(42) Theta_12 + Theta_21 < 0`.
    pub name: String,
    /// Which group: `39`, `40`, `41`, `42`, `43`, `gain-bound`, `stability`.
    pub group: String,
    /// `lambda_min(F)` of the condition written `F > 0`; for the gain bound
    /// `gain_bound - ||K_j||_2`.
    pub margin: f64,
    /// The rounding allowance the margin must exceed.
    pub tolerance: f64,
    /// Whether the condition holds.
    pub passed: bool,
}

/// The result of an independent check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verification {
    /// Every condition.
    pub checks: Vec<ConditionCheck>,
    /// The smallest margin over the FTB conditions (39)-(43).
    pub min_margin: f64,
    /// LMI Lab's `tmin`: minus the smallest margin over all checked LMIs (negative: strictly feasible).
    pub tmin: f64,
    /// Whether every condition holds.
    pub passed: bool,
    /// The smallest c2 that (41) admits with these lambdas: `sqrt(e^{alpha T} (c1^2/lambda1 + d^2/lambda2))`.
    pub c2_lmi: f64,
    /// The bound the Lyapunov certificate proves directly (valid when (42)-(43) hold):
    /// `x'Rx <= lambda_max(Q1) e^{alpha T} (c1^2/lambda_min(Q1) + d^2/lambda_min(Q2))`, square root.
    pub c2_lyapunov: f64,
}

impl Verification {
    /// The names of the failing conditions.
    pub fn failing(&self) -> Vec<&str> {
        self.checks.iter().filter(|c| !c.passed).map(|c| c.name.as_str()).collect()
    }
}

/// `R^{-1/2}` of a symmetric positive definite R, by eigen-decomposition.
pub(crate) fn inv_sqrt(r: &DMatrix<f64>) -> DMatrix<f64> {
    let e = SymmetricEigen::new((r + r.transpose()) * 0.5);
    let d = DMatrix::from_diagonal(&e.eigenvalues.map(|v| 1.0 / v.sqrt()));
    let m = &e.eigenvectors * d * e.eigenvectors.transpose();
    (&m + m.transpose()) * 0.5
}

/// `X = R^{-1/2} Q1 R^{-1/2}`.
pub(crate) fn x_from_q1(q1: &DMatrix<f64>, r: &DMatrix<f64>) -> DMatrix<f64> {
    let s = inv_sqrt(r);
    let x = &s * q1 * &s;
    (&x + x.transpose()) * 0.5
}

/// Smallest and largest eigenvalue of a symmetric matrix (symmetrised first).
pub(crate) fn eig_range(m: &DMatrix<f64>) -> (f64, f64) {
    let e = SymmetricEigen::new((m + m.transpose()) * 0.5).eigenvalues;
    (e.min(), e.max())
}

fn frob(m: &DMatrix<f64>) -> f64 {
    m.norm()
}

/// Builds `F` symmetric and checks `F > 0`.
fn check(name: String, group: &str, f: DMatrix<f64>, scale: f64) -> ConditionCheck {
    let (min, _) = eig_range(&f);
    let tolerance = ROUNDING_REL * scale.max(f64::MIN_POSITIVE);
    ConditionCheck { name, group: group.into(), margin: min, tolerance, passed: min > tolerance }
}

/// The (1,1) block pieces of `Theta_ij` with `L_j = K_j X`: returns `(A_i X + B_i K_j X, scale)`.
fn ax_bl(v: &PlantVertex, k: &DMatrix<f64>, x: &DMatrix<f64>) -> (DMatrix<f64>, f64) {
    let ax = &v.a * x;
    let bl = &v.b * (k * x);
    let scale = frob(&ax) + frob(&bl);
    (ax + bl, scale)
}

/// `Theta_ij` of eq 44 with `L_j = K_j X`, and its term scale.
pub(crate) fn theta(
    v: &PlantVertex,
    k: &DMatrix<f64>,
    x: &DMatrix<f64>,
    q2: &DMatrix<f64>,
    alpha: f64,
) -> (DMatrix<f64>, f64) {
    let n = x.nrows();
    let l = q2.nrows();
    let (p, s1) = ax_bl(v, k, x);
    let m = &p + p.transpose() - x * alpha;
    let gq = &v.g * q2;
    let mut t = DMatrix::zeros(n + l, n + l);
    t.view_mut((0, 0), (n, n)).copy_from(&m);
    t.view_mut((0, n), (n, l)).copy_from(&gq);
    t.view_mut((n, 0), (l, n)).copy_from(&gq.transpose());
    t.view_mut((n, n), (l, l)).copy_from(&(-q2));
    let scale = 2.0 * s1 + alpha * frob(x) + 2.0 * frob(&gq) + frob(q2);
    (t, scale)
}

/// `A_i X + B_i K_j X + (.)' + 2 beta X` of the stability option, and its term scale.
pub(crate) fn psi(v: &PlantVertex, k: &DMatrix<f64>, x: &DMatrix<f64>, beta: f64) -> (DMatrix<f64>, f64) {
    let (p, s1) = ax_bl(v, k, x);
    (&p + p.transpose() + x * (2.0 * beta), 2.0 * s1 + 2.0 * beta * frob(x))
}

/// The disk block `[-r X, Phi; Phi', -r X]` (|lambda| < r) with `Phi = A_i X + B_i K_j X`.
pub(crate) fn disk(v: &PlantVertex, k: &DMatrix<f64>, x: &DMatrix<f64>, r: f64) -> (DMatrix<f64>, f64) {
    let n = x.nrows();
    let (ph, s1) = ax_bl(v, k, x);
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(&(x * -r));
    m.view_mut((0, n), (n, n)).copy_from(&ph);
    m.view_mut((n, 0), (n, n)).copy_from(&ph.transpose());
    m.view_mut((n, n), (n, n)).copy_from(&(x * -r));
    (m, 2.0 * s1 + 2.0 * r * frob(x))
}

/// The conic-sector block (damping >= zeta):
/// `[sin t He(Phi), cos t (Phi - Phi'); cos t (Phi' - Phi), sin t He(Phi)]`, `cos t = zeta`.
pub(crate) fn cone(v: &PlantVertex, k: &DMatrix<f64>, x: &DMatrix<f64>, zeta: f64) -> (DMatrix<f64>, f64) {
    let n = x.nrows();
    let (ph, s1) = ax_bl(v, k, x);
    let (sn, cs) = ((1.0 - zeta * zeta).sqrt(), zeta);
    let he = (&ph + ph.transpose()) * sn;
    let sk = (&ph - ph.transpose()) * cs;
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(&he);
    m.view_mut((0, n), (n, n)).copy_from(&sk);
    m.view_mut((n, 0), (n, n)).copy_from(&sk.transpose());
    m.view_mut((n, n), (n, n)).copy_from(&he);
    (m, 4.0 * s1)
}

/// The bounded-real-lemma block `[He(Phi), G, X C'; G', -gamma I, 0; C X, 0, -gamma I]`.
pub(crate) fn brl(
    v: &PlantVertex,
    k: &DMatrix<f64>,
    x: &DMatrix<f64>,
    c: &DMatrix<f64>,
    gamma: f64,
) -> (DMatrix<f64>, f64) {
    let n = x.nrows();
    let l = v.g.ncols();
    let pz = c.nrows();
    let (ph, s1) = ax_bl(v, k, x);
    let xc = x * c.transpose();
    let mut m = DMatrix::zeros(n + l + pz, n + l + pz);
    m.view_mut((0, 0), (n, n)).copy_from(&(&ph + ph.transpose()));
    m.view_mut((0, n), (n, l)).copy_from(&v.g);
    m.view_mut((n, 0), (l, n)).copy_from(&v.g.transpose());
    m.view_mut((0, n + l), (n, pz)).copy_from(&xc);
    m.view_mut((n + l, 0), (pz, n)).copy_from(&xc.transpose());
    for d in 0..l + pz {
        m[(n + d, n + d)] = -gamma;
    }
    (m, 2.0 * s1 + 2.0 * frob(&v.g) + 2.0 * frob(&xc) + gamma * ((l + pz) as f64).sqrt())
}

/// The pairs (i, j) the relaxation needs: for [`Scheduling::Exact`] the diagonal (i, i) and the
/// symmetric sums (i < j); for [`Scheduling::Paper`] every ordered pair. Returns
/// `(i, j, symmetric_sum)`.
pub(crate) fn relaxation_pairs(n: usize, scheduling: Scheduling) -> Vec<(usize, usize, bool)> {
    let mut out = Vec::new();
    for i in 0..n {
        match scheduling {
            Scheduling::Exact => {
                out.push((i, i, false));
                for j in i + 1..n {
                    out.push((i, j, true));
                }
            }
            Scheduling::Paper => {
                for j in 0..n {
                    out.push((i, j, false));
                }
            }
        }
    }
    out
}

/// The name of a relaxation condition, 1-based like the paper.
pub(crate) fn pair_name(symbol: &str, i: usize, j: usize, sum: bool) -> String {
    if sum {
        format!("{symbol}_{}{} + {symbol}_{}{} < 0", i + 1, j + 1, j + 1, i + 1)
    } else {
        format!("{symbol}_{}{} < 0", i + 1, j + 1)
    }
}

/// The group of a relaxation condition: `43` for a diagonal one, `42` otherwise.
pub(crate) fn pair_group(i: usize, j: usize) -> &'static str {
    if i == j { "43" } else { "42" }
}

/// The matrix of (41).
pub(crate) fn m41(spec: &FtbSpec, c2: f64, lambda1: f64, lambda2: f64) -> DMatrix<f64> {
    let e = (-spec.alpha * spec.t).exp();
    DMatrix::from_row_slice(
        3,
        3,
        &[c2 * c2 * e, spec.c1, spec.d, spec.c1, lambda1, 0.0, spec.d, 0.0, lambda2],
    )
}

/// Everything the independent check needs.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CheckInput<'a> {
    /// The vertices.
    pub vertices: &'a [PlantVertex],
    /// The FTB specification (its alpha is used).
    pub spec: &'a FtbSpec,
    /// The c2 that (41) is checked with (the spec's, or the optimised one in `min-c2` mode).
    pub c2: f64,
    /// The scheduling rule (decides the pairs).
    pub scheduling: Scheduling,
    /// One gain per vertex.
    pub gains: &'a [DMatrix<f64>],
    /// The certificate.
    pub cert: &'a CertificateValues,
    /// The gain bound to check, if any.
    pub gain_bound: Option<f64>,
    /// The stability condition to check, if any.
    pub stability: Option<Stability>,
    /// The pole region to check, if any.
    pub pole_region: Option<PoleRegion>,
    /// The H-infinity condition and its gamma, if any.
    pub hinf: Option<(&'a Hinf, f64)>,
}

/// Rebuilds and checks every condition; see the module docs.
///
/// Panics if the shapes are inconsistent (callers build them; the design-file loader checks
/// shapes first).
pub(crate) fn recheck(input: &CheckInput) -> Verification {
    let CheckInput { vertices, spec, c2, scheduling, gains, cert, gain_bound, stability, pole_region, hinf } =
        *input;
    assert_eq!(vertices.len(), gains.len(), "one gain per vertex");
    let n = cert.q1.nrows();
    let l = cert.q2.nrows();
    let x = x_from_q1(&cert.q1, &spec.r);
    let mut checks = Vec::new();
    let eye_n = DMatrix::<f64>::identity(n, n);
    let eye_l = DMatrix::<f64>::identity(l, l);
    let (q1n, q2n) = (frob(&cert.q1), frob(&cert.q2));
    checks.push(check(
        "(39) Q1 > lambda1 I".into(),
        "39",
        &cert.q1 - &eye_n * cert.lambda1,
        q1n + cert.lambda1.abs() * (n as f64).sqrt(),
    ));
    checks.push(check("(39) Q1 < I".into(), "39", &eye_n - &cert.q1, q1n + (n as f64).sqrt()));
    checks.push(check(
        "(40) Q2 > lambda2 I".into(),
        "40",
        &cert.q2 - &eye_l * cert.lambda2,
        q2n + cert.lambda2.abs() * (l as f64).sqrt(),
    ));
    checks.push(check(
        "(40) Q2 < lambda3 I".into(),
        "40",
        &eye_l * cert.lambda3 - &cert.q2,
        q2n + cert.lambda3.abs() * (l as f64).sqrt(),
    ));
    let m = m41(spec, c2, cert.lambda1, cert.lambda2);
    let s41 = frob(&m);
    checks.push(check(
        "(41) [c2^2 e^(-alpha T), c1, d; c1, lambda1, 0; d, 0, lambda2] > 0".into(),
        "41",
        m,
        s41,
    ));

    let thetas = |i: usize, j: usize| theta(&vertices[i], &gains[j], &x, &cert.q2, spec.alpha);
    for (i, j, sum) in relaxation_pairs(vertices.len(), scheduling) {
        let (mut t, mut s) = thetas(i, j);
        if sum {
            let (t2, s2) = thetas(j, i);
            t += t2;
            s += s2;
        }
        let group = pair_group(i, j);
        checks.push(check(format!("({group}) {}", pair_name("Theta", i, j, sum)), group, -t, s));
    }
    let ftb_count = checks.len();
    if let Some(st) = stability {
        for (i, j, sum) in relaxation_pairs(vertices.len(), scheduling) {
            let (mut p, mut s) = psi(&vertices[i], &gains[j], &x, st.decay_rate);
            if sum {
                let (p2, s2) = psi(&vertices[j], &gains[i], &x, st.decay_rate);
                p += p2;
                s += s2;
            }
            checks.push(check(format!("(stability) {}", pair_name("Psi", i, j, sum)), "stability", -p, s));
        }
    }
    let mut relaxed_check = |f: &dyn Fn(usize, usize) -> (DMatrix<f64>, f64), symbol: &str, group: &str| {
        for (i, j, sum) in relaxation_pairs(vertices.len(), scheduling) {
            let (mut m, mut s) = f(i, j);
            if sum {
                let (m2, s2) = f(j, i);
                m += m2;
                s += s2;
            }
            checks.push(check(format!("({group}) {}", pair_name(symbol, i, j, sum)), group, -m, s));
        }
    };
    if let Some(r) = pole_region.and_then(|p| p.radius()) {
        relaxed_check(&|i, j| disk(&vertices[i], &gains[j], &x, r), "D", "pole region");
    }
    if let Some(z) = pole_region.and_then(|p| p.min_damping) {
        relaxed_check(&|i, j| cone(&vertices[i], &gains[j], &x, z), "C", "pole region");
    }
    if let Some((h, gamma)) = hinf {
        let c = h.c(x.nrows());
        relaxed_check(&|i, j| brl(&vertices[i], &gains[j], &x, &c, gamma), "H", "hinf");
    }
    if let Some(kb) = gain_bound {
        for (j, k) in gains.iter().enumerate() {
            let norm = k.clone().svd(false, false).singular_values.max();
            let margin = kb - norm;
            let tolerance = 1e-9 * kb;
            checks.push(ConditionCheck {
                name: format!("(gain bound) ||K_{}||_2 <= {kb}", j + 1),
                group: "gain-bound".into(),
                margin,
                tolerance: -tolerance,
                passed: margin >= -tolerance,
            });
        }
    }
    let min_margin = checks[..ftb_count].iter().map(|c| c.margin).fold(f64::INFINITY, f64::min);
    let tmin =
        -checks.iter().filter(|c| c.group != "gain-bound").map(|c| c.margin).fold(f64::INFINITY, f64::min);
    let passed = checks.iter().all(|c| c.passed);
    let e = (spec.alpha * spec.t).exp();
    let c2_lmi = (e * (spec.c1 * spec.c1 / cert.lambda1 + spec.d * spec.d / cert.lambda2)).sqrt();
    let (q1_min, q1_max) = eig_range(&cert.q1);
    let (q2_min, _) = eig_range(&cert.q2);
    let c2_lyapunov = (q1_max * e * (spec.c1 * spec.c1 / q1_min + spec.d * spec.d / q2_min)).sqrt();
    Verification { checks, min_margin, tmin, passed, c2_lmi, c2_lyapunov }
}
