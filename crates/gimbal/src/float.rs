//! Round-trip float text: the one writer behind every CSV and table the project writes.
//!
//! A number is written with the fewest significant digits that read back to the same `f64`
//! (shortest round-trip), as plain decimals where that is short and in exponent notation for the
//! very small and very large. The text is what `format!("{v}")` or `format!("{v:e}")` prints; the
//! digits come from [`zmij`] (the shortest, closest digits, as the standard library's, several
//! times faster, and already a dependency of `serde_json`), laid out here in the standard
//! library's forms. Where the value could lie exactly halfway between two shortest candidates
//! (zmij may then take the lower last digit where the standard library takes the upper one: about
//! 1 value in 10,000 of random bit patterns, values with a short binary expansion such as
//! 789047698662240.25), the standard library writes it, so the text is the standard library's for
//! every value (tested on 1.2 million values). Two layouts ([`Style`]) keep the two existing formats:
//! trajectory CSVs switch to exponents outside `[1e-4, 1e15)`, shard tables outside `[1e-5, 1e16)`.
//! Non-finite values print as `NaN`, `inf`, `-inf` in both, and zero keeps its sign (`-0`).

/// Where plain decimals are used: `lo <= |v| < hi` (and zero); exponent notation elsewhere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    lo: f64,
    hi: f64,
}

/// Trajectory CSVs (`gimbal simulate`, `gimbal reproduce`): plain in `[1e-4, 1e15)`.
pub(crate) const CSV: Style = Style { lo: 1e-4, hi: 1e15 };

/// Shard tables and manifests (`gimbal verify`, `gimbal sweep`): plain in `[1e-5, 1e16)`.
pub(crate) const TABLE: Style = Style { lo: 1e-5, hi: 1e16 };

/// Appends `v` to `out` in `style` (see the module documentation).
#[inline]
pub(crate) fn push(out: &mut String, v: f64, style: Style) {
    if !v.is_finite() {
        out.push_str(if v.is_nan() {
            "NaN"
        } else if v > 0.0 {
            "inf"
        } else {
            "-inf"
        });
        return;
    }
    if v == 0.0 {
        out.push_str(if v.is_sign_negative() { "-0" } else { "0" });
        return;
    }
    let mut buf = zmij::Buffer::new();
    let text = buf.format_finite(v);
    let a = v.abs();
    let plain_range = a >= style.lo && a < style.hi;
    if plain_range && !text.as_bytes().contains(&b'e') {
        // zmij's plain form is the standard library's but for a trailing `.0` on integers
        let (int, frac) = text.split_once('.').unwrap_or((text, ""));
        let last_digit = if frac == "0" || frac.is_empty() {
            (int.len() - int.trim_end_matches('0').len()) as i32
        } else {
            -(frac.len() as i32)
        };
        if tie_possible(v, last_digit) {
            return push_std(out, v, plain_range);
        }
        out.push_str(text.strip_suffix(".0").unwrap_or(text));
        return;
    }
    let (negative, d, exp) = decompose(text);
    if tie_possible(v, exp - (d.len as i32 - 1)) {
        return push_std(out, v, plain_range);
    }
    // laid out on the stack and appended at once: at most 25 bytes (sign, `0.0000`, 17 digits)
    let mut o = [0u8; 32];
    let mut n = 0;
    if negative {
        o[0] = b'-';
        n = 1;
    }
    let digits = &d.bytes[..d.len];
    if a >= style.lo && a < style.hi {
        // `{}`: all digits in place, no exponent, no trailing `.0`
        let len = d.len as i32;
        if exp < 0 {
            let zeros = (-exp - 1) as usize;
            o[n..n + 2].copy_from_slice(b"0.");
            o[n + 2..n + 2 + zeros].fill(b'0');
            n += 2 + zeros;
            o[n..n + d.len].copy_from_slice(digits);
            n += d.len;
        } else if exp + 1 >= len {
            let zeros = (exp + 1 - len) as usize;
            o[n..n + d.len].copy_from_slice(digits);
            n += d.len;
            o[n..n + zeros].fill(b'0');
            n += zeros;
        } else {
            let k = (exp + 1) as usize;
            o[n..n + k].copy_from_slice(&digits[..k]);
            o[n + k] = b'.';
            o[n + k + 1..n + d.len + 1].copy_from_slice(&digits[k..]);
            n += d.len + 1;
        }
    } else {
        // `{:e}`: `d.ddde-5`, `de20`
        o[n] = digits[0];
        n += 1;
        if d.len > 1 {
            o[n] = b'.';
            o[n + 1..n + d.len].copy_from_slice(&digits[1..]);
            n += d.len;
        }
        o[n] = b'e';
        n += 1;
        let mut e = itoa::Buffer::new();
        let e = e.format(exp).as_bytes();
        o[n..n + e.len()].copy_from_slice(e);
        n += e.len();
    }
    out.push_str(std::str::from_utf8(&o[..n]).unwrap_or_default());
}

/// Whether `v` can lie exactly halfway between two shortest candidates whose last digit has
/// place value `10^last_digit`: such a midpoint is an odd multiple of `2^(last_digit - 1)`, so
/// the lowest set bit of `v` must be that one. Then the standard library decides the digits (it
/// rounds the tie up; zmij may not), so the text stays the standard library's in every case.
#[inline]
fn tie_possible(v: f64, last_digit: i32) -> bool {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    let (m, e) = if biased == 0 { (fraction, -1074) } else { (fraction | (1u64 << 52), biased - 1075) };
    e + m.trailing_zeros() as i32 == last_digit - 1
}

/// The standard library's text (the rare case of [`tie_possible`]).
#[cold]
fn push_std(out: &mut String, v: f64, plain: bool) {
    use std::fmt::Write as _;
    let _ = if plain { write!(out, "{v}") } else { write!(out, "{v:e}") };
}

/// The text of `v` in `style`.
pub fn to_string(v: f64, style: Style) -> String {
    let mut s = String::with_capacity(24);
    push(&mut s, v, style);
    s
}

/// The significant digits of a finite non-zero number's text (no leading or trailing zeros, at
/// most 17) and its decimal exponent `e` (value = d.ddd x 10^e).
#[inline]
fn decompose(text: &str) -> (bool, Digits, i32) {
    let b = text.as_bytes();
    let (negative, mut i) = if b.first() == Some(&b'-') { (true, 1) } else { (false, 0) };
    let mut d = Digits { bytes: [0; 24], len: 0 };
    // position of the decimal point relative to the first significant digit
    let mut point: i32 = 0;
    let mut seen_point = false;
    let mut started = false;
    while i < b.len() {
        let c = b[i];
        match c {
            b'0'..=b'9' => {
                if c != b'0' || started {
                    started = true;
                    if d.len < d.bytes.len() {
                        d.bytes[d.len] = c;
                        d.len += 1;
                    }
                    if !seen_point {
                        point += 1;
                    }
                } else if seen_point {
                    point -= 1;
                }
            }
            b'.' => seen_point = true,
            _ => break,
        }
        i += 1;
    }
    let mut exp: i32 = 0;
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        let neg = i < b.len() && b[i] == b'-';
        if i < b.len() && (b[i] == b'-' || b[i] == b'+') {
            i += 1;
        }
        while i < b.len() {
            exp = exp * 10 + i32::from(b[i].wrapping_sub(b'0'));
            i += 1;
        }
        if neg {
            exp = -exp;
        }
    }
    while d.len > 1 && d.bytes[d.len - 1] == b'0' {
        d.len -= 1;
    }
    (negative, d, exp + point - 1)
}

struct Digits {
    bytes: [u8; 24],
    len: usize,
}

/// `v` rounded to 12 significant digits (as `format!("{v:.11e}")` read back, without allocating):
/// grid times like `3 * 1e-3` print as `0.003`, not `0.0030000000000000005`.
pub fn round_significant(v: f64) -> f64 {
    use std::fmt::Write as _;
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let mut buf = StackText { bytes: [0; 40], len: 0 };
    if write!(buf, "{v:.11e}").is_err() {
        return v;
    }
    std::str::from_utf8(&buf.bytes[..buf.len]).ok().and_then(|s| s.parse().ok()).unwrap_or(v)
}

/// A small fixed text buffer (a `{:.11e}` float needs at most 24 bytes).
struct StackText {
    bytes: [u8; 40],
    len: usize,
}

impl std::fmt::Write for StackText {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(std::fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// Formats a float for shard tables, JSON summaries and messages ([`TABLE`]): Rust's shortest representation that reads back to
/// the same `f64` (`{}`), switching to exponent form (`{:e}`, also shortest round-trip) outside
/// `1e-5 <= |x| < 1e16` so that no field gets hundreds of digits. Non-finite values are written
/// `NaN`, `inf`, `-inf`. Independent of locale and thread.
pub(crate) fn fmt_f64(x: f64) -> String {
    let mut s = String::new();
    push_f64(&mut s, x);
    s
}

/// Appends [`fmt_f64`] of `x` to `out`.
#[inline]
pub(crate) fn push_f64(out: &mut String, x: f64) {
    push(out, x, TABLE);
}

/// Reads a float written by [`fmt_f64`].
#[cfg_attr(not(feature = "apps"), allow(dead_code))]
pub(crate) fn parse_f64(s: &str) -> Option<f64> {
    match s {
        "NaN" => Some(f64::NAN),
        "inf" => Some(f64::INFINITY),
        "-inf" => Some(f64::NEG_INFINITY),
        _ => s.parse().ok(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The text the standard library gives for `style`: the reference this writer must equal.
    fn reference(v: f64, style: Style) -> String {
        let a = v.abs();
        if v.is_nan() {
            "NaN".into()
        } else if a == 0.0 || (style.lo..style.hi).contains(&a) {
            format!("{v}")
        } else {
            format!("{v:e}")
        }
    }

    /// Checks `v` in both styles; returns how many texts differ from the standard library's only in
    /// the last digit (an exact tie, both reading back to `v`; any other difference fails).
    fn check(v: f64) -> usize {
        let mut ties = 0;
        for style in [CSV, TABLE] {
            let got = to_string(v, style);
            let want = reference(v, style);
            if v.is_finite() {
                assert_eq!(got.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{got}");
            }
            if got != want {
                let digits = |s: &str| s.split('e').next().unwrap_or("").replace(['-', '.'], "");
                let (g, w) = (digits(&got), digits(&want));
                let last_differs = g.len() == w.len() && g[..g.len() - 1] == w[..w.len() - 1];
                assert!(last_differs, "bits {:#x}: {got} vs {want}", v.to_bits());
                ties += 1;
            }
        }
        ties
    }

    #[test]
    fn special_values_and_edges() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-4,
            9.999999999999999e-5,
            1e-5,
            1e15,
            999999999999999.9,
            1e16,
            1e20,
            1e21,
            1e22,
            1e23,
            123456.0,
            0.003,
            0.0030000000000000005,
            1.0 / 3.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            -2.5e-310,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            4.35,
            0.30000000000000004,
            100.0,
            1.5e-7,
            f64::from_bits(0x4306_6d13_de51_1b02), // 789047698662240.25, a tie
            f64::from_bits(0x4317_9085_685d_83c9), // 1658206780088562.25, a tie
        ] {
            assert_eq!(check(v), 0, "{v}");
        }
    }

    #[test]
    fn equals_the_standard_library_on_random_values() {
        // xorshift: random bit patterns (every exponent) and values of the sizes a run writes
        let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let mut ties = 0;
        for _ in 0..200_000 {
            let bits = next();
            ties += check(f64::from_bits(bits));
            let u = (bits >> 11) as f64 / (1u64 << 53) as f64;
            let scale = 10f64.powi((next() % 24) as i32 - 12);
            ties += check((u - 0.5) * scale);
            ties += check((next() % 200_000) as f64 * 1e-4);
        }
        assert_eq!(ties, 0, "{ties} texts differ in the last digit (exact ties) in 1.2 million");
    }

    #[test]
    fn rounding_to_twelve_digits() {
        assert_eq!(round_significant(3.0 * 1e-3), 0.003);
        assert_eq!(round_significant(0.0030000000000000005), 0.003);
        assert_eq!(round_significant(-0.0), -0.0);
        assert!(round_significant(f64::NAN).is_nan());
        for k in 0..20_000u64 {
            let t = k as f64 * 1e-4;
            assert_eq!(round_significant(t), format!("{t:.11e}").parse::<f64>().unwrap());
        }
    }

    #[test]
    fn float_format_round_trips() {
        for x in
            [0.0, -0.0, 1.0, 165.0, 0.1, 1.0 / 3.0, 1e-7, 6.02e23, -2.5e-300, f64::MAX, f64::MIN_POSITIVE]
        {
            let s = fmt_f64(x);
            assert_eq!(parse_f64(&s).unwrap().to_bits(), x.to_bits(), "{x} -> {s}");
            assert!(s.len() < 30, "{s}");
        }
        assert_eq!(fmt_f64(165.0), "165");
        assert_eq!(fmt_f64(0.25), "0.25");
        assert_eq!(fmt_f64(1e-7), "1e-7");
        assert!(parse_f64(&fmt_f64(f64::NAN)).unwrap().is_nan());
    }
}
