//! Drift control by projection (docs/theory.md sec. 5): after an accepted step, positions and
//! then velocities are moved back onto the constraint manifold along the mass-weighted
//! minimum-norm correction `dq = -P Phi_q^T S^-1 Phi` (P the body-wise normalization-
//! constrained inverse mass, S the Schur complement), reusing the factorization of the
//! latest `forward` (a simplified Newton iteration; the correction is of the size of the
//! local error, so the stale factor costs nothing in convergence). Euler parameters are
//! renormalized exactly. Chosen over Baumgarte because it keeps residuals at round-off
//! over long runs without tuning and without changing the dynamics on the manifold.

use crate::body::EULER_OFFSET;
use crate::data::Data;
use crate::dynamics::{constraints, joint_kinematics, joint_rates};
use crate::linalg::cholesky_solve_in_place;
use crate::model::Model;

fn normalize_positions(model: &Model, q: &mut [f64]) {
    for b in &model.bodies {
        let o = b.offset + EULER_OFFSET;
        let n = (0..4).map(|a| q[o + a] * q[o + a]).sum::<f64>().sqrt();
        for a in 0..4 {
            q[o + a] /= n;
        }
    }
}

fn normalize_velocities(model: &Model, q: &[f64], qd: &mut [f64]) {
    for b in &model.bodies {
        let o = b.offset + EULER_OFFSET;
        let d: f64 = (0..4).map(|a| q[o + a] * qd[o + a]).sum();
        let n2: f64 = (0..4).map(|a| q[o + a] * q[o + a]).sum();
        for a in 0..4 {
            qd[o + a] -= q[o + a] * d / n2;
        }
    }
}

/// `x -= sum_j P J_j^T nu_j` with `nu = S^-1 v`, `v` in `data.rhs_c`: the solution of
/// the augmented system with `f = 0` and `gamma = v`, by the tree elimination where the
/// factorization is the tree's.
fn apply_correction(model: &Model, data: &mut Data, x: &mut [f64]) {
    if data.tree_factor {
        // A tree factor comes with the model's plan (only a model changed between its
        // `forward` and this projection would lack it: then no correction).
        let Some(plan) = model.tree.as_ref() else {
            debug_assert!(false, "a tree factor without a plan");
            return;
        };
        let Data { tree, rhs_c, .. } = data;
        let mut delta = std::mem::take(&mut tree.delta);
        delta.fill(0.0);
        tree.gamma_n.fill(0.0);
        crate::tree::solve(plan, tree, &mut delta, rhs_c, None, true);
        for (x, d) in x.iter_mut().zip(&delta) {
            *x -= d;
        }
        tree.delta = delta;
        return;
    }
    cholesky_solve_in_place(&data.schur, &mut data.rhs_c);
    for (jk, jt) in model.joints.iter().enumerate() {
        let nu = &data.rhs_c[jt.row..jt.row + jt.n_equations()];
        for (body, y) in [(jt.body_i, &data.y_i[jk]), (jt.body_j, &data.y_j[jk])] {
            let Some(b) = body else { continue };
            let off = model.bodies[b].offset;
            for c in 0..y.nrows() {
                let mut s = 0.0;
                for e in 0..nu.len() {
                    s += y[(c, e)] * nu[e];
                }
                x[off + c] -= s;
            }
        }
    }
}

/// Project `data.q`, `data.qdot` onto the constraints. Needs a valid factorization from
/// [`crate::dynamics::forward`] (else only normalizes). Returns the final max |Phi|.
/// Leaves the joints' markers and `data.joints` at the projected state (the markers of
/// force elements are not needed here and are left stale: callers evaluate `forward` next,
/// which then skips the joints' stages).
///
/// A state already within `tolerance` (an output sample interpolated between projected
/// step ends, mostly) costs one evaluation of the joints: the velocities are normalized
/// up front with the positions, so the first evaluation checks both levels. When the
/// positions need no correction that is exactly the normalization the velocity stage
/// applies, so the result is the same bit for bit as checking the two levels one after
/// the other; when they do, the velocities as found are restored first.
pub fn project(model: &Model, data: &mut Data, tolerance: f64, max_iterations: usize) -> f64 {
    project_detailed(model, data, tolerance, max_iterations).position
}

/// What [`project_detailed`] found and did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Projected {
    /// max |Phi| at the end.
    pub position: f64,
    /// max |Phi_q qdot| of the velocities before their correction (after the positions').
    pub velocity: f64,
    /// Whether a position or velocity correction was applied (`false`: the state met the
    /// tolerance at both levels as it was and was only normalized).
    pub corrected: bool,
}

/// [`project`], also telling the velocity residual and whether anything was corrected.
pub fn project_detailed(
    model: &Model,
    data: &mut Data,
    tolerance: f64,
    max_iterations: usize,
) -> Projected {
    let mut q = std::mem::take(&mut data.q);
    normalize_positions(model, q.as_mut_slice());
    data.q = q;
    let mut qd = std::mem::take(&mut data.qdot);
    data.qdot_saved.copy_from(&qd);
    normalize_velocities(model, data.q.as_slice(), qd.as_mut_slice());
    data.qdot = qd;
    let mut residual = 0.0;
    let mut moved = false;
    for it in 0..=max_iterations {
        joint_kinematics(model, data);
        constraints(model, data);
        residual = 0.0;
        for (jk, jt) in model.joints.iter().enumerate() {
            for e in 0..jt.n_equations() {
                let p = data.joints[jk].phi[e];
                residual = f64::max(residual, p.abs());
                data.rhs_c[jt.row + e] = p;
            }
        }
        if residual <= tolerance || it == max_iterations || !data.factor_valid || model.n_c == 0 {
            break;
        }
        let mut q = std::mem::take(&mut data.q);
        apply_correction(model, data, q.as_mut_slice());
        normalize_positions(model, q.as_mut_slice());
        data.q = q;
        // The velocities as found, normalized at the corrected positions (the position
        // correction does not read them): the next evaluation then checks both levels,
        // and the velocity stage below starts from it without evaluating again.
        let mut qd = std::mem::take(&mut data.qdot);
        qd.copy_from(&data.qdot_saved);
        normalize_velocities(model, data.q.as_slice(), qd.as_mut_slice());
        data.qdot = qd;
        moved = true;
    }
    // Velocities: one linear correction (exact up to the stale factor), then the
    // normalization rate. Whether data.markers/joints lag behind the state: not after the
    // position stage, whose last evaluation was at the final positions and velocities.
    // After a velocity correction only the rates are re-evaluated (`joint_rates`: the
    // positions, and with them the markers' positions and Jacobians, are the last
    // evaluation's), with the same values as a full evaluation.
    let mut stale = false;
    let mut velocity = f64::NAN;
    let mut corrected = moved;
    if data.factor_valid && model.n_c > 0 {
        for _ in 0..2 {
            if stale {
                joint_rates(model, data);
            }
            let mut vmax: f64 = 0.0;
            for (jk, jt) in model.joints.iter().enumerate() {
                for e in 0..jt.n_equations() {
                    let v = data.joints[jk].phi_dot[e];
                    vmax = vmax.max(v.abs());
                    data.rhs_c[jt.row + e] = v;
                }
            }
            stale = false;
            if velocity.is_nan() {
                velocity = vmax;
            }
            if vmax <= tolerance {
                break;
            }
            corrected = true;
            let mut qd = std::mem::take(&mut data.qdot);
            apply_correction(model, data, qd.as_mut_slice());
            normalize_velocities(model, data.q.as_slice(), qd.as_mut_slice());
            data.qdot = qd;
            stale = true;
        }
    }
    if stale {
        joint_rates(model, data);
    }
    data.mark_joints_evaluated();
    if velocity.is_nan() {
        velocity = (0..model.joints.len())
            .flat_map(|jk| data.joints[jk].phi_dot.iter())
            .fold(0.0, |m: f64, v| m.max(v.abs()));
    }
    Projected {
        position: residual,
        velocity,
        corrected,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{InitOptions, Solver};

    // The projection as it was before the single-evaluation shortcut (velocities
    // normalized only after the position stage, both levels evaluated in turn).
    fn project_two_pass(
        model: &Model,
        data: &mut Data,
        tolerance: f64,
        max_iterations: usize,
    ) -> f64 {
        let mut q = std::mem::take(&mut data.q);
        normalize_positions(model, q.as_mut_slice());
        data.q = q;
        let mut residual = 0.0;
        for it in 0..=max_iterations {
            joint_kinematics(model, data);
            constraints(model, data);
            residual = 0.0;
            for (jk, jt) in model.joints.iter().enumerate() {
                for e in 0..jt.n_equations() {
                    let p = data.joints[jk].phi[e];
                    residual = f64::max(residual, p.abs());
                    data.rhs_c[jt.row + e] = p;
                }
            }
            if residual <= tolerance || it == max_iterations || !data.factor_valid || model.n_c == 0
            {
                break;
            }
            let mut q = std::mem::take(&mut data.q);
            apply_correction(model, data, q.as_mut_slice());
            normalize_positions(model, q.as_mut_slice());
            data.q = q;
        }
        // Velocities: one linear correction (exact up to the stale factor), then the
        // normalization rate.
        let mut qd = std::mem::take(&mut data.qdot);
        normalize_velocities(model, data.q.as_slice(), qd.as_mut_slice());
        data.qdot = qd;
        // Whether data.markers/joints lag behind the state (skips a redundant evaluation when
        // the velocities already satisfy the constraints).
        let mut stale = true;
        if data.factor_valid && model.n_c > 0 {
            for _ in 0..2 {
                joint_kinematics(model, data);
                constraints(model, data);
                let mut vmax: f64 = 0.0;
                for (jk, jt) in model.joints.iter().enumerate() {
                    for e in 0..jt.n_equations() {
                        let v = data.joints[jk].phi_dot[e];
                        vmax = vmax.max(v.abs());
                        data.rhs_c[jt.row + e] = v;
                    }
                }
                stale = false;
                if vmax <= tolerance {
                    break;
                }
                let mut qd = std::mem::take(&mut data.qdot);
                apply_correction(model, data, qd.as_mut_slice());
                normalize_velocities(model, data.q.as_slice(), qd.as_mut_slice());
                data.qdot = qd;
                stale = true;
            }
        }
        if stale {
            joint_kinematics(model, data);
            constraints(model, data);
        }
        residual
    }

    /// The shortcut changes nothing: on the double pendulum after some steps, with the
    /// state left as it is (within tolerance), and perturbed in positions or velocities by
    /// less and more than the tolerance, both versions give the same state, residual and
    /// joint stage bit for bit (the reference re-evaluates the joints in full after a
    /// velocity correction, the projection their rates alone).
    #[test]
    fn single_evaluation_shortcut_matches_the_two_pass_projection() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/double_pendulum.toml");
        let model = crate::description::load_file(&path).unwrap();
        let mut s = Solver::new(model);
        s.initialize(&InitOptions::default()).unwrap();
        for _ in 0..30 {
            s.step().unwrap();
        }
        let model = &s.model;
        let bits = |a: &[f64]| a.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let mut corrected = [0usize; 2];
        for (dq, dv) in [
            (0.0, 0.0),
            (1e-15, 0.0),
            (0.0, 1e-15),
            (1e-9, 0.0),
            (0.0, 1e-9),
            (1e-7, 1e-7),
        ] {
            for tol in [1e-12, 1e-10] {
                let mut a = s.data().clone();
                for i in 0..model.n_q {
                    a.q[i] += dq * (i as f64 + 1.0).sin();
                    a.qdot[i] += dv * (i as f64 + 2.0).cos();
                }
                let mut b = a.clone();
                let ra = project_two_pass(model, &mut a, tol, 3);
                let rb = project_detailed(model, &mut b, tol, 3);
                corrected[rb.corrected as usize] += 1;
                assert_eq!(ra.to_bits(), rb.position.to_bits(), "dq {dq} dv {dv}");
                assert_eq!(
                    bits(a.q.as_slice()),
                    bits(b.q.as_slice()),
                    "dq {dq} dv {dv}"
                );
                assert_eq!(
                    bits(a.qdot.as_slice()),
                    bits(b.qdot.as_slice()),
                    "dq {dq} dv {dv}"
                );
                for (ja, jb) in a.joints.iter().zip(&b.joints) {
                    assert_eq!(bits(&ja.phi), bits(&jb.phi));
                    assert_eq!(bits(&ja.phi_dot), bits(&jb.phi_dot));
                    assert_eq!(bits(ja.jac_i.as_slice()), bits(jb.jac_i.as_slice()));
                    assert_eq!(bits(ja.jac_j.as_slice()), bits(jb.jac_j.as_slice()));
                    assert_eq!(bits(&ja.gamma), bits(&jb.gamma));
                }
                // After a velocity correction only the rates were re-evaluated
                // (`joint_rates`), the reference evaluates everything: the same markers.
                assert!(a.markers == b.markers, "dq {dq} dv {dv}");
                // `forward` after it reuses the joint stage: the same as from scratch.
                assert!(b.joints_evaluated());
                let mut c = b.clone();
                c.joints_at_valid = false;
                crate::dynamics::forward(model, &mut b, None).unwrap();
                crate::dynamics::forward(model, &mut c, None).unwrap();
                assert_eq!(bits(b.qddot.as_slice()), bits(c.qddot.as_slice()));
                assert_eq!(bits(b.lambda.as_slice()), bits(c.lambda.as_slice()));
            }
        }
        // Both branches were taken.
        assert!(corrected[0] > 0 && corrected[1] > 0, "{corrected:?}");
    }
}
