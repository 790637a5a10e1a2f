//! The flexible chassis in the floating frame of reference (docs/theory.md sec. 2-3, paper
//! eqns 1-14 and 46-48): coordinates `[R (3), th (4), p (n_m)]`, the body frame at the
//! undeformed centre of mass with axes parallel to the chassis input axes. This module
//! owns the body's data (invariants, modal rows of the nodes, stiffness and damping) and
//! its loading from fe-prep's modes file; `body.rs` implements the equations, `damping.rs`
//! the material damping laws.

mod body;
pub mod damping;
pub mod rotation;

pub use damping::MaterialDamping;

use flexvd_files::ModesFile;
use nalgebra::{Matrix3, Vector3};

/// The flexible body. Immutable after construction; every evaluation is allocation-free.
#[derive(Debug, Clone)]
pub struct FlexibleBody {
    /// Total mass `m` [kg].
    pub mass: f64,
    /// `s0 = int rho x dV` [kg m] (round-off: the origin is the centre of mass).
    pub s0: Vector3<f64>,
    /// `s_a = int rho S_a dV`, one per mode (mean-axis residual).
    pub s: Vec<Vector3<f64>>,
    /// `X00 = int rho x x^T dV`.
    pub x00: Matrix3<f64>,
    /// `X_a0 = int rho S_a x^T dV`.
    pub xa0: Vec<Matrix3<f64>>,
    /// `X_ab = int rho S_a S_b^T dV`, row-major over `(a, b)`.
    pub xab: Vec<Matrix3<f64>>,
    /// Squared circular frequencies `w_a^2` [1/s^2]: `K_ff = diag(w^2)` (mass-normalized modes).
    pub omega2: Vec<f64>,
    /// Modal damping coefficients `c_a` [1/s]: `C_ff = diag(c)`.
    pub modal_damping: Vec<f64>,
    /// Undeformed node positions in the body frame [m].
    pub nodes: Vec<Vector3<f64>>,
    /// Nodal mode rows, `node_modes[(n * n_m + a) * 6 + k]` for dof `k` (ux uy uz rx ry rz).
    node_modes: Vec<f64>,
}

impl FlexibleBody {
    /// Builds the body from a modes file, keeping its first `n_modes` modes (all if `None`).
    pub fn from_modes_file(
        file: &ModesFile,
        n_modes: Option<usize>,
        damping: MaterialDamping,
    ) -> Result<Self, String> {
        let nm_file = file.frequencies_hz.len();
        let nm = n_modes.unwrap_or(nm_file);
        if nm > nm_file {
            return Err(format!(
                "{nm} modes requested but the modes file holds {nm_file}; re-run fe-prep with --modes {nm}"
            ));
        }
        let inv = &file.invariants;
        let m3 = |a: &[[f64; 3]; 3]| Matrix3::from_fn(|i, j| a[i][j]);
        let origin = Vector3::from(file.body_origin);
        let nodes: Vec<Vector3<f64>> = file
            .mesh
            .nodes
            .iter()
            .map(|n| Vector3::from(n.position) - origin)
            .collect();
        let mut node_modes = vec![0.0; nodes.len() * nm * 6];
        for n in 0..nodes.len() {
            for a in 0..nm {
                let r = file.modal_matrix.node_mode(n, a);
                node_modes[(n * nm + a) * 6..(n * nm + a) * 6 + 6].copy_from_slice(&r);
            }
        }
        let omega2: Vec<f64> = file.frequencies_hz[..nm]
            .iter()
            .map(|f| (2.0 * std::f64::consts::PI * f).powi(2))
            .collect();
        let modal_damping = damping::modal_coefficients(&damping, &omega2);
        let mut xab = Vec::with_capacity(nm * nm);
        for a in 0..nm {
            for b in 0..nm {
                xab.push(m3(&inv.xab[a * nm_file + b]));
            }
        }
        Ok(Self {
            mass: inv.mass,
            s0: Vector3::from(inv.s0),
            s: inv.s[..nm].iter().map(|v| Vector3::from(*v)).collect(),
            x00: m3(&inv.x00),
            xa0: inv.xa0[..nm].iter().map(m3).collect(),
            xab,
            omega2,
            modal_damping,
            nodes,
            node_modes,
        })
    }

    pub fn n_modes(&self) -> usize {
        self.omega2.len()
    }

    /// Translational (`k = 0..3`) or rotational (`k = 3..6`) mode row of node `n`, mode `a`.
    #[inline]
    pub fn node_mode(&self, n: usize, a: usize, k: usize) -> f64 {
        self.node_modes[(self.n_modes() * n + a) * 6 + k]
    }

    /// Translational displacement `S_n p` and small rotation `phi_n = P_n p` of node `n`
    /// (body axes) for modal coordinates `p` (paper eqn 48).
    pub fn node_deformation(&self, n: usize, p: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
        let mut u = Vector3::zeros();
        let mut phi = Vector3::zeros();
        for (a, pa) in p.iter().enumerate().take(self.n_modes()) {
            for k in 0..3 {
                u[k] += self.node_mode(n, a, k) * pa;
                phi[k] += self.node_mode(n, a, k + 3) * pa;
            }
        }
        (u, phi)
    }

    /// Inertia tensor about the body origin of the undeformed body, `tr(X00) I - X00`.
    pub fn undeformed_inertia(&self) -> Matrix3<f64> {
        Matrix3::identity() * self.x00.trace() - self.x00
    }

    /// `W_a = int rho S_a u^T dV = X_a0 + sum_b X_ab p_b`.
    #[inline]
    fn w_a(&self, a: usize, p: &[f64]) -> Matrix3<f64> {
        let nm = self.n_modes();
        let mut w = self.xa0[a];
        for b in 0..nm {
            w += self.xab[a * nm + b] * p[b];
        }
        w
    }

    /// `Y_a = int rho (S pdot) S_a^T dV = sum_b pdot_b X_ba`.
    #[inline]
    fn y_a(&self, a: usize, pd: &[f64]) -> Matrix3<f64> {
        let nm = self.n_modes();
        let mut y = Matrix3::zeros();
        for b in 0..nm {
            y += self.xab[b * nm + a] * pd[b];
        }
        y
    }

    /// `St = s0 + sum_a s_a p_a` and `U = int rho u u^T = X00 + sum_a p_a (X_a0^T + W_a)`.
    fn first_second_moments(&self, p: &[f64]) -> (Vector3<f64>, Matrix3<f64>) {
        let mut st = self.s0;
        let mut u = self.x00;
        for a in 0..self.n_modes() {
            st += self.s[a] * p[a];
            u += (self.xa0[a].transpose() + self.w_a(a, p)) * p[a];
        }
        (st, u)
    }

    /// `St` alone (what gravity needs), the same numbers as [`Self::first_second_moments`]
    /// without the `W_a` sums of `U` (~n_m^2 3 x 3 terms).
    fn first_moment(&self, p: &[f64]) -> Vector3<f64> {
        let mut st = self.s0;
        for (sa, pa) in self.s.iter().zip(&p[..self.n_modes()]) {
            st += sa * *pa;
        }
        st
    }
}
