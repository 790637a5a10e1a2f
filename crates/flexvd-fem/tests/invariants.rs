//! The invariants against the FE matrices and against closed-form mass properties.

mod common;
use flexvd_fem::assembly::assemble;
use flexvd_fem::invariants::{inertia_from_invariants, mat3, modal_mass, rotational_coupling};
use flexvd_fem::{Chassis, Method, PrepSettings, prepare};
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

fn bt_m_b(p: &flexvd_fem::Prepared) -> faer::Mat<f64> {
    let md = p.m.to_dense();
    p.eigen.vectors.transpose() * &md * &p.eigen.vectors
}

fn check_invariants(p: &flexvd_fem::Prepared) {
    let inv = &p.file.invariants;
    let mp = &p.file.mass_properties;
    // M_ff = tr(X_ab) from the quadrature equals B^T M B from the assembled consistent mass
    // (both exact; 1e-12 is round-off over ~1e3 summed terms).
    let mff = modal_mass(inv);
    let bmb = bt_m_b(p);
    let nm = mff.nrows();
    for a in 0..nm {
        for b in 0..nm {
            assert!(
                (mff[(a, b)] - bmb[(a, b)]).abs() < 1e-12,
                "M_ff[{a},{b}] {} vs {}",
                mff[(a, b)],
                bmb[(a, b)]
            );
        }
    }
    // Mass, centre of mass and inertia: quadrature sums vs the closed-form rod sums.
    assert!(
        (inv.mass / mp.mass - 1.0).abs() < 1e-13,
        "{} vs {}",
        inv.mass,
        mp.mass
    );
    let s0 = Vector3::from(inv.s0);
    assert!(
        s0.norm() < 1e-12 * mp.mass,
        "origin not at the centre of mass: s0 = {s0}"
    );
    let j = inertia_from_invariants(inv);
    let jm = Matrix3::from_fn(|r, c| mp.inertia_cm[r][c]);
    assert!(
        (j - jm).abs().max() < 1e-11 * jm.abs().max(),
        "inertia\n{j}\nvs\n{jm}"
    );
    // Mean-axis conditions: round-off level for exact free-free modes.
    for a in 0..nm {
        assert!(
            Vector3::from(inv.s[a]).norm() < 1e-10 * inv.mass.sqrt(),
            "s_{a} = {:?}",
            inv.s[a]
        );
        assert!(
            rotational_coupling(inv, a).norm() < 1e-10 * jm.norm().sqrt(),
            "rot coupling {a}"
        );
    }
}

#[test]
fn invariants_of_the_dune_buggy_match_fe_matrices_and_mass_properties() {
    let p = prepare(
        &Chassis::dune_buggy(),
        &PrepSettings {
            modes: 6,
            ..Default::default()
        },
    )
    .unwrap();
    check_invariants(&p);
}

#[test]
fn invariants_with_rotary_inertia_point_masses_match_fe_matrices() {
    // A frame with a lump carrying rotary inertia: the satellite points must reproduce
    // both the FE mass matrix (J at the rotational DOFs) and the lump's inertia tensor.
    let extra = "point_masses = [ { name = \"lump\", node = 3, mass = 2.0, inertia = [0.01, 0.02, 0.025] }, { name = \"pure\", node = 9, mass = 0.5 } ]\n";
    let toml = common::beam_toml(10, extra)
        .replace("torsion = 1e-5", "torsion = 1e-9")
        .replace("iy = 1e-9", "iy = 2e-9");
    let ch = Chassis::from_toml_str(&toml, Path::new("lump.toml")).unwrap();
    let p = prepare(
        &ch,
        &PrepSettings {
            modes: 8,
            method: Method::Dense,
            ..Default::default()
        },
    )
    .unwrap();
    check_invariants(&p);
    // And the X_ab block itself against B^T M_i,j B built from the assembled mass: for a
    // direction pair (i, i) the trace part is covered above; here the full 3x3 for a = b = 0
    // must be symmetric positive semi-definite.
    let x = mat3(&p.file.invariants.xab[0]);
    assert!((x - x.transpose()).abs().max() < 1e-14);
    assert!(x.symmetric_eigenvalues().min() > -1e-14);
}

#[test]
fn brute_force_moment_sums_match_x_a0_and_x_ab() {
    // Independent sum over the nodes' lumped view is not exact; instead check bilinearity:
    // X_ab from the quadrature points equals sum_p w S_a S_b^T computed here point by point.
    let p = prepare(
        &Chassis::dune_buggy(),
        &PrepSettings {
            modes: 3,
            ..Default::default()
        },
    )
    .unwrap();
    let origin = Vector3::from(p.file.body_origin);
    let pts = flexvd_fem::points::mass_points(&p.chassis.mesh, origin);
    let b = &p.eigen.vectors;
    let field = |pt: &flexvd_fem::points::MassPoint, a: usize| -> Vector3<f64> {
        let q = nalgebra::SVector::<f64, 12>::from_fn(|k, _| b[(pt.dofs[k], a)]);
        pt.n * q
    };
    let mut x01 = Matrix3::zeros();
    let mut x10 = Matrix3::zeros();
    for pt in &pts {
        x01 += pt.w * field(pt, 0) * field(pt, 1).transpose();
        x10 += pt.w * field(pt, 1) * pt.x.transpose();
    }
    let inv = &p.file.invariants;
    assert!((x01 - mat3(&inv.xab[1])).abs().max() < 1e-12);
    assert!((x10 - mat3(&inv.xa0[1])).abs().max() < 1e-12);
    // Sanity of the mesh view: the assembled mass matrix's rigid-translation quadratic form
    // equals the total mass (catches a lost point mass or element in assembly).
    let (_, m) = assemble(&p.chassis.mesh);
    let md = m.to_dense();
    let n = md.nrows();
    let t = faer::Mat::from_fn(n, 1, |i, _| if i % 6 == 1 { 1.0 } else { 0.0 });
    let mt = t.transpose() * &md * &t;
    assert!((mt[(0, 0)] / 989.0 - 1.0).abs() < 0.005);
}
