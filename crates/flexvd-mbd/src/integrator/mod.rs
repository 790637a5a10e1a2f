//! Time integrators over a generic first-order system `y' = f(t, y)` with an optional
//! projection hook, their statistics, and the multibody system adapter.

pub mod adams;
pub mod reference;
pub mod stability;

use crate::error::Failure;

/// Narrows the bracket of an event (a regime change: a road kink, tire lift-off, a bump
/// stop) for both integrators' dense output: the old regime holds at `a` (event function
/// `ga > 0`), not at `b` (`gb < 0`). `event(t)` says whether the state at `t` has left the
/// regimes and gives the smallest event function there, or `None` when the dense output
/// cannot be evaluated (the bracket found so far is kept). Illinois regula falsi, the
/// regime change itself deciding each side, a bisection every fourth iteration to bound
/// the count; stops when the bracket is narrower than `tol`. Returns the right end: the
/// first time known to be past the event. Hand-written: the root finders of the crates we
/// use do not take a side decision separate from the function's sign.
pub(crate) fn narrow_event_bracket(
    (mut a, mut b): (f64, f64),
    (ga, gb): (f64, f64),
    tol: f64,
    mut event: impl FnMut(f64) -> Option<(bool, f64)>,
) -> f64 {
    let tiny = f64::MIN_POSITIVE;
    let (mut ga, mut gb) = (ga.max(tiny), gb.min(-tiny));
    let mut side = 0i8;
    for it in 0..200 {
        if b - a <= tol {
            break;
        }
        let secant = b - gb * (b - a) / (gb - ga);
        let c = if it % 4 == 3 || !(secant > a && secant < b) {
            0.5 * (a + b)
        } else {
            secant
        };
        let Some((left, g)) = event(c) else {
            break;
        };
        if left {
            b = c;
            gb = g.min(-tiny);
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            ga = g.max(tiny);
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    b
}

/// A first-order ODE the integrators advance.
pub trait OdeSystem {
    fn dim(&self) -> usize;
    /// `dy = f(t, y)`. An `Err` is fatal except `NonFinite` at a predicted state, which
    /// the Adams method treats as a rejected step.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Failure>;
    /// Called on every accepted solution before its derivative is evaluated
    /// (constraint projection). Default: nothing.
    fn project(&mut self, _t: f64, _y: &mut [f64]) -> Result<(), Failure> {
        Ok(())
    }
}

/// Integrator statistics.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    pub steps: usize,
    pub rejected_steps: usize,
    /// Right-hand-side evaluations by the integrator (not counting output samples).
    pub function_evaluations: usize,
    /// Accepted steps per order (index = order; Adams only, 0..=12).
    pub order_histogram: [usize; 13],
    pub restarts: usize,
    /// Regime changes located inside a step (each also counts as a restart).
    pub events: usize,
    pub wall_time: std::time::Duration,
    /// Largest constraint residual max|Phi| seen after a projection or at a sample.
    pub max_position_residual: f64,
    pub max_velocity_residual: f64,
    /// Output samples (Adams) whose interpolated state already met the projection
    /// tolerance at both levels, so that the projection only renormalized its Euler
    /// parameters (one evaluation of the joints instead of two or more).
    pub samples_within_tolerance: usize,
    /// The largest constraint residual (max |Phi| in m, max |Phi_q qdot|) among those
    /// samples: what was accepted without correction (at most the projection tolerance).
    pub max_accepted_sample_residual: f64,
}

/// What the latest accepted step did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepInfo {
    pub t: f64,
    pub h: f64,
    pub order: usize,
}
