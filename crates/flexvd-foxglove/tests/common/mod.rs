//! A real, short vdyn run of the paper's vehicle (fe-prep's and vdyn's library calls, the
//! same log writer as vdyn) and its Foxglove copy, made once per test binary.
#![allow(dead_code)]

use flexvd_fem::{Chassis, PrepSettings, prepare};
use flexvd_files::ModesFile;
use flexvd_foxglove::{Epoch, SceneOptions, SceneSummary, write_scene_log};
use flexvd_mbd::{Control, Solver};
use flexvd_post::run_log::RunLog;
use flexvd_post::scene::{FrameModel, check_pair};
use flexvd_vehicle::log::{LogEncoding, LogMetadata, McapLog, RunStatus};
use flexvd_vehicle::run::{RunOptions, run};
use flexvd_vehicle::vehicle::{self, ChassisModel};
use std::path::PathBuf;
use std::sync::OnceLock;

/// Simulated time of the fixture run [s]: 0.3 s at 200 Hz, 61 samples.
pub const T_END: f64 = 0.3;
pub const EPOCH: &str = "2026-05-01T09:30:00Z";
pub const MAGNIFICATION: f64 = 50.0;

pub struct Fixture {
    pub dir: PathBuf,
    /// The run's log (vdyn's default encoding, protobuf).
    pub log_path: PathBuf,
    /// The same run logged in the JSON encoding.
    pub json_log_path: PathBuf,
    pub scene_path: PathBuf,
    pub modes: ModesFile,
    pub log: RunLog,
    pub model: FrameModel,
    pub summary: SceneSummary,
}

pub fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap().keep();
        let modes = prepare(&Chassis::dune_buggy(), &PrepSettings::default())
            .expect("modes")
            .file;
        let modes_path = dir.join("dune-buggy.modes");
        modes.write(&modes_path).unwrap();
        // The paper vehicle with its bump 0.23 m ahead of the right-front wheel (hit at
        // 0.1 s at 2.235 m/s), so that the short run twists the chassis: the embedded
        // chassis's four lowest modes are antisymmetric, which the symmetric static sag
        // does not excite.
        let text = vehicle::DUNE_BUGGY.replace("start = -6.7128", "start = -0.2313");
        assert_ne!(text, vehicle::DUNE_BUGGY, "the bump edit applies");
        let mut desc = vehicle::parse(&text, "fixture").unwrap();
        desc.run.t_end = T_END;
        let veh = vehicle::build(&desc, &modes, ChassisModel::Flexible { modes: None }).unwrap();
        let mut solver = Solver::new(
            vehicle::build(&desc, &modes, ChassisModel::Flexible { modes: None })
                .unwrap()
                .model,
        );
        let log_path = dir.join("run.mcap");
        let meta = LogMetadata {
            vehicle_file: "fixture".into(),
            vehicle_text: text.clone(),
            modes_path: modes_path.display().to_string(),
            modes_content_hash: modes.content_hash(),
            ..Default::default()
        };
        let mut log = McapLog::create(&log_path, &veh, &meta).unwrap();
        // The same samples in the JSON encoding too (vdyn --log-encoding json).
        let json_log_path = dir.join("run.json.mcap");
        let json_meta = LogMetadata {
            encoding: LogEncoding::Json,
            ..meta.clone()
        };
        let mut json_log = McapLog::create(&json_log_path, &veh, &json_meta).unwrap();
        let (summary, failure) = run(
            &veh,
            &mut solver,
            &RunOptions::from_vehicle(&veh),
            |s, sig| {
                log.write_sample(&veh, s, sig).unwrap();
                json_log.write_sample(&veh, s, sig).unwrap();
                Control::Continue
            },
        );
        assert!(failure.is_none(), "{failure:?}");
        log.finish(summary.t_reached, RunStatus::Completed, "")
            .unwrap();
        json_log
            .finish(summary.t_reached, RunStatus::Completed, "")
            .unwrap();

        let log = RunLog::read(&log_path, false).unwrap();
        check_pair(&log, &modes, &modes_path).unwrap();
        let model = FrameModel::new(&log, &modes).unwrap();
        let scene_path = dir.join("run.foxglove.mcap");
        let opts = SceneOptions {
            epoch: Epoch::parse(EPOCH).unwrap(),
            magnification: MAGNIFICATION,
        };
        let summary = write_scene_log(&log_path, &log, &model, &scene_path, &opts).unwrap();
        Fixture {
            dir,
            log_path,
            json_log_path,
            scene_path,
            modes,
            log,
            model,
            summary,
        }
    })
}

/// Every message of an MCAP file: (topic, schema name, schema encoding, message encoding,
/// log time, publish time, data).
pub struct Raw {
    pub topic: String,
    pub schema: String,
    pub schema_encoding: String,
    pub schema_data: Vec<u8>,
    pub encoding: String,
    pub log_time: u64,
    pub publish_time: u64,
    pub data: Vec<u8>,
}

pub fn messages(path: &std::path::Path) -> Vec<Raw> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            let (schema, schema_encoding, schema_data) = m
                .channel
                .schema
                .as_ref()
                .map(|s| (s.name.clone(), s.encoding.clone(), s.data.to_vec()))
                .unwrap_or_default();
            Raw {
                topic: m.channel.topic.clone(),
                schema,
                schema_encoding,
                schema_data,
                encoding: m.channel.message_encoding.clone(),
                log_time: m.log_time,
                publish_time: m.publish_time,
                data: m.data.to_vec(),
            }
        })
        .collect()
}
