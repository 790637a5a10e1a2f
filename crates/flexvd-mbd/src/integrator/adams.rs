//! The paper's integrator: variable-order (1..=12), variable-step Adams-Bashforth-Moulton
//! in PECE mode with local error control on the predictor-corrector difference, order and
//! step selection and restart, after Shampine & Gordon's DE/STEP/INTRP ("Computer Solution
//! of Ordinary Differential Equations", 1975). Written here by hand: no Rust crate provides
//! it. Modified divided differences `phi` of the derivative are kept (not a Nordsieck
//! array), which makes variable steps exact and dense output a by-product (INTRP).
//! Differences to the Fortran: 0-based components with 1-based order indices kept to
//! match the book; an RMS weighted norm with `w_l = rtol |y_l| + atol` and unit tolerance;
//! no round-off compensated summation; a projection hook between correction and the
//! final evaluation (the differences then hold derivatives at projected points).

use super::{OdeSystem, Stats, StepInfo};
use crate::error::Failure;

/// Shampine-Gordon's `gstr` error constants (|gamma*_k| of the Adams-Moulton formulas).
const GSTR: [f64; 14] = [
    0.0, 0.5, 0.0833, 0.0417, 0.0264, 0.0188, 0.0143, 0.0114, 0.00936, 0.00789, 0.00679, 0.00592,
    0.00524, 0.00468,
];
/// The unit tolerance of the weighted norm (Shampine-Gordon's `eps`: the weights carry
/// rtol and atol).
const EPS: f64 = 1.0;
/// Four units of round-off (`fouru`): the smallest step relative to `|x|`.
const FOURU: f64 = 4.0 * f64::EPSILON;
/// `2^k`: step doubling test factors.
const TWO: [f64; 14] = [
    0.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0, 256.0, 512.0, 1024.0, 2048.0, 4096.0, 8192.0,
];

#[derive(Debug, Clone)]
pub struct AdamsSettings {
    pub rtol: f64,
    pub atol: f64,
    pub max_order: usize,
    pub h_max: f64,
    pub h_min: f64,
    /// First step guess (reduced by the starting formula if too large).
    pub h_initial: f64,
}

impl Default for AdamsSettings {
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            atol: 1e-10,
            max_order: 12,
            h_max: f64::INFINITY,
            h_min: 1e-14,
            h_initial: 1e-2,
        }
    }
}

/// Integrator state (all buffers allocated in [`Adams::new`]).
#[derive(Debug, Clone)]
pub struct Adams {
    pub settings: AdamsSettings,
    n: usize,
    x: f64,
    y: Vec<f64>,
    yp: Vec<f64>,
    p: Vec<f64>,
    wt: Vec<f64>,
    /// phi(l, i) = phi[i * n + l], i = 1..=16 (column 0 unused).
    phi: Vec<f64>,
    psi: [f64; 14],
    alpha: [f64; 14],
    beta: [f64; 14],
    sig: [f64; 15],
    v: [f64; 14],
    w: [f64; 14],
    g: [f64; 15],
    h: f64,
    hold: f64,
    k: usize,
    kold: usize,
    ns: usize,
    phase1: bool,
    start: bool,
    pub stats: Stats,
    last: StepInfo,
}

/// What the error test of one attempt found (Block 2), for the retry (Block 3) and the
/// choice of the next order and step (Block 4).
#[derive(Debug, Clone, Copy)]
struct ErrorEstimates {
    /// The local error at order `k` (the test: `err <= 1`).
    err: f64,
    /// The error estimates at orders `k` and `k - 1`.
    erk: f64,
    erkm1: f64,
    /// The order the estimates suggest (`k` or `k - 1`).
    knew: usize,
}

impl Adams {
    pub fn new(n: usize, settings: AdamsSettings) -> Self {
        Self {
            n,
            x: 0.0,
            y: vec![0.0; n],
            yp: vec![0.0; n],
            p: vec![0.0; n],
            wt: vec![0.0; n],
            phi: vec![0.0; 17 * n],
            psi: [0.0; 14],
            alpha: [0.0; 14],
            beta: [0.0; 14],
            sig: [0.0; 15],
            v: [0.0; 14],
            w: [0.0; 14],
            g: [0.0; 15],
            h: settings.h_initial,
            hold: 0.0,
            k: 1,
            kold: 0,
            ns: 0,
            phase1: true,
            start: true,
            stats: Stats::default(),
            last: StepInfo::default(),
            settings,
        }
    }

    /// Set the initial point; the first step starts at order 1.
    pub fn init(&mut self, t0: f64, y0: &[f64]) {
        self.x = t0;
        self.y.copy_from_slice(y0);
        self.start = true;
        self.h = self.settings.h_initial.min(self.settings.h_max);
        self.last = StepInfo {
            t: t0,
            h: 0.0,
            order: 0,
        };
    }

    /// Restart at the current point (after a discontinuity): order 1, history dropped.
    pub fn restart(&mut self) {
        self.start = true;
        self.stats.restarts += 1;
        // The restart formula shrinks this guess as needed.
        self.h = self.h.abs().max(self.hold.abs()).min(self.settings.h_max);
    }

    /// Move back to `t` inside the last step with the solution `y` there (an event located
    /// on the interpolant) and restart: the part of the step past `t` is dropped.
    pub fn restart_at(&mut self, t: f64, y: &[f64]) {
        self.x = t;
        self.y.copy_from_slice(y);
        self.restart();
        self.last.t = t;
    }

    /// Copy `other`'s integration state (everything but the statistics) into `self`
    /// without allocating: a snapshot to roll a step back to.
    pub fn copy_state_from(&mut self, o: &Adams) {
        self.phi.copy_from_slice(&o.phi);
        self.copy_all_but_phi(o);
    }

    /// As [`Self::copy_state_from`] for a snapshot that only the next step can change: the
    /// difference columns of `phi` beyond `max(k, kold) + 2` are left as they are. A step
    /// at order `k` reads columns `1..=k + 1` and writes up to `k + 2` before it reads that
    /// one, its retries lower `k`, and the interpolant reads `1..=kold + 1`: so a snapshot
    /// taken just before a step and copied back just after it (the event location's
    /// rollback) restores the state bit for bit (one column more than needed is copied, as
    /// a margin; test `a_step_snapshot_rolls_back_exactly_as_a_full_copy`, which fails with
    /// `max(k, kold)`), and copies a third to a half of `phi` instead of all 16 columns
    /// (the per-step snapshot was ~3 % of the ride run). Not for rolling back over several
    /// steps: their higher orders write columns this leaves.
    pub fn copy_step_state_from(&mut self, o: &Adams) {
        let n = self.n;
        // `n = 0` (a system without coordinates) has no columns to copy.
        let columns = self.phi.len().checked_div(n).unwrap_or(0);
        let last = (o.k.max(o.kold) + 2).min(columns.saturating_sub(1));
        let used = ((last + 1) * n).min(self.phi.len());
        self.phi[..used].copy_from_slice(&o.phi[..used]);
        self.copy_all_but_phi(o);
    }

    fn copy_all_but_phi(&mut self, o: &Adams) {
        self.x = o.x;
        self.y.copy_from_slice(&o.y);
        self.yp.copy_from_slice(&o.yp);
        self.p.copy_from_slice(&o.p);
        self.wt.copy_from_slice(&o.wt);
        self.psi = o.psi;
        self.alpha = o.alpha;
        self.beta = o.beta;
        self.sig = o.sig;
        self.v = o.v;
        self.w = o.w;
        self.g = o.g;
        self.h = o.h;
        self.hold = o.hold;
        self.k = o.k;
        self.kold = o.kold;
        self.ns = o.ns;
        self.phase1 = o.phase1;
        self.start = o.start;
        self.last = o.last;
    }

    /// Step size planned for the next step.
    pub fn planned_step(&self) -> f64 {
        self.h
    }
    /// Limit the next step to `h` (to end a step exactly at an event).
    pub fn limit_step(&mut self, h: f64) {
        if h < self.h {
            self.h = h;
        }
    }

    /// Replace the current solution (e.g. after an external projection) and restart.
    pub fn reset_state(&mut self, y: &[f64]) {
        self.y.copy_from_slice(y);
        self.restart();
    }

    pub fn t(&self) -> f64 {
        self.x
    }
    pub fn y(&self) -> &[f64] {
        &self.y
    }
    /// Derivative at the current solution.
    pub fn yp(&self) -> &[f64] {
        &self.yp
    }
    pub fn last_step(&self) -> StepInfo {
        self.last
    }
    /// Order planned for the next step.
    pub fn next_order(&self) -> usize {
        self.k
    }

    #[inline]
    fn ph(&self, l: usize, i: usize) -> f64 {
        self.phi[i * self.n + l]
    }

    fn wnorm(&self, f: impl Fn(usize) -> f64) -> f64 {
        let mut s = 0.0;
        for l in 0..self.n {
            let e = f(l) / self.wt[l];
            s += e * e;
        }
        (s / self.n as f64).sqrt()
    }

    /// Take one accepted step, retrying with smaller steps or orders as needed
    /// (Shampine-Gordon STEP; its blocks are the functions below, named
    /// after the book's: the weights and round-off check, the starting differences, the
    /// coefficients, the prediction and its evaluation, the error estimates, the retry
    /// after a failed test, the correction with the differences' update, and the choice
    /// of the next order and step).
    pub fn step<S: OdeSystem>(&mut self, sys: &mut S) -> Result<StepInfo, Failure> {
        self.set_weights()?;
        self.g[1] = 1.0;
        self.g[2] = 0.5;
        self.sig[1] = 1.0;
        if self.start {
            self.start_differences(sys)?;
        }
        let mut ifail = 0usize;
        let xold = self.x;
        let est = loop {
            self.coefficients();
            let ok = self.predict_and_evaluate(sys, xold)?;
            let est = self.error_estimates();
            if ok && est.err <= 1.0 && est.err.is_finite() {
                break est;
            }
            self.reject(xold, &mut ifail, &est)?;
        };
        self.correct_and_update(sys)?;
        self.choose_order_and_step(est);
        if let Some(i) = self
            .y
            .iter()
            .chain(self.yp.iter())
            .position(|v| !v.is_finite())
        {
            return Err(Failure::NonFinite {
                what: format!("integrator state component {}", i % self.n),
            });
        }
        self.stats.steps += 1;
        self.stats.order_histogram[self.kold] += 1;
        self.last = StepInfo {
            t: self.x,
            h: self.hold,
            order: self.kold,
        };
        Ok(self.last)
    }

    /// The error weights `w_l = rtol |y_l| + atol` at the step's start; fails if the
    /// tolerance is below what round-off allows at this state.
    fn set_weights(&mut self) -> Result<(), Failure> {
        for l in 0..self.n {
            self.wt[l] = self.settings.rtol * self.y[l].abs() + self.settings.atol;
        }
        let round = 2.0 * f64::EPSILON * self.wnorm(|l| self.y[l]);
        if 0.5 * EPS < round {
            return Err(Failure::ToleranceTooSmall {
                needed: 2.0 * round,
            });
        }
        Ok(())
    }

    /// Block 0: the initial differences and a step size for order 1.
    fn start_differences<S: OdeSystem>(&mut self, sys: &mut S) -> Result<(), Failure> {
        let n = self.n;
        sys.rhs(self.x, &self.y, &mut self.yp)?;
        self.stats.function_evaluations += 1;
        for l in 0..n {
            self.phi[n + l] = self.yp[l];
            self.phi[2 * n + l] = 0.0;
        }
        let sum = self.wnorm(|l| self.yp[l]);
        let mut absh = self.h.abs().min(self.settings.h_max);
        if EPS < 16.0 * sum * absh * absh {
            absh = 0.25 * (EPS / sum).sqrt();
        }
        self.h = absh.max(FOURU * self.x.abs()).max(self.settings.h_min);
        self.hold = 0.0;
        self.k = 1;
        self.kold = 0;
        self.start = false;
        self.phase1 = true;
        Ok(())
    }

    /// Block 1: the coefficients `beta`, `alpha`, `psi`, `sig` and `g` of the formulas at
    /// order `k` for the step `h` (only those that changed since the last step).
    fn coefficients(&mut self) {
        let k = self.k;
        let kp1 = k + 1;
        let kp2 = k + 2;
        if self.h != self.hold {
            self.ns = 0;
        }
        if self.ns <= self.kold {
            self.ns += 1;
        }
        let ns = self.ns;
        let nsp1 = ns + 1;
        if k < ns {
            return;
        }
        self.beta[ns] = 1.0;
        self.alpha[ns] = 1.0 / ns as f64;
        let mut temp1 = self.h * ns as f64;
        self.sig[nsp1] = 1.0;
        if k >= nsp1 {
            for i in nsp1..=k {
                let im1 = i - 1;
                let temp2 = self.psi[im1];
                self.psi[im1] = temp1;
                self.beta[i] = self.beta[im1] * self.psi[im1] / temp2;
                temp1 = temp2 + self.h;
                self.alpha[i] = self.h / temp1;
                self.sig[i + 1] = i as f64 * self.alpha[i] * self.sig[i];
            }
        }
        self.psi[k] = temp1;
        // g coefficients via v (kept across steps) and w (work).
        if ns <= 1 {
            for iq in 1..=k {
                self.v[iq] = 1.0 / (iq * (iq + 1)) as f64;
                self.w[iq] = self.v[iq];
            }
        } else {
            if k > self.kold {
                self.v[k] = 1.0 / (k * kp1) as f64;
                if ns >= 3 {
                    for j in 1..=(ns - 2) {
                        let i = k - j;
                        self.v[i] -= self.alpha[j + 1] * self.v[i + 1];
                    }
                }
            }
            let limit1 = kp1 - ns;
            let temp5 = self.alpha[ns];
            for iq in 1..=limit1 {
                self.v[iq] -= temp5 * self.v[iq + 1];
                self.w[iq] = self.v[iq];
            }
            self.g[nsp1] = self.w[1];
        }
        let nsp2 = ns + 2;
        if kp1 >= nsp2 {
            for i in nsp2..=kp1 {
                let limit2 = kp2 - i;
                let temp6 = self.alpha[i - 1];
                for iq in 1..=limit2 {
                    self.w[iq] -= temp6 * self.w[iq + 1];
                }
                self.g[i] = self.w[1];
            }
        }
    }

    /// Block 2, first part: the differences scaled to the new step, the predicted state
    /// `p` at `xold + h` and its evaluation into `yp`. `Ok(false)` if the evaluation gave
    /// non-finite values (the step is then retried smaller).
    fn predict_and_evaluate<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        xold: f64,
    ) -> Result<bool, Failure> {
        let n = self.n;
        let k = self.k;
        let kp1 = k + 1;
        let kp2 = k + 2;
        let nsp1 = self.ns + 1;
        if k >= nsp1 {
            for i in nsp1..=k {
                let b = self.beta[i];
                for v in &mut self.phi[i * n..(i + 1) * n] {
                    *v *= b;
                }
            }
        }
        self.phi.copy_within(kp1 * n..(kp1 + 1) * n, kp2 * n);
        self.phi[kp1 * n..(kp1 + 1) * n].fill(0.0);
        self.p.fill(0.0);
        // Slices instead of indices in the inner loops (no bounds checks; the same
        // operations in the same order).
        for j in 1..=k {
            let i = kp1 - j;
            let gi = self.g[i];
            let (lo, hi) = self.phi.split_at_mut((i + 1) * n);
            let (row, next) = (&mut lo[i * n..], &hi[..n]);
            for ((p, r), nx) in self.p.iter_mut().zip(row.iter_mut()).zip(next) {
                *p += gi * *r;
                *r += *nx;
            }
        }
        for (p, y) in self.p.iter_mut().zip(&self.y) {
            *p = *y + self.h * *p;
        }
        self.x = xold + self.h;
        let ok = match sys.rhs(self.x, &self.p, &mut self.yp) {
            Ok(()) => true,
            Err(Failure::NonFinite { .. }) => false,
            Err(e) => return Err(e),
        };
        self.stats.function_evaluations += 1;
        Ok(ok)
    }

    /// Block 2, second part: the local error of the step at order `k` and the estimates
    /// at orders `k - 1` and `k - 2`, and the order they suggest.
    fn error_estimates(&self) -> ErrorEstimates {
        let n = self.n;
        let k = self.k;
        let kp1 = k + 1;
        let km1 = k as isize - 1;
        let km2 = k as isize - 2;
        let absh = self.h.abs();
        let mut erkm2 = 0.0;
        let mut erkm1 = 0.0;
        let mut s2 = 0.0;
        let mut s1 = 0.0;
        let mut s0 = 0.0;
        for l in 0..n {
            let inv = 1.0 / self.wt[l];
            let t4 = self.yp[l] - self.ph(l, 1);
            if km2 > 0 {
                let e = (self.ph(l, (km1) as usize) + t4) * inv;
                s2 += e * e;
            }
            if km2 >= 0 {
                let e = (self.ph(l, k) + t4) * inv;
                s1 += e * e;
            }
            s0 += (t4 * inv) * (t4 * inv);
        }
        let nf = n as f64;
        if km2 > 0 {
            erkm2 = absh * self.sig[km1 as usize] * GSTR[km2 as usize] * (s2 / nf).sqrt();
        }
        if km2 >= 0 {
            erkm1 = absh * self.sig[k] * GSTR[km1 as usize] * (s1 / nf).sqrt();
        }
        let temp5 = absh * (s0 / nf).sqrt();
        let err = temp5 * (self.g[k] - self.g[kp1]);
        let erk = temp5 * self.sig[kp1] * GSTR[k];
        let mut knew = k;
        if km2 > 0 {
            if erkm1.max(erkm2) <= erk {
                knew = km1 as usize;
            }
        } else if km2 == 0 && erkm1 <= 0.5 * erk {
            knew = km1 as usize;
        }
        ErrorEstimates {
            err,
            erk,
            erkm1,
            knew,
        }
    }

    /// Block 3: the error test failed. Restore `x`, `phi`, `psi`; halve the step (after
    /// three failures at order 1, and shrink it further by the error's root after the
    /// fourth) and lower the order as the estimates suggest.
    fn reject(
        &mut self,
        xold: f64,
        ifail: &mut usize,
        est: &ErrorEstimates,
    ) -> Result<(), Failure> {
        let n = self.n;
        let k = self.k;
        self.phase1 = false;
        self.x = xold;
        for i in 1..=k {
            let inv = 1.0 / self.beta[i];
            for l in 0..n {
                self.phi[i * n + l] = inv * (self.phi[i * n + l] - self.phi[(i + 1) * n + l]);
            }
        }
        if k >= 2 {
            for i in 2..=k {
                self.psi[i - 1] = self.psi[i] - self.h;
            }
        }
        *ifail += 1;
        self.stats.rejected_steps += 1;
        let mut temp2 = 0.5;
        let mut knew = est.knew;
        if *ifail >= 3 {
            if *ifail > 3 && est.erk.is_finite() && 0.5 * EPS < 0.25 * est.erk {
                temp2 = (0.5 * EPS / est.erk).sqrt();
            }
            knew = 1;
        }
        self.h *= temp2;
        self.k = knew;
        if self.h.abs() < FOURU * self.x.abs() || self.h.abs() < self.settings.h_min {
            return Err(Failure::StepSizeTooSmall {
                h: self.h.abs(),
                h_min: self.settings.h_min.max(FOURU * self.x.abs()),
            });
        }
        Ok(())
    }

    /// Block 4, first part: the test passed. Correct, project, evaluate at the corrected
    /// state, and update the differences with the new derivative.
    fn correct_and_update<S: OdeSystem>(&mut self, sys: &mut S) -> Result<(), Failure> {
        let n = self.n;
        let k = self.k;
        let kp1 = k + 1;
        self.kold = k;
        self.hold = self.h;
        let temp1 = self.h * self.g[kp1];
        for l in 0..n {
            self.y[l] = self.p[l] + temp1 * (self.yp[l] - self.ph(l, 1));
        }
        sys.project(self.x, &mut self.y)?;
        sys.rhs(self.x, &self.y, &mut self.yp)?;
        self.stats.function_evaluations += 1;
        let (lo, hi) = self.phi.split_at_mut(kp1 * n);
        let (d1, (dk1, dk2)) = (&lo[n..2 * n], hi.split_at_mut(n));
        for (((a, b), yp), d) in dk1.iter_mut().zip(&mut dk2[..n]).zip(&self.yp).zip(d1) {
            *a = *yp - *d;
            *b = *a - *b;
        }
        for i in 1..=k {
            for (v, a) in lo[i * n..(i + 1) * n].iter_mut().zip(&*dk1) {
                *v += *a;
            }
        }
        Ok(())
    }

    /// Block 4, second part: the order of the next step (raised while starting, else
    /// from the estimates at `k - 1`, `k`, `k + 1`) and its size (doubled if the error
    /// allows, else kept or reduced by the error's root, within 0.5-0.9).
    fn choose_order_and_step(&mut self, est: ErrorEstimates) {
        let n = self.n;
        let k = self.k;
        let kp1 = k + 1;
        let kp2 = k + 2;
        let km1 = k.saturating_sub(1);
        let ErrorEstimates {
            mut erk,
            erkm1,
            knew,
            ..
        } = est;
        let absh = self.h.abs();
        let maxk = self.settings.max_order.clamp(1, 12);
        if knew == km1 || k >= maxk {
            self.phase1 = false;
        }
        if self.phase1 {
            self.k = kp1;
            erk = 0.0;
        } else if knew == km1 {
            self.k = km1;
            erk = erkm1;
        } else if kp1 <= self.ns {
            let erkp1 = absh * GSTR[kp1] * self.wnorm(|l| self.phi[kp2 * n + l]);
            if k == 1 {
                if erkp1 < 0.5 * erk && k < maxk {
                    self.k = kp1;
                    erk = erkp1;
                }
            } else if erkm1 <= erk.min(erkp1) {
                self.k = km1;
                erk = erkm1;
            } else if erkp1 < erk && k < maxk {
                self.k = kp1;
                erk = erkp1;
            }
        }
        let kk = self.k;
        let mut hnew = self.h + self.h;
        if !(self.phase1 || 0.5 * EPS >= erk * TWO[kk + 1]) {
            hnew = self.h;
            if 0.5 * EPS < erk {
                let r = (0.5 * EPS / erk).powf(1.0 / (kk + 1) as f64);
                hnew = absh * r.clamp(0.5, 0.9);
                hnew = hnew.max(FOURU * self.x.abs());
            }
        }
        self.h = hnew.min(self.settings.h_max);
    }

    /// Dense output (Shampine-Gordon INTRP) anywhere in the last step `[t - h, t]`
    /// (and a little beyond): the interpolating polynomial of the Adams formula.
    pub fn interpolate(&self, xout: f64, yout: &mut [f64]) {
        let n = self.n;
        let hi = xout - self.x;
        let ki = self.kold + 1;
        let kip1 = ki + 1;
        let mut g = [0.0; 14];
        let mut w = [0.0; 14];
        g[1] = 1.0;
        for i in 1..=ki {
            w[i] = 1.0 / i as f64;
        }
        let mut term = 0.0;
        for j in 2..=ki {
            let psijm1 = self.psi[j - 1];
            let gamma = (hi + term) / psijm1;
            let eta = hi / psijm1;
            for i in 1..=(kip1 - j) {
                w[i] = gamma * w[i] - eta * w[i + 1];
            }
            g[j] = w[1];
            term = psijm1;
        }
        yout.fill(0.0);
        for j in 1..=ki {
            let i = kip1 - j;
            for l in 0..n {
                yout[l] += g[i] * self.phi[i * n + l];
            }
        }
        for l in 0..n {
            yout[l] = self.y[l] + hi * yout[l];
        }
    }
}
