//! The log's per-sample messages are written by hand (`flexvd_vehicle::log::SampleRecord`,
//! through `SampleEncoder`, with serde_json's own number formatters); they must be the very
//! bytes the former `serde_json::Value` trees (`json!`, kept below as the reference) gave,
//! for every sample of the paper run (with two seat points) and for non-finite,
//! signed-zero, subnormal and extreme values, so that readers (the log reader, vpost,
//! Foxglove's JSON schemas) see exactly what they saw before.

mod common;
use flexvd_files::log::Channel;
use flexvd_mbd::{Control, Sample, Solver};
use flexvd_vehicle::log::{SAMPLE_CHANNELS, SampleEncoder};
use flexvd_vehicle::run::{RunOptions, run};
use flexvd_vehicle::signals::Signals;
use flexvd_vehicle::vehicle::{ChassisModel, Vehicle};
use serde_json::{Value, json};

/// The messages as `McapLog::write_sample` built them before (commit 7b8e38f).
fn legacy(v: &Vehicle, s: &Sample, sig: &Signals) -> Vec<(Channel, Vec<u8>)> {
    let d = s.data;
    let t = s.t;
    let mut out = vec![];
    let mut w = |c: Channel, m: Value| out.push((c, serde_json::to_vec(&m).unwrap()));
    w(
        Channel::State,
        json!({"t": t, "q": d.q.as_slice(), "qdot": d.qdot.as_slice(), "lambda": d.lambda.as_slice()}),
    );
    let cb = &v.model.bodies[v.chassis];
    let q = &d.q.as_slice()[cb.range()];
    let qd = &d.qdot.as_slice()[cb.range()];
    w(
        Channel::Chassis,
        json!({"t": t, "com": sig.chassis_com, "R": &q[..3], "th": &q[3..7], "p": &q[7..],
                "pdot": &qd[7..], "ab_deflection": sig.ab_deflection}),
    );
    let springs: Vec<Value> = v
        .wheels
        .iter()
        .zip(&sig.springs)
        .map(|(w, s)| json!({"name": v.model.forces[w.spring].name(), "tension": s.tension, "length": s.length, "rate": s.rate}))
        .collect();
    let tires: Vec<Value> = v
        .wheels
        .iter()
        .zip(&sig.tires)
        .map(|(w, s)| json!({"name": v.model.forces[w.tire].name(), "force": s.force, "penetration": s.penetration,
                             "road_height": s.road_height, "centre": s.centre}))
        .collect();
    w(
        Channel::Forces,
        json!({"t": t, "springs": springs, "tires": tires}),
    );
    let e = &sig.energy;
    w(
        Channel::Energy,
        json!({"t": t, "kinetic": e.kinetic, "gravity": e.gravity, "springs": e.springs, "tires": e.tires,
                "strain": e.strain, "total": e.total, "dissipation_rate": e.dissipation_rate}),
    );
    w(
        Channel::Diagnostics,
        json!({"t": t, "position_residual": sig.position_residual, "velocity_residual": sig.velocity_residual,
                "normalization_residual": sig.normalization_residual, "step_size": sig.step_size, "order": sig.order}),
    );
    let points: Vec<Value> = v
        .chassis_points
        .iter()
        .zip(&sig.chassis_points)
        .map(|(p, m)| {
            json!({"name": p.name, "node": p.node, "position": m.position, "velocity": m.velocity,
                             "acceleration": m.acceleration, "velocity_body": m.velocity_body,
                             "acceleration_body": m.acceleration_body})
        })
        .collect();
    w(Channel::ChassisPoints, json!({"t": t, "points": points}));
    let loads: Vec<Value> = sig
        .chassis_loads
        .iter()
        .map(|l| json!({"name": l.name, "node": l.node, "force": l.force, "moment": l.moment}))
        .collect();
    w(Channel::ChassisLoads, json!({"t": t, "loads": loads}));
    out
}

fn check(enc: &mut SampleEncoder, v: &Vehicle, s: &Sample, sig: &Signals) {
    enc.encode(v, s, sig).unwrap();
    let old = legacy(v, s, sig);
    let new: Vec<(Channel, &[u8])> = enc.messages().collect();
    assert_eq!(new.len(), old.len());
    for ((c_new, b_new), (c_old, b_old)) in new.iter().zip(&old) {
        assert_eq!(c_new, c_old);
        assert!(
            *b_new == b_old.as_slice(),
            "{:?} at t = {}:\nnew {}\nold {}",
            c_new,
            s.t,
            String::from_utf8_lossy(b_new),
            String::from_utf8_lossy(b_old)
        );
    }
}

#[test]
fn the_hand_written_encoding_gives_the_former_json_bytes() {
    let modes = common::modes(4);
    let mut d = common::paper(true);
    // Two chassis points, so that /chassis_points carries objects too.
    d.seat_points = vec!["point_a".into(), "point_b".into()];
    let kind = ChassisModel::Flexible { modes: None };
    let v = common::build(&d, &modes, kind);
    assert!(!v.chassis_points.is_empty() && !v.wheels.is_empty());
    let mut solver = Solver::new(common::build(&d, &modes, kind).model);
    let mut enc = SampleEncoder::default();
    let mut n = 0;
    let (_, err) = run(&v, &mut solver, &RunOptions::from_vehicle(&v), |s, sig| {
        check(&mut enc, &v, s, sig);
        if n % 100 == 0 {
            // Values a JSON number cannot hold (null either way), signed zeros, extremes.
            let mut odd = sig.clone();
            odd.energy.kinetic = f64::NAN;
            odd.energy.total = f64::INFINITY;
            odd.ab_deflection = -0.0;
            odd.chassis_com[1] = f64::NEG_INFINITY;
            odd.springs[0].rate = f64::MIN_POSITIVE / 4.0;
            odd.tires[0].centre[2] = 1e300;
            odd.position_residual = 5e-324;
            odd.order = usize::MAX;
            check(&mut enc, &v, s, &odd);
        }
        n += 1;
        Control::Continue
    });
    assert!(err.is_none(), "{err:?}");
    assert_eq!(n, 801);
    assert_eq!(SAMPLE_CHANNELS.len(), 7);
}
