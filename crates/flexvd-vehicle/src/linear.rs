//! Whole-vehicle linear analysis at static equilibrium (issue 10, part 6;
//! docs/linear-analysis.md): the vehicle's static equilibrium on level ground, the
//! constrained linearization of `flexvd_mbd::linearization` about it, its modes named by
//! kinetic-energy participation (bounce, pitch, roll, wheel hop per corner, chassis
//! modes), and frequency response functions from the road height under each wheel to the
//! vertical acceleration of chassis points.
//!
//! Road input: the tire law sees the road only through `y_wheel - h` and
//! `ydot_wheel - hdot` (tire.rs), so the generalized force per unit road height is the
//! tire element's force with its wheel-centre marker moved down, `dQ/dh = -dQ_tire/dy`,
//! and likewise `dQ/dhdot` from the marker's velocity; both by central differences of the
//! tire element alone (exact for its quadratic stiffness and linear damping).
//!
//! Neutral motions: fore-aft, lateral and heading have no stiffness, each a double root
//! `s = 0` that the state-matrix eigen solver returns as a scatter of tiny real or complex
//! values with arbitrary mixtures as shapes. They are taken instead from the null space of
//! the reduced stiffness (`K_z v = lambda M_z v`, `lambda` below
//! `(2 pi NEUTRAL_FREQUENCY)^2`), in the basis where each moves exactly one of the
//! chassis' X, Z and heading by a unit and the other two not.
//!
//! The vehicle's forward speed does not enter: the tires carry no fore-and-aft force, so
//! on level ground the uniformly moving vehicle and the vehicle at rest have the same
//! linearization (the chassis' translation velocity adds no quadratic velocity forces).

use crate::vehicle::Vehicle;
use flexvd_mbd::data::Data;
use flexvd_mbd::equilibrium::{self, EquilibriumOptions, EquilibriumReport};
use flexvd_mbd::error::Failure;
use flexvd_mbd::force::{ForceElement, ForceInput};
use flexvd_mbd::linearization::{
    C64, Linearization, LinearizeOptions, Mode, linearize, modes, participation,
};
use nalgebra::{DMatrix, DVector};

/// Below this natural frequency a mode is a neutral motion (no stiffness: fore-aft,
/// lateral, heading) [Hz]; the suspension and tire modes are above 1 Hz.
pub const NEUTRAL_FREQUENCY: f64 = 0.05;

/// A mode with the motions that carry its kinetic energy.
#[derive(Debug, Clone)]
pub struct NamedMode {
    pub mode: Mode,
    /// The dominant motion ("bounce", "pitch", "wheel hop front_left", "chassis mode 2",
    /// "neutral: yaw", ...).
    pub name: String,
    /// Motions with their kinetic-energy fractions, largest first (fractions > 2 %).
    pub shares: Vec<(String, f64)>,
}

#[derive(Debug, Clone)]
pub struct LinearAnalysis {
    pub equilibrium: EquilibriumReport,
    pub linearization: Linearization,
    pub modes: Vec<NamedMode>,
    /// Per wheel: reduced generalized force per unit road height [N/m] and per unit road
    /// height rate [N s/m] under it.
    pub road_height_input: Vec<DVector<f64>>,
    pub road_rate_input: Vec<DVector<f64>>,
    /// Vertical (Y) position row of each marker in system coordinates at the equilibrium
    /// (n_q; zero for ground markers).
    vertical_rows: Vec<DVector<f64>>,
    /// The same for each chassis point (`seat_points`), elastic part included.
    seat_rows: Vec<DVector<f64>>,
}

/// Vertical (Y) position row of chassis point `p` in system coordinates at `q0`: central
/// differences of `r_y = (R + A(th) (x_n + S_n p))_y` along each chassis coordinate, one at
/// a time (along one coordinate `r_y` is at most quadratic, so the difference is exact to
/// rounding).
fn seat_row(
    vehicle: &Vehicle,
    q0: &DVector<f64>,
    p: &crate::chassis_points::ChassisPoint,
) -> DVector<f64> {
    let body = &vehicle.model.bodies[vehicle.chassis];
    let (o, n) = (body.offset, body.n_coords());
    let zeros = vec![0.0; n];
    let y = |q: &[f64]| p.motion(q, &zeros, &zeros).position[1];
    let mut q: Vec<f64> = q0.as_slice()[o..o + n].to_vec();
    let mut row = DVector::zeros(vehicle.model.n_q);
    let h = 1e-6;
    for c in 0..n {
        let x = q[c];
        q[c] = x + h;
        let up = y(&q);
        q[c] = x - h;
        let down = y(&q);
        q[c] = x;
        row[o + c] = (up - down) / (2.0 * h);
    }
    row
}

/// The neutral motions (module doc): `(name, reduced shape)` for fore-aft, lateral, yaw.
fn neutral_motions(vehicle: &Vehicle, lin: &Linearization) -> Vec<(String, DVector<f64>)> {
    let m = lin.n_dof();
    let Some(chol) = lin.mass.clone().cholesky() else {
        return vec![];
    };
    let l = chol.l();
    let Some(linv) = l.clone().try_inverse() else {
        return vec![];
    };
    let ks = (&lin.stiffness + lin.stiffness.transpose()) * 0.5;
    let a = &linv * ks * linv.transpose();
    let eig = nalgebra::SymmetricEigen::new((&a + a.transpose()) * 0.5);
    let w0 = 2.0 * std::f64::consts::PI * NEUTRAL_FREQUENCY;
    let null: Vec<usize> = (0..m).filter(|&i| eig.eigenvalues[i] < w0 * w0).collect();
    if null.is_empty() {
        return vec![];
    }
    let n0 = DMatrix::from_columns(
        &null
            .iter()
            .map(|&i| linv.transpose() * eig.eigenvectors.column(i))
            .collect::<Vec<_>>(),
    );
    // Rows of the chassis' X, Z and inertial rotation about Y (2 E(th) dth, sec. 1).
    let body = &vehicle.model.bodies[vehicle.chassis];
    let o = body.offset;
    let th = nalgebra::Vector4::new(lin.q0[o + 3], lin.q0[o + 4], lin.q0[o + 5], lin.q0[o + 6]);
    let e = flexvd_mbd::rotation::e_matrix(&th);
    let mut c = DMatrix::zeros(3, lin.q0.len());
    c[(0, o)] = 1.0;
    c[(1, o + 2)] = 1.0;
    for k in 0..4 {
        c[(2, o + 3 + k)] = 2.0 * e[(1, k)];
    }
    let labels = ["fore-aft", "lateral", "yaw"];
    let cn = &c * &lin.basis * &n0;
    let pure = (null.len() == 3).then(|| cn.try_inverse()).flatten();
    match pure {
        Some(inv) => {
            let v = &n0 * inv;
            (0..3)
                .map(|k| (labels[k].to_string(), v.column(k).into_owned()))
                .collect()
        }
        // Not the three expected (a vehicle held differently): the null space as found.
        None => (0..n0.ncols())
            .map(|k| (format!("neutral {}", k + 1), n0.column(k).into_owned()))
            .collect(),
    }
}

/// Static equilibrium of the vehicle as `run` starts it: the described positions lowered
/// by the mean static tire deflection, then Newton with the neutral DOFs held.
pub fn static_equilibrium(vehicle: &Vehicle) -> Result<(Data, EquilibriumReport), Failure> {
    let model = &vehicle.model;
    let mut data = Data::new(model);
    let drop = vehicle.static_tire_deflection.iter().sum::<f64>()
        / vehicle.static_tire_deflection.len().max(1) as f64;
    for b in &model.bodies {
        data.q[b.offset + 1] -= drop;
    }
    data.qdot.fill(0.0);
    let opts = EquilibriumOptions {
        hold: model.settings.equilibrium_hold.clone(),
        ..Default::default()
    };
    let report = equilibrium::solve(model, &mut data, &opts)?;
    Ok((data, report))
}

/// Generalized force of one tire with its wheel centre shifted by `dy` (position) and
/// `dv` (vertical velocity).
fn tire_force(vehicle: &Vehicle, data: &Data, wheel: usize, dy: f64, dv: f64) -> DVector<f64> {
    let model = &vehicle.model;
    let tire = &vehicle.wheels[wheel].tire_element;
    let mut states = data.markers.clone();
    states[tire.marker].position.y += dy;
    states[tire.marker].velocity.y += dv;
    let input = ForceInput {
        t: data.t,
        bodies: &model.bodies,
        markers: &model.markers,
        marker_states: &states,
        q: data.q.as_slice(),
        qdot: data.qdot.as_slice(),
    };
    let mut q = DVector::zeros(model.n_q);
    tire.add_forces(&input, q.as_mut_slice());
    q
}

fn motion_labels(
    vehicle: &Vehicle,
    p: &[flexvd_mbd::linearization::BodyParticipation],
) -> Vec<(String, f64)> {
    let mut shares = Vec::new();
    for bp in p {
        if bp.body == vehicle.chassis {
            // Axes (docs/paper-data.md): X longitudinal, Y up, Z lateral.
            for (label, v) in ["fore-aft", "bounce", "lateral"].iter().zip(bp.translation) {
                shares.push((label.to_string(), v));
            }
            for (label, v) in ["roll", "yaw", "pitch"].iter().zip(bp.rotation) {
                shares.push((label.to_string(), v));
            }
            for (k, v) in bp.elastic.iter().enumerate() {
                shares.push((format!("chassis mode {}", k + 1), *v));
            }
        } else if let Some(w) = vehicle.wheels.iter().find(|w| w.body == bp.body) {
            shares.push((format!("wheel hop {}", w.name), bp.total()));
        } else {
            shares.push((
                format!("body {}", vehicle.model.bodies[bp.body].name),
                bp.total(),
            ));
        }
    }
    shares.sort_by(|a, b| b.1.total_cmp(&a.1));
    shares.retain(|s| s.1 > 0.02);
    shares
}

/// The largest share names a mode; a wheel hop whose next share is another wheel's hop
/// with at least half its energy (the two corners of a symmetric axle hop together, in
/// or out of phase) is named by both corners, `wheel hop front_right + front_left`.
fn mode_name(shares: &[(String, f64)]) -> String {
    let Some((top, e)) = shares.first() else {
        return String::new();
    };
    if top.starts_with("wheel hop ")
        && let Some((next, e2)) = shares.get(1)
        && let Some(other) = next.strip_prefix("wheel hop ")
        && *e2 >= 0.5 * e
    {
        return format!("{top} + {other}");
    }
    top.clone()
}

/// Equilibrium, linearization, named modes and road inputs of `vehicle`.
pub fn analyze(vehicle: &Vehicle) -> Result<LinearAnalysis, Failure> {
    let model = &vehicle.model;
    let (mut data, report) = static_equilibrium(vehicle)?;
    let q0 = data.q.clone();
    let lin = linearize(model, &mut data, &q0, &LinearizeOptions::default())?;
    let neutral = neutral_motions(vehicle, &lin)
        .into_iter()
        .map(|(label, z)| {
            let mut shape = lin.basis.map(|v| C64::new(v, 0.0)) * z.map(|v| C64::new(v, 0.0));
            let kmax = shape
                .iter()
                .map(|v| v.norm())
                .enumerate()
                .fold((0, 0.0), |b, (i, v)| if v > b.1 { (i, v) } else { b });
            shape /= C64::new(kmax.1.max(1e-300), 0.0);
            let mode = Mode {
                eigenvalue: C64::new(0.0, 0.0),
                natural_frequency: 0.0,
                damping_ratio: 0.0,
                shape,
            };
            let shares = motion_labels(vehicle, &participation(model, &lin.q0, &mode.shape));
            NamedMode {
                mode,
                name: format!("neutral: {label}"),
                shares,
            }
        });
    let vibration = modes(&lin)?
        .into_iter()
        .filter(|m| m.natural_frequency >= NEUTRAL_FREQUENCY)
        .map(|mode| {
            let shares = motion_labels(vehicle, &participation(model, &lin.q0, &mode.shape));
            let name = mode_name(&shares);
            NamedMode { mode, name, shares }
        });
    let named: Vec<NamedMode> = neutral.chain(vibration).collect();
    // Central differences of the tire alone; 1e-6 m and 1e-6 m/s: the law is quadratic
    // in the penetration and linear in its rate, so the difference is exact to rounding.
    let h = 1e-6;
    let mut road_height_input = Vec::new();
    let mut road_rate_input = Vec::new();
    for w in 0..vehicle.wheels.len() {
        let dh = (tire_force(vehicle, &data, w, -h, 0.0) - tire_force(vehicle, &data, w, h, 0.0))
            / (2.0 * h);
        let dv = (tire_force(vehicle, &data, w, 0.0, -h) - tire_force(vehicle, &data, w, 0.0, h))
            / (2.0 * h);
        road_height_input.push(lin.reduce(&dh));
        road_rate_input.push(lin.reduce(&dv));
    }
    let vertical_rows = model
        .markers
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let mut row = DVector::zeros(model.n_q);
            if let Some(b) = m.body {
                let o = model.bodies[b].offset;
                let j = &data.markers[k].jac_pos;
                for c in 0..j.ncols() {
                    row[o + c] = j[(1, c)];
                }
            }
            row
        })
        .collect();
    let seat_rows = vehicle
        .chassis_points
        .iter()
        .map(|p| seat_row(vehicle, &lin.q0, p))
        .collect();
    Ok(LinearAnalysis {
        equilibrium: report,
        linearization: lin,
        modes: named,
        road_height_input,
        road_rate_input,
        vertical_rows,
        seat_rows,
    })
}

impl LinearAnalysis {
    /// Complex amplitude of all coordinates (n_q) per unit road height under `wheel` at
    /// frequency `f` [Hz] (the other wheels' road held level).
    pub fn response_to_road(&self, wheel: usize, f: f64) -> Option<DVector<C64>> {
        let w = 2.0 * std::f64::consts::PI * f;
        let force = self.road_height_input[wheel]
            .zip_map(&self.road_rate_input[wheel], |h, r| C64::new(h, w * r));
        self.linearization.harmonic_response(w, &force)
    }

    /// [`Self::response_to_road`] for every wheel at `f` (one factorization; each equal to
    /// `response_to_road`'s bit for bit).
    pub fn responses_to_road(&self, f: f64) -> Option<Vec<DVector<C64>>> {
        let w = 2.0 * std::f64::consts::PI * f;
        let forces: Vec<DVector<C64>> = (0..self.road_height_input.len())
            .map(|wheel| {
                self.road_height_input[wheel]
                    .zip_map(&self.road_rate_input[wheel], |h, r| C64::new(h, w * r))
            })
            .collect();
        self.linearization.harmonic_responses(w, &forces)
    }

    /// The vertical acceleration FRF of chassis point `seat` from the response `x` to a
    /// unit road height at `f` [Hz] (what [`Self::seat_acceleration_frf`] returns).
    pub fn seat_acceleration_of(&self, seat: usize, x: &DVector<C64>, f: f64) -> C64 {
        let w = 2.0 * std::f64::consts::PI * f;
        let y: C64 = self.seat_rows[seat]
            .iter()
            .zip(x.iter())
            .map(|(r, v)| v * *r)
            .sum();
        y * -(w * w)
    }

    /// FRF from the road height under `wheel` to the vertical acceleration of `marker`
    /// [(m/s^2)/m] at `f` [Hz].
    pub fn vertical_acceleration_frf(&self, wheel: usize, marker: usize, f: f64) -> Option<C64> {
        let x = self.response_to_road(wheel, f)?;
        let w = 2.0 * std::f64::consts::PI * f;
        let y: C64 = self.vertical_rows[marker]
            .iter()
            .zip(x.iter())
            .map(|(r, v)| v * *r)
            .sum();
        Some(y * -(w * w))
    }

    /// FRF from the road height under `wheel` to the vertical (Y) acceleration of chassis
    /// point `seat` (the vehicle's `seat_points`, elastic part included) [(m/s^2)/m].
    pub fn seat_acceleration_frf(&self, wheel: usize, seat: usize, f: f64) -> Option<C64> {
        let x = self.response_to_road(wheel, f)?;
        Some(self.seat_acceleration_of(seat, &x, f))
    }

    /// The modes above [`NEUTRAL_FREQUENCY`].
    pub fn vibration_modes(&self) -> impl Iterator<Item = &NamedMode> {
        self.modes
            .iter()
            .filter(|m| m.mode.natural_frequency >= NEUTRAL_FREQUENCY)
    }
}
