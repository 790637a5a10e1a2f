//! The scene against vpost's own drawing of the same run, and the copy against its input.
//! Positions are compared in world coordinates: ours composed through the frame tree
//! (quaternions), vpost's from `Scene::build` (rotation matrices of docs/theory.md sec. 1),
//! mapped into Foxglove's Z-up by the root transform.

mod common;

use common::{EPOCH, MAGNIFICATION, fixture, messages};
use flexvd_foxglove::entities::{SceneBuilder, chassis_points};
use flexvd_foxglove::frames::{SamplePoses, model_in_world};
use flexvd_foxglove::{Epoch, FoxgloveError, SceneOptions, write_scene_log};
use flexvd_post::colormap::viridis;
use flexvd_post::run_log::RunLog;
use flexvd_post::scene::{FrameModel, FrameState, SPRING_RGB, Scene};
use nalgebra::{Isometry3, Point3};
use std::collections::BTreeMap;

/// Positions of a few metres through two rotations and a translation: rounding is ~1e-15
/// m; 1e-12 m leaves room for the quaternion normalization and nothing else.
const POS_TOL: f64 = 1e-12;

fn world_of(tree: &[(&str, String, Isometry3<f64>)], frame: &str) -> Isometry3<f64> {
    let (parent, _, pose) = tree.iter().find(|(_, c, _)| c == frame).unwrap();
    if *parent == "world" {
        *pose
    } else {
        world_of(tree, parent) * pose
    }
}

fn samples(log: &RunLog) -> Vec<usize> {
    let n = log.t.len();
    vec![0, n / 3, n / 2, n - 1]
}

#[test]
fn chassis_through_the_frame_tree_is_vpost_s_chassis_at_true_and_magnified_scale() {
    let f = fixture();
    for i in samples(&f.log) {
        let poses = SamplePoses::of_sample(&f.log, &f.model, i);
        let tree = poses.tree(&f.model);
        let chassis = world_of(&tree, "chassis");
        let st = FrameState::at(&f.log, &f.model, f.log.t[i]).unwrap();
        for k in [1.0, MAGNIFICATION] {
            let (pts, _) = chassis_points(&f.model, &f.log.chassis.p[i], k);
            let reference = Scene::build(&f.model, &st, k);
            assert_eq!(pts.len(), reference.deformed.len());
            for (ours, theirs) in pts.iter().zip(&reference.deformed) {
                let a = chassis * Point3::from(*ours);
                let b = model_in_world() * Point3::from(*theirs);
                assert!((a - b).norm() < POS_TOL, "sample {i}, k {k}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn wheels_and_springs_through_the_frame_tree_are_vpost_s() {
    let f = fixture();
    let builder = SceneBuilder::new(&f.log, &f.model, 1.0);
    for i in samples(&f.log) {
        let poses = SamplePoses::of_sample(&f.log, &f.model, i);
        let tree = poses.tree(&f.model);
        let st = FrameState::at(&f.log, &f.model, f.log.t[i]).unwrap();
        let reference = Scene::build(&f.model, &st, 1.0);
        let springs: Vec<_> = reference
            .strokes
            .iter()
            .filter(|s| s.rgb == SPRING_RGB)
            .collect();
        let scene = builder.sample(i, Default::default());
        let chassis = world_of(&tree, "chassis");
        for (j, g) in f.model.wheels.iter().enumerate() {
            let wheel = world_of(&tree, &format!("wheel/{}", g.name));
            let centre = wheel * Point3::origin();
            let expect = model_in_world() * Point3::from(st.wheels[j].0);
            assert!((centre - expect).norm() < POS_TOL, "{}: centre", g.name);
            let e = scene
                .suspension
                .entities
                .iter()
                .find(|e| e.id == format!("spring/{}", g.name))
                .unwrap();
            let pts = &e.lines[0].points;
            for (ours, theirs) in [
                (&pts[0], springs[j].points[0]),
                (pts.last().unwrap(), *springs[j].points.last().unwrap()),
            ] {
                let a = chassis * Point3::new(ours.x, ours.y, ours.z);
                let b = model_in_world() * Point3::from(theirs);
                assert!(
                    (a - b).norm() < POS_TOL,
                    "{}: spring end {a} vs {b}",
                    g.name
                );
            }
        }
    }
}

#[test]
fn colour_scale_top_is_the_run_maximum_of_the_true_deformation() {
    let f = fixture();
    let builder = SceneBuilder::new(&f.log, &f.model, MAGNIFICATION);
    let (mut best, mut at) = (0.0f64, (0, 0));
    for i in 0..f.log.t.len() {
        let (_, mag) = chassis_points(&f.model, &f.log.chassis.p[i], 1.0);
        for (j, m) in mag.iter().enumerate() {
            if *m > best {
                (best, at) = (*m, (i, j));
            }
        }
    }
    // The bump's twist deforms the chassis by millimetres (common::fixture).
    assert!(best > 1e-4, "largest deformation {best} m");
    assert_eq!(best, f.model.max_deformation);
    let top = viridis(1.0);
    let scene = builder.sample(at.0, Default::default());
    let per = f.model.curves.segments + 1;
    for update in [&scene.chassis, scene.magnified.as_ref().unwrap()] {
        let c = &update.entities[0].lines[at.1 / per].colors[at.1 % per];
        let got = [c.r, c.g, c.b].map(|x| (x * 255.0).round() as u8);
        assert_eq!(got, top);
    }
}

#[test]
fn copy_keeps_every_record_of_the_log_and_shifts_its_times_by_the_epoch() {
    let f = fixture();
    let epoch = Epoch::parse(EPOCH).unwrap().unix_ns();
    let input = messages(&f.log_path);
    let copied: Vec<_> = messages(&f.scene_path)
        .into_iter()
        .filter(|m| !m.schema.starts_with("foxglove."))
        .collect();
    assert_eq!(input.len(), copied.len());
    assert_eq!(f.summary.copied_messages, input.len());
    let key = |m: &common::Raw| (m.topic.clone(), m.log_time);
    let mut by: BTreeMap<_, Vec<_>> = BTreeMap::new();
    for m in &copied {
        by.entry(key(m)).or_default().push(m);
    }
    for m in &input {
        let shifted = (m.topic.clone(), m.log_time + epoch);
        let c = by
            .get(&shifted)
            .unwrap_or_else(|| panic!("{} @{} not copied", m.topic, m.log_time));
        assert!(c.iter().any(|c| c.data == m.data
            && c.schema == m.schema
            && c.schema_data == m.schema_data
            && c.publish_time == m.publish_time + epoch));
    }
    let a = flexvd_vehicle::log::read_log(&f.log_path).unwrap();
    let b = flexvd_vehicle::log::read_log(&f.scene_path).unwrap();
    for (name, rec) in &a.metadata {
        assert_eq!(b.metadata.get(name), Some(rec), "metadata {name}");
    }
    let fx = &b.metadata["foxglove"];
    for (k, v) in fx {
        serde_json::from_str::<serde_json::Value>(v)
            .unwrap_or_else(|e| panic!("foxglove.{k} = {v}: {e}"));
    }
    assert_eq!(fx["epoch"], format!("\"{EPOCH}\""));
    assert_eq!(fx["magnification"], "50.0");
    // The copy is still a vdyn log: vpost reads it with the same samples.
    let again = RunLog::read(&f.scene_path, false).unwrap();
    assert_eq!(again.t, f.log.t);
    assert!(!b.truncated);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&f.scene_path)
            .unwrap()
            .permissions()
            .mode();
        assert_eq!(
            mode & 0o777,
            0o644,
            "an ordinary file, not the temporary's 0600"
        );
    }
}

#[test]
fn refuses_to_write_over_its_input_and_rejects_bad_magnifications() {
    let f = fixture();
    let before = std::fs::read(&f.log_path).unwrap();
    let opts = |k| SceneOptions {
        epoch: Epoch::parse(EPOCH).unwrap(),
        magnification: k,
    };
    let e = write_scene_log(&f.log_path, &f.log, &f.model, &f.log_path, &opts(1.0)).unwrap_err();
    assert!(matches!(e, FoxgloveError::OutputIsInput { .. }), "{e}");
    assert_eq!(std::fs::read(&f.log_path).unwrap(), before);
    let out = f.dir.join("never.mcap");
    for k in [f64::NAN, -1.0, f64::INFINITY] {
        let e = write_scene_log(&f.log_path, &f.log, &f.model, &out, &opts(k)).unwrap_err();
        assert!(e.to_string().contains("magnification"), "{e}");
    }
    assert!(!out.exists());
}

#[test]
fn a_killed_run_s_log_converts_up_to_its_last_complete_sample() {
    let f = fixture();
    let bytes = std::fs::read(&f.log_path).unwrap();
    let cut = f.dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let log = RunLog::read(&cut, true).unwrap();
    assert!(log.truncated && !log.t.is_empty() && log.t.len() < f.log.t.len());
    let model = FrameModel::new(&log, &f.modes).unwrap();
    let out = f.dir.join("cut.foxglove.mcap");
    let s = write_scene_log(
        &cut,
        &log,
        &model,
        &out,
        &SceneOptions {
            epoch: Epoch::parse(EPOCH).unwrap(),
            magnification: 1.0,
        },
    )
    .unwrap();
    assert_eq!(s.samples, log.t.len());
    // The output is complete (summary and footer): a strict reader reads all of it.
    let all = messages(&out);
    assert_eq!(
        all.iter().filter(|m| m.topic == "/scene/chassis").count(),
        log.t.len()
    );
    assert!(all.iter().all(|m| m.topic != "/scene/chassis_magnified"));
}

/// The JSON channels (of the run logged with `--log-encoding json`) against their own schemas, by the Python
/// `jsonschema` package (.ci/run installs it with `mcap`); skipped with a message where
/// Python lacks them.
#[test]
fn json_channels_validate_against_their_fully_typed_schemas() {
    let f = fixture();
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/json_channels.py");
    let probe = std::process::Command::new("python3")
        .args(["-c", "import jsonschema, mcap"])
        .output();
    match probe {
        Ok(o) if o.status.success() => {}
        other => {
            eprintln!("skipped: python3 with jsonschema and mcap is not available ({other:?})");
            return;
        }
    }
    // The JSON-encoded log (the scene copies the default protobuf log's channels).
    let out = std::process::Command::new("python3")
        .arg(&script)
        .arg(&f.json_log_path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}\n{}",
        text,
        String::from_utf8_lossy(&out.stderr)
    );
    // Nine JSON channels: /state, /chassis, /forces, /energy, /diagnostics, /run_status,
    // /chassis_points, /chassis_loads, /road_profile.
    assert!(text.contains("on 9 channels, 0 problems"), "{text}");
}

/// The road entity carries one line strip per wheel track, the log's `/road_profile`
/// samples over the run's extent (a hair above the slab), in Foxglove's frame the same
/// points vpost draws.
#[test]
fn road_entity_draws_every_track_from_the_logged_profile() {
    use flexvd_foxglove::entities::{RoadExtent, road_entity};
    let f = fixture();
    let profile = f
        .log
        .road_profile
        .as_ref()
        .expect("the fixture log has /road_profile");
    assert_eq!(f.model.tracks.len(), profile.tracks.len());
    let extent = RoadExtent::of_run(&f.log);
    let e = road_entity(&f.model, &extent, Default::default());
    let rgb = flexvd_post::scene::TRACK_RGB;
    let strips: Vec<_> = e
        .lines
        .iter()
        .filter(|l| {
            l.color.as_ref().is_some_and(|c| {
                (c.r, c.g, c.b)
                    == (
                        rgb[0] as f64 / 255.0,
                        rgb[1] as f64 / 255.0,
                        rgb[2] as f64 / 255.0,
                    )
            })
        })
        .collect();
    assert_eq!(strips.len(), profile.tracks.len());
    for (l, t) in strips.iter().zip(&profile.tracks) {
        let idx = t.covering(extent.x.0, extent.x.1);
        assert_eq!(l.points.len(), idx.len());
        for (p, i) in l.points.iter().zip(idx) {
            // The entity lives in the model frame (vpost's axes), 1 mm above the road.
            assert_eq!((p.x, p.y, p.z), (t.x(i), t.heights[i] + 1e-3, t.z));
        }
    }
}
