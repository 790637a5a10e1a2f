//! Inertia-relief attachment (static correction) modes at the load nodes, and the enriched
//! basis they make with the free-free modes (docs/theory.md sec. 9; Craig & Kurdila,
//! *Fundamentals of Structural Dynamics*, ch. 17).
//!
//! For a unit load `f` at a load DOF of the free chassis: project it on the
//! self-equilibrated subspace, `P f = f - M R (R^T M R)^-1 R^T f` (R the rigid-body modes:
//! the rigid-body inertia relieves the load), solve `K u = P f` with six supports that
//! only fix the rigid motion (statically determinate, so they carry no reaction for an
//! equilibrated load), and remove the rigid part in the M-norm,
//! `u <- u - R (R^T M R)^-1 R^T M u`. Such `u` is the exact inertia-relief static response.
//!
//! Enriched basis: the attachment modes are made M-orthogonal to the kept free-free modes
//! (twice, classical Gram-Schmidt), M-orthonormalized through their Gram matrix (dropping
//! dependent directions) and diagonalized by the reduced eigenproblem of `Z^T K Z`. Because
//! `K Phi = M Phi Lambda`, the coupling `Phi^T K Z = Lambda Phi^T M Z` vanishes: the
//! free-free modes stay exactly as they were and the modal stiffness is diagonal.

use crate::assembly::Triplets;
use crate::eigen::spmm;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::{Mat, Side};
use flexvd_files::Mesh;

#[derive(Debug, thiserror::Error)]
pub enum AttachmentError {
    #[error("attachment modes: unknown node set '{name}'; the chassis has {known}")]
    UnknownSet { name: String, known: String },
    #[error("attachment modes: no node set given")]
    NoSets,
    #[error(
        "attachment modes: the stiffness with six supports is not positive definite (a mechanism in the chassis?)"
    )]
    NotDefinite,
    #[error("attachment modes: the mass matrix of the rigid-body modes is singular")]
    RigidMass,
}

/// The load DOFs: all six of every node in the named sets (sorted, each once), so joint
/// forces and moments and spring forces in any direction are represented.
pub fn load_dofs(mesh: &Mesh, sets: &[String]) -> Result<Vec<usize>, AttachmentError> {
    if sets.is_empty() {
        return Err(AttachmentError::NoSets);
    }
    let mut nodes = Vec::new();
    for name in sets {
        let set = mesh
            .node_set(name)
            .ok_or_else(|| AttachmentError::UnknownSet {
                name: name.clone(),
                known: mesh
                    .node_sets
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        nodes.extend_from_slice(&set.nodes);
    }
    nodes.sort_unstable();
    nodes.dedup();
    Ok(nodes
        .iter()
        .flat_map(|&n| (0..6).map(move |d| 6 * n + d))
        .collect())
}

/// Six DOFs whose rows of R are independent (pivoted Gram-Schmidt on the rows of R): fixing
/// them removes the rigid motion and nothing else.
fn determinate_supports(rigid: &Mat<f64>) -> Vec<usize> {
    let n = rigid.nrows();
    let mut rows: Vec<[f64; 6]> = (0..n)
        .map(|i| std::array::from_fn(|c| rigid[(i, c)]))
        .collect();
    let mut chosen = Vec::with_capacity(6);
    for _ in 0..6 {
        let (best, _) = rows
            .iter()
            .enumerate()
            .filter(|(i, _)| !chosen.contains(i))
            .map(|(i, r)| (i, r.iter().map(|v| v * v).sum::<f64>()))
            .fold((0, -1.0), |b, x| if x.1 > b.1 { x } else { b });
        chosen.push(best);
        let norm = rows[best].iter().map(|v| v * v).sum::<f64>().sqrt();
        let q: [f64; 6] = std::array::from_fn(|c| rows[best][c] / norm);
        for r in rows.iter_mut() {
            let d: f64 = (0..6).map(|c| r[c] * q[c]).sum();
            for c in 0..6 {
                r[c] -= d * q[c];
            }
        }
    }
    chosen
}

/// Solves the inertia-relief static problem `K u = P f`, `R^T M u = 0` for every column of
/// `f` (the exact response of the free, inertia-relieved chassis to the loads `f`).
pub fn inertia_relief_solve(
    k: &Triplets,
    ms: &faer::sparse::SparseColMat<usize, f64>,
    rigid: &Mat<f64>,
    f: &Mat<f64>,
) -> Result<Mat<f64>, AttachmentError> {
    let n = k.n;
    let mut mr = Mat::zeros(n, 6);
    spmm(ms, rigid.as_ref(), mr.as_mut());
    let g = rigid.transpose() * &mr;
    let gl = g.llt(Side::Lower).map_err(|_| AttachmentError::RigidMass)?;
    // P f = f - M R G^-1 R^T f.
    let mut c = rigid.transpose() * f;
    gl.solve_in_place(&mut c);
    let mut rhs = f - &mr * &c;
    // Six supports: their rows and columns replaced by the identity (scaled like K's
    // diagonal for conditioning); the equilibrated load needs no reaction there.
    let supports = determinate_supports(rigid);
    let diag_scale = k
        .entries
        .iter()
        .filter(|e| e.0 == e.1)
        .map(|e| e.2.abs())
        .fold(0.0, f64::max);
    let mut ks = Triplets {
        n,
        entries: k
            .entries
            .iter()
            .copied()
            .filter(|&(i, j, _)| !supports.contains(&i) && !supports.contains(&j))
            .collect(),
    };
    for &s in &supports {
        ks.entries.push((s, s, diag_scale));
        for j in 0..rhs.ncols() {
            rhs[(s, j)] = 0.0;
        }
    }
    let a = ks.to_sparse();
    let symbolic = SymbolicLlt::try_new(a.symbolic(), Side::Lower)
        .map_err(|_| AttachmentError::NotDefinite)?;
    let llt = Llt::try_new_with_symbolic(symbolic, a.as_ref(), Side::Lower)
        .map_err(|_| AttachmentError::NotDefinite)?;
    llt.solve_in_place(&mut rhs);
    // u <- u - R G^-1 R^T M u.
    let mut c = mr.transpose() * &rhs;
    gl.solve_in_place(&mut c);
    Ok(&rhs - rigid * &c)
}

/// The attachment modes: the inertia-relief response to a unit load at each load DOF.
pub fn attachment_modes(
    k: &Triplets,
    ms: &faer::sparse::SparseColMat<usize, f64>,
    rigid: &Mat<f64>,
    dofs: &[usize],
) -> Result<Mat<f64>, AttachmentError> {
    let f = Mat::from_fn(k.n, dofs.len(), |i, j| if i == dofs[j] { 1.0 } else { 0.0 });
    inertia_relief_solve(k, ms, rigid, &f)
}

/// The enriched part of the basis: attachment modes M-orthogonal to `phi`, M-orthonormal,
/// with diagonal modal stiffness. Returns (Ritz values ascending, vectors, dropped count).
pub fn enrich(
    ks: &faer::sparse::SparseColMat<usize, f64>,
    ms: &faer::sparse::SparseColMat<usize, f64>,
    phi: &Mat<f64>,
    psi: &Mat<f64>,
) -> (Vec<f64>, Mat<f64>, usize) {
    let n = psi.nrows();
    let p = psi.ncols();
    let mut mphi = Mat::zeros(n, phi.ncols());
    spmm(ms, phi.as_ref(), mphi.as_mut());
    // Two passes of (project out phi twice, then M-orthonormalize by the Gram matrix's
    // eigen-decomposition, SVQB): one pass leaves an M-orthonormality error of about eps
    // times the Gram matrix's condition number, and its scaling by 1/sqrt(s) amplifies the
    // round-off left along phi; the second pass starts from a well-conditioned set and
    // brings both back to round-off (the redesigned chassis, whose tubes span a wider
    // stiffness range, needs it: 2.5e-9 after one pass, see tests/attachment.rs).
    let mut w = psi.clone();
    for _pass in 0..2 {
        for _ in 0..2 {
            let c = mphi.transpose() * &w;
            w -= phi * &c;
        }
        let cols = w.ncols();
        let mut mw = Mat::zeros(n, cols);
        spmm(ms, w.as_ref(), mw.as_mut());
        let g = w.transpose() * &mw;
        let g = Mat::from_fn(cols, cols, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
        let ge = g
            .self_adjoint_eigen(Side::Lower)
            .expect("symmetric eigendecomposition of a small Gram matrix");
        let smax = (0..cols).map(|i| ge.S()[i]).fold(0.0, f64::max);
        // Directions with M-norm below 1e-10 of the largest (relative eigenvalue 1e-20) are
        // dependent on the others or on the free-free modes: dropped, counted.
        let keep: Vec<usize> = (0..cols).filter(|&i| ge.S()[i] > 1e-20 * smax).collect();
        let scale = Mat::from_fn(cols, keep.len(), |r, c| {
            ge.U()[(r, keep[c])] / ge.S()[keep[c]].sqrt()
        });
        w = &w * &scale;
    }
    let z = w;
    let q = z.ncols();
    let mut kz = Mat::zeros(n, q);
    spmm(ks, z.as_ref(), kz.as_mut());
    let kr = z.transpose() * &kz;
    let kr = Mat::from_fn(q, q, |i, j| 0.5 * (kr[(i, j)] + kr[(j, i)]));
    let e = kr
        .self_adjoint_eigen(Side::Lower)
        .expect("symmetric eigendecomposition of the reduced stiffness");
    let vals: Vec<f64> = (0..q).map(|i| e.S()[i]).collect();
    (vals, &z * e.U(), p - q)
}
