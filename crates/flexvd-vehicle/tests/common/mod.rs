//! Shared helpers: modes files made in memory (fe-prep's library call, ~30 ms) and the
//! paper's vehicle built on them.
#![allow(dead_code)]

use flexvd_fem::{Chassis, PrepSettings, prepare};
use flexvd_files::ModesFile;
use flexvd_vehicle::vehicle::{self, ChassisModel, Vehicle, VehicleDescription};

pub fn modes(n: usize) -> ModesFile {
    prepare(
        &Chassis::dune_buggy(),
        &PrepSettings {
            modes: n,
            ..Default::default()
        },
    )
    .expect("modes")
    .file
}

pub fn paper(damped: bool) -> VehicleDescription {
    let text = if damped {
        vehicle::DUNE_BUGGY
    } else {
        vehicle::DUNE_BUGGY_UNDAMPED
    };
    vehicle::parse(text, "fixture").expect("fixture parses")
}

pub fn build(desc: &VehicleDescription, modes: &ModesFile, kind: ChassisModel) -> Vehicle {
    vehicle::build(desc, modes, kind).expect("vehicle builds")
}
