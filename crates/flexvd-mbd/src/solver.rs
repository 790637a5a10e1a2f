//! The solver API shared by tests, the CLI and issue 4: build (or load) a model,
//! initialize (optionally from static equilibrium), then `step` or `run` to `t_end` with a
//! per-sample callback that may stop the run. Failures carry the time and the cause.

use crate::data::Data;
use crate::dynamics::{Energy, Residuals, energy, forward, residuals};
use crate::equilibrium::{self, EquilibriumOptions, EquilibriumReport};
use crate::error::{Failure, SolveError};
use crate::force::ForceInput;
use crate::integrator::adams::{Adams, AdamsSettings};
use crate::integrator::{Stats, StepInfo, reference};
use crate::model::Model;
use crate::projection::{project, project_detailed};
use crate::settings::{DriftControl, Method};
use crate::system::MbdSystem;
use nalgebra::DVector;

/// What the per-sample callback wants next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    Continue,
    Stop,
}

/// One output sample: `data` is fully evaluated at `t` (kinematics, forces, `qddot`,
/// `lambda`, force values).
pub struct Sample<'a> {
    pub t: f64,
    pub model: &'a Model,
    pub data: &'a Data,
    /// The integrator step the sample lies in (Adams: step size and order).
    pub step: StepInfo,
}

/// What force elements read from `data` (kinematics evaluated).
pub(crate) fn force_input<'a>(model: &'a Model, d: &'a Data) -> ForceInput<'a> {
    ForceInput {
        t: d.t,
        bodies: &model.bodies,
        markers: &model.markers,
        marker_states: &d.markers,
        q: d.q.as_slice(),
        qdot: d.qdot.as_slice(),
    }
}

/// At `data` (kinematics evaluated): has any force element left the regime in `regimes`,
/// and the smallest event function of those regimes.
pub(crate) fn regimes_left(model: &Model, data: &Data, regimes: &[u32]) -> (bool, f64) {
    let input = force_input(model, data);
    let mut left = false;
    let mut g = f64::INFINITY;
    for (k, f) in model.forces.iter().enumerate() {
        left |= f.regime(&input) != regimes[k];
        g = g.min(f.event(&input, regimes[k]));
    }
    (left, g)
}

impl Sample<'_> {
    pub fn energy(&self) -> Energy {
        energy(self.model, self.data)
    }
    pub fn residuals(&self) -> Residuals {
        residuals(self.model, self.data)
    }
}

#[derive(Debug, Clone, Default)]
pub struct InitOptions {
    /// Start from static equilibrium (positions), then apply the described velocities.
    pub equilibrium: Option<EquilibriumOptions>,
    /// Start (or start the equilibrium's Newton) from these positions instead of the
    /// model's `q0`; the model itself is never changed by a run.
    pub start_positions: Option<DVector<f64>>,
}

#[derive(Debug, Clone, Default)]
pub struct InitReport {
    /// max |Phi| before and after projecting the described initial state.
    pub initial_residual: f64,
    pub projected_residual: f64,
    pub equilibrium: Option<EquilibriumReport>,
}

#[derive(Debug, Clone)]
pub struct RunReport {
    pub t: f64,
    /// The callback asked to stop.
    pub stopped: bool,
    pub samples: usize,
    pub stats: Stats,
}

pub struct Solver {
    pub model: Model,
    data: Data,
    adams: Adams,
    /// The Adams state at the start of the current step (to roll back to at an event).
    adams_start: Adams,
    y: Vec<f64>,
    yout: Vec<f64>,
    regimes: Vec<u32>,
    t0: f64,
    next_sample: u64,
    initialized: bool,
    /// Statistics of the reference integrator's runs (the Adams keeps its own).
    reference_stats: Stats,
    samples_residual: (f64, f64),
    /// Samples accepted within the projection tolerance as interpolated, and the largest
    /// residual so accepted.
    samples_accepted: (usize, f64),
}

impl Solver {
    pub fn new(model: Model) -> Self {
        let data = Data::new(&model);
        let s = &model.settings.integrator;
        let dt = 1.0 / model.settings.output.sample_rate;
        let adams = Adams::new(
            2 * model.n_q,
            AdamsSettings {
                rtol: s.rtol,
                atol: s.atol,
                max_order: s.max_order,
                h_max: s.h_max,
                h_min: s.h_min,
                h_initial: if s.h_initial > 0.0 { s.h_initial } else { dt },
            },
        );
        let n = 2 * model.n_q;
        let nf = model.forces.len();
        Self {
            model,
            data,
            adams_start: adams.clone(),
            adams,
            y: vec![0.0; n],
            yout: vec![0.0; n],
            regimes: vec![0; nf],
            t0: 0.0,
            next_sample: 0,
            initialized: false,
            reference_stats: Stats::default(),
            samples_residual: (0.0, 0.0),
            samples_accepted: (0, 0.0),
        }
    }

    /// The model back (a run leaves it as it was given).
    pub fn into_model(self) -> Model {
        self.model
    }

    pub fn data(&self) -> &Data {
        &self.data
    }
    pub fn t(&self) -> f64 {
        self.data.t
    }
    /// Statistics of the active integrator (Adams or reference), wall time included.
    pub fn stats(&self) -> Stats {
        let mut s = if self.model.settings.integrator.method == Method::Adams {
            self.adams.stats.clone()
        } else {
            self.reference_stats.clone()
        };
        s.max_position_residual = s.max_position_residual.max(self.samples_residual.0);
        s.max_velocity_residual = s.max_velocity_residual.max(self.samples_residual.1);
        s.samples_within_tolerance = self.samples_accepted.0;
        s.max_accepted_sample_residual = self.samples_accepted.1;
        s
    }
    pub fn energy(&self) -> Energy {
        energy(&self.model, &self.data)
    }
    pub fn residuals(&self) -> Residuals {
        residuals(&self.model, &self.data)
    }

    fn drift(&self) -> DriftControl {
        self.model.settings.integrator.drift
    }
    fn baumgarte(&self) -> Option<(f64, f64)> {
        match self.drift() {
            DriftControl::Baumgarte { alpha, beta } => Some((alpha, beta)),
            _ => None,
        }
    }

    /// Project the described initial state onto the constraints (positions, then
    /// velocities), optionally after a static equilibrium, and evaluate it.
    pub fn initialize(&mut self, opts: &InitOptions) -> Result<InitReport, SolveError> {
        let t0 = self.data.t;
        let mut report = InitReport::default();
        match &opts.start_positions {
            Some(q) if q.len() != self.model.q0.len() => {
                return Err(Failure::BadStart {
                    got: q.len(),
                    expected: self.model.q0.len(),
                }
                .at(t0));
            }
            Some(q) => self.data.q.copy_from(q),
            None => self.data.q.copy_from(&self.model.q0),
        }
        self.data.qdot.copy_from(&self.model.qdot0);
        if let Some(eq) = &opts.equilibrium {
            let r = equilibrium::solve(&self.model, &mut self.data, eq).map_err(|e| e.at(t0))?;
            report.equilibrium = Some(r);
            self.data.qdot.copy_from(&self.model.qdot0);
        }
        crate::dynamics::kinematics(&self.model, &mut self.data);
        crate::dynamics::constraints(&self.model, &mut self.data);
        report.initial_residual = residuals(&self.model, &self.data).position;
        // Projection needs a factorization; large initial errors need a few rounds.
        let (tol, iters) = match self.drift() {
            DriftControl::Projection {
                tolerance,
                max_iterations,
            } => (tolerance, max_iterations),
            _ => (1e-12, 5),
        };
        for _ in 0..5 {
            forward(&self.model, &mut self.data, None).map_err(|e| e.at(t0))?;
            let r = project(&self.model, &mut self.data, tol, iters);
            report.projected_residual = r;
            if r <= tol {
                break;
            }
        }
        let bg = self.baumgarte();
        forward(&self.model, &mut self.data, bg).map_err(|e| e.at(t0))?;
        self.store_y();
        self.adams.init(t0, &self.y);
        self.update_regimes();
        self.t0 = t0;
        self.next_sample = 0;
        self.initialized = true;
        Ok(report)
    }

    fn store_y(&mut self) {
        let n = self.model.n_q;
        self.y[..n].copy_from_slice(self.data.q.as_slice());
        self.y[n..].copy_from_slice(self.data.qdot.as_slice());
    }

    /// Regimes of all force elements at `data`; true if any changed.
    fn update_regimes(&mut self) -> bool {
        let input = force_input(&self.model, &self.data);
        let mut changed = false;
        for (k, f) in self.model.forces.iter().enumerate() {
            let r = f.regime(&input);
            changed |= r != self.regimes[k];
            self.regimes[k] = r;
        }
        changed
    }

    /// Restart the Adams method at the current point (after an external discontinuity).
    pub fn restart(&mut self) {
        self.adams.restart();
    }

    fn ensure_initialized(&mut self) -> Result<(), SolveError> {
        if !self.initialized {
            self.initialize(&InitOptions::default())?;
        }
        Ok(())
    }

    /// One accepted Adams step. `data` then holds the (projected) state at the step's end.
    pub fn step(&mut self) -> Result<StepInfo, SolveError> {
        self.ensure_initialized()?;
        if self.model.settings.integrator.method != Method::Adams {
            return Err(Failure::Usage(
                "step() drives the Adams integrator; use run() for the reference".into(),
            )
            .at(self.data.t));
        }
        let t = self.adams.t();
        let start = std::time::Instant::now();
        let locate = self.model.settings.integrator.restart_on_regime_change
            && self.model.settings.integrator.locate_events;
        if locate {
            self.adams_start.copy_state_from(&self.adams);
        }
        let mut sys = MbdSystem::new(
            &self.model,
            &mut self.data,
            self.model.settings.integrator.drift,
        );
        let r = self.adams.step(&mut sys);
        let res = sys.max_position_residual;
        self.adams.stats.wall_time += start.elapsed();
        let info = r.map_err(|e| e.at(t))?;
        self.adams.stats.max_position_residual = self.adams.stats.max_position_residual.max(res);
        // `data` is at the end of the step after the final evaluation.
        self.data.t = info.t;
        let settings = &self.model.settings.integrator;
        if !settings.restart_on_regime_change {
            self.update_regimes();
            return Ok(info);
        }
        if settings.locate_events && regimes_left(&self.model, &self.data, &self.regimes).0 {
            if let Some(te) = self.locate_event(t, info.t)? {
                return Ok(StepInfo { t: te, ..info });
            }
        }
        if self.update_regimes() {
            self.adams.restart();
        }
        Ok(info)
    }

    /// The step `[t0, t1]` just taken left a regime: find the first time it does on the
    /// Adams interpolant (Illinois regula falsi on the smallest event function, with the
    /// regime change itself deciding each side; a bisection every fourth iteration bounds
    /// the count), move the integrator back to that time and restart it there. `None` if
    /// the interpolant does not confirm the crossing (the caller restarts at `t1`).
    fn locate_event(&mut self, t0: f64, t1: f64) -> Result<Option<f64>, SolveError> {
        // Below this bracket width the event time is exact for the integrator: a
        // derivative jump misplaced by dt perturbs the solution by O(jump dt^2).
        let tol = 8.0 * f64::EPSILON * t1.abs().max(1.0) + 1e-9 * (t1 - t0);
        let g_end = regimes_left(&self.model, &self.data, &self.regimes).1;
        // At t0 the exact step-start state (the interpolant there differs from it by the
        // step's error, which may flip a regime the previous step ended next to).
        self.yout.copy_from_slice(self.adams_start.y());
        let (left0, g_start) = self.event_at_state(t0);
        if left0 {
            return Ok(None);
        }
        let b = crate::integrator::narrow_event_bracket((t0, t1), (g_start, g_end), tol, |c| {
            Some(self.event_at(c))
        });
        // The interpolant of a step across the discontinuity carries the new law's
        // derivative at t1 back into [t0, b]: roll back to t0 and integrate to b with the
        // old law only (steps limited to end at b), then restart from that solution.
        self.adams.copy_state_from(&self.adams_start);
        let start = std::time::Instant::now();
        let end_tol = 4.0 * f64::EPSILON * b.abs().max(1.0);
        while self.adams.t() < b - end_tol {
            self.adams.limit_step(b - self.adams.t());
            let mut sys = MbdSystem::new(
                &self.model,
                &mut self.data,
                self.model.settings.integrator.drift,
            );
            let t = self.adams.t();
            let r = self.adams.step(&mut sys);
            let res = sys.max_position_residual;
            self.adams.stats.max_position_residual =
                self.adams.stats.max_position_residual.max(res);
            r.map_err(|e| e.at(t))?;
        }
        self.adams.stats.wall_time += start.elapsed();
        let tb = self.adams.t();
        self.data.t = tb;
        if self.update_regimes() {
            self.adams.restart();
            self.adams.stats.events += 1;
        }
        // Else the crossing lies just past `tb`: the next step finds it again.
        Ok(Some(tb))
    }

    /// Kinematics at the interpolated state at `t`: (any regime left since the step
    /// start, the smallest event function).
    fn event_at(&mut self, t: f64) -> (bool, f64) {
        self.adams.interpolate(t, &mut self.yout);
        self.event_at_state(t)
    }

    /// As [`Self::event_at`] for the state in `yout`.
    fn event_at_state(&mut self, t: f64) -> (bool, f64) {
        let n = self.model.n_q;
        self.data.t = t;
        self.data.q.as_mut_slice().copy_from_slice(&self.yout[..n]);
        self.data
            .qdot
            .as_mut_slice()
            .copy_from_slice(&self.yout[n..]);
        crate::dynamics::kinematics(&self.model, &mut self.data);
        regimes_left(&self.model, &self.data, &self.regimes)
    }

    fn sample_time(&self, k: u64) -> f64 {
        self.t0 + k as f64 / self.model.settings.output.sample_rate
    }

    /// Evaluate `data` at the interpolated state `y` (projected if drift control is
    /// projection), for output. The Adams interpolant between two projected step ends
    /// mostly meets the projection tolerance already: then the projection costs one
    /// evaluation of the joints (and renormalizes the Euler parameters), `forward` reuses
    /// it, and `accepted` counts the sample and its residual.
    fn evaluate_sample(
        model: &Model,
        data: &mut Data,
        t: f64,
        y: &[f64],
        resid: &mut (f64, f64),
        accepted: &mut (usize, f64),
    ) -> Result<(), (f64, Failure)> {
        let n = model.n_q;
        data.t = t;
        data.q.as_mut_slice().copy_from_slice(&y[..n]);
        data.qdot.as_mut_slice().copy_from_slice(&y[n..]);
        let bg = match model.settings.integrator.drift {
            DriftControl::Projection {
                tolerance,
                max_iterations,
            } => {
                let p = project_detailed(model, data, tolerance, max_iterations);
                if !p.corrected {
                    accepted.0 += 1;
                    accepted.1 = accepted.1.max(p.position).max(p.velocity);
                }
                None
            }
            DriftControl::Baumgarte { alpha, beta } => Some((alpha, beta)),
            DriftControl::None => None,
        };
        forward(model, data, bg).map_err(|e| (t, e))?;
        let r = residuals(model, data);
        resid.0 = resid.0.max(r.position);
        resid.1 = resid.1.max(r.velocity);
        Ok(())
    }

    /// Sample times still due up to `t_end` (the grid `t0 + k / rate`, plus `t_end`).
    fn due_samples(&self, t_end: f64) -> Vec<f64> {
        let mut v = vec![];
        let mut k = self.next_sample;
        let rate = self.model.settings.output.sample_rate;
        loop {
            let ts = self.sample_time(k);
            if ts > t_end + 1e-9 / rate {
                break;
            }
            v.push(ts.min(t_end));
            k += 1;
        }
        if v.last().is_none_or(|&l| l < t_end - 1e-9 / rate) && t_end > self.data.t {
            v.push(t_end);
        }
        v
    }

    /// Integrate to `t_end`, calling `on_sample` at every output sample (the grid
    /// `t0 + k / sample_rate`, and `t_end`). With the Adams method the state is then at
    /// `t_end` (interpolated and projected); the integrator itself may be slightly past.
    pub fn run<F: FnMut(&Sample) -> Control>(
        &mut self,
        t_end: f64,
        mut on_sample: F,
    ) -> Result<RunReport, SolveError> {
        self.ensure_initialized()?;
        let samples = self.due_samples(t_end);
        match self.model.settings.integrator.method {
            Method::Adams => self.run_adams(t_end, &samples, &mut on_sample),
            m => self.run_reference(m, t_end, &samples, &mut on_sample),
        }
    }

    fn run_adams(
        &mut self,
        _t_end: f64,
        samples: &[f64],
        on_sample: &mut dyn FnMut(&Sample) -> Control,
    ) -> Result<RunReport, SolveError> {
        let start = std::time::Instant::now();
        let wall0 = self.adams.stats.wall_time;
        let max_steps = self.model.settings.integrator.max_steps;
        let steps0 = self.adams.stats.steps;
        let mut emitted = 0;
        let mut stopped = false;
        for &ts in samples {
            while self.adams.t() < ts - 1e-12 * ts.abs().max(1.0) {
                if self.adams.stats.steps - steps0 >= max_steps {
                    return Err(Failure::Usage(format!("step limit {max_steps} reached"))
                        .at(self.adams.t()));
                }
                self.step()?;
            }
            if self.adams.t() == ts {
                self.yout.copy_from_slice(self.adams.y());
            } else {
                self.adams.interpolate(ts, &mut self.yout);
            }
            Self::evaluate_sample(
                &self.model,
                &mut self.data,
                ts,
                &self.yout,
                &mut self.samples_residual,
                &mut self.samples_accepted,
            )
            .map_err(|(t, e)| e.at(t))?;
            emitted += 1;
            self.next_sample += 1;
            let ctl = on_sample(&Sample {
                t: ts,
                model: &self.model,
                data: &self.data,
                step: self.adams.last_step(),
            });
            if ctl == Control::Stop {
                stopped = true;
                break;
            }
        }
        self.adams.stats.wall_time = wall0 + start.elapsed();
        Ok(RunReport {
            t: self.data.t,
            stopped,
            samples: emitted,
            stats: self.stats(),
        })
    }

    fn run_reference(
        &mut self,
        method: Method,
        t_end: f64,
        samples: &[f64],
        on_sample: &mut dyn FnMut(&Sample) -> Control,
    ) -> Result<RunReport, SolveError> {
        let s = self.model.settings.integrator.clone();
        // The same settings as the Adams path (reference.rs module doc).
        let events = match (s.restart_on_regime_change, s.locate_events) {
            (false, _) => reference::EventMode::Ignore,
            (true, false) => reference::EventMode::RestartAtStepEnd,
            (true, true) => reference::EventMode::Locate,
        };
        let t0 = self.data.t;
        self.store_y();
        let y0 = self.y.clone();
        let mut emitted = 0usize;
        let mut resid = self.samples_residual;
        let result = {
            let mut hook = |model: &Model,
                            data: &mut Data,
                            t: f64,
                            y: &[f64]|
             -> Result<bool, (f64, Failure)> {
                let n = model.n_q;
                data.t = t;
                data.q.as_mut_slice().copy_from_slice(&y[..n]);
                data.qdot.as_mut_slice().copy_from_slice(&y[n..]);
                let bg = match s.drift {
                    DriftControl::Baumgarte { alpha, beta } => Some((alpha, beta)),
                    _ => None,
                };
                forward(model, data, bg).map_err(|e| (t, e))?;
                let r = residuals(model, data);
                resid.0 = resid.0.max(r.position);
                resid.1 = resid.1.max(r.velocity);
                emitted += 1;
                Ok(on_sample(&Sample {
                    t,
                    model,
                    data,
                    step: StepInfo {
                        t,
                        h: 0.0,
                        order: 0,
                    },
                }) == Control::Continue)
            };
            reference::run(
                &self.model,
                &mut self.data,
                method,
                s.rtol,
                s.atol,
                s.h_max,
                s.max_steps,
                s.drift,
                t0,
                &y0,
                t_end,
                samples,
                &mut hook,
                events,
                &mut self.regimes,
            )
        };
        self.samples_residual = resid;
        let (y, t, stats, stopped) = result.map_err(|(t, e)| e.at(t))?;
        let wall = self.reference_stats.wall_time + stats.wall_time;
        self.reference_stats = Stats {
            steps: self.reference_stats.steps + stats.steps,
            rejected_steps: self.reference_stats.rejected_steps + stats.rejected_steps,
            function_evaluations: self.reference_stats.function_evaluations
                + stats.function_evaluations,
            restarts: self.reference_stats.restarts + stats.restarts,
            events: self.reference_stats.events + stats.events,
            wall_time: wall,
            ..self.reference_stats.clone()
        };
        self.next_sample += emitted as u64;
        self.y.copy_from_slice(&y);
        self.data.t = t;
        Ok(RunReport {
            t,
            stopped,
            samples: emitted,
            stats: self.stats(),
        })
    }
}
