//! The library's seeded random numbers, written here from the published algorithms: SplitMix64
//! (Steele, Lea and Flood 2014), which also drives the sensor noise of the closed loop
//! ([`crate::control::NoiseSource`]), and xoshiro256** (Blackman and Vigna) seeded through it for
//! reproducible Monte-Carlo runs.
//!
//! Every run `g` of a verification draws from its own stream `Rng::for_run(seed, g)`, which
//! depends on the base seed and the global run index only: results do not depend on the thread
//! count, the order the runs are scheduled in, or the shard split.

/// SplitMix64's output function (a bijective 64-bit mixer).
#[inline]
pub(crate) fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

const GOLDEN_GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// SplitMix64: a 64-bit counter passed through `mix64`. Used to expand one seed into the state of
/// [`Rng`].
#[derive(Debug, Clone)]
pub(crate) struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator starting at `seed`.
    pub(crate) fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next output.
    #[inline]
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(GOLDEN_GAMMA);
        mix64(self.0)
    }
}

/// The 64-bit seed of run `index` under base seed `seed`: `mix64(mix64(seed) + mix64(index + 1))`
/// (wrapping). Printed in the run tables so a single run can be recognised and replayed.
pub(crate) fn run_seed(seed: u64, index: u64) -> u64 {
    mix64(mix64(seed).wrapping_add(mix64(index.wrapping_add(1))))
}

/// xoshiro256**: a fast generator with 256 bits of state, period 2^256 - 1.
#[derive(Debug, Clone)]
#[cfg_attr(not(feature = "apps"), allow(dead_code))]
pub struct Rng {
    s: [u64; 4],
    spare_normal: Option<f64>,
}

#[cfg_attr(not(feature = "apps"), allow(dead_code))]
impl Rng {
    /// A generator whose state is expanded from `seed` by SplitMix64 (never the all-zero state).
    pub fn from_seed(seed: u64) -> Self {
        let mut sm = SplitMix64::new(seed);
        let s = [sm.next_u64(), sm.next_u64(), sm.next_u64(), sm.next_u64()];
        debug_assert!(s.iter().any(|&w| w != 0));
        Rng { s, spare_normal: None }
    }

    /// The stream of run `index` under base seed `seed` (see [`run_seed`]).
    pub(crate) fn for_run(seed: u64, index: u64) -> Self {
        Rng::from_seed(run_seed(seed, index))
    }

    /// The next 64 random bits.
    #[inline]
    pub(crate) fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform on `[0, 1)` with 53 random bits.
    #[inline]
    pub(crate) fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform on `[lo, hi)`.
    #[inline]
    pub fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Log-uniform on `[lo, hi)`, `0 < lo <= hi`.
    pub(crate) fn log_uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.uniform()).exp()
    }

    /// A uniform index in `0..n` (`n > 0`), by rejection (no modulo bias).
    pub(crate) fn below(&mut self, n: u64) -> u64 {
        assert!(n > 0);
        let zone = u64::MAX - u64::MAX % n;
        loop {
            let v = self.next_u64();
            if v < zone {
                return v % n;
            }
        }
    }

    /// A standard normal deviate (Marsaglia's polar method; the second deviate of each pair is
    /// kept for the next call).
    pub(crate) fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        loop {
            let u = 2.0 * self.uniform() - 1.0;
            let v = 2.0 * self.uniform() - 1.0;
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                let f = (-2.0 * s.ln() / s).sqrt();
                self.spare_normal = Some(v * f);
                return u * f;
            }
        }
    }

    /// A direction uniform on the unit sphere of R^n (a normalised standard normal vector).
    pub(crate) fn unit_vector(&mut self, n: usize) -> Vec<f64> {
        loop {
            let v: Vec<f64> = (0..n).map(|_| self.normal()).collect();
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm > 1e-12 {
                return v.into_iter().map(|x| x / norm).collect();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_reference_values() {
        // SplitMix64 seeded with 0: the first outputs of the reference implementation.
        let mut sm = SplitMix64::new(0);
        assert_eq!(sm.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(sm.next_u64(), 0x6e78_9e6a_a1b9_65f4);
    }

    #[test]
    fn streams_depend_on_seed_and_index_only() {
        let a: Vec<u64> = (0..5).map(|_| Rng::for_run(7, 3).next_u64()).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        assert_ne!(Rng::for_run(7, 3).next_u64(), Rng::for_run(7, 4).next_u64());
        assert_ne!(Rng::for_run(7, 3).next_u64(), Rng::for_run(8, 3).next_u64());
    }

    #[test]
    fn moments_are_right() {
        let mut r = Rng::from_seed(42);
        let n = 200_000;
        let (mut m, mut m2, mut u) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let z = r.normal();
            m += z;
            m2 += z * z;
            u += r.uniform();
        }
        let n = n as f64;
        assert!((m / n).abs() < 0.01);
        assert!((m2 / n - 1.0).abs() < 0.01);
        assert!((u / n - 0.5).abs() < 0.005);
        let mut counts = [0u32; 3];
        for _ in 0..30_000 {
            counts[r.below(3) as usize] += 1;
        }
        assert!(counts.iter().all(|&c| (c as i32 - 10_000).abs() < 400), "{counts:?}");
    }
}
