//! ISO 8608 random road profiles (ISO 8608:2016, "Mechanical vibration - Road surface
//! profiles - Reporting of measured data"), generated per wheel track as a sum of
//! cosines with random phases (docs/roads.md; Shinozuka & Jan 1972, Cebon 1999 ch. 4):
//!
//! - displacement PSD `Gd(n) = Gd(n0) (n / n0)^-w`, `n0 = 0.1` cycles/m, over the band
//!   `[n_lo, n_hi]` (zero outside); `Gd(n0)` from the class (the geometric mean of the
//!   class range, ISO 8608 Table 1) or given;
//! - `N = ceil((n_hi - n_lo) L)` equal bins of width `dn <= 1/L` (the profile does not
//!   repeat within the road length `L`), a cosine at each bin centre `n_i` with amplitude
//!   `A_i = sqrt(2 integral_bin Gd dn)` (the bin's exact variance);
//! - phases from ChaCha8 seeded by `seed`: first `N` common phases `phi_i`, then `N` own
//!   phases `psi_ji` per track `j`; track `j` is
//!   `r_j(s) = sum_i A_i [c^(1/4) cos(2 pi n_i s + phi_i) + sqrt(1 - sqrt(c)) cos(2 pi n_i s + psi_ji)]`,
//!   so each track has the PSD `Gd` in expectation, the cross-spectrum of two tracks is
//!   `sqrt(c) Gd` and their magnitude-squared coherence is `c` at every frequency
//!   (0: independent, 1: identical);
//! - a lead-in and lead-out: `h = w(s) r(s)` with the C2 smoothstep
//!   `w = 10 t^3 - 15 t^4 + 6 t^5` over `lead_in` metres at each end, so the road leaves
//!   and rejoins the ground with zero height, slope and curvature: no kinks anywhere;
//! - `h`, `dh/ds` and `d2h/ds2` are computed exactly on a grid of spacing `ds` (default
//!   `1 / (16 n_hi)`) and interpolated between by quintic Hermite (C2; error below
//!   1e-8 of the road's rms for 16 points per wavelength, ~1000x below the cubic's, see
//!   the unit test).
//!   C2 rather than C1 for the integrator: a cubic's curvature jumps at every grid point
//!   (every 2 ms at 10 m/s) held the Adams method at order 5-6 and 0.6 ms steps.

use super::hermite::QuinticGrid;
use super::{Height, RoadFeature};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use serde::Deserialize;

/// ISO 8608 reference spatial frequency [cycles/m].
pub const N0: f64 = 0.1;
/// Largest grid (points per track) and work (components x points) a description may ask
/// for: beyond, the description is rejected rather than allocated.
pub const MAX_POINTS: usize = 10_000_000;
pub const MAX_WORK: f64 = 4e9;
/// Accepted reference PSD `Gd(n0)`: ISO 8608's classes span 1.6e-5 (A) to 0.26 m^3 (H);
/// four decades of margin below A, a factor 40 above H.
pub const GD_N0: flexvd_files::Range = flexvd_files::Range::new(1e-9, 10.0, "m^3");
/// Accepted spatial frequencies of the band: wavelengths from 10 km to 1 cm.
pub const SPATIAL_FREQUENCY: flexvd_files::Range =
    flexvd_files::Range::new(1e-4, 100.0, "cycles/m");

/// `Gd(n0)` [m^3] of ISO 8608 class `A`..`H` (geometric mean of the class, Table 1:
/// 16e-6 for A, times 4 per class).
pub fn class_gd_n0(class: &str) -> Option<f64> {
    let k = "ABCDEFGH".find(class.trim().to_ascii_uppercase().as_str())?;
    (class.trim().len() == 1).then(|| 16e-6 * 4f64.powi(k as i32))
}

/// A random road as it appears in the vehicle file (`kind = "iso8608"`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Iso8608Description {
    /// ISO class "A".."H" (or give `gd_n0`).
    #[serde(default)]
    pub class: Option<String>,
    /// Reference PSD `Gd(n0)` [m^3], overrides the class.
    #[serde(default)]
    pub gd_n0: Option<f64>,
    /// PSD slope `w` (ISO: 2).
    #[serde(default = "two")]
    pub waviness: f64,
    /// Spatial frequency band [cycles/m] (default: ISO's 0.011 .. 2.83).
    #[serde(default = "iso_band")]
    pub band: [f64; 2],
    pub seed: u64,
    /// X where the road's distance 0 lies, and the travel direction (+1: toward +X).
    pub start: f64,
    pub direction: f64,
    /// Road length [m].
    pub length: f64,
    /// Smooth ramp at each end [m].
    #[serde(default = "five")]
    pub lead_in: f64,
    /// Grid spacing [m] (default `1 / (16 n_hi)`).
    #[serde(default)]
    pub spacing: Option<f64>,
    /// Magnitude-squared coherence between tracks, 0..=1.
    #[serde(default)]
    pub coherence: f64,
    /// Lateral band `[z_min, z_max]` of each track.
    pub tracks: Vec<[f64; 2]>,
}

fn two() -> f64 {
    2.0
}
fn five() -> f64 {
    5.0
}
fn iso_band() -> [f64; 2] {
    [0.011, 2.83]
}

impl Iso8608Description {
    pub fn gd_n0(&self) -> f64 {
        self.gd_n0
            .or_else(|| self.class.as_deref().and_then(class_gd_n0))
            .unwrap_or(f64::NAN)
    }
    /// The target one-sided displacement PSD [m^3] at `n` [cycles/m].
    pub fn psd(&self, n: f64) -> f64 {
        if n < self.band[0] || n > self.band[1] {
            0.0
        } else {
            self.gd_n0() * (n / N0).powf(-self.waviness)
        }
    }
    /// `integral_a^b Gd dn` in closed form.
    fn psd_integral(&self, a: f64, b: f64) -> f64 {
        let (g, w) = (self.gd_n0(), self.waviness);
        if (w - 1.0).abs() < 1e-12 {
            g * N0 * (b / a).ln()
        } else {
            g * N0.powf(w) * (b.powf(1.0 - w) - a.powf(1.0 - w)) / (1.0 - w)
        }
    }
    pub fn spacing(&self) -> f64 {
        self.spacing.unwrap_or(1.0 / (16.0 * self.band[1]))
    }
    pub fn components(&self) -> usize {
        (((self.band[1] - self.band[0]) * self.length).ceil() as usize).max(1)
    }

    /// Checks the parameters: the offending field and what is wrong.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let g = self.gd_n0();
        if self.gd_n0.is_none() {
            match &self.class {
                None => return Err(("class", "missing: give class (A-H) or gd_n0".into())),
                Some(c) if class_gd_n0(c).is_none() => {
                    return Err(("class", format!("'{c}': expected one of A B C D E F G H")));
                }
                _ => {}
            }
        }
        if !(g > 0.0 && g.is_finite()) {
            return Err(("gd_n0", format!("{g}: expected a finite PSD > 0 m^3")));
        }
        if !(self.waviness.is_finite() && self.waviness > 0.0 && self.waviness < 10.0) {
            return Err((
                "waviness",
                format!("{}: expected 0 < w < 10", self.waviness),
            ));
        }
        let [lo, hi] = self.band;
        if !(lo > 0.0 && hi > lo && hi.is_finite()) {
            return Err((
                "band",
                format!("[{lo}, {hi}]: expected 0 < n_lo < n_hi cycles/m"),
            ));
        }
        if !self.start.is_finite() {
            return Err(("start", format!("{}: expected a finite X", self.start)));
        }
        if self.direction.abs() != 1.0 {
            return Err(("direction", format!("{}: expected 1 or -1", self.direction)));
        }
        if !(self.length > 0.0 && self.length.is_finite()) {
            return Err((
                "length",
                format!("{}: expected a length > 0 m", self.length),
            ));
        }
        if !(self.lead_in >= 0.0 && 2.0 * self.lead_in <= self.length) {
            return Err((
                "lead_in",
                format!(
                    "{}: expected 0 <= lead_in <= length / 2 = {}",
                    self.lead_in,
                    self.length / 2.0
                ),
            ));
        }
        let ds = self.spacing();
        if !(ds > 0.0 && ds <= 0.25 / hi) {
            return Err((
                "spacing",
                format!(
                    "{ds}: expected 0 < spacing <= 1 / (4 n_hi) = {} m",
                    0.25 / hi
                ),
            ));
        }
        let points = self.length / ds;
        if points > MAX_POINTS as f64 {
            return Err((
                "spacing",
                format!(
                    "{ds}: {points:.0} grid points over {} m, expected at most {MAX_POINTS}",
                    self.length
                ),
            ));
        }
        let work = points * self.components() as f64;
        if work > MAX_WORK {
            return Err((
                "band",
                format!(
                    "{} cosines x {points:.0} points = {work:.1e}: expected at most {MAX_WORK:.0e} (shorten the road or narrow the band)",
                    self.components()
                ),
            ));
        }
        if !(0.0..=1.0).contains(&self.coherence) {
            return Err((
                "coherence",
                format!("{}: expected 0 <= coherence <= 1", self.coherence),
            ));
        }
        if self.tracks.is_empty() {
            return Err((
                "tracks",
                "none: expected at least one [z_min, z_max]".into(),
            ));
        }
        for t in &self.tracks {
            if !(t[0] < t[1] && t[0].is_finite() && t[1].is_finite()) {
                return Err(("tracks", format!("{t:?}: expected z_min < z_max")));
            }
        }
        Ok(())
    }

    /// The grid spacing `ds` and, per track, the generated `[h, dh/ds, d2h/ds2]` at the grid
    /// points `s_k = k ds`, `k = 0..=m` (exact: the sum of cosines and its derivatives).
    fn generate(&self) -> (f64, Vec<Vec<[f64; 3]>>) {
        let n = self.components();
        let [lo, hi] = self.band;
        let dn = (hi - lo) / n as f64;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        // 53 random bits -> [0, 1): fixed here, independent of rand's distributions.
        let mut phase = || (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64) * TAU;
        use std::f64::consts::TAU;
        let common: Vec<f64> = (0..n).map(|_| phase()).collect();
        let own: Vec<Vec<f64>> = self
            .tracks
            .iter()
            .map(|_| (0..n).map(|_| phase()).collect())
            .collect();
        // Common weight a, own weight b, a^2 + b^2 = 1: the cross-spectrum is a^2 Gd, so
        // the magnitude-squared coherence is a^4 = c.
        let a2 = self.coherence.sqrt();
        let (ca, cb) = (a2.sqrt(), (1.0 - a2).sqrt());
        let freq: Vec<f64> = (0..n).map(|i| lo + (i as f64 + 0.5) * dn).collect();
        // Per track and component: r = sum Re(C e^{i 2 pi n s}), C = A (ca e^{i phi} + cb e^{i psi}).
        let coef: Vec<Vec<(f64, f64)>> = own
            .iter()
            .map(|psi| {
                (0..n)
                    .map(|i| {
                        let a = (2.0
                            * self.psd_integral(lo + i as f64 * dn, lo + (i + 1) as f64 * dn))
                        .sqrt();
                        (
                            a * (ca * common[i].cos() + cb * psi[i].cos()),
                            a * (ca * common[i].sin() + cb * psi[i].sin()),
                        )
                    })
                    .collect()
            })
            .collect();
        let ds = self.spacing();
        let m = (self.length / ds).ceil() as usize;
        let ds = self.length / m as f64;
        let mut out = vec![vec![[0.0; 3]; m + 1]; self.tracks.len()];
        // Per component, e^{i w s_k} by rotation from grid point to grid point (one complex
        // product instead of a sine and cosine per point), re-seeded exactly every
        // `RESEED` points: the product's rounding drifts by ~1e-16 per point, so between
        // seeds the phase error stays below ~1e-14 rad.
        const RESEED: usize = 64;
        let omega: Vec<f64> = freq.iter().map(|f| TAU * f).collect();
        let rot: Vec<(f64, f64)> = omega.iter().map(|w| (w * ds).sin_cos()).collect();
        let mut phasor: Vec<(f64, f64)> = vec![(0.0, 1.0); n];
        for k in 0..=m {
            let sk = k as f64 * ds;
            for i in 0..n {
                let w = omega[i];
                let (sn, cs) = if k % RESEED == 0 {
                    (w * sk).sin_cos()
                } else {
                    let (s0, c0) = phasor[i];
                    let (sr, cr) = rot[i];
                    (s0 * cr + c0 * sr, c0 * cr - s0 * sr)
                };
                phasor[i] = (sn, cs);
                for (j, c) in coef.iter().enumerate() {
                    let (re, im) = c[i];
                    let v = re * cs - im * sn;
                    let o = &mut out[j][k];
                    o[0] += v;
                    o[1] += w * (-re * sn - im * cs);
                    o[2] -= w * w * v;
                }
            }
            let (wv, dw, ddw) = self.taper(sk);
            for track in out.iter_mut() {
                let [r, dr, ddr] = track[k];
                track[k] = [wv * r, dw * r + wv * dr, ddw * r + 2.0 * dw * dr + wv * ddr];
            }
        }
        (ds, out)
    }

    /// The lead-in/lead-out window `w(s)` with `dw/ds` and `d2w/ds2` (C2 smoothstep at
    /// both ends).
    fn taper(&self, s: f64) -> (f64, f64, f64) {
        let l = self.lead_in;
        if l == 0.0 {
            return (1.0, 0.0, 0.0);
        }
        let step = |t: f64| {
            let t = t.clamp(0.0, 1.0);
            (
                t * t * t * (10.0 - 15.0 * t + 6.0 * t * t),
                30.0 * t * t * (1.0 - t) * (1.0 - t) / l,
                60.0 * t * (1.0 - t) * (1.0 - 2.0 * t) / (l * l),
            )
        };
        let (a, da, dda) = step(s / l);
        // b(s) = step((L - s) / l): its slope changes sign, its curvature does not.
        let (b, db, ddb) = step((self.length - s) / l);
        (a * b, da * b - a * db, dda * b - 2.0 * da * db + a * ddb)
    }

    pub fn build(&self) -> Iso8608Road {
        let (ds, tracks) = self.generate();
        Iso8608Road {
            start: self.start,
            direction: self.direction,
            length: self.length,
            tracks: self
                .tracks
                .iter()
                .zip(tracks)
                .map(|(band, v)| {
                    let col = |c: usize| v.iter().map(|p| p[c]).collect::<Vec<f64>>();
                    (*band, QuinticGrid::new(ds, &col(0), &col(1), &col(2)))
                })
                .collect(),
        }
    }
}

/// A generated random road: one C2 profile per lateral track band.
#[derive(Debug, Clone)]
pub struct Iso8608Road {
    pub start: f64,
    pub direction: f64,
    pub length: f64,
    pub tracks: Vec<([f64; 2], QuinticGrid)>,
}

impl Iso8608Road {
    /// Height and slope `dh/ds` of track `j` at road distance `s` (0 off the road).
    pub fn track_height(&self, j: usize, s: f64) -> (f64, f64) {
        if !(0.0..=self.length).contains(&s) {
            return (0.0, 0.0);
        }
        self.tracks[j].1.eval(s)
    }
}

impl RoadFeature for Iso8608Road {
    fn height(&self, x: f64, z: f64) -> Height {
        let Some(j) = self.tracks.iter().position(|(b, _)| z >= b[0] && z <= b[1]) else {
            return Height::default();
        };
        let (h, dh) = self.track_height(j, (x - self.start) * self.direction);
        Height {
            h,
            dh_dx: dh * self.direction,
            dh_dz: 0.0,
        }
    }
    /// None: the taper makes the road C2 where it meets the ground, and the quintic
    /// Hermite interpolant is C2 at the grid points.
    fn kinks(&self, _z: f64, _out: &mut Vec<f64>) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::hermite::Hermite;
    use std::f64::consts::TAU;

    fn class_c(spacing: Option<f64>) -> Iso8608Description {
        Iso8608Description {
            class: Some("C".into()),
            gd_n0: None,
            waviness: 2.0,
            band: iso_band(),
            seed: 7,
            start: 0.0,
            direction: 1.0,
            length: 60.0,
            lead_in: 5.0,
            spacing,
            coherence: 0.3,
            tracks: vec![[-0.3, 0.3], [-1.8, -1.2]],
        }
    }

    /// The interpolated road against the exact sum of cosines halfway between grid points
    /// (the generator's own exact values on a grid of half the spacing), within the
    /// quintic Hermite error bound; the cubic Hermite on the same grid errs far more.
    #[test]
    fn quintic_road_is_within_its_interpolation_error_bound() {
        let d = class_c(None);
        let (ds, coarse) = d.generate();
        let fine_d = class_c(Some(ds / 2.0));
        let (ds2, fine) = fine_d.generate();
        assert_eq!(fine[0].len(), 2 * coarse[0].len() - 1, "{ds} {ds2}");
        // Hermite error with value, slope and curvature matched at both ends:
        // f^(6)(xi) / 6! (s - a)^3 (s - b)^3, at the midpoint |.| <= f^(6) ds^6 / (720 * 64).
        // Per component f^(6) <= |C_i| (2 pi n_i)^6, |C_i| <= A_i (c^(1/4) + sqrt(1 -
        // sqrt(c))) <= sqrt(2) A_i; summed over components (the taper excluded: only the
        // interior beyond the lead-ins is checked).
        let n = d.components();
        let dn = (d.band[1] - d.band[0]) / n as f64;
        let bound: f64 = (0..n)
            .map(|i| {
                let lo = d.band[0] + i as f64 * dn;
                let a = (2.0 * d.psd_integral(lo, lo + dn)).sqrt();
                let k = TAU * (lo + 0.5 * dn);
                2f64.sqrt() * a * (k * ds).powi(6) / (720.0 * 64.0)
            })
            .sum();
        let road = d.build();
        for (j, track) in road.tracks.iter().enumerate() {
            let (mut worst, mut worst_cubic, mut rms) = (0f64, 0f64, 0f64);
            let pts = &coarse[j];
            let cubic = Hermite::with_slopes(
                (0..pts.len()).map(|k| k as f64 * ds).collect(),
                pts.iter().map(|p| p[0]).collect(),
                pts.iter().map(|p| p[1]).collect(),
            );
            for k in 0..pts.len() - 1 {
                let s = (k as f64 + 0.5) * ds;
                let exact = fine[j][2 * k + 1][0];
                rms += exact * exact;
                if s < d.lead_in || s > d.length - d.lead_in {
                    continue;
                }
                worst = worst.max((track.1.eval(s).0 - exact).abs());
                worst_cubic = worst_cubic.max((cubic.eval(s).0 - exact).abs());
            }
            let rms = (rms / pts.len() as f64).sqrt();
            // Plus round-off of the phasor recurrence and the sums, ~1e-14 of the height.
            assert!(
                worst <= bound + 1e-13,
                "track {j}: {worst:.3e} m > bound {bound:.3e} m"
            );
            // The bound is of the order of the error (not loose by orders of magnitude:
            // it adds every component's worst case) and the cubic is ~1000x worse (its
            // error ~ ds^4 / 384 x h^(4) instead of ds^6 / 46080 x h^(6)). Measured
            // 2026-12-15: quintic 8.0e-11 / 6.0e-11 m (bound 3.3e-10 m), cubic 8.1e-8 /
            // 6.1e-8 m, road rms 9.8e-3 / 1.7e-2 m.
            assert!(worst > bound * 1e-2, "{worst:.3e} vs {bound:.3e}");
            assert!(
                worst_cubic > 300.0 * worst,
                "{worst_cubic:.3e} vs {worst:.3e}"
            );
            assert!(worst < 1e-8 * rms, "{worst:.3e} vs rms {rms:.3e}");
        }
    }

    /// The grid values agree with a direct evaluation (sine and cosine at every point)
    /// to round-off: the phasor recurrence does not drift between its reseeds.
    #[test]
    fn phasor_recurrence_matches_direct_evaluation() {
        let d = class_c(None);
        let (ds, g) = d.generate();
        let mut one = d.clone();
        one.tracks.truncate(1);
        let n = d.components();
        let dn = (d.band[1] - d.band[0]) / n as f64;
        // Re-derive the phases as generate does.
        let mut rng = ChaCha8Rng::seed_from_u64(d.seed);
        let mut phase = || (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64) * TAU;
        let common: Vec<f64> = (0..n).map(|_| phase()).collect();
        let own: Vec<f64> = (0..n).map(|_| phase()).collect();
        let a2 = d.coherence.sqrt();
        let (ca, cb) = (a2.sqrt(), (1.0 - a2).sqrt());
        let mut worst = 0f64;
        for k in (0..g[0].len()).step_by(37) {
            let s = k as f64 * ds;
            let mut r = 0.0;
            for i in 0..n {
                let lo = d.band[0] + i as f64 * dn;
                let a = (2.0 * d.psd_integral(lo, lo + dn)).sqrt();
                let w = TAU * (lo + 0.5 * dn) * s;
                r += a * (ca * (w + common[i]).cos() + cb * (w + own[i]).cos());
            }
            let (wv, _, _) = d.taper(s);
            worst = worst.max((wv * r - g[0][k][0]).abs());
        }
        // Heights ~1e-2 m from ~200 terms: round-off ~1e-15 m per term.
        assert!(worst < 1e-12, "{worst:.3e}");
    }
}
