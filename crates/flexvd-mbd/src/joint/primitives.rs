//! The two primitive constraint equations joints are built of, with their Jacobian
//! rows and `gamma` (docs/theory.md sec. 5: `Phi_q qddot = gamma`, `gamma = -(Phi_q qdot)_q qdot`
//! for scleronomic constraints), written in terms of marker kinematics so they hold on
//! any body kind.

use super::JointState;
use crate::marker::MarkerState;

/// `Phi = r_j - r_i` (3 rows starting at `row`); `gamma = -(conv_j - conv_i)`.
pub fn point(mi: &MarkerState, mj: &MarkerState, row: usize, out: &mut JointState) {
    point_rates(mi, mj, row, out);
    for k in 0..3 {
        out.phi[row + k] = mj.position[k] - mi.position[k];
        for c in 0..mi.jac_pos.ncols() {
            out.jac_i[(row + k, c)] = -mi.jac_pos[(k, c)];
        }
        for c in 0..mj.jac_pos.ncols() {
            out.jac_j[(row + k, c)] = mj.jac_pos[(k, c)];
        }
    }
}

/// `Phi = a_i . b_j` (1 row); `Phi_q = [b^T Ja_i, a^T Jb_j]`;
/// `gamma = -(conv_a . b + a . conv_b + 2 adot . bdot)`.
pub fn dot(
    mi: &MarkerState,
    ai: usize,
    mj: &MarkerState,
    bj: usize,
    row: usize,
    out: &mut JointState,
) {
    dot_rates(mi, ai, mj, bj, row, out);
    let a = &mi.axes[ai];
    let b = &mj.axes[bj];
    out.phi[row] = a.dot(b);
    let ja = &mi.jac_axes[ai];
    for c in 0..ja.ncols() {
        out.jac_i[(row, c)] = b[0] * ja[(0, c)] + b[1] * ja[(1, c)] + b[2] * ja[(2, c)];
    }
    let jb = &mj.jac_axes[bj];
    for c in 0..jb.ncols() {
        out.jac_j[(row, c)] = a[0] * jb[(0, c)] + a[1] * jb[(1, c)] + a[2] * jb[(2, c)];
    }
}

/// The rates part of [`point`]: `Phi_dot` and `gamma` only (`Phi` and the Jacobian rows
/// depend on the positions alone and stay).
pub fn point_rates(mi: &MarkerState, mj: &MarkerState, row: usize, out: &mut JointState) {
    for k in 0..3 {
        out.phi_dot[row + k] = mj.velocity[k] - mi.velocity[k];
        out.gamma[row + k] = -(mj.conv_pos[k] - mi.conv_pos[k]);
    }
}

/// The rates part of [`dot`]: `Phi_dot` and `gamma` only.
pub fn dot_rates(
    mi: &MarkerState,
    ai: usize,
    mj: &MarkerState,
    bj: usize,
    row: usize,
    out: &mut JointState,
) {
    let a = &mi.axes[ai];
    let b = &mj.axes[bj];
    let ad = &mi.axes_dot[ai];
    let bd = &mj.axes_dot[bj];
    out.phi_dot[row] = ad.dot(b) + a.dot(bd);
    out.gamma[row] = -(mi.conv_axes[ai].dot(b) + a.dot(&mj.conv_axes[bj]) + 2.0 * ad.dot(bd));
}
