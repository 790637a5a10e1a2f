//! The equations of motion (docs/theory.md sec. 5, paper eqn 46) as named stages over
//! `(model, data)`: `kinematics` (markers), `constraints` (joints), `forward` (mass
//! matrices, forces, the augmented solve). Also energy and constraint residuals.
//! `forward`'s own stages are functions of their own, for reading and profiling:
//! `factor_bodies`, `constrained_solves`, `assemble_schur`, `constraint_rhs`,
//! `solve_multipliers`, `back_substitute`.
//!
//! Augmented solve, exploiting the body-block structure: per body the mass block is
//! factored with its own Euler-parameter normalization condensed locally (the block
//! `[M_b c; c^T 0]`, `c = [0; th; 0]`, solved through a Cholesky of `M_b + k c c^T`, which
//! is positive definite although `M_b` is singular along `th`). The joint multipliers then
//! solve the small Schur complement `S = Phi_q P Phi_q^T` (P the body-wise constrained
//! inverse), assembled only from the joint pairs that share a body and factored by a
//! dense Cholesky: cost O(sum of body blocks) + O(n_c^3), and a singular `S` names the
//! redundant joints. Where the joints form a tree, `forward` solves the same system by the
//! tree elimination of [`crate::tree`] instead (`tree_forward`; the Schur path stays the
//! reference, [`crate::tree::ConstraintSolver::Schur`], and the one closed loops use).

use crate::body::EULER_OFFSET;
use crate::data::Data;
use crate::error::Failure;
use crate::force::ForceInput;
use crate::joint;
use crate::linalg::{cholesky_in_place, cholesky_solve_in_place};
use crate::model::{Model, Side};
use crate::tree::{self, TreePlan};
use nalgebra::{DMatrix, DVector};

/// Relative pivot below which the Schur complement is declared singular: the squared
/// sine of the angle between one constraint's row and the span of the others, in the
/// mass metric (1e-12 = rows parallel within 1e-6 rad).
pub const SINGULAR_PIVOT: f64 = 1e-12;

/// The most equations one joint contributes (a fixed joint: 6), the size of the Schur
/// assembly's stack buffer.
const MAX_JOINT_ROWS: usize = 6;

/// Stage 1: marker kinematics at `data.q`, `data.qdot` (axes only where a joint needs them).
pub fn kinematics(model: &Model, data: &mut Data) {
    data.joints_at_valid = false;
    for k in 0..model.markers.len() {
        marker_kinematics(model, data, k, model.joint_marker[k]);
    }
}

/// Stage 1 for the joints' markers only: all that the constraints need (projection).
/// The other markers keep their previous state.
pub fn joint_kinematics(model: &Model, data: &mut Data) {
    data.joints_at_valid = false;
    for k in 0..model.markers.len() {
        if model.joint_marker[k] {
            marker_kinematics(model, data, k, true);
        }
    }
}

/// [`joint_kinematics`] and [`constraints`] for new rates `data.qdot` at the positions of
/// their last call: the joints' markers' rates ([`crate::body::BodyDynamics::marker_rates`])
/// and the joints' `phi_dot` and `gamma`; the same values as the two calls, for less (no
/// Jacobian is recomputed). For the projection's velocity stage. Precondition: the last
/// evaluation of the joints' markers was a full one ([`joint_kinematics`]) at the current
/// `data.q`; only `data.qdot` changed since (`BodyDynamics::marker_rates` reads the
/// position-level fields it left).
pub(crate) fn joint_rates(model: &Model, data: &mut Data) {
    data.joints_at_valid = false;
    for k in 0..model.markers.len() {
        if !model.joint_marker[k] {
            continue;
        }
        let m = &model.markers[k];
        if let Some(b) = m.body {
            let r = model.bodies[b].range();
            let (q, qd) = (&data.q.as_slice()[r.clone()], &data.qdot.as_slice()[r]);
            model.bodies[b]
                .dynamics
                .marker_rates(m, q, qd, &mut data.markers[k]);
        }
    }
    for (k, j) in model.joints.iter().enumerate() {
        joint::evaluate_rates(
            j.kind,
            &data.markers[j.marker_i],
            &data.markers[j.marker_j],
            &mut data.joints[k],
        );
    }
}

/// Stage 1 for the markers no joint uses (points only): with [`joint_kinematics`], all of
/// [`kinematics`].
fn force_marker_kinematics(model: &Model, data: &mut Data) {
    for k in 0..model.markers.len() {
        if !model.joint_marker[k] {
            marker_kinematics(model, data, k, false);
        }
    }
}

fn marker_kinematics(model: &Model, data: &mut Data, k: usize, axes: bool) {
    let m = &model.markers[k];
    match m.body {
        Some(b) => {
            let r = model.bodies[b].range();
            let (q, qd) = (&data.q.as_slice()[r.clone()], &data.qdot.as_slice()[r]);
            let body = &model.bodies[b].dynamics;
            if axes {
                body.marker_kinematics(m, q, qd, &mut data.markers[k]);
            } else {
                body.marker_point_kinematics(m, q, qd, &mut data.markers[k]);
            }
        }
        None => data.markers[k].set_ground(m),
    }
}

/// Stage 2: joint constraint values, rates, Jacobian blocks and `gamma`.
pub fn constraints(model: &Model, data: &mut Data) {
    data.joints_at_valid = false;
    for (k, j) in model.joints.iter().enumerate() {
        joint::evaluate(
            j.kind,
            &data.markers[j.marker_i],
            &data.markers[j.marker_j],
            &mut data.joints[k],
        );
    }
}

/// Stage 3: generalized forces, accelerations and multipliers at `data.t, data.q, data.qdot`.
/// `baumgarte = Some((alpha, beta))` adds `- 2 alpha Phidot - beta^2 Phi` to `gamma`.
/// Generalized forces `Q = Q_v + internal + force elements` at the current state
/// (after `kinematics`); also fills the mass blocks and the force values.
pub fn assemble_forces(model: &Model, data: &mut Data) -> Result<(), Failure> {
    let Data {
        t,
        q,
        qdot,
        markers,
        force_values,
        generalized_forces,
        mass_factor,
        ..
    } = data;
    let (qs, qds) = (q.as_slice(), qdot.as_slice());
    let gf = generalized_forces.as_mut_slice();
    for (b, body) in model.bodies.iter().enumerate() {
        let r = body.range();
        body.dynamics.mass_matrix_and_velocity_forces(
            &qs[r.clone()],
            &qds[r.clone()],
            &mut mass_factor[b],
            &mut gf[r.clone()],
        );
        body.dynamics
            .add_internal_forces(&qs[r.clone()], &qds[r.clone()], &mut gf[r]);
    }
    let input = ForceInput {
        t: *t,
        bodies: &model.bodies,
        markers: &model.markers,
        marker_states: markers,
        q: qs,
        qdot: qds,
    };
    for (k, f) in model.forces.iter().enumerate() {
        force_values[k] = f.add_forces(&input, gf);
    }
    if let Some(i) = gf.iter().position(|v| !v.is_finite()) {
        return Err(Failure::NonFinite {
            what: format!("generalized force on {}", coordinate_name(model, i)),
        });
    }
    Ok(())
}

/// Stage 3: generalized forces, accelerations and multipliers at `data.t, data.q, data.qdot`.
/// `baumgarte = Some((alpha, beta))` adds `- 2 alpha Phidot - beta^2 Phi` to `gamma`.
pub fn forward(
    model: &Model,
    data: &mut Data,
    baumgarte: Option<(f64, f64)>,
) -> Result<(), Failure> {
    data.factor_valid = false;
    if data.joints_evaluated() {
        // Right after a projection at this state (the Adams step's final evaluation, an
        // output sample): the joints' stages are done, the same numbers bit for bit.
        force_marker_kinematics(model, data);
    } else {
        kinematics(model, data);
        constraints(model, data);
    }
    assemble_forces(model, data)?;
    // Where the tree elimination fails (an articulated mass or a joint's S_k not positive
    // definite), the Schur path below names the body or the dependent joints (or solves,
    // if only an elimination pivot was below its tolerance; the elimination left the mass
    // blocks as they were).
    if let Some(plan) = model.tree_plan().filter(|_| model.n_c > 0)
        && tree_forward(model, plan, data, baumgarte)
    {
        data.factor_valid = true;
        data.tree_factor = true;
        return check_accelerations(model, data);
    }
    data.tree_factor = false;
    factor_bodies(model, data, baumgarte)?;
    if model.n_c == 0 {
        data.factor_valid = true;
        return check_accelerations(model, data);
    }
    constrained_solves(model, data);
    assemble_schur(model, data);
    constraint_rhs(model, data, baumgarte);
    solve_multipliers(model, data)?;
    back_substitute(model, data);
    data.factor_valid = true;
    check_accelerations(model, data)
}

/// `forward`'s linear solve by the tree elimination ([`crate::tree`]); `false` if a
/// factor is not positive definite (nothing valid is left then).
// Not inlined: a stage of its own in profiles.
#[inline(never)]
fn tree_forward(
    model: &Model,
    plan: &TreePlan,
    data: &mut Data,
    baumgarte: Option<(f64, f64)>,
) -> bool {
    let Data {
        q,
        qdot,
        qddot,
        lambda,
        joints,
        generalized_forces,
        mass_factor,
        tree,
        rhs_c,
        ..
    } = data;
    if tree::factor(plan, q.as_slice(), joints, mass_factor, tree).is_err() {
        return false;
    }
    let (qs, qds) = (q.as_slice(), qdot.as_slice());
    for (b, r) in plan.ranges.iter().enumerate() {
        let o = r.start + EULER_OFFSET;
        tree.gamma_n[b] = normalization_gamma(&qs[o..o + 4], &qds[o..o + 4], baumgarte);
    }
    for (jk, jt) in model.joints.iter().enumerate() {
        let js = &joints[jk];
        for e in 0..jt.n_equations() {
            rhs_c[jt.row + e] = joint_gamma(js, e, baumgarte);
        }
    }
    qddot.copy_from(generalized_forces);
    tree::solve(
        plan,
        tree,
        qddot.as_mut_slice(),
        rhs_c,
        Some(lambda.as_mut_slice()),
        false,
    );
    true
}

/// The normalization's right side at acceleration level, `th . thddot = -thdot . thdot`,
/// with the Baumgarte terms.
fn normalization_gamma(th: &[f64], thd: &[f64], baumgarte: Option<(f64, f64)>) -> f64 {
    let mut gamma_n = -(0..4).map(|a| thd[a] * thd[a]).sum::<f64>();
    if let Some((alpha, beta)) = baumgarte {
        let phi = 0.5 * ((0..4).map(|a| th[a] * th[a]).sum::<f64>() - 1.0);
        let phid: f64 = (0..4).map(|a| th[a] * thd[a]).sum();
        gamma_n -= 2.0 * alpha * phid + beta * beta * phi;
    }
    gamma_n
}

/// A joint equation's `gamma` with the Baumgarte terms.
fn joint_gamma(js: &joint::JointState, e: usize, baumgarte: Option<(f64, f64)>) -> f64 {
    let mut g = js.gamma[e];
    if let Some((alpha, beta)) = baumgarte {
        g -= 2.0 * alpha * js.phi_dot[e] + beta * beta * js.phi[e];
    }
    g
}

/// Per body: factor `M + k c c^T`, condense the Euler-parameter normalization, and the
/// free accelerations (no joint forces) into `qddot`.
// Not inlined: a stage of its own in profiles.
#[inline(never)]
fn factor_bodies(
    model: &Model,
    data: &mut Data,
    baumgarte: Option<(f64, f64)>,
) -> Result<(), Failure> {
    let Data {
        q,
        qdot,
        qddot,
        generalized_forces,
        mass_factor,
        norm_u,
        norm_sigma,
        ..
    } = data;
    let (qs, qds) = (q.as_slice(), qdot.as_slice());
    let gf = generalized_forces.as_slice();
    // Per body: factor M + k c c^T, condense the normalization, free accelerations.
    let qdd = qddot.as_mut_slice();
    for (b, body) in model.bodies.iter().enumerate() {
        let r = body.range();
        let n = body.n_coords();
        let m = &mut mass_factor[b];
        let th = &qs[r.start + EULER_OFFSET..r.start + EULER_OFFSET + 4];
        let thd = &qds[r.start + EULER_OFFSET..r.start + EULER_OFFSET + 4];
        let sigma = factor_condensed(m, th, &mut norm_u[b]).map_err(|_| Failure::SingularMass {
            body: body.name.clone(),
        })?;
        norm_sigma[b] = sigma;
        let u = &norm_u[b];
        let gamma_n = normalization_gamma(th, thd, baumgarte);
        let x = &mut qdd[r.clone()];
        x.copy_from_slice(&gf[r]);
        local_solve(m, u, sigma, th, gamma_n, x);
        debug_assert_eq!(x.len(), n);
    }

    Ok(())
}

/// Factor a body's mass block `m` (full on entry) for the normalization-condensed solve:
/// `m + k c c^T` by Cholesky in place (`c = [0; th; 0]`, `k` the mean diagonal of the
/// rotational block, which keeps the factor well scaled), `u = (m + k c c^T)^-1 c`;
/// returns `sigma = c . u`, or the failed pivot.
pub(crate) fn factor_condensed(
    m: &mut DMatrix<f64>,
    th: &[f64],
    u: &mut DVector<f64>,
) -> Result<f64, usize> {
    let k = (0..4)
        .map(|i| m[(EULER_OFFSET + i, EULER_OFFSET + i)])
        .sum::<f64>()
        / 4.0;
    for a in 0..4 {
        for c in 0..4 {
            m[(EULER_OFFSET + a, EULER_OFFSET + c)] += k * th[a] * th[c];
        }
    }
    cholesky_in_place(m, 1e-14)?;
    u.as_mut_slice().fill(0.0);
    for a in 0..4 {
        u[EULER_OFFSET + a] = th[a];
    }
    cholesky_solve_in_place(m, u.as_mut_slice());
    Ok((0..4).map(|a| th[a] * u[EULER_OFFSET + a]).sum())
}

/// `P J^T` per joint side (`P` the body's normalization-condensed inverse mass): the
/// columns of `y_i`, `y_j`.
// Not inlined: a stage of its own in profiles.
#[inline(never)]
fn constrained_solves(model: &Model, data: &mut Data) {
    let Data {
        q,
        joints,
        mass_factor,
        norm_u,
        norm_sigma,
        y_i,
        y_j,
        scratch,
        ..
    } = data;
    let qs = q.as_slice();
    for (jk, jt) in model.joints.iter().enumerate() {
        for side in [Side::I, Side::J] {
            let (body, jac, y) = match side {
                Side::I => (jt.body_i, &joints[jk].jac_i, &mut y_i[jk]),
                Side::J => (jt.body_j, &joints[jk].jac_j, &mut y_j[jk]),
            };
            let Some(b) = body else { continue };
            let th_r = model.bodies[b].offset + EULER_OFFSET;
            let th = &qs[th_r..th_r + 4];
            let (m, nb) = (jac.nrows(), jac.ncols());
            if m == 5 {
                // A revolute joint's five rows side by side: the Jacobian's column-major
                // slice is J^T interleaved.
                let x = &mut scratch[..nb * 5];
                x.copy_from_slice(jac.as_slice());
                local_solve_interleaved::<5>(&mass_factor[b], &norm_u[b], norm_sigma[b], th, x);
                for row in 0..5 {
                    let mut col = y.column_mut(row);
                    for c in 0..nb {
                        col[c] = x[c * 5 + row];
                    }
                }
                continue;
            }
            // y = J^T, then one solve for all of its columns.
            for row in 0..m {
                let mut col = y.column_mut(row);
                for c in 0..nb {
                    col[c] = jac[(row, c)];
                }
            }
            local_solve_columns(
                &mass_factor[b],
                &norm_u[b],
                norm_sigma[b],
                th,
                y.as_mut_slice(),
            );
        }
    }
}

/// The Schur complement `S = J P J^T` (lower triangle) from the joint pairs that share a
/// body.
// Not inlined: a stage of its own in profiles.
#[inline(never)]
fn assemble_schur(model: &Model, data: &mut Data) {
    let Data {
        joints,
        y_i,
        y_j,
        schur,
        ..
    } = data;
    schur.as_mut_slice().fill(0.0);
    for (b, att) in model.attachments.iter().enumerate() {
        let _ = b;
        for &(j1, s1) in att {
            let jac1 = match s1 {
                Side::I => &joints[j1].jac_i,
                Side::J => &joints[j1].jac_j,
            };
            let r1 = model.joints[j1].row;
            for &(j2, s2) in att {
                let y2 = match s2 {
                    Side::I => &y_i[j2],
                    Side::J => &y_j[j2],
                };
                let r2 = model.joints[j2].row;
                // The Cholesky reads the lower triangle only: skip blocks above it. By
                // hand: nalgebra's generic gemm is slow for these 5 x 11 blocks.
                if r2 > r1 {
                    continue;
                }
                // Each entry is the dot product of a row of `jac1` with a column of `y2`,
                // summed over c in order from 0.0; the `nr` rows' sums run side by side
                // (column c of the column-major `jac1` is contiguous), the same
                // arithmetic per entry as one dot product at a time.
                let (nr, nk) = (jac1.nrows(), jac1.ncols());
                let ja = jac1.as_slice();
                for b in 0..y2.ncols() {
                    let yb = &y2.as_slice()[b * nk..(b + 1) * nk];
                    let mut acc = [0.0; MAX_JOINT_ROWS];
                    if nr == 5 {
                        // A revolute joint's rows: a copy compiled for that size.
                        rows_dot::<5>(ja, yb, &mut acc);
                    } else {
                        rows_dot_dyn(ja, yb, &mut acc[..nr]);
                    }
                    for (a, v) in acc[..nr].iter().enumerate() {
                        schur[(r1 + a, r2 + b)] += v;
                    }
                }
            }
        }
    }
}

/// The right side `J a_free - gamma` (with the Baumgarte terms) into `rhs_c`.
// Not inlined: a stage of its own in profiles.
#[inline(never)]
fn constraint_rhs(model: &Model, data: &mut Data, baumgarte: Option<(f64, f64)>) {
    let Data {
        qddot,
        joints,
        rhs_c,
        ..
    } = data;
    let qdd = qddot.as_slice();
    for (jk, jt) in model.joints.iter().enumerate() {
        let js = &joints[jk];
        for e in 0..jt.n_equations() {
            let mut v = -joint_gamma(js, e, baumgarte);
            if let Some(b) = jt.body_i {
                let off = model.bodies[b].offset;
                for c in 0..js.jac_i.ncols() {
                    v += js.jac_i[(e, c)] * qdd[off + c];
                }
            }
            if let Some(b) = jt.body_j {
                let off = model.bodies[b].offset;
                for c in 0..js.jac_j.ncols() {
                    v += js.jac_j[(e, c)] * qdd[off + c];
                }
            }
            rhs_c[jt.row + e] = v;
        }
    }
}

/// Factor `S` and solve for the multipliers (`rhs_c` and `lambda`); a singular `S`
/// names the redundant joints.
// Not inlined: a stage of its own in profiles.
#[inline(never)]
fn solve_multipliers(model: &Model, data: &mut Data) -> Result<(), Failure> {
    let Data {
        lambda,
        joints,
        y_i,
        y_j,
        schur,
        rhs_c,
        ..
    } = data;
    if let Err(row) = cholesky_in_place(schur, SINGULAR_PIVOT) {
        return Err(singular_report(
            model,
            data_rebuild_schur(model, joints, y_i, y_j),
            row,
        ));
    }
    cholesky_solve_in_place(schur, rhs_c);
    lambda.as_mut_slice().copy_from_slice(rhs_c);
    Ok(())
}

/// `qddot = a_free - sum P J^T lambda`.
// Not inlined: a stage of its own in profiles.
#[inline(never)]
fn back_substitute(model: &Model, data: &mut Data) {
    let Data {
        qddot,
        y_i,
        y_j,
        rhs_c,
        ..
    } = data;
    let qdd = qddot.as_mut_slice();
    for (jk, jt) in model.joints.iter().enumerate() {
        let lam = &rhs_c[jt.row..jt.row + jt.n_equations()];
        for (body, y) in [(jt.body_i, &y_i[jk]), (jt.body_j, &y_j[jk])] {
            let Some(b) = body else { continue };
            let off = model.bodies[b].offset;
            for c in 0..y.nrows() {
                let mut s = 0.0;
                for e in 0..lam.len() {
                    s += y[(c, e)] * lam[e];
                }
                qdd[off + c] -= s;
            }
        }
    }
}

/// `acc[a] += sum_c j[c * N + a] y[c]` for the `N` rows of the column-major `j` (`N x
/// y.len()`), the sum over c in order: each entry the operations of one dot product.
#[inline(always)]
fn rows_dot<const N: usize>(j: &[f64], y: &[f64], acc: &mut [f64; MAX_JOINT_ROWS]) {
    for (jc, yc) in j.chunks_exact(N).zip(y) {
        for a in 0..N {
            acc[a] += jc[a] * yc;
        }
    }
}

/// [`rows_dot`] for any number of rows (`acc.len()`).
fn rows_dot_dyn(j: &[f64], y: &[f64], acc: &mut [f64]) {
    for (jc, yc) in j.chunks_exact(acc.len()).zip(y) {
        for (s, v) in acc.iter_mut().zip(jc) {
            *s += v * yc;
        }
    }
}

/// Solve the body's normalization-condensed system in place: on entry `x = f`, on exit
/// the `a` with `M a + c mu = f`, `c . a = gamma_n` (`c = [0; th; 0]`).
pub(crate) fn local_solve(
    l: &DMatrix<f64>,
    u: &DVector<f64>,
    sigma: f64,
    th: &[f64],
    gamma_n: f64,
    x: &mut [f64],
) {
    cholesky_solve_in_place(l, x);
    let cx: f64 = (0..4).map(|a| th[a] * x[EULER_OFFSET + a]).sum();
    let s = (cx - gamma_n) / sigma;
    for i in 0..x.len() {
        x[i] -= u[i] * s;
    }
}

/// [`local_solve`] with `gamma_n = 0` for the columns stored one after the other in `x`
/// (one pass over the factor; each column the same arithmetic as `local_solve`'s).
fn local_solve_columns(l: &DMatrix<f64>, u: &DVector<f64>, sigma: f64, th: &[f64], x: &mut [f64]) {
    crate::linalg::cholesky_solve_columns_in_place(l, x);
    for x in x.chunks_exact_mut(l.nrows()) {
        let cx: f64 = (0..4).map(|a| th[a] * x[EULER_OFFSET + a]).sum();
        let s = (cx - 0.0) / sigma;
        for i in 0..x.len() {
            x[i] -= u[i] * s;
        }
    }
}

/// [`local_solve_columns`] for `M` columns interleaved (`x[i * M + r]`, see
/// [`crate::linalg::cholesky_solve_interleaved`]): each column the same arithmetic.
pub(crate) fn local_solve_interleaved<const M: usize>(
    l: &DMatrix<f64>,
    u: &DVector<f64>,
    sigma: f64,
    th: &[f64],
    x: &mut [f64],
) {
    crate::linalg::cholesky_solve_interleaved::<M>(l, x);
    let mut s = [-0.0; M];
    for a in 0..4 {
        for r in 0..M {
            s[r] += th[a] * x[(EULER_OFFSET + a) * M + r];
        }
    }
    for sr in &mut s {
        *sr = (*sr - 0.0) / sigma;
    }
    for i in 0..l.nrows() {
        for r in 0..M {
            x[i * M + r] -= u[i] * s[r];
        }
    }
}

fn check_accelerations(model: &Model, data: &Data) -> Result<(), Failure> {
    if let Some(i) = data.qddot.as_slice().iter().position(|v| !v.is_finite()) {
        return Err(Failure::NonFinite {
            what: format!("acceleration of {}", coordinate_name(model, i)),
        });
    }
    Ok(())
}

/// "body 'arm' coordinate th2" for system index `i`.
pub fn coordinate_name(model: &Model, i: usize) -> String {
    const NAMES: [&str; 7] = ["R_x", "R_y", "R_z", "th0", "th1", "th2", "th3"];
    for b in &model.bodies {
        if b.range().contains(&i) {
            let k = i - b.offset;
            let c = if k < 7 {
                NAMES[k].to_string()
            } else {
                format!("elastic {}", k - 7)
            };
            return format!("body '{}' coordinate {c}", b.name);
        }
    }
    format!("coordinate {i}")
}

fn data_rebuild_schur(
    model: &Model,
    joints: &[crate::joint::JointState],
    y_i: &[DMatrix<f64>],
    y_j: &[DMatrix<f64>],
) -> DMatrix<f64> {
    let mut s = DMatrix::zeros(model.n_c, model.n_c);
    for att in &model.attachments {
        for &(j1, s1) in att {
            let jac1 = if s1 == Side::I {
                &joints[j1].jac_i
            } else {
                &joints[j1].jac_j
            };
            for &(j2, s2) in att {
                let y2 = if s2 == Side::I { &y_i[j2] } else { &y_j[j2] };
                let mut blk = s.view_mut(
                    (model.joints[j1].row, model.joints[j2].row),
                    (jac1.nrows(), y2.ncols()),
                );
                blk.gemm(1.0, jac1, y2, 1.0);
            }
        }
    }
    s
}

/// Names the joint whose equation `row` depends on earlier rows, and the joints it
/// depends on: the coefficients `y` of `S[..row, ..row] y = S[..row, row]` that matter.
/// (Error path only; allocates.)
fn singular_report(model: &Model, s: DMatrix<f64>, row: usize) -> Failure {
    let (jk, eq) = model.joint_of_row(row);
    let mut others = Vec::new();
    if row > 0 {
        let a = s.view((0, 0), (row, row)).into_owned();
        let b = s.view((0, row), (row, 1)).into_owned();
        if let Some(y) = a.lu().solve(&b) {
            let ymax = y.amax();
            for i in 0..row {
                if y[i].abs() > 1e-6 * ymax.max(1e-300) {
                    let (k, _) = model.joint_of_row(i);
                    let name = model.joints[k].name.clone();
                    if k != jk && !others.contains(&name) {
                        others.push(name);
                    }
                }
            }
        }
    }
    if others.is_empty() {
        others.push("(itself: its own equations are dependent)".to_string());
    }
    Failure::SingularConstraints {
        joint: model.joints[jk].name.clone(),
        equation: eq,
        others,
    }
}

/// The augmented system `[M J^T N^T; J 0 0; N 0 0]` (N the Euler-parameter normalization
/// rows) at `d`'s state, assembled densely with its right side `[f; gamma; gamma_n]` (with
/// the Baumgarte terms if given, as in [`forward`]) after a `forward` there (for the
/// Jacobians, `gamma` and the generalized forces), and solved by nalgebra's LU:
/// accelerations, joint multipliers and the matrix's condition number (2-norm, from its
/// singular values). An elimination independent of `forward`'s (Schur complement or
/// tree), for tests; allocates. `None` if the matrix is singular.
pub fn dense_reference(
    model: &Model,
    d: &Data,
    baumgarte: Option<(f64, f64)>,
) -> Option<(DVector<f64>, DVector<f64>, f64)> {
    let (n, nc, nb) = (model.n_q, model.n_c, model.bodies.len());
    let size = n + nc + nb;
    let mut a = DMatrix::zeros(size, size);
    let mut rhs = DVector::zeros(size);
    for (k, body) in model.bodies.iter().enumerate() {
        let r = body.range();
        let mut m = DMatrix::zeros(r.len(), r.len());
        body.dynamics
            .mass_matrix(&d.q.as_slice()[r.clone()], &mut m);
        a.view_mut((r.start, r.start), (r.len(), r.len()))
            .copy_from(&m);
        let o = r.start + EULER_OFFSET;
        for e in 0..4 {
            a[(n + nc + k, o + e)] = d.q[o + e];
            a[(o + e, n + nc + k)] = d.q[o + e];
        }
        rhs[n + nc + k] = normalization_gamma(
            &d.q.as_slice()[o..o + 4],
            &d.qdot.as_slice()[o..o + 4],
            baumgarte,
        );
    }
    for (k, j) in model.joints.iter().enumerate() {
        let js = &d.joints[k];
        for (body, jac) in [(j.body_i, &js.jac_i), (j.body_j, &js.jac_j)] {
            let Some(b) = body else { continue };
            let off = model.bodies[b].offset;
            for e in 0..j.n_equations() {
                for c in 0..jac.ncols() {
                    a[(n + j.row + e, off + c)] = jac[(e, c)];
                    a[(off + c, n + j.row + e)] = jac[(e, c)];
                }
            }
        }
        for e in 0..j.n_equations() {
            rhs[n + j.row + e] = joint_gamma(js, e, baumgarte);
        }
    }
    rhs.rows_mut(0, n).copy_from(&d.generalized_forces);
    let sv = a.clone().singular_values();
    let x = a.lu().solve(&rhs)?;
    Some((
        x.rows(0, n).into_owned(),
        x.rows(n, nc).into_owned(),
        sv.max() / sv.min(),
    ))
}

/// Energy terms at the current state (needs `kinematics` at the current state).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Energy {
    pub kinetic: f64,
    /// Potential of all force elements (gravity, springs, ...).
    pub potential: f64,
    pub strain: f64,
}

impl Energy {
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential + self.strain
    }
}

pub fn energy(model: &Model, data: &Data) -> Energy {
    let (qs, qds) = (data.q.as_slice(), data.qdot.as_slice());
    let mut e = Energy::default();
    for b in &model.bodies {
        e.kinetic += b.dynamics.kinetic_energy(&qs[b.range()], &qds[b.range()]);
        e.strain += b.dynamics.strain_energy(&qs[b.range()]);
    }
    let input = ForceInput {
        t: data.t,
        bodies: &model.bodies,
        markers: &model.markers,
        marker_states: &data.markers,
        q: qs,
        qdot: qds,
    };
    e.potential = model
        .forces
        .iter()
        .map(|f| f.potential_energy(&input))
        .sum();
    e
}

/// Largest constraint residuals at the current state (needs `kinematics` + `constraints`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Residuals {
    /// max |Phi| over joint equations.
    pub position: f64,
    /// max |Phi_q qdot|.
    pub velocity: f64,
    /// max | |th|^2 - 1 | over bodies.
    pub normalization: f64,
}

pub fn residuals(model: &Model, data: &Data) -> Residuals {
    let mut r = Residuals::default();
    for js in &data.joints {
        for e in 0..js.phi.len() {
            r.position = r.position.max(js.phi[e].abs());
            r.velocity = r.velocity.max(js.phi_dot[e].abs());
        }
    }
    for b in &model.bodies {
        let o = b.offset + EULER_OFFSET;
        let n2: f64 = (0..4).map(|a| data.q[o + a] * data.q[o + a]).sum();
        let nd: f64 = (0..4).map(|a| data.q[o + a] * data.qdot[o + a]).sum();
        r.normalization = r.normalization.max((n2 - 1.0).abs());
        r.velocity = r.velocity.max(nd.abs());
    }
    r
}

#[cfg(test)]
mod tests {
    use super::MAX_JOINT_ROWS;
    use crate::joint::JointKind;

    /// The Schur assembly's stack buffer holds every joint kind's equations (a new kind
    /// with more would index past it).
    #[test]
    fn every_joint_fits_the_schur_buffer() {
        let kinds = [JointKind::Spherical, JointKind::Revolute, JointKind::Fixed];
        for k in kinds {
            // Exhaustive: a new variant fails to compile here until it is listed.
            match k {
                JointKind::Spherical | JointKind::Revolute | JointKind::Fixed => {}
            }
            assert!(k.n_equations() <= MAX_JOINT_ROWS, "{k:?}");
        }
        assert_eq!(JointKind::Fixed.n_equations(), MAX_JOINT_ROWS);
    }
}
