//! Derived signals of one output sample (what the log and the summary report): chassis
//! centre of mass, the A-B deflection, spring and tire forces, the energy terms, the
//! constraint residuals. Computed from a solver `Sample` (fully evaluated data).

use crate::chassis_loads::{ChassisLoad, chassis_loads_into};
use crate::chassis_points::PointMotion;
use crate::vehicle::Vehicle;
use flexvd_mbd::Sample;
use flexvd_mbd::force::ForceInput;
use flexvd_mbd::rotation::rotation_matrix;
use nalgebra::{Vector3, Vector4};

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SpringSignal {
    pub tension: f64,
    pub length: f64,
    pub rate: f64,
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TireSignal {
    pub force: f64,
    pub penetration: f64,
    pub road_height: f64,
    /// Wheel centre (inertial).
    pub centre: [f64; 3],
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergySignal {
    pub kinetic: f64,
    pub gravity: f64,
    pub springs: f64,
    pub tires: f64,
    pub strain: f64,
    pub total: f64,
    /// Power dissipated by dampers and material damping [W].
    pub dissipation_rate: f64,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Signals {
    pub t: f64,
    pub chassis_com: [f64; 3],
    /// Vertical (body y) deflection of A relative to B, `(S_A p - S_B p)_y` [m] (docs/theory.md sec. 8).
    pub ab_deflection: f64,
    pub springs: Vec<SpringSignal>,
    pub tires: Vec<TireSignal>,
    pub energy: EnergySignal,
    /// Motion of the vehicle's chassis points (`seat_points`), in their order.
    pub chassis_points: Vec<PointMotion>,
    /// The suspension's loads on the chassis (`crate::chassis_loads`).
    pub chassis_loads: Vec<ChassisLoad>,
    pub position_residual: f64,
    pub velocity_residual: f64,
    pub normalization_residual: f64,
    pub step_size: f64,
    pub order: usize,
}

impl Signals {
    /// `self` becomes a copy of `o`, its vectors reusing their capacity (a derived
    /// `clone_from` would allocate them anew). The destructuring names every field, so a
    /// new field cannot be forgotten here.
    pub fn copy_from(&mut self, o: &Signals) {
        let Signals {
            t,
            chassis_com,
            ab_deflection,
            springs,
            tires,
            energy,
            chassis_points,
            chassis_loads,
            position_residual,
            velocity_residual,
            normalization_residual,
            step_size,
            order,
        } = o;
        self.t = *t;
        self.chassis_com = *chassis_com;
        self.ab_deflection = *ab_deflection;
        self.springs.clone_from(springs);
        self.tires.clone_from(tires);
        self.energy = *energy;
        self.chassis_points.clone_from(chassis_points);
        self.chassis_loads.clone_from(chassis_loads);
        self.position_residual = *position_residual;
        self.velocity_residual = *velocity_residual;
        self.normalization_residual = *normalization_residual;
        self.step_size = *step_size;
        self.order = *order;
    }
}

/// Derived signals of a sample.
pub fn signals(vehicle: &Vehicle, s: &Sample) -> Signals {
    let mut out = Signals::default();
    signals_into(vehicle, s, &mut out);
    out
}

/// [`signals`] into `out`, every field overwritten, its vectors' and names' buffers
/// reused (a run keeps two: this sample's and the previous one's).
pub fn signals_into(vehicle: &Vehicle, s: &Sample, out: &mut Signals) {
    let model = s.model;
    let d = s.data;
    let q = d.q.as_slice();
    let qd = d.qdot.as_slice();
    let input = ForceInput {
        t: d.t,
        bodies: &model.bodies,
        markers: &model.markers,
        marker_states: &d.markers,
        q,
        qdot: qd,
    };
    let cb = &model.bodies[vehicle.chassis];
    let o = cb.offset;
    let th = Vector4::new(q[o + 3], q[o + 4], q[o + 5], q[o + 6]);
    let r = Vector3::new(q[o], q[o + 1], q[o + 2]);
    // Centre of mass R + A St / m: the gravity potential of a unit field along -e_k is the
    // first moment along e_k, for either chassis kind.
    let g1 = Vector3::new(0.0, -1.0, 0.0);
    let gx = Vector3::new(-1.0, 0.0, 0.0);
    let gz = Vector3::new(0.0, 0.0, -1.0);
    let qc = &q[cb.range()];
    let m = vehicle.chassis_mass;
    let com = Vector3::new(
        cb.dynamics.gravity_potential(qc, &gx) / m,
        cb.dynamics.gravity_potential(qc, &g1) / m,
        cb.dynamics.gravity_potential(qc, &gz) / m,
    );
    let [ma, mb] = vehicle.deflection_markers;
    // Elastic part only: the marker positions minus their rigid-frame images.
    let a = rotation_matrix(&th);
    let ua = a.transpose() * (d.markers[ma].position - r) - model.markers[ma].point;
    let ub = a.transpose() * (d.markers[mb].position - r) - model.markers[mb].point;
    let ab = ua.y - ub.y;
    // Every field is set below (the destructuring names them all).
    let Signals {
        t,
        chassis_com,
        ab_deflection,
        springs,
        tires,
        energy,
        chassis_points,
        chassis_loads: loads,
        position_residual,
        velocity_residual,
        normalization_residual,
        step_size,
        order,
    } = out;
    *t = s.t;
    *chassis_com = [com.x, com.y, com.z];
    *ab_deflection = ab;
    *step_size = s.step.h;
    *order = s.step.order;
    springs.clear();
    tires.clear();
    let mut e = EnergySignal::default();
    for w in &vehicle.wheels {
        let (l, ldot, f) = w.spring_element.evaluate(&input);
        springs.push(SpringSignal {
            tension: f,
            length: l,
            rate: ldot,
        });
        e.springs += model.forces[w.spring].potential_energy(&input);
        e.dissipation_rate += w.spring_element.damping * ldot * ldot;
        e.tires += model.forces[w.tire].potential_energy(&input);
        let c = d.markers[w.centre_marker].position;
        let ts = w.tire_element.evaluate(&input);
        if ts.force > 0.0 {
            e.dissipation_rate += w.tire_element.damping * ts.penetration_rate.powi(2);
        }
        tires.push(TireSignal {
            force: ts.force,
            penetration: ts.penetration,
            road_height: ts.road_height,
            centre: [c.x, c.y, c.z],
        });
    }
    for f in &model.forces {
        if f.kind() == "gravity" {
            e.gravity += f.potential_energy(&input);
        }
    }
    for b in &model.bodies {
        e.kinetic += b.dynamics.kinetic_energy(&q[b.range()], &qd[b.range()]);
        e.strain += b.dynamics.strain_energy(&q[b.range()]);
    }
    if let Some(fb) = &vehicle.flexible {
        for a in 0..fb.n_modes() {
            e.dissipation_rate += fb.modal_damping[a] * qd[o + 7 + a] * qd[o + 7 + a];
        }
    }
    e.total = e.kinetic + e.gravity + e.springs + e.tires + e.strain;
    *energy = e;
    let qdd = d.qddot.as_slice();
    let range = cb.range();
    chassis_points.clear();
    chassis_points.extend(
        vehicle
            .chassis_points
            .iter()
            .map(|p| p.motion(&q[range.clone()], &qd[range.clone()], &qdd[range.clone()])),
    );
    chassis_loads_into(vehicle, s, loads);
    let res = s.residuals();
    *position_residual = res.position;
    *velocity_residual = res.velocity;
    *normalization_residual = res.normalization;
}
