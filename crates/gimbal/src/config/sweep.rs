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
//! Axes (the one table `AXES`): `c1`, `c2`, `alpha`, `T`, `d`, `omega_ax0`, `omega_ay0` (rad/s),
//! `theta_deg` (a fixed elevation) or `theta_range_deg` (`[min, max]` pairs), `mode` (any of
//! `Mode::ALL`). An axis that the grid or a point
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
use crate::synthesis::spec::Mode;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The largest number of points a sweep may have.
pub(crate) const MAX_POINTS: usize = 100_000;

/// The highest frequency of the disturbance-rejection figure, Hz (far above any gimbal loop).
pub(crate) const MAX_REJECTION_HZ: f64 = 1e5;

/// What an axis varies: a design-file number of the same name, the elevation, or the mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum AxisKind {
    /// A number: the design key of the axis's name.
    Number,
    /// The elevation: `theta_deg` (fixed) or `theta_range_deg` (`[min, max]` pairs) in the sweep,
    /// `theta_deg` or `theta_min_deg` and `theta_max_deg` in the design.
    Theta,
    /// A mode name ([`Mode::ALL`]).
    Mode,
}

/// The one table of the sweep's axes, slowest-varying first (the grid's order, see the module
/// documentation). A numeric design key becomes an axis by a row here.
const AXES: [(&str, AxisKind); 9] = [
    ("mode", AxisKind::Mode),
    ("theta", AxisKind::Theta),
    ("omega_ay0", AxisKind::Number),
    ("omega_ax0", AxisKind::Number),
    ("d", AxisKind::Number),
    ("T", AxisKind::Number),
    ("c1", AxisKind::Number),
    ("alpha", AxisKind::Number),
    ("c2", AxisKind::Number),
];

/// The sweep-file keys of the elevation axis.
const THETA_KEYS: [&str; 2] = ["theta_deg", "theta_range_deg"];

/// The axis a sweep-file key sets (its index in [`AXES`]).
fn axis_of(key: &str) -> Option<usize> {
    let name = if THETA_KEYS.contains(&key) { "theta" } else { key };
    AXES.iter().position(|(n, k)| *n == name && (*k == AxisKind::Theta) == (name == "theta"))
}

/// The sweep-file keys, for messages.
fn file_keys() -> Vec<&'static str> {
    AXES.iter()
        .flat_map(|(n, k)| if *k == AxisKind::Theta { THETA_KEYS.to_vec() } else { vec![*n] })
        .collect()
}

/// The values of one axis as written in `[grid]`: one value, a list, or a range.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub(crate) enum AxisValues {
    /// A single number.
    One(f64),
    /// A list of numbers (also one `[min, max]` pair of `theta_range_deg`).
    List(Vec<f64>),
    /// `{ start, stop, count, scale }`.
    Range(RangeSpec),
    /// `[min, max]` pairs (`theta_range_deg`).
    Pairs(Vec<[f64; 2]>),
    /// A name (`mode`).
    Name(String),
    /// A list of names.
    Names(Vec<String>),
}

/// `{ start, stop, count, scale = "lin" | "log" }`: `count` values from `start` to `stop`
/// inclusive, equally spaced (lin) or with equal ratios (log).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RangeSpec {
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
pub(crate) enum Scale {
    /// Equal steps.
    #[default]
    Lin,
    /// Equal ratios (start and stop > 0).
    Log,
}

/// One value of an entry of `[[points]]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub(crate) enum PointValue {
    /// A number.
    Number(f64),
    /// `[min, max]` (`theta_range_deg`).
    Pair([f64; 2]),
    /// A name (`mode`).
    Name(String),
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
pub(crate) struct SweepFile {
    /// A name for reports (defaults to the file stem).
    pub name: Option<String>,
    /// Base design settings (design-file keys).
    pub base: Option<toml::Table>,
    /// A grid: axis key to its values (the keys of the table `AXES`).
    pub grid: Option<BTreeMap<String, AxisValues>>,
    /// An explicit list: each entry sets some axis keys.
    pub points: Option<Vec<BTreeMap<String, PointValue>>>,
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

/// One value of one axis.
#[derive(Debug, Clone, PartialEq)]
pub enum AxisValue {
    /// A number of a numeric axis.
    Number(f64),
    /// The elevation.
    Theta(ThetaSetting),
    /// A mode.
    Mode(Mode),
}

/// One point of the design space: the axis values it sets (the rest come from the base).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SweepPoint {
    /// By axis ([`AXES`] order).
    values: [Option<AxisValue>; AXES.len()],
}

impl SweepPoint {
    /// The value of axis `name` (`c2`, `theta`, `mode`), if this point sets it.
    pub fn get(&self, name: &str) -> Option<&AxisValue> {
        AXES.iter().position(|(n, _)| *n == name).and_then(|i| self.values[i].as_ref())
    }

    /// The number this point gives axis `name`, if it sets it.
    pub fn number(&self, name: &str) -> Option<f64> {
        match self.get(name) {
            Some(AxisValue::Number(x)) => Some(*x),
            _ => None,
        }
    }

    /// The design-file keys this point sets, as a TOML table (to be laid over the base).
    pub(crate) fn design_keys(&self) -> toml::Table {
        let mut t = toml::Table::new();
        for ((name, _), v) in AXES.iter().zip(&self.values) {
            match v {
                None => {}
                Some(AxisValue::Number(x)) => {
                    t.insert(name.to_string(), toml::Value::Float(*x));
                }
                Some(AxisValue::Theta(ThetaSetting::Fixed(x))) => {
                    t.insert("theta_deg".into(), toml::Value::Float(*x));
                }
                Some(AxisValue::Theta(ThetaSetting::Range(lo, hi))) => {
                    t.insert("theta_min_deg".into(), toml::Value::Float(*lo));
                    t.insert("theta_max_deg".into(), toml::Value::Float(*hi));
                }
                Some(AxisValue::Mode(m)) => {
                    t.insert(name.to_string(), toml::Value::String(m.name().into()));
                }
            }
        }
        t
    }

    /// A short description for messages, e.g. `c2 = 165, alpha = 0.2`.
    pub(crate) fn describe(&self) -> String {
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

fn num_values(file: Option<&Path>, field: &str, axis: &AxisValues, what: &str) -> Result<Vec<f64>> {
    let values = match axis {
        AxisValues::One(v) => vec![*v],
        AxisValues::List(v) => v.clone(),
        AxisValues::Range(r) => {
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
        _ => return Err(Error::input(file, field, format!("must be {what}"))),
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

fn check_mode(file: Option<&Path>, field: &str, m: &str) -> Result<Mode> {
    Mode::from_name(m).ok_or_else(|| {
        let names: Vec<&str> = Mode::ALL.iter().map(Mode::name).collect();
        Error::input(file, field, format!("must be one of {}, got \"{m}\"", names.join(", ")))
    })
}

/// A key of `[grid]` or `[[points]]` that is no axis.
fn not_an_axis(file: Option<&Path>, field: String, key: &str) -> Error {
    let keys = file_keys();
    let hint =
        crate::config::closest(key, &keys).map(|k| format!(" (did you mean `{k}`?)")).unwrap_or_default();
    Error::input(file, field, format!("is not an axis of a sweep{hint}: the axes are {}", keys.join(", ")))
}

/// The values of the grid's axis `key` (a key of [`file_keys`]).
fn grid_values(file: Option<&Path>, key: &str, v: &AxisValues) -> Result<Vec<AxisValue>> {
    let field = format!("grid.{key}");
    let wrong = |what: &str| Error::input(file, field.clone(), format!("must be {what}"));
    let axis = axis_of(key).ok_or_else(|| not_an_axis(file, field.clone(), key))?;
    Ok(match (AXES[axis].1, key) {
        (AxisKind::Number, _) => num_values(file, &field, v, "a number, a list of numbers or a range")?
            .into_iter()
            .map(AxisValue::Number)
            .collect(),
        (AxisKind::Theta, "theta_deg") => {
            let v = num_values(file, &field, v, "an elevation in deg, a list of them or a range")?;
            v.iter()
                .enumerate()
                .map(|(i, x)| {
                    check_theta_deg(file, &format!("{field}[{i}]"), *x)
                        .map(|x| AxisValue::Theta(ThetaSetting::Fixed(x)))
                })
                .collect::<Result<Vec<_>>>()?
        }
        (AxisKind::Theta, _) => {
            let list = match v {
                AxisValues::List(p) if p.len() == 2 => vec![[p[0], p[1]]],
                AxisValues::Pairs(l) => l.clone(),
                _ => return Err(wrong("one [min, max] pair in deg or a list of pairs")),
            };
            if list.is_empty() || list.len() > MAX_POINTS {
                return Err(Error::input(
                    file,
                    field,
                    format!("must hold 1..={MAX_POINTS} pairs, got {}", list.len()),
                ));
            }
            list.iter()
                .enumerate()
                .map(|(i, p)| check_pair(file, &format!("{field}[{i}]"), *p).map(AxisValue::Theta))
                .collect::<Result<Vec<_>>>()?
        }
        (AxisKind::Mode, _) => {
            let list = match v {
                AxisValues::Name(s) => vec![s.clone()],
                AxisValues::Names(l) => l.clone(),
                AxisValues::List(l) if l.is_empty() => vec![],
                _ => return Err(wrong("a mode name or a list of them")),
            };
            if list.is_empty() {
                return Err(Error::input(file, field, "must hold at least one value"));
            }
            list.iter()
                .enumerate()
                .map(|(i, s)| check_mode(file, &format!("{field}[{i}]"), s).map(AxisValue::Mode))
                .collect::<Result<Vec<_>>>()?
        }
    })
}

/// The axes of a grid with their values, slowest first ([`AXES`] order).
fn grid_axes(
    file: Option<&Path>,
    grid: &BTreeMap<String, AxisValues>,
) -> Result<Vec<(usize, Vec<AxisValue>)>> {
    if let (Some(_), Some(_)) = (grid.get("theta_deg"), grid.get("theta_range_deg")) {
        return Err(Error::input(
            file,
            "grid.theta_deg",
            "give either theta_deg (fixed elevations) or theta_range_deg (ranges), not both",
        ));
    }
    let mut out: Vec<(usize, Vec<AxisValue>)> = Vec::new();
    for (key, v) in grid {
        let values = grid_values(file, key, v)?;
        out.push((axis_of(key).unwrap_or_default(), values));
    }
    out.sort_by_key(|(axis, _)| *axis);
    Ok(out)
}

/// Entry `i` of `[[points]]`.
fn point(file: Option<&Path>, i: usize, entry: &BTreeMap<String, PointValue>) -> Result<SweepPoint> {
    let f = |k: &str| format!("points[{i}].{k}");
    if entry.contains_key("theta_deg") && entry.contains_key("theta_range_deg") {
        return Err(Error::input(file, f("theta_deg"), "give either theta_deg or theta_range_deg, not both"));
    }
    let mut p = SweepPoint::default();
    for (key, v) in entry {
        let axis = axis_of(key).ok_or_else(|| not_an_axis(file, f(key), key))?;
        let wrong = |what: &str| Error::input(file, f(key), format!("must be {what}"));
        p.values[axis] = Some(match (AXES[axis].1, key.as_str(), v) {
            (AxisKind::Number, _, PointValue::Number(x)) => {
                AxisValue::Number(check::finite(file, &f(key), *x)?)
            }
            (AxisKind::Number, _, _) => return Err(wrong("a number")),
            (AxisKind::Theta, "theta_deg", PointValue::Number(x)) => {
                AxisValue::Theta(ThetaSetting::Fixed(check_theta_deg(file, &f(key), *x)?))
            }
            (AxisKind::Theta, "theta_deg", _) => return Err(wrong("an elevation in deg")),
            (AxisKind::Theta, _, PointValue::Pair(pair)) => {
                AxisValue::Theta(check_pair(file, &f(key), *pair)?)
            }
            (AxisKind::Theta, _, _) => return Err(wrong("a [min, max] pair in deg")),
            (AxisKind::Mode, _, PointValue::Name(m)) => AxisValue::Mode(check_mode(file, &f(key), m)?),
            (AxisKind::Mode, _, _) => return Err(wrong("a mode name")),
        });
    }
    Ok(p)
}

impl SweepFile {
    /// Validates every value once and lists the points.
    pub(crate) fn resolve(
        &self,
        file: Option<&Path>,
        base_dir: PathBuf,
        default_name: String,
    ) -> Result<Sweep> {
        let base = self.base.clone().unwrap_or_default();
        let (points, grid_axes, used_axes): (Vec<SweepPoint>, Vec<(String, usize)>, Vec<usize>) = match (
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
                    list.iter().enumerate().map(|(i, p)| point(file, i, p)).collect::<Result<Vec<_>>>()?;
                let used = (0..AXES.len()).filter(|&a| pts.iter().any(|p| p.values[a].is_some())).collect();
                (pts, vec![], used)
            }
            (Some(g), None) => {
                let axes = grid_axes(file, g)?;
                let mut total: usize = 1;
                for (axis, v) in &axes {
                    total = total.saturating_mul(v.len());
                    if total > MAX_POINTS {
                        return Err(Error::input(
                            file,
                            format!("grid.{}", AXES[*axis].0),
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
                    for (axis, values) in axes.iter().rev() {
                        p.values[*axis] = Some(values[rest % values.len()].clone());
                        rest /= values.len();
                    }
                    pts.push(p);
                }
                let grid_axes = axes.iter().map(|(a, v)| (AXES[*a].0.to_string(), v.len())).collect();
                let used = axes.iter().map(|(a, _)| *a).collect();
                (pts, grid_axes, used)
            }
        };
        for axis in used_axes {
            let (name, kind) = AXES[axis];
            let keys = if kind == AxisKind::Theta {
                vec!["theta_deg", "theta_min_deg", "theta_max_deg"]
            } else {
                vec![name]
            };
            for k in keys {
                if base.contains_key(k) {
                    return Err(Error::input(
                        file,
                        format!("base.{k}"),
                        format!(
                            "is also an axis of the sweep ({name}): remove it from [base] or from the \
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
        let pairs: Vec<(f64, f64)> =
            s.points.iter().map(|p| (p.number("alpha").unwrap(), p.number("c2").unwrap())).collect();
        assert_eq!(pairs, vec![(0.1, 10.0), (0.1, 20.0), (0.1, 30.0), (0.2, 10.0), (0.2, 20.0), (0.2, 30.0)]);
        assert_eq!(s.grid_axes, vec![("alpha".to_string(), 2), ("c2".to_string(), 3)]);
    }

    #[test]
    fn ranges_hit_their_ends() {
        let s = parse("[grid]\nc2 = { start = 2.0, stop = 400.0, count = 100, scale = \"log\" }").unwrap();
        let c2: Vec<f64> = s.points.iter().map(|p| p.number("c2").unwrap()).collect();
        assert_eq!(c2.len(), 100);
        assert_eq!(c2[0], 2.0);
        assert_eq!(c2[99], 400.0);
        assert!(c2.windows(2).all(|w| w[1] > w[0]));
        let r = (c2[1] / c2[0] - c2[50] / c2[49]).abs();
        assert!(r < 1e-12);
        let s = parse("[grid]\nalpha = { start = 0.0, stop = 0.7, count = 8 }").unwrap();
        let a: Vec<f64> = s.points.iter().map(|p| p.number("alpha").unwrap()).collect();
        assert_eq!(a, vec![0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]);
    }

    #[test]
    fn points_and_theta() {
        let s = parse(
            "[base]\nalpha = 0.3\n[[points]]\nc2 = 165.0\n[[points]]\nc2 = 50\ntheta_range_deg = [-10.0, 10.0]\nmode = \"max-margin\"",
        )
        .unwrap();
        assert_eq!(s.points.len(), 2);
        assert_eq!(s.points[1].get("theta"), Some(&AxisValue::Theta(ThetaSetting::Range(-10.0, 10.0))));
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
        assert_eq!(s.points[1].get("theta"), Some(&AxisValue::Theta(ThetaSetting::Range(-20.0, 30.0))));
        assert_eq!(s.points[2].get("mode"), Some(&AxisValue::Mode(Mode::MinC2)));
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

    #[test]
    fn every_mode_is_an_axis_value_and_unknown_axes_are_named() {
        let names: Vec<String> = Mode::ALL.iter().map(|m| format!("{:?}", m.name())).collect();
        let s = parse(&format!("[grid]\nmode = [{}]\n", names.join(", "))).unwrap();
        let modes: Vec<&AxisValue> = s.points.iter().map(|p| p.get("mode").unwrap()).collect();
        assert_eq!(
            modes,
            Mode::ALL.iter().map(|m| AxisValue::Mode(*m)).collect::<Vec<_>>().iter().collect::<Vec<_>>()
        );
        let e = err("[grid]\nalhpa = [0.1]");
        assert!(e.contains("grid.alhpa") && e.contains("did you mean `alpha`"), "{e}");
        let e = err("[[points]]\nc2 = \"x\"");
        assert!(e.contains("points[0].c2") && e.contains("a number"), "{e}");
        let e = err("[grid]\nmode = [1.0]");
        assert!(e.contains("grid.mode") && e.contains("mode name"), "{e}");
        // the numeric axes are design keys of the same name
        for (name, kind) in AXES {
            if kind == AxisKind::Number {
                assert!(crate::config::design::design_keys().iter().any(|k| k.key == name), "{name}");
            }
        }
    }
}
