//! vdyn: run the flexible dune buggy over the bump and write an MCAP log. A table of
//! contents: parse the options, load and check the inputs, run with a progress bar, log,
//! summarize, and map the outcome to the exit code (0 done, 1 failed, 130 interrupted).

mod limits;
mod linear;
mod summary;

use anyhow::{Context, Result, bail};
use clap::Parser;
use flexvd_mbd::description::ModelError;
use flexvd_mbd::settings::Method;
use flexvd_mbd::{ConstraintSolver, Control, Solver};
use flexvd_vehicle::flexible::MaterialDamping;
use flexvd_vehicle::log::{LogEncoding, LogMetadata, McapLog, RunStatus, partial_path};
use flexvd_vehicle::run::{RunOptions, run};
use flexvd_vehicle::vehicle::{self, ChassisModel};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Parser, Debug)]
#[command(
    name = "vdyn",
    version,
    about = "Flexible multibody dynamics of the Agrawal & Shabana (1986) dune buggy: runs the bump case and writes an MCAP log",
    after_help = "Examples:
  vdyn                                   the paper's damped bump run (embedded vehicle, modes from out/dune-buggy.modes)
  vdyn --undamped -o out/undamped.mcap   the same with 0 % modal damping
  vdyn --vehicle my-buggy.toml --t-end 2 a vehicle file (docs/vehicle-format.md)
  vdyn --method dop853 --rtol 1e-9       the reference integrator
  vdyn --no-equilibrium                  start from Table 2 as given

The modes file comes from fe-prep: `cargo run --release -p fe-prep` writes out/dune-buggy.modes."
)]
struct Cli {
    /// Vehicle description (TOML); default: the embedded paper vehicle.
    #[arg(long)]
    vehicle: Option<PathBuf>,
    /// Use the undamped chassis (0 % modal damping; the embedded undamped twin when no --vehicle).
    #[arg(long)]
    undamped: bool,
    /// Chassis modes file (default: the vehicle's, out/dune-buggy.modes).
    #[arg(long)]
    modes_file: Option<PathBuf>,
    /// Number of modes to use (default: the vehicle's).
    #[arg(long)]
    modes: Option<usize>,
    /// MCAP log to write (default: out/<vehicle name>.mcap for --vehicle, with
    /// "-undamped" appended for --undamped; the embedded paper vehicle writes
    /// out/vdyn-damped.mcap or out/vdyn-undamped.mcap).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// End time [s] (default: the vehicle's, 4 s).
    #[arg(long)]
    t_end: Option<f64>,
    #[arg(long)]
    rtol: Option<f64>,
    #[arg(long)]
    atol: Option<f64>,
    /// Highest order of the Adams formulas, 1..=12 (default: the vehicle's, 12). Lower
    /// orders have larger stability limits and smaller accuracy per step (`--linear`
    /// prints the limits; docs/vdyn-performance.md, "Ninth round")
    #[arg(long)]
    max_order: Option<usize>,
    /// Integrator: adams (the paper's) or dop853 / dopri5 (reference).
    #[arg(long)]
    method: Option<String>,
    /// Output samples per second.
    #[arg(long)]
    sample_rate: Option<f64>,
    /// Start from the described positions instead of static equilibrium.
    #[arg(long)]
    no_equilibrium: bool,
    /// No progress bar and no summary.
    #[arg(short, long)]
    quiet: bool,
    /// Also write the run's scalar results (peaks, A-B deflection range, status, wall
    /// time) as JSON to PATH, atomically (docs/sweeps.md).
    #[arg(long, value_name = "PATH")]
    summary_json: Option<PathBuf>,
    /// Print the linear analysis at static equilibrium (modes, damping, FRFs) and exit.
    #[arg(long)]
    linear: bool,
    /// Take the Adams steps and evaluate the output samples on one thread. By default,
    /// on a machine with three cores or more, the steps run on a thread of their own
    /// beside the samples' evaluation and the log's writer thread (the same results bit
    /// for bit); with two cores the run is faster on one (measured for the paper run: 37
    /// against 41 ms with JSON logs, 27-28 against 30-31 ms with protobuf ones, and 30-35
    /// ms with the log written on the samples' thread instead of a third), and a sweep that
    /// already runs one job per core gains nothing from the second thread.
    #[arg(long)]
    serial: bool,
    /// Solve the equations of motion through the Schur complement of all joint equations
    /// (the reference path, and the one closed loops always use) instead of the tree
    /// elimination a vehicle's joints allow (docs/theory.md sec. 5): a cross-check, the
    /// same results to within the integrator's error, slower. Recorded in the log's
    /// `settings.constraint_solve`.
    #[arg(long)]
    schur: bool,
    /// The log's message encoding: protobuf (the schemas in the file, `proto/flexvd.proto`;
    /// 0.77 of the JSON file's size, faster to write) or json (text, for JSON tools).
    /// Both carry the same values and are read by vpost, Foxglove and the Python `mcap`
    /// readers (docs/mcap-channels.md).
    #[arg(long, value_enum, default_value_t = Encoding::Protobuf)]
    log_encoding: Encoding,
}

/// `--log-encoding`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Encoding {
    Protobuf,
    Json,
}

fn main() {
    match real_main() {
        Ok(code) => std::process::exit(code),
        Err(e) => {
            eprintln!("vdyn: error: {e:#}");
            std::process::exit(1);
        }
    }
}

/// The log's default path: named after the run, so a user's vehicle never overwrites the
/// paper's logs. A vehicle name is reduced to a safe file stem (letters, digits, `.`, `_`,
/// `-`; anything else becomes `-`).
fn default_output(user_vehicle: bool, name: &str, damped: bool, undamped_flag: bool) -> PathBuf {
    if !user_vehicle {
        return PathBuf::from(if damped {
            "out/vdyn-damped.mcap"
        } else {
            "out/vdyn-undamped.mcap"
        });
    }
    let stem: String = name
        .trim()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                c
            } else {
                '-'
            }
        })
        .collect();
    let stem = stem.trim_start_matches('.');
    let stem = if stem.is_empty() { "vehicle" } else { stem };
    let suffix = if undamped_flag { "-undamped" } else { "" };
    PathBuf::from(format!("out/{stem}{suffix}.mcap"))
}

fn real_main() -> Result<i32> {
    let cli = Cli::parse();
    let (text, file_name, base) = match &cli.vehicle {
        Some(p) => (
            std::fs::read_to_string(p).with_context(|| format!("{}: cannot read", p.display()))?,
            p.display().to_string(),
            p.parent().map(|d| d.to_path_buf()).unwrap_or_default(),
        ),
        None if cli.undamped => (
            vehicle::DUNE_BUGGY_UNDAMPED.to_string(),
            "(embedded) dune-buggy-vehicle-undamped.toml".into(),
            PathBuf::from("."),
        ),
        None => (
            vehicle::DUNE_BUGGY.to_string(),
            "(embedded) dune-buggy-vehicle.toml".into(),
            PathBuf::from("."),
        ),
    };
    let mut desc = vehicle::parse(&text, &file_name)?;
    desc.road
        .load_files(&base)
        .map_err(|(field, m)| ModelError::at_path(&file_name, &text, &field, m))?;
    if cli.undamped {
        desc.chassis.damping = MaterialDamping::Modal { ratio: 0.0 };
    }
    if let Some(n) = cli.modes {
        desc.chassis.modes = n;
    }
    if let Some(t) = cli.t_end {
        if !(t > 0.0 && t.is_finite()) {
            bail!("--t-end {t}: expected a positive time in seconds");
        }
        desc.run.t_end = t;
    }
    if let Some(r) = cli.rtol {
        if !(r > 0.0 && r < 1.0) {
            bail!("--rtol {r}: expected a relative tolerance in (0, 1)");
        }
        desc.integrator.rtol = r;
    }
    if let Some(a) = cli.atol {
        if !(a > 0.0 && a.is_finite()) {
            bail!("--atol {a}: expected a positive absolute tolerance");
        }
        desc.integrator.atol = a;
    }
    if let Some(k) = cli.max_order {
        if !(1..=12).contains(&k) {
            bail!("--max-order {k}: expected an Adams order in 1..=12");
        }
        desc.integrator.max_order = k;
    }
    if let Some(m) = &cli.method {
        desc.integrator.method = match m.as_str() {
            "adams" => Method::Adams,
            "dop853" => Method::Dop853,
            "dopri5" => Method::Dopri5,
            _ => bail!("--method {m}: expected adams, dop853 or dopri5"),
        };
    }
    if cli.max_order.is_some() && desc.integrator.method != Method::Adams {
        bail!(
            "--max-order: the order cap is the Adams method's; the run's method is {} (--method adams, or drop --max-order)",
            format!("{:?}", desc.integrator.method).to_lowercase()
        );
    }
    if let Some(r) = cli.sample_rate {
        if !(r > 0.0 && r.is_finite()) {
            bail!("--sample-rate {r}: expected a positive rate in 1/s");
        }
        desc.output.sample_rate = r;
    }
    if cli.no_equilibrium {
        desc.run.equilibrium = false;
    }
    limits::check(&desc)?;
    let chassis = vehicle::chassis_input(&desc, &base)?;
    let modes_path = cli
        .modes_file
        .clone()
        .unwrap_or_else(|| PathBuf::from(&desc.chassis.modes_file));
    let chassis_file = (desc.chassis.input != "embedded").then(|| base.join(&desc.chassis.input));
    let modes = vehicle::load_modes(
        &modes_path,
        &chassis,
        chassis_file.as_deref(),
        desc.chassis.modes,
    )?;
    let mut veh = vehicle::build(&desc, &modes, ChassisModel::Flexible { modes: None })
        .map_err(|e| e.locate(&file_name, &text))?;
    if cli.linear {
        linear::print(&veh)?;
        return Ok(0);
    }
    let damped = !matches!(desc.chassis.damping, MaterialDamping::Modal { ratio } if ratio == 0.0);
    let output = cli
        .output
        .clone()
        .unwrap_or_else(|| default_output(cli.vehicle.is_some(), &desc.name, damped, cli.undamped));
    if let Some(p) = &cli.summary_json {
        let same = |a: &std::path::Path| a == p.as_path();
        if same(&output) || cli.vehicle.as_deref().is_some_and(same) || same(&modes_path) {
            bail!(
                "--summary-json {}: would overwrite an input or the log; choose another path",
                p.display()
            );
        }
    }
    let mut inputs: Vec<(&str, &std::path::Path)> = vec![("modes file", &modes_path)];
    if let Some(v) = &cli.vehicle {
        inputs.push(("vehicle file", v));
    }
    if let Some(c) = &chassis_file {
        inputs.push(("chassis file", c));
    }
    for out in [output.clone(), partial_path(&output)] {
        flexvd_files::check_output_not_input(&out, &inputs)?;
    }
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create the output folder", dir.display()))?;
    }
    let versions = [
        ("vdyn", env!("CARGO_PKG_VERSION")),
        ("flexvd-vehicle", env!("CARGO_PKG_VERSION")),
        ("modes_producer", modes.producer.as_str()),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect();
    let meta = LogMetadata {
        vehicle_file: file_name.clone(),
        vehicle_text: text.clone(),
        modes_path: modes_path.display().to_string(),
        modes_content_hash: modes.content_hash(),
        versions,
        extra_settings: Default::default(),
        encoding: match cli.log_encoding {
            Encoding::Protobuf => LogEncoding::Protobuf,
            Encoding::Json => LogEncoding::Json,
        },
    };
    if cli.schur {
        veh.model.constraint_solver = ConstraintSolver::Schur;
    }
    let mut log = McapLog::create(&output, &veh, &meta)?;
    // The model is built once: the log's metadata above was its last use through the
    // vehicle; from here it is the solver's (and each sample's).
    let mut solver = Solver::new(veh.take_model());
    // The step thread pays off only beside the log's writer thread on a core of its own.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    solver.set_sample_thread(!cli.serial && cores >= 3);

    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second Ctrl-C while finishing is left to the default handler's successor: ignore errors.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let opts = RunOptions::from_vehicle(&veh);
    let rate = desc.output.sample_rate;
    let bar = if cli.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new((opts.t_end * rate).round() as u64 + 1);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} t = {msg} s [{bar:40}] {percent}% ({elapsed} elapsed, ETA {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    };
    let mut log_error: Option<flexvd_files::log::LogError> = None;
    let mut seats = summary::Seats::new(&veh);
    let (summary, failure) = run(&veh, &mut solver, &opts, |s, sig| {
        seats.push(sig);
        if let Err(e) = log.write_sample(&veh, s, sig) {
            log_error = Some(e);
            return Control::Stop;
        }
        bar.inc(1);
        bar.set_message(format!("{:.3}", s.t));
        if stop.load(Ordering::SeqCst) {
            Control::Stop
        } else {
            Control::Continue
        }
    });
    bar.finish_and_clear();
    // The model back to the vehicle: the ride summary's linear estimate reads it.
    veh.model = solver.into_model();
    if let Some(e) = log_error {
        // The log cannot be written (disk full, ...): the error keeps its cause; the
        // previous log at `output` is untouched, the partial one keeps what was flushed.
        drop(log);
        return Err(anyhow::Error::new(e).context(format!(
            "writing the log stopped the run at t = {:.4} s ({} is unchanged)",
            summary.t_reached,
            output.display()
        )));
    }
    let (status, message, code) = if let Some(e) = &failure {
        (RunStatus::Failed, e.to_string(), 1)
    } else if summary.interrupted {
        (
            RunStatus::Interrupted,
            format!("interrupted at t = {:.4} s", summary.t_reached),
            130,
        )
    } else {
        (RunStatus::Completed, String::new(), 0)
    };
    let finish = log.finish(summary.t_reached, status, &message);
    let written = finish
        .as_ref()
        .cloned()
        .unwrap_or_else(|_| partial_path(&output));
    let ride = summary::ride(&veh, &seats, &summary);
    if !cli.quiet {
        summary::print(&veh, &summary, &written);
        if let Some(r) = &ride {
            summary::print_ride(r);
        }
    }
    finish.context("cannot finalize the log")?;
    // Only a completed run replaces `output`; any other keeps the previous log there.
    if let Some(p) = &cli.summary_json {
        let json = summary::json(
            &veh,
            &summary,
            ride.as_ref(),
            status.as_str(),
            &message,
            &written,
        );
        summary::write_json_atomic(p, &json)?;
    }
    match status {
        RunStatus::Failed => eprintln!(
            "vdyn: run failed: {message} (log up to the failure in {}; {} is unchanged)",
            written.display(),
            output.display()
        ),
        RunStatus::Interrupted => eprintln!(
            "vdyn: {message}; log finalized in {} ({} is unchanged)",
            written.display(),
            output.display()
        ),
        RunStatus::Completed => {}
    }
    Ok(code)
}
