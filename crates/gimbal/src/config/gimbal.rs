//! The gimbal file: a user's own gimbal, with the same parameters as the paper's Table 1.
//!
//! ```toml
//! name = "my-seeker"          # optional
//! [inner]                     # elevation gimbal with payload, principal inertias, kg m^2
//! jxx = 0.05
//! jyy = 0.325
//! jzz = 0.2
//! [outer]                     # azimuth gimbal, kg m^2
//! jxx = 0.1
//! jyy = 0.4
//! jzz = 0.6
//! [elevation]                 # joint between outer and inner gimbal
//! viscous = 0.56              # N m s/rad
//! coulomb = 0.75              # N m
//! cable = 0.1                 # N m/rad
//! [azimuth]                   # joint between base and outer gimbal
//! viscous = 0.56
//! coulomb = 0.75
//! cable = 0.1
//! ```

use super::check;
use crate::error::{Error, Result};
use crate::model::{GimbalParams, Inertia, Joint};
use serde::Deserialize;
use std::path::Path;

/// Principal inertias as written in a gimbal file, kg m^2.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaFile {
    /// About x, kg m^2.
    pub jxx: f64,
    /// About y, kg m^2.
    pub jyy: f64,
    /// About z, kg m^2.
    pub jzz: f64,
}

/// One joint as written in a gimbal file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointFile {
    /// Viscous friction, N m s/rad.
    pub viscous: f64,
    /// Coulomb friction level, N m.
    pub coulomb: f64,
    /// Cable restraint stiffness, N m/rad.
    pub cable: f64,
}

/// A gimbal file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GimbalFile {
    /// Name for reports (defaults to the file stem).
    pub name: Option<String>,
    /// Inner (elevation) gimbal.
    pub inner: InertiaFile,
    /// Outer (azimuth) gimbal.
    pub outer: InertiaFile,
    /// Elevation joint.
    pub elevation: JointFile,
    /// Azimuth joint.
    pub azimuth: JointFile,
}

impl GimbalFile {
    /// Validates every field and builds the parameters.
    ///
    /// Inertias need only be positive: the triangle inequality of a single rigid body is *not*
    /// required, since the paper's own Table 1 violates it (0.05 + 0.2 < 0.325) and only some
    /// combinations of the moments enter a two-axis model (see `docs/model.md`).
    pub fn validate(&self, file: Option<&Path>, default_name: &str) -> Result<GimbalParams> {
        let moment = |field: String, v: f64| -> Result<f64> {
            use crate::sim::{MAX_INERTIA, MIN_INERTIA};
            let v = check::positive(file, &field, v)?;
            if (MIN_INERTIA..=MAX_INERTIA).contains(&v) {
                Ok(v)
            } else {
                Err(Error::input(
                    file,
                    field,
                    format!(
                        "{v:e} kg m^2 is outside the physical range [{MIN_INERTIA:e}, {MAX_INERTIA:e}] kg m^2 (a \
                         gimbal from a MEMS mirror to a ship's director)"
                    ),
                ))
            }
        };
        let inertia = |sec: &str, i: &InertiaFile| -> Result<Inertia> {
            Ok(Inertia {
                xx: moment(format!("{sec}.jxx"), i.jxx)?,
                yy: moment(format!("{sec}.jyy"), i.jyy)?,
                zz: moment(format!("{sec}.jzz"), i.jzz)?,
            })
        };
        if let Some(n) = &self.name {
            crate::limits::check_name(file, "name", n)?;
        }
        let joint = |sec: &str, j: &JointFile| -> Result<Joint> {
            Ok(Joint {
                viscous: check::non_negative(file, &format!("{sec}.viscous"), j.viscous)?,
                coulomb: check::non_negative(file, &format!("{sec}.coulomb"), j.coulomb)?,
                cable: check::non_negative(file, &format!("{sec}.cable"), j.cable)?,
            })
        };
        Ok(GimbalParams {
            name: self.name.clone().unwrap_or_else(|| default_name.to_string()),
            inner: inertia("inner", &self.inner)?,
            outer: inertia("outer", &self.outer)?,
            elevation: joint("elevation", &self.elevation)?,
            azimuth: joint("azimuth", &self.azimuth)?,
        })
    }
}

/// Resolves a gimbal reference: the built-in name `paper`, or a path to a gimbal TOML file
/// (relative paths are taken relative to `base_dir`, the directory of the file that names it).
pub(crate) fn load_gimbal(reference: &str, base_dir: Option<&Path>) -> Result<GimbalParams> {
    if reference == "paper" {
        return Ok(GimbalParams::paper());
    }
    let path = match base_dir {
        Some(dir) if Path::new(reference).is_relative() => dir.join(reference),
        _ => Path::new(reference).to_path_buf(),
    };
    let f: GimbalFile = super::read_toml(&path)?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    f.validate(Some(&path), &stem)
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: &str = r#"
        [inner]
        jxx = 0.05
        jyy = 0.325
        jzz = 0.2
        [outer]
        jxx = 0.1
        jyy = 0.4
        jzz = 0.6
        [elevation]
        viscous = 0.56
        coulomb = 0.75
        cable = 0.1
        [azimuth]
        viscous = 0.56
        coulomb = 0.75
        cable = 0.1
    "#;

    #[test]
    fn paper_file_equals_builtin() {
        let f: GimbalFile = super::super::parse_toml(PAPER, None).unwrap();
        assert_eq!(f.validate(None, "paper").unwrap(), GimbalParams::paper());
    }

    #[test]
    fn bad_values_name_the_field() {
        let bad = PAPER.replace("jyy = 0.325", "jyy = -0.325");
        let f: GimbalFile = super::super::parse_toml(&bad, None).unwrap();
        let e = f.validate(None, "x").unwrap_err().to_string();
        assert!(e.contains("inner.jyy") && e.contains("> 0"), "{e}");
        let bad = PAPER.replace("jxx = 0.05", "jxz = 0.05");
        let e = super::super::parse_toml::<GimbalFile>(&bad, None).unwrap_err().to_string();
        assert!(e.contains("jxz") && e.contains("line"), "{e}");
    }
}
