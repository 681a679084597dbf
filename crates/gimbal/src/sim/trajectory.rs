//! A recorded trajectory, held as columns, and its CSV form.

use crate::error::Result;
use crate::model::{FrameRates, JointState, PSI, PSI_DOT, THETA, THETA_DOT, frame_rates};
use nalgebra::Vector3;
use std::io::Write;
use std::path::Path;

/// The CSV columns, in order. SI units: s, rad, rad/s.
pub const COLUMNS: [&str; 11] =
    ["t", "psi", "theta", "psi_dot", "theta_dot", "w_ex", "w_ey", "w_ez", "w_ax", "w_ay", "w_az"];

/// A trajectory sampled at the output times, one vector per column (see [`COLUMNS`]).
///
/// `w_e*` are the inner gimbal's (payload's, line of sight's) inertial angular velocity in E
/// coordinates, `w_a*` the outer gimbal's in A coordinates ([`crate::model::frame_rates`]); the rate
/// gyros of the stabilization loop measure `w_ey` (elevation) and `w_ez` (azimuth).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Time, s.
    pub t: Vec<f64>,
    /// Azimuth joint angle psi, rad.
    pub psi: Vec<f64>,
    /// Elevation joint angle theta, rad.
    pub theta: Vec<f64>,
    /// Azimuth joint rate, rad/s.
    pub psi_dot: Vec<f64>,
    /// Elevation joint rate, rad/s.
    pub theta_dot: Vec<f64>,
    /// Inner gimbal rate about x_E, rad/s.
    pub w_ex: Vec<f64>,
    /// Inner gimbal rate about y_E (elevation LOS rate), rad/s.
    pub w_ey: Vec<f64>,
    /// Inner gimbal rate about z_E (azimuth LOS rate), rad/s.
    pub w_ez: Vec<f64>,
    /// Outer gimbal rate about x_A, rad/s.
    pub w_ax: Vec<f64>,
    /// Outer gimbal rate about y_A, rad/s.
    pub w_ay: Vec<f64>,
    /// Outer gimbal rate about z_A, rad/s.
    pub w_az: Vec<f64>,
}

impl Trajectory {
    /// An empty trajectory with room for `rows` rows, so that recording does not allocate.
    pub(crate) fn with_capacity(rows: usize) -> Self {
        let v = || Vec::with_capacity(rows);
        Trajectory {
            t: v(),
            psi: v(),
            theta: v(),
            psi_dot: v(),
            theta_dot: v(),
            w_ex: v(),
            w_ey: v(),
            w_ez: v(),
            w_ax: v(),
            w_ay: v(),
            w_az: v(),
        }
    }

    /// Appends the row for state `x` at time `t` with base rate `omega_b` (rad/s).
    #[inline]
    pub(crate) fn push(&mut self, t: f64, x: &JointState, omega_b: &Vector3<f64>) {
        self.push_rates(t, x, &frame_rates(x, omega_b));
    }

    /// Appends the row for state `x` at time `t` with its frame rates `w` already computed.
    #[inline]
    pub(crate) fn push_rates(&mut self, t: f64, x: &JointState, w: &FrameRates) {
        self.t.push(t);
        self.psi.push(x[PSI]);
        self.theta.push(x[THETA]);
        self.psi_dot.push(x[PSI_DOT]);
        self.theta_dot.push(x[THETA_DOT]);
        self.w_ex.push(w.omega_e.x);
        self.w_ey.push(w.omega_e.y);
        self.w_ez.push(w.omega_e.z);
        self.w_ax.push(w.omega_a.x);
        self.w_ay.push(w.omega_a.y);
        self.w_az.push(w.omega_a.z);
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if there are no rows.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The columns in [`COLUMNS`] order.
    pub fn columns(&self) -> [&[f64]; 11] {
        [
            &self.t,
            &self.psi,
            &self.theta,
            &self.psi_dot,
            &self.theta_dot,
            &self.w_ex,
            &self.w_ey,
            &self.w_ez,
            &self.w_ax,
            &self.w_ay,
            &self.w_az,
        ]
    }

    /// The column named `name` (one of [`COLUMNS`]).
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        COLUMNS.iter().position(|c| *c == name).map(|i| self.columns()[i])
    }

    /// Row `i` in [`COLUMNS`] order.
    pub fn row(&self, i: usize) -> [f64; 11] {
        self.columns().map(|c| c[i])
    }

    /// The final joint state `[psi, theta, psi_dot, theta_dot]`, if any row exists.
    pub fn final_state(&self) -> Option<JointState> {
        let i = self.len().checked_sub(1)?;
        Some(JointState::new(self.psi[i], self.theta[i], self.psi_dot[i], self.theta_dot[i]))
    }

    /// Largest absolute value in a column (0 for an empty trajectory).
    pub fn peak_abs(column: &[f64]) -> f64 {
        column.iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    /// Writes the CSV (header line, then one line per row) to `w`.
    ///
    /// Values are written in their shortest round-trip form, so reading the file back gives the
    /// same numbers; the time column is rounded to 12 significant digits so that it reads
    /// `0.003`, not `0.0030000000000000005`.
    pub(crate) fn write_csv_to(&self, w: &mut dyn Write) -> std::io::Result<()> {
        write_columns_csv(w, &COLUMNS, &self.columns())
    }

    /// Writes the CSV to `path` atomically ([`crate::io::write_atomic_with`]): on failure the
    /// previous file, or none, is left.
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        crate::io::write_atomic_with(path, |w| self.write_csv_to(w))
    }
}

/// Writes a header and one line per row of `cols` (equal lengths, the first one the time, rounded
/// as [`round_significant`]), numbers as [`push_number`]: the format of every trajectory CSV.
pub(crate) fn write_columns_csv(w: &mut dyn Write, header: &[&str], cols: &[&[f64]]) -> std::io::Result<()> {
    writeln!(w, "{}", header.join(","))?;
    let rows = cols.first().map_or(0, |c| c.len());
    let mut line = String::with_capacity(24 * cols.len());
    for i in 0..rows {
        line.clear();
        push_number(&mut line, round_significant(cols[0][i]));
        for c in &cols[1..] {
            line.push(',');
            push_number(&mut line, c[i]);
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    Ok(())
}

pub(crate) use crate::float::round_significant;

/// Appends `v` in the trajectory CSV's format ([`crate::float::CSV`]).
#[inline]
pub(crate) fn push_number(out: &mut String, v: f64) {
    crate::float::push(out, v, crate::float::CSV);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips() {
        let mut tr = Trajectory::with_capacity(3);
        let w = Vector3::new(0.01, -0.02, 0.03);
        tr.push(0.0, &JointState::new(0.0, 0.3, 1e-300, -0.0), &w);
        tr.push(30.0 * 1e-4, &JointState::new(1.0 / 3.0, 1e20, 12345.678, 1.5e-7), &w);
        let mut buf = Vec::new();
        tr.write_csv_to(&mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "t,psi,theta,psi_dot,theta_dot,w_ex,w_ey,w_ez,w_ax,w_ay,w_az");
        assert!(lines[2].starts_with("0.003,"), "{}", lines[2]);
        for (i, l) in lines[1..].iter().enumerate() {
            let vals: Vec<f64> = l.split(',').map(|s| s.parse().unwrap()).collect();
            assert_eq!(vals.len(), 11);
            assert_eq!(&vals[1..], &tr.row(i)[1..]);
        }
        assert_eq!(tr.column("w_ey").unwrap().len(), 2);
        assert!(tr.column("nope").is_none());
    }
}
