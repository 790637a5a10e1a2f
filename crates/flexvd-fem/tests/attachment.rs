//! The enriched basis (issue 11): free-free modes plus inertia-relief attachment modes at
//! the dune buggy's joint and spring nodes. Orthonormal, diagonal modal stiffness, the
//! free-free modes untouched, mean-axis conditions kept, and static loads at the load nodes
//! reproduced exactly (the free-free basis alone does not).

use faer::Mat;
use flexvd_fem::assembly::rigid_modes;
use flexvd_fem::attachment::{inertia_relief_solve, load_dofs};
use flexvd_fem::{Chassis, PrepSettings, prepare};
use flexvd_files::ModeKind;
use nalgebra::Vector3;

pub fn load_sets() -> Vec<String> {
    [
        "pivot_front_left",
        "pivot_front_right",
        "pivot_rear_left",
        "pivot_rear_right",
        "spring_front_left",
        "spring_front_right",
        "spring_rear_left",
        "spring_rear_right",
    ]
    .map(String::from)
    .to_vec()
}

/// Modal static response with inertia relief: u = B diag(1/w^2) B^T f.
fn modal_static(b: &Mat<f64>, lambdas: &[f64], f: &Mat<f64>) -> Mat<f64> {
    let mut p = b.transpose() * f;
    for a in 0..p.nrows() {
        for j in 0..p.ncols() {
            p[(a, j)] /= lambdas[a];
        }
    }
    b * &p
}

fn rel_err(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    (a - b).norm_l2() / b.norm_l2()
}

#[test]
fn enriched_basis_is_orthonormal_diagonal_and_keeps_the_free_free_modes() {
    // The embedded chassis (issue 15): tubes from 25 mm x 1.6 mm to 107 x 60 x 5.6 mm boxes
    // make the attachment modes' Gram matrix worse conditioned; one SVQB pass left
    // B^T M B - I at 2.5e-9, the two-pass orthonormalization brings it under 1e-9 again.
    enriched_basis_checks(Chassis::dune_buggy());
    // And the thin-tube reconstruction kept for comparison.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/dune-buggy-chassis-thin.toml");
    enriched_basis_checks(Chassis::from_file(&root).unwrap());
}

fn enriched_basis_checks(ch: Chassis) {
    let free = prepare(&ch, &PrepSettings::default()).unwrap();
    let att = prepare(
        &ch,
        &PrepSettings {
            attachment_sets: load_sets(),
            ..Default::default()
        },
    )
    .unwrap();
    let f = &att.file;
    // 8 nodes x 6 DOF.
    assert_eq!(f.frequencies_hz.len(), 4 + 48);
    assert_eq!(f.basis.kinds[..4], [ModeKind::FreeFree; 4]);
    assert!(
        f.basis.kinds[4..]
            .iter()
            .all(|k| *k == ModeKind::Attachment)
    );
    for a in 0..4 {
        assert_eq!(f.frequencies_hz[a], free.file.frequencies_hz[a]);
    }
    // Ascending, all above the free-free modes (interlacing: the attachment part is
    // M-orthogonal to the kept modes).
    assert!(f.frequencies_hz.windows(2).all(|w| w[0] <= w[1]));
    // B^T M B = I and B^T K B = diag to round-off (relative 1e-9 of the largest entry).
    let (kd, md) = (att.k.to_dense(), att.m.to_dense());
    let b = &att.basis;
    let mb = b.transpose() * &md * b;
    let kb = b.transpose() * &kd * b;
    let kmax = (0..b.ncols()).map(|i| kb[(i, i)]).fold(0.0, f64::max);
    for i in 0..b.ncols() {
        for j in 0..b.ncols() {
            let want = if i == j { 1.0 } else { 0.0 };
            assert!(
                (mb[(i, j)] - want).abs() < 1e-9,
                "M[{i},{j}] = {}",
                mb[(i, j)]
            );
            if i != j {
                assert!(
                    kb[(i, j)].abs() < 1e-9 * kmax,
                    "K[{i},{j}] = {}",
                    kb[(i, j)]
                );
            }
        }
    }
    // Mean-axis conditions still hold (the attachment modes are M-orthogonal to R).
    assert!(f.diagnostics.mean_axis_translation < 1e-9);
    assert!(f.diagnostics.mean_axis_rotation < 1e-9);
}

#[test]
fn static_loads_at_the_load_nodes_are_exact_only_with_attachment_modes() {
    let ch = Chassis::dune_buggy();
    let att = prepare(
        &ch,
        &PrepSettings {
            attachment_sets: load_sets(),
            ..Default::default()
        },
    )
    .unwrap();
    let mesh = &att.chassis.mesh;
    let dofs = load_dofs(mesh, &load_sets()).unwrap();
    // Arbitrary deterministic loads on the load DOFs (any loads: inertia relief
    // equilibrates them).
    let f = Mat::from_fn(mesh.dof(), 3, |i, j| {
        dofs.iter()
            .position(|&d| d == i)
            .map_or(0.0, |p| ((p * 7 + j * 13) % 11) as f64 - 5.0)
    });
    let origin = Vector3::from(att.file.body_origin);
    let rigid = rigid_modes(mesh, origin);
    let exact = inertia_relief_solve(&att.k, &att.m.to_sparse(), &rigid, &f).unwrap();
    let lambdas: Vec<f64> = att
        .file
        .frequencies_hz
        .iter()
        .map(|h| (2.0 * std::f64::consts::PI * h).powi(2))
        .collect();
    let enriched = modal_static(&att.basis, &lambdas, &f);
    let e_enriched = rel_err(&enriched, &exact);
    let four = modal_static(&att.basis.subcols(0, 4).to_owned(), &lambdas[..4], &f);
    let e_four = rel_err(&four, &exact);
    eprintln!("static displacement error: 4 free-free {e_four:.3e}, + attachment {e_enriched:.3e}");
    // Enriched: the exact response lies in the basis; 1e-8 covers the solves' round-off.
    assert!(e_enriched < 1e-8);
    // Free-free only: truncation error of a large fraction.
    assert!(e_four > 0.1);
}

#[test]
fn unknown_load_set_is_a_clear_error() {
    let r = prepare(
        &Chassis::dune_buggy(),
        &PrepSettings {
            attachment_sets: vec!["pivot_front_middle".into()],
            ..Default::default()
        },
    );
    let msg = r.err().unwrap().to_string();
    assert!(
        msg.contains("pivot_front_middle") && msg.contains("pivot_front_left"),
        "{msg}"
    );
}
