//! End to end: Clarabel's SDP path, with no system BLAS/LAPACK, running on this crate's
//! symbols. PSD cones of size 4 and above are used, since Clarabel handles 3x3 and smaller
//! without BLAS. If the symbols were missing the test binary would not even link.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT::*};
// Links the Fortran-ABI symbols into this binary.
use gimbal_blas as _;

/// Column-major `n x n` matrix `Q diag(lambda) Q^T`, with `Q = I - 2 v v^T / v^T v` a
/// Householder reflection, so the spectrum is exactly `lambda`; also returns `Q e_0`, the
/// eigenvector of `lambda[0]`.
fn with_spectrum(lambda: &[f64], v: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = lambda.len();
    let vv: f64 = v.iter().map(|x| x * x).sum();
    let q = |i: usize, j: usize| f64::from(u8::from(i == j)) - 2.0 * v[i] * v[j] / vv;
    let mut c = vec![0.0; n * n];
    for j in 0..n {
        for i in 0..n {
            c[i + j * n] = (0..n).map(|k| q(i, k) * lambda[k] * q(j, k)).sum();
        }
    }
    (c, (0..n).map(|i| q(i, 0)).collect())
}

/// Position of `X(i, j)`, `i <= j`, in Clarabel's PSD-triangle vector (upper triangle,
/// column by column; off-diagonal entries scaled by sqrt(2)).
fn svec_index(i: usize, j: usize) -> usize {
    j * (j + 1) / 2 + i
}

struct Outcome {
    status: SolverStatus,
    objective: f64,
    /// The optimal `X` of each block, column-major.
    blocks: Vec<Vec<f64>>,
}

/// Solves `min sum_b trace(C_b X_b)` s.t. `X_b` PSD and `trace(X_b) = 1` for every block.
/// The optimum is `sum_b lambda_min(C_b)`, attained at `X_b = u_b u_b^T`.
fn min_trace(blocks: &[(usize, Vec<f64>)]) -> Outcome {
    let sizes: Vec<usize> = blocks.iter().map(|(n, _)| n * (n + 1) / 2).collect();
    let nvar: usize = sizes.iter().sum();
    let nb = blocks.len();
    let mut q = Vec::with_capacity(nvar);
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    let mut offset = 0;
    for (b, (n, c)) in blocks.iter().enumerate() {
        for j in 0..*n {
            for i in 0..=j {
                let k = offset + svec_index(i, j);
                // trace(C X) = sum_i C_ii X_ii + sum_{i<j} sqrt(2) C_ij x_ij
                q.push(if i == j { c[i + j * n] } else { 2f64.sqrt() * c[i + j * n] });
                if i == j {
                    // Row b of the zero cone: trace(X_b) = 1.
                    rows.push(b);
                    cols.push(k);
                    vals.push(1.0);
                }
                // PSD cone rows: -x + s = 0, i.e. s = x in the PSD triangle cone.
                rows.push(nb + k);
                cols.push(k);
                vals.push(-1.0);
            }
        }
        offset += sizes[b];
    }
    let p = CscMatrix::zeros((nvar, nvar));
    let a = CscMatrix::new_from_triplets(nb + nvar, nvar, rows, cols, vals);
    let mut rhs = vec![1.0; nb];
    rhs.extend(std::iter::repeat_n(0.0, nvar));
    let mut cones = vec![ZeroConeT(nb)];
    cones.extend(blocks.iter().map(|(n, _)| PSDTriangleConeT(*n)));
    let settings = DefaultSettings { verbose: false, ..DefaultSettings::default() };
    let mut solver = DefaultSolver::new(&p, &q, &a, &rhs, &cones, settings).unwrap();
    solver.solve();
    let x = &solver.solution.x;
    let mut out = Vec::new();
    let mut offset = 0;
    for (b, (n, _)) in blocks.iter().enumerate() {
        let mut m = vec![0.0; n * n];
        for j in 0..*n {
            for i in 0..=j {
                let v = x[offset + svec_index(i, j)];
                let v = if i == j { v } else { v / 2f64.sqrt() };
                m[i + j * n] = v;
                m[j + i * n] = v;
            }
        }
        out.push(m);
        offset += sizes[b];
    }
    Outcome { status: solver.solution.status, objective: solver.solution.obj_val, blocks: out }
}

#[test]
fn minimum_eigenvalue_of_a_5x5_matrix() {
    let lambda = [-1.5, 0.25, 1.0, 2.0, 3.5];
    let (c, u) = with_spectrum(&lambda, &[1.0, 2.0, -1.0, 3.0, 1.0]);
    let out = min_trace(&[(5, c)]);
    assert_eq!(out.status, SolverStatus::Solved);
    assert!((out.objective - (-1.5)).abs() <= 1e-7, "objective {}", out.objective);
    // The minimiser is unique (simple smallest eigenvalue): X = u u^T.
    let x = &out.blocks[0];
    for j in 0..5 {
        for i in 0..5 {
            assert!((x[i + j * 5] - u[i] * u[j]).abs() <= 1e-5, "X({i},{j})");
        }
    }
}

#[test]
fn two_psd_blocks_of_sizes_4_and_7() {
    let l1 = [0.5, 0.75, 2.0, 4.0];
    let l2 = [-3.25, -1.0, 0.0, 0.0, 1.0, 2.5, 6.0];
    let (c1, _) = with_spectrum(&l1, &[2.0, -1.0, 1.0, 1.0]);
    let (c2, _) = with_spectrum(&l2, &[1.0, 1.0, -2.0, 0.5, 3.0, -1.0, 1.0]);
    let out = min_trace(&[(4, c1), (7, c2)]);
    assert_eq!(out.status, SolverStatus::Solved);
    assert!((out.objective - (0.5 - 3.25)).abs() <= 1e-7, "objective {}", out.objective);
}

#[test]
fn maximum_eigenvalue_via_negated_cost() {
    // max trace(C X) = lambda_max(C): minimise trace(-C X).
    let lambda = [-2.0, -0.5, 0.125, 1.0, 1.0, 3.0];
    let (c, _) = with_spectrum(&lambda, &[1.0, -1.0, 2.0, 0.0, 1.0, 1.0]);
    let neg: Vec<f64> = c.iter().map(|x| -x).collect();
    let out = min_trace(&[(6, neg)]);
    assert_eq!(out.status, SolverStatus::Solved);
    assert!((out.objective - (-3.0)).abs() <= 1e-7, "objective {}", out.objective);
}
