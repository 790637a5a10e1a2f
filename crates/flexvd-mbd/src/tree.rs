//! Tree elimination of the augmented equations (issue 14; docs/theory.md sec. 5,
//! "Tree-structured systems"): the same linear system as the Schur-complement solve of
//! [`crate::dynamics`], `M a + Phi_q^T lambda = f` with `Phi_q a = gamma` and each body's
//! Euler-parameter normalization, solved by eliminating the bodies leaves first when the
//! joints form a tree (no closed loop). Written by hand: it is the augmented solve's own
//! structure, which no linear-algebra crate knows.
//!
//! A child body `c`, attached to its parent `p` (a body, or ground) by joint `k`, obeys
//! `A_c a_c + J_c^T lambda_k + n_c mu_c = f~_c` (its normalization `n_c . a_c = g_c`) and
//! `J_c a_c + J_p a_p = gamma_k`, with `A_c`, `f~_c` its *articulated* mass and force (its
//! own children already eliminated). With `P_c` its normalization-condensed inverse,
//! `a_c = a0_c - P_c J_c^T lambda_k` (`a0_c` the solve of `f~_c` alone), and
//! `S_k = J_c P_c J_c^T` (`m x m`, `m` the joint's equations),
//!
//! `lambda_k = S_k^-1 (J_c a0_c - gamma_k) + S_k^-1 J_p a_p`,
//! `A_p += J_p^T S_k^-1 J_p`, `f~_p -= J_p^T S_k^-1 (J_c a0_c - gamma_k)`.
//!
//! The factorization walks the bodies children first (one Cholesky of each articulated
//! mass, one of each joint's `S_k`); a solve walks them up (free accelerations and the
//! parents' articulated forces), then down (multipliers, accelerations). With `W_k =
//! L_k^-1 J_p` (`S_k = L_k L_k^T`) both directions need one triangular sweep per joint.
//! Cost: O(sum over bodies of n_b^3 + sum over joints of m n^2), against the Schur path's
//! `P J^T` for every joint row (a body with many joints, the chassis, solves all of their
//! rows) and a dense `n_c x n_c` complement. The projection solves with the same factor
//! (`f = 0`, `gamma` the residual): the same mass-weighted correction.
//!
//! Models whose joints close a loop (or join a body to itself or to ground twice) have no
//! tree plan and use the Schur path; so does every model with
//! [`ConstraintSolver::Schur`], kept as the reference.

use crate::body::Body;
use crate::body::EULER_OFFSET;
use crate::dynamics::{factor_condensed, local_solve};
use crate::joint::Joint;
use crate::linalg::{cholesky_in_place, lower_solve_in_place, upper_solve_in_place};
use crate::model::Side;
use crate::rotation::g_matrix;
use nalgebra::{DMatrix, DVector, Matrix3, Vector4};

/// Calls `f::<M>(args)` for the joint size `m` (1..=6: every joint kind; a test in
/// `dynamics` checks that no kind has more than `MAX_JOINT_ROWS` = 6 equations).
macro_rules! by_rows {
    ($m:expr, $f:ident($($arg:expr),*)) => {
        match $m {
            1 => $f::<1>($($arg),*),
            2 => $f::<2>($($arg),*),
            3 => $f::<3>($($arg),*),
            4 => $f::<4>($($arg),*),
            5 => $f::<5>($($arg),*),
            6 => $f::<6>($($arg),*),
            m => unreachable!("a joint of {m} equations"),
        }
    };
}

/// Which linear solve the equations of motion and the projection use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ConstraintSolver {
    /// The tree elimination where the joints form a tree, the Schur complement otherwise.
    #[default]
    Auto,
    /// Always the Schur complement of all joint equations (the reference).
    Schur,
}

/// The bodies in elimination order with their parent joints: a spanning forest of the
/// joint graph, rooted at ground where a body is joined to ground and otherwise at the
/// body with the most joints (the most coordinates on a tie: the chassis).
#[derive(Debug, Clone, PartialEq)]
pub struct TreePlan {
    /// Per body: its coordinates in the system vector; per joint: its first row.
    pub ranges: Vec<std::ops::Range<usize>>,
    pub rows: Vec<usize>,
    /// Every body once, each after all of its children.
    pub order: Vec<usize>,
    /// Per body: the joint to its parent and the body's side of it (`None`: a root).
    pub up: Vec<Option<(usize, Side)>>,
    /// Per body: its parent body (`None`: a root, or a body joined to ground).
    pub parent: Vec<Option<usize>>,
    /// Per body: some body is its child.
    pub has_children: Vec<bool>,
}

impl TreePlan {
    /// The plan for bodies with the coordinate `ranges` and `joints`, or `None` when the
    /// joints close a loop (through ground too) or join a body to itself.
    pub fn new(ranges: Vec<std::ops::Range<usize>>, joints: &[Joint]) -> Option<Self> {
        let nb = ranges.len();
        let n_coords: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
        let ground = nb;
        let node = |b: Option<usize>| b.unwrap_or(ground);
        // Union-find over the bodies and ground: a joint within one set closes a loop.
        let mut set: Vec<usize> = (0..=nb).collect();
        fn find(set: &mut [usize], mut x: usize) -> usize {
            while set[x] != x {
                set[x] = set[set[x]];
                x = set[x];
            }
            x
        }
        let mut adjacent: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nb + 1];
        for (k, j) in joints.iter().enumerate() {
            let (a, b) = (node(j.body_i), node(j.body_j));
            let (ra, rb) = (find(&mut set, a), find(&mut set, b));
            if ra == rb {
                return None;
            }
            set[ra] = rb;
            adjacent[a].push((k, b));
            adjacent[b].push((k, a));
        }
        let mut up = vec![None; nb];
        let mut parent = vec![None; nb];
        let mut seen = vec![false; nb + 1];
        let mut bfs = Vec::with_capacity(nb);
        // Ground's component first, then every other from its root.
        let mut roots = vec![ground];
        let mut rest: Vec<usize> = (0..nb).collect();
        rest.sort_by_key(|&b| {
            (
                std::cmp::Reverse(adjacent[b].len()),
                std::cmp::Reverse(n_coords[b]),
                b,
            )
        });
        roots.extend(rest);
        for root in roots {
            if seen[root] {
                continue;
            }
            seen[root] = true;
            if root != ground {
                bfs.push(root);
            }
            let mut queue = vec![root];
            let mut head = 0;
            while head < queue.len() {
                let x = queue[head];
                head += 1;
                for &(k, y) in &adjacent[x] {
                    if seen[y] {
                        continue;
                    }
                    seen[y] = true;
                    let side = if joints[k].body_i == Some(y) {
                        Side::I
                    } else {
                        Side::J
                    };
                    up[y] = Some((k, side));
                    parent[y] = (x != ground).then_some(x);
                    bfs.push(y);
                    queue.push(y);
                }
            }
        }
        bfs.reverse();
        let mut has_children = vec![false; nb];
        for p in parent.iter().flatten() {
            has_children[*p] = true;
        }
        Some(Self {
            has_children,
            ranges,
            rows: joints.iter().map(|j| j.row).collect(),
            order: bfs,
            up,
            parent,
        })
    }
}

/// The factorization of the tree elimination at one state (in [`crate::data::Data`]),
/// and the solve's scratch. Per body `b`: `mass` the Cholesky factor of its articulated
/// mass plus `k c c^T` (lower triangle), `norm_u`, `norm_sigma` its normalization's
/// condensation (as `factor_condensed` gives them), `th` its Euler parameters. Per joint
/// `k` (child `c`, parent `p`): `yt` is `(P_c J_c^T)^T` (`m x n_c`), `s` the Cholesky
/// factor of `S_k`, `jc` the child's Jacobian block, `w` `L_k^-1 J_p` (`m x n_p`, no
/// columns for ground). Its own copies, so that nothing else that writes the data's mass
/// blocks (`assemble_forces`) leaves it stale. All allocated with the data.
#[derive(Debug, Clone)]
pub struct TreeFactor {
    /// Per body: `(m, J^-1)` for a childless rigid body, whose condensed system is solved
    /// in closed form ([`closed_solve_strided`]; its `mass` block is then empty), else
    /// `None`. Constant: set with the buffers.
    pub(crate) closed: Vec<Option<(f64, Matrix3<f64>)>>,
    pub(crate) mass: Vec<DMatrix<f64>>,
    pub(crate) norm_u: Vec<DVector<f64>>,
    pub(crate) norm_sigma: Vec<f64>,
    pub(crate) th: Vec<[f64; 4]>,
    pub(crate) yt: Vec<DMatrix<f64>>,
    pub(crate) s: Vec<DMatrix<f64>>,
    pub(crate) jc: Vec<DMatrix<f64>>,
    pub(crate) w: Vec<DMatrix<f64>>,
    /// Per body: the normalization's right side `n . a = g` of a solve.
    pub(crate) gamma_n: Vec<f64>,
    /// Per joint row: `L_k^-1 (J_c a0_c - gamma_k)` between the two sweeps.
    pub(crate) z: Vec<f64>,
    /// A correction of the projection (n_q).
    pub(crate) delta: Vec<f64>,
}

impl TreeFactor {
    /// Buffers for `plan` and the model's `bodies` (empty without a plan).
    pub fn new(plan: Option<&TreePlan>, bodies: &[Body], joints: &[Joint], n_q: usize) -> Self {
        let Some(plan) = plan else {
            return Self {
                closed: vec![],
                mass: vec![],
                norm_u: vec![],
                norm_sigma: vec![],
                th: vec![],
                yt: vec![],
                s: vec![],
                jc: vec![],
                w: vec![],
                gamma_n: vec![],
                z: vec![],
                delta: vec![],
            };
        };
        let n_coords: Vec<usize> = plan.ranges.iter().map(|r| r.len()).collect();
        let mut child = vec![0; joints.len()];
        for (b, up) in plan.up.iter().enumerate() {
            if let Some((k, _)) = *up {
                child[k] = b;
            }
        }
        let nb = |b: Option<usize>| b.map(|b| n_coords[b]).unwrap_or(0);
        let m = |k: usize| joints[k].n_equations();
        let n_c = joints.iter().map(|j| j.n_equations()).sum();
        let closed: Vec<Option<(f64, Matrix3<f64>)>> = bodies
            .iter()
            .enumerate()
            .map(|(b, body)| {
                let (m, j) = body.dynamics.rigid_inertia()?;
                let jinv = j.try_inverse()?;
                (!plan.has_children[b] && m > 0.0 && jinv.iter().all(|v| v.is_finite()))
                    .then_some((m, jinv))
            })
            .collect();
        let size = |b: usize| if closed[b].is_some() { 0 } else { n_coords[b] };
        Self {
            mass: (0..n_coords.len())
                .map(|b| DMatrix::zeros(size(b), size(b)))
                .collect(),
            norm_u: (0..n_coords.len())
                .map(|b| DVector::zeros(size(b)))
                .collect(),
            norm_sigma: vec![1.0; n_coords.len()],
            closed,
            th: vec![[0.0; 4]; n_coords.len()],
            yt: (0..joints.len())
                .map(|k| DMatrix::zeros(m(k), n_coords[child[k]]))
                .collect(),
            s: (0..joints.len())
                .map(|k| DMatrix::zeros(m(k), m(k)))
                .collect(),
            jc: (0..joints.len())
                .map(|k| DMatrix::zeros(m(k), n_coords[child[k]]))
                .collect(),
            w: (0..joints.len())
                .map(|k| DMatrix::zeros(m(k), nb(plan.parent[child[k]])))
                .collect(),
            gamma_n: vec![0.0; n_coords.len()],
            z: vec![0.0; n_c],
            delta: vec![0.0; n_q],
        }
    }

    /// Copies `other`'s factorization (the same model: the same sizes), allocating
    /// nothing.
    pub(crate) fn copy_from(&mut self, other: &TreeFactor) {
        self.th.copy_from_slice(&other.th);
        self.norm_sigma.copy_from_slice(&other.norm_sigma);
        for (x, y) in self.norm_u.iter_mut().zip(&other.norm_u) {
            x.as_mut_slice().copy_from_slice(y.as_slice());
        }
        for (a, b) in [
            (&mut self.mass, &other.mass),
            (&mut self.yt, &other.yt),
            (&mut self.s, &other.s),
            (&mut self.jc, &other.jc),
            (&mut self.w, &other.w),
        ] {
            for (x, y) in a.iter_mut().zip(b) {
                x.as_mut_slice().copy_from_slice(y.as_slice());
            }
        }
    }
}

/// Why the factorization stopped: a body's articulated mass or a joint's `S_k` is not
/// positive definite. The caller reports it through the Schur path, which names the
/// body or the dependent joints.
#[derive(Debug)]
pub(crate) struct NotPositive;

/// Factor at the state `q` with the joints' Jacobian blocks `joints` (after
/// [`crate::dynamics::constraints`]) and the bodies' mass matrices `masses` (full, as
/// `assemble_forces` leaves them; only read). Allocates nothing.
pub(crate) fn factor(
    plan: &TreePlan,
    q: &[f64],
    joints: &[crate::joint::JointState],
    masses: &[DMatrix<f64>],
    tree: &mut TreeFactor,
) -> Result<(), NotPositive> {
    let TreeFactor {
        closed,
        mass,
        norm_u,
        norm_sigma,
        th: ths,
        yt: yts,
        s: ss,
        jc: jcs,
        w: ws,
        ..
    } = tree;
    // The articulated masses start as the bodies' own; children add to their parents'.
    for (a, m) in mass.iter_mut().zip(masses) {
        if a.nrows() > 0 {
            a.as_mut_slice().copy_from_slice(m.as_slice());
        }
    }
    let ranges = &plan.ranges;
    for &b in &plan.order {
        let o = ranges[b].start + EULER_OFFSET;
        let th = [q[o], q[o + 1], q[o + 2], q[o + 3]];
        ths[b] = th;
        let n = ranges[b].len();
        let closed = closed[b];
        if closed.is_none() {
            norm_sigma[b] =
                factor_condensed(&mut mass[b], &th, &mut norm_u[b]).map_err(|_| NotPositive)?;
        }
        let Some((jk, side)) = plan.up[b] else {
            continue;
        };
        let js = &joints[jk];
        let (jc, jp) = match side {
            Side::I => (&js.jac_i, &js.jac_j),
            Side::J => (&js.jac_j, &js.jac_i),
        };
        let me = jc.nrows();
        jcs[jk].as_mut_slice().copy_from_slice(jc.as_slice());
        // (P_c J_c^T)^T: the column-major `m x n` block is `J^T` interleaved.
        let yt = &mut yts[jk];
        yt.as_mut_slice().copy_from_slice(jc.as_slice());
        match closed {
            Some((m, jinv)) => {
                for r in 0..me {
                    closed_solve_strided(m, &jinv, &th, 0.0, yt.as_mut_slice(), r, me);
                }
            }
            None => condensed_solve_interleaved(
                &mass[b],
                &norm_u[b],
                norm_sigma[b],
                &th,
                me,
                yt.as_mut_slice(),
            ),
        }
        // S = J_c Y, summed over the body's coordinates.
        let s = &mut ss[jk];
        debug_assert_eq!(n, jc.ncols());
        by_rows!(me, gram(jc.as_slice(), yt.as_slice(), s.as_mut_slice()));
        cholesky_in_place(s, crate::dynamics::SINGULAR_PIVOT).map_err(|_| NotPositive)?;
        let Some(p) = plan.parent[b] else {
            continue;
        };
        // W = L^-1 J_p (all columns in one sweep), then A_p += W^T W (lower triangle).
        let w = &mut ws[jk];
        w.as_mut_slice().copy_from_slice(jp.as_slice());
        by_rows!(me, lower_solve_columns(s.as_slice(), w.as_mut_slice()));
        let np = w.ncols();
        by_rows!(me, add_gram_lower(w.as_slice(), np, mass[p].as_mut_slice()));
    }
    Ok(())
}

/// Solve with the factorization: on entry `a` holds `f` (n_q), `gamma` the joints' right
/// sides (n_c, by row) and `tree.gamma_n` the normalizations'; on exit `a` holds the
/// accelerations and `lambda` (n_c, if given) the multipliers. `zero_forces`: `f` and
/// `gamma_n` are zero (the projection's correction), so a childless body's free
/// acceleration is zero and its solve is skipped. Allocates nothing.
pub(crate) fn solve(
    plan: &TreePlan,
    tree: &mut TreeFactor,
    a: &mut [f64],
    gamma: &[f64],
    mut lambda: Option<&mut [f64]>,
    zero_forces: bool,
) {
    let (ranges, rows) = (&plan.ranges, &plan.rows);
    let TreeFactor {
        closed,
        mass,
        norm_u,
        norm_sigma,
        th,
        yt,
        s,
        jc,
        w,
        gamma_n,
        z: zs,
        ..
    } = tree;
    // Up: free accelerations, children's forces on their parents.
    for &b in &plan.order {
        let r = ranges[b].clone();
        if !zero_forces || plan.has_children[b] {
            match closed[b] {
                Some((m, jinv)) => {
                    closed_solve_strided(m, &jinv, &th[b], gamma_n[b], &mut a[r.clone()], 0, 1)
                }
                None => local_solve(
                    &mass[b],
                    &norm_u[b],
                    norm_sigma[b],
                    &th[b],
                    gamma_n[b],
                    &mut a[r.clone()],
                ),
            }
        }
        let Some((jk, _)) = plan.up[b] else { continue };
        let (jc, s) = (&jc[jk], &s[jk]);
        let me = jc.nrows();
        let z = &mut zs[rows[jk]..rows[jk] + me];
        for (e, ze) in z.iter_mut().enumerate() {
            *ze = -gamma[rows[jk] + e];
        }
        by_rows!(me, add_product(jc.as_slice(), &a[r], z));
        lower_solve_in_place(s, z);
        if let Some(p) = plan.parent[b] {
            by_rows!(
                me,
                sub_transposed_product(w[jk].as_slice(), z, &mut a[ranges[p].clone()])
            );
        }
    }
    // Down: multipliers, then the children's accelerations.
    for &b in plan.order.iter().rev() {
        let Some((jk, _)) = plan.up[b] else { continue };
        let me = s[jk].nrows();
        let z = &mut zs[rows[jk]..rows[jk] + me];
        if let Some(p) = plan.parent[b] {
            by_rows!(me, add_product(w[jk].as_slice(), &a[ranges[p].clone()], z));
        }
        upper_solve_in_place(&s[jk], z);
        if let Some(l) = lambda.as_deref_mut() {
            l[rows[jk]..rows[jk] + me].copy_from_slice(z);
        }
        by_rows!(
            me,
            sub_transposed_product(yt[jk].as_slice(), z, &mut a[ranges[b].clone()])
        );
    }
}

/// The normalization-condensed system of a rigid body, `M x + c mu = f`, `c . x = g_n`
/// with `M = diag(m I, 4 G^T J G)`, `c = [0; th; 0]`, in closed form: with `s = |th|^2`,
/// `G G^T = s I` and `G th = 0`, so `x_R = f_R / m` and
/// `x_th = G^T J^-1 G f_th / (4 s^2) + th g_n / s` (the same solution as the Cholesky
/// path's to round-off; `crates/flexvd-mbd/tests/tree_solve.rs` compares both with a
/// dense LU). In place on the 7 entries `x[offset + i * stride]`.
fn closed_solve_strided(
    m: f64,
    jinv: &Matrix3<f64>,
    th: &[f64; 4],
    g_n: f64,
    x: &mut [f64],
    offset: usize,
    stride: usize,
) {
    let at = |i: usize| offset + i * stride;
    for i in 0..3 {
        x[at(i)] /= m;
    }
    let th4 = Vector4::new(th[0], th[1], th[2], th[3]);
    let s = th4.norm_squared();
    let g = g_matrix(&th4);
    let f = Vector4::new(x[at(3)], x[at(4)], x[at(5)], x[at(6)]);
    let w = jinv * (g * f) / (4.0 * s * s);
    let xt = g.transpose() * w + th4 * (g_n / s);
    for i in 0..4 {
        x[at(3 + i)] = xt[i];
    }
}

/// `z += J x` for the `M x n` column-major `J` (`z` of length `M`).
#[inline(always)]
fn add_product<const M: usize>(j: &[f64], x: &[f64], z: &mut [f64]) {
    let mut acc = [0.0; M];
    acc.copy_from_slice(&z[..M]);
    for (jc, xc) in j.chunks_exact(M).zip(x) {
        for e in 0..M {
            acc[e] += jc[e] * xc;
        }
    }
    z[..M].copy_from_slice(&acc);
}

/// `x -= J^T z` for the `M x n` column-major `J` (`z` of length `M`).
#[inline(always)]
fn sub_transposed_product<const M: usize>(j: &[f64], z: &[f64], x: &mut [f64]) {
    let mut zz = [0.0; M];
    zz.copy_from_slice(&z[..M]);
    for (jc, xc) in j.chunks_exact(M).zip(x) {
        let mut v = 0.0;
        for e in 0..M {
            v += jc[e] * zz[e];
        }
        *xc -= v;
    }
}

/// The lower triangle of the `n x n` column-major `a` plus `W^T W`, `W` the `M x n`
/// column-major `w`.
#[inline(always)]
fn add_gram_lower<const M: usize>(w: &[f64], n: usize, a: &mut [f64]) {
    for j in 0..n {
        let wj = &w[j * M..(j + 1) * M];
        for i in j..n {
            let wi = &w[i * M..(i + 1) * M];
            let mut v = 0.0;
            for e in 0..M {
                v += wi[e] * wj[e];
            }
            a[j * n + i] += v;
        }
    }
}

/// `S = A B^T` for the `M x n` column-major `A`, `B` (`S` `M x M`, column-major): the
/// `M x M` sums run side by side over the `n` columns.
#[inline(always)]
fn gram<const M: usize>(a: &[f64], b: &[f64], s: &mut [f64]) {
    let mut acc = [[0.0; M]; M];
    for (ac, bc) in a.chunks_exact(M).zip(b.chunks_exact(M)) {
        for e in 0..M {
            for r in 0..M {
                acc[e][r] += ac[r] * bc[e];
            }
        }
    }
    for e in 0..M {
        s[e * M..(e + 1) * M].copy_from_slice(&acc[e]);
    }
}

/// `L X = B` in place for the columns of the `M x n` column-major `B` (`L` the `M x M`
/// column-major lower factor): forward substitution, one column after the other.
#[inline(always)]
fn lower_solve_columns<const M: usize>(l: &[f64], b: &mut [f64]) {
    for x in b.chunks_exact_mut(M) {
        for k in 0..M {
            let xk = x[k] / l[k * M + k];
            x[k] = xk;
            for i in k + 1..M {
                x[i] -= l[k * M + i] * xk;
            }
        }
    }
}

/// The normalization-condensed solve (`gamma_n = 0`) of the `m` columns stored
/// interleaved in `x` (`x[i * m + r]`).
fn condensed_solve_interleaved(
    l: &DMatrix<f64>,
    u: &DVector<f64>,
    sigma: f64,
    th: &[f64; 4],
    m: usize,
    x: &mut [f64],
) {
    use crate::dynamics::local_solve_interleaved as lsi;
    by_rows!(m, lsi(l, u, sigma, th, x));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::BodyDynamics;
    use crate::body::rigid::RigidBody;

    /// The closed form equals the Cholesky path's condensed solve on a rigid body with a
    /// full inertia tensor, at Euler parameters off the unit sphere (|th|^2 = 1.26, far
    /// more than a state between projections is off by) and a non-zero normalization right
    /// side: both solve one 8 x 8 system of condition ~1e3, so 1e-13 relative bounds the
    /// round-off (a wrong factor of s, or G for G^T, is off at order 1).
    #[test]
    fn the_closed_form_rigid_solve_equals_the_cholesky_path() {
        let j = Matrix3::new(0.3, 0.02, -0.01, 0.02, 0.5, 0.03, -0.01, 0.03, 0.7);
        let body = RigidBody {
            mass: 2.5,
            inertia: j,
        };
        let th = [0.7, -0.4, 0.5, 0.6];
        let s: f64 = th.iter().map(|v| v * v).sum();
        assert!((s - 1.26).abs() < 1e-12);
        let mut q = [0.0; 7];
        q[3..].copy_from_slice(&th);
        let mut m = DMatrix::zeros(7, 7);
        body.mass_matrix(&q, &mut m);
        let mut u = DVector::zeros(7);
        let sigma = factor_condensed(&mut m, &th, &mut u).unwrap();
        for (f, g_n) in [
            ([1.0, -2.0, 0.5, 0.3, -0.7, 1.1, 0.2], 0.0),
            ([0.0, 0.0, 0.0, 2.0, 1.0, -1.0, 0.5], -0.35),
        ] {
            let mut a = f;
            local_solve(&m, &u, sigma, &th, g_n, &mut a);
            let mut b = f;
            let (mass, jj) = body.rigid_inertia().unwrap();
            closed_solve_strided(mass, &jj.try_inverse().unwrap(), &th, g_n, &mut b, 0, 1);
            let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() < 1e-13 * scale, "{a:?} {b:?}");
            }
            // The normalization row holds: th . x_th = g_n.
            let c: f64 = (0..4).map(|i| th[i] * b[3 + i]).sum();
            assert!((c - g_n).abs() < 1e-14, "{c} {g_n}");
        }
    }
}
