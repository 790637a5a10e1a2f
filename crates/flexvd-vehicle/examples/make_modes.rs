//! Writes a modes file for the embedded chassis through fe-prep's library call (a stand-in
//! while the fe-prep binary is in progress): `cargo run --release -p flexvd-vehicle
//! --example make_modes -- [PATH] [MODES]`.

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "out/dune-buggy.modes".into());
    let modes: usize = args.next().map(|s| s.parse().expect("MODES")).unwrap_or(4);
    let p = flexvd_fem::prepare(
        &flexvd_fem::Chassis::dune_buggy(),
        &flexvd_fem::PrepSettings {
            modes,
            ..Default::default()
        },
    )
    .expect("prepare");
    let path = std::path::Path::new(&path);
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).expect("output folder");
    }
    p.file.write(path).expect("write");
    eprintln!("wrote {} ({modes} modes)", path.display());
}
