//! The FFRF equations of the flexible body (docs/theory.md sec. 2-3), exact in every direction
//! of `q = [R, th, p]` (also off `|th| = 1`), so each block is a true derivative of the
//! kinetic energy and can be checked by finite differences.
//!
//! With `r = R + A(th) u`, `u = x + S p`, the point Jacobian is `J = [I, A_k u, A S]`
//! (`A_k = dA/dth_k`) and the convective acceleration `c = 2 (A(thd) + I) u + 2 Adot S pd`.
//! Then `M = int rho J^T J dV` and the Lagrange-form quadratic-velocity forces are
//! `Q_v = -int rho J^T c dV` (`d/dt T_qd - T_q = int rho J^T rddot`). Every integral is a
//! trace against the second moments `St`, `U = int rho u u^T`, `W_a = int rho S_a u^T`,
//! `X_ab` (docs/theory.md sec. 3 "Invariants as second moments"), O(n_m^2) per call.
//! On `|th| = 1` the rotational rows equal docs/theory.md's `2 G^T (...)` forms up to a
//! multiple of `th`, which the normalization multiplier absorbs.

use super::FlexibleBody;
use super::rotation::{frob, rotation_convective, rotation_partials, rotation_rate};
use flexvd_mbd::body::BodyDynamics;
use flexvd_mbd::marker::{Marker, MarkerState};
use flexvd_mbd::rotation::{
    rotated_vector_convective, rotated_vector_partial, rotated_vector_rate, rotation_matrix,
};
use nalgebra::{DMatrix, Matrix3, Matrix3x4, Vector3, Vector4};

const P0: usize = 7;

fn v3(q: &[f64]) -> Vector3<f64> {
    Vector3::new(q[0], q[1], q[2])
}
fn th_of(q: &[f64]) -> Vector4<f64> {
    Vector4::new(q[3], q[4], q[5], q[6])
}

impl FlexibleBody {
    /// Mode `a`'s rows at marker `m`, read from the node's six entries at once: the
    /// translation `T_n = S_n - d~ P_n` of a marker at node `n` with offset
    /// `d = point - x_n` rigidly attached to the node (`u = point + S_n p + phi_n x d`), and
    /// the rotation `P_n`; off-node markers move with the reference frame only (zeros).
    fn marker_mode_rows(&self, m: &Marker, a: usize) -> (Vector3<f64>, Vector3<f64>) {
        match m.node {
            Some(n) => {
                let base = (self.n_modes() * n + a) * 6;
                let e = &self.node_modes[base..base + 6];
                let s = Vector3::new(e[0], e[1], e[2]);
                let r = Vector3::new(e[3], e[4], e[5]);
                (s + r.cross(&(m.point - self.nodes[n])), r)
            }
            None => (Vector3::zeros(), Vector3::zeros()),
        }
    }

    /// The mass matrix (into `mm`) and the quadratic-velocity forces (with the rates, into
    /// `qv`), either or both, in one pass over the modes: each `W_a` and the moments `St`
    /// and `U` (accumulated as `first_second_moments` does, in the same order: the same
    /// numbers) are computed once for both. Each output's arithmetic is the same whether
    /// the other is computed or not.
    fn inertia_terms(
        &self,
        q: &[f64],
        mut mm: Option<&mut DMatrix<f64>>,
        mut qv: Option<(&[f64], &mut [f64])>,
    ) {
        let nm = self.n_modes();
        let p = &q[P0..P0 + nm];
        let th = th_of(q);
        let a = rotation_matrix(&th);
        let ak = rotation_partials(&th);
        if let Some(mm) = mm.as_deref_mut() {
            mm.as_mut_slice().fill(0.0);
            for i in 0..3 {
                mm[(i, i)] = self.mass;
            }
        }
        // The rates' terms: Adot, the convective C2, and the sums over pdot.
        let rates = qv.as_ref().map(|(qd, _)| {
            let thd = th_of(qd);
            (rotation_rate(&ak, &thd), rotation_convective(&thd))
        });
        let mut sb_pd = Vector3::zeros();
        let mut wsum_pd = Matrix3::zeros();
        let (mut st, mut u) = (self.s0, self.x00);
        let ata = a.transpose() * a;
        for ai in 0..nm {
            let w = self.w_a(ai, p);
            st += self.s[ai] * p[ai];
            u += (self.xa0[ai].transpose() + w) * p[ai];
            if let Some(mm) = mm.as_deref_mut() {
                let c = a * self.s[ai];
                for i in 0..3 {
                    mm[(i, P0 + ai)] = c[i];
                    mm[(P0 + ai, i)] = c[i];
                }
                let aw = a * w;
                for k in 0..4 {
                    let v = frob(&ak[k], &aw);
                    mm[(3 + k, P0 + ai)] = v;
                    mm[(P0 + ai, 3 + k)] = v;
                }
                for b in ai..nm {
                    let v = frob(&ata, &self.xab[ai * nm + b]);
                    mm[(P0 + ai, P0 + b)] = v;
                    mm[(P0 + b, P0 + ai)] = v;
                }
            }
            if let (Some((qd, out)), Some((adot, c2))) = (qv.as_mut(), rates.as_ref()) {
                let pd = &qd[P0..P0 + nm];
                sb_pd += self.s[ai] * pd[ai];
                wsum_pd += w * pd[ai];
                // Q_p,a = -[tr(A^T C2 W_a^T) + 2 tr(A^T Adot Y_a)]
                let y = self.y_a(ai, pd);
                out[P0 + ai] = -(frob(&a, &(c2 * w.transpose())) + 2.0 * frob(&a, &(adot * y)));
            }
        }
        if let Some(mm) = mm {
            for k in 0..4 {
                let c = ak[k] * st;
                for i in 0..3 {
                    mm[(i, 3 + k)] = c[i];
                    mm[(3 + k, i)] = c[i];
                }
                let aku = ak[k] * u;
                for l in k..4 {
                    let v = frob(&aku, &ak[l]);
                    mm[(3 + k, 3 + l)] = v;
                    mm[(3 + l, 3 + k)] = v;
                }
            }
        }
        if let (Some((_, out)), Some((adot, c2))) = (qv, rates) {
            let qr = -(c2 * st + adot * sb_pd * 2.0);
            out[..3].copy_from_slice(qr.as_slice());
            let c2u = c2 * u;
            let aw = adot * wsum_pd * 2.0;
            for k in 0..4 {
                out[3 + k] = -(frob(&ak[k], &c2u) + frob(&ak[k], &aw));
            }
        }
    }

    /// Marker kinematics (the point; with `axes` also the axes): paper eqns 15-18, the
    /// point carries the nodal translation, the axes the nodal small rotation, a
    /// direction v becoming A (I + phi~) v. One pass over the modes for both.
    fn kinematics_of_marker(
        &self,
        m: &Marker,
        q: &[f64],
        qd: &[f64],
        out: &mut MarkerState,
        axes: bool,
    ) {
        let nm = self.n_modes();
        // Every Jacobian column is written below (no zero-fill first): the blocks must be
        // the body's size.
        debug_assert_eq!(out.jac_pos.ncols(), P0 + nm);
        let (p, pd) = (&q[P0..P0 + nm], &qd[P0..P0 + nm]);
        let th = th_of(q);
        let thd = th_of(qd);
        let a = rotation_matrix(&th);
        let mut u = m.point;
        let mut u_rate = Vector3::zeros();
        let mut phi = Vector3::zeros();
        let mut phi_rate = Vector3::zeros();
        let v0 = [0, 1, 2].map(|k| m.axes.column(k).into_owned());
        // Every column of the Jacobians is written: I (points) or none (axes) on R, B on
        // th (below), the modes' translations or rotations here.
        for ai in 0..nm {
            let (t, r) = self.marker_mode_rows(m, ai);
            u += t * p[ai];
            u_rate += t * pd[ai];
            out.jac_pos
                .fixed_view_mut::<3, 1>(0, P0 + ai)
                .copy_from(&(a * t));
            if axes {
                phi += r * p[ai];
                phi_rate += r * pd[ai];
                for (jac, v0) in out.jac_axes.iter_mut().zip(&v0) {
                    jac.fixed_view_mut::<3, 1>(0, P0 + ai)
                        .copy_from(&(a * r.cross(v0)));
                }
            }
        }
        let b = rotated_vector_partial(&th, &u);
        out.point_body = u;
        out.position = v3(q) + a * u;
        out.velocity = v3(qd) + b * thd + a * u_rate;
        out.jac_pos
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&Matrix3::identity());
        out.jac_pos.fixed_view_mut::<3, 4>(0, 3).copy_from(&b);
        out.conv_pos =
            rotated_vector_convective(&thd, &u) + rotated_vector_rate(&th, &thd, &u_rate) * 2.0;
        if !axes {
            return;
        }
        for (k, v0) in v0.iter().enumerate() {
            let v = v0 + phi.cross(v0);
            let v_rate = phi_rate.cross(v0);
            let bv = rotated_vector_partial(&th, &v);
            out.axes_body[k] = v;
            out.axes[k] = a * v;
            out.axes_dot[k] = bv * thd + a * v_rate;
            let jac = &mut out.jac_axes[k];
            jac.fixed_view_mut::<3, 3>(0, 0).fill(0.0);
            jac.fixed_view_mut::<3, 4>(0, 3).copy_from(&bv);
            out.conv_axes[k] =
                rotated_vector_convective(&thd, &v) + rotated_vector_rate(&th, &thd, &v_rate) * 2.0;
        }
    }
}

impl FlexibleBody {
    /// [`BodyDynamics::marker_rates`]: the rates lines of [`Self::kinematics_of_marker`]
    /// (the same expressions in the same order, so the same bits), with `u`, the axes `v`
    /// and the partials `B` read back from what that call stored; the modes' rows are read
    /// for the rates only, no Jacobian column is written.
    fn rates_of_marker(&self, m: &Marker, q: &[f64], qd: &[f64], out: &mut MarkerState) {
        let nm = self.n_modes();
        let pd = &qd[P0..P0 + nm];
        let th = th_of(q);
        let thd = th_of(qd);
        let a = rotation_matrix(&th);
        let mut u_rate = Vector3::zeros();
        let mut phi_rate = Vector3::zeros();
        for (ai, &pd) in pd.iter().enumerate() {
            let (t, r) = self.marker_mode_rows(m, ai);
            u_rate += t * pd;
            phi_rate += r * pd;
        }
        let b: Matrix3x4<f64> = out.jac_pos.fixed_view::<3, 4>(0, 3).into_owned();
        let u = out.point_body;
        out.velocity = v3(qd) + b * thd + a * u_rate;
        out.conv_pos =
            rotated_vector_convective(&thd, &u) + rotated_vector_rate(&th, &thd, &u_rate) * 2.0;
        for k in 0..3 {
            let v0: Vector3<f64> = m.axes.column(k).into_owned();
            let v = out.axes_body[k];
            let v_rate = phi_rate.cross(&v0);
            let bv: Matrix3x4<f64> = out.jac_axes[k].fixed_view::<3, 4>(0, 3).into_owned();
            out.axes_dot[k] = bv * thd + a * v_rate;
            out.conv_axes[k] =
                rotated_vector_convective(&thd, &v) + rotated_vector_rate(&th, &thd, &v_rate) * 2.0;
        }
    }
}

impl BodyDynamics for FlexibleBody {
    fn kind(&self) -> &'static str {
        "flexible"
    }
    fn n_coords(&self) -> usize {
        P0 + self.n_modes()
    }

    fn mass_matrix(&self, q: &[f64], mm: &mut DMatrix<f64>) {
        self.inertia_terms(q, Some(mm), None);
    }

    fn quadratic_velocity_forces(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        self.inertia_terms(q, None, Some((qd, out)));
    }

    fn mass_matrix_and_velocity_forces(
        &self,
        q: &[f64],
        qd: &[f64],
        mm: &mut DMatrix<f64>,
        out: &mut [f64],
    ) {
        self.inertia_terms(q, Some(mm), Some((qd, out)));
    }

    fn add_internal_forces(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        // Elastic and material damping forces act on the modal coordinates only
        // (docs/theory.md sec. 6: no coupling with the reference motion).
        for a in 0..self.n_modes() {
            out[P0 + a] -= self.omega2[a] * q[P0 + a] + self.modal_damping[a] * qd[P0 + a];
        }
    }

    fn strain_energy(&self, q: &[f64]) -> f64 {
        (0..self.n_modes())
            .map(|a| 0.5 * self.omega2[a] * q[P0 + a] * q[P0 + a])
            .sum()
    }

    fn add_gravity_forces(&self, q: &[f64], g: &Vector3<f64>, out: &mut [f64]) {
        // V = -g . (m R + A St): Q = -grad V (docs/theory.md sec. 6 with exact th partials).
        let nm = self.n_modes();
        let p = &q[P0..P0 + nm];
        let th = th_of(q);
        let a = rotation_matrix(&th);
        let ak = rotation_partials(&th);
        let st = self.first_moment(p);
        for i in 0..3 {
            out[i] += self.mass * g[i];
        }
        for k in 0..4 {
            out[3 + k] += g.dot(&(ak[k] * st));
        }
        let ag = a.transpose() * g;
        for ai in 0..nm {
            out[P0 + ai] += ag.dot(&self.s[ai]);
        }
    }

    fn gravity_potential(&self, q: &[f64], g: &Vector3<f64>) -> f64 {
        let nm = self.n_modes();
        let st = self.first_moment(&q[P0..P0 + nm]);
        -g.dot(&(v3(q) * self.mass + rotation_matrix(&th_of(q)) * st))
    }

    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        // T = 1/2 int rho |Rdot + Adot u + A S pd|^2, term by term.
        let nm = self.n_modes();
        let (p, pd) = (&q[P0..P0 + nm], &qd[P0..P0 + nm]);
        let th = th_of(q);
        let a = rotation_matrix(&th);
        let adot = rotation_rate(&rotation_partials(&th), &th_of(qd));
        let (st, u) = self.first_second_moments(p);
        let rd = v3(qd);
        let mut sb_pd = Vector3::zeros();
        let mut wsum_pd = Matrix3::zeros();
        let mut spd2 = 0.0;
        let ata = a.transpose() * a;
        for ai in 0..nm {
            sb_pd += self.s[ai] * pd[ai];
            wsum_pd += self.w_a(ai, p) * pd[ai];
            for b in 0..nm {
                spd2 += pd[ai] * pd[b] * frob(&ata, &self.xab[ai * nm + b]);
            }
        }
        0.5 * self.mass * rd.norm_squared()
            + rd.dot(&(adot * st + a * sb_pd))
            + 0.5 * frob(&(adot * u), &adot)
            + frob(&adot, &(a * wsum_pd))
            + 0.5 * spd2
    }

    fn momentum(&self, q: &[f64], qd: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
        let nm = self.n_modes();
        let (p, pd) = (&q[P0..P0 + nm], &qd[P0..P0 + nm]);
        let th = th_of(q);
        let a = rotation_matrix(&th);
        let adot = rotation_rate(&rotation_partials(&th), &th_of(qd));
        let (st, u) = self.first_second_moments(p);
        let (r, rd) = (v3(q), v3(qd));
        let mut sb_pd = Vector3::zeros();
        let mut wsum_pd = Matrix3::zeros();
        for ai in 0..nm {
            sb_pd += self.s[ai] * pd[ai];
            wsum_pd += self.w_a(ai, p) * pd[ai];
        }
        let lin = rd * self.mass + adot * st + a * sb_pd;
        // int rho (A u) x (Adot u + A S pd): the axial vector of int (b a^T - a b^T).
        let ba = adot * u * a.transpose() + a * wsum_pd * a.transpose();
        let k = ba - ba.transpose();
        let rel = Vector3::new(k[(2, 1)], k[(0, 2)], k[(1, 0)]);
        let ang = r.cross(&lin) + (a * st).cross(&rd) + rel;
        (lin, ang)
    }

    fn marker_kinematics(&self, m: &Marker, q: &[f64], qd: &[f64], out: &mut MarkerState) {
        self.kinematics_of_marker(m, q, qd, out, true);
    }

    fn marker_point_kinematics(&self, m: &Marker, q: &[f64], qd: &[f64], out: &mut MarkerState) {
        self.kinematics_of_marker(m, q, qd, out, false);
    }

    fn marker_rates(&self, m: &Marker, q: &[f64], qd: &[f64], out: &mut MarkerState) {
        self.rates_of_marker(m, q, qd, out);
    }
}
