//! The road: a flat ground plane `Y = ground_height` plus superposed features (THEORY.md
//! sec. 6, DATA.md "The test run"). A feature returns its height and slope at a ground
//! point and the index of the smooth piece the point lies on, so that a tire crossing a
//! slope discontinuity (a bump's edge) restarts the multistep integrator. New profiles
//! (a measured table, a ramp) implement [`RoadFeature`].

use serde::Deserialize;

/// Height `h` above the ground plane and its slopes `dh/dx`, `dh/dz` at `(x, z)`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Height {
    pub h: f64,
    pub dh_dx: f64,
    pub dh_dz: f64,
}

pub trait RoadFeature: std::fmt::Debug + Send + Sync {
    fn height(&self, x: f64, z: f64) -> Height;
    /// Index of the smooth piece at `(x, z)` (0 = off the feature).
    fn piece(&self, x: f64, z: f64) -> u32;
}

/// Half-sine bump `h = H sin(pi s / L)`, `0 <= s <= L`, with `s` the distance travelled
/// into the bump along `direction` (+1: increasing X, -1: decreasing X) from `start`,
/// between the lateral limits `z_min <= z <= z_max` (the bump lies under one wheel track).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HalfSineBump {
    pub start: f64,
    pub direction: f64,
    pub length: f64,
    pub height: f64,
    pub z_min: f64,
    pub z_max: f64,
}

impl HalfSineBump {
    fn s(&self, x: f64) -> f64 {
        (x - self.start) * self.direction.signum()
    }
}

impl RoadFeature for HalfSineBump {
    fn height(&self, x: f64, z: f64) -> Height {
        let s = self.s(x);
        if z < self.z_min || z > self.z_max || s < 0.0 || s > self.length {
            return Height::default();
        }
        let k = std::f64::consts::PI / self.length;
        Height {
            h: self.height * (k * s).sin(),
            dh_dx: self.height * k * (k * s).cos() * self.direction.signum(),
            dh_dz: 0.0,
        }
    }
    fn piece(&self, x: f64, z: f64) -> u32 {
        let s = self.s(x);
        let on = z >= self.z_min && z <= self.z_max;
        match () {
            _ if !on || s < 0.0 => 0,
            _ if s <= self.length => 1,
            _ => 2,
        }
    }
}

/// A longitudinal profile given as a table `(x_i, h_i)`, linear between the points and
/// zero outside, between lateral limits (for measured roads).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProfileTable {
    /// Strictly increasing X [m].
    pub x: Vec<f64>,
    /// Heights [m] at `x`.
    pub h: Vec<f64>,
    pub z_min: f64,
    pub z_max: f64,
}

impl RoadFeature for ProfileTable {
    fn height(&self, x: f64, z: f64) -> Height {
        if z < self.z_min || z > self.z_max || self.x.len() < 2 {
            return Height::default();
        }
        let i = self.x.partition_point(|&xi| xi <= x);
        if i == 0 || i == self.x.len() {
            return Height::default();
        }
        let (x0, x1, h0, h1) = (self.x[i - 1], self.x[i], self.h[i - 1], self.h[i]);
        let slope = (h1 - h0) / (x1 - x0);
        Height {
            h: h0 + slope * (x - x0),
            dh_dx: slope,
            dh_dz: 0.0,
        }
    }
    fn piece(&self, x: f64, z: f64) -> u32 {
        if z < self.z_min || z > self.z_max {
            return 0;
        }
        self.x.partition_point(|&xi| xi <= x) as u32
    }
}

/// Feature descriptions as they appear in the vehicle file (`[[road.features]]`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FeatureDescription {
    HalfSineBump(HalfSineBump),
    Table(ProfileTable),
}

impl FeatureDescription {
    /// Checks the parameters; on error the offending field (relative to the feature) and
    /// what is wrong with its value.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let finite = |name: &'static str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err((name, format!("{v}: expected a finite number")))
            }
        };
        let lateral = |z_min: f64, z_max: f64| {
            if z_min < z_max {
                Ok(())
            } else {
                Err(("z_max", format!("{z_max}: expected above z_min = {z_min}")))
            }
        };
        match self {
            FeatureDescription::HalfSineBump(b) => {
                finite("start", b.start)?;
                finite("height", b.height)?;
                if !(b.length > 0.0 && b.length.is_finite()) {
                    return Err((
                        "length",
                        format!("{}: expected a finite length > 0", b.length),
                    ));
                }
                if b.direction.abs() != 1.0 {
                    return Err(("direction", format!("{}: expected 1 or -1", b.direction)));
                }
                lateral(b.z_min, b.z_max)
            }
            FeatureDescription::Table(t) => {
                if t.x.len() != t.h.len() || t.x.len() < 2 {
                    return Err((
                        "h",
                        format!(
                            "x has {} and h has {} values: expected equal lengths >= 2",
                            t.x.len(),
                            t.h.len()
                        ),
                    ));
                }
                for (&x, &h) in t.x.iter().zip(&t.h) {
                    finite("x", x)?;
                    finite("h", h)?;
                }
                if t.x.windows(2).any(|w| !(w[1] > w[0])) {
                    return Err(("x", "expected strictly increasing values".into()));
                }
                lateral(t.z_min, t.z_max)
            }
        }
    }
    pub fn build(&self) -> Box<dyn RoadFeature> {
        match self {
            FeatureDescription::HalfSineBump(b) => Box::new(b.clone()),
            FeatureDescription::Table(t) => Box::new(t.clone()),
        }
    }
}

/// Flat ground plus features (heights add).
#[derive(Debug, Default)]
pub struct Road {
    pub ground_height: f64,
    pub features: Vec<Box<dyn RoadFeature>>,
}

impl Road {
    pub fn flat(ground_height: f64) -> Self {
        Self {
            ground_height,
            features: vec![],
        }
    }
    /// Absolute road height (Y) and slopes at `(x, z)`.
    pub fn height(&self, x: f64, z: f64) -> Height {
        let mut out = Height {
            h: self.ground_height,
            ..Default::default()
        };
        for f in &self.features {
            let h = f.height(x, z);
            out.h += h.h;
            out.dh_dx += h.dh_dx;
            out.dh_dz += h.dh_dz;
        }
        out
    }
    /// Combined smooth-piece index (each feature gets 4 bits).
    pub fn piece(&self, x: f64, z: f64) -> u32 {
        self.features.iter().enumerate().fold(0, |acc, (k, f)| {
            acc | (f.piece(x, z).min(15) << (4 * k.min(7)))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_sine_bump_shape_slope_and_lateral_extent() {
        let b = HalfSineBump {
            start: -6.0,
            direction: -1.0,
            length: 1.0,
            height: 0.1,
            z_min: -1.6,
            z_max: -1.4,
        };
        // Crest halfway, zero at both ends, nothing beside the track or before the start.
        assert!((b.height(-6.5, -1.5).h - 0.1).abs() < 1e-15);
        assert!(b.height(-6.0, -1.5).h.abs() < 1e-15);
        assert!(b.height(-7.0, -1.5).h.abs() < 1e-15);
        assert_eq!(b.height(-6.5, -1.3).h, 0.0);
        assert_eq!(b.height(-5.9, -1.5).h, 0.0);
        let h = 1e-6;
        let x = -6.3;
        let fd = (b.height(x + h, -1.5).h - b.height(x - h, -1.5).h) / (2.0 * h);
        // Central difference of a sine: truncation ~h^2 H k^3 ~ 3e-12.
        assert!((fd - b.height(x, -1.5).dh_dx).abs() < 1e-8);
        assert_eq!(
            (
                b.piece(-5.5, -1.5),
                b.piece(-6.5, -1.5),
                b.piece(-7.5, -1.5)
            ),
            (0, 1, 2)
        );
    }

    #[test]
    fn table_profile_interpolates_linearly() {
        let t = ProfileTable {
            x: vec![0.0, 1.0, 3.0],
            h: vec![0.0, 0.2, 0.0],
            z_min: -1.0,
            z_max: 1.0,
        };
        assert!((t.height(0.5, 0.0).h - 0.1).abs() < 1e-15);
        assert!((t.height(2.0, 0.0).h - 0.1).abs() < 1e-15);
        assert!((t.height(2.0, 0.0).dh_dx + 0.1).abs() < 1e-15);
        assert_eq!(t.height(4.0, 0.0).h, 0.0);
    }
}
