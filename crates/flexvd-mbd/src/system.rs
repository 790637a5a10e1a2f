//! The multibody model as a first-order system `y = [q; qdot]`, `y' = [qdot; qddot]`, with
//! the drift-control choice applied (projection hook or Baumgarte terms).

use crate::data::Data;
use crate::dynamics::forward;
use crate::error::Failure;
use crate::integrator::OdeSystem;
use crate::model::Model;
use crate::projection::project;
use crate::settings::DriftControl;

pub struct MbdSystem<'a> {
    pub model: &'a Model,
    pub data: &'a mut Data,
    pub drift: DriftControl,
    pub max_position_residual: f64,
}

impl<'a> MbdSystem<'a> {
    pub fn new(model: &'a Model, data: &'a mut Data, drift: DriftControl) -> Self {
        Self {
            model,
            data,
            drift,
            max_position_residual: 0.0,
        }
    }

    pub fn baumgarte(&self) -> Option<(f64, f64)> {
        match self.drift {
            DriftControl::Baumgarte { alpha, beta } => Some((alpha, beta)),
            _ => None,
        }
    }

    pub fn load(&mut self, t: f64, y: &[f64]) {
        let n = self.model.n_q;
        self.data.t = t;
        self.data.q.as_mut_slice().copy_from_slice(&y[..n]);
        self.data.qdot.as_mut_slice().copy_from_slice(&y[n..2 * n]);
    }

    pub fn store(&self, y: &mut [f64]) {
        let n = self.model.n_q;
        y[..n].copy_from_slice(self.data.q.as_slice());
        y[n..2 * n].copy_from_slice(self.data.qdot.as_slice());
    }
}

impl OdeSystem for MbdSystem<'_> {
    fn dim(&self) -> usize {
        2 * self.model.n_q
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Failure> {
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            let n = self.model.n_q;
            let what = crate::dynamics::coordinate_name(self.model, i % n);
            return Err(Failure::NonFinite {
                what: format!("state ({}{what})", if i >= n { "rate of " } else { "" }),
            });
        }
        self.load(t, y);
        let bg = self.baumgarte();
        forward(self.model, self.data, bg)?;
        let n = self.model.n_q;
        dy[..n].copy_from_slice(&y[n..2 * n]);
        dy[n..2 * n].copy_from_slice(self.data.qddot.as_slice());
        Ok(())
    }
    fn project(&mut self, t: f64, y: &mut [f64]) -> Result<(), Failure> {
        if let DriftControl::Projection {
            tolerance,
            max_iterations,
        } = self.drift
        {
            self.load(t, y);
            let r = project(self.model, self.data, tolerance, max_iterations);
            self.max_position_residual = self.max_position_residual.max(r);
            self.store(y);
        }
        Ok(())
    }
}
