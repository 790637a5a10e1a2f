//! fe-prep's pipeline as a library call: chassis -> (refine) -> assemble -> free-free modes
//! -> invariants -> [`ModesFile`]. The binary only parses options, caches and prints.

use crate::assembly::{Triplets, assemble, rigid_modes};
use crate::chassis::Chassis;
use crate::eigen::{self, AUTO_DENSE_MAX_DOF, Eigen, EigenError, Method, SparseOptions, hz};
use crate::invariants::{invariants, rotational_coupling};
use crate::massprops::mass_properties;
use crate::points::mass_points;
use flexvd_files::{Diagnostics, ModalMatrix, ModesFile, PrepOptions, SolverKind, Units};
use nalgebra::Vector3;
use std::time::Instant;

#[derive(Clone, Debug)]
pub struct PrepSettings {
    pub modes: usize,
    pub refine: usize,
    pub method: Method,
    pub sparse: SparseOptions,
}

impl Default for PrepSettings {
    fn default() -> Self {
        // Four modes, as the paper (Sec. 9).
        PrepSettings {
            modes: 4,
            refine: 1,
            method: Method::Auto,
            sparse: SparseOptions::default(),
        }
    }
}

/// Everything computed, before it is packed into a file (tests and benches look inside).
pub struct Prepared {
    pub chassis: Chassis,
    pub k: Triplets,
    pub m: Triplets,
    pub eigen: Eigen,
    pub file: ModesFile,
}

/// Per mode: the relative residual `|K b - l M b| / |K b|` and the normwise backward error
/// `|K b - l M b| / ((|K| + |l| |M|) |b|)` (infinity-norm bounds for |K|, |M|). On finely
/// refined meshes forming `K b` for a smooth mode cancels terms of order |K| |b|, so the
/// relative residual has an arithmetic floor far above eps while the backward error (the
/// usual measure of an eigensolver) stays near eps.
pub fn eigen_residuals(
    k: &Triplets,
    m: &Triplets,
    ks: &faer::sparse::SparseColMat<usize, f64>,
    ms: &faer::sparse::SparseColMat<usize, f64>,
    e: &Eigen,
) -> (Vec<f64>, Vec<f64>) {
    let n = k.n;
    let nm = e.lambdas.len();
    let norm_inf = |t: &Triplets| {
        let mut rows = vec![0.0f64; t.n];
        for &(i, _, v) in &t.entries {
            rows[i] += v.abs();
        }
        rows.into_iter().fold(0.0, f64::max)
    };
    let (kn, mn) = (norm_inf(k), norm_inf(m));
    let mut kx = faer::Mat::zeros(n, nm);
    let mut mx = faer::Mat::zeros(n, nm);
    eigen::spmm(ks, e.vectors.as_ref(), kx.as_mut());
    eigen::spmm(ms, e.vectors.as_ref(), mx.as_mut());
    (0..nm)
        .map(|a| {
            let (mut num, mut den, mut xx) = (0.0f64, 0.0f64, 0.0f64);
            for i in 0..n {
                let r = kx[(i, a)] - e.lambdas[a] * mx[(i, a)];
                num += r * r;
                den += kx[(i, a)] * kx[(i, a)];
                xx += e.vectors[(i, a)] * e.vectors[(i, a)];
            }
            (
                (num / den).sqrt(),
                num.sqrt() / ((kn + e.lambdas[a].abs() * mn) * xx.sqrt()),
            )
        })
        .unzip()
}

pub fn prepare(input: &Chassis, settings: &PrepSettings) -> Result<Prepared, EigenError> {
    let t0 = Instant::now();
    let chassis = input.refined(settings.refine);
    let mesh = &chassis.mesh;
    let (k, m) = assemble(mesh);
    let props = mass_properties(mesh);
    let origin = Vector3::from(props.center_of_mass);
    let t_asm = t0.elapsed().as_secs_f64() * 1e3;

    let t1 = Instant::now();
    let sparse = match settings.method {
        Method::Dense => false,
        Method::Sparse => true,
        Method::Auto => mesh.dof() > AUTO_DENSE_MAX_DOF,
    };
    let rigid = rigid_modes(mesh, origin);
    let (ks, ms) = (k.to_sparse(), m.to_sparse());
    let eig = if sparse {
        eigen::sparse_with(&k, &m, &ks, &ms, &rigid, settings.modes, settings.sparse)?
    } else {
        eigen::dense(&k, &m, &rigid, settings.modes)?
    };
    let t_eig = t1.elapsed().as_secs_f64() * 1e3;

    let t2 = Instant::now();
    let points = mass_points(mesh, origin);
    let inv = invariants(&points, &eig.vectors);
    let t_inv = t2.elapsed().as_secs_f64() * 1e3;

    let nm = settings.modes;
    let sqrt_m = inv.mass.sqrt();
    let mean_t = inv
        .s
        .iter()
        .map(|s| Vector3::from(*s).norm() / sqrt_m)
        .fold(0.0, f64::max);
    let jmax = crate::invariants::inertia_from_invariants(&inv)
        .symmetric_eigenvalues()
        .max();
    let mean_r = (0..nm)
        .map(|a| rotational_coupling(&inv, a).norm() / jmax.sqrt())
        .fold(0.0, f64::max);
    let mff = crate::invariants::modal_mass(&inv);
    let mut ortho = 0.0f64;
    for a in 0..nm {
        for b in 0..nm {
            ortho = ortho.max((mff[(a, b)] - if a == b { 1.0 } else { 0.0 }).abs());
        }
    }
    let (residuals, backward) = eigen_residuals(&k, &m, &ks, &ms, &eig);
    let total = t0.elapsed().as_secs_f64() * 1e3;

    let b = &eig.vectors;
    let file = ModesFile {
        producer: format!("fe-prep {}", env!("CARGO_PKG_VERSION")),
        input_name: input.name.clone(),
        input_hash: input.canonical_hash(),
        options: PrepOptions {
            modes: nm,
            refine: settings.refine.max(1),
        },
        units: Units::default(),
        mesh: mesh.clone(),
        body_origin: props.center_of_mass,
        frequencies_hz: eig.lambdas.iter().map(|&l| hz(l)).collect(),
        modal_matrix: ModalMatrix {
            rows: b.nrows(),
            cols: b.ncols(),
            data: (0..b.ncols())
                .flat_map(|c| (0..b.nrows()).map(move |r| b[(r, c)]))
                .collect(),
        },
        invariants: inv,
        mass_properties: props,
        diagnostics: Diagnostics {
            solver: if eig.sparse {
                SolverKind::Sparse
            } else {
                SolverKind::Dense
            },
            rigid_residual_hz: eig.rigid_lambdas.iter().map(|&l| hz(l)).collect(),
            mean_axis_translation: mean_t,
            mean_axis_rotation: mean_r,
            orthonormality_error: ortho,
            eigen_residuals: residuals,
            eigen_backward_errors: backward,
            timings_ms: vec![
                ("assembly".into(), t_asm),
                ("eigen".into(), t_eig),
                ("eigen:factorization".into(), eig.factor_ms),
                ("eigen:solves".into(), eig.solve_ms),
                ("eigen:iterations".into(), eig.iterations as f64),
                ("invariants".into(), t_inv),
                ("total".into(), total),
            ],
        },
    };
    Ok(Prepared {
        chassis,
        k,
        m,
        eigen: eig,
        file,
    })
}
