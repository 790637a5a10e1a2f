//! The FRF-based ride estimate (issue 10, part 6; docs/linear-analysis.md "Ride from the
//! FRFs"): the seat's weighted r.m.s. vertical acceleration `a_w` (ISO 2631-1 eqn 1, Wk)
//! predicted from an ISO 8608 road's displacement PSD through the linear analysis' FRFs,
//! without a time run.
//!
//! At speed `V` (along X) the road under wheel `i` is the track profile delayed by its
//! position: `h_i(t) = r_j(V t + x_i V / v_x)` for the track `j` the wheel runs on, so in
//! the frequency domain wheel `i` carries the phase `exp(j w x_i / v_x)` (the rear wheels
//! lag the front ones by the wheelbase over `V`). Per track the temporal one-sided PSD is
//! `G_t(f) = Gd(f / V) / V` with `Gd(n) = Gd(n0) (n / n0)^-w` over the road's band; two
//! tracks have the cross-spectrum `sqrt(c) G_t` (docs/roads.md, coherence `c`). With
//! `A_j(f) = sum_{i on j} H_i(f) exp(j w x_i / v_x)` (H_i: road height under wheel i to
//! seat acceleration),
//!
//! `S_a(f) = G_t(f) [ sum_j |A_j|^2 + sqrt(c) sum_{j != k} Re(A_j conj(A_k)) ]`
//!
//! and `a_w^2 = integral |W_k(f)|^2 S_a(f) df` (the analog Wk of flexvd-ride), by the
//! trapezoidal rule on a logarithmic grid over the road's temporal band `[n_lo V, n_hi V]`.

use crate::linear::LinearAnalysis;
use crate::road::iso8608::N0;
use crate::road::{FeatureDescription, Iso8608Description};
use crate::vehicle::Vehicle;
use flexvd_mbd::linearization::C64;
use flexvd_ride::{Weighting, WeightingKind};

/// Frequency points of the integration grid per decade: at 800 the grid spacing (0.29 %)
/// resolves the narrowest resonance (the 11 Hz chassis mode, zeta 0.057: half-power band
/// 1.25 Hz = 11 %) with ~40 points; doubling it changes a_w by < 1e-4 (tested).
pub const POINTS_PER_DECADE: usize = 800;

/// An ISO 8608 road as a spectrum: what the ride estimate needs of it.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadSpectrum {
    /// `Gd(n0)` [m^3] at `n0 = 0.1` cycles/m.
    pub gd_n0: f64,
    pub waviness: f64,
    /// Spatial band [cycles/m].
    pub band: [f64; 2],
    /// Magnitude-squared coherence between tracks.
    pub coherence: f64,
    /// Lateral band of each track [m].
    pub tracks: Vec<[f64; 2]>,
}

impl RoadSpectrum {
    pub fn from_iso8608(d: &Iso8608Description) -> Self {
        Self {
            gd_n0: d.gd_n0(),
            waviness: d.waviness,
            band: d.band,
            coherence: d.coherence,
            tracks: d.tracks.clone(),
        }
    }
    /// The first ISO 8608 feature of the vehicle's road, if any.
    pub fn of_vehicle(v: &Vehicle) -> Option<Self> {
        v.description.road.features.iter().find_map(|f| match f {
            FeatureDescription::Iso8608(d) => Some(Self::from_iso8608(d)),
            _ => None,
        })
    }
    /// ISO 8608 displacement PSD `Gd(n)` [m^3] (0 outside the band).
    pub fn gd(&self, n: f64) -> f64 {
        if n < self.band[0] || n > self.band[1] {
            return 0.0;
        }
        self.gd_n0 * (n / N0).powf(-self.waviness)
    }
}

/// The estimate at one seat.
#[derive(Debug, Clone, PartialEq)]
pub struct SeatRide {
    pub seat: String,
    /// Wk-weighted r.m.s. vertical acceleration [m/s^2].
    pub a_w: f64,
    /// Unweighted r.m.s. over the road's band [m/s^2].
    pub rms: f64,
}

/// One-sided PSD of the vertical acceleration of chassis point `seat` at `f` [Hz], for
/// the vehicle moving at `velocity_x` [m/s] along X over `road` [(m/s^2)^2/Hz].
pub fn seat_acceleration_psd(
    a: &LinearAnalysis,
    vehicle: &Vehicle,
    seat: usize,
    road: &RoadSpectrum,
    velocity_x: f64,
    f: f64,
) -> Option<f64> {
    let mut frf = Vec::with_capacity(vehicle.description.wheels.len());
    for i in 0..vehicle.description.wheels.len() {
        frf.push(a.seat_acceleration_frf(i, seat, f)?);
    }
    Some(psd_of_frfs(vehicle, road, velocity_x, f, &frf))
}

/// The seat's PSD at `f` from its acceleration FRF per wheel (`frf[i]`, wheel order).
fn psd_of_frfs(
    vehicle: &Vehicle,
    road: &RoadSpectrum,
    velocity_x: f64,
    f: f64,
    frf: &[C64],
) -> f64 {
    let speed = velocity_x.abs();
    let w = 2.0 * std::f64::consts::PI * f;
    let g_t = road.gd(f / speed) / speed;
    let mut per_track = vec![C64::new(0.0, 0.0); road.tracks.len()];
    for (i, wheel) in vehicle.description.wheels.iter().enumerate() {
        let [x, _, z] = wheel.centre;
        let Some(j) = road.tracks.iter().position(|t| z >= t[0] && z <= t[1]) else {
            continue;
        };
        per_track[j] += frf[i] * C64::from_polar(1.0, w * x / velocity_x);
    }
    let mut s = 0.0;
    for (j, aj) in per_track.iter().enumerate() {
        for (k, ak) in per_track.iter().enumerate() {
            let gamma = if j == k { 1.0 } else { road.coherence.sqrt() };
            s += gamma * (aj * ak.conj()).re;
        }
    }
    g_t * s
}

/// `a_w` and r.m.s. of every seat point for the vehicle at `velocity_x` over `road`, with
/// `points_per_decade` grid points (use [`POINTS_PER_DECADE`]). Errors name what is
/// missing (no forward speed, an empty band, a singular dynamic stiffness).
pub fn ride_estimate(
    a: &LinearAnalysis,
    vehicle: &Vehicle,
    road: &RoadSpectrum,
    velocity_x: f64,
    points_per_decade: usize,
) -> Result<Vec<SeatRide>, String> {
    let speed = velocity_x.abs();
    if !(speed > 0.0 && speed.is_finite()) {
        return Err(format!(
            "velocity X {velocity_x} m/s: the road PSD maps to time only at a forward speed"
        ));
    }
    if !(road.band[0] > 0.0 && road.band[1] > road.band[0]) {
        return Err(format!(
            "road band {:?} cycles/m: expected 0 < low < high",
            road.band
        ));
    }
    if points_per_decade < 1 {
        return Err("points per decade: expected at least 1".into());
    }
    let (f_lo, f_hi) = (road.band[0] * speed, road.band[1] * speed);
    let n = ((f_hi / f_lo).log10() * points_per_decade as f64)
        .ceil()
        .max(2.0) as usize;
    let grid: Vec<f64> = (0..=n)
        .map(|k| f_lo * (f_hi / f_lo).powf(k as f64 / n as f64))
        .collect();
    let wk = Weighting::new(WeightingKind::Wk);
    let seats = vehicle.chassis_points.len();
    // Per seat: the previous grid point (f, S, |Wk|^2 S) and the running integrals.
    let mut prev: Vec<Option<(f64, f64, f64)>> = vec![None; seats];
    let mut ms = vec![(0.0, 0.0); seats];
    let mut frf = vec![C64::new(0.0, 0.0); vehicle.description.wheels.len()];
    for &f in &grid {
        // One factorization per frequency for every wheel and seat.
        let x = a
            .responses_to_road(f)
            .ok_or_else(|| format!("singular dynamic stiffness at {f} Hz"))?;
        for seat in 0..seats {
            for (i, xi) in x.iter().enumerate() {
                frf[i] = a.seat_acceleration_of(seat, xi, f);
            }
            let s = psd_of_frfs(vehicle, road, velocity_x, f, &frf);
            let sw = wk.magnitude(f).powi(2) * s;
            if let Some((f0, s0, sw0)) = prev[seat] {
                ms[seat].0 += 0.5 * (s0 + s) * (f - f0);
                ms[seat].1 += 0.5 * (sw0 + sw) * (f - f0);
            }
            prev[seat] = Some((f, s, sw));
        }
    }
    let out = vehicle
        .chassis_points
        .iter()
        .zip(&ms)
        .map(|(p, (ms, ms_w))| SeatRide {
            seat: p.name.clone(),
            a_w: ms_w.sqrt(),
            rms: ms.sqrt(),
        })
        .collect();
    Ok(out)
}
