//! Absolute velocity and acceleration of chassis points (issue 10 part 3), checked three
//! ways: against the engine's own marker kinematics (`J qdot`, `J qddot + conv`, exact
//! partials in every direction of the Euler parameters), against central differences of
//! the sampled positions and velocities, and on a rigid chassis against the rigid-body
//! formula in inertial axes (`a = Rdd + alpha x r + w x (w x r)`, `w = 2 E thd`).

mod common;
use flexvd_mbd::rotation::{e_matrix, rotation_matrix};
use flexvd_mbd::{Control, Solver};
use flexvd_vehicle::chassis_points::PointMotion;
use flexvd_vehicle::run::{RunOptions, run};
use flexvd_vehicle::vehicle::{ChassisModel, VehicleDescription};
use nalgebra::{Vector3, Vector4};

fn desc() -> VehicleDescription {
    let mut d = common::paper(true);
    d.seat_points = vec!["point_a".into(), "point_b".into()];
    // The bump 1 m ahead of the right-front wheel (hit at 0.45 s) to keep the run short.
    if let flexvd_vehicle::road::FeatureDescription::HalfSineBump(b) = &mut d.road.features[0] {
        b.start = -1.0078;
    }
    d.run.t_end = 1.5;
    d.integrator.rtol = 1e-10;
    d.integrator.atol = 1e-12;
    d.output.sample_rate = 2000.0;
    d
}

struct Rec {
    t: Vec<f64>,
    motion: Vec<Vec<PointMotion>>,
    /// Per sample and point: the engine's marker (position, J qd, J qdd + conv).
    engine: Vec<Vec<[Vector3<f64>; 3]>>,
    /// Per sample: the rigid-body formula's (velocity, acceleration) per point.
    rigid: Vec<Vec<[Vector3<f64>; 2]>>,
    /// Per sample and point: the acceleration without the elastic terms (modes dropped).
    no_elastic: Vec<Vec<Vector3<f64>>>,
    /// Per sample: the road piece (between kinks) under each wheel.
    pieces: Vec<Vec<usize>>,
}

fn record(kind: ChassisModel) -> Rec {
    let modes = common::modes(4);
    let d = desc();
    let v = common::build(&d, &modes, kind);
    let mut solver = Solver::new(common::build(&d, &modes, kind).model);
    let mut rec = Rec {
        t: vec![],
        motion: vec![],
        engine: vec![],
        rigid: vec![],
        no_elastic: vec![],
        pieces: vec![],
    };
    let markers = v.deflection_markers;
    let cb = v.chassis;
    let (_, err) = run(&v, &mut solver, &RunOptions::from_vehicle(&v), |s, sig| {
        let data = s.data;
        let body = &s.model.bodies[cb];
        let r = body.range();
        let (q, qd, qdd) = (
            &data.q.as_slice()[r.clone()],
            &data.qdot.as_slice()[r.clone()],
            &data.qddot.as_slice()[r.clone()],
        );
        rec.t.push(s.t);
        rec.pieces.push(
            v.wheels
                .iter()
                .zip(&sig.tires)
                .map(|(w, t)| w.tire_element.kinks.partition_point(|&k| k <= t.centre[0]))
                .collect(),
        );
        rec.motion.push(sig.chassis_points.clone());
        rec.engine.push(
            markers
                .iter()
                .map(|&m| {
                    let ms = &data.markers[m];
                    let j = &ms.jac_pos;
                    let jqd = j * nalgebra::DVector::from_column_slice(qd);
                    let jqdd = j * nalgebra::DVector::from_column_slice(qdd);
                    [
                        ms.position,
                        Vector3::new(jqd[0], jqd[1], jqd[2]),
                        Vector3::new(jqdd[0], jqdd[1], jqdd[2]) + ms.conv_pos,
                    ]
                })
                .collect(),
        );
        let th = Vector4::new(q[3], q[4], q[5], q[6]);
        let thd = Vector4::new(qd[3], qd[4], qd[5], qd[6]);
        let thdd = Vector4::new(qdd[3], qdd[4], qdd[5], qdd[6]);
        let (w, alpha) = (2.0 * e_matrix(&th) * thd, 2.0 * e_matrix(&th) * thdd);
        let a = rotation_matrix(&th);
        rec.rigid.push(
            v.chassis_points
                .iter()
                .map(|p| {
                    let rr = a * p.position;
                    [
                        Vector3::new(qd[0], qd[1], qd[2]) + w.cross(&rr),
                        Vector3::new(qdd[0], qdd[1], qdd[2])
                            + alpha.cross(&rr)
                            + w.cross(&w.cross(&rr)),
                    ]
                })
                .collect(),
        );
        rec.no_elastic.push(
            v.chassis_points
                .iter()
                .map(|p| {
                    let mut rigid = p.clone();
                    rigid.modes.clear();
                    Vector3::from(rigid.motion(q, qd, qdd).acceleration)
                })
                .collect(),
        );
        Control::Continue
    });
    assert!(err.is_none(), "{err:?}");
    rec
}

fn max_norm(v: impl Iterator<Item = Vector3<f64>>) -> f64 {
    v.map(|x| x.amax()).fold(0.0, f64::max)
}

#[test]
fn flexible_chassis_points_match_the_engine_and_finite_differences() {
    let rec = record(ChassisModel::Flexible { modes: None });
    let n = rec.t.len();
    let peak_a = max_norm(
        rec.motion
            .iter()
            .flatten()
            .map(|m| Vector3::from(m.acceleration)),
    );
    let peak_v = max_norm(
        rec.motion
            .iter()
            .flatten()
            .map(|m| Vector3::from(m.velocity)),
    );
    // 1. The engine's marker kinematics at the same nodes (point A, point B).
    let (mut dp, mut dv, mut da): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for (m, e) in rec.motion.iter().zip(&rec.engine) {
        for k in 0..2 {
            dp = dp.max((Vector3::from(m[k].position) - e[k][0]).amax());
            dv = dv.max((Vector3::from(m[k].velocity) - e[k][1]).amax());
            da = da.max((Vector3::from(m[k].acceleration) - e[k][2]).amax());
        }
    }
    // 2. Central differences of the sampled positions and velocities (h = 0.5 ms).
    let h = rec.t[1] - rec.t[0];
    let (mut fv, mut fa): (f64, f64) = (0.0, 0.0);
    let mut worst = (0.0, 0.0);
    let mut skipped = 0;
    for i in 1..n - 1 {
        // A road kink inside the stencil puts a corner in the acceleration (the jerk jumps
        // with the tire force's rate): central differences are O(h) there, not O(h^2).
        if rec.pieces[i - 1] != rec.pieces[i + 1] {
            skipped += 1;
            continue;
        }
        for k in 0..2 {
            let (p0, p1) = (rec.motion[i - 1][k], rec.motion[i + 1][k]);
            let c = rec.motion[i][k];
            let d = |a: [f64; 3], b: [f64; 3]| (Vector3::from(b) - Vector3::from(a)) / (2.0 * h);
            fv = fv.max((d(p0.position, p1.position) - Vector3::from(c.velocity)).amax());
            let e = (d(p0.velocity, p1.velocity) - Vector3::from(c.acceleration)).amax();
            if e > worst.1 {
                worst = (rec.t[i], e);
            }
            fa = fa.max(e);
        }
    }
    // The elastic contribution the formula adds (A(w~w~ + a~) S p + 2 A w~ S pd + A S pdd).
    let elastic = rec
        .motion
        .iter()
        .zip(&rec.no_elastic)
        .flat_map(|(m, r)| (0..2).map(move |k| (Vector3::from(m[k].acceleration) - r[k]).amax()))
        .fold(0.0, f64::max);
    // Body axes are the inertial vectors rotated: same length.
    for m in rec.motion.iter().flatten() {
        let (a, b) = (
            Vector3::from(m.acceleration),
            Vector3::from(m.acceleration_body),
        );
        assert!((a.norm() - b.norm()).abs() < 1e-12 * (1.0 + a.norm()));
    }
    eprintln!(
        "peaks: |v| {peak_v:.3} m/s, |a| {peak_a:.3} m/s^2, elastic part {elastic:.3} m/s^2; \
         vs engine: dr {dp:.2e} m, dv {dv:.2e} m/s, da {da:.2e} m/s^2; \
         vs central differences: dv {fv:.2e} m/s, da {fa:.2e} m/s^2 (largest at t = {:.4} s; {skipped} stencils across a kink skipped)",
        worst.0
    );
    assert!(skipped <= 4, "the bump's 2 kinks, 2 stencils each");
    // Same positions to round-off; velocities and accelerations differ from the engine's
    // exact-partial form only by terms along th (|th| - 1 and th . thd at the projection
    // tolerance, 1e-10): 1e-7 is round-off-level margin against peaks of ~1-10.
    assert!(dp < 1e-12, "position {dp:e}");
    assert!(dv < 1e-7 * peak_v.max(1.0), "velocity {dv:e}");
    assert!(da < 1e-7 * peak_a.max(1.0), "acceleration {da:e}");
    // Central differences: truncation h^2/6 x jerk (~1e3 m/s^3 at the bump: 4e-5) plus
    // the dense output's error (rtol 1e-10) divided by 2h: 1e-3 of the peak bounds both.
    assert!(fv < 1e-3 * peak_v, "velocity vs differences {fv:e}");
    assert!(fa < 1e-3 * peak_a, "acceleration vs differences {fa:e}");
    // The test would see a missing elastic term: it is > 30x the tolerances above.
    assert!(
        elastic > 30.0 * 1e-3 * peak_a,
        "elastic part {elastic:e} too small to test"
    );
}

#[test]
fn rigid_chassis_points_follow_the_rigid_body_formula() {
    let rec = record(ChassisModel::Rigid);
    let (mut dv, mut da, mut peak): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for (m, r) in rec.motion.iter().zip(&rec.rigid) {
        for k in 0..2 {
            dv = dv.max((Vector3::from(m[k].velocity) - r[k][0]).amax());
            da = da.max((Vector3::from(m[k].acceleration) - r[k][1]).amax());
            peak = peak.max(r[k][1].amax());
        }
    }
    eprintln!("rigid chassis: peak |a| {peak:.3} m/s^2; dv {dv:.2e} m/s, da {da:.2e} m/s^2");
    // G (body) and E (inertial) forms of the same rigid-body kinematics: equal to round-off
    // on |th| = 1 (kept to the projection tolerance, 1e-10).
    assert!(peak > 0.1, "the chassis accelerates");
    assert!(
        dv < 1e-8 && da < 1e-8 * peak.max(1.0),
        "dv {dv:e}, da {da:e}"
    );
}

#[test]
fn logged_accelerations_match_differences_of_logged_velocities() {
    use flexvd_vehicle::log::{LogMetadata, McapLog, RunStatus, read_log};
    let modes = common::modes(4);
    let mut d = desc();
    d.run.t_end = 1.0;
    let kind = ChassisModel::Flexible { modes: None };
    let v = common::build(&d, &modes, kind);
    let mut solver = Solver::new(common::build(&d, &modes, kind).model);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("points.mcap");
    let meta = LogMetadata {
        vehicle_file: "test".into(),
        vehicle_text: String::new(),
        modes_path: "memory".into(),
        modes_content_hash: modes.content_hash(),
        ..Default::default()
    };
    let mut log = McapLog::create(&path, &v, &meta).unwrap();
    let (_, err) = run(&v, &mut solver, &RunOptions::from_vehicle(&v), |s, sig| {
        log.write_sample(&v, s, sig).unwrap();
        Control::Continue
    });
    assert!(err.is_none(), "{err:?}");
    log.finish(1.0, RunStatus::Completed, "").unwrap();
    let l = read_log(&path).unwrap();
    let pts = &l.messages["/chassis_points"];
    let forces = &l.messages["/forces"];
    let get = |m: &serde_json::Value, k: usize, f: &str| -> Vector3<f64> {
        let a = m["points"][k][f].as_array().unwrap();
        Vector3::new(
            a[0].as_f64().unwrap(),
            a[1].as_f64().unwrap(),
            a[2].as_f64().unwrap(),
        )
    };
    assert_eq!(pts[0]["points"][1]["name"], "point_b");
    let piece = |i: usize| -> Vec<usize> {
        v.wheels
            .iter()
            .enumerate()
            .map(|(k, w)| {
                let x = forces[i]["tires"][k]["centre"][0].as_f64().unwrap();
                w.tire_element.kinks.partition_point(|&q| q <= x)
            })
            .collect()
    };
    let t = |i: usize| pts[i]["t"].as_f64().unwrap();
    let (mut err, mut peak): (f64, f64) = (0.0, 0.0);
    for i in 1..pts.len() - 1 {
        // As above: no stencil across a road kink.
        if piece(i - 1) != piece(i + 1) {
            continue;
        }
        // Inertial axes (differences of body-axes velocities are not body-axes
        // accelerations: the axes rotate).
        for k in 0..2 {
            let fd = (get(&pts[i + 1], k, "velocity") - get(&pts[i - 1], k, "velocity"))
                / (t(i + 1) - t(i - 1));
            let a = get(&pts[i], k, "acceleration");
            peak = peak.max(a.amax());
            err = err.max((fd - a).amax());
        }
    }
    eprintln!("logged: peak |a| {peak:.3} m/s^2, max |d v / d t - a| {err:.2e} m/s^2");
    // As in the in-memory test: 1e-3 of the peak bounds truncation and dense-output error.
    assert!(err < 1e-3 * peak, "{err:e} vs peak {peak}");
}
