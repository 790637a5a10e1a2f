//! Static equilibrium (docs/theory.md sec. 7): with all velocities zero, Newton with a
//! backtracking line search on
//!   `Q(q) - Phi_q^T lambda - C_n^T mu - H^T nu = 0`, `Phi(q) = 0`, `(th.th - 1)/2 = 0`,
//!   `h(q) = 0`,
//! where `h` holds chosen neutral degrees of freedom at their initial values (a vehicle's
//! horizontal position and heading, whose Jacobian would otherwise be singular). The
//! Jacobian columns for `q` are forward differences of the residual (the models are
//! small; an analytic stiffness matrix is not worth its code), those for the multipliers
//! are exact: the residual is linear in them, with the constraint gradients as
//! coefficients. A Jacobian is kept for the next iterations while each of them reduces
//! the merit function at least [`KEEP_JACOBIAN_BELOW`]-fold (a chord step costs one
//! residual, a new Jacobian `n_q + 1`), and formed anew otherwise or when its step finds
//! no decrease. Allocates: it runs once, before the step loop.

use crate::body::EULER_OFFSET;
use crate::data::Data;
use crate::dynamics::{assemble_forces, constraints, kinematics};
use crate::error::Failure;
use crate::model::Model;
use crate::rotation::e_matrix;
use nalgebra::{DMatrix, DVector, Vector4};
use serde::Deserialize;

/// A Newton iteration keeps its Jacobian for the next one if it reduced the merit function
/// (the squared scaled residual) below this fraction of its value: a reduction that
/// Newton's quadratic convergence gives near the solution. Above it the Jacobian is
/// formed anew (a chord step converging slowly costs more residuals than a new one).
pub const KEEP_JACOBIAN_BELOW: f64 = 1e-3;

/// A degree of freedom of one body, in inertial axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dof {
    X,
    Y,
    Z,
    /// Small rotation about the inertial x axis relative to the initial orientation.
    RotX,
    RotY,
    /// Heading.
    RotZ,
}

/// A neutral degree of freedom held at its initial value during equilibrium.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeldDof {
    pub body: String,
    pub dof: Dof,
}

#[derive(Debug, Clone, PartialEq)]
pub struct EquilibriumReport {
    pub iterations: usize,
    /// max |force residual| (N or N m) at the solution.
    pub force_residual: f64,
    /// max |Phi| at the solution.
    pub constraint_residual: f64,
}

#[derive(Debug, Clone)]
pub struct EquilibriumOptions {
    pub hold: Vec<HeldDof>,
    /// Convergence: max |force residual| <= force_tol * force scale and max |Phi| <= position_tol.
    pub force_tol: f64,
    pub position_tol: f64,
    pub max_iterations: usize,
}

impl Default for EquilibriumOptions {
    fn default() -> Self {
        Self {
            hold: vec![],
            force_tol: 1e-10,
            position_tol: 1e-12,
            max_iterations: 50,
        }
    }
}

struct Holds {
    rows: Vec<(usize, Dof, Vector4<f64>, f64)>,
}

impl Holds {
    fn new(model: &Model, q0: &DVector<f64>, hold: &[HeldDof]) -> Result<Self, Failure> {
        let mut rows = vec![];
        for h in hold {
            let b = model.body_index(&h.body).ok_or_else(|| {
                Failure::Usage(format!("equilibrium hold names unknown body '{}'", h.body))
            })?;
            let o = model.bodies[b].offset;
            let th0 = Vector4::new(q0[o + 3], q0[o + 4], q0[o + 5], q0[o + 6]);
            let r0 = match h.dof {
                Dof::X => q0[o],
                Dof::Y => q0[o + 1],
                Dof::Z => q0[o + 2],
                _ => 0.0,
            };
            rows.push((b, h.dof, th0, r0));
        }
        Ok(Self { rows })
    }

    /// Value and gradient row (w.r.t. the body's 7 reference coordinates).
    /// Rotations: `e_k . E(th0) th`, the k-th component of half the rotation vector from
    /// the initial orientation, which is linear in `th` and zero at `th0`.
    fn eval(&self, model: &Model, q: &DVector<f64>, k: usize) -> (usize, f64, [f64; 7]) {
        let (b, dof, th0, r0) = &self.rows[k];
        let o = model.bodies[*b].offset;
        let mut g = [0.0; 7];
        let v = match dof {
            Dof::X | Dof::Y | Dof::Z => {
                let i = *dof as usize;
                g[i] = 1.0;
                q[o + i] - r0
            }
            _ => {
                let axis = *dof as usize - 3;
                let e = e_matrix(th0);
                let th = Vector4::new(q[o + 3], q[o + 4], q[o + 5], q[o + 6]);
                for a in 0..4 {
                    g[EULER_OFFSET + a] = e[(axis, a)];
                }
                (e * th)[axis]
            }
        };
        (o, v, g)
    }
}

/// `[Q(q); Phi(q); normalization(q); holds(q)]` with the multipliers' terms applied.
fn residual(
    model: &Model,
    data: &mut Data,
    holds: &Holds,
    z: &DVector<f64>,
    out: &mut DVector<f64>,
) -> Result<(), Failure> {
    let (nq, nc, nb) = (model.n_q, model.n_c, model.bodies.len());
    data.q.copy_from(&z.rows(0, nq));
    data.qdot.fill(0.0);
    kinematics(model, data);
    constraints(model, data);
    assemble_forces(model, data)?;
    out.rows_mut(0, nq).copy_from(&data.generalized_forces);
    let lam = z.rows(nq, nc);
    for (jk, jt) in model.joints.iter().enumerate() {
        let js = &data.joints[jk];
        for e in 0..jt.n_equations() {
            let l = lam[jt.row + e];
            if let Some(b) = jt.body_i {
                let o = model.bodies[b].offset;
                for c in 0..js.jac_i.ncols() {
                    out[o + c] -= js.jac_i[(e, c)] * l;
                }
            }
            if let Some(b) = jt.body_j {
                let o = model.bodies[b].offset;
                for c in 0..js.jac_j.ncols() {
                    out[o + c] -= js.jac_j[(e, c)] * l;
                }
            }
            out[nq + jt.row + e] = js.phi[e];
        }
    }
    for (b, body) in model.bodies.iter().enumerate() {
        let o = body.offset + EULER_OFFSET;
        let mu = z[nq + nc + b];
        let mut n2 = 0.0;
        for a in 0..4 {
            out[o + a] -= data.q[o + a] * mu;
            n2 += data.q[o + a] * data.q[o + a];
        }
        out[nq + nc + b] = 0.5 * (n2 - 1.0);
    }
    for k in 0..holds.rows.len() {
        let (o, v, g) = holds.eval(model, &data.q, k);
        let nu = z[nq + nc + nb + k];
        for c in 0..7 {
            out[o + c] -= g[c] * nu;
        }
        out[nq + nc + nb + k] = v;
    }
    Ok(())
}

/// Solve for the static equilibrium starting from `data.q`; on success `data.q` holds
/// it, `data.qdot` is zero and `data.lambda` holds the joint multipliers.
pub fn solve(
    model: &Model,
    data: &mut Data,
    opts: &EquilibriumOptions,
) -> Result<EquilibriumReport, Failure> {
    let holds = Holds::new(model, &data.q, &opts.hold)?;
    let (nq, nc, nb, nh) = (model.n_q, model.n_c, model.bodies.len(), holds.rows.len());
    let nz = nq + nc + nb + nh;
    let mut z = DVector::zeros(nz);
    z.rows_mut(0, nq).copy_from(&data.q);
    let mut r = DVector::zeros(nz);
    let mut r_trial = DVector::zeros(nz);
    residual(model, data, &holds, &z, &mut r)?;
    let force_scale = r.rows(0, nq).amax().max(1.0);
    let merit = |r: &DVector<f64>| {
        let f = r.rows(0, nq).norm() / force_scale;
        let c = r.rows(nq, nz - nq).norm();
        f * f + c * c
    };
    let converged = |r: &DVector<f64>| {
        r.rows(0, nq).amax() <= opts.force_tol * force_scale
            && (nz == nq || r.rows(nq, nz - nq).amax() <= opts.position_tol)
    };
    let mut jac = DMatrix::zeros(nz, nz);
    // The factored Jacobian, while it is kept (see KEEP_JACOBIAN_BELOW).
    let mut lu = None;
    for it in 0..opts.max_iterations {
        if converged(&r) {
            return finish(model, data, &z, &r, it);
        }
        let fresh = lu.is_none();
        let factor = match lu.take() {
            Some(f) => f,
            None => {
                jacobian(model, data, &holds, &mut z, &r, &mut r_trial, &mut jac)?;
                jac.clone().lu()
            }
        };
        let Some(dz) = factor.solve(&(-&r)) else {
            return Err(Failure::EquilibriumNotConverged {
                residual: r.amax(),
                iterations: it,
                hint: "singular equilibrium Jacobian: a neutral degree of freedom is probably not held".into(),
            });
        };
        let m0 = merit(&r);
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            let trial = &z + &dz * alpha;
            if residual(model, data, &holds, &trial, &mut r_trial).is_ok()
                && merit(&r_trial) < (1.0 - 1e-4 * alpha) * m0
            {
                z = trial;
                std::mem::swap(&mut r, &mut r_trial);
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if accepted {
            if merit(&r) < KEEP_JACOBIAN_BELOW * m0 {
                lu = Some(factor);
            }
            continue;
        }
        if !fresh {
            // A kept Jacobian's step found no decrease: the next iteration forms a new one.
            continue;
        }
        residual(model, data, &holds, &z, &mut r)?;
        if converged(&r) {
            return finish(model, data, &z, &r, it + 1);
        }
        return Err(Failure::EquilibriumNotConverged {
            residual: r.amax(),
            iterations: it + 1,
            hint: "the line search found no decrease".into(),
        });
    }
    residual(model, data, &holds, &z, &mut r)?;
    if converged(&r) {
        return finish(model, data, &z, &r, opts.max_iterations);
    }
    Err(Failure::EquilibriumNotConverged {
        residual: r.amax(),
        iterations: opts.max_iterations,
        hint: "iteration limit".into(),
    })
}

/// The residual's Jacobian at `z` (residual `r`) into `jac`: forward differences in `q`
/// (step relative to the coordinate's size), the multipliers' columns exact. `z` comes
/// back unchanged, `data` evaluated at `z`.
fn jacobian(
    model: &Model,
    data: &mut Data,
    holds: &Holds,
    z: &mut DVector<f64>,
    r: &DVector<f64>,
    r_trial: &mut DVector<f64>,
    jac: &mut DMatrix<f64>,
) -> Result<(), Failure> {
    let (nq, nc, nb) = (model.n_q, model.n_c, model.bodies.len());
    let nz = z.len();
    for c in 0..nq {
        let h = 1e-7 * z[c].abs().max(1.0);
        let save = z[c];
        z[c] = save + h;
        residual(model, data, holds, z, r_trial)?;
        z[c] = save;
        for i in 0..nz {
            jac[(i, c)] = (r_trial[i] - r[i]) / h;
        }
    }
    // The multipliers' coefficients are the gradients at z itself.
    residual(model, data, holds, z, r_trial)?;
    jac.columns_mut(nq, nz - nq).fill(0.0);
    for (jk, jt) in model.joints.iter().enumerate() {
        let js = &data.joints[jk];
        for e in 0..jt.n_equations() {
            let col = nq + jt.row + e;
            for (body, g) in [(jt.body_i, &js.jac_i), (jt.body_j, &js.jac_j)] {
                if let Some(b) = body {
                    let o = model.bodies[b].offset;
                    for c in 0..g.ncols() {
                        jac[(o + c, col)] -= g[(e, c)];
                    }
                }
            }
        }
    }
    for (b, body) in model.bodies.iter().enumerate() {
        let o = body.offset + EULER_OFFSET;
        for a in 0..4 {
            jac[(o + a, nq + nc + b)] = -data.q[o + a];
        }
    }
    for k in 0..holds.rows.len() {
        let (o, _, g) = holds.eval(model, &data.q, k);
        for (c, gc) in g.iter().enumerate() {
            jac[(o + c, nq + nc + nb + k)] = -gc;
        }
    }
    Ok(())
}

fn finish(
    model: &Model,
    data: &mut Data,
    z: &DVector<f64>,
    r: &DVector<f64>,
    it: usize,
) -> Result<EquilibriumReport, Failure> {
    let (nq, nc) = (model.n_q, model.n_c);
    data.q.copy_from(&z.rows(0, nq));
    data.qdot.fill(0.0);
    data.lambda.copy_from(&z.rows(nq, nc));
    kinematics(model, data);
    constraints(model, data);
    let constraint_residual = if nc > 0 { r.rows(nq, nc).amax() } else { 0.0 };
    Ok(EquilibriumReport {
        iterations: it,
        force_residual: r.rows(0, nq).amax(),
        constraint_residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ModelBuilder;
    use crate::body::rigid::RigidBody;
    use crate::force::gravity::Gravity;
    use crate::joint::JointKind;
    use crate::marker::Marker;
    use nalgebra::{Matrix3, Vector3};

    fn marker(name: &str, body: Option<usize>, point: Vector3<f64>) -> Marker {
        Marker {
            name: name.into(),
            body,
            point,
            axes: Matrix3::identity(),
            node: None,
        }
    }

    /// The exact multiplier columns equal the residual's change for a unit multiplier
    /// (the residual is linear in them): a revolute and a spherical joint between two
    /// bodies and ground, off the unit sphere and off the constraints, with a hold.
    #[test]
    fn the_multiplier_columns_are_the_residuals_coefficients() {
        let mut b = ModelBuilder::new("two links");
        let body = |b: &mut ModelBuilder, name: &str, r: Vector3<f64>, th: Vector4<f64>| {
            b.add_rigid_body(
                name,
                RigidBody {
                    mass: 2.0,
                    inertia: Matrix3::from_diagonal(&Vector3::new(0.1, 0.2, 0.3)),
                },
                r,
                th,
                Vector3::zeros(),
                Vector3::zeros(),
            )
        };
        let l1 = body(
            &mut b,
            "l1",
            Vector3::new(0.5, 0.02, -0.01),
            Vector4::new(1.01, 0.05, -0.02, 0.1),
        );
        let l2 = body(
            &mut b,
            "l2",
            Vector3::new(1.4, -0.1, 0.2),
            Vector4::new(0.97, -0.1, 0.2, 0.05),
        );
        let g0 = b.add_marker(marker("g0", None, Vector3::zeros()));
        let a1 = b.add_marker(marker("a1", Some(l1), Vector3::new(-0.5, 0.0, 0.0)));
        let b1 = b.add_marker(marker("b1", Some(l1), Vector3::new(0.5, 0.0, 0.0)));
        let a2 = b.add_marker(marker("a2", Some(l2), Vector3::new(-0.5, 0.0, 0.0)));
        b.add_joint("hinge", JointKind::Revolute, g0, a1);
        b.add_joint("ball", JointKind::Spherical, b1, a2);
        b.add_force(Box::new(Gravity {
            name: "g".into(),
            g: Vector3::new(0.0, 0.0, -9.81),
        }));
        let model = b.build();
        let mut data = Data::new(&model);
        let hold = vec![HeldDof {
            body: "l2".into(),
            dof: Dof::RotX,
        }];
        let holds = Holds::new(&model, &model.q0, &hold).unwrap();
        let (nq, nz) = (model.n_q, model.n_q + model.n_c + 2 + 1);
        let mut z = DVector::zeros(nz);
        z.rows_mut(0, nq).copy_from(&model.q0);
        for c in nq..nz {
            z[c] = 0.3 * (c as f64) - 2.0;
        }
        let (mut r, mut r1) = (DVector::zeros(nz), DVector::zeros(nz));
        residual(&model, &mut data, &holds, &z, &mut r).unwrap();
        let mut jac = DMatrix::zeros(nz, nz);
        let mut scratch = DVector::zeros(nz);
        let z0 = z.clone();
        jacobian(
            &model,
            &mut data,
            &holds,
            &mut z,
            &r,
            &mut scratch,
            &mut jac,
        )
        .unwrap();
        assert_eq!(z, z0, "the Jacobian leaves z as it was");
        let mut largest: f64 = 0.0;
        for c in nq..nz {
            let mut zc = z.clone();
            zc[c] += 1.0;
            residual(&model, &mut data, &holds, &zc, &mut r1).unwrap();
            let fd = &r1 - &r;
            // Linear: the difference is exact up to the round-off of the residual's
            // entries (forces of ~20 N, so 1e-13 absolute).
            let err = (jac.column(c) - fd).amax();
            assert!(err < 1e-13, "column {c}: {err:.2e}");
            largest = largest.max(jac.column(c).amax());
        }
        // Not vacuous: the columns carry the joints' gradients (order one).
        assert!(largest > 0.5, "{largest}");
    }
}
