//! The BLAS routines (dgemm, dgemv, dsymv, dsyrk, dsyr2k) against naive references, through
//! the exported Fortran-ABI functions.

use crate::common::{Mat, Rng, assert_close, matmul, same_bits};
use core::ffi::c_char;
use gimbal_blas::{dgemm_, dgemv_, dsymv_, dsyr2k_, dsyrk_, take_last_error};

const TOL: f64 = 1e-12;

/// (alpha, beta) pairs covering the special cases: beta = 0 (output holds NaN and must not be
/// read), beta = 1, alpha = 0, and general values.
const SCALARS: [(f64, f64); 6] = [(1.0, 0.0), (-0.7, 1.0), (1.3, -0.4), (0.0, 2.5), (0.0, 0.0), (0.0, 1.0)];

fn ch(c: u8) -> c_char {
    c as c_char
}

#[allow(clippy::too_many_arguments)]
fn gemm(
    ta: u8,
    tb: u8,
    m: i32,
    n: i32,
    k: i32,
    alpha: f64,
    a: &Mat,
    lda: i32,
    b: &Mat,
    ldb: i32,
    beta: f64,
    c: &mut Mat,
    ldc: i32,
) {
    unsafe {
        dgemm_(
            &ch(ta),
            &ch(tb),
            &m,
            &n,
            &k,
            &alpha,
            a.data.as_ptr(),
            &lda,
            b.data.as_ptr(),
            &ldb,
            &beta,
            c.data.as_mut_ptr(),
            &ldc,
        )
    }
}

fn is_trans(c: u8) -> bool {
    c != b'N' && c != b'n'
}

fn op(x: &Mat, t: bool) -> Mat {
    if t { x.transpose() } else { x.clone() }
}

#[test]
fn dgemm_matches_reference() {
    let mut rng = Rng::new(1);
    let mut calls = 0;
    for ta in [b'N', b'T', b'C'] {
        for tb in [b'N', b'T', b'C'] {
            for m in 0..=10 {
                for n in 0..=10 {
                    for k in 0..=10 {
                        let (alpha, beta) = SCALARS[rng.int(0, SCALARS.len() - 1)];
                        let (ta, tb) = (rng.case(ta), rng.case(tb));
                        let (ra, ca) = if is_trans(ta) { (k, m) } else { (m, k) };
                        let (rb, cb) = if is_trans(tb) { (n, k) } else { (k, n) };
                        let a = Mat::random_padded(&mut rng, ra, ca, 3);
                        let b = Mat::random_padded(&mut rng, rb, cb, 3);
                        let mut c = Mat::random_padded(&mut rng, m, n, 3);
                        if beta == 0.0 {
                            c = Mat::filled(m, n, c.ld - m, f64::NAN);
                        }
                        let c0 = c.clone();
                        let (ld_a, ld_b, ld_c) = (a.ld(), b.ld(), c.ld());
                        let (mi, ni, ki) = (m as i32, n as i32, k as i32);
                        gemm(ta, tb, mi, ni, ki, alpha, &a, ld_a, &b, ld_b, beta, &mut c, ld_c);
                        assert_eq!(take_last_error(), None);
                        let ab = matmul(&op(&a, is_trans(ta)), &op(&b, is_trans(tb)));
                        for j in 0..n {
                            for i in 0..m {
                                let cterm = if beta == 0.0 { 0.0 } else { beta * c0.get(i, j) };
                                let want = alpha * ab.get(i, j) + cterm;
                                if alpha == 0.0 && beta == 1.0 {
                                    assert!(same_bits(c.get(i, j), c0.get(i, j)));
                                }
                                assert_close(c.get(i, j), want, TOL, "dgemm");
                            }
                        }
                        assert!(c.padding_untouched());
                        calls += 1;
                    }
                }
            }
        }
    }
    assert_eq!(calls, 9 * 11 * 11 * 11);
}

#[test]
fn dgemm_alpha_zero_does_not_read_inputs() {
    let a = Mat::filled(3, 3, 0, f64::NAN);
    let mut c = Mat::filled(3, 3, 1, 2.0);
    let ldc = c.ld();
    gemm(b'N', b'N', 3, 3, 3, 0.0, &a, 3, &a, 3, 0.5, &mut c, ldc);
    for j in 0..3 {
        for i in 0..3 {
            assert_eq!(c.get(i, j), 1.0);
        }
    }
}

#[test]
fn dgemm_rejects_bad_arguments() {
    let a = Mat::filled(4, 4, 0, 1.0);
    // (transa, transb, m, n, k, lda, ldb, ldc, position)
    let cases = [
        (b'X', b'N', 3, 3, 3, 4, 4, 4, 1),
        (b'N', b'?', 3, 3, 3, 4, 4, 4, 2),
        (b'N', b'N', -1, 3, 3, 4, 4, 4, 3),
        (b'N', b'N', 3, -1, 3, 4, 4, 4, 4),
        (b'N', b'N', 3, 3, -1, 4, 4, 4, 5),
        (b'N', b'N', 3, 3, 4, 2, 4, 4, 8),
        (b'T', b'N', 3, 3, 4, 3, 4, 4, 8),
        (b'N', b'T', 3, 4, 3, 4, 3, 4, 10),
    ];
    for (ta, tb, m, n, k, lda, ldb, ldc, pos) in cases {
        let mut c = Mat::filled(4, 4, 0, 7.0);
        gemm(ta, tb, m, n, k, 1.0, &a, lda, &a, ldb, 0.0, &mut c, ldc);
        assert_eq!(take_last_error(), Some(("DGEMM", pos)));
        assert!(c.data.iter().all(|&x| x == 7.0), "C was modified");
    }
    let mut c = Mat::filled(4, 4, 0, 7.0);
    gemm(b'N', b'N', 4, 4, 4, 1.0, &a, 4, &a, 4, 0.0, &mut c, 3);
    assert_eq!(take_last_error(), Some(("DGEMM", 13)));
    assert!(c.data.iter().all(|&x| x == 7.0));
}

/// A strided vector in BLAS layout (negative increments start from the end), NaN elsewhere.
struct SVec {
    len: usize,
    inc: i32,
    data: Vec<f64>,
}

impl SVec {
    fn pos(&self, i: usize) -> usize {
        let s = self.inc.unsigned_abs() as usize;
        if self.inc > 0 { i * s } else { (self.len - 1 - i) * s }
    }
    fn new(len: usize, inc: i32, mut f: impl FnMut(usize) -> f64) -> SVec {
        let span = if len == 0 { 1 } else { (len - 1) * inc.unsigned_abs() as usize + 1 };
        let mut v = SVec { len, inc, data: vec![f64::NAN; span] };
        for i in 0..len {
            let p = v.pos(i);
            v.data[p] = f(i);
        }
        v
    }
    fn get(&self, i: usize) -> f64 {
        self.data[self.pos(i)]
    }
    fn gaps_untouched(&self) -> bool {
        let used: Vec<usize> = (0..self.len).map(|i| self.pos(i)).collect();
        (0..self.data.len()).filter(|p| !used.contains(p)).all(|p| self.data[p].is_nan())
    }
}

const INCS: [i32; 5] = [1, 2, -1, -2, 3];

#[test]
fn dgemv_matches_reference() {
    let mut rng = Rng::new(2);
    for tr in [b'N', b'T', b'C'] {
        for m in 0..=10 {
            for n in 0..=10 {
                for incx in INCS {
                    for incy in INCS {
                        let (alpha, beta) = SCALARS[rng.int(0, SCALARS.len() - 1)];
                        let t = is_trans(tr);
                        let (lx, ly) = if t { (m, n) } else { (n, m) };
                        let a = Mat::random_padded(&mut rng, m, n, 2);
                        let x = SVec::new(lx, incx, |_| rng.uniform());
                        let yv: Vec<f64> = (0..ly).map(|_| rng.uniform()).collect();
                        let mut y = SVec::new(ly, incy, |i| if beta == 0.0 { f64::NAN } else { yv[i] });
                        let trc = ch(rng.case(tr));
                        let (mi, ni, lda) = (m as i32, n as i32, a.ld());
                        unsafe {
                            dgemv_(
                                &trc,
                                &mi,
                                &ni,
                                &alpha,
                                a.data.as_ptr(),
                                &lda,
                                x.data.as_ptr(),
                                &incx,
                                &beta,
                                y.data.as_mut_ptr(),
                                &incy,
                            )
                        };
                        assert_eq!(take_last_error(), None);
                        let oa = op(&a, t);
                        for (i, &yi) in yv.iter().enumerate() {
                            if m == 0 || n == 0 {
                                // Quick return of the reference BLAS: y is not even scaled.
                                let y0 = if beta == 0.0 { f64::NAN } else { yi };
                                assert!(same_bits(y.get(i), y0));
                                continue;
                            }
                            let s: f64 = (0..lx).map(|j| oa.get(i, j) * x.get(j)).sum();
                            let yterm = if beta == 0.0 { 0.0 } else { beta * yi };
                            assert_close(y.get(i), alpha * s + yterm, TOL, "dgemv");
                        }
                        assert!(y.gaps_untouched());
                    }
                }
            }
        }
    }
}

#[test]
fn dgemv_rejects_bad_arguments() {
    let a = [1.0; 16];
    let x = [1.0; 8];
    let cases: [(u8, i32, i32, i32, i32, i32, i32); 6] = [
        (b'Q', 2, 2, 4, 1, 1, 1),
        (b'N', -1, 2, 4, 1, 1, 2),
        (b'N', 2, -1, 4, 1, 1, 3),
        (b'N', 4, 2, 3, 1, 1, 6),
        (b'N', 2, 2, 4, 0, 1, 8),
        (b'T', 2, 2, 4, 1, 0, 11),
    ];
    for (tr, m, n, lda, incx, incy, pos) in cases {
        let mut y = [5.0; 8];
        unsafe {
            dgemv_(&ch(tr), &m, &n, &1.0, a.as_ptr(), &lda, x.as_ptr(), &incx, &0.0, y.as_mut_ptr(), &incy)
        };
        assert_eq!(take_last_error(), Some(("DGEMV", pos)));
        assert!(y.iter().all(|&v| v == 5.0));
    }
}

#[test]
fn dsymv_matches_reference() {
    let mut rng = Rng::new(3);
    for up in [b'U', b'L'] {
        for n in 0..=10 {
            for incx in INCS {
                for incy in INCS {
                    let (alpha, beta) = SCALARS[rng.int(0, SCALARS.len() - 1)];
                    let full = crate::common::random_symmetric(&mut rng, n, 0);
                    // The triangle that must not be read holds NaN.
                    let upper = up == b'U';
                    let a = Mat::from_fn(n, n, rng.int(0, 2), |i, j| {
                        if (upper && i > j) || (!upper && i < j) { f64::NAN } else { full.get(i, j) }
                    });
                    let x = SVec::new(n, incx, |_| rng.uniform());
                    let yv: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
                    let mut y = SVec::new(n, incy, |i| if beta == 0.0 { f64::NAN } else { yv[i] });
                    let (upc, ni, lda) = (ch(rng.case(up)), n as i32, a.ld());
                    unsafe {
                        dsymv_(
                            &upc,
                            &ni,
                            &alpha,
                            a.data.as_ptr(),
                            &lda,
                            x.data.as_ptr(),
                            &incx,
                            &beta,
                            y.data.as_mut_ptr(),
                            &incy,
                        )
                    };
                    assert_eq!(take_last_error(), None);
                    for (i, &yi) in yv.iter().enumerate() {
                        let s: f64 = (0..n).map(|j| full.get(i, j) * x.get(j)).sum();
                        let yterm = if beta == 0.0 { 0.0 } else { beta * yi };
                        assert_close(y.get(i), alpha * s + yterm, TOL, "dsymv");
                    }
                    assert!(y.gaps_untouched());
                }
            }
        }
    }
}

#[test]
fn dsymv_rejects_bad_arguments() {
    let a = [1.0; 16];
    let x = [1.0; 8];
    let cases: [(u8, i32, i32, i32, i32, i32); 5] = [
        (b'X', 2, 4, 1, 1, 1),
        (b'U', -1, 4, 1, 1, 2),
        (b'U', 4, 3, 1, 1, 5),
        (b'L', 2, 4, 0, 1, 7),
        (b'L', 2, 4, 1, 0, 10),
    ];
    for (up, n, lda, incx, incy, pos) in cases {
        let mut y = [5.0; 8];
        unsafe {
            dsymv_(&ch(up), &n, &1.0, a.as_ptr(), &lda, x.as_ptr(), &incx, &0.0, y.as_mut_ptr(), &incy)
        };
        assert_eq!(take_last_error(), Some(("DSYMV", pos)));
        assert!(y.iter().all(|&v| v == 5.0));
    }
}

/// Output for a rank-k update test: the selected triangle random (NaN if beta = 0), the other
/// strict triangle a recognisable value that must survive bit for bit.
fn triangle_output(rng: &mut Rng, n: usize, upper: bool, beta: f64) -> Mat {
    let pad = rng.int(0, 3);
    let mut c = Mat::filled(n, n, pad, 0.0);
    for j in 0..n {
        for i in 0..n {
            let selected = if upper { i <= j } else { i >= j };
            let v = if !selected {
                -1234.5 - (i * n + j) as f64
            } else if beta == 0.0 {
                f64::NAN
            } else {
                rng.uniform()
            };
            c.set(i, j, v);
        }
    }
    c
}

#[test]
fn dsyrk_matches_reference() {
    let mut rng = Rng::new(4);
    for up in [b'U', b'L'] {
        for tr in [b'N', b'T', b'C'] {
            for n in 0..=10 {
                for k in 0..=10 {
                    for (alpha, beta) in SCALARS {
                        let (upper, t) = (up == b'U', is_trans(tr));
                        let a = if t {
                            Mat::random_padded(&mut rng, k, n, 2)
                        } else {
                            Mat::random_padded(&mut rng, n, k, 2)
                        };
                        let mut c = triangle_output(&mut rng, n, upper, beta);
                        let c0 = c.clone();
                        let (upc, trc) = (ch(rng.case(up)), ch(rng.case(tr)));
                        let (ni, ki, lda, ldc) = (n as i32, k as i32, a.ld(), c.ld());
                        unsafe {
                            dsyrk_(
                                &upc,
                                &trc,
                                &ni,
                                &ki,
                                &alpha,
                                a.data.as_ptr(),
                                &lda,
                                &beta,
                                c.data.as_mut_ptr(),
                                &ldc,
                            )
                        };
                        assert_eq!(take_last_error(), None);
                        let oa = op(&a, t);
                        let aat = matmul(&oa, &oa.transpose());
                        check_triangle(&c, &c0, &aat, alpha, beta, upper, "dsyrk");
                    }
                }
            }
        }
    }
}

fn check_triangle(c: &Mat, c0: &Mat, prod: &Mat, alpha: f64, beta: f64, upper: bool, what: &str) {
    let n = c.rows;
    for j in 0..n {
        for i in 0..n {
            let selected = if upper { i <= j } else { i >= j };
            if selected {
                let cterm = if beta == 0.0 { 0.0 } else { beta * c0.get(i, j) };
                assert_close(c.get(i, j), alpha * prod.get(i, j) + cterm, TOL, what);
            } else {
                assert!(same_bits(c.get(i, j), c0.get(i, j)), "{what}: other triangle touched");
            }
        }
    }
    assert!(c.padding_untouched());
}

#[test]
fn dsyr2k_matches_reference() {
    let mut rng = Rng::new(5);
    for up in [b'U', b'L'] {
        for tr in [b'N', b'T', b'C'] {
            for n in 0..=10 {
                for k in 0..=10 {
                    for (alpha, beta) in SCALARS {
                        let (upper, t) = (up == b'U', is_trans(tr));
                        let (r, cols) = if t { (k, n) } else { (n, k) };
                        let a = Mat::random_padded(&mut rng, r, cols, 2);
                        let b = Mat::random_padded(&mut rng, r, cols, 2);
                        let mut c = triangle_output(&mut rng, n, upper, beta);
                        let c0 = c.clone();
                        let (upc, trc) = (ch(rng.case(up)), ch(rng.case(tr)));
                        let (ni, ki, lda, ldb, ldc) = (n as i32, k as i32, a.ld(), b.ld(), c.ld());
                        unsafe {
                            dsyr2k_(
                                &upc,
                                &trc,
                                &ni,
                                &ki,
                                &alpha,
                                a.data.as_ptr(),
                                &lda,
                                b.data.as_ptr(),
                                &ldb,
                                &beta,
                                c.data.as_mut_ptr(),
                                &ldc,
                            )
                        };
                        assert_eq!(take_last_error(), None);
                        let (oa, ob) = (op(&a, t), op(&b, t));
                        let abt = matmul(&oa, &ob.transpose());
                        let sum = Mat::from_fn(n, n, 0, |i, j| abt.get(i, j) + abt.get(j, i));
                        check_triangle(&c, &c0, &sum, alpha, beta, upper, "dsyr2k");
                    }
                }
            }
        }
    }
}

#[test]
fn dsyrk_and_dsyr2k_reject_bad_arguments() {
    let a = [1.0; 16];
    // (uplo, trans, n, k, lda, ldb, ldc, position in dsyrk, position in dsyr2k)
    let cases = [
        (b'X', b'N', 2, 2, 4, 4, 4, 1, 1),
        (b'U', b'X', 2, 2, 4, 4, 4, 2, 2),
        (b'U', b'N', -1, 2, 4, 4, 4, 3, 3),
        (b'L', b'N', 2, -1, 4, 4, 4, 4, 4),
        (b'L', b'N', 4, 2, 3, 4, 4, 7, 7),
        (b'L', b'T', 2, 4, 3, 4, 4, 7, 7),
        (b'U', b'T', 2, 4, 4, 3, 4, 0, 9),
        (b'U', b'N', 4, 2, 4, 4, 3, 10, 12),
    ];
    for (up, tr, n, k, lda, ldb, ldc, pos1, pos2) in cases {
        let mut c = [5.0; 16];
        unsafe { dsyrk_(&ch(up), &ch(tr), &n, &k, &1.0, a.as_ptr(), &lda, &0.0, c.as_mut_ptr(), &ldc) };
        let want = (pos1 != 0).then_some(("DSYRK", pos1));
        assert_eq!(take_last_error(), want);
        if pos1 != 0 {
            assert!(c.iter().all(|&v| v == 5.0));
        }
        let mut c = [5.0; 16];
        unsafe {
            dsyr2k_(
                &ch(up),
                &ch(tr),
                &n,
                &k,
                &1.0,
                a.as_ptr(),
                &lda,
                a.as_ptr(),
                &ldb,
                &0.0,
                c.as_mut_ptr(),
                &ldc,
            )
        };
        assert_eq!(take_last_error(), Some(("DSYR2K", pos2)));
        assert!(c.iter().all(|&v| v == 5.0));
    }
}
