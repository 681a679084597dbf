//! Test helpers: a deterministic RNG, padded column-major matrices, and naive reference
//! implementations written independently of the crate under test.
#![allow(dead_code)]

/// SplitMix64: tiny, deterministic, good enough for test data.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [-1, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    /// Uniform integer in lo..=hi.
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }
    /// A flag letter, randomly upper or lower case.
    pub fn case(&mut self, c: u8) -> u8 {
        if self.next_u64() & 1 == 0 { c.to_ascii_lowercase() } else { c }
    }
}

/// Column-major matrix with leading dimension `ld >= rows`; the padding rows hold NaN so that a
/// routine reading them produces NaN, and writing them is detectable.
#[derive(Clone, Debug)]
pub struct Mat {
    pub rows: usize,
    pub cols: usize,
    pub ld: usize,
    pub data: Vec<f64>,
}

impl Mat {
    pub fn filled(rows: usize, cols: usize, pad: usize, v: f64) -> Mat {
        let ld = (rows + pad).max(1);
        let mut data = vec![f64::NAN; ld * cols.max(1)];
        for j in 0..cols {
            for i in 0..rows {
                data[i + j * ld] = v;
            }
        }
        Mat { rows, cols, ld, data }
    }
    pub fn random(rng: &mut Rng, rows: usize, cols: usize, pad: usize) -> Mat {
        let mut m = Mat::filled(rows, cols, pad, 0.0);
        for j in 0..cols {
            for i in 0..rows {
                m.set(i, j, rng.uniform());
            }
        }
        m
    }
    /// Random entries, with a random padding of 0..=max_pad rows.
    pub fn random_padded(rng: &mut Rng, rows: usize, cols: usize, max_pad: usize) -> Mat {
        let pad = rng.int(0, max_pad);
        Mat::random(rng, rows, cols, pad)
    }
    pub fn from_fn(rows: usize, cols: usize, pad: usize, f: impl Fn(usize, usize) -> f64) -> Mat {
        let mut m = Mat::filled(rows, cols, pad, 0.0);
        for j in 0..cols {
            for i in 0..rows {
                m.set(i, j, f(i, j));
            }
        }
        m
    }
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i + j * self.ld]
    }
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        self.data[i + j * self.ld] = v;
    }
    pub fn ld(&self) -> i32 {
        self.ld as i32
    }
    /// Largest absolute entry (of the logical part).
    pub fn amax(&self) -> f64 {
        let mut a: f64 = 0.0;
        for j in 0..self.cols {
            for i in 0..self.rows {
                a = a.max(self.get(i, j).abs());
            }
        }
        a
    }
    /// Every padding element still NaN (never written).
    pub fn padding_untouched(&self) -> bool {
        (0..self.cols).all(|j| (self.rows..self.ld).all(|i| self.data[i + j * self.ld].is_nan()))
    }
    pub fn transpose(&self) -> Mat {
        Mat::from_fn(self.cols, self.rows, 0, |i, j| self.get(j, i))
    }
}

/// Naive product of plain matrices.
pub fn matmul(a: &Mat, b: &Mat) -> Mat {
    assert_eq!(a.cols, b.rows);
    Mat::from_fn(a.rows, b.cols, 0, |i, j| (0..a.cols).map(|p| a.get(i, p) * b.get(p, j)).sum())
}

/// `|got - want| <= tol * max(1, |want|)`, with a readable failure.
#[track_caller]
pub fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
    let err = (got - want).abs();
    assert!(err <= tol * want.abs().max(1.0), "{what}: got {got:e}, want {want:e} (err {err:e})");
}

/// Bitwise equality of two floats (so that NaN equals the same NaN).
pub fn same_bits(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits()
}

/// Random orthogonal `n x n` matrix (modified Gram-Schmidt, done twice, on a random matrix).
pub fn random_orthogonal(rng: &mut Rng, n: usize) -> Mat {
    let mut q = Mat::random(rng, n, n, 0);
    for j in 0..n {
        for _ in 0..2 {
            for p in 0..j {
                let d: f64 = (0..n).map(|i| q.get(i, p) * q.get(i, j)).sum();
                for i in 0..n {
                    let v = q.get(i, j) - d * q.get(i, p);
                    q.set(i, j, v);
                }
            }
        }
        let nrm = (0..n).map(|i| q.get(i, j).powi(2)).sum::<f64>().sqrt();
        for i in 0..n {
            let v = q.get(i, j) / nrm;
            q.set(i, j, v);
        }
    }
    q
}

/// Eigenvalues (ascending) of a symmetric matrix by the cyclic Jacobi method.
pub fn jacobi_eigenvalues(a: &Mat) -> Vec<f64> {
    let n = a.rows;
    let mut m = Mat::from_fn(n, n, 0, |i, j| a.get(i, j));
    let frob2: f64 = m.data.iter().map(|x| x * x).sum();
    for _sweep in 0..100 {
        let mut off = 0.0;
        for q in 0..n {
            for p in 0..q {
                off += m.get(p, q).powi(2);
            }
        }
        if off == 0.0 || off <= 1e-36 * frob2 {
            break;
        }
        for q in 1..n {
            for p in 0..q {
                let apq = m.get(p, q);
                if apq == 0.0 {
                    continue;
                }
                let theta = (m.get(q, q) - m.get(p, p)) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (kp, kq) = (m.get(k, p), m.get(k, q));
                    m.set(k, p, c * kp - s * kq);
                    m.set(k, q, s * kp + c * kq);
                }
                for k in 0..n {
                    let (pk, qk) = (m.get(p, k), m.get(q, k));
                    m.set(p, k, c * pk - s * qk);
                    m.set(q, k, s * pk + c * qk);
                }
            }
        }
    }
    let mut w: Vec<f64> = (0..n).map(|i| m.get(i, i)).collect();
    w.sort_by(f64::total_cmp);
    w
}

/// Singular values (descending) of `a`, independently of the crate's one-sided Jacobi SVD: the
/// `min(m, n)` largest eigenvalues of the symmetric Jordan-Wielandt matrix `[0 A; A^T 0]`
/// (whose spectrum is `+-s_i` plus `|m - n|` zeros), by nalgebra's symmetric QR.
pub fn reference_singular_values(a: &Mat) -> Vec<f64> {
    let (m, n) = (a.rows, a.cols);
    let jw = nalgebra::DMatrix::from_fn(m + n, m + n, |i, j| {
        if i < m && j >= m {
            a.get(i, j - m)
        } else if i >= m && j < m {
            a.get(j, i - m)
        } else {
            0.0
        }
    });
    let mut w: Vec<f64> = nalgebra::SymmetricEigen::new(jw).eigenvalues.iter().copied().collect();
    w.sort_by(|x, y| y.total_cmp(x));
    w.truncate(m.min(n));
    w.iter().map(|x| x.max(0.0)).collect()
}

/// Naive Cholesky `A = L L^T` (lower factor, full matrix with zeros above), or `None`.
pub fn naive_cholesky(a: &Mat) -> Option<Mat> {
    let n = a.rows;
    let mut l = Mat::filled(n, n, 0, 0.0);
    for j in 0..n {
        let d = a.get(j, j) - (0..j).map(|p| l.get(j, p).powi(2)).sum::<f64>();
        if d <= 0.0 || d.is_nan() {
            return None;
        }
        l.set(j, j, d.sqrt());
        for i in j + 1..n {
            let v = (a.get(i, j) - (0..j).map(|p| l.get(i, p) * l.get(j, p)).sum::<f64>()) / l.get(j, j);
            l.set(i, j, v);
        }
    }
    Some(l)
}

/// A random symmetric positive definite matrix `B B^T + n I`.
pub fn random_spd(rng: &mut Rng, n: usize, pad: usize) -> Mat {
    let b = Mat::random(rng, n, n, 0);
    let bbt = matmul(&b, &b.transpose());
    Mat::from_fn(n, n, pad, |i, j| bbt.get(i, j) + if i == j { n as f64 } else { 0.0 })
}

/// A random symmetric matrix.
pub fn random_symmetric(rng: &mut Rng, n: usize, pad: usize) -> Mat {
    let b = Mat::random(rng, n, n, 0);
    Mat::from_fn(n, n, pad, |i, j| b.get(i.min(j), i.max(j)))
}
