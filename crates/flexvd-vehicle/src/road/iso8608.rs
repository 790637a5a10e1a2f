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
//! - `h`, `dh/ds` and `d2h/ds2` are computed exactly (to round-off, by a chirp-z
//!   transform: [`chirp_z`]) on a grid of spacing `ds` (default `1 / (16 n_hi)`) and
//!   interpolated between by quintic Hermite (C2; error below
//!   1e-8 of the road's rms for 16 points per wavelength, ~1000x below the cubic's, see
//!   the unit test).
//!   C2 rather than C1 for the integrator: a cubic's curvature jumps at every grid point
//!   (every 2 ms at 10 m/s) held the Adams method at order 5-6 and 0.6 ms steps.

use super::hermite::QuinticGrid;
use super::{Height, RoadFeature};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rustfft::num_complex::Complex64 as C64;
use serde::Deserialize;

/// ISO 8608 reference spatial frequency [cycles/m].
pub const N0: f64 = 0.1;
/// Largest grid (points per track, and over all tracks together: 24 bytes each, so at most
/// 240 MB of grid) and number of components a description may ask for: beyond, the
/// description is rejected rather than allocated. The generation costs
/// O((components + points) log) (chirp-z transform) and holds O(components + block) at a
/// time besides the grid: 1e6 components is ~100 MB of work buffers.
pub const MAX_POINTS: usize = 10_000_000;
pub const MAX_COMPONENTS: usize = 1_000_000;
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
        if self.components() > MAX_COMPONENTS {
            return Err((
                "band",
                format!(
                    "{} cosines over [{lo}, {hi}] cycles/m and {} m: expected at most {MAX_COMPONENTS} (shorten the road or narrow the band)",
                    self.components(),
                    self.length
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
        let all = points * self.tracks.len() as f64;
        if all > MAX_POINTS as f64 {
            return Err((
                "tracks",
                format!(
                    "{} tracks x {points:.0} grid points = {all:.0}: expected at most {MAX_POINTS} in all (fewer tracks, a shorter road or a coarser spacing)",
                    self.tracks.len()
                ),
            ));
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
        // r(s_k) = Re sum_i C_i e^{j w_i s_k}, w_i = w_0 + i dw, s_k = k ds: the base phasor
        // e^{j w_0 s_k} times a sum over i of C_i z^{i k}, z = e^{j dw ds}: a chirp-z
        // transform, O((N + m) log) instead of the N m cosines of the direct sum. The
        // slope and curvature are the same sums over C_i (j w_i) and C_i (-w_i^2).
        let w0 = TAU * freq[0];
        let omega: Vec<f64> = freq.iter().map(|f| TAU * f).collect();
        let theta = TAU * dn * ds;
        for (j, c) in coef.iter().enumerate() {
            let sets: Vec<Vec<C64>> = (0..3)
                .map(|d| {
                    c.iter()
                        .zip(&omega)
                        .map(|(&(re, im), &w)| {
                            let ci = C64::new(re, im);
                            match d {
                                0 => ci,
                                1 => ci * C64::new(0.0, w),
                                _ => ci * -(w * w),
                            }
                        })
                        .collect()
                })
                .collect();
            let track = &mut out[j];
            chirp_z(&sets, theta, m + 1, |k0, block| {
                for (kb, o) in track[k0..k0 + block[0].len()].iter_mut().enumerate() {
                    let sk = (k0 + kb) as f64 * ds;
                    let base = C64::from_polar(1.0, w0 * sk);
                    let [r, dr, ddr] = [0, 1, 2].map(|d| (base * block[d][kb]).re);
                    let (wv, dw, ddw) = self.taper(sk);
                    *o = [wv * r, dw * r + wv * dr, ddw * r + 2.0 * dw * dr + wv * ddr];
                }
            });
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

/// `y[d][k] = sum_i c[d][i] z^(i k)`, `z = e^{j theta}`, `k = 0..count`, for each
/// coefficient set `c[d]` (equal lengths), handed to `emit(k0, y[..][k0..k0 + len])`
/// block by block (memory O(N + block), not O(count)): Bluestein's chirp-z transform (L. Bluestein,
/// "A linear filtering approach to the computation of discrete Fourier transform", IEEE
/// Trans. Audio Electroacoust. 18(4), 1970), `i k = (i^2 + k^2 - (k - i)^2) / 2`, so the
/// sum is a convolution done by FFTs (rustfft). In blocks of outputs: block `k0..k0 + b`
/// is the transform of `c_i z^(i k0)` with `k < b`, which keeps the chirp's phases
/// `theta k^2 / 2` below ~1e4 rad (rounding ~1e-12 rad). Written here: rustfft has the
/// FFT, not the chirp-z transform.
fn chirp_z(c: &[Vec<C64>], theta: f64, count: usize, mut emit: impl FnMut(usize, &[Vec<C64>])) {
    let n = c.first().map_or(0, Vec::len);
    if n == 0 || count == 0 {
        return;
    }
    let chirp = |x: f64| C64::from_polar(1.0, 0.5 * theta * x * x);
    let max_block = ((2e4 / theta.abs().max(1e-300)).sqrt() as usize).clamp(64, 1 << 20);
    let b = count.min(max_block);
    let p = (n + b - 1).next_power_of_two();
    let mut planner = rustfft::FftPlanner::<f64>::new();
    let (fwd, inv) = (planner.plan_fft_forward(p), planner.plan_fft_inverse(p));
    // The kernel v_q = conj(chirp(q)) for q = -(n-1)..b-1, stored circularly.
    let mut v = vec![C64::new(0.0, 0.0); p];
    for q in 0..b {
        v[q] = chirp(q as f64).conj();
    }
    for q in 1..n {
        v[p - q] = chirp(q as f64).conj();
    }
    fwd.process(&mut v);
    let scale = 1.0 / p as f64;
    let mut work = vec![C64::new(0.0, 0.0); p];
    let mut y = vec![vec![C64::new(0.0, 0.0); b]; c.len()];
    let mut k0 = 0;
    while k0 < count {
        let len = b.min(count - k0);
        // z^(i k0) for this block (theta k0 <= ~2 pi dn L: small arguments).
        let shift = theta * k0 as f64;
        for (d, cd) in c.iter().enumerate() {
            work.fill(C64::new(0.0, 0.0));
            for (i, ci) in cd.iter().enumerate() {
                work[i] = ci * C64::from_polar(1.0, shift * i as f64) * chirp(i as f64);
            }
            fwd.process(&mut work);
            for (w, vq) in work.iter_mut().zip(&v) {
                *w *= vq * scale;
            }
            inv.process(&mut work);
            y[d].truncate(len);
            for (k, yk) in y[d].iter_mut().enumerate() {
                *yk = chirp(k as f64) * work[k];
            }
        }
        emit(k0, &y);
        k0 += len;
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
            // Plus round-off of the chirp-z generation, ~1e-12 of the height.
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

    /// The grid values (height, slope, curvature of both tracks) agree with a direct
    /// evaluation of the sum of cosines and its derivatives, on a road long enough for
    /// several chirp-z blocks: the transform computes the defining sum.
    #[test]
    fn chirp_z_generation_matches_direct_evaluation() {
        let mut d = class_c(None);
        d.length = 400.0;
        let (ds, g) = d.generate();
        let n = d.components();
        let dn = (d.band[1] - d.band[0]) / n as f64;
        // Several blocks: the block length is sqrt(2e4 / theta) outputs.
        let theta = TAU * dn * ds;
        assert!(
            g[0].len() as f64 > 2.0 * (2e4 / theta).sqrt(),
            "{} points",
            g[0].len()
        );
        // Re-derive the phases as generate does.
        let mut rng = ChaCha8Rng::seed_from_u64(d.seed);
        let mut phase = || (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64) * TAU;
        let common: Vec<f64> = (0..n).map(|_| phase()).collect();
        let own: Vec<Vec<f64>> = (0..2).map(|_| (0..n).map(|_| phase()).collect()).collect();
        let a2 = d.coherence.sqrt();
        let (ca, cb) = (a2.sqrt(), (1.0 - a2).sqrt());
        let mut worst = [0f64; 3];
        let mut scale = [0f64; 3];
        for k in (0..g[0].len()).step_by(53) {
            let s = k as f64 * ds;
            for (j, own) in own.iter().enumerate() {
                let (mut r, mut dr, mut ddr) = (0.0, 0.0, 0.0);
                for i in 0..n {
                    let lo = d.band[0] + i as f64 * dn;
                    let a = (2.0 * d.psd_integral(lo, lo + dn)).sqrt();
                    let w = TAU * (lo + 0.5 * dn);
                    let (p, q) = (w * s + common[i], w * s + own[i]);
                    r += a * (ca * p.cos() + cb * q.cos());
                    dr -= a * w * (ca * p.sin() + cb * q.sin());
                    ddr -= a * w * w * (ca * p.cos() + cb * q.cos());
                }
                let (wv, dw, ddw) = d.taper(s);
                let exact = [wv * r, dw * r + wv * dr, ddw * r + 2.0 * dw * dr + wv * ddr];
                for c in 0..3 {
                    worst[c] = worst[c].max((exact[c] - g[j][k][c]).abs());
                    scale[c] = scale[c].max(exact[c].abs());
                }
            }
        }
        // Round-off: ~1100 terms of the sums, the FFTs' ~log2(P) eps relative error and
        // the chirp phases' ~1e-12 rad: ~1e-12 of each quantity's size. Measured
        // 2026-12-15: 1.0e-12 / 8.7e-13 / 9.0e-13 of the largest height / slope /
        // curvature (4.5e-14 m, 5.3e-14, 5.6e-13 1/m); the bound has a 10x margin.
        for c in 0..3 {
            assert!(
                worst[c] < 1e-11 * scale[c],
                "{c}: {:.3e} of {:.3e}",
                worst[c],
                scale[c]
            );
        }
    }

    /// A road too long for the generator is refused with the field and the count; a 10 km
    /// road (refused by the direct sum's work limit before the chirp-z generation: 2.8e4
    /// cosines x 4.5e5 points) is generated, and its sample variance over 10 km matches
    /// the integral of Gd (the long road's estimate is much tighter than a short one's).
    #[test]
    fn long_roads_are_generated_and_too_long_ones_refused() {
        let mut d = class_c(Some(0.25 / 2.83));
        d.length = 4e5;
        let (field, msg) = d.validate().unwrap_err();
        assert_eq!(field, "band");
        assert!(
            msg.contains("cosines") && msg.contains("at most 1000000"),
            "{msg}"
        );

        // The grid over all tracks is bounded too: 2e6 points each are fine for 2 tracks,
        // not for 6 (the allocation would scale with the number of tracks in the file).
        let mut d = class_c(None);
        d.length = 2e6 * d.spacing();
        d.validate().unwrap();
        d.tracks = vec![[0.0, 1.0]; 6];
        let (field, msg) = d.validate().unwrap_err();
        assert_eq!(field, "tracks");
        assert!(
            msg.contains("6 tracks") && msg.contains("at most 10000000 in all"),
            "{msg}"
        );

        let mut d = class_c(None);
        d.length = 10_000.0;
        d.validate().unwrap();
        let (ds, g) = d.generate();
        let inner: Vec<f64> = g[0]
            .iter()
            .enumerate()
            .filter(|(k, _)| {
                let s = *k as f64 * ds;
                s > d.lead_in && s < d.length - d.lead_in
            })
            .map(|(_, p)| p[0])
            .collect();
        let mean = inner.iter().sum::<f64>() / inner.len() as f64;
        let var = inner.iter().map(|h| (h - mean).powi(2)).sum::<f64>() / inner.len() as f64;
        let exact = d.psd_integral(d.band[0], d.band[1]);
        // One realization: the variance is dominated by the longest waves (n_lo = 0.011
        // cycles/m, ~110 of them in 10 km), so its relative scatter is ~1/sqrt(110) ~ 10 %;
        // 30 % is three of those. Measured 2026-12-15 (seed 7): 2.217e-4 vs 2.318e-4 m^2
        // (ratio 0.956).
        assert!(
            (var / exact - 1.0).abs() < 0.3,
            "variance {var:.4e} vs integral of Gd {exact:.4e}"
        );
        assert!(g.iter().flatten().flatten().all(|v| v.is_finite()));
    }
}
