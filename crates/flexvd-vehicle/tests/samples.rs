//! Output samples (issue 14): a sample is the Adams interpolant at the sample time, projected
//! (one evaluation of the joints when it already meets the tolerance, as it mostly does
//! between two projected step ends) and then evaluated by `forward`, which reuses the
//! projection's joint stage. Checked here on the 4 s paper run against a direct evaluation
//! of each sampled state from scratch (a fresh `Data`, every stage recomputed): the
//! accelerations, multipliers, force values and marker points must be the same bit for bit
//! (tolerance 0: the same arithmetic on the same state, only not repeated; a stale joint
//! stage would show here as a difference of the size of the state change), and the
//! interpolated states accepted without correction must lie within the projection
//! tolerance, which is what the samples' residuals then are.

mod common;
use flexvd_mbd::data::Data;
use flexvd_mbd::dynamics::{forward, residuals};
use flexvd_mbd::settings::DriftControl;
use flexvd_mbd::{Control, Solver};
use flexvd_vehicle::run::{RunOptions, run};
use flexvd_vehicle::vehicle::ChassisModel;

#[test]
fn samples_equal_a_direct_evaluation_of_their_state() {
    let modes = common::modes(4);
    let d = common::paper(true);
    let kind = ChassisModel::Flexible { modes: None };
    let v = common::build(&d, &modes, kind);
    let mut solver = Solver::new(common::build(&d, &modes, kind).model);
    let DriftControl::Projection { tolerance, .. } = v.model.settings.integrator.drift else {
        panic!("the paper run projects");
    };
    let mut direct = Data::new(&v.model);
    let bits = |a: &[f64]| a.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let (mut n, mut worst_sample): (usize, f64) = (0, 0.0);
    let (summary, err) = run(&v, &mut solver, &RunOptions::from_vehicle(&v), |s, _| {
        direct.t = s.t;
        direct.q.copy_from(&s.data.q);
        direct.qdot.copy_from(&s.data.qdot);
        forward(&v.model, &mut direct, None).unwrap();
        assert_eq!(
            bits(direct.qddot.as_slice()),
            bits(s.data.qddot.as_slice()),
            "qddot at t = {}",
            s.t
        );
        assert_eq!(
            bits(direct.lambda.as_slice()),
            bits(s.data.lambda.as_slice()),
            "lambda at t = {}",
            s.t
        );
        assert_eq!(
            bits(&direct.force_values),
            bits(&s.data.force_values),
            "forces at t = {}",
            s.t
        );
        for (k, (a, b)) in direct.markers.iter().zip(&s.data.markers).enumerate() {
            assert_eq!(
                bits(a.position.as_slice()),
                bits(b.position.as_slice()),
                "marker {k} at t = {}",
                s.t
            );
            assert_eq!(
                bits(a.velocity.as_slice()),
                bits(b.velocity.as_slice()),
                "marker {k} at t = {}",
                s.t
            );
        }
        for (a, b) in direct.joints.iter().zip(&s.data.joints) {
            assert_eq!(bits(&a.phi), bits(&b.phi));
            assert_eq!(bits(&a.phi_dot), bits(&b.phi_dot));
        }
        let r = residuals(&v.model, &direct);
        worst_sample = worst_sample.max(r.position).max(r.velocity);
        n += 1;
        Control::Continue
    });
    assert!(err.is_none(), "{err:?}");
    let st = &summary.stats;
    eprintln!(
        "{n} samples, {} accepted as interpolated (largest accepted residual {:.2e}); largest sample residual {:.2e}; {} steps",
        st.samples_within_tolerance, st.max_accepted_sample_residual, worst_sample, st.steps
    );
    assert_eq!(n, 801);
    // Most interpolated states meet the tolerance (else the shortcut buys nothing), and
    // what is accepted uncorrected is within it.
    assert!(
        st.samples_within_tolerance > n / 2,
        "{} of {n}",
        st.samples_within_tolerance
    );
    assert!(st.max_accepted_sample_residual <= tolerance);
    assert!(worst_sample <= tolerance, "{worst_sample:e}");
}
