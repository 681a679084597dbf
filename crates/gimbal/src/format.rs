//! Number formatting for tables and axis labels, in the style of engineering papers:
//! `0.01881`, `3.507e-5`, `132.6`.

/// The number of significant digits of every number a command prints in its summary and of the
/// report's tables: one format everywhere ([`num`], [`qty`]), units always written beside.
pub const DIGITS: usize = 4;

/// `x` with [`DIGITS`] significant digits ([`sig`]): `0.01881`, `3.507e-5`, `132.6`, `2.723e5`.
pub fn num(x: f64) -> String {
    sig(x, DIGITS)
}

/// `x` with [`DIGITS`] significant digits and its unit: `0.01881 rad/s`, `13.00 s`.
pub fn qty(x: f64, unit: &str) -> String {
    format!("{} {unit}", num(x))
}

/// `x` with `digits` significant digits: fixed notation for `1e-3 <= |x| < 1e5`, otherwise
/// scientific with a bare exponent (`3.507e-5`, `2.723e5`). Trailing zeros are kept, so a column
/// formatted with the same `digits` shows the same precision throughout. Non-finite values read
/// `n/a` (NaN), `inf` or `-inf`; zero reads `0`.
pub fn sig(x: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if let Some(s) = non_finite(x) {
        return s;
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let a = x.abs();
    // Round first, then decide the notation, so 99999.7 at 4 digits does not print as 100000.
    let exp = decimal_exponent(a, digits);
    if (-3..5).contains(&exp) {
        let decimals = (digits as i32 - 1 - exp).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        let m = x / 10f64.powi(exp);
        format!("{m:.prec$}e{exp}", prec = digits - 1)
    }
}

/// Like [`sig`] but with trailing zeros (and a trailing decimal point) removed: `0.0143`,
/// `5.9e-5`, `165`. Use it to print a value as a paper prints it.
pub fn sig_trim(x: f64, digits: usize) -> String {
    let s = sig(x, digits);
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", trim_zeros(m)),
        None => trim_zeros(&s).to_string(),
    }
}

/// `x` with a fixed number of decimals; `-0.00` prints as `0.00`. Non-finite as in [`sig`].
pub fn fixed(x: f64, decimals: usize) -> String {
    if let Some(s) = non_finite(x) {
        return s;
    }
    let s = format!("{x:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') { s[1..].to_string() } else { s }
}

/// A percentage with one decimal: `0.7531` gives `75.3 %`.
pub fn percent(fraction: f64) -> String {
    if let Some(s) = non_finite(fraction) {
        return s;
    }
    format!("{} %", fixed(100.0 * fraction, 1))
}

/// The tick step a plot axis over `lo..hi` uses when it may show at most `max_ticks` ticks: the
/// smallest step of the 1-2-5 sequence whose multiples inside the range are no more than
/// `max_ticks`. Returns 0 for an empty or non-finite range.
#[cfg_attr(not(feature = "apps"), allow(dead_code))]
pub(crate) fn nice_step(lo: f64, hi: f64, max_ticks: usize) -> f64 {
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) || max_ticks == 0 {
        return 0.0;
    }
    let count = |s: f64| ((hi / s).floor() - (lo / s).ceil()) as i64 + 1;
    let mut step = 10f64.powi(span.log10().ceil() as i32 + 1);
    loop {
        let mut smaller = None;
        for m in [0.5, 0.2, 0.1] {
            let s = step * m;
            if count(s) <= max_ticks as i64 {
                smaller = Some(s);
            } else {
                break;
            }
        }
        match smaller {
            Some(s) if s < step => step = s,
            _ => return step,
        }
        if step < span * 1e-12 {
            return step;
        }
    }
}

/// A formatter for the tick labels of an axis over `lo..hi` with at most `max_ticks` ticks:
/// the decimals of the tick step (so neighbouring labels differ and share a precision),
/// scientific for magnitudes below 1e-3 or from 1e5, never `-0` and never floating-point noise
/// like `0.30000000000000004`.
#[cfg_attr(not(feature = "apps"), allow(dead_code))]
pub(crate) fn tick_formatter(lo: f64, hi: f64, max_ticks: usize) -> impl Fn(&f64) -> String {
    let step = nice_step(lo, hi, max_ticks);
    let mag = lo.abs().max(hi.abs());
    let scientific = mag > 0.0 && !(1e-3..1e5).contains(&mag);
    let decimals = if step > 0.0 { (-(step.log10() + 1e-9).floor()).clamp(0.0, 15.0) as usize } else { 3 };
    move |v: &f64| {
        let v = *v;
        if step == 0.0 {
            return sig_trim(v, 4);
        }
        if v.abs() < step * 1e-6 {
            return "0".to_string();
        }
        if scientific {
            let digits = (v.abs().log10().floor() - (step.log10() + 1e-9).floor()) as i64 + 1;
            return sig_trim(v, digits.clamp(1, 8) as usize);
        }
        // Should the axis pick a finer step than ours, show one more decimal rather than
        // two equal labels.
        let mut d = decimals;
        while d < 15 && ((v * 10f64.powi(d as i32)).round() - v * 10f64.powi(d as i32)).abs() > 1e-6 {
            d += 1;
        }
        fixed(v, d)
    }
}

fn non_finite(x: f64) -> Option<String> {
    if x.is_nan() {
        Some("n/a".to_string())
    } else if x == f64::INFINITY {
        Some("inf".to_string())
    } else if x == f64::NEG_INFINITY {
        Some("-inf".to_string())
    } else {
        None
    }
}

/// The decimal exponent of `a > 0` after rounding to `digits` significant digits.
fn decimal_exponent(a: f64, digits: usize) -> i32 {
    let e = a.log10().floor() as i32;
    let scale = 10f64.powi(digits as i32 - 1 - e);
    let rounded = (a * scale).round() / scale;
    if rounded >= 10f64.powi(e + 1) { e + 1 } else { e }
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { s }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_style() {
        assert_eq!(sig(0.01881, 4), "0.01881");
        assert_eq!(sig(3.507e-5, 4), "3.507e-5");
        assert_eq!(sig(132.5956, 4), "132.6");
        assert_eq!(sig(-68.3903, 4), "-68.39");
        assert_eq!(sig(4.3e-4, 2), "4.3e-4");
        assert_eq!(sig(27225.0, 4), "27225");
        assert_eq!(sig(272250.0, 4), "2.723e5");
        assert_eq!(sig(99999.7, 4), "1.000e5");
        assert_eq!(sig(0.00099996, 4), "0.001000");
        assert_eq!(sig(0.0, 4), "0");
        assert_eq!(sig(f64::NAN, 4), "n/a");
        assert_eq!(sig_trim(0.0143, 4), "0.0143");
        assert_eq!(sig_trim(5.9e-5, 4), "5.9e-5");
        assert_eq!(sig_trim(165.0, 4), "165");
        assert_eq!(fixed(-0.0001, 2), "0.00");
        assert_eq!(percent(0.7531), "75.3 %");
        assert_eq!(qty(13.0, "s"), "13.00 s");
        assert_eq!(num(-0.000_123_456), "-1.235e-4");
    }

    #[test]
    fn ticks() {
        assert_eq!(nice_step(0.0, 13.0, 10), 2.0);
        assert_eq!(nice_step(0.0, 13.0, 14), 1.0);
        assert_eq!(nice_step(-0.4, 0.4, 10), 0.1);
        let f = tick_formatter(-0.4, 0.4, 10);
        assert_eq!(f(&0.30000000000000004), "0.3");
        assert_eq!(f(&-1e-17), "0");
        let f = tick_formatter(-0.4, 0.4, 5);
        assert_eq!(f(&0.2), "0.2");
        let f = tick_formatter(0.0, 13.0, 10);
        assert_eq!(f(&2.0), "2");
        assert_eq!(f(&2.5), "2.5", "a finer step than expected still gives distinct labels");
        let f = tick_formatter(-0.25, 0.25, 12);
        assert_eq!(nice_step(-0.25, 0.25, 12), 0.05);
        assert_eq!(f(&0.05), "0.05");
        assert_eq!(f(&0.1), "0.10");
        let f = tick_formatter(0.0, 4e-5, 10);
        assert_eq!(f(&2e-5), "2e-5");
        assert_eq!(f(&2.5e-5), "2.5e-5");
    }
}
