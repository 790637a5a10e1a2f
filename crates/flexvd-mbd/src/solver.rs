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
use crate::tree::TreeFactor;
use nalgebra::{DMatrix, DVector};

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
    st: Stepper,
    /// The output samples' evaluation data (`Self::run`, Adams).
    sample_data: Data,
    /// `data()` is `sample_data` (after an Adams run), not the steps' data.
    shows_sample: bool,
    y: Vec<f64>,
    /// The serial run's sample hand-over from the steps to the samples.
    job: Job,
    /// Run the Adams steps on a thread of their own beside the samples' evaluation.
    sample_thread: bool,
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

/// What evaluating and emitting the output samples changes.
struct SampleSide<'a> {
    model: &'a Model,
    data: &'a mut Data,
    residual: &'a mut (f64, f64),
    accepted: &'a mut (usize, f64),
    /// Index of the next sample on the grid `t0 + k / rate`.
    next: &'a mut u64,
    t0: f64,
}

impl SampleSide<'_> {
    /// Evaluates the sample from its interpolated state: projected onto the constraints
    /// (drift control by projection) with the latest step's factorization that came with
    /// it, then `forward`. (Before the step thread, a second sample within one step reused
    /// the first sample's factorization instead; that changes a corrected sample by
    /// round-off at most, and the paper and ride logs came out byte-identical.) The interpolant between two
    /// projected step ends mostly meets the tolerance already: then the projection costs
    /// one evaluation of the joints (and renormalizes the Euler parameters), `forward`
    /// reuses it, and `accepted` counts the sample and its residual. Then the callback.
    fn emit(
        &mut self,
        job: &mut Job,
        on_sample: &mut dyn FnMut(&Sample) -> Control,
    ) -> Result<Control, SolveError> {
        let (model, data) = (self.model, &mut *self.data);
        let (t, y, step) = (job.t, &job.y, job.step);
        let n = model.n_q;
        data.t = t;
        data.q.as_mut_slice().copy_from_slice(&y[..n]);
        data.qdot.as_mut_slice().copy_from_slice(&y[n..]);
        if let DriftControl::Projection {
            tolerance,
            max_iterations,
        } = model.settings.integrator.drift
        {
            job.factor.copy_into(data);
            let p = project_detailed(model, data, tolerance, max_iterations);
            if !p.corrected {
                self.accepted.0 += 1;
                self.accepted.1 = self.accepted.1.max(p.position).max(p.velocity);
            }
        }
        let bg = match model.settings.integrator.drift {
            DriftControl::Baumgarte { alpha, beta } => Some((alpha, beta)),
            _ => None,
        };
        forward(model, data, bg).map_err(|e| e.at(t))?;
        let r = residuals(model, data);
        self.residual.0 = self.residual.0.max(r.position);
        self.residual.1 = self.residual.1.max(r.velocity);
        // An end time off the grid is a sample of its own, not the grid's next one.
        let rate = model.settings.output.sample_rate;
        let on_grid = self.t0 + *self.next as f64 / rate;
        if (t - on_grid).abs() <= 1e-9 / rate {
            *self.next += 1;
        }
        Ok(on_sample(&Sample {
            t,
            model: self.model,
            data: self.data,
            step,
        }))
    }
}

/// A sample the step thread interpolated: its time, state `[q, qdot]` (not projected yet),
/// the step it lies in, and the steps' factorization at that moment (the latest step's),
/// which the sample's projection reuses as it would in the steps' data.
#[derive(Debug, Clone)]
struct Job {
    t: f64,
    y: Vec<f64>,
    step: StepInfo,
    factor: Factor,
    /// The step thread's integrator and force regimes at this sample (threaded runs
    /// only; see [`Stepper::rewind_to`]).
    adams: Option<Box<Adams>>,
    regimes: Vec<u32>,
}

impl Job {
    /// A job for `model`; with room for the step thread's state if `adams` is given.
    fn new(model: &Model, adams: Option<&Adams>) -> Self {
        let d = Data::new(model);
        Self {
            t: 0.0,
            y: vec![0.0; 2 * model.n_q],
            step: StepInfo::default(),
            factor: Factor {
                schur: d.schur,
                y_i: d.y_i,
                y_j: d.y_j,
                tree: d.tree,
                valid: false,
                tree_factor: false,
            },
            adams: adams.map(|a| Box::new(a.clone())),
            regimes: vec![0; model.forces.len()],
        }
    }
}

/// What the projection reads of a `forward`: the Schur complement's factor and the
/// bodies' `P J^T` blocks (`Data::schur`, `y_i`, `y_j`), or the tree elimination's
/// factor (`Data::tree`); `factor_valid`, `tree_factor`. Only the valid kind is copied.
#[derive(Debug, Clone)]
struct Factor {
    schur: DMatrix<f64>,
    y_i: Vec<DMatrix<f64>>,
    y_j: Vec<DMatrix<f64>>,
    tree: TreeFactor,
    valid: bool,
    tree_factor: bool,
}

impl Factor {
    /// Copies `data`'s (the same model: the same sizes).
    fn copy_from(&mut self, data: &Data) {
        self.valid = data.factor_valid;
        self.tree_factor = data.tree_factor;
        if data.tree_factor {
            self.tree.copy_from(&data.tree);
            return;
        }
        copy_blocks(
            [&mut self.schur]
                .into_iter()
                .chain(&mut self.y_i)
                .chain(&mut self.y_j),
            [&data.schur].into_iter().chain(&data.y_i).chain(&data.y_j),
        );
    }

    /// Gives `data` this factorization.
    fn copy_into(&self, data: &mut Data) {
        data.factor_valid = self.valid;
        data.tree_factor = self.tree_factor;
        if self.tree_factor {
            data.tree.copy_from(&self.tree);
            return;
        }
        copy_blocks(
            [&mut data.schur]
                .into_iter()
                .chain(&mut data.y_i)
                .chain(&mut data.y_j),
            [&self.schur].into_iter().chain(&self.y_i).chain(&self.y_j),
        );
    }
}

/// Copies matrices of equal sizes pairwise, as slices (nalgebra's `copy_from` walks the
/// entries one by one), allocating nothing.
fn copy_blocks<'a>(
    to: impl Iterator<Item = &'a mut DMatrix<f64>>,
    from: impl Iterator<Item = &'a DMatrix<f64>>,
) {
    for (t, f) in to.zip(from) {
        t.as_mut_slice().copy_from_slice(f.as_slice());
    }
}

/// What a run has emitted so far.
#[derive(Debug, Default)]
struct Emitted {
    /// The step count at the run's start (the step limit counts from it).
    steps0: usize,
    count: usize,
    stopped: bool,
    /// The last evaluation was a sample's that failed (then `data()` shows it).
    sample_failed: bool,
    /// A step failed (then `data()` shows the failed step's evaluation).
    step_failed: bool,
}

/// Samples per hand-over from the step thread to the calling thread: a hand-over wakes
/// the other thread (tens of microseconds on a virtual machine, per sample that would be
/// as much as the sample's state costs).
const BATCH_SAMPLES: usize = 8;

/// Batches the step thread may run ahead of the calling thread's evaluation: enough to
/// ride over the evaluation's jitter, few enough that a stopped run has not integrated far
/// past its last sample.
const QUEUED_BATCHES: usize = 4;

/// Sets the flag when dropped: the calling thread's side of a threaded run tells the step
/// thread to stop however it leaves (also by a panic of the callback).
struct StopOnDrop<'a>(&'a std::sync::atomic::AtomicBool);

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

/// A batch of samples' states from the step thread; `error` ends the run after them.
#[derive(Debug)]
struct Batch {
    jobs: Vec<Job>,
    len: usize,
    error: Option<SolveError>,
}

impl Batch {
    fn new(model: &Model, adams: &Adams) -> Self {
        Self {
            jobs: (0..BATCH_SAMPLES)
                .map(|_| Job::new(model, Some(adams)))
                .collect(),
            len: 0,
            error: None,
        }
    }
}

/// Below this many samples in a run the step thread's start costs more than it saves.
const MIN_THREADED_SAMPLES: usize = 8;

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
        let sample_data = Data::new(&model);
        let job = Job::new(&model, None);
        Self {
            model,
            st: Stepper {
                data,
                adams_start: adams.clone(),
                adams,
                yout: vec![0.0; n],
                regimes: vec![0; nf],
            },
            sample_data,
            shows_sample: false,
            y: vec![0.0; n],
            job,
            sample_thread: std::thread::available_parallelism().is_ok_and(|n| n.get() > 1),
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

    /// The latest evaluation: the last output sample's after a run (Adams), else the
    /// latest step's.
    pub fn data(&self) -> &Data {
        if self.shows_sample {
            &self.sample_data
        } else {
            &self.st.data
        }
    }
    pub fn t(&self) -> f64 {
        self.data().t
    }
    /// Statistics of the active integrator (Adams or reference), wall time included.
    pub fn stats(&self) -> Stats {
        let mut s = if self.model.settings.integrator.method == Method::Adams {
            self.st.adams.stats.clone()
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
        energy(&self.model, self.data())
    }
    pub fn residuals(&self) -> Residuals {
        residuals(&self.model, self.data())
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
        let t0 = self.t();
        self.shows_sample = false;
        let mut report = InitReport::default();
        match &opts.start_positions {
            Some(q) if q.len() != self.model.q0.len() => {
                return Err(Failure::BadStart {
                    got: q.len(),
                    expected: self.model.q0.len(),
                }
                .at(t0));
            }
            Some(q) => self.st.data.q.copy_from(q),
            None => self.st.data.q.copy_from(&self.model.q0),
        }
        self.st.data.qdot.copy_from(&self.model.qdot0);
        if let Some(eq) = &opts.equilibrium {
            let r = equilibrium::solve(&self.model, &mut self.st.data, eq).map_err(|e| e.at(t0))?;
            report.equilibrium = Some(r);
            self.st.data.qdot.copy_from(&self.model.qdot0);
        }
        crate::dynamics::kinematics(&self.model, &mut self.st.data);
        crate::dynamics::constraints(&self.model, &mut self.st.data);
        report.initial_residual = residuals(&self.model, &self.st.data).position;
        // Projection needs a factorization; large initial errors need a few rounds.
        let (tol, iters) = match self.drift() {
            DriftControl::Projection {
                tolerance,
                max_iterations,
            } => (tolerance, max_iterations),
            _ => (1e-12, 5),
        };
        for _ in 0..5 {
            forward(&self.model, &mut self.st.data, None).map_err(|e| e.at(t0))?;
            let r = project(&self.model, &mut self.st.data, tol, iters);
            report.projected_residual = r;
            if r <= tol {
                break;
            }
        }
        let bg = self.baumgarte();
        forward(&self.model, &mut self.st.data, bg).map_err(|e| e.at(t0))?;
        self.store_y();
        self.st.adams.init(t0, &self.y);
        self.st.update_regimes(&self.model);
        self.t0 = t0;
        self.next_sample = 0;
        self.initialized = true;
        Ok(report)
    }

    fn store_y(&mut self) {
        let n = self.model.n_q;
        let d = if self.shows_sample {
            &self.sample_data
        } else {
            &self.st.data
        };
        self.y[..n].copy_from_slice(d.q.as_slice());
        self.y[n..].copy_from_slice(d.qdot.as_slice());
    }

    /// One accepted Adams step. `data` then holds the (projected) state at the step's end.
    pub fn step(&mut self) -> Result<StepInfo, SolveError> {
        self.ensure_initialized()?;
        if self.model.settings.integrator.method != Method::Adams {
            return Err(Failure::Usage(
                "step() drives the Adams integrator; use run() for the reference".into(),
            )
            .at(self.t()));
        }
        self.shows_sample = false;
        self.st.step(&self.model)
    }

    /// Whether `run` takes the Adams steps on a thread of their own while the calling
    /// thread evaluates the output samples and calls the callback (the default where the
    /// machine has more than one core), or does both on the calling thread. The results
    /// are the same bit for bit either way, the samples, the statistics and where a
    /// stopped run stands (`tests/sample_thread.rs`); the thread pays where cores are
    /// idle, not in a sweep that already runs a job per core.
    pub fn set_sample_thread(&mut self, on: bool) {
        self.sample_thread = on;
    }

    /// Whether `run` takes the Adams steps on a thread of their own (see
    /// [`Self::set_sample_thread`]).
    pub fn sample_thread(&self) -> bool {
        self.sample_thread
    }

    /// Restart the Adams method at the current point (after an external discontinuity).
    pub fn restart(&mut self) {
        self.st.adams.restart();
    }

    fn ensure_initialized(&mut self) -> Result<(), SolveError> {
        if !self.initialized {
            self.initialize(&InitOptions::default())?;
        }
        Ok(())
    }

    fn sample_time(&self, k: u64) -> f64 {
        self.t0 + k as f64 / self.model.settings.output.sample_rate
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
        if v.last().is_none_or(|&l| l < t_end - 1e-9 / rate) && t_end > self.t() {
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
        let wall0 = self.st.adams.stats.wall_time;
        let mut out = Emitted {
            steps0: self.st.adams.stats.steps,
            ..Default::default()
        };
        let result = if samples.is_empty() {
            Ok(())
        } else if self.sample_thread && samples.len() >= MIN_THREADED_SAMPLES {
            self.run_adams_threaded(samples, on_sample, &mut out)
        } else {
            self.run_adams_serial(samples, on_sample, &mut out)
        };
        // `data()` shows the last evaluation: the last sample's, or the failed step's.
        if out.step_failed {
            self.shows_sample = false;
        } else if out.count > 0 || out.sample_failed {
            self.shows_sample = true;
        }
        self.st.adams.stats.wall_time = wall0 + start.elapsed();
        result?;
        Ok(RunReport {
            t: self.t(),
            stopped: out.stopped,
            samples: out.count,
            stats: self.stats(),
        })
    }

    /// The sample side of the solver, apart from the steps' (`Stepper`).
    /// And the serial run's job.
    fn sample_side(&mut self) -> (&mut Stepper, SampleSide<'_>, &mut Job) {
        (
            &mut self.st,
            SampleSide {
                model: &self.model,
                data: &mut self.sample_data,
                residual: &mut self.samples_residual,
                accepted: &mut self.samples_accepted,
                next: &mut self.next_sample,
                t0: self.t0,
            },
            &mut self.job,
        )
    }

    /// Steps and samples on the calling thread, one after the other.
    fn run_adams_serial(
        &mut self,
        samples: &[f64],
        on_sample: &mut dyn FnMut(&Sample) -> Control,
        out: &mut Emitted,
    ) -> Result<(), SolveError> {
        let (st, mut side, job) = self.sample_side();
        for &ts in samples {
            st.advance_to(side.model, ts, out.steps0)
                .inspect_err(|_| out.step_failed = true)?;
            st.sample_state(side.model, ts, job, false);
            out.sample_failed = true;
            let ctl = side.emit(job, on_sample)?;
            out.sample_failed = false;
            out.count += 1;
            if ctl == Control::Stop {
                out.stopped = true;
                break;
            }
        }
        Ok(())
    }

    /// The Adams steps on a scoped thread of their own, which also interpolates each
    /// sample's state ([`Stepper::sample_state`], with the step's factorization for its
    /// projection) and queues it, in batches of `BATCH_SAMPLES` (each hand-over wakes the
    /// other thread, which costs more than a sample's state on a virtual machine) at most
    /// `QUEUED_BATCHES` ahead; the batches go back and forth, so the steady state
    /// allocates nothing. The calling thread projects and evaluates the samples in order
    /// and calls the callback. Both do the serial run's operations on the serial run's
    /// numbers, so every sample is the serial one bit for bit. A step failure arrives in
    /// its place, after every sample before it. When the callback stops (or a sample's
    /// evaluation fails), the step thread stops at its next step or sample and is then
    /// rewound to the state it had when it handed over that sample (each job carries a
    /// copy), so that the solver stands where the serial run would.
    fn run_adams_threaded(
        &mut self,
        samples: &[f64],
        on_sample: &mut dyn FnMut(&Sample) -> Control,
        out: &mut Emitted,
    ) -> Result<(), SolveError> {
        use std::sync::atomic::{AtomicBool, Ordering};
        use std::sync::mpsc::sync_channel;
        let stop = AtomicBool::new(false);
        let (full_tx, full_rx) = sync_channel::<Batch>(QUEUED_BATCHES);
        let (free_tx, free_rx) = sync_channel::<Batch>(QUEUED_BATCHES + 2);
        for _ in 0..QUEUED_BATCHES + 2 {
            free_tx
                .send(Batch::new(&self.model, &self.st.adams))
                .expect("the channel has room for every batch");
        }
        let free_tx = Some(free_tx);
        let mut failure = None;
        // The job of the sample the callback stopped at (or whose evaluation failed).
        let mut rewind: Option<Job> = None;
        let (st, mut side, _) = self.sample_side();
        let model = side.model;
        let stop_flag = &stop;
        let steps0 = out.steps0;
        std::thread::scope(|scope| {
            let steps = scope.spawn(move || {
                let Ok(mut batch) = free_rx.recv() else {
                    return;
                };
                for &ts in samples {
                    if stop_flag.load(Ordering::Relaxed) {
                        break;
                    }
                    if let Err(e) = st.advance_to_or_stop(model, ts, steps0, stop_flag) {
                        batch.error = Some(e);
                        break;
                    }
                    if stop_flag.load(Ordering::Relaxed) {
                        break;
                    }
                    st.sample_state(model, ts, &mut batch.jobs[batch.len], true);
                    batch.len += 1;
                    if batch.len == BATCH_SAMPLES {
                        if full_tx.send(batch).is_err() {
                            return;
                        }
                        let Ok(b) = free_rx.recv() else { return };
                        batch = b;
                    }
                }
                if batch.len > 0 || batch.error.is_some() {
                    let _ = full_tx.send(batch);
                }
            });
            // Owned here, so that a panicking callback drops them on its way out: the step
            // thread then fails to hand over, returns, and the scope can join it.
            let (full_rx, mut free_tx) = (full_rx, free_tx);
            // And tells the step thread to stop at its next step (a panicking callback too).
            let _stop_on_exit = StopOnDrop(stop_flag);
            // Ends when the step thread has dropped its sender (done, failed or stopped).
            for mut batch in full_rx.iter() {
                for job in batch.jobs[..batch.len].iter_mut() {
                    if out.stopped || failure.is_some() {
                        break;
                    }
                    out.sample_failed = true;
                    match side.emit(job, on_sample) {
                        Ok(ctl) => {
                            out.sample_failed = false;
                            out.count += 1;
                            if ctl == Control::Stop {
                                out.stopped = true;
                                stop.store(true, Ordering::Relaxed);
                                free_tx = None;
                                rewind = Some(job.clone());
                            }
                        }
                        Err(e) => {
                            failure = Some(e);
                            stop.store(true, Ordering::Relaxed);
                            free_tx = None;
                            rewind = Some(job.clone());
                        }
                    }
                }
                if let Some(e) = batch.error.take() {
                    if !out.stopped && failure.is_none() {
                        out.step_failed = true;
                        failure = Some(e);
                    }
                }
                batch.len = 0;
                if let Some(tx) = &free_tx {
                    let _ = tx.send(batch);
                }
            }
            // A panic of the step thread comes back as itself (the scope would replace it
            // by a message of its own).
            if let Err(payload) = steps.join() {
                std::panic::resume_unwind(payload);
            }
        });
        // The step thread went on past the sample the run ended at: back to where it was
        // then, as the serial run is (the same state, statistics and next steps).
        if let Some(job) = rewind {
            self.st.rewind_to(&job);
        }
        failure.map_or(Ok(()), Err)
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
        let t0 = self.t();
        self.store_y();
        self.shows_sample = false;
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
                &mut self.st.data,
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
                &mut self.st.regimes,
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
        // An end time off the grid is a sample of its own, not the grid's next one.
        let rate = self.model.settings.output.sample_rate;
        for &t in &samples[..emitted.min(samples.len())] {
            if (t - self.sample_time(self.next_sample)).abs() <= 1e-9 / rate {
                self.next_sample += 1;
            }
        }
        self.y.copy_from_slice(&y);
        self.st.data.t = t;
        Ok(RunReport {
            t,
            stopped,
            samples: emitted,
            stats: self.stats(),
        })
    }
}

/// What the Adams steps change: the integrator, its event rollback copy, the evaluation
/// data of the steps and the force elements' regimes. Apart from the solver's other state
/// so that the steps can run on their own thread while the output samples are evaluated
/// (`Solver::run`).
struct Stepper {
    data: Data,
    adams: Adams,
    /// The Adams state at the start of the current step (to roll back to at an event).
    adams_start: Adams,
    /// Interpolated states for event location.
    yout: Vec<f64>,
    regimes: Vec<u32>,
}

impl Stepper {
    /// Steps until the integrator has reached `ts` (the step limit counts from `steps0`).
    fn advance_to(&mut self, model: &Model, ts: f64, steps0: usize) -> Result<(), SolveError> {
        self.advance_to_or_stop(
            model,
            ts,
            steps0,
            &std::sync::atomic::AtomicBool::new(false),
        )
    }

    /// As [`Self::advance_to`], returning early (Ok) once `stop` is set.
    fn advance_to_or_stop(
        &mut self,
        model: &Model,
        ts: f64,
        steps0: usize,
        stop: &std::sync::atomic::AtomicBool,
    ) -> Result<(), SolveError> {
        let max_steps = model.settings.integrator.max_steps;
        while self.adams.t() < ts - 1e-12 * ts.abs().max(1.0) {
            if stop.load(std::sync::atomic::Ordering::Relaxed) {
                return Ok(());
            }
            if self.adams.stats.steps - steps0 >= max_steps {
                return Err(
                    Failure::Usage(format!("step limit {max_steps} reached")).at(self.adams.t())
                );
            }
            self.step(model)?;
        }
        Ok(())
    }

    /// The output sample's state `[q, qdot]` at `ts` within the last step (its end
    /// exactly if `ts` is it): the Adams interpolant (the method's own polynomial), with
    /// the latest step's factorization for its projection ([`SampleSide::emit`]).
    /// With `snapshot` (the step thread), the job also keeps the integrator's state and
    /// the force regimes, for [`Self::rewind_to`].
    fn sample_state(&mut self, model: &Model, ts: f64, job: &mut Job, snapshot: bool) {
        job.t = ts;
        job.step = self.adams.last_step();
        if snapshot && let Some(a) = job.adams.as_mut() {
            a.copy_state_from(&self.adams);
            a.stats = self.adams.stats.clone();
            job.regimes.copy_from_slice(&self.regimes);
        }
        if self.adams.t() == ts {
            job.y.copy_from_slice(self.adams.y());
        } else {
            self.adams.interpolate(ts, &mut job.y);
        }
        if matches!(
            model.settings.integrator.drift,
            DriftControl::Projection { .. }
        ) {
            job.factor.copy_from(&self.data);
        }
    }

    /// Back to the state the step thread had when it handed over `job` (taken with
    /// `snapshot`): the integrator (its statistics too), the force regimes and the
    /// factorization the next sample's projection reads. What else the steps' data holds
    /// is recomputed by the next step (its caches are keyed on the state's bits).
    fn rewind_to(&mut self, job: &Job) {
        let Some(a) = job.adams.as_ref() else {
            return;
        };
        self.adams.copy_state_from(a);
        self.adams.stats = a.stats.clone();
        self.regimes.copy_from_slice(&job.regimes);
        job.factor.copy_into(&mut self.data);
    }

    /// Regimes of all force elements at `data`; true if any changed.
    fn update_regimes(&mut self, model: &Model) -> bool {
        let input = force_input(model, &self.data);
        let mut changed = false;
        for (k, f) in model.forces.iter().enumerate() {
            let r = f.regime(&input);
            changed |= r != self.regimes[k];
            self.regimes[k] = r;
        }
        changed
    }

    /// One accepted Adams step. `data` then holds the (projected) state at the step's end.
    fn step(&mut self, model: &Model) -> Result<StepInfo, SolveError> {
        let t = self.adams.t();
        let start = std::time::Instant::now();
        let locate = model.settings.integrator.restart_on_regime_change
            && model.settings.integrator.locate_events;
        if locate {
            self.adams_start.copy_step_state_from(&self.adams);
        }
        let mut sys = MbdSystem::new(model, &mut self.data, model.settings.integrator.drift);
        let r = self.adams.step(&mut sys);
        let res = sys.max_position_residual;
        self.adams.stats.wall_time += start.elapsed();
        let info = r.map_err(|e| e.at(t))?;
        self.adams.stats.max_position_residual = self.adams.stats.max_position_residual.max(res);
        // `data` is at the end of the step after the final evaluation.
        self.data.t = info.t;
        let settings = &model.settings.integrator;
        if !settings.restart_on_regime_change {
            self.update_regimes(model);
            return Ok(info);
        }
        if settings.locate_events && regimes_left(model, &self.data, &self.regimes).0 {
            if let Some(te) = self.locate_event(model, t, info.t)? {
                return Ok(StepInfo { t: te, ..info });
            }
        }
        if self.update_regimes(model) {
            self.adams.restart();
        }
        Ok(info)
    }

    /// The step `[t0, t1]` just taken left a regime: find the first time it does on the
    /// Adams interpolant (Illinois regula falsi on the smallest event function, with the
    /// regime change itself deciding each side; a bisection every fourth iteration bounds
    /// the count), move the integrator back to that time and restart it there. `None` if
    /// the interpolant does not confirm the crossing (the caller restarts at `t1`).
    fn locate_event(&mut self, model: &Model, t0: f64, t1: f64) -> Result<Option<f64>, SolveError> {
        // Below this bracket width the event time is exact for the integrator: a
        // derivative jump misplaced by dt perturbs the solution by O(jump dt^2).
        let tol = 8.0 * f64::EPSILON * t1.abs().max(1.0) + 1e-9 * (t1 - t0);
        let g_end = regimes_left(model, &self.data, &self.regimes).1;
        // At t0 the exact step-start state (the interpolant there differs from it by the
        // step's error, which may flip a regime the previous step ended next to).
        self.yout.copy_from_slice(self.adams_start.y());
        let (left0, g_start) = self.event_at_state(model, t0);
        if left0 {
            return Ok(None);
        }
        let b = crate::integrator::narrow_event_bracket((t0, t1), (g_start, g_end), tol, |c| {
            Some(self.event_at(model, c))
        });
        // The interpolant of a step across the discontinuity carries the new law's
        // derivative at t1 back into [t0, b]: roll back to t0 and integrate to b with the
        // old law only (steps limited to end at b), then restart from that solution.
        self.adams.copy_step_state_from(&self.adams_start);
        let start = std::time::Instant::now();
        let end_tol = 4.0 * f64::EPSILON * b.abs().max(1.0);
        while self.adams.t() < b - end_tol {
            self.adams.limit_step(b - self.adams.t());
            let mut sys = MbdSystem::new(model, &mut self.data, model.settings.integrator.drift);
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
        if self.update_regimes(model) {
            self.adams.restart();
            self.adams.stats.events += 1;
        }
        // Else the crossing lies just past `tb`: the next step finds it again.
        Ok(Some(tb))
    }

    /// Kinematics at the interpolated state at `t`: (any regime left since the step
    /// start, the smallest event function).
    fn event_at(&mut self, model: &Model, t: f64) -> (bool, f64) {
        self.adams.interpolate(t, &mut self.yout);
        self.event_at_state(model, t)
    }

    /// As [`Self::event_at`] for the state in `yout`.
    fn event_at_state(&mut self, model: &Model, t: f64) -> (bool, f64) {
        let n = model.n_q;
        self.data.t = t;
        self.data.q.as_mut_slice().copy_from_slice(&self.yout[..n]);
        self.data
            .qdot
            .as_mut_slice()
            .copy_from_slice(&self.yout[n..]);
        crate::dynamics::kinematics(model, &mut self.data);
        regimes_left(model, &self.data, &self.regimes)
    }
}
