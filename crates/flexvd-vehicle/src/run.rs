//! The run driver: initialize the vehicle (static equilibrium first, unless told to start
//! from the described positions), integrate to `t_end`, hand every sample's derived
//! signals to a sink (the MCAP log, a test), and collect the end summary. A failure keeps
//! the summary of what ran.

use crate::signals::{Signals, signals_into};
use crate::vehicle::Vehicle;
use flexvd_mbd::equilibrium::{EquilibriumOptions, EquilibriumReport};
use flexvd_mbd::integrator::Stats;
use flexvd_mbd::{Control, InitOptions, Sample, SolveError, Solver};

#[derive(Debug, Clone)]
pub struct RunOptions {
    pub t_end: f64,
    /// Start from static equilibrium (the positions), with the described velocities.
    pub equilibrium: bool,
}

impl RunOptions {
    pub fn from_vehicle(v: &Vehicle) -> Self {
        Self {
            t_end: v.description.run.t_end,
            equilibrium: v.description.run.equilibrium,
        }
    }
}

/// What a run did (also after a failure or an interruption).
#[derive(Debug, Clone, Default)]
pub struct RunSummary {
    pub t_reached: f64,
    pub samples: usize,
    pub stats: Stats,
    pub wall_time: std::time::Duration,
    pub equilibrium: Option<EquilibriumReport>,
    pub max_position_residual: f64,
    pub max_velocity_residual: f64,
    pub energy_initial: f64,
    pub energy_final: f64,
    /// Work of the dampers and material damping, trapezoidal over the samples [J].
    pub dissipated: f64,
    pub peak_tire_force: Vec<f64>,
    /// Largest spring-damper compression force per wheel [N] (compression positive, as
    /// suspension engineers count it; preload included).
    pub peak_spring_compression: Vec<f64>,
    /// Smallest spring-damper compression force per wheel [N]: negative when the
    /// spring-damper pulled (was in tension) at some sample.
    pub min_spring_compression: Vec<f64>,
    pub peak_ab_deflection: f64,
    /// Smallest and largest signed A-B deflection over the samples [m] (their difference
    /// is the deflection range a design study compares).
    pub ab_deflection_min: f64,
    pub ab_deflection_max: f64,
    /// First sample time at which the road under each wheel centre rises above the ground.
    pub bump_time: Vec<Option<f64>>,
    pub interrupted: bool,
}

impl RunSummary {
    pub fn real_time_factor(&self) -> f64 {
        self.t_reached / self.wall_time.as_secs_f64().max(1e-12)
    }
    fn record(&mut self, v: &Vehicle, s: &Signals, prev: Option<&Signals>) {
        let n = v.wheels.len();
        if self.samples == 0 {
            self.peak_tire_force = vec![0.0; n];
            self.min_spring_compression = vec![f64::INFINITY; n];
            self.peak_spring_compression = vec![f64::NEG_INFINITY; n];
            self.bump_time = vec![None; n];
            self.energy_initial = s.energy.total;
            self.ab_deflection_min = s.ab_deflection;
            self.ab_deflection_max = s.ab_deflection;
        }
        self.samples += 1;
        self.t_reached = s.t;
        self.energy_final = s.energy.total;
        if let Some(p) = prev {
            self.dissipated +=
                0.5 * (p.energy.dissipation_rate + s.energy.dissipation_rate) * (s.t - p.t);
        }
        self.max_position_residual = self.max_position_residual.max(s.position_residual);
        self.max_velocity_residual = self.max_velocity_residual.max(s.velocity_residual);
        self.peak_ab_deflection = self.peak_ab_deflection.max(s.ab_deflection.abs());
        self.ab_deflection_min = self.ab_deflection_min.min(s.ab_deflection);
        self.ab_deflection_max = self.ab_deflection_max.max(s.ab_deflection);
        let ground = v.road.ground_height;
        for k in 0..n {
            self.peak_tire_force[k] = self.peak_tire_force[k].max(s.tires[k].force);
            self.min_spring_compression[k] =
                self.min_spring_compression[k].min(-s.springs[k].tension);
            self.peak_spring_compression[k] =
                self.peak_spring_compression[k].max(-s.springs[k].tension);
            if self.bump_time[k].is_none() && s.tires[k].road_height > ground + 1e-12 {
                self.bump_time[k] = Some(s.t);
            }
        }
    }
}

/// Runs the vehicle. `sink` sees every sample's raw data and signals and may stop the run
/// (Ctrl-C). Returns the summary, and the error if the run failed.
pub fn run<F>(
    vehicle: &Vehicle,
    solver: &mut Solver,
    opts: &RunOptions,
    mut sink: F,
) -> (RunSummary, Option<SolveError>)
where
    F: FnMut(&Sample, &Signals) -> Control,
{
    let start = std::time::Instant::now();
    let mut summary = RunSummary::default();
    let mut init = InitOptions {
        equilibrium: opts.equilibrium.then(|| EquilibriumOptions {
            hold: solver.model.settings.equilibrium_hold.clone(),
            ..Default::default()
        }),
        start_positions: None,
    };
    if opts.equilibrium {
        // Start Newton from the vehicle lowered by its mean static tire deflection (a
        // uniform vertical shift keeps the joints closed); Table 2 itself has every tire
        // at zero deflection, where the quadratic tires have no stiffness. The model's own
        // q0 (the described positions) stays as it is.
        let drop = vehicle.static_tire_deflection.iter().sum::<f64>()
            / vehicle.static_tire_deflection.len().max(1) as f64;
        let model = &solver.model;
        let mut q = model.q0.clone();
        for b in &model.bodies {
            q[b.offset + 1] -= drop;
        }
        init.start_positions = Some(q);
    }
    match solver.initialize(&init) {
        Ok(r) => summary.equilibrium = r.equilibrium,
        Err(e) => {
            summary.wall_time = start.elapsed();
            return (summary, Some(e));
        }
    }
    let mut prev: Option<Signals> = None;
    // The signals of the sample before the previous one, for their buffers.
    let mut spare = Signals::default();
    let result = solver.run(opts.t_end, |s| {
        let mut sig = std::mem::take(&mut spare);
        signals_into(vehicle, s, &mut sig);
        summary.record(vehicle, &sig, prev.as_ref());
        let c = sink(s, &sig);
        if let Some(old) = prev.replace(sig) {
            spare = old;
        }
        c
    });
    summary.wall_time = start.elapsed();
    summary.stats = solver.stats();
    match result {
        Ok(r) => {
            summary.interrupted = r.stopped;
            (summary, None)
        }
        Err(e) => (summary, Some(e)),
    }
}
