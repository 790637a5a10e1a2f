//! Free-free generalized eigenproblem `K b = w^2 M b` (paper eqn 47; THEORY.md sec. 4).
//!
//! Two paths, one contract (ascending elastic eigenvalues, mass-normalized vectors with a
//! deterministic sign, the six rigid-body modes reported, not returned):
//! - **dense**: Cholesky `M = L L^T`, symmetric eigendecomposition of `L^-1 K L^-T`, vectors
//!   `L^-T U`. Exact to round-off; O(n^3), for models up to a few thousand DOF.
//! - **sparse**: block shift-invert Lanczos written here (no maintained Rust crate solves
//!   the sparse generalized lowest-k problem; see CRATES.md). The operator is
//!   `(K - sigma M)^-1 M` with one sparse Cholesky of `K - sigma M` (sigma < 0 keeps it
//!   definite for a free-free model); the basis is M-orthonormal with full
//!   re-orthogonalization; the six rigid modes are built analytically and deflated
//!   explicitly, so elastic modes are M-orthogonal to them by construction (the mean-axis
//!   conditions). Blocks, not single vectors, so repeated frequencies (symmetric frames,
//!   round tubes) are all found. Ritz pairs come from Rayleigh-Ritz on (K, M) and are
//!   accepted by their true residual.

use crate::assembly::Triplets;
use faer::linalg::solvers::Solve;
use faer::sparse::SparseColMat;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::{Mat, Side};

#[derive(Debug, thiserror::Error)]
pub enum EigenError {
    #[error("mass matrix is not positive definite (a node without mass or rotary inertia?)")]
    MassNotDefinite,
    #[error("eigen decomposition did not converge")]
    NoConvergence,
    #[error(
        "expected exactly six rigid-body (zero-frequency) modes, found {found}: eigenvalues {lambdas:?} rad^2/s^2; the model has a mechanism or is constrained"
    )]
    RigidModes { found: usize, lambdas: Vec<f64> },
    #[error("the model has only {available} elastic modes, {requested} requested")]
    TooManyModes { requested: usize, available: usize },
    #[error(
        "shifted stiffness K - sigma M is not positive definite for every shift tried (last sigma {sigma:e}); the stiffness may be indefinite"
    )]
    ShiftNotDefinite { sigma: f64 },
    #[error(
        "sparse Lanczos did not converge in {iterations} iterations: worst relative residual {residual:e} (tolerance {tol:e})"
    )]
    LanczosNoConvergence {
        iterations: usize,
        residual: f64,
        tol: f64,
    },
}

/// Which path to take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Dense up to [`AUTO_DENSE_MAX_DOF`], sparse above.
    Auto,
    Dense,
    Sparse,
}

/// Above this many DOF the dense O(n^3) path loses to the sparse one (measured by the
/// benchmarks: at ~1500 DOF both take a few tens of ms).
pub const AUTO_DENSE_MAX_DOF: usize = 1500;

#[derive(Clone, Debug)]
pub struct Eigen {
    /// Elastic eigenvalues w^2 [rad^2/s^2], ascending.
    pub lambdas: Vec<f64>,
    /// n x n_modes, B^T M B = I.
    pub vectors: Mat<f64>,
    /// The six rigid-body eigenvalues found (ideally 0).
    pub rigid_lambdas: Vec<f64>,
    pub sparse: bool,
    /// Lanczos iterations and operator applications (0 for dense).
    pub iterations: usize,
    pub solves: usize,
}

/// Frequency in Hz of an eigenvalue; negative round-off eigenvalues map to negative Hz so
/// that a report shows their sign.
pub fn hz(lambda: f64) -> f64 {
    lambda.signum() * lambda.abs().sqrt() / (2.0 * std::f64::consts::PI)
}

/// Deterministic sign: the largest-magnitude entry of every vector is positive.
fn normalize_signs(v: &mut Mat<f64>) {
    for j in 0..v.ncols() {
        let mut best = 0.0f64;
        for i in 0..v.nrows() {
            if v[(i, j)].abs() > best.abs() {
                best = v[(i, j)];
            }
        }
        if best < 0.0 {
            for i in 0..v.nrows() {
                v[(i, j)] = -v[(i, j)];
            }
        }
    }
}

/// All eigenpairs of the dense pencil (K, M), ascending, vectors M-orthonormal.
pub fn dense_gevd(kd: &Mat<f64>, md: &Mat<f64>) -> Result<(Vec<f64>, Mat<f64>), EigenError> {
    let n = kd.nrows();
    let llt = md
        .llt(Side::Lower)
        .map_err(|_| EigenError::MassNotDefinite)?;
    let l = llt.L();
    let mut a = kd.clone();
    l.solve_lower_triangular_in_place(&mut a);
    let mut at = a.transpose().to_owned();
    l.solve_lower_triangular_in_place(&mut at);
    // Symmetrize away round-off so the symmetric solver sees one triangle consistently.
    let a = Mat::from_fn(n, n, |i, j| 0.5 * (at[(i, j)] + at[(j, i)]));
    let evd = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EigenError::NoConvergence)?;
    let s = evd.S();
    let vals: Vec<f64> = (0..n).map(|i| s[i]).collect();
    let mut vecs = evd.U().to_owned();
    l.transpose().solve_upper_triangular_in_place(&mut vecs);
    Ok((vals, vecs))
}

/// Rigid-body modes M-orthonormalized (Cholesky of their 6x6 Gram matrix).
fn m_orthonormal(md: &Mat<f64>, rigid: &Mat<f64>) -> Result<Mat<f64>, EigenError> {
    let g = rigid.transpose() * md * rigid;
    let gl = g
        .llt(Side::Lower)
        .map_err(|_| EigenError::MassNotDefinite)?;
    let mut zt = rigid.transpose().to_owned();
    gl.L().solve_lower_triangular_in_place(&mut zt);
    Ok(zt.transpose().to_owned())
}

/// Dense path. `rigid` holds the six analytic rigid-body modes (any basis): they are
/// projected out exactly in the refinement, so the mean-axis conditions hold to round-off.
pub fn dense(
    k: &Triplets,
    m: &Triplets,
    rigid: &Mat<f64>,
    n_modes: usize,
) -> Result<Eigen, EigenError> {
    let n = k.n;
    if n_modes + 6 > n {
        return Err(EigenError::TooManyModes {
            requested: n_modes,
            available: n.saturating_sub(6),
        });
    }
    let md = m.to_dense();
    let (all, vecs) = dense_gevd(&k.to_dense(), &md)?;
    // Identify the rigid-body modes by subspace, not by eigenvalue: on refined meshes the
    // dense solver's absolute error (~eps * lambda_max) exceeds 1 rad^2/s^2, so a zero
    // eigenvalue is not recognisable by size. A computed vector is rigid when most of its
    // M-norm lies in the span of the six analytic rigid modes.
    let z = m_orthonormal(&md, rigid)?;
    let mz = &md * &z;
    let scan = (n_modes + 12).min(n);
    let overlap = mz.transpose() * vecs.subcols(0, scan);
    let is_rigid: Vec<bool> = (0..scan)
        .map(|j| (0..6).map(|i| overlap[(i, j)].powi(2)).sum::<f64>() > 0.5)
        .collect();
    let rigid_lambdas: Vec<f64> = (0..scan).filter(|&j| is_rigid[j]).map(|j| all[j]).collect();
    if rigid_lambdas.len() != 6 {
        return Err(EigenError::RigidModes {
            found: rigid_lambdas.len(),
            lambdas: all[..all.len().min(8)].to_vec(),
        });
    }
    let elastic: Vec<usize> = (0..n)
        .filter(|&j| j >= scan || !is_rigid[j])
        .take((n_modes + 6).min(n - 6))
        .collect();
    let start = Mat::from_fn(n, elastic.len(), |i, c| vecs[(i, elastic[c])]);
    let (lambdas, mut vecs) = refine(&k.to_dense(), &md, &z, &start, n_modes)?;
    // A mechanism (a zero-energy mode that is not rigid) shows up as an elastic eigenvalue
    // at zero once refined: below (2 pi 1 mHz)^2.
    if lambdas[0] < (2.0 * std::f64::consts::PI * 1e-3).powi(2) {
        return Err(EigenError::RigidModes {
            found: 7,
            lambdas: lambdas.clone(),
        });
    }
    normalize_signs(&mut vecs);
    Ok(Eigen {
        lambdas,
        vectors: vecs,
        rigid_lambdas,
        sparse: false,
        iterations: 0,
        solves: 0,
    })
}
/// Upper bound on the shift-invert refinement steps of the dense path (each gains
/// (lambda_k - sigma) / (lambda_guard - sigma); a handful usually suffice).
const REFINE_STEPS_MAX: usize = 40;

/// Cleans up the dense eigenpairs: the dense solver's error is ~eps ||L^-1 K L^-T||, set by
/// the stiffest element, not by the low modes we keep. A few steps of shift-invert subspace
/// iteration with Rayleigh-Ritz (sigma below zero, rigid modes projected out) shrink it by
/// (lambda_k - sigma) / (lambda_guard - sigma) per step, to round-off in the low modes.
/// `start` holds the approximate elastic vectors (at least `n_modes`, a few more as guard).
pub fn refine(
    kd: &Mat<f64>,
    md: &Mat<f64>,
    rigid: &Mat<f64>,
    start: &Mat<f64>,
    n_modes: usize,
) -> Result<(Vec<f64>, Mat<f64>), EigenError> {
    let n = kd.nrows();
    let guard = start.ncols();
    let mut x = start.clone();
    // sigma = -(2 pi 1 Hz)^2: K - sigma M is definite and well conditioned.
    let sigma = -(2.0 * std::f64::consts::PI).powi(2);
    let c = Mat::from_fn(n, n, |i, j| kd[(i, j)] - sigma * md[(i, j)]);
    let cl = c
        .llt(Side::Lower)
        .map_err(|_| EigenError::ShiftNotDefinite { sigma })?;
    let mr = md * rigid;
    let k_norm = (0..n)
        .map(|i| (0..n).map(|j| kd[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut vals = vec![0.0; guard];
    for _ in 0..REFINE_STEPS_MAX {
        let mut y = md * &x;
        cl.solve_in_place(&mut y);
        // Project out the analytic rigid modes (M-orthonormal).
        let cr = mr.transpose() * &y;
        y -= rigid * &cr;
        let kr = y.transpose() * kd * &y;
        let mrr = y.transpose() * md * &y;
        let (v, z) = dense_gevd(
            &Mat::from_fn(guard, guard, |i, j| 0.5 * (kr[(i, j)] + kr[(j, i)])),
            &Mat::from_fn(guard, guard, |i, j| 0.5 * (mrr[(i, j)] + mrr[(j, i)])),
        )?;
        x = &y * &z;
        vals = v;
        // Done when every kept pair's residual is at 1e-10 or at the round-off floor.
        let kx = kd * x.subcols(0, n_modes);
        let mx = md * x.subcols(0, n_modes);
        let done = (0..n_modes).all(|a| {
            let (mut num, mut den, mut xx) = (0.0f64, 0.0f64, 0.0f64);
            for r in 0..n {
                num += (kx[(r, a)] - vals[a] * mx[(r, a)]).powi(2);
                den += kx[(r, a)].powi(2);
                xx += x[(r, a)].powi(2);
            }
            let den = den.sqrt().max(f64::MIN_POSITIVE);
            num.sqrt() / den <= (1e-10f64).max(100.0 * f64::EPSILON * k_norm * xx.sqrt() / den)
        });
        if done {
            break;
        }
    }
    Ok((vals[..n_modes].to_vec(), x.subcols(0, n_modes).to_owned()))
}

/// y = A x for a CSC matrix (both triangles stored).
pub fn spmm(a: &SparseColMat<usize, f64>, x: faer::MatRef<'_, f64>, mut y: faer::MatMut<'_, f64>) {
    let cp = a.symbolic().col_ptr();
    let ri = a.symbolic().row_idx();
    let v = a.val();
    y.fill(0.0);
    for c in 0..x.ncols() {
        for j in 0..a.ncols() {
            let xj = x[(j, c)];
            if xj == 0.0 {
                continue;
            }
            for p in cp[j]..cp[j + 1] {
                y[(ri[p], c)] += v[p] * xj;
            }
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub struct SparseOptions {
    /// Block size (>= the largest multiplicity expected).
    pub block: usize,
    /// Accept a Ritz pair when |K b - l M b| <= tol |K b|.
    pub tol: f64,
    pub max_iterations: usize,
    /// Initial shift sigma [rad^2/s^2] (negative); grown tenfold if K - sigma M is not
    /// definite in floating point.
    pub shift: f64,
}

impl Default for SparseOptions {
    fn default() -> Self {
        // sigma = -(2 pi * 1 Hz)^2: below every structural frequency of interest, far enough
        // from 0 that K - sigma M is well conditioned for meshes up to ~1e6 DOF.
        SparseOptions {
            block: 6,
            tol: 1e-10,
            max_iterations: 200,
            shift: -(2.0 * std::f64::consts::PI).powi(2),
        }
    }
}

/// M-inner-product helpers over a basis stored as columns.
struct Basis {
    v: Mat<f64>,
    mv: Mat<f64>,
    kv: Mat<f64>,
    len: usize,
}

pub fn sparse(
    k: &Triplets,
    m: &Triplets,
    rigid: &Mat<f64>,
    n_modes: usize,
    opts: SparseOptions,
) -> Result<Eigen, EigenError> {
    let n = k.n;
    if n_modes + 6 > n {
        return Err(EigenError::TooManyModes {
            requested: n_modes,
            available: n.saturating_sub(6),
        });
    }
    let ks = k.to_sparse();
    let ms = m.to_sparse();

    // Rigid modes, M-orthonormalized (Cholesky of the 6x6 Gram matrix).
    let mut mz = Mat::zeros(n, 6);
    spmm(&ms, rigid.as_ref(), mz.as_mut());
    let g = rigid.transpose() * &mz;
    let gl = g
        .llt(Side::Lower)
        .map_err(|_| EigenError::MassNotDefinite)?;
    let mut zt = rigid.transpose().to_owned();
    gl.L().solve_lower_triangular_in_place(&mut zt);
    let z = zt.transpose().to_owned();
    let mut mz = Mat::zeros(n, 6);
    spmm(&ms, z.as_ref(), mz.as_mut());
    let mut kz = Mat::zeros(n, 6);
    spmm(&ks, z.as_ref(), kz.as_mut());
    let kzz = z.transpose() * &kz;
    let rigid_lambdas = {
        let e = kzz
            .self_adjoint_eigenvalues(Side::Lower)
            .map_err(|_| EigenError::NoConvergence)?;
        e.to_vec()
    };

    // Factor K - sigma M, reusing the symbolic analysis across shifts (same pattern).
    let shifted = |sigma: f64| {
        let mut t = Triplets {
            n,
            entries: k.entries.clone(),
        };
        t.entries
            .extend(m.entries.iter().map(|&(i, j, v)| (i, j, -sigma * v)));
        t.to_sparse()
    };
    let mut sigma = opts.shift;
    let c = shifted(sigma);
    let symbolic = SymbolicLlt::try_new(c.symbolic(), Side::Lower)
        .map_err(|_| EigenError::ShiftNotDefinite { sigma })?;
    let mut llt = Llt::try_new_with_symbolic(symbolic.clone(), c.as_ref(), Side::Lower).ok();
    for _ in 0..3 {
        if llt.is_some() {
            break;
        }
        sigma *= 10.0;
        llt =
            Llt::try_new_with_symbolic(symbolic.clone(), shifted(sigma).as_ref(), Side::Lower).ok();
    }
    let llt = llt.ok_or(EigenError::ShiftNotDefinite { sigma })?;

    let b = opts.block.clamp(1, n - 6);
    let max_basis = (3 * n_modes + 3 * b).max(40).min(n - 6);
    let mut basis = Basis {
        v: Mat::zeros(n, max_basis),
        mv: Mat::zeros(n, max_basis),
        kv: Mat::zeros(n, max_basis),
        len: 0,
    };

    // Deterministic pseudo-random start block (xorshift), so results are reproducible.
    let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut block = Mat::from_fn(n, b, |_, _| rnd());
    let mut solves = 0usize;
    let mut iterations = 0usize;
    let mut tmp = Mat::zeros(n, 1);

    let k_norm = {
        let mut rows = vec![0.0f64; n];
        for &(i, _, v) in &k.entries {
            rows[i] += v.abs();
        }
        rows.into_iter().fold(0.0, f64::max)
    };
    let (ritz_vals, ritz_vecs) = loop {
        // Orthogonalize the new block against the rigid modes and the basis (twice, which is
        // enough for full re-orthogonalization in floating point) and append it.
        for col in 0..block.ncols() {
            let mut w = block.col(col).to_owned();
            let norm0 = m_norm(&ms, &w, &mut tmp);
            for _ in 0..2 {
                let cz = mz.transpose() * &w;
                w -= &z * &cz;
                if basis.len > 0 {
                    let vb = basis.v.subcols(0, basis.len);
                    let mvb = basis.mv.subcols(0, basis.len);
                    let cv = mvb.transpose() * &w;
                    w -= vb * &cv;
                }
            }
            let nrm = m_norm(&ms, &w, &mut tmp);
            if !(nrm > 1e-10 * norm0) || basis.len == max_basis {
                continue; // direction already in the basis (invariant subspace) or full
            }
            w /= nrm;
            let j = basis.len;
            basis.v.col_mut(j).copy_from(&w);
            spmm(&ms, w.as_mat(), basis.mv.subcols_mut(j, 1));
            spmm(&ks, w.as_mat(), basis.kv.subcols_mut(j, 1));
            basis.len += 1;
        }
        iterations += 1;

        // Rayleigh-Ritz on (K, M) over the M-orthonormal basis.
        let len = basis.len;
        let vb = basis.v.subcols(0, len);
        let kr = vb.transpose() * basis.kv.subcols(0, len);
        let kr = Mat::from_fn(len, len, |i, j| 0.5 * (kr[(i, j)] + kr[(j, i)]));
        let evd = kr
            .self_adjoint_eigen(Side::Lower)
            .map_err(|_| EigenError::NoConvergence)?;
        let y = evd.U();
        let th: Vec<f64> = (0..len).map(|i| evd.S()[i]).collect();
        let take = n_modes.min(len);
        let x = vb * y.subcols(0, take);
        let kx = basis.kv.subcols(0, len) * y.subcols(0, take);
        let mx = basis.mv.subcols(0, len) * y.subcols(0, take);
        // Per-pair test. The floor is the round-off in K x itself (~ n_row eps |K| |x|,
        // bounded by 100 eps ||K||_inf ||x|| / ||K x||): on ill-conditioned meshes (short
        // stiff elements next to soft global modes) it lies above `tol`, and asking for
        // more would never end.
        let mut unconverged: Vec<usize> = Vec::new();
        let mut worst = 0.0f64;
        for i in 0..take {
            let (mut num, mut den, mut xx) = (0.0f64, 0.0f64, 0.0f64);
            for r in 0..n {
                let res = kx[(r, i)] - th[i] * mx[(r, i)];
                num += res * res;
                den += kx[(r, i)] * kx[(r, i)];
                xx += x[(r, i)] * x[(r, i)];
            }
            let den = den.max(f64::MIN_POSITIVE).sqrt();
            let rel = num.sqrt() / den;
            let floor = 100.0 * f64::EPSILON * k_norm * xx.sqrt() / den;
            worst = worst.max(rel / opts.tol.max(floor));
            if rel > opts.tol.max(floor) {
                unconverged.push(i);
            }
        }
        if take == n_modes && unconverged.is_empty() {
            break (th[..take].to_vec(), x);
        }
        if std::env::var_os("FLEXVD_LANCZOS_DEBUG").is_some() {
            eprintln!(
                "lanczos it {iterations}: basis {len}, unconverged {unconverged:?}, worst residual/tolerance {worst:.2e}"
            );
        }
        if iterations >= opts.max_iterations {
            return Err(EigenError::LanczosNoConvergence {
                iterations,
                residual: worst * opts.tol,
                tol: opts.tol,
            });
        }
        // Next directions: the operator applied to the lowest unconverged Ritz vectors, then
        // to the next Ritz vectors past the wanted ones (computed before a restart rewrites
        // the basis). With an exact shift-invert operator this spans the next block-Krylov
        // block, and it stays meaningful after a restart.
        let mut pick: Vec<usize> = unconverged.iter().copied().take(b).collect();
        let mut extra = take;
        while pick.len() < b && extra < len {
            pick.push(extra);
            extra += 1;
        }
        let cnt = pick.len();
        let ysel = Mat::from_fn(len, cnt, |r, c| y[(r, pick[c])]);
        let x_next = vb * &ysel;
        // Restart when full: keep the best Ritz vectors (already M-orthonormal).
        if len + cnt > max_basis {
            let keep = (n_modes + b).min(len);
            let ys = y.subcols(0, keep);
            let nv = vb * ys;
            let nmv = basis.mv.subcols(0, len) * ys;
            let nkv = basis.kv.subcols(0, len) * ys;
            basis.v.subcols_mut(0, keep).copy_from(&nv);
            basis.mv.subcols_mut(0, keep).copy_from(&nmv);
            basis.kv.subcols_mut(0, keep).copy_from(&nkv);
            basis.len = keep;
        }
        let mut rhs = Mat::zeros(n, cnt);
        spmm(&ms, x_next.as_ref(), rhs.as_mut());
        llt.solve_in_place(&mut rhs);
        solves += cnt;
        block = rhs;
    };
    let mut vecs = ritz_vecs;
    normalize_signs(&mut vecs);
    Ok(Eigen {
        lambdas: ritz_vals,
        vectors: vecs,
        rigid_lambdas,
        sparse: true,
        iterations,
        solves,
    })
}

fn m_norm(ms: &SparseColMat<usize, f64>, w: &faer::Col<f64>, tmp: &mut Mat<f64>) -> f64 {
    spmm(ms, w.as_mat(), tmp.as_mut());
    let mut s = 0.0;
    for i in 0..w.nrows() {
        s += w[i] * tmp[(i, 0)];
    }
    s.max(0.0).sqrt()
}
