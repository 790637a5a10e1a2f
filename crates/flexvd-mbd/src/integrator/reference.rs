//! The independent reference integrator: Dormand-Prince DOP853 or DOPRI5 from the
//! `differential-equations` crate (not our code), on the same `y = [q; qdot]` system.
//! One-step methods cannot take a projection between steps without a restart, so the
//! reference uses the model's Baumgarte setting if given, else no drift control (at the
//! tight tolerances a reference runs with, drift stays at the tolerance level).
//! This path is for validation: the crate allocates its own state vectors.

use crate::data::Data;
use crate::error::Failure;
use crate::integrator::Stats;
use crate::model::Model;
use crate::settings::{DriftControl, Method};
use crate::system::MbdSystem;
use differential_equations::control::ControlFlag;
use differential_equations::interpolate::Interpolation;
use differential_equations::ode::{ODE, solve_ode};
use differential_equations::prelude::ExplicitRungeKutta;
use differential_equations::solout::Solout;
use differential_equations::solution::Solution;
use std::cell::RefCell;

struct Shared<'a> {
    model: &'a Model,
    data: RefCell<&'a mut Data>,
    drift: DriftControl,
    failure: RefCell<Option<(f64, Failure)>>,
}

impl ODE<f64, Vec<f64>> for Shared<'_> {
    fn diff(&self, t: f64, y: &Vec<f64>, dydt: &mut Vec<f64>) {
        let mut data = self.data.borrow_mut();
        let mut sys = MbdSystem::new(self.model, &mut data, self.drift);
        if let Err(e) = crate::integrator::OdeSystem::rhs(&mut sys, t, y, dydt) {
            dydt.iter_mut().for_each(|v| *v = f64::NAN);
            let mut f = self.failure.borrow_mut();
            if f.is_none() && !matches!(e, Failure::NonFinite { .. }) {
                *f = Some((t, e));
            }
        }
    }
}

/// Per-sample hook of the driver: `(t, y) -> keep going?`.
pub type SampleFn<'s> =
    dyn FnMut(&Model, &mut Data, f64, &[f64]) -> Result<bool, (f64, Failure)> + 's;

struct Sampler<'a, 'b, 's> {
    shared: &'b Shared<'a>,
    samples: &'b [f64],
    next: usize,
    on_sample: &'b mut SampleFn<'s>,
    error: Option<(f64, Failure)>,
}

impl Solout<f64, Vec<f64>> for Sampler<'_, '_, '_> {
    fn solout<I>(
        &mut self,
        t_curr: f64,
        _t_prev: f64,
        y_curr: &Vec<f64>,
        _y_prev: &Vec<f64>,
        interpolator: &mut I,
        _solution: &mut Solution<f64, Vec<f64>>,
    ) -> ControlFlag<f64, Vec<f64>>
    where
        I: Interpolation<f64, Vec<f64>> + ?Sized,
    {
        if self.shared.failure.borrow().is_some() {
            return ControlFlag::Terminate;
        }
        while self.next < self.samples.len()
            && self.samples[self.next] <= t_curr + 1e-12 * t_curr.abs().max(1.0)
        {
            let ts = self.samples[self.next];
            let y = if (ts - t_curr).abs() <= 1e-14 * t_curr.abs().max(1.0) {
                y_curr.clone()
            } else {
                match interpolator.interpolate(ts) {
                    Ok(y) => y,
                    Err(_) => y_curr.clone(),
                }
            };
            self.next += 1;
            let mut data = self.shared.data.borrow_mut();
            match (self.on_sample)(self.shared.model, &mut data, ts, &y) {
                Ok(true) => {}
                Ok(false) => return ControlFlag::Terminate,
                Err(e) => {
                    self.error = Some(e);
                    return ControlFlag::Terminate;
                }
            }
        }
        ControlFlag::Continue
    }
}

/// Integrate from `t0, y0` to `t_end`, calling `on_sample` at each of `samples` (sorted,
/// within `[t0, t_end]`). Returns the final state and statistics.
#[allow(clippy::too_many_arguments)]
pub fn run(
    model: &Model,
    data: &mut Data,
    method: Method,
    rtol: f64,
    atol: f64,
    h_max: f64,
    max_steps: usize,
    drift: DriftControl,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    samples: &[f64],
    on_sample: &mut SampleFn<'_>,
) -> Result<(Vec<f64>, f64, Stats, bool), (f64, Failure)> {
    let drift = match drift {
        DriftControl::Projection { .. } => DriftControl::None,
        d => d,
    };
    let shared = Shared {
        model,
        data: RefCell::new(data),
        drift,
        failure: RefCell::new(None),
    };
    let mut sampler = Sampler {
        shared: &shared,
        samples,
        next: 0,
        on_sample,
        error: None,
    };
    let start = std::time::Instant::now();
    let y0 = y0.to_vec();
    let h_max = if h_max.is_finite() {
        h_max
    } else {
        (t_end - t0).abs()
    };
    let result = match method {
        Method::Dopri5 => {
            let mut m = ExplicitRungeKutta::dopri5()
                .rtol(rtol)
                .atol(atol)
                .h_max(h_max)
                .max_steps(max_steps);
            solve_ode(&mut m, &shared, t0, t_end, &y0, &mut sampler)
        }
        _ => {
            let mut m = ExplicitRungeKutta::dop853()
                .rtol(rtol)
                .atol(atol)
                .h_max(h_max)
                .max_steps(max_steps);
            solve_ode(&mut m, &shared, t0, t_end, &y0, &mut sampler)
        }
    };
    if let Some(e) = shared.failure.borrow_mut().take() {
        return Err(e);
    }
    if let Some(e) = sampler.error.take() {
        return Err(e);
    }
    let stopped = sampler.next < samples.len();
    match result {
        Ok(sol) => {
            let stats = Stats {
                steps: sol.steps.accepted,
                rejected_steps: sol.steps.rejected,
                function_evaluations: sol.evals.function,
                wall_time: start.elapsed(),
                ..Stats::default()
            };
            let t_last = if stopped {
                samples[sampler.next.saturating_sub(1)]
            } else {
                t_end
            };
            let data = shared.data.into_inner();
            let mut y = vec![0.0; 2 * model.n_q];
            y[..model.n_q].copy_from_slice(data.q.as_slice());
            y[model.n_q..].copy_from_slice(data.qdot.as_slice());
            Ok((y, t_last, stats, stopped))
        }
        Err(e) => {
            use differential_equations::error::Error as E;
            Err(match e {
                E::StepSize { t, .. } => (t, Failure::StepSizeTooSmall { h: 0.0, h_min: 0.0 }),
                E::MaxSteps { t, .. } => (
                    t,
                    Failure::Reference(format!("step limit {max_steps} reached")),
                ),
                other => (
                    t0,
                    Failure::Reference(format!("{other:?}").chars().take(300).collect()),
                ),
            })
        }
    }
}
