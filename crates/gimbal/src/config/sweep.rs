//! The sweep file: a design space to explore, as a grid (Cartesian product of axes) or an explicit
//! list of points over the design settings, on top of base settings written like a design file.
//!
//! ```toml
//! # Base settings: any key of a design file (config/design.rs); missing keys take the paper's
//! # setting. A relative `gimbal` path is relative to this file.
//! [base]
//! alpha = 0.2
//!
//! # Either a grid ...
//! [grid]
//! c2 = { start = 2.0, stop = 400.0, count = 100, scale = "log" }   # or "lin" (the default)
//! alpha = [0.1, 0.2, 0.4]                                          # or a list
//! # theta_deg = 20.0                                               # or a single value
//! # theta_range_deg = [[-10.0, 10.0], [-30.0, 30.0]]               # ranges of theta (8 vertices)
//! # mode = ["feasibility", "max-margin"]
//!
//! # ... or a list of points (each sets some of the axis keys)
//! # [[points]]
//! # c2 = 165.0
//! # theta_range_deg = [-10.0, 10.0]
//!
//! [figures]                  # optional
//! rejection_hz = 3.0         # frequency of the disturbance-rejection figure (the paper's 3 Hz)
//! experiments = false        # also run the paper's closed-loop experiments at every point
//! ```
//!
//! Axes: `c1`, `c2`, `alpha`, `T`, `d`, `omega_ax0`, `omega_ay0` (rad/s), `theta_deg` (a fixed
//! elevation) or `theta_range_deg` (`[min, max]` pairs), `mode`. An axis that the grid or a point
//! sets must not also be set in `[base]` (the theta keys count as one axis).
//!
//! Grid order (the global point index): the Cartesian product with the **last** axis of
//! `AXES` varying fastest, i.e. `c2` fastest, then `alpha`, `c1`, `T`, `d`, `omega_ax0`,
//! `omega_ay0`, theta, `mode` slowest. An explicit list keeps its order.
//!
//! Interior range values are rounded to 15 significant digits (`0.7 / 7` is `0.1`).
//!
//! Limits: at most `MAX_POINTS` (100,000) points; every number finite; a `log` range needs
//! `0 < start`, `0 < stop`; `count >= 1` (`count = 1` is `start`); `|theta| < 90` deg.

use super::check;
use super::read_toml;
use crate::error::{Error, Result};
use crate::float::fmt_f64;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The largest number of points a sweep may have.
pub(crate) const MAX_POINTS: usize = 100_000;

/// The highest frequency of the disturbance-rejection figure, Hz (far above any gimbal loop).
pub const MAX_REJECTION_HZ: f64 = 1e5;

/// The axis names, slowest-varying first (see the module documentation).
pub(crate) const AXES: [&str; 9] = ["mode", "theta", "omega_ay0", "omega_ax0", "d", "T", "c1", "alpha", "c2"];

/// A numeric axis as written: one value, a list, or a range.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum NumAxis {
    /// A single value.
    One(f64),
    /// An explicit list.
    List(Vec<f64>),
    /// `{ start, stop, count, scale }`.
    Range(RangeSpec),
}

/// `{ start, stop, count, scale = "lin" | "log" }`: `count` values from `start` to `stop`
/// inclusive, equally spaced (lin) or with equal ratios (log).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// First value.
    pub start: f64,
    /// Last value (reached exactly).
    pub stop: f64,
    /// Number of values, >= 1.
    pub count: usize,
    /// Spacing.
    #[serde(default)]
    pub scale: Scale,
}

/// Spacing of a range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// Equal steps.
    #[default]
    Lin,
    /// Equal ratios (start and stop > 0).
    Log,
}

/// A string axis: one value or a list.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum StrAxis {
    /// A single value.
    One(String),
    /// A list.
    List(Vec<String>),
}

/// A theta-range axis: one `[min, max]` pair or a list of pairs, deg.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum PairAxis {
    /// One pair.
    One([f64; 2]),
    /// A list of pairs.
    List(Vec<[f64; 2]>),
}

/// The `[grid]` table.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridFile {
    /// `x(0)'Rx(0) <= c1^2`.
    pub c1: Option<NumAxis>,
    /// `x'Rx < c2^2`.
    pub c2: Option<NumAxis>,
    /// alpha, 1/s.
    pub alpha: Option<NumAxis>,
    /// T, s.
    #[serde(rename = "T")]
    pub t: Option<NumAxis>,
    /// d.
    pub d: Option<NumAxis>,
    /// rad/s.
    pub omega_ax0: Option<NumAxis>,
    /// rad/s.
    pub omega_ay0: Option<NumAxis>,
    /// Fixed elevation, deg.
    pub theta_deg: Option<NumAxis>,
    /// Elevation ranges, deg.
    pub theta_range_deg: Option<PairAxis>,
    /// Design modes.
    pub mode: Option<StrAxis>,
}

/// One entry of `[[points]]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointFile {
    /// c1.
    pub c1: Option<f64>,
    /// c2.
    pub c2: Option<f64>,
    /// alpha, 1/s.
    pub alpha: Option<f64>,
    /// T, s.
    #[serde(rename = "T")]
    pub t: Option<f64>,
    /// d.
    pub d: Option<f64>,
    /// rad/s.
    pub omega_ax0: Option<f64>,
    /// rad/s.
    pub omega_ay0: Option<f64>,
    /// deg.
    pub theta_deg: Option<f64>,
    /// `[min, max]`, deg.
    pub theta_range_deg: Option<[f64; 2]>,
    /// Design mode.
    pub mode: Option<String>,
}

/// The `[figures]` table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FiguresFile {
    /// Frequency of the disturbance-rejection figure, Hz.
    pub rejection_hz: f64,
    /// Run the paper's closed-loop experiments (pitch and yaw tracking) at every feasible point.
    pub experiments: bool,
}

impl Default for FiguresFile {
    fn default() -> Self {
        FiguresFile { rejection_hz: 3.0, experiments: false }
    }
}

/// A sweep file as written.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// A name for reports (defaults to the file stem).
    pub name: Option<String>,
    /// Base design settings (design-file keys).
    pub base: Option<toml::Table>,
    /// A grid.
    pub grid: Option<GridFile>,
    /// An explicit list.
    pub points: Option<Vec<PointFile>>,
    /// Figures.
    pub figures: Option<FiguresFile>,
}

/// The elevation setting of a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ThetaSetting {
    /// A fixed elevation, deg.
    Fixed(f64),
    /// A range `[min, max]`, deg.
    Range(f64, f64),
}

/// One point of the design space: the axis values it sets (the rest come from the base).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SweepPoint {
    /// c1.
    pub c1: Option<f64>,
    /// c2.
    pub c2: Option<f64>,
    /// alpha, 1/s.
    pub alpha: Option<f64>,
    /// T, s.
    pub t: Option<f64>,
    /// d.
    pub d: Option<f64>,
    /// rad/s.
    pub omega_ax0: Option<f64>,
    /// rad/s.
    pub omega_ay0: Option<f64>,
    /// Elevation.
    pub theta: Option<ThetaSetting>,
    /// Design mode name.
    pub mode: Option<String>,
}

impl SweepPoint {
    /// The design-file keys this point sets, as a TOML table (to be laid over the base).
    pub(crate) fn design_keys(&self) -> toml::Table {
        let mut t = toml::Table::new();
        let mut put = |k: &str, v: Option<f64>| {
            if let Some(v) = v {
                t.insert(k.into(), toml::Value::Float(v));
            }
        };
        put("c1", self.c1);
        put("c2", self.c2);
        put("alpha", self.alpha);
        put("T", self.t);
        put("d", self.d);
        put("omega_ax0", self.omega_ax0);
        put("omega_ay0", self.omega_ay0);
        match self.theta {
            Some(ThetaSetting::Fixed(v)) => {
                t.insert("theta_deg".into(), toml::Value::Float(v));
            }
            Some(ThetaSetting::Range(lo, hi)) => {
                t.insert("theta_min_deg".into(), toml::Value::Float(lo));
                t.insert("theta_max_deg".into(), toml::Value::Float(hi));
            }
            None => {}
        }
        if let Some(m) = &self.mode {
            t.insert("mode".into(), toml::Value::String(m.clone()));
        }
        t
    }

    /// A short description for messages, e.g. `c2 = 165, alpha = 0.2`.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        for (k, v) in self.design_keys() {
            parts.push(match v {
                toml::Value::Float(f) => format!("{k} = {}", fmt_f64(f)),
                other => format!("{k} = {other}"),
            });
        }
        if parts.is_empty() { "the base settings".into() } else { parts.join(", ") }
    }
}

/// A sweep, read and validated: the points in global-index order and the base settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Name for reports.
    pub name: String,
    /// The base design keys.
    pub base: toml::Table,
    /// Directory against which a relative gimbal path in the base is resolved.
    pub base_dir: PathBuf,
    /// The points, in global-index order.
    pub points: Vec<SweepPoint>,
    /// For a grid: the axes with their values (slowest first), for plots; empty for a list.
    pub grid_axes: Vec<(String, usize)>,
    /// Figures settings.
    pub figures: FiguresFile,
    /// The file it came from.
    pub source: Option<PathBuf>,
}

/// Reads and validates a sweep file.
pub fn load_sweep(path: &Path) -> Result<Sweep> {
    let f: SweepFile = read_toml(path)?;
    let base_dir =
        path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_path_buf();
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "sweep".into());
    f.resolve(Some(path), base_dir, name)
}

/// Parses and validates sweep TOML text.
pub fn parse_sweep(text: &str, file: Option<&Path>, base_dir: &Path) -> Result<Sweep> {
    let f: SweepFile = super::parse_toml(text, file)?;
    f.resolve(file, base_dir.to_path_buf(), "sweep".into())
}

/// Rounds an interior range value to 15 significant digits, so that `0.7 / 7` reads `0.1` and not
/// `0.09999999999999999` (the ends are kept exactly as written).
fn snap(v: f64) -> f64 {
    format!("{v:.14e}").parse().unwrap_or(v)
}

fn num_values(file: Option<&Path>, field: &str, axis: &NumAxis) -> Result<Vec<f64>> {
    let values = match axis {
        NumAxis::One(v) => vec![*v],
        NumAxis::List(v) => v.clone(),
        NumAxis::Range(r) => {
            check::finite(file, &format!("{field}.start"), r.start)?;
            check::finite(file, &format!("{field}.stop"), r.stop)?;
            if r.count == 0 || r.count > MAX_POINTS {
                return Err(Error::input(
                    file,
                    format!("{field}.count"),
                    format!("must be in 1..={MAX_POINTS}, got {}", r.count),
                ));
            }
            if r.count == 1 {
                vec![r.start]
            } else {
                let n = (r.count - 1) as f64;
                match r.scale {
                    Scale::Lin => (0..r.count)
                        .map(|k| {
                            if k == 0 {
                                r.start
                            } else if k + 1 == r.count {
                                r.stop
                            } else {
                                snap(r.start + (r.stop - r.start) * k as f64 / n)
                            }
                        })
                        .collect(),
                    Scale::Log => {
                        if !(r.start > 0.0 && r.stop > 0.0) {
                            return Err(Error::input(
                                file,
                                field,
                                format!(
                                    "a log range needs start > 0 and stop > 0, got start = {}, stop = {}",
                                    r.start, r.stop
                                ),
                            ));
                        }
                        let (a, b) = (r.start.ln(), r.stop.ln());
                        (0..r.count)
                            .map(|k| {
                                if k == 0 {
                                    r.start
                                } else if k + 1 == r.count {
                                    r.stop
                                } else {
                                    snap((a + (b - a) * k as f64 / n).exp())
                                }
                            })
                            .collect()
                    }
                }
            }
        }
    };
    if values.is_empty() {
        return Err(Error::input(file, field, "must hold at least one value"));
    }
    if values.len() > MAX_POINTS {
        return Err(Error::input(
            file,
            field,
            format!("holds {} values, at most {MAX_POINTS}", values.len()),
        ));
    }
    for (i, v) in values.iter().enumerate() {
        check::finite(file, &format!("{field}[{i}]"), *v)?;
    }
    Ok(values)
}

fn check_theta_deg(file: Option<&Path>, field: &str, v: f64) -> Result<f64> {
    check::finite(file, field, v)?;
    if v.abs() >= 90.0 {
        return Err(Error::input(file, field, format!("must satisfy |theta| < 90 deg, got {v}")));
    }
    Ok(v)
}

fn check_pair(file: Option<&Path>, field: &str, p: [f64; 2]) -> Result<ThetaSetting> {
    check_theta_deg(file, &format!("{field}[0]"), p[0])?;
    check_theta_deg(file, &format!("{field}[1]"), p[1])?;
    if p[0] > p[1] {
        return Err(Error::input(
            file,
            field,
            format!("must be [min, max] with min <= max, got [{}, {}]", p[0], p[1]),
        ));
    }
    Ok(ThetaSetting::Range(p[0], p[1]))
}

const MODES: [&str; 4] = ["feasibility", "max-margin", "min-c2", "analysis"];

fn check_mode(file: Option<&Path>, field: &str, m: &str) -> Result<String> {
    if MODES.contains(&m) {
        Ok(m.to_string())
    } else {
        Err(Error::input(file, field, format!("must be one of {}, got \"{m}\"", MODES.join(", "))))
    }
}

/// One value of one axis.
#[derive(Debug, Clone)]
enum AxisValue {
    Num(f64),
    Theta(ThetaSetting),
    Str(String),
}

fn set_axis(p: &mut SweepPoint, axis: &str, v: &AxisValue) {
    match (axis, v) {
        ("c1", AxisValue::Num(x)) => p.c1 = Some(*x),
        ("c2", AxisValue::Num(x)) => p.c2 = Some(*x),
        ("alpha", AxisValue::Num(x)) => p.alpha = Some(*x),
        ("T", AxisValue::Num(x)) => p.t = Some(*x),
        ("d", AxisValue::Num(x)) => p.d = Some(*x),
        ("omega_ax0", AxisValue::Num(x)) => p.omega_ax0 = Some(*x),
        ("omega_ay0", AxisValue::Num(x)) => p.omega_ay0 = Some(*x),
        ("theta", AxisValue::Theta(t)) => p.theta = Some(*t),
        ("mode", AxisValue::Str(s)) => p.mode = Some(s.clone()),
        _ => unreachable!("axis {axis} with a value of the wrong type"),
    }
}

/// The design keys an axis sets (the theta axis owns all three theta keys).
fn axis_keys(axis: &str) -> &'static [&'static str] {
    match axis {
        "theta" => &["theta_deg", "theta_min_deg", "theta_max_deg"],
        "c1" => &["c1"],
        "c2" => &["c2"],
        "alpha" => &["alpha"],
        "T" => &["T"],
        "d" => &["d"],
        "omega_ax0" => &["omega_ax0"],
        "omega_ay0" => &["omega_ay0"],
        "mode" => &["mode"],
        _ => &[],
    }
}

impl GridFile {
    fn axes(&self, file: Option<&Path>) -> Result<Vec<(&'static str, Vec<AxisValue>)>> {
        let num =
            |name: &'static str, a: &Option<NumAxis>| -> Result<Option<(&'static str, Vec<AxisValue>)>> {
                let field = format!("grid.{name}");
                Ok(match a {
                    None => None,
                    Some(a) => {
                        Some((name, num_values(file, &field, a)?.into_iter().map(AxisValue::Num).collect()))
                    }
                })
            };
        let mut out = Vec::new();
        // Slowest first, as in AXES.
        if let Some(m) = &self.mode {
            let list = match m {
                StrAxis::One(s) => vec![s.clone()],
                StrAxis::List(l) => l.clone(),
            };
            if list.is_empty() {
                return Err(Error::input(file, "grid.mode", "must hold at least one value"));
            }
            let v = list
                .iter()
                .enumerate()
                .map(|(i, s)| check_mode(file, &format!("grid.mode[{i}]"), s).map(AxisValue::Str))
                .collect::<Result<Vec<_>>>()?;
            out.push(("mode", v));
        }
        match (&self.theta_deg, &self.theta_range_deg) {
            (Some(_), Some(_)) => {
                return Err(Error::input(
                    file,
                    "grid.theta_deg",
                    "give either theta_deg (fixed elevations) or theta_range_deg (ranges), not both",
                ));
            }
            (Some(a), None) => {
                let v = num_values(file, "grid.theta_deg", a)?;
                let v = v
                    .iter()
                    .enumerate()
                    .map(|(i, x)| {
                        check_theta_deg(file, &format!("grid.theta_deg[{i}]"), *x)
                            .map(|x| AxisValue::Theta(ThetaSetting::Fixed(x)))
                    })
                    .collect::<Result<Vec<_>>>()?;
                out.push(("theta", v));
            }
            (None, Some(p)) => {
                let list = match p {
                    PairAxis::One(p) => vec![*p],
                    PairAxis::List(l) => l.clone(),
                };
                if list.is_empty() || list.len() > MAX_POINTS {
                    return Err(Error::input(
                        file,
                        "grid.theta_range_deg",
                        format!("must hold 1..={MAX_POINTS} pairs, got {}", list.len()),
                    ));
                }
                let v = list
                    .iter()
                    .enumerate()
                    .map(|(i, p)| {
                        check_pair(file, &format!("grid.theta_range_deg[{i}]"), *p).map(AxisValue::Theta)
                    })
                    .collect::<Result<Vec<_>>>()?;
                out.push(("theta", v));
            }
            (None, None) => {}
        }
        for (name, a) in [
            ("omega_ay0", &self.omega_ay0),
            ("omega_ax0", &self.omega_ax0),
            ("d", &self.d),
            ("T", &self.t),
            ("c1", &self.c1),
            ("alpha", &self.alpha),
            ("c2", &self.c2),
        ] {
            if let Some(x) = num(name, a)? {
                out.push(x);
            }
        }
        Ok(out)
    }
}

impl PointFile {
    fn resolve(&self, file: Option<&Path>, i: usize) -> Result<SweepPoint> {
        let f = |k: &str| format!("points[{i}].{k}");
        let num = |k: &str, v: Option<f64>| -> Result<Option<f64>> {
            v.map(|x| check::finite(file, &f(k), x)).transpose()
        };
        let theta = match (self.theta_deg, self.theta_range_deg) {
            (Some(_), Some(_)) => {
                return Err(Error::input(
                    file,
                    f("theta_deg"),
                    "give either theta_deg or theta_range_deg, not both",
                ));
            }
            (Some(t), None) => Some(ThetaSetting::Fixed(check_theta_deg(file, &f("theta_deg"), t)?)),
            (None, Some(p)) => Some(check_pair(file, &f("theta_range_deg"), p)?),
            (None, None) => None,
        };
        Ok(SweepPoint {
            c1: num("c1", self.c1)?,
            c2: num("c2", self.c2)?,
            alpha: num("alpha", self.alpha)?,
            t: num("T", self.t)?,
            d: num("d", self.d)?,
            omega_ax0: num("omega_ax0", self.omega_ax0)?,
            omega_ay0: num("omega_ay0", self.omega_ay0)?,
            theta,
            mode: self.mode.as_deref().map(|m| check_mode(file, &f("mode"), m)).transpose()?,
        })
    }
}

impl SweepFile {
    /// Validates every value once and lists the points.
    pub fn resolve(&self, file: Option<&Path>, base_dir: PathBuf, default_name: String) -> Result<Sweep> {
        let base = self.base.clone().unwrap_or_default();
        let (points, grid_axes, used_axes): (Vec<SweepPoint>, Vec<(String, usize)>, Vec<&str>) = match (
            &self.grid,
            &self.points,
        ) {
            (Some(_), Some(_)) => {
                return Err(Error::input(file, "points", "give either [grid] or [[points]], not both"));
            }
            (None, None) => (vec![SweepPoint::default()], vec![], vec![]),
            (None, Some(list)) => {
                if list.is_empty() || list.len() > MAX_POINTS {
                    return Err(Error::input(
                        file,
                        "points",
                        format!("must hold 1..={MAX_POINTS} points, got {}", list.len()),
                    ));
                }
                let pts =
                    list.iter().enumerate().map(|(i, p)| p.resolve(file, i)).collect::<Result<Vec<_>>>()?;
                let mut used = Vec::new();
                for axis in AXES {
                    let set = pts.iter().any(|p| {
                        let keys = p.design_keys();
                        axis_keys(axis).iter().any(|k| keys.contains_key(*k))
                    });
                    if set {
                        used.push(axis);
                    }
                }
                (pts, vec![], used)
            }
            (Some(g), None) => {
                let axes = g.axes(file)?;
                let mut total: usize = 1;
                for (name, v) in &axes {
                    total = total.saturating_mul(v.len());
                    if total > MAX_POINTS {
                        return Err(Error::input(
                            file,
                            format!("grid.{name}"),
                            format!(
                                "the grid has more than {MAX_POINTS} points (the product of the axis lengths)"
                            ),
                        ));
                    }
                }
                let mut pts = Vec::with_capacity(total);
                for g in 0..total {
                    let mut p = SweepPoint::default();
                    let mut rest = g;
                    for (name, values) in axes.iter().rev() {
                        set_axis(&mut p, name, &values[rest % values.len()]);
                        rest /= values.len();
                    }
                    pts.push(p);
                }
                let grid_axes = axes.iter().map(|(n, v)| (n.to_string(), v.len())).collect();
                let used = axes.iter().map(|(n, _)| *n).collect();
                (pts, grid_axes, used)
            }
        };
        for axis in used_axes {
            for k in axis_keys(axis) {
                if base.contains_key(*k) {
                    return Err(Error::input(
                        file,
                        format!("base.{k}"),
                        format!(
                            "is also an axis of the sweep ({axis}): remove it from [base] or from the \
                             grid/points"
                        ),
                    ));
                }
            }
        }
        let figures = self.figures.clone().unwrap_or_default();
        check::positive(file, "figures.rejection_hz", figures.rejection_hz)?;
        check::in_range(file, "figures.rejection_hz", figures.rejection_hz, 1e-6, MAX_REJECTION_HZ)?;
        Ok(Sweep {
            name: {
                if let Some(n) = &self.name {
                    crate::limits::check_name(file, "name", n)?;
                }
                self.name.clone().unwrap_or(default_name)
            },
            base,
            base_dir,
            points,
            grid_axes,
            figures,
            source: file.map(Path::to_path_buf),
        })
    }
}

impl Sweep {
    /// The design keys of point `g`: the base with the point's axis values laid over it.
    pub(crate) fn design_table(&self, g: usize) -> toml::Table {
        let mut t = self.base.clone();
        for (k, v) in self.points[g].design_keys() {
            t.insert(k, v);
        }
        t
    }

    /// The design file text of point `g` (TOML), e.g. to save next to the results or to feed
    /// `gimbal design`.
    pub fn design_text(&self, g: usize) -> String {
        toml::to_string(&self.design_table(g)).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Sweep> {
        parse_sweep(text, Some(Path::new("s.toml")), Path::new("."))
    }

    #[test]
    fn grid_order_is_last_axis_fastest() {
        let s = parse("[grid]\nc2 = [10.0, 20.0, 30.0]\nalpha = [0.1, 0.2]\n").unwrap();
        assert_eq!(s.points.len(), 6);
        let pairs: Vec<(f64, f64)> = s.points.iter().map(|p| (p.alpha.unwrap(), p.c2.unwrap())).collect();
        assert_eq!(pairs, vec![(0.1, 10.0), (0.1, 20.0), (0.1, 30.0), (0.2, 10.0), (0.2, 20.0), (0.2, 30.0)]);
        assert_eq!(s.grid_axes, vec![("alpha".to_string(), 2), ("c2".to_string(), 3)]);
    }

    #[test]
    fn ranges_hit_their_ends() {
        let s = parse("[grid]\nc2 = { start = 2.0, stop = 400.0, count = 100, scale = \"log\" }").unwrap();
        let c2: Vec<f64> = s.points.iter().map(|p| p.c2.unwrap()).collect();
        assert_eq!(c2.len(), 100);
        assert_eq!(c2[0], 2.0);
        assert_eq!(c2[99], 400.0);
        assert!(c2.windows(2).all(|w| w[1] > w[0]));
        let r = (c2[1] / c2[0] - c2[50] / c2[49]).abs();
        assert!(r < 1e-12);
        let s = parse("[grid]\nalpha = { start = 0.0, stop = 0.7, count = 8 }").unwrap();
        let a: Vec<f64> = s.points.iter().map(|p| p.alpha.unwrap()).collect();
        assert_eq!(a, vec![0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]);
    }

    #[test]
    fn points_and_theta() {
        let s = parse(
            "[base]\nalpha = 0.3\n[[points]]\nc2 = 165.0\n[[points]]\nc2 = 50\ntheta_range_deg = [-10.0, 10.0]\nmode = \"max-margin\"",
        )
        .unwrap();
        assert_eq!(s.points.len(), 2);
        assert_eq!(s.points[1].theta, Some(ThetaSetting::Range(-10.0, 10.0)));
        let t = s.design_table(1);
        assert_eq!(t["alpha"].as_float(), Some(0.3));
        assert_eq!(t["theta_min_deg"].as_float(), Some(-10.0));
        assert_eq!(t["mode"].as_str(), Some("max-margin"));
        assert!(s.design_text(0).contains("c2 = 165"));
        let s = parse(
            "[grid]\ntheta_range_deg = [[-10.0, 10.0], [-20.0, 30.0]]\nmode = [\"feasibility\", \"min-c2\"]",
        )
        .unwrap();
        assert_eq!(s.points.len(), 4);
        assert_eq!(s.points[1].theta, Some(ThetaSetting::Range(-20.0, 30.0)));
        assert_eq!(s.points[2].mode.as_deref(), Some("min-c2"));
    }

    fn err(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    #[test]
    fn bad_input_names_field_value_and_rule() {
        let e = err("[grid]\nc2 = { start = 0.0, stop = 10.0, count = 5, scale = \"log\" }");
        assert!(e.contains("s.toml") && e.contains("grid.c2") && e.contains("start > 0"), "{e}");
        let e = err("[grid]\nc2 = { start = 1.0, stop = 10.0, count = 0 }");
        assert!(e.contains("grid.c2.count") && e.contains("got 0"), "{e}");
        let e = err(
            "[grid]\nc2 = { start = 1.0, stop = 10.0, count = 1000 }\nalpha = { start = 0.0, stop = 1.0, count = 1000 }",
        );
        assert!(e.contains("100000"), "{e}");
        let e = err("[grid]\nc2 = [1.0, nan]");
        assert!(e.contains("grid.c2[1]") && e.contains("finite"), "{e}");
        let e = err("[grid]\ntheta_deg = [10.0, 95.0]");
        assert!(e.contains("grid.theta_deg[1]") && e.contains("90"), "{e}");
        let e = err("[grid]\ntheta_range_deg = [[10.0, -10.0]]");
        assert!(e.contains("grid.theta_range_deg[0]") && e.contains("min <= max"), "{e}");
        let e = err("[grid]\nmode = [\"fast\"]");
        assert!(e.contains("grid.mode[0]") && e.contains("feasibility"), "{e}");
        let e = err("[base]\nc2 = 100.0\n[grid]\nc2 = [1.5, 2.0]");
        assert!(e.contains("base.c2") && e.contains("axis"), "{e}");
        let e = err("[base]\ntheta_deg = 10.0\n[grid]\ntheta_range_deg = [-5.0, 5.0]");
        assert!(e.contains("base.theta_deg"), "{e}");
        let e = err("[grid]\nc3 = [1.0]");
        assert!(e.contains("c3"), "{e}");
        let e = err("[grid]\nc2 = [2.0]\n[[points]]\nc2 = 3.0");
        assert!(e.contains("not both"), "{e}");
        let e = err("[[points]]\nc2 = inf");
        assert!(e.contains("points[0].c2"), "{e}");
        let e = err("[figures]\nrejection_hz = -3.0");
        assert!(e.contains("figures.rejection_hz"), "{e}");
        let e = err("[grid]\nc2 = { start = 1.0, stop = 2.0, count = 3, step = 1 }");
        assert!(e.contains("c2") || e.contains("did not match"), "{e}");
    }
}
