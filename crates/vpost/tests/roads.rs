//! Roads in the deformed frames for every road kind: vdyn writes the road heights along
//! each wheel track into the log (channel `/road_profile`, one message), vpost draws
//! them. Over the ISO 8608 class C fixture (1.5 s): the logged samples equal the road
//! function at their points and cover the run; the frame's road strokes are the logged
//! samples; the rendered pixels follow the logged profile (and not another track's);
//! vpost's frames are written without the "not drawn" note. Over a bump, a table and a
//! measured CSV: the same equality; the same log rewritten without the channel (as logs
//! written before it) draws its bump only and notes the rest; a damaged message is
//! refused with its field.
use flexvd_post::camera::View;
use flexvd_post::render::{FrameOptions, Framing, render_frame};
use flexvd_post::run_log::RunLog;
use flexvd_post::scene::{FrameModel, FrameState, Part, Scene, TRACK_RGB, check_pair};
use flexvd_vehicle::road::Road;
use std::path::{Path, PathBuf};

mod common;
use common::{run, sibling};

const T_END: f64 = 1.5;

#[test]
fn iso8608_road_is_logged_and_drawn() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(run(d, &sibling("fe-prep"), &["-q"]).status.success());
    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/dune-buggy-iso-c.toml");
    let out = run(
        d,
        &sibling("vdyn"),
        &[
            "-q",
            "--vehicle",
            fixture.to_str().unwrap(),
            "--t-end",
            &T_END.to_string(),
            "-o",
            "r.mcap",
        ],
    );
    assert!(out.status.success());
    let log = RunLog::read(&d.join("r.mcap"), false).unwrap();
    let profile = log.road_profile.as_ref().expect("/road_profile message");

    // The record is the road function (flexvd-vehicle's, from the fixture) at its sample
    // points: the same f64 expression for X, the same code for the height, so equal to
    // the last bit (below).
    let desc = flexvd_vehicle::vehicle::load_file(&fixture).unwrap();
    let road = Road {
        ground_height: desc.road.ground_height,
        features: desc
            .road
            .features
            .iter()
            .map(|f| f.build().unwrap())
            .collect(),
    };
    // One track per distinct wheel centre Z (the fixture's four wheels all differ).
    assert_eq!(profile.tracks.len(), 4);
    let speed = -desc.velocity[0];
    for w in &desc.wheels {
        let t = profile
            .tracks
            .iter()
            .find(|t| t.wheels.contains(&w.name))
            .unwrap_or_else(|| panic!("no track for {}", w.name));
        assert_eq!(t.z, w.centre[2], "{}", w.name);
        // Covers the wheel's travel with the 3.5 m vpost draws beside the chassis origin
        // (the margin is 5 m beyond the extreme wheels).
        let (from, to) = (w.centre[0] - speed * T_END, w.centre[0]);
        assert!(
            t.x_start <= from - 3.5 && t.x_end() >= to + 3.5,
            "{}",
            w.name
        );
        // 2 cm spacing (road_profile::SPACING), widened only for long runs.
        assert!(t.dx > 0.019 && t.dx <= 0.02, "{}", t.dx);
    }
    let mut worst: f64 = 0.0;
    for t in &profile.tracks {
        for (i, &h) in t.heights.iter().enumerate() {
            let e = (h - road.height(t.x(i), t.z).h).abs();
            worst = worst.max(e);
            // Exactly: the log carries the written bits of x_start, dx and the heights
            // (protobuf doubles; a JSON log's shortest round-trip text parses back to
            // them too, serde_json's `float_roundtrip`), and X and h are the same f64
            // expressions here as in vdyn.
            assert!(
                e == 0.0,
                "track z {} sample {i}: {h} vs the road's, {e:e} apart",
                t.z
            );
        }
        // Not a flat record: past the 5 m lead-in class C has an r.m.s. height of about
        // 15 mm over ISO's band (docs/roads.md); 3 mm is far below any seed's.
        let rough: Vec<f64> = (0..t.heights.len())
            .filter(|&i| t.x(i) < -1.0078 - 5.0)
            .map(|i| t.heights[i])
            .collect();
        let rms = (rough.iter().map(|h| h * h).sum::<f64>() / rough.len() as f64).sqrt();
        assert!(
            rough.len() > 100 && rms > 3e-3,
            "{} samples, rms {rms}",
            rough.len()
        );
    }

    eprintln!("largest |logged - road function| = {worst:e} m");

    // The frame's road strokes are the logged samples over the drawn patch.
    let modes_path = d.join("out/dune-buggy.modes");
    let modes = flexvd_files::ModesFile::read(&modes_path).unwrap();
    check_pair(&log, &modes, &modes_path).unwrap();
    let model = FrameModel::new(&log, &modes).unwrap();
    assert!(
        model.notes.iter().all(|n| !n.contains("not drawn")),
        "{:?}",
        model.notes
    );
    let st = FrameState::at(&log, &model, 1.0).unwrap();
    let scene = Scene::build(&model, &st, 50.0);
    let drawn: Vec<_> = scene
        .strokes
        .iter()
        .filter(|s| s.part == Part::Road && s.rgb == TRACK_RGB)
        .collect();
    assert_eq!(drawn.len(), 4);
    for (s, t) in drawn.iter().zip(&profile.tracks) {
        let idx = t.covering(st.r.x - 3.5, st.r.x + 3.5);
        assert!(idx.len() > 300, "{idx:?}"); // 7 m at 2 cm
        assert_eq!(s.points.len(), idx.len());
        for (p, i) in s.points.iter().zip(idx) {
            assert_eq!((p.x, p.y, p.z), (t.x(i), t.heights[i], t.z));
        }
    }

    // Pixels: one track drawn alone (side view, 2400 x 1200): at every pixel column the
    // profile crosses, the road colour is found within 1.5 px of the projected logged
    // height (line width 1.4 base widths = 4.7 px here, anti-aliased: its core covers
    // +-1.5 px). Against the right-front track's heights (an independent class C profile,
    // a few pixels away at 330 px/m) the same check must fail in many columns, so the
    // check sees the profile and not only a line near the ground.
    let mut one = model.clone();
    one.tracks.truncate(1); // front_left, z = 0
    one.bumps.clear();
    let opts = FrameOptions {
        view: View::Side,
        width: 2400,
        height: 1200,
        magnification: 50.0,
        draw_undeformed: false,
    };
    let first = FrameState::at(&log, &one, log.t[0]).unwrap();
    let framing = Framing::new(&one, &first, 50.0);
    let pix = render_frame(&one, &st, &framing, &opts).unwrap();
    std::fs::write(d.join("side.png"), flexvd_post::render::encode_png(&pix)).unwrap();
    if let Ok(keep) = std::env::var("FLEXVD_KEEP_PNG") {
        std::fs::copy(d.join("side.png"), keep).unwrap();
    }
    let cam = framing.camera_for(&opts, &st.r);
    eprintln!("{} px/m", cam.pixels_per_metre);
    let is_track = |x: i64, y: i64| -> bool {
        if x < 0 || y < 0 || x >= pix.width() as i64 || y >= pix.height() as i64 {
            return false;
        }
        let c = pix.pixel(x as u32, y as u32).unwrap().demultiply();
        // TRACK_RGB (120, 80, 30) on white, anti-aliased: brown, red well above blue.
        let (r, g, b) = (c.red() as i32, c.green() as i32, c.blue() as i32);
        r - b > 45 && r > g && r < 200
    };
    // The magnified chassis' curve points as drawn, element by element (a NaN point
    // separates elements so no segment joins two of them).
    let drawn_scene = Scene::build(&one, &st, 50.0);
    let chassis_px: Vec<(f32, f32)> = drawn_scene
        .deformed
        .chunks_exact(flexvd_post::scene::SEGMENTS + 1)
        .flat_map(|el| {
            el.iter()
                .map(|p| cam.project(p))
                .chain(std::iter::once((f32::NAN, f32::NAN)))
        })
        .collect();
    let found = |heights: &dyn Fn(usize) -> f64, t: &flexvd_files::TrackProfile| {
        let (mut hit, mut total) = (0, 0);
        for i in t.covering(st.r.x - 3.5, st.r.x + 3.5) {
            let (px, py) = cam.project(&nalgebra::Vector3::new(t.x(i), heights(i), t.z));
            // Columns under a wheel are covered by the tire's black line: skip them.
            let (xi, yi) = (px.round() as i64, py as f64);
            let near_wheel = st
                .wheels
                .iter()
                .any(|(c, _)| (cam.project(c).0 - px).abs() < 0.45 * cam.pixels_per_metre as f32);
            // The drawing area is 0.02 w to 0.87 w (left of the colour bar); where the
            // magnified chassis (2.2 base widths = 7.3 px) passes within 7 px it hides the
            // road: skip those columns too.
            let w = pix.width() as f32;
            let near_chassis = chassis_px
                .windows(2)
                .any(|s| seg_dist((px, py as f32), s[0], s[1]) < 7.0);
            if near_wheel || near_chassis || px < 0.02 * w || px > 0.87 * w {
                continue;
            }
            total += 1;
            if ((yi - 1.5).ceil() as i64..=(yi + 1.5).floor() as i64).any(|y| is_track(xi, y)) {
                hit += 1;
            } else if std::env::var("FLEXVD_DEBUG_PIXELS").is_ok() {
                eprintln!("miss at ({px:.1}, {py:.1})");
            }
        }
        (hit, total)
    };
    let t0 = &profile.tracks[0];
    let (hit, total) = found(&|i| t0.heights[i], t0);
    // The 4.5 m the drawing area shows at 455 px/m, every 2 cm, minus the columns under
    // the wheels and the chassis.
    assert!(total > 100, "{total}");
    assert!(
        hit == total,
        "{hit} of {total} columns show the logged profile"
    );
    let other = &profile.tracks[1]; // front_right: same X grid
    assert_eq!((other.x_start, other.dx), (t0.x_start, t0.dx));
    let (hit, total) = found(&|i| other.heights[i], t0);
    eprintln!("another track's heights: {hit} of {total} columns");
    assert!(
        (hit as f64) < 0.8 * total as f64,
        "another profile matched {hit} of {total} columns: the check does not discriminate"
    );

    // vpost writes the side frame (to look at) and does not say the road is missing.
    let vpost = PathBuf::from(env!("CARGO_BIN_EXE_vpost"));
    let out = run(
        d,
        &vpost,
        &[
            "--log", "r.mcap", "--at", "1.0", "--view", "side,iso", "-o", "fig",
        ],
    );
    assert!(out.status.success());
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(!text.contains("not drawn"), "{text}");
    let pngs: Vec<_> = std::fs::read_dir(d.join("fig"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "png"))
        .collect();
    assert_eq!(pngs.len(), 2, "{pngs:?}");
    if let Ok(keep) = std::env::var("FLEXVD_KEEP_FRAMES") {
        for p in pngs {
            std::fs::copy(p.path(), Path::new(&keep).join(p.file_name())).unwrap();
        }
    }
}

/// Distance from `p` to the segment `a`-`b` [px]; infinite if either end is NaN.
fn seg_dist(p: (f32, f32), a: (f32, f32), b: (f32, f32)) -> f32 {
    if a.0.is_nan() || b.0.is_nan() {
        return f32::INFINITY;
    }
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p.0 - a.0 - t * dx).powi(2) + (p.1 - a.1 - t * dy).powi(2)).sqrt()
}

/// The paper vehicle (its bump under the right-front track) with a table under the
/// left-front track and a measured CSV profile under the left-rear one, 1 s at 2.235 m/s:
/// every track's record is the road function; the bump, the table and the measured peak
/// are in it; nothing is noted as not drawn. The same log rewritten without the record
/// (as logs written before it) draws the bump only and notes the other profiles.
#[test]
fn table_measured_and_bump_roads_and_logs_without_the_record() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(run(d, &sibling("fe-prep"), &["-q"]).status.success());
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/dune-buggy-vehicle.toml");
    let mut text = std::fs::read_to_string(&base).unwrap();
    text.push_str(
        r#"
[[road.features]]
kind = "table"
x = [-2.0, -1.5, -1.0]
h = [0.0, 0.03, 0.0]
z_min = -0.1
z_max = 0.1

[[road.features]]
kind = "measured"
file = "rear-left.csv"
start = 2.0
direction = -1.0
interpolation = "pchip"
z_min = 0.17
z_max = 0.37
"#,
    );
    std::fs::write(d.join("v.toml"), &text).unwrap();
    // Distance along -X from X = 2.0: a 2 cm hump 0.5-1.5 m in (rear-left wheel at 2.514
    // starts 0.514 m behind the profile's distance 0 and drives 2.2 m).
    std::fs::write(
        d.join("rear-left.csv"),
        "distance,height\n0,0\n0.5,0\n1.0,0.02\n1.5,0\n3,0\n",
    )
    .unwrap();
    let out = run(
        d,
        &sibling("vdyn"),
        &[
            "-q",
            "--vehicle",
            "v.toml",
            "--t-end",
            "1.0",
            "-o",
            "r.mcap",
        ],
    );
    assert!(out.status.success());
    let log = RunLog::read(&d.join("r.mcap"), false).unwrap();
    let profile = log.road_profile.clone().expect("/road_profile message");
    let desc = flexvd_vehicle::vehicle::load_file(&d.join("v.toml")).unwrap();
    let road = Road {
        ground_height: desc.road.ground_height,
        features: desc
            .road
            .features
            .iter()
            .map(|f| f.build().unwrap())
            .collect(),
    };
    let track = |wheel: &str| {
        profile
            .tracks
            .iter()
            .find(|t| t.wheels.iter().any(|w| w == wheel))
            .unwrap_or_else(|| panic!("no track for {wheel}"))
    };
    for t in &profile.tracks {
        for (i, &h) in t.heights.iter().enumerate() {
            // Exactly, as in the ISO test.
            let e = (h - road.height(t.x(i), t.z).h).abs();
            assert!(e == 0.0, "track z {} sample {i}: {e:e}", t.z);
        }
    }
    let peak = |wheel: &str| {
        track(wheel)
            .heights
            .iter()
            .copied()
            .fold(f64::MIN, f64::max)
    };
    // The bump's 0.1 m crest at X = -7.2128 (a sample within 1 cm of it: 0.1 cos(pi
    // 0.01) = 0.09995), the table's 0.03 m point at X = -1.5 (on a sample to 2 cm: linear
    // pieces, within 0.03 * 0.02 / 0.5), the CSV's 0.02 m sample (PCHIP: no overshoot).
    assert!(
        (peak("front_right") - 0.1).abs() < 1e-4,
        "{}",
        peak("front_right")
    );
    assert!(
        (peak("front_left") - 0.03).abs() < 1.3e-3,
        "{}",
        peak("front_left")
    );
    let m = peak("rear_left");
    assert!(m <= 0.02 + 1e-15 && m > 0.0195, "{m}");
    assert_eq!(peak("rear_right"), 0.0);

    let modes_path = d.join("out/dune-buggy.modes");
    let modes = flexvd_files::ModesFile::read(&modes_path).unwrap();
    let model = FrameModel::new(&log, &modes).unwrap();
    assert!(model.notes.is_empty(), "{:?}", model.notes);
    assert_eq!((model.tracks.len(), model.bumps.len()), (4, 1));

    // The same log without the record: bumps only, and a note.
    let old = d.join("old.mcap");
    rewrite_without_road_profile(&d.join("r.mcap"), &old);
    let log = RunLog::read(&old, false).unwrap();
    assert!(log.road_profile.is_none());
    let model = FrameModel::new(&log, &modes).unwrap();
    assert_eq!((model.tracks.len(), model.bumps.len()), (0, 1));
    assert_eq!(model.notes.len(), 1, "{:?}", model.notes); // one for the table and the CSV
    assert!(model.notes[0].contains("not drawn"), "{:?}", model.notes);
    let st = FrameState::at(&log, &model, 0.5).unwrap();
    let scene = Scene::build(&model, &st, 50.0);
    assert!(scene.strokes.iter().all(|s| s.rgb != TRACK_RGB));
    let vpost = PathBuf::from(env!("CARGO_BIN_EXE_vpost"));
    let out = run(
        d,
        &vpost,
        &[
            "--log", "old.mcap", "--at", "0.5", "--view", "side", "-o", "fig",
        ],
    );
    assert!(out.status.success());

    // A damaged record is refused with the record, the field and the value.
    let bad = d.join("bad.mcap");
    rewrite(&d.join("r.mcap"), &bad, |m| {
        m.as_mut().unwrap()["tracks"][1]["dx"] = serde_json::json!(-0.02);
    });
    let err = RunLog::read(&bad, false).unwrap_err().to_string();
    assert!(
        err.contains("/road_profile") && err.contains("tracks[1].dx") && err.contains("-0.02"),
        "{err}"
    );
}

fn rewrite_without_road_profile(from: &Path, to: &Path) {
    rewrite(from, to, |m| {
        m.take();
    });
}

/// Copies a log message by message, changing (or, taken, dropping) its `/road_profile`
/// message with `edit`.
fn rewrite(from: &Path, to: &Path, edit: impl FnOnce(&mut Option<serde_json::Value>)) {
    use flexvd_files::log::{CHANNELS, Channel, LogWriter, RunStatus, read_log};
    let c = read_log(from).unwrap();
    let records: Vec<(&str, _)> = c
        .metadata
        .iter()
        .map(|(k, v)| (k.as_str(), v.clone()))
        .collect();
    let mut w = LogWriter::create(to, "test", &records).unwrap();
    let mut road = c
        .messages
        .get("/road_profile")
        .and_then(|m| m.first())
        .cloned();
    edit(&mut road);
    if let Some(m) = road {
        w.put(Channel::RoadProfile, 0.0, &m).unwrap();
    }
    let n = c.messages["/state"].len();
    for i in 0..n {
        for ch in CHANNELS
            .into_iter()
            .filter(|&ch| ch != Channel::Status && ch != Channel::RoadProfile)
        {
            let m = &c.messages[ch.topic()][i];
            w.put(ch, m["t"].as_f64().unwrap(), m).unwrap();
        }
        w.end_sample().unwrap();
    }
    let t = c.messages["/state"][n - 1]["t"].as_f64().unwrap();
    w.finish(t, RunStatus::Completed, "").unwrap();
}
