//! Line plots and histograms rendered to SVG strings with `plotters`' SVG backend.
//!
//! A [`Figure`] is one or more [`Panel`]s stacked vertically (the paper's Fig. 3 has the rate
//! command above the framework angle; Figs. 4-5 have (a) and (b)). Each panel has labelled axes
//! (units in the label), a light grid, a legend, optional reference lines (a bound, a value the
//! paper quotes) and optional histogram bars. Axis ranges follow a [`Range`] policy.
//!
//! Long series are decimated before drawing ([`decimate`]): a 13 s run at 1e-4 s has 130 001
//! points; at most [`Figure::max_points`] per series are drawn, keeping the minimum and maximum of
//! every bucket so that peaks stay visible. Non-finite points are skipped, the line is broken
//! there, and [`Svg::notes`] says how many were skipped.
//!
//! Text is emitted as SVG `<text>` in a generic sans-serif family: no font files are read and no
//! system library is needed; the browser that shows the report picks the font.

use crate::format::{nice_step, tick_formatter};
use plotters::chart::SeriesAnno;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::fmt;

/// A colour, 8 bits per channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// The colour as CSS hex, e.g. `#0072b2`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// Default series colours in order (Okabe-Ito: distinguishable with the common colour-vision
/// deficiencies, and in greyscale print by their dash patterns where callers set them).
pub(crate) const PALETTE: [Rgb; 8] = [
    Rgb(0, 114, 178),   // blue
    Rgb(213, 94, 0),    // vermillion
    Rgb(0, 158, 115),   // bluish green
    Rgb(204, 121, 167), // reddish purple
    Rgb(230, 159, 0),   // orange
    Rgb(86, 180, 233),  // sky blue
    Rgb(0, 0, 0),       // black
    Rgb(240, 228, 66),  // yellow
];

/// Grey for reference lines.
pub(crate) const GREY: Rgb = Rgb(90, 90, 90);

/// Line pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Dash {
    /// Continuous line.
    #[default]
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dashes.
    Dotted,
    /// No line: a filled circle at each point (a scatter).
    Markers,
    /// No line: an open circle at each point (a scatter).
    OpenMarkers,
}

impl Dash {
    fn is_marker(self) -> bool {
        matches!(self, Dash::Markers | Dash::OpenMarkers)
    }
}

/// Radius of a scatter marker, px.
const MARKER_RADIUS: i32 = 4;

fn marker_style(color: Rgb, width: u32, dash: Dash) -> ShapeStyle {
    if dash == Dash::Markers { rgb(color).filled() } else { rgb(color).stroke_width(width) }
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// Line colour; `None` takes the next colour of [`PALETTE`] in the panel.
    pub color: Option<Rgb>,
    /// Stroke width in pixels.
    pub width: u32,
    /// Line pattern.
    pub dash: Dash,
}

impl Default for Style {
    fn default() -> Self {
        Style { color: None, width: 2, dash: Dash::Solid }
    }
}

/// One line of a panel: `y` against `x`, same length.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Drawing style.
    pub style: Style,
}

impl Series {
    /// A series with the default style.
    pub(crate) fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series { name: name.into(), x, y, style: Style::default() }
    }

    /// Sets the colour.
    pub(crate) fn color(mut self, c: Rgb) -> Self {
        self.style.color = Some(c);
        self
    }

    /// Sets the line pattern.
    pub(crate) fn dash(mut self, d: Dash) -> Self {
        self.style.dash = d;
        self
    }

    /// Sets the stroke width in pixels.
    pub fn width(mut self, w: u32) -> Self {
        self.style.width = w.max(1);
        self
    }
}

/// Axis range policy.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Range {
    /// Tight for x (a time axis ends where the run ends), padded for y.
    #[default]
    Auto,
    /// Exactly the data's extent.
    Tight,
    /// The data's extent plus 6 % of its span each side.
    Padded,
    /// Symmetric about zero, `+-max|v|` plus padding: for errors, which should read as centred.
    Symmetric,
    /// From zero (or from the data's minimum if negative) to the maximum plus padding: counts,
    /// energies, norms.
    FromZero,
    /// Fixed limits; data beyond them is clipped (and a note says so).
    Fixed(f64, f64),
}

/// Where the legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Legend {
    /// A row (or rows) of entries between the panel title and the plotting area: never covers
    /// data.
    #[default]
    Above,
    /// Inside the plotting area, upper right corner.
    UpperRight,
    /// Inside, upper left corner.
    UpperLeft,
    /// Inside, lower right corner.
    LowerRight,
    /// Inside, lower left corner.
    LowerLeft,
    /// No legend.
    Hidden,
}

/// Orientation of a reference line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Orientation {
    /// `y = value` across the panel.
    Horizontal,
    /// `x = value` across the panel.
    Vertical,
}

/// A labelled reference line: a bound, a threshold, a value quoted by the paper.
#[derive(Clone, Debug, PartialEq)]
pub struct RefLine {
    /// Horizontal or vertical.
    pub orientation: Orientation,
    /// Where it lies, in data units.
    pub value: f64,
    /// Legend entry.
    pub label: String,
    /// Colour.
    pub color: Rgb,
}

/// Histogram bars: `counts[i]` over `[edges[i], edges[i+1])`.
#[derive(Clone, Debug, PartialEq)]
pub struct Bars {
    /// Legend entry.
    pub name: String,
    /// Bin edges, one more than the counts, increasing.
    pub edges: Vec<f64>,
    /// Height of each bin (a count, or a density).
    pub counts: Vec<f64>,
    /// Fill colour.
    pub color: Rgb,
}

/// One plotting area with its own axes.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Panel {
    /// Drawn above the panel, e.g. `(a) pitch channel`; empty for none.
    pub title: String,
    /// x-axis label with units, e.g. `time (s)`.
    pub x_label: String,
    /// y-axis label with units, e.g. `error (deg/s)`.
    pub y_label: String,
    /// Lines.
    pub series: Vec<Series>,
    /// Histogram bars, drawn under the lines.
    pub bars: Vec<Bars>,
    /// Reference lines, drawn between bars and lines. They count in the axis ranges.
    pub refs: Vec<RefLine>,
    /// x range policy.
    pub x_range: Range,
    /// y range policy.
    pub y_range: Range,
    /// Legend placement.
    pub legend: Legend,
}

impl Panel {
    /// An empty panel with axis labels.
    pub(crate) fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Panel { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), ..Panel::default() }
    }

    /// Adds a line.
    pub(crate) fn series(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Adds histogram bars.
    pub(crate) fn bars(mut self, b: Bars) -> Self {
        self.bars.push(b);
        self
    }

    /// Adds a horizontal reference line `y = value`.
    pub(crate) fn hline(mut self, value: f64, label: impl Into<String>, color: Rgb) -> Self {
        self.refs.push(RefLine { orientation: Orientation::Horizontal, value, label: label.into(), color });
        self
    }

    /// Adds a vertical reference line `x = value`.
    pub(crate) fn vline(mut self, value: f64, label: impl Into<String>, color: Rgb) -> Self {
        self.refs.push(RefLine { orientation: Orientation::Vertical, value, label: label.into(), color });
        self
    }

    /// Sets the x range policy.
    pub(crate) fn x_range(mut self, r: Range) -> Self {
        self.x_range = r;
        self
    }

    /// Sets the y range policy.
    pub(crate) fn y_range(mut self, r: Range) -> Self {
        self.y_range = r;
        self
    }

    /// Sets the legend placement.
    pub(crate) fn legend(mut self, l: Legend) -> Self {
        self.legend = l;
        self
    }
}

/// A figure: panels stacked top to bottom, rendered to one SVG.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Drawn at the top of the SVG; empty for none (a report's caption usually suffices).
    pub title: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Width in SVG pixels (the report scales the SVG to its column).
    pub width: u32,
    /// Height of each panel in SVG pixels.
    pub panel_height: u32,
    /// At most this many points are drawn per series (see [`decimate`]).
    pub max_points: usize,
    /// Panels share the x range (the union of theirs); only the bottom one carries the x label.
    pub share_x: bool,
}

/// Default for [`Figure::max_points`].
pub(crate) const DEFAULT_MAX_POINTS: usize = 4000;

impl Figure {
    /// A single-panel figure (add lines with [`Figure::series`]).
    pub(crate) fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Figure::stacked(title, vec![Panel::new("", x_label, y_label)])
    }

    /// A figure of stacked panels.
    pub(crate) fn stacked(title: impl Into<String>, panels: Vec<Panel>) -> Self {
        Figure {
            title: title.into(),
            panels,
            width: 960,
            panel_height: 340,
            max_points: DEFAULT_MAX_POINTS,
            share_x: false,
        }
    }

    /// Adds a line to the last panel (creating one if there is none).
    pub(crate) fn series(mut self, s: Series) -> Self {
        if self.panels.is_empty() {
            self.panels.push(Panel::default());
        }
        self.panels.last_mut().expect("one panel").series.push(s);
        self
    }

    /// Panels share their x range; only the bottom one is labelled.
    pub(crate) fn share_x(mut self) -> Self {
        self.share_x = true;
        self
    }

    /// Sets the size: total width and the height of each panel, in SVG pixels.
    pub(crate) fn size(mut self, width: u32, panel_height: u32) -> Self {
        self.width = width.max(200);
        self.panel_height = panel_height.max(120);
        self
    }

    /// Renders the figure to an SVG string.
    pub(crate) fn to_svg(&self) -> Result<Svg, PlotError> {
        render(self)
    }
}

/// A rendered figure.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Svg {
    /// The SVG document, starting with `<svg`.
    pub markup: String,
    /// What the reader should know about the drawing: skipped non-finite points, clipped data,
    /// empty series. Empty when all data was drawn.
    pub notes: Vec<String>,
    /// Width in SVG pixels.
    pub width: u32,
    /// Height in SVG pixels.
    pub height: u32,
}

/// Plotting failed (an internal error of the drawing backend).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct PlotError(pub String);

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot draw figure: {}", self.0)
    }
}

impl std::error::Error for PlotError {}

impl From<PlotError> for crate::error::Error {
    fn from(e: PlotError) -> Self {
        crate::error::Error::Numerical(e.to_string())
    }
}

/// Decimates a series to at most `max_points` points (at least 4 are always allowed), keeping
/// the first and last point and, in each of `max_points / 4` consecutive buckets, the first,
/// last, smallest and largest `y` in their original order. The global extremes therefore
/// survive, and so does every peak wider than a bucket. Series already short enough are
/// returned unchanged. Expects finite values (see [`finite_runs`]).
pub(crate) fn decimate(x: &[f64], y: &[f64], max_points: usize) -> (Vec<f64>, Vec<f64>) {
    let n = x.len().min(y.len());
    let max_points = max_points.max(4);
    if n <= max_points {
        return (x[..n].to_vec(), y[..n].to_vec());
    }
    let buckets = max_points / 4;
    let mut keep: Vec<usize> = Vec::with_capacity(buckets * 4);
    for b in 0..buckets {
        let i0 = b * n / buckets;
        let i1 = ((b + 1) * n / buckets).max(i0 + 1);
        let (mut imin, mut imax) = (i0, i0);
        for i in i0..i1 {
            if y[i] < y[imin] {
                imin = i;
            }
            if y[i] > y[imax] {
                imax = i;
            }
        }
        let mut idx = [i0, imin, imax, i1 - 1];
        idx.sort_unstable();
        for i in idx {
            if keep.last() != Some(&i) {
                keep.push(i);
            }
        }
    }
    (keep.iter().map(|&i| x[i]).collect(), keep.iter().map(|&i| y[i]).collect())
}

/// Splits a series into runs of consecutive finite points, dropping the points where `x` or `y`
/// is NaN or infinite. Returns the runs and the number of points dropped.
pub(crate) fn finite_runs(x: &[f64], y: &[f64]) -> (Vec<Vec<(f64, f64)>>, usize) {
    let n = x.len().min(y.len());
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    let mut skipped = 0;
    for i in 0..n {
        if x[i].is_finite() && y[i].is_finite() {
            cur.push((x[i], y[i]));
        } else {
            skipped += 1;
            if !cur.is_empty() {
                runs.push(std::mem::take(&mut cur));
            }
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    (runs, skipped)
}

// ----------------------------------------------------------------------------------------------
// Rendering

/// Font sizes as plotters takes them (the SVG backend writes `size / 1.24` px).
const TICK_FONT: f64 = 18.0;
const DESC_FONT: f64 = 19.0;
const TITLE_FONT: f64 = 21.0;
const LEGEND_FONT: f64 = 17.0;
const MAX_X_TICKS: usize = 14;
const MARGIN_LEFT: i32 = 6;
const MARGIN_RIGHT: i32 = 24;
/// Height of one row of the legend strip.
const LEGEND_ROW: i32 = 26;
/// Width of a legend sample (the line or box before the name).
const LEGEND_SAMPLE: i32 = 26;
const MAX_Y_TICKS: usize = 10;

/// A series ready to draw: decimated finite runs in data coordinates.
struct Prepared {
    name: String,
    runs: Vec<Vec<(f64, f64)>>,
    color: Rgb,
    width: u32,
    dash: Dash,
}

fn prepare(panel: &Panel, max_points: usize, notes: &mut Vec<String>, where_: &str) -> Vec<Prepared> {
    let mut out = Vec::new();
    for (k, s) in panel.series.iter().enumerate() {
        if s.x.len() != s.y.len() {
            notes.push(format!(
                "{where_}series \u{201c}{}\u{201d}: x has {} values and y {}; the first {} are drawn",
                s.name,
                s.x.len(),
                s.y.len(),
                s.x.len().min(s.y.len())
            ));
        }
        let (runs, skipped) = finite_runs(&s.x, &s.y);
        let total: usize = runs.iter().map(Vec::len).sum();
        if skipped > 0 {
            notes.push(format!(
                "{where_}series \u{201c}{}\u{201d}: {skipped} non-finite point{} skipped (the line is broken there)",
                s.name,
                if skipped == 1 { "" } else { "s" }
            ));
        }
        if total == 0 {
            notes.push(format!("{where_}series \u{201c}{}\u{201d}: no finite point to draw", s.name));
        }
        // Share the budget between runs in proportion to their length.
        let runs = runs
            .into_iter()
            .map(|r| {
                let budget = (max_points * r.len()).div_ceil(total.max(1)).max(4);
                let (xs, ys): (Vec<f64>, Vec<f64>) = r.into_iter().unzip();
                let (xd, yd) = decimate(&xs, &ys, budget);
                xd.into_iter().zip(yd).collect::<Vec<_>>()
            })
            .collect();
        out.push(Prepared {
            name: s.name.clone(),
            runs,
            color: s.style.color.unwrap_or(PALETTE[k % PALETTE.len()]),
            width: s.style.width.max(1),
            dash: s.style.dash,
        });
    }
    out
}

/// An axis' data extent, `None` when there is no data on it.
type Extent = Option<(f64, f64)>;

/// Data extent of a panel: (x min, x max, y min, y max), `None` per axis where empty.
fn extent(panel: &Panel, prepared: &[Prepared]) -> (Extent, Extent) {
    fn widen(r: &mut Option<(f64, f64)>, v: f64) {
        if v.is_finite() {
            *r = Some(match *r {
                None => (v, v),
                Some((a, b)) => (a.min(v), b.max(v)),
            });
        }
    }
    let (mut xr, mut yr) = (None, None);
    for p in prepared {
        for run in &p.runs {
            for &(x, y) in run {
                widen(&mut xr, x);
                widen(&mut yr, y);
            }
        }
    }
    for b in &panel.bars {
        for &e in &b.edges {
            widen(&mut xr, e);
        }
        for &c in &b.counts {
            widen(&mut yr, c);
        }
        if !b.counts.is_empty() {
            widen(&mut yr, 0.0);
        }
    }
    for r in &panel.refs {
        match r.orientation {
            Orientation::Horizontal => widen(&mut yr, r.value),
            Orientation::Vertical => widen(&mut xr, r.value),
        }
    }
    (xr, yr)
}

/// Applies a range policy to a data extent. `is_x` selects what [`Range::Auto`] means.
fn resolve(policy: Range, data: Option<(f64, f64)>, is_x: bool) -> (f64, f64) {
    const PAD: f64 = 0.06;
    let (lo, hi) = data.unwrap_or((0.0, 1.0));
    let policy = match policy {
        Range::Auto if is_x => Range::Tight,
        Range::Auto => Range::Padded,
        p => p,
    };
    let (lo, hi) = match policy {
        Range::Fixed(a, b) if a.is_finite() && b.is_finite() && a != b => (a.min(b), a.max(b)),
        Range::Fixed(..) | Range::Padded | Range::Auto => {
            let span = hi - lo;
            (lo - PAD * span, hi + PAD * span)
        }
        Range::Tight => (lo, hi),
        Range::Symmetric => {
            let m = lo.abs().max(hi.abs()) * (1.0 + PAD);
            (-m, m)
        }
        Range::FromZero => {
            let top = hi.max(0.0);
            let bottom = lo.min(0.0);
            (bottom - PAD * (top - bottom) * f64::from(u8::from(bottom < 0.0)), top + PAD * (top - bottom))
        }
    };
    // A degenerate range (a constant signal, a single point) gets a visible span around it.
    if hi - lo > 1e-300 * lo.abs().max(hi.abs()).max(1e-300) && hi > lo {
        (lo, hi)
    } else {
        let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - half, hi + half)
    }
}

/// Clips a polyline to a box, returning the visible pieces; `clipped` is set when anything was
/// cut away.
fn clip_polyline(run: &[(f64, f64)], b: (f64, f64, f64, f64), clipped: &mut bool) -> Vec<Vec<(f64, f64)>> {
    let (x0, x1, y0, y1) = b;
    let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1;
    if run.iter().all(|&p| inside(p)) {
        return vec![run.to_vec()];
    }
    *clipped = true;
    let mut pieces = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    if run.len() == 1 {
        return pieces;
    }
    for w in run.windows(2) {
        let (p, q) = (w[0], w[1]);
        // Liang-Barsky on segment p-q.
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut visible = true;
        for (pp, qq) in [(-dx, p.0 - x0), (dx, x1 - p.0), (-dy, p.1 - y0), (dy, y1 - p.1)] {
            if pp == 0.0 {
                if qq < 0.0 {
                    visible = false;
                    break;
                }
            } else {
                let r = qq / pp;
                if pp < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
                if t0 > t1 {
                    visible = false;
                    break;
                }
            }
        }
        if !visible {
            if !cur.is_empty() {
                pieces.push(std::mem::take(&mut cur));
            }
            continue;
        }
        let a = (p.0 + t0 * dx, p.1 + t0 * dy);
        let c = (p.0 + t1 * dx, p.1 + t1 * dy);
        if cur.is_empty() || t0 > 0.0 {
            if !cur.is_empty() {
                pieces.push(std::mem::take(&mut cur));
            }
            cur.push(a);
        }
        cur.push(c);
        if t1 < 1.0 {
            pieces.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        pieces.push(cur);
    }
    pieces
}

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// Estimated width in SVG pixels of `text` at plotters font size `size`, for layout.
fn text_width(text: &str, size: f64) -> u32 {
    (text.chars().count() as f64 * size / 1.24 * 0.6).ceil() as u32
}

fn err<E: fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
}

fn render(fig: &Figure) -> Result<Svg, PlotError> {
    let mut notes = Vec::new();
    let n = fig.panels.len().max(1);
    let title_h = if fig.title.is_empty() { 0 } else { 40 };
    let (w, h) = (fig.width.max(200), fig.panel_height.max(120) * n as u32 + title_h);

    // Prepare all panels first (shared x needs the union of ranges).
    let multi = fig.panels.len() > 1;
    let prepared: Vec<Vec<Prepared>> = fig
        .panels
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let where_ = if multi {
                if p.title.is_empty() { format!("panel {}: ", i + 1) } else { format!("{}: ", p.title) }
            } else {
                String::new()
            };
            prepare(p, fig.max_points, &mut notes, &where_)
        })
        .collect();
    let extents: Vec<_> = fig.panels.iter().zip(&prepared).map(|(p, pr)| extent(p, pr)).collect();
    let shared_x = if fig.share_x {
        let mut u: Option<(f64, f64)> = None;
        for (xr, _) in &extents {
            if let Some((a, b)) = *xr {
                u = Some(u.map_or((a, b), |(c, d)| (c.min(a), d.max(b))));
            }
        }
        u
    } else {
        None
    };

    let mut markup = String::new();
    {
        let root = SVGBackend::with_string(&mut markup, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let body = if fig.title.is_empty() {
            root.clone()
        } else {
            root.titled(&fig.title, ("sans-serif", TITLE_FONT + 2.0).into_font().style(FontStyle::Bold))
                .map_err(err)?
        };
        let areas = body.split_evenly((n, 1));
        for (i, (panel, area)) in fig.panels.iter().zip(areas.iter()).enumerate() {
            let (xr, yr) = extents[i];
            let xr = if fig.share_x { shared_x.or(xr) } else { xr };
            let show_x_label = !fig.share_x || i + 1 == fig.panels.len();
            let mut clipped = false;
            draw_panel(area, panel, &prepared[i], xr, yr, show_x_label, &mut clipped)?;
            if clipped {
                let t = if panel.title.is_empty() { format!("panel {}", i + 1) } else { panel.title.clone() };
                notes.push(format!("{t}: data beyond the fixed axis range is not shown"));
            }
        }
        root.present().map_err(err)?;
    }
    Ok(Svg { markup, notes, width: w, height: h })
}

fn draw_panel(
    area: &DrawingArea<SVGBackend, Shift>,
    panel: &Panel,
    prepared: &[Prepared],
    xr: Option<(f64, f64)>,
    yr: Option<(f64, f64)>,
    show_x_label: bool,
    clipped: &mut bool,
) -> Result<(), PlotError> {
    let (x0, x1) = resolve(panel.x_range, xr, true);
    let (y0, y1) = resolve(panel.y_range, yr, false);
    let xfmt = tick_formatter(x0, x1, MAX_X_TICKS);
    let yfmt = tick_formatter(y0, y1, MAX_Y_TICKS);

    // The y label area must hold the widest tick label.
    let ystep = nice_step(y0, y1, MAX_Y_TICKS);
    let mut widest = 1;
    if ystep > 0.0 {
        let mut v = (y0 / ystep).ceil() * ystep;
        while v <= y1 + ystep * 1e-9 {
            widest = widest.max(text_width(&yfmt(&v), TICK_FONT));
            v += ystep;
        }
    }
    let y_area = widest + 44;
    let x_area = if show_x_label { 62 } else { 36 };

    // Title, then the legend strip, then the chart.
    let mut rest = area.clone();
    if !panel.title.is_empty() {
        let (top, bottom) = rest.split_vertically(34);
        let (w, _) = top.dim_in_pixel();
        let style = ("sans-serif", TITLE_FONT)
            .into_font()
            .into_text_style(&top)
            .pos(Pos::new(HPos::Center, VPos::Center));
        top.draw_text(&panel.title, &style, (w as i32 / 2, 20)).map_err(err)?;
        rest = bottom;
    }
    let left = MARGIN_LEFT + y_area as i32;
    let entries = legend_entries(panel, prepared);
    if panel.legend == Legend::Above && !entries.is_empty() {
        let (w, _) = rest.dim_in_pixel();
        let rows = legend_rows(&entries, (w as i32 - left - MARGIN_RIGHT).max(100));
        let (strip, bottom) = rest.split_vertically(LEGEND_ROW * rows.len() as i32 + 6);
        draw_legend_strip(&strip, &entries, &rows, left)?;
        rest = bottom;
    }
    let mut builder = ChartBuilder::on(&rest);
    builder.margin_top(8).margin_right(MARGIN_RIGHT).margin_left(MARGIN_LEFT).margin_bottom(4);
    builder.x_label_area_size(x_area).y_label_area_size(y_area);
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;

    let grid_bold = RGBColor(200, 200, 200);
    let grid_light = RGBColor(236, 236, 236);
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(MAX_X_TICKS)
        .x_max_light_lines(2)
        .y_max_light_lines(2)
        .y_labels(MAX_Y_TICKS)
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .bold_line_style(grid_bold)
        .light_line_style(grid_light)
        .axis_style(RGBColor(60, 60, 60))
        .label_style(("sans-serif", TICK_FONT))
        .axis_desc_style(("sans-serif", DESC_FONT));
    if show_x_label {
        mesh.x_desc(&panel.x_label);
    }
    mesh.y_desc(&panel.y_label);
    mesh.draw().map_err(err)?;

    let bbox = (x0, x1, y0, y1);
    let mut labelled = false;

    for b in &panel.bars {
        let c = rgb(b.color);
        let fill = c.mix(0.55).filled();
        let border = c.stroke_width(1);
        let k = b.counts.len().min(b.edges.len().saturating_sub(1));
        let rects: Vec<_> = (0..k)
            .filter(|&i| b.counts[i].is_finite() && b.counts[i] > 0.0)
            .map(|i| {
                let (l, r) = (b.edges[i].clamp(x0, x1), b.edges[i + 1].clamp(x0, x1));
                let top = b.counts[i].clamp(y0, y1);
                let base = 0f64.clamp(y0, y1);
                (l, r, base, top)
            })
            .collect();
        let anno = chart
            .draw_series(rects.iter().map(|&(l, r, base, top)| Rectangle::new([(l, base), (r, top)], fill)))
            .map_err(err)?;
        if !b.name.is_empty() {
            labelled = true;
            anno.label(b.name.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 22, y + 6)], fill));
        }
        chart
            .draw_series(rects.iter().map(|&(l, r, base, top)| {
                PathElement::new(vec![(l, base), (l, top), (r, top), (r, base)], border)
            }))
            .map_err(err)?;
    }

    for r in &panel.refs {
        if !r.value.is_finite() {
            continue;
        }
        let pts = match r.orientation {
            Orientation::Horizontal => vec![(x0, r.value), (x1, r.value)],
            Orientation::Vertical => vec![(r.value, y0), (r.value, y1)],
        };
        let style = rgb(r.color).stroke_width(2);
        let anno = chart.draw_series(DashedLineSeries::new(pts, 10, 6, style)).map_err(err)?;
        if !r.label.is_empty() {
            labelled = true;
            legend_line(anno.label(r.label.as_str()), style, Dash::Dashed);
        }
    }

    for p in prepared {
        if p.dash.is_marker() {
            let (x0, x1, y0, y1) = bbox;
            let style = marker_style(p.color, p.width, p.dash);
            let pts: Vec<(f64, f64)> = p
                .runs
                .iter()
                .flatten()
                .copied()
                .filter(|&(x, y)| x >= x0 && x <= x1 && y >= y0 && y <= y1)
                .collect();
            let anno = chart
                .draw_series(pts.into_iter().map(|c| Circle::new(c, MARKER_RADIUS, style)))
                .map_err(err)?;
            if !p.name.is_empty() {
                labelled = true;
                anno.label(p.name.as_str()).legend(move |c| Circle::new(c, MARKER_RADIUS, style));
            }
            continue;
        }
        let style = rgb(p.color).stroke_width(p.width);
        let mut pieces = Vec::new();
        for run in &p.runs {
            pieces.extend(clip_polyline(run, bbox, clipped));
        }
        let mut first = true;
        // Draw at least one (possibly empty) element so the legend lists the series.
        if pieces.is_empty() {
            pieces.push(Vec::new());
        }
        for piece in pieces {
            let anno = match p.dash {
                Dash::Solid => chart.draw_series(LineSeries::new(piece, style)).map_err(err)?,
                Dash::Dashed => chart.draw_series(DashedLineSeries::new(piece, 9, 5, style)).map_err(err)?,
                Dash::Dotted | Dash::Markers | Dash::OpenMarkers => {
                    chart.draw_series(DashedLineSeries::new(piece, 3, 4, style)).map_err(err)?
                }
            };
            if first && !p.name.is_empty() {
                labelled = true;
                legend_line(anno.label(p.name.as_str()), style, p.dash);
            }
            first = false;
        }
    }

    if labelled && !matches!(panel.legend, Legend::Hidden | Legend::Above) {
        let pos = match panel.legend {
            Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
            Legend::LowerRight => SeriesLabelPosition::LowerRight,
            Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
            _ => SeriesLabelPosition::UpperRight,
        };
        chart
            .configure_series_labels()
            .position(pos)
            .margin(10)
            .legend_area_size(30)
            .label_font(("sans-serif", LEGEND_FONT))
            .background_style(WHITE.mix(0.88))
            .border_style(RGBColor(150, 150, 150))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// What a legend entry shows before its name.
enum Glyph {
    Line(ShapeStyle, Dash),
    Marker(ShapeStyle),
    Box(ShapeStyle),
}

/// Legend entries in order: lines, then reference lines, then bars.
fn legend_entries(panel: &Panel, prepared: &[Prepared]) -> Vec<(String, Glyph)> {
    let mut e = Vec::new();
    for p in prepared.iter().filter(|p| !p.name.is_empty()) {
        let glyph = if p.dash.is_marker() {
            Glyph::Marker(marker_style(p.color, p.width, p.dash))
        } else {
            Glyph::Line(rgb(p.color).stroke_width(p.width), p.dash)
        };
        e.push((p.name.clone(), glyph));
    }
    for r in panel.refs.iter().filter(|r| !r.label.is_empty() && r.value.is_finite()) {
        e.push((r.label.clone(), Glyph::Line(rgb(r.color).stroke_width(2), Dash::Dashed)));
    }
    for b in panel.bars.iter().filter(|b| !b.name.is_empty()) {
        e.push((b.name.clone(), Glyph::Box(rgb(b.color).mix(0.55).filled())));
    }
    e
}

fn entry_width(name: &str) -> i32 {
    LEGEND_SAMPLE + 8 + text_width(name, LEGEND_FONT) as i32 + 24
}

/// Splits the entries into rows that fit `width` pixels; returns index ranges.
fn legend_rows(entries: &[(String, Glyph)], width: i32) -> Vec<std::ops::Range<usize>> {
    let mut rows = Vec::new();
    let (mut start, mut used) = (0, 0);
    for (i, (name, _)) in entries.iter().enumerate() {
        let w = entry_width(name);
        if used + w > width && i > start {
            rows.push(start..i);
            start = i;
            used = 0;
        }
        used += w;
    }
    rows.push(start..entries.len());
    rows
}

fn draw_legend_strip(
    strip: &DrawingArea<SVGBackend, Shift>,
    entries: &[(String, Glyph)],
    rows: &[std::ops::Range<usize>],
    left: i32,
) -> Result<(), PlotError> {
    let font = ("sans-serif", LEGEND_FONT).into_font();
    let text_style = font.into_text_style(strip).pos(Pos::new(HPos::Left, VPos::Center));
    for (r, range) in rows.iter().enumerate() {
        let y = LEGEND_ROW * r as i32 + LEGEND_ROW / 2 + 4;
        let mut x = left;
        for (name, glyph) in &entries[range.clone()] {
            match glyph {
                Glyph::Line(style, dash) => {
                    let pieces: &[(i32, i32)] = match dash {
                        Dash::Solid => &[(0, 26)],
                        Dash::Dashed => &[(0, 10), (16, 26)],
                        Dash::Dotted | Dash::Markers | Dash::OpenMarkers => {
                            &[(0, 3), (7, 10), (14, 17), (21, 24)]
                        }
                    };
                    for &(a, b) in pieces {
                        strip.draw(&PathElement::new(vec![(x + a, y), (x + b, y)], *style)).map_err(err)?;
                    }
                }
                Glyph::Marker(style) => {
                    strip
                        .draw(&Circle::new((x + LEGEND_SAMPLE / 2, y), MARKER_RADIUS, *style))
                        .map_err(err)?;
                }
                Glyph::Box(style) => {
                    strip
                        .draw(&Rectangle::new([(x, y - 7), (x + LEGEND_SAMPLE, y + 7)], *style))
                        .map_err(err)?;
                }
            }
            strip.draw_text(name, &text_style, (x + LEGEND_SAMPLE + 8, y)).map_err(err)?;
            x += entry_width(name);
        }
    }
    Ok(())
}

/// Sets a legend sample: a short line in the series' style, dashes drawn as separate pieces.
fn legend_line<'a, DB: DrawingBackend + 'a>(anno: &mut SeriesAnno<'a, DB>, style: ShapeStyle, dash: Dash) {
    let seg = move |a: i32, b: i32| PathElement::new(vec![(a, 0), (b, 0)], style);
    match dash {
        Dash::Solid => anno.legend(move |p| EmptyElement::at(p) + seg(0, 24)),
        Dash::Dashed => anno.legend(move |p| EmptyElement::at(p) + seg(0, 9) + seg(14, 24)),
        Dash::Dotted | Dash::Markers | Dash::OpenMarkers => {
            anno.legend(move |p| EmptyElement::at(p) + seg(0, 3) + seg(7, 10) + seg(14, 17) + seg(21, 24))
        }
    };
}
