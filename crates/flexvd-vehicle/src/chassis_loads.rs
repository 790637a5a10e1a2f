//! The loads the suspension puts on the chassis at one instant (issue 11, mode-acceleration
//! stress recovery): per wheel the revolute joint's reaction at the pivot node (force and
//! moment) and the spring-damper's force at the tower node, in chassis body axes, the moment
//! about the deformed node. vpost turns them into the quasi-static response of the modes the
//! run left out (docs/stresses.md sec. 6).
//!
//! The joint reaction comes from its multipliers: the engine's convention is
//! `M qddot + Phi_q^T lambda = Q`, so the joint's generalized force on the chassis block
//! `[R, th, p]` is `Q_c = -Phi_{q,chassis}^T lambda`. A virtual translation `dR` of the whole
//! chassis moves every chassis point by `dR`, so the `R` part is the inertial force `F`.
//! A virtual rigid rotation `dpi` (body axes) is `dth = G^T dpi / 2` (`w = 2 G thd`,
//! `G G^T = I` on `|th| = 1`), so the moment about the body origin is `n_O = G Q_th / 2`
//! (the part of `Q_th` along `th`, which the normalization multiplier absorbs, drops out
//! because `G th = 0`). The moment about the node at body position `u` is
//! `n = n_O - u x F_body`. Tested against the `p` part of `Q_c`, which must equal
//! `S_n^T F + P_n^T n` for every kept mode (tests/chassis_loads.rs).

use crate::vehicle::Vehicle;
use flexvd_mbd::Sample;
use flexvd_mbd::rotation::{g_matrix, rotation_matrix};
use nalgebra::{DMatrix, Vector3, Vector4};

/// One load on the chassis: where it acts and what it is, chassis body axes.
#[derive(Debug, Default, PartialEq)]
pub struct ChassisLoad {
    /// `pivot_<wheel>` or `spring_<wheel>`.
    pub name: String,
    /// Mesh node index.
    pub node: usize,
    /// The node's deformed position in the chassis body frame [m] (not logged).
    pub point: [f64; 3],
    /// Force on the chassis [N].
    pub force: [f64; 3],
    /// Moment on the chassis about the (deformed) node [N m].
    pub moment: [f64; 3],
}

/// `clone_from` keeps the name's buffer (a run copies every sample's loads into the log's
/// record: `Signals::copy_from`).
impl Clone for ChassisLoad {
    fn clone(&self) -> Self {
        Self {
            name: self.name.clone(),
            node: self.node,
            point: self.point,
            force: self.force,
            moment: self.moment,
        }
    }
    fn clone_from(&mut self, o: &Self) {
        self.name.clone_from(&o.name);
        self.node = o.node;
        self.point = o.point;
        self.force = o.force;
        self.moment = o.moment;
    }
}

/// The joint's generalized force on the chassis block, `-Phi_q^T lambda` restricted to the
/// chassis coordinates (zero if the joint does not touch the chassis).
pub fn joint_generalized_force(v: &Vehicle, s: &Sample, joint: usize) -> Vec<f64> {
    let model = s.model;
    let d = s.data;
    let j = &model.joints[joint];
    let lam = &d.lambda.as_slice()[j.row..j.row + j.n_equations()];
    let n = model.bodies[v.chassis].n_coords();
    let mut q = vec![0.0; n];
    let js = &d.joints[joint];
    let mut add = |jac: &DMatrix<f64>| {
        for c in 0..n {
            q[c] -= (0..lam.len()).map(|e| jac[(e, c)] * lam[e]).sum::<f64>();
        }
    };
    if j.body_i == Some(v.chassis) {
        add(&js.jac_i);
    }
    if j.body_j == Some(v.chassis) {
        add(&js.jac_j);
    }
    q
}

/// The suspension loads on the chassis at sample `s`: two per wheel (pivot, spring).
pub fn chassis_loads(v: &Vehicle, s: &Sample) -> Vec<ChassisLoad> {
    let mut out = Vec::new();
    chassis_loads_into(v, s, &mut out);
    out
}

/// [`chassis_loads`] into `out`: the loads of `out` that already carry the right name
/// (the previous sample's) keep their name's buffer, the others are named anew.
pub fn chassis_loads_into(v: &Vehicle, s: &Sample, out: &mut Vec<ChassisLoad>) {
    let n = 2 * v.wheels.len();
    if out.len() != n {
        out.clear();
        out.resize_with(n, ChassisLoad::default);
    }
    let mut k = 0;
    let mut put = |prefix: &str, wheel: &str, node, point: Vector3<f64>, force, moment| {
        let l = &mut out[k];
        k += 1;
        if l.name.strip_prefix(prefix) != Some(wheel) {
            l.name = format!("{prefix}{wheel}");
        }
        l.node = node;
        l.point = point.into();
        l.force = force;
        l.moment = moment;
    };
    let model = s.model;
    let d = s.data;
    let cb = &model.bodies[v.chassis];
    let q = &d.q.as_slice()[cb.range()];
    let r = Vector3::new(q[0], q[1], q[2]);
    let th = Vector4::new(q[3], q[4], q[5], q[6]);
    let at = rotation_matrix(&th).transpose();
    let g = g_matrix(&th);
    let body_point = |marker: usize| at * (d.markers[marker].position - r);
    for w in &v.wheels {
        let qc = joint_generalized_force(v, s, w.pivot_joint);
        let f_body = at * Vector3::new(qc[0], qc[1], qc[2]);
        let n_origin = 0.5 * g * Vector4::new(qc[3], qc[4], qc[5], qc[6]);
        let u = body_point(w.pivot_marker);
        let n_node = n_origin - u.cross(&f_body);
        put(
            "pivot_",
            &w.name,
            w.pivot_node,
            u,
            f_body.into(),
            n_node.into(),
        );
        // The spring-damper's force on its chassis end: tension pulls the tower towards
        // the arm point.
        let tension = d.force_values[w.spring];
        let top = d.markers[w.spring_chassis_marker].position;
        let bottom = d.markers[w.spring_arm_marker].position;
        let dir = (bottom - top).normalize();
        put(
            "spring_",
            &w.name,
            w.spring_node,
            body_point(w.spring_chassis_marker),
            (at * dir * tension).into(),
            [0.0; 3],
        );
    }
}
