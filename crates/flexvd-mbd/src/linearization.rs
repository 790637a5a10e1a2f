//! Linearization of the constrained equations of motion about a static equilibrium
//! (issue 10, part 6; docs/theory.md sec. 7 for the equilibrium itself), in independent
//! coordinates:
//!
//! - `C(q)` stacks the joint Jacobian `Phi_q` and each body's Euler-parameter
//!   normalization gradient `[0, th, 0]`; the orthonormal basis `N` of its null space at
//!   the equilibrium `q0` (eigenvectors of `C^T C` with zero eigenvalue) gives the
//!   admissible motions `q = q0 + N z` to first order.
//! - The multipliers `nu` of `Q(q0) = C(q0)^T nu` are recomputed by least squares (their
//!   residual is reported: it says how well `q0` is an equilibrium).
//! - `M_z = N^T M(q0) N`; with `r(q, qdot) = Q(q, qdot) - C(q)^T nu` at fixed `nu`,
//!   `K_z = -N^T (dr/dq) N` (which carries the constraint-curvature terms
//!   `nu . Phi_qq` that a constrained linearization needs) and `C_z = -N^T (dQ/dqdot) N`,
//!   both by central differences along the columns of `N` (the quadratic velocity forces
//!   are even in `qdot` and drop out of the difference exactly).
//!
//! The linear model is `M_z z'' + C_z z' + K_z z = N^T f` for a small generalized force
//! `f`. [`modes`] solves its eigenproblem; [`participation`] splits a mode's kinetic
//! energy over the bodies' rigid motions at their centres of mass and their elastic
//! coordinates, from which a caller names the motion. Allocates: runs once, not per step.

use crate::body::EULER_OFFSET;
use crate::data::Data;
use crate::dynamics::{assemble_forces, constraints, kinematics};
use crate::error::Failure;
use crate::model::Model;
use crate::rotation::{e_matrix, skew};
use nalgebra::{Complex, DMatrix, DVector, Vector3, Vector4};

pub type C64 = Complex<f64>;

#[derive(Debug, Clone, Copy)]
pub struct LinearizeOptions {
    /// Central-difference step along each (unit) basis vector, in the coordinates' units.
    pub step: f64,
}

impl Default for LinearizeOptions {
    fn default() -> Self {
        // Forces are quadratic at most over the step: truncation ~ step^2 (1e-12
        // relative), rounding ~ 1e-16 |Q| / step (1e-10 relative): both far below the
        // 1e-6 the tests ask of step convergence.
        Self { step: 1e-6 }
    }
}

#[derive(Debug, Clone)]
pub struct Linearization {
    pub q0: DVector<f64>,
    /// `n_q x m` orthonormal null-space basis of the constraint Jacobian at `q0`.
    pub basis: DMatrix<f64>,
    pub mass: DMatrix<f64>,
    pub damping: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
    /// Joint and normalization multipliers (`Q = C^T nu`), least squares at `q0`.
    pub multipliers: DVector<f64>,
    /// max |Q(q0) - C^T nu| [N or N m]: zero at an exact equilibrium.
    pub equilibrium_residual: f64,
    /// `||K_z - K_z^T|| / ||K_z||` (Frobenius): the non-conservative part of the forces.
    pub stiffness_asymmetry: f64,
}

/// Constraint Jacobian (joints, then one normalization row per body) at `data.q`
/// (after `kinematics` and `constraints`).
fn constraint_jacobian(model: &Model, data: &Data) -> DMatrix<f64> {
    let nb = model.bodies.len();
    let mut c = DMatrix::zeros(model.n_c + nb, model.n_q);
    for (jk, jt) in model.joints.iter().enumerate() {
        let js = &data.joints[jk];
        for e in 0..jt.n_equations() {
            if let Some(b) = jt.body_i {
                let o = model.bodies[b].offset;
                for k in 0..js.jac_i.ncols() {
                    c[(jt.row + e, o + k)] += js.jac_i[(e, k)];
                }
            }
            if let Some(b) = jt.body_j {
                let o = model.bodies[b].offset;
                for k in 0..js.jac_j.ncols() {
                    c[(jt.row + e, o + k)] += js.jac_j[(e, k)];
                }
            }
        }
    }
    for (b, body) in model.bodies.iter().enumerate() {
        let o = body.offset + EULER_OFFSET;
        for a in 0..4 {
            c[(model.n_c + b, o + a)] = data.q[o + a];
        }
    }
    c
}

fn set_state(model: &Model, data: &mut Data, q: &DVector<f64>, qdot: &DVector<f64>) {
    data.q.copy_from(q);
    data.qdot.copy_from(qdot);
    kinematics(model, data);
    constraints(model, data);
}

/// `Q(q, qdot) - C(q)^T nu`.
fn reduced_residual(
    model: &Model,
    data: &mut Data,
    q: &DVector<f64>,
    qdot: &DVector<f64>,
    nu: &DVector<f64>,
) -> Result<DVector<f64>, Failure> {
    set_state(model, data, q, qdot);
    assemble_forces(model, data)?;
    let c = constraint_jacobian(model, data);
    Ok(&data.generalized_forces - c.transpose() * nu)
}

/// Block-diagonal system mass matrix at `q`.
pub fn system_mass(model: &Model, q: &DVector<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(model.n_q, model.n_q);
    for body in &model.bodies {
        let n = body.n_coords();
        let mut mb = DMatrix::zeros(n, n);
        body.dynamics
            .mass_matrix(&q.as_slice()[body.range()], &mut mb);
        m.view_mut((body.offset, body.offset), (n, n))
            .copy_from(&mb);
    }
    m
}

/// Linearizes about `q0` (a static equilibrium; velocities taken zero). `data` is
/// scratch; on return it holds `q0` with zero velocities.
pub fn linearize(
    model: &Model,
    data: &mut Data,
    q0: &DVector<f64>,
    opts: &LinearizeOptions,
) -> Result<Linearization, Failure> {
    let nq = model.n_q;
    let zero = DVector::zeros(nq);
    set_state(model, data, q0, &zero);
    assemble_forces(model, data)?;
    let q_force = data.generalized_forces.clone();
    let c = constraint_jacobian(model, data);
    // Null space from the symmetric eigenproblem of C^T C (n_q is small).
    let eig = (c.transpose() * &c).symmetric_eigen();
    let top = eig.eigenvalues.amax().max(1e-300);
    // Singular values of C below 1e-6 of the largest: the constraint rows are O(1) to
    // O(10) in size, the null directions come out at rounding (1e-16).
    let null: Vec<usize> = (0..nq)
        .filter(|&i| eig.eigenvalues[i] <= 1e-12 * top)
        .collect();
    let m = null.len();
    let mut basis = DMatrix::zeros(nq, m);
    for (k, &i) in null.iter().enumerate() {
        basis.set_column(k, &eig.eigenvectors.column(i));
    }
    // Multipliers: least squares C^T nu = Q (C^T has full column rank if the joints are
    // independent; an SVD copes with redundant ones).
    let svd = c.transpose().svd(true, true);
    let nu = svd
        .solve(&q_force, 1e-12 * svd.singular_values.max())
        .map_err(|e| Failure::Usage(format!("multipliers at the equilibrium: {e}")))?;
    let equilibrium_residual = (&q_force - c.transpose() * &nu).amax();

    let mass_full = system_mass(model, q0);
    let mass = basis.transpose() * &mass_full * &basis;
    let h = opts.step;
    let mut stiffness = DMatrix::zeros(m, m);
    let mut damping = DMatrix::zeros(m, m);
    for k in 0..m {
        let dir = basis.column(k).into_owned();
        let rp = reduced_residual(model, data, &(q0 + &dir * h), &zero, &nu)?;
        let rm = reduced_residual(model, data, &(q0 - &dir * h), &zero, &nu)?;
        stiffness.set_column(k, &(basis.transpose() * (rm - rp) / (2.0 * h)));
        let vp = reduced_residual(model, data, q0, &(&dir * h), &nu)?;
        let vm = reduced_residual(model, data, q0, &(-&dir * h), &nu)?;
        damping.set_column(k, &(basis.transpose() * (vm - vp) / (2.0 * h)));
    }
    set_state(model, data, q0, &zero);
    let stiffness_asymmetry =
        (&stiffness - stiffness.transpose()).norm() / stiffness.norm().max(1e-300);
    Ok(Linearization {
        q0: q0.clone(),
        basis,
        mass,
        damping,
        stiffness,
        multipliers: nu,
        equilibrium_residual,
        stiffness_asymmetry,
    })
}

impl Linearization {
    pub fn n_dof(&self) -> usize {
        self.basis.ncols()
    }
    /// `N^T f` for a generalized force `f` (n_q).
    pub fn reduce(&self, f: &DVector<f64>) -> DVector<f64> {
        self.basis.transpose() * f
    }
    /// Dynamic stiffness `K - w^2 M + j w C`.
    pub fn dynamic_stiffness(&self, omega: f64) -> DMatrix<C64> {
        let m = self.n_dof();
        DMatrix::from_fn(m, m, |i, j| {
            C64::new(
                self.stiffness[(i, j)] - omega * omega * self.mass[(i, j)],
                omega * self.damping[(i, j)],
            )
        })
    }
    /// Steady-state complex amplitude of `q - q0` (n_q) under the harmonic generalized
    /// force `Re(f e^{j w t})` given in reduced form (`N^T f`, length m).
    pub fn harmonic_response(
        &self,
        omega: f64,
        reduced_force: &DVector<C64>,
    ) -> Option<DVector<C64>> {
        let z = self.dynamic_stiffness(omega).lu().solve(reduced_force)?;
        Some(self.basis.map(|v| C64::new(v, 0.0)) * z)
    }
    /// [`Self::harmonic_response`] for several forces at one frequency: one factorization
    /// of the dynamic stiffness for all of them (the same factor and the same solves, so
    /// each result equals `harmonic_response`'s bit for bit).
    pub fn harmonic_responses(
        &self,
        omega: f64,
        reduced_forces: &[DVector<C64>],
    ) -> Option<Vec<DVector<C64>>> {
        let lu = self.dynamic_stiffness(omega).lu();
        let basis = self.basis.map(|v| C64::new(v, 0.0));
        reduced_forces
            .iter()
            .map(|f| lu.solve(f).map(|z| &basis * z))
            .collect()
    }
}

/// One eigensolution `s` of `(s^2 M + s C + K) z = 0`.
#[derive(Debug, Clone)]
pub struct Mode {
    pub eigenvalue: C64,
    /// `|s| / 2 pi` [Hz]: the undamped natural frequency of an underdamped mode.
    pub natural_frequency: f64,
    /// `-Re(s) / |s|`.
    pub damping_ratio: f64,
    /// Mode shape in system coordinates (n_q), largest reduced component 1.
    pub shape: DVector<C64>,
}

/// All modes, one per conjugate pair (real eigenvalues each count once), sorted by
/// natural frequency. Eigenvalues from the real Schur form of the first-order state
/// matrix; each shape is the right singular vector of `s^2 M + s C + K` with the
/// smallest singular value.
pub fn modes(lin: &Linearization) -> Result<Vec<Mode>, Failure> {
    let m = lin.n_dof();
    if m == 0 {
        return Ok(vec![]);
    }
    let minv = lin.mass.clone().try_inverse().ok_or_else(|| {
        Failure::Usage("the reduced mass matrix is singular: a massless degree of freedom".into())
    })?;
    let mut a = DMatrix::zeros(2 * m, 2 * m);
    a.view_mut((0, m), (m, m)).fill_with_identity();
    a.view_mut((m, 0), (m, m))
        .copy_from(&(-&minv * &lin.stiffness));
    a.view_mut((m, m), (m, m))
        .copy_from(&(-&minv * &lin.damping));
    let ev = a.complex_eigenvalues();
    let scale = ev.iter().map(|s| s.norm()).fold(0.0, f64::max).max(1e-300);
    let mut out = Vec::new();
    for s in ev.iter() {
        // One of each conjugate pair: Im(s) > 0, or real within rounding.
        if s.im < -1e-10 * scale {
            continue;
        }
        let s = if s.im.abs() <= 1e-10 * scale {
            C64::new(s.re, 0.0)
        } else {
            *s
        };
        let p = DMatrix::from_fn(m, m, |i, j| {
            s * s * lin.mass[(i, j)]
                + s * lin.damping[(i, j)]
                + C64::new(lin.stiffness[(i, j)], 0.0)
        });
        let svd = p.svd(false, true);
        let vt = svd.v_t.expect("requested");
        let (imin, _) =
            svd.singular_values
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |b, (i, v)| if *v < b.1 { (i, *v) } else { b },
                );
        let mut z: DVector<C64> = vt.row(imin).adjoint();
        let (kmax, _) =
            z.iter().enumerate().fold(
                (0, 0.0),
                |b, (i, v)| if v.norm() > b.1 { (i, v.norm()) } else { b },
            );
        let norm = z[kmax];
        z /= norm;
        let shape = lin.basis.map(|v| C64::new(v, 0.0)) * z;
        let mag = s.norm();
        out.push(Mode {
            eigenvalue: s,
            natural_frequency: mag / (2.0 * std::f64::consts::PI),
            damping_ratio: if mag > 0.0 { -s.re / mag } else { 0.0 },
            shape,
        });
    }
    out.sort_by(|a, b| a.natural_frequency.total_cmp(&b.natural_frequency));
    Ok(out)
}

/// Kinetic-energy shares of one body in a mode: its rigid motion at its centre of mass
/// (translation and small rotation, inertial axes) and each elastic coordinate.
#[derive(Debug, Clone)]
pub struct BodyParticipation {
    pub body: usize,
    pub translation: [f64; 3],
    pub rotation: [f64; 3],
    pub elastic: Vec<f64>,
}

impl BodyParticipation {
    pub fn total(&self) -> f64 {
        self.translation.iter().sum::<f64>()
            + self.rotation.iter().sum::<f64>()
            + self.elastic.iter().sum::<f64>()
    }
}

/// Splits the kinetic energy `x^H M x` of a mode shape over bodies and their motions,
/// as fractions of the total. Per body the coordinates `[dR, dth, dp]` are mapped to
/// `u = [v_cg, dtheta, dp]`: `dtheta = 2 E(th) dth` (inertial small rotation, docs/theory.md
/// sec. 1) and `v_cg = dR - rho~ dtheta` with `rho` the frame-to-centre-of-mass vector read
/// from the mass matrix (`M_R,theta = -m rho~`); the share of coordinate `g` is
/// `Re(conj(u_g) (M_u u)_g)`. Coupling terms split evenly, so a share can be slightly
/// negative; the shares sum to 1.
pub fn participation(
    model: &Model,
    q0: &DVector<f64>,
    shape: &DVector<C64>,
) -> Vec<BodyParticipation> {
    let mut out = Vec::new();
    let mut total = 0.0;
    for (b, body) in model.bodies.iter().enumerate() {
        let n = body.n_coords();
        let r = body.range();
        let mut mb = DMatrix::zeros(n, n);
        body.dynamics
            .mass_matrix(&q0.as_slice()[r.clone()], &mut mb);
        let o = body.offset + EULER_OFFSET;
        let th = Vector4::new(q0[o], q0[o + 1], q0[o + 2], q0[o + 3]);
        let e = e_matrix(&th);
        // T: u-space (n - 1) -> body coordinates, dth = E^T dtheta / 2.
        let mut t = DMatrix::zeros(n, n - 1);
        for i in 0..3 {
            t[(i, i)] = 1.0;
        }
        for a in 0..4 {
            for k in 0..3 {
                t[(EULER_OFFSET + a, 3 + k)] = 0.5 * e[(k, a)];
            }
        }
        for i in 7..n {
            t[(i, i - 1)] = 1.0;
        }
        let mt = t.transpose() * &mb * &t;
        let mass = mt[(0, 0)];
        let mrt = mt.view((0, 3), (3, 3)).into_owned() / -mass;
        let rho = Vector3::new(mrt[(2, 1)], mrt[(0, 2)], mrt[(1, 0)]);
        // S: dR = v_cg + rho~ dtheta.
        let mut s = DMatrix::identity(n - 1, n - 1);
        s.view_mut((0, 3), (3, 3)).copy_from(&skew(&rho));
        let mu = s.transpose() * &mt * &s;
        // u from the shape: dR, dtheta = 2 E dth, dp; then v_cg.
        let x = shape.rows(body.offset, n);
        let mut u = DVector::<C64>::zeros(n - 1);
        for i in 0..3 {
            u[i] = x[i];
        }
        for k in 0..3 {
            u[3 + k] = (0..4)
                .map(|a| x[EULER_OFFSET + a] * (2.0 * e[(k, a)]))
                .sum();
        }
        for i in 7..n {
            u[i - 1] = x[i];
        }
        let dtheta = Vector3::new(u[3], u[4], u[5]);
        let rho_c = rho.map(|v| C64::new(v, 0.0));
        let cross = rho_c.cross(&dtheta);
        for i in 0..3 {
            u[i] -= cross[i];
        }
        let mu_c = mu.map(|v| C64::new(v, 0.0));
        let mux = &mu_c * &u;
        let share: Vec<f64> = (0..n - 1).map(|g| (u[g].conj() * mux[g]).re).collect();
        total += share.iter().sum::<f64>();
        out.push(BodyParticipation {
            body: b,
            translation: [share[0], share[1], share[2]],
            rotation: [share[3], share[4], share[5]],
            elastic: share[6..].to_vec(),
        });
    }
    let total = if total > 0.0 { total } else { 1.0 };
    for p in &mut out {
        for v in p
            .translation
            .iter_mut()
            .chain(p.rotation.iter_mut())
            .chain(p.elastic.iter_mut())
        {
            *v /= total;
        }
    }
    out
}
