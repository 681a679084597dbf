//! The LAPACK routines (dpotrf, dpotrs, dsyevr, dgesdd, dgesvd) against naive references,
//! through the exported Fortran-ABI functions.

// Index loops mirror the textbook formulas of the references; keep them.
#![allow(clippy::needless_range_loop)]

use crate::common::{
    Mat, Rng, assert_close, jacobi_eigenvalues, matmul, naive_cholesky, random_orthogonal, random_spd,
    random_symmetric, reference_singular_values, same_bits,
};
use core::ffi::c_char;
use gimbal_blas::{dgesdd_, dgesvd_, dpotrf_, dpotrs_, dsyevr_, take_last_error};

const TOL: f64 = 1e-12;

fn ch(c: u8) -> c_char {
    c as c_char
}

fn potrf(uplo: u8, n: i32, a: &mut Mat, lda: i32) -> i32 {
    let mut info = 12345;
    unsafe { dpotrf_(&ch(uplo), &n, a.data.as_mut_ptr(), &lda, &mut info) };
    info
}

fn potrs(uplo: u8, n: i32, nrhs: i32, a: &Mat, lda: i32, b: &mut Mat, ldb: i32) -> i32 {
    let mut info = 12345;
    unsafe { dpotrs_(&ch(uplo), &n, &nrhs, a.data.as_ptr(), &lda, b.data.as_mut_ptr(), &ldb, &mut info) };
    info
}

/// Copy of the `upper`/lower triangle of `a`, with the other strict triangle set by `other`.
fn triangle_of(a: &Mat, upper: bool, pad: usize, other: impl Fn(usize, usize) -> f64) -> Mat {
    Mat::from_fn(a.rows, a.cols, pad, |i, j| {
        if (upper && i <= j) || (!upper && i >= j) { a.get(i, j) } else { other(i, j) }
    })
}

fn sentinel(i: usize, j: usize) -> f64 {
    -777.25 - (10 * i + j) as f64
}

// ---------------------------------------------------------------- dpotrf / dpotrs

#[test]
fn dpotrf_matches_reference_and_keeps_other_triangle() {
    let mut rng = Rng::new(11);
    for up in [b'U', b'L'] {
        let upper = up == b'U';
        for n in 0..=10 {
            for _ in 0..3 {
                let spd = random_spd(&mut rng, n, 0);
                let pad = rng.int(0, 3);
                let mut a = triangle_of(&spd, upper, pad, sentinel);
                let lda = a.ld();
                assert_eq!(potrf(rng.case(up), n as i32, &mut a, lda), 0);
                let l = naive_cholesky(&spd).unwrap();
                let scale = spd.amax().sqrt();
                for j in 0..n {
                    for i in 0..n {
                        if (upper && i <= j) || (!upper && i >= j) {
                            let want = if upper { l.get(j, i) } else { l.get(i, j) };
                            assert_close(a.get(i, j) / scale, want / scale, TOL, "dpotrf");
                        } else {
                            assert_eq!(a.get(i, j), sentinel(i, j), "dpotrf touched ({i},{j})");
                        }
                    }
                }
                assert!(a.padding_untouched());
            }
        }
    }
}

#[test]
fn dpotrf_reports_the_first_non_positive_pivot() {
    let mut rng = Rng::new(12);
    for up in [b'U', b'L'] {
        let upper = up == b'U';
        for n in 1..=10 {
            for p in 1..=n {
                for bad in [0.0, -1.0, f64::NAN] {
                    let mut spd = random_spd(&mut rng, n, 0);
                    spd.set(p - 1, p - 1, bad);
                    let mut a = triangle_of(&spd, upper, 1, sentinel);
                    let lda = a.ld();
                    assert_eq!(potrf(up, n as i32, &mut a, lda), p as i32, "n={n} p={p}");
                    for j in 0..n {
                        for i in 0..n {
                            if (upper && i > j) || (!upper && i < j) {
                                assert_eq!(a.get(i, j), sentinel(i, j));
                            }
                        }
                    }
                }
            }
        }
    }
    let mut zero = Mat::filled(4, 4, 0, 0.0);
    assert_eq!(potrf(b'L', 4, &mut zero, 4), 1);
}

#[test]
fn dpotrf_rejects_bad_arguments() {
    for (up, n, lda, code) in [(b'X', 2, 2, -1), (b'U', -1, 1, -2), (b'L', 3, 2, -4)] {
        let mut a = Mat::filled(3, 3, 0, 5.0);
        assert_eq!(potrf(up, n, &mut a, lda), code);
        assert_eq!(take_last_error(), Some(("DPOTRF", -code)));
        assert!(a.data.iter().all(|&x| x == 5.0));
    }
    let mut a = Mat::filled(1, 1, 0, 5.0);
    assert_eq!(potrf(b'U', 0, &mut a, 1), 0);
    assert_eq!(take_last_error(), None);
}

/// Solves `A X = B` with the naive Cholesky factor.
fn reference_solve(a: &Mat, b: &Mat) -> Mat {
    let l = naive_cholesky(a).unwrap();
    let n = a.rows;
    let mut x = Mat::from_fn(n, b.cols, 0, |i, j| b.get(i, j));
    for c in 0..b.cols {
        for i in 0..n {
            let s: f64 = (0..i).map(|p| l.get(i, p) * x.get(p, c)).sum();
            x.set(i, c, (x.get(i, c) - s) / l.get(i, i));
        }
        for i in (0..n).rev() {
            let s: f64 = (i + 1..n).map(|p| l.get(p, i) * x.get(p, c)).sum();
            x.set(i, c, (x.get(i, c) - s) / l.get(i, i));
        }
    }
    x
}

#[test]
fn dpotrs_matches_reference() {
    let mut rng = Rng::new(13);
    for up in [b'U', b'L'] {
        let upper = up == b'U';
        for n in 0..=10 {
            for nrhs in 0..=4 {
                let spd = random_spd(&mut rng, n, 0);
                let mut f = triangle_of(&spd, upper, rng.int(0, 2), |_, _| 0.0);
                let ldf = f.ld();
                assert_eq!(potrf(up, n as i32, &mut f, ldf), 0);
                // dpotrs must read only the factor's triangle: poison the other one.
                let f = triangle_of(&f, upper, 0, |_, _| f64::NAN);
                let b = Mat::random_padded(&mut rng, n, nrhs, 3);
                let mut x = b.clone();
                let ldx = x.ld();
                let code = potrs(rng.case(up), n as i32, nrhs as i32, &f, f.ld(), &mut x, ldx);
                assert_eq!(code, 0);
                let want = reference_solve(&spd, &b);
                for j in 0..nrhs {
                    for i in 0..n {
                        assert_close(x.get(i, j), want.get(i, j), TOL, "dpotrs");
                    }
                }
                assert!(x.padding_untouched());
            }
        }
    }
}

#[test]
fn dpotrs_rejects_bad_arguments() {
    let cases = [
        (b'X', 2, 1, 2, 2, -1),
        (b'U', -1, 1, 2, 2, -2),
        (b'U', 2, -1, 2, 2, -3),
        (b'L', 3, 1, 2, 3, -5),
        (b'L', 3, 1, 3, 2, -7),
    ];
    for (up, n, nrhs, lda, ldb, code) in cases {
        let a = Mat::filled(3, 3, 0, 1.0);
        let mut b = Mat::filled(3, 3, 0, 5.0);
        assert_eq!(potrs(up, n, nrhs, &a, lda, &mut b, ldb), code);
        assert_eq!(take_last_error(), Some(("DPOTRS", -code)));
        assert!(b.data.iter().all(|&x| x == 5.0));
    }
}

// ---------------------------------------------------------------- dsyevr

/// Every argument of dsyevr, owned, so that tests can vary one at a time.
#[derive(Clone)]
struct Syevr {
    jobz: u8,
    range: u8,
    uplo: u8,
    n: i32,
    a: Mat,
    lda: i32,
    vl: f64,
    vu: f64,
    il: i32,
    iu: i32,
    m: i32,
    w: Vec<f64>,
    z: Vec<f64>,
    ldz: i32,
    isuppz: Vec<i32>,
    work: Vec<f64>,
    lwork: i32,
    iwork: Vec<i32>,
    liwork: i32,
    info: i32,
}

impl Syevr {
    /// All eigenvalues, as Clarabel asks for them: the query first, then the solve.
    fn new(jobz: u8, uplo: u8, a: Mat) -> Syevr {
        let n = a.rows;
        let wantz = jobz.eq_ignore_ascii_case(&b'V');
        Syevr {
            jobz,
            range: b'A',
            uplo,
            n: n as i32,
            lda: a.ld(),
            a,
            vl: 0.0,
            vu: 0.0,
            il: 0,
            iu: 0,
            m: -1,
            w: vec![f64::NAN; n.max(1)],
            z: vec![f64::NAN; if wantz { (n + 2) * n.max(1) } else { 1 }],
            ldz: if wantz { n as i32 + 2 } else { n.max(1) as i32 },
            isuppz: vec![0; 2 * n.max(1)],
            work: vec![1.0],
            lwork: -1,
            iwork: vec![1],
            liwork: -1,
            info: 12345,
        }
    }
    fn call(&mut self) {
        unsafe {
            dsyevr_(
                &ch(self.jobz),
                &ch(self.range),
                &ch(self.uplo),
                &self.n,
                self.a.data.as_mut_ptr(),
                &self.lda,
                &self.vl,
                &self.vu,
                &self.il,
                &self.iu,
                &-1.0,
                &mut self.m,
                self.w.as_mut_ptr(),
                self.z.as_mut_ptr(),
                &self.ldz,
                self.isuppz.as_mut_ptr(),
                self.work.as_mut_ptr(),
                &self.lwork,
                self.iwork.as_mut_ptr(),
                &self.liwork,
                &mut self.info,
            )
        }
    }
    /// Workspace query, resize as the answer says, then the real call.
    fn query_then_solve(&mut self) {
        let n = self.n.max(0) as usize;
        self.call();
        assert_eq!(self.info, 0, "query failed");
        assert_eq!(self.work[0], (26 * n).max(1) as f64);
        assert_eq!(self.iwork[0], (10 * n).max(1) as i32);
        assert!(self.w.iter().all(|x| x.is_nan()), "query computed something");
        self.lwork = self.work[0] as i32;
        self.liwork = self.iwork[0];
        self.work.resize(self.lwork as usize, 0.0);
        self.iwork.resize(self.liwork as usize, 0);
        self.call();
    }
    fn z_col(&self, k: usize) -> Vec<f64> {
        let (n, ldz) = (self.n as usize, self.ldz as usize);
        self.z[k * ldz..k * ldz + n].to_vec()
    }
}

/// Checks `A z_k = w_k z_k` and `Z^T Z = I` for the first `m` computed pairs.
fn check_eigenvectors(full: &Mat, s: &Syevr, what: &str) {
    let (n, m) = (full.rows, s.m as usize);
    let scale = full.amax().max(1.0) * n as f64;
    for k in 0..m {
        let z = s.z_col(k);
        for i in 0..n {
            let az: f64 = (0..n).map(|j| full.get(i, j) * z[j]).sum();
            assert!((az - s.w[k] * z[i]).abs() <= TOL * scale, "{what}: residual");
        }
        for l in 0..=k {
            let d: f64 = z.iter().zip(s.z_col(l)).map(|(x, y)| x * y).sum();
            let want = if l == k { 1.0 } else { 0.0 };
            assert!((d - want).abs() <= TOL * n as f64, "{what}: orthogonality {d}");
        }
        let (first, last) = (s.isuppz[2 * k], s.isuppz[2 * k + 1]);
        assert!(1 <= first && first <= last && last <= n as i32);
        assert!(z[..first as usize - 1].iter().all(|&x| x == 0.0));
        assert!(z[last as usize..].iter().all(|&x| x == 0.0));
    }
}

#[test]
fn dsyevr_all_eigenvalues_match_jacobi() {
    let mut rng = Rng::new(21);
    for jobz in [b'N', b'V'] {
        for up in [b'U', b'L'] {
            for n in 0..=10 {
                for _ in 0..4 {
                    let full = random_symmetric(&mut rng, n, 0);
                    let scale = 10f64.powi(rng.int(0, 6) as i32 - 3);
                    let full = Mat::from_fn(n, n, 0, |i, j| scale * full.get(i, j));
                    // The triangle dsyevr must not read holds NaN.
                    let a = triangle_of(&full, up == b'U', rng.int(0, 2), |_, _| f64::NAN);
                    let mut s = Syevr::new(rng.case(jobz), rng.case(up), a.clone());
                    s.query_then_solve();
                    assert_eq!(s.info, 0);
                    assert_eq!(s.m, n as i32);
                    let want = jacobi_eigenvalues(&full);
                    let norm = full.amax().max(f64::MIN_POSITIVE) * n as f64;
                    for k in 0..n {
                        assert!((s.w[k] - want[k]).abs() <= TOL * norm, "eigenvalue {k}");
                        if k > 0 {
                            assert!(s.w[k - 1] <= s.w[k], "not ascending");
                        }
                    }
                    // A is left as it was (LAPACK would destroy it; we promise not to).
                    assert!(a.data.iter().zip(&s.a.data).all(|(x, y)| same_bits(*x, *y)));
                    if jobz == b'V' {
                        check_eigenvectors(&full, &s, "dsyevr");
                    }
                }
            }
        }
    }
}

#[test]
fn dsyevr_known_spectra_with_repeated_eigenvalues() {
    let mut rng = Rng::new(22);
    for n in 1..=10 {
        let q = random_orthogonal(&mut rng, n);
        let mut d: Vec<f64> = (0..n).map(|i| [-2.0, 0.0, 0.5, 0.5, 3.0][i % 5]).collect();
        let qd = Mat::from_fn(n, n, 0, |i, j| q.get(i, j) * d[j]);
        let full = matmul(&qd, &q.transpose());
        let full = Mat::from_fn(n, n, 0, |i, j| 0.5 * (full.get(i, j) + full.get(j, i)));
        d.sort_by(f64::total_cmp);
        for jobz in [b'N', b'V'] {
            let mut s = Syevr::new(jobz, b'U', full.clone());
            s.query_then_solve();
            assert_eq!((s.info, s.m), (0, n as i32));
            for k in 0..n {
                assert_close(s.w[k], d[k], TOL, "known spectrum");
            }
            if jobz == b'V' {
                check_eigenvectors(&full, &s, "known spectrum");
            }
        }
    }
}

#[test]
fn dsyevr_index_and_value_ranges() {
    let mut rng = Rng::new(23);
    for n in 1..=10 {
        for _ in 0..5 {
            let full = random_symmetric(&mut rng, n, 0);
            let all = jacobi_eigenvalues(&full);
            let il = rng.int(1, n);
            let iu = rng.int(il, n);
            for jobz in [b'N', b'V'] {
                let mut s = Syevr::new(jobz, b'L', full.clone());
                s.range = b'I';
                (s.il, s.iu) = (il as i32, iu as i32);
                s.query_then_solve();
                assert_eq!((s.info, s.m), (0, (iu - il + 1) as i32));
                for k in 0..s.m as usize {
                    assert!((s.w[k] - all[il - 1 + k]).abs() <= TOL * n as f64);
                }
                if jobz == b'V' {
                    check_eigenvectors(&full, &s, "range I");
                }
                // (vl, vu] between neighbouring eigenvalues: exactly those inside.
                let mid = |k: usize| {
                    if k == 0 {
                        all[0] - 1.0
                    } else if k == n {
                        all[n - 1] + 1.0
                    } else {
                        0.5 * (all[k - 1] + all[k])
                    }
                };
                let (lo, hi) = (rng.int(0, n - 1), rng.int(0, n));
                let (lo, hi) = (lo.min(hi), lo.max(hi).max(lo + 1));
                let mut s = Syevr::new(jobz, b'U', full.clone());
                s.range = b'V';
                (s.vl, s.vu) = (mid(lo), mid(hi));
                s.query_then_solve();
                let expect: Vec<f64> = all.iter().copied().filter(|&x| x > s.vl && x <= s.vu).collect();
                assert_eq!((s.info, s.m), (0, expect.len() as i32));
                for (k, e) in expect.iter().enumerate() {
                    assert!((s.w[k] - e).abs() <= TOL * n as f64);
                }
                if jobz == b'V' {
                    check_eigenvectors(&full, &s, "range V");
                }
            }
        }
    }
}

#[test]
fn dsyevr_rejects_bad_arguments() {
    let a = random_symmetric(&mut Rng::new(24), 4, 0);
    let base = || {
        let mut s = Syevr::new(b'V', b'U', a.clone());
        s.lwork = 26 * 4;
        s.liwork = 10 * 4;
        s.work = vec![0.0; 26 * 4];
        s.iwork = vec![0; 10 * 4];
        s
    };
    type Edit = fn(&mut Syevr);
    let cases: [(Edit, i32); 13] = [
        (|s| s.jobz = b'X', -1),
        (|s| s.range = b'X', -2),
        (|s| s.uplo = b'X', -3),
        (|s| s.n = -1, -4),
        (|s| s.lda = 3, -6),
        (|s| (s.range, s.vl, s.vu) = (b'V', 1.0, 1.0), -8),
        (|s| (s.range, s.il, s.iu) = (b'I', 0, 2), -9),
        (|s| (s.range, s.il, s.iu) = (b'I', 5, 5), -9),
        (|s| (s.range, s.il, s.iu) = (b'I', 2, 5), -10),
        (|s| (s.range, s.il, s.iu) = (b'I', 3, 2), -10),
        (|s| s.ldz = 3, -15),
        (|s| s.lwork = 26 * 4 - 1, -18),
        (|s| s.liwork = 10 * 4 - 1, -20),
    ];
    for (edit, code) in cases {
        let mut s = base();
        edit(&mut s);
        s.call();
        assert_eq!(s.info, code);
        assert_eq!(take_last_error(), Some(("DSYEVR", -code)));
        assert!(s.w.iter().all(|x| x.is_nan()));
    }
    // jobz = 'N' needs no Z: ldz = 1 is fine, ldz = 0 is not.
    let mut s = base();
    (s.jobz, s.ldz) = (b'N', 1);
    s.call();
    assert_eq!(s.info, 0);
    s.ldz = 0;
    s.call();
    assert_eq!(s.info, -15);
    // The base case itself is valid.
    let mut s = base();
    s.call();
    assert_eq!((s.info, s.m), (0, 4));
    assert_eq!(take_last_error(), Some(("DSYEVR", 15)));
    assert_eq!(take_last_error(), None);
}

#[test]
fn dsyevr_non_finite_input_fails_cleanly() {
    for bad in [f64::NAN, f64::INFINITY] {
        let mut a = random_symmetric(&mut Rng::new(25), 5, 0);
        a.set(1, 3, bad);
        let mut s = Syevr::new(b'N', b'U', a);
        s.query_then_solve();
        assert_eq!((s.info, s.m), (1, 0));
    }
}

// ---------------------------------------------------------------- dgesdd / dgesvd

/// Checks a computed SVD of `a`: `s` descending, non-negative and equal to the one-sided
/// Jacobi values; the `ucols` columns of `u` and `vtrows` rows of `vt` orthonormal and
/// singular vectors (with both, `A = U S VT`).
fn check_svd(a: &Mat, s: &[f64], u: Option<&Mat>, vt: Option<&Mat>, what: &str) {
    let (m, n) = (a.rows, a.cols);
    let mn = m.min(n);
    let want = reference_singular_values(a);
    let norm = want[0].max(f64::MIN_POSITIVE);
    for k in 0..mn {
        assert!(s[k] >= 0.0, "{what}: negative");
        assert!(k == 0 || s[k - 1] >= s[k], "{what}: not descending");
        assert!((s[k] - want[k]).abs() <= TOL * norm, "{what}: s[{k}] {} vs {}", s[k], want[k]);
    }
    let tol = TOL * (m.max(n) as f64);
    let orthonormal = |x: &Mat, cols: bool| {
        let k = if cols { x.cols } else { x.rows };
        let len = if cols { x.rows } else { x.cols };
        let at = |v: usize, i: usize| if cols { x.get(i, v) } else { x.get(v, i) };
        for p in 0..k {
            for q in 0..=p {
                let d: f64 = (0..len).map(|i| at(p, i) * at(q, i)).sum();
                let e = if p == q { 1.0 } else { 0.0 };
                assert!((d - e).abs() <= tol, "{what}: not orthonormal ({p},{q}) {d}");
            }
        }
    };
    if let Some(u) = u {
        assert_eq!(u.rows, m);
        orthonormal(u, true);
        // A^T u_k = s_k v_k, so |A^T u_k| = s_k (0 for the completing columns).
        for k in 0..u.cols {
            let sk = if k < mn { s[k] } else { 0.0 };
            let atu: f64 = (0..n)
                .map(|j| (0..m).map(|i| a.get(i, j) * u.get(i, k)).sum::<f64>().powi(2))
                .sum::<f64>()
                .sqrt();
            assert!((atu - sk).abs() <= tol * norm, "{what}: |A^T u_{k}| {atu} vs {sk}");
        }
    }
    if let Some(vt) = vt {
        assert_eq!(vt.cols, n);
        orthonormal(vt, false);
        for k in 0..vt.rows {
            let sk = if k < mn { s[k] } else { 0.0 };
            let av: f64 = (0..m)
                .map(|i| (0..n).map(|j| a.get(i, j) * vt.get(k, j)).sum::<f64>().powi(2))
                .sum::<f64>()
                .sqrt();
            assert!((av - sk).abs() <= tol * norm, "{what}: |A v_{k}| {av} vs {sk}");
        }
    }
    if let (Some(u), Some(vt)) = (u, vt) {
        for j in 0..n {
            for i in 0..m {
                let r: f64 = (0..mn).map(|k| u.get(i, k) * s[k] * vt.get(k, j)).sum();
                assert!((r - a.get(i, j)).abs() <= tol * norm, "{what}: A != U S VT");
            }
        }
    }
}

/// Reads the logical `rows x cols` part of a raw column-major array with leading dimension ld.
fn read(data: &[f64], ld: usize, rows: usize, cols: usize) -> Mat {
    Mat::from_fn(rows, cols, 0, |i, j| data[i + j * ld])
}

struct SvdOut {
    info: i32,
    s: Vec<f64>,
    u: Option<Mat>,
    vt: Option<Mat>,
    a_after: Mat,
}

/// Runs dgesdd like Clarabel does (query, resize, call), with padded leading dimensions.
fn run_gesdd(jobz_arg: u8, a: &Mat, rng: &mut Rng) -> SvdOut {
    let (m, n) = (a.rows, a.cols);
    let mn = m.min(n);
    let jobz = jobz_arg.to_ascii_uppercase();
    let (ucols, vtrows) = match jobz {
        b'A' => (m, n),
        b'S' => (mn, mn),
        b'O' if m >= n => (0, n),
        b'O' => (m, 0),
        _ => (0, 0),
    };
    let mut a_io = Mat::from_fn(m, n, rng.int(0, 2), |i, j| a.get(i, j));
    let ldu = m + rng.int(0, 2);
    let ldvt = vtrows.max(1) + rng.int(0, 2);
    let mut u = vec![f64::NAN; ldu * ucols.max(1)];
    let mut vt = vec![f64::NAN; ldvt * n.max(1)];
    let mut s = vec![f64::NAN; mn.max(1)];
    let mut work = vec![1.0];
    let mut iwork = vec![0; 8 * mn.max(1)];
    let (mi, ni, lda, ldui, ldvti) = (m as i32, n as i32, a_io.ld(), ldu as i32, ldvt as i32);
    let mut info = 12345;
    for lwork in [-1, 0] {
        let lwork = if lwork == -1 {
            -1
        } else {
            work.resize(work[0] as usize, 0.0);
            work[0] as i32
        };
        unsafe {
            dgesdd_(
                &ch(jobz_arg),
                &mi,
                &ni,
                a_io.data.as_mut_ptr(),
                &lda,
                s.as_mut_ptr(),
                u.as_mut_ptr(),
                &ldui,
                vt.as_mut_ptr(),
                &ldvti,
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &mut info,
            )
        };
        if info != 0 {
            break;
        }
    }
    let a_after = read(&a_io.data, a_io.ld, m, n);
    let (u, vt) = match jobz {
        b'O' if m >= n => (Some(read(&a_io.data, a_io.ld, m, n)), Some(read(&vt, ldvt, n, n))),
        b'O' => (Some(read(&u, ldu, m, m)), Some(read(&a_io.data, a_io.ld, m, n))),
        b'N' => (None, None),
        _ => (Some(read(&u, ldu, m, ucols)), Some(read(&vt, ldvt, vtrows, n))),
    };
    SvdOut { info, s, u, vt, a_after }
}

#[test]
fn dgesdd_like_clarabel_square_jobz_s() {
    let mut rng = Rng::new(31);
    for n in 1..=10 {
        for _ in 0..5 {
            let a = Mat::random(&mut rng, n, n, 0);
            // Clarabel: jobz = 'S', lda = ldu = ldvt = n, query then solve, iwork of 8n.
            let mut a_io = a.clone();
            let mut s = vec![0.0; n];
            let mut u = vec![0.0; n * n];
            let mut vt = vec![0.0; n * n];
            let mut work = vec![1.0];
            let mut iwork = vec![0; 8 * n];
            let mut info = 0;
            let ni = n as i32;
            let mut lwork = -1;
            for round in 0..2 {
                unsafe {
                    dgesdd_(
                        &ch(b'S'),
                        &ni,
                        &ni,
                        a_io.data.as_mut_ptr(),
                        &ni,
                        s.as_mut_ptr(),
                        u.as_mut_ptr(),
                        &ni,
                        vt.as_mut_ptr(),
                        &ni,
                        work.as_mut_ptr(),
                        &lwork,
                        iwork.as_mut_ptr(),
                        &mut info,
                    )
                };
                assert_eq!(info, 0);
                if round == 0 {
                    assert_eq!(work[0], (4 * n * n + 7 * n) as f64);
                    lwork = work[0] as i32;
                    work.resize(lwork as usize, 0.0);
                }
            }
            let (u, vt) = (read(&u, n, n, n), read(&vt, n, n, n));
            check_svd(&a, &s, Some(&u), Some(&vt), "dgesdd S square");
        }
    }
}

#[test]
fn dgesdd_every_jobz_and_shape() {
    let mut rng = Rng::new(32);
    for jobz in [b'N', b'S', b'A', b'O'] {
        for m in 1..=10 {
            for n in 1..=10 {
                let a = Mat::random(&mut rng, m, n, 0);
                let out = run_gesdd(rng.case(jobz), &a, &mut rng);
                assert_eq!(out.info, 0, "jobz={} m={m} n={n}", jobz as char);
                let what = format!("dgesdd {} {m}x{n}", jobz as char);
                check_svd(&a, &out.s, out.u.as_ref(), out.vt.as_ref(), &what);
                if jobz != b'O' {
                    let same = (0..n).all(|j| (0..m).all(|i| a.get(i, j) == out.a_after.get(i, j)));
                    assert!(same, "A modified");
                }
            }
        }
    }
}

#[test]
fn dgesdd_known_and_rank_deficient_singular_values() {
    let mut rng = Rng::new(33);
    for m in 1..=10 {
        for n in 1..=10 {
            let mn = m.min(n);
            let (qu, qv) = (random_orthogonal(&mut rng, m), random_orthogonal(&mut rng, n));
            // Repeated values and exact zeros (rank deficiency).
            let sv: Vec<f64> = (0..mn).map(|k| [4.0, 4.0, 1.5, 0.0, 1e-3][k % 5]).collect();
            let a = Mat::from_fn(m, n, 0, |i, j| (0..mn).map(|k| qu.get(i, k) * sv[k] * qv.get(j, k)).sum());
            let mut sorted = sv.clone();
            sorted.sort_by(|x, y| y.total_cmp(x));
            for jobz in [b'N', b'S', b'A'] {
                let out = run_gesdd(jobz, &a, &mut rng);
                assert_eq!(out.info, 0);
                for k in 0..mn {
                    assert!(
                        (out.s[k] - sorted[k]).abs() <= TOL * 4.0,
                        "{m}x{n} {}: {:?} vs {:?}, jacobi {:?}",
                        jobz as char,
                        out.s,
                        sorted,
                        reference_singular_values(&a)
                    );
                }
                check_svd(&a, &out.s, out.u.as_ref(), out.vt.as_ref(), "known");
            }
        }
    }
    // The zero matrix.
    let z = Mat::filled(5, 4, 0, 0.0);
    let out = run_gesdd(b'A', &z, &mut rng);
    assert_eq!(out.info, 0);
    assert!(out.s.iter().all(|&x| x == 0.0));
    check_svd(&z, &out.s, out.u.as_ref(), out.vt.as_ref(), "zero");
}

#[allow(clippy::too_many_arguments)]
fn gesdd_raw(jobz: u8, m: i32, n: i32, lda: i32, ldu: i32, ldvt: i32, lwork: i32) -> (i32, f64) {
    let mut a = vec![1.0; 200];
    let mut s = vec![f64::NAN; 20];
    let (mut u, mut vt) = (vec![0.0; 200], vec![0.0; 200]);
    let mut work = vec![f64::NAN; 400];
    let mut iwork = vec![0; 100];
    let mut info = 12345;
    unsafe {
        dgesdd_(
            &ch(jobz),
            &m,
            &n,
            a.as_mut_ptr(),
            &lda,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &ldu,
            vt.as_mut_ptr(),
            &ldvt,
            work.as_mut_ptr(),
            &lwork,
            iwork.as_mut_ptr(),
            &mut info,
        )
    };
    if info != 0 {
        assert!(s.iter().all(|x| x.is_nan()));
    }
    (info, work[0])
}

#[test]
fn dgesdd_arguments_and_workspace() {
    // (jobz, m, n, lda, ldu, ldvt, lwork, expected info)
    let cases = [
        (b'X', 3, 3, 3, 3, 3, 400, -1),
        (b'S', -1, 3, 3, 3, 3, 400, -2),
        (b'S', 3, -1, 3, 3, 3, 400, -3),
        (b'S', 3, 3, 2, 3, 3, 400, -5),
        (b'S', 3, 3, 3, 2, 3, 400, -8),
        (b'N', 3, 3, 3, 0, 3, 400, -8),
        (b'O', 2, 3, 2, 1, 1, 400, -8),
        (b'A', 2, 3, 2, 2, 2, 400, -10),
        (b'S', 3, 2, 3, 3, 1, 400, -10),
        (b'O', 3, 2, 3, 1, 1, 400, -10),
        (b'S', 3, 3, 3, 3, 3, 4 * 9 + 7 * 3 - 1, -12),
        (b'N', 3, 3, 3, 1, 1, 1, 0),
        (b'O', 3, 2, 3, 1, 2, 400, 0),
        (b'O', 2, 3, 2, 2, 1, 400, 0),
    ];
    for (jobz, m, n, lda, ldu, ldvt, lwork, code) in cases {
        let lwork = if code == 0 && jobz == b'N' { 3 * 3 + 7 * 3 } else { lwork };
        let (info, _) = gesdd_raw(jobz, m, n, lda, ldu, ldvt, lwork);
        assert_eq!(info, code, "{} {m} {n}", jobz as char);
        let last = take_last_error();
        if code < 0 {
            assert_eq!(last, Some(("DGESDD", -code)));
        } else {
            assert_eq!(last, None);
        }
    }
    // Queries return LAPACK's documented minimum for each jobz.
    for (jobz, m, n, want) in [
        (b'N', 4, 6, 3 * 4 + 7 * 4),
        (b'N', 9, 2, 3 * 2 + 7 * 2),
        (b'S', 5, 5, 4 * 25 + 7 * 5),
        (b'A', 3, 7, 4 * 9 + 6 * 3 + 7),
        (b'O', 6, 4, 3 * 4 + 5 * 16 + 4 * 4),
        (b'S', 0, 5, 1),
    ] {
        let (info, w) = gesdd_raw(jobz, m, n, m.max(1), m.max(1), n.max(1), -1);
        assert_eq!((info, w), (0, want as f64));
    }
    // Non-finite input.
    for (bad, code) in [(f64::NAN, -4), (f64::INFINITY, 1)] {
        let mut a = Mat::random(&mut Rng::new(34), 4, 4, 0);
        a.set(2, 1, bad);
        let out = run_gesdd(b'S', &a, &mut Rng::new(35));
        assert_eq!(out.info, code);
    }
}

/// Runs dgesvd with query, resize, call, padded leading dimensions.
fn run_gesvd(jobu_arg: u8, jobvt_arg: u8, a: &Mat, rng: &mut Rng) -> SvdOut {
    let (jobu, jobvt) = (jobu_arg.to_ascii_uppercase(), jobvt_arg.to_ascii_uppercase());
    let (m, n) = (a.rows, a.cols);
    let mn = m.min(n);
    let ucols = match jobu {
        b'A' => m,
        b'S' => mn,
        _ => 0,
    };
    let vtrows = match jobvt {
        b'A' => n,
        b'S' => mn,
        _ => 0,
    };
    let mut a_io = Mat::from_fn(m, n, rng.int(0, 2), |i, j| a.get(i, j));
    let ldu = if ucols > 0 { m + rng.int(0, 2) } else { 1 };
    let ldvt = vtrows.max(1) + rng.int(0, 2);
    let mut u = vec![f64::NAN; ldu * ucols.max(1)];
    let mut vt = vec![f64::NAN; ldvt * n.max(1)];
    let mut s = vec![f64::NAN; mn.max(1)];
    let mut work = vec![1.0];
    let (mi, ni, lda, ldui, ldvti) = (m as i32, n as i32, a_io.ld(), ldu as i32, ldvt as i32);
    let mut info = 12345;
    for round in 0..2 {
        let lwork = if round == 0 {
            -1
        } else {
            work.resize(work[0] as usize, 0.0);
            work[0] as i32
        };
        unsafe {
            dgesvd_(
                &ch(jobu_arg),
                &ch(jobvt_arg),
                &mi,
                &ni,
                a_io.data.as_mut_ptr(),
                &lda,
                s.as_mut_ptr(),
                u.as_mut_ptr(),
                &ldui,
                vt.as_mut_ptr(),
                &ldvti,
                work.as_mut_ptr(),
                &lwork,
                &mut info,
            )
        };
        if info != 0 {
            break;
        }
    }
    let a_after = read(&a_io.data, a_io.ld, m, n);
    let u = match jobu {
        b'O' => Some(read(&a_io.data, a_io.ld, m, mn)),
        b'N' => None,
        _ => Some(read(&u, ldu, m, ucols)),
    };
    let vt = match jobvt {
        b'O' => Some(read(&a_io.data, a_io.ld, mn, n)),
        b'N' => None,
        _ => Some(read(&vt, ldvt, vtrows, n)),
    };
    SvdOut { info, s, u, vt, a_after }
}

#[test]
fn dgesvd_every_job_combination_and_shape() {
    let mut rng = Rng::new(41);
    let jobs = [b'N', b'S', b'A', b'O'];
    for jobu in jobs {
        for jobvt in jobs {
            if jobu == b'O' && jobvt == b'O' {
                continue;
            }
            for m in 1..=10 {
                for n in 1..=10 {
                    let a = Mat::random(&mut rng, m, n, 0);
                    let (ju, jv) = (rng.case(jobu), rng.case(jobvt));
                    let out = run_gesvd(ju, jv, &a, &mut rng);
                    assert_eq!(out.info, 0);
                    let what = format!("dgesvd {}{} {m}x{n}", jobu as char, jobvt as char);
                    check_svd(&a, &out.s, out.u.as_ref(), out.vt.as_ref(), &what);
                    if jobu != b'O' && jobvt != b'O' {
                        let same = (0..n).all(|j| (0..m).all(|i| a.get(i, j) == out.a_after.get(i, j)));
                        assert!(same, "A modified");
                    }
                }
            }
        }
    }
}

#[test]
fn dgesvd_arguments_and_workspace() {
    let run = |jobu: u8, jobvt: u8, m: i32, n: i32, lda: i32, ldu: i32, ldvt: i32, lwork: i32| {
        let mut a = vec![1.0; 200];
        let mut s = vec![f64::NAN; 20];
        let (mut u, mut vt) = (vec![0.0; 200], vec![0.0; 200]);
        let mut work = vec![f64::NAN; 400];
        let mut info = 12345;
        unsafe {
            dgesvd_(
                &ch(jobu),
                &ch(jobvt),
                &m,
                &n,
                a.as_mut_ptr(),
                &lda,
                s.as_mut_ptr(),
                u.as_mut_ptr(),
                &ldu,
                vt.as_mut_ptr(),
                &ldvt,
                work.as_mut_ptr(),
                &lwork,
                &mut info,
            )
        };
        (info, work[0])
    };
    let cases = [
        (b'X', b'N', 3, 3, 3, 3, 3, 100, -1),
        (b'N', b'X', 3, 3, 3, 3, 3, 100, -2),
        (b'O', b'O', 3, 3, 3, 3, 3, 100, -2),
        (b'N', b'N', -1, 3, 3, 3, 3, 100, -3),
        (b'N', b'N', 3, -1, 3, 3, 3, 100, -4),
        (b'N', b'N', 3, 3, 2, 3, 3, 100, -6),
        (b'S', b'N', 3, 3, 3, 2, 3, 100, -9),
        (b'N', b'N', 3, 3, 3, 0, 3, 100, -9),
        (b'N', b'A', 2, 3, 2, 1, 2, 100, -11),
        (b'N', b'S', 3, 2, 3, 1, 1, 100, -11),
        (b'N', b'N', 3, 3, 3, 1, 1, 14, -13),
        (b'N', b'N', 3, 3, 3, 1, 1, 15, 0),
        (b'O', b'N', 3, 3, 3, 1, 1, 15, 0),
    ];
    for (ju, jv, m, n, lda, ldu, ldvt, lwork, code) in cases {
        let (info, _) = run(ju, jv, m, n, lda, ldu, ldvt, lwork);
        assert_eq!(info, code);
        let last = take_last_error();
        assert_eq!(last, (code < 0).then_some(("DGESVD", -code)));
    }
    for (m, n, want) in [(3, 3, 15), (2, 9, 15), (8, 4, 20), (0, 3, 1)] {
        assert_eq!(run(b'S', b'S', m, n, m.max(1), m.max(1), n.max(1), -1), (0, want as f64));
    }
    let mut a = Mat::random(&mut Rng::new(42), 4, 3, 0);
    a.set(0, 0, f64::NAN);
    assert_eq!(run_gesvd(b'S', b'S', &a, &mut Rng::new(43)).info, 1);
}
