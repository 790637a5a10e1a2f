//! The run fills each sample's signals into reused buffers (`signals::signals_into`, the
//! previous sample's vectors and names): every field must be what a fresh
//! `signals::signals` gives, at every sample of the paper run (with seat points, so that
//! every vector is non-empty); and loads whose names are not the vehicle's get renamed.

mod common;

use flexvd_mbd::{Control, Solver};
use flexvd_vehicle::chassis_loads::chassis_loads_into;
use flexvd_vehicle::run::{RunOptions, run};
use flexvd_vehicle::signals::signals;
use flexvd_vehicle::vehicle::ChassisModel;

#[test]
fn reused_signals_are_the_fresh_ones() {
    let modes = common::modes(4);
    let mut d = common::paper(true);
    d.seat_points = vec!["point_a".into(), "point_b".into()];
    let kind = ChassisModel::Flexible { modes: None };
    let v = common::build(&d, &modes, kind);
    let mut solver = Solver::new(common::build(&d, &modes, kind).model);
    let mut n = 0;
    let mut renamed = 0;
    let (_, err) = run(&v, &mut solver, &RunOptions::from_vehicle(&v), |s, sig| {
        let fresh = signals(&v, s);
        assert_eq!(sig, &fresh, "sample {n}");
        assert!(!sig.chassis_points.is_empty() && sig.chassis_loads.len() == 8);
        if n % 200 == 0 {
            // Loads of another vehicle (other names, one too few) come back right.
            let mut loads = fresh.chassis_loads.clone();
            loads[1].name = "spring_elsewhere".into();
            chassis_loads_into(&v, s, &mut loads);
            assert_eq!(loads, fresh.chassis_loads);
            loads.pop();
            loads[0].name.clear();
            chassis_loads_into(&v, s, &mut loads);
            assert_eq!(loads, fresh.chassis_loads);
            renamed += 1;
        }
        n += 1;
        Control::Continue
    });
    assert!(err.is_none(), "{err:?}");
    assert_eq!((n, renamed), (801, 5));
}
