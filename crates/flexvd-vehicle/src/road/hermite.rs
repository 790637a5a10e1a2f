//! Piecewise cubic Hermite curves `h(s)` through samples `(s_i, h_i)` with slopes `m_i`:
//! C1 (value and slope continuous; the curvature jumps at the samples, which are not
//! kinks). The slopes are given (exact ones, for generated roads) or chosen by Fritsch &
//! Carlson's monotone rule (PCHIP; F. N. Fritsch, R. E. Carlson, "Monotone piecewise cubic
//! interpolation", SIAM J. Numer. Anal. 17(2), 1980; end slopes as in SciPy's
//! `PchipInterpolator`), which adds no overshoot between measured points.
//! Written here: the evaluator must return the slope with the value without allocating,
//! and is a dozen lines.

/// A C1 cubic Hermite curve over strictly increasing `s`.
#[derive(Debug, Clone, PartialEq)]
pub struct Hermite {
    s: Vec<f64>,
    h: Vec<f64>,
    m: Vec<f64>,
}

impl Hermite {
    /// Through `(s_i, h_i)` with slopes `m_i` (`s` strictly increasing, equal lengths >= 2).
    pub fn with_slopes(s: Vec<f64>, h: Vec<f64>, m: Vec<f64>) -> Self {
        debug_assert!(s.len() == h.len() && s.len() == m.len() && s.len() >= 2);
        Self { s, h, m }
    }

    /// Monotone (PCHIP) slopes through `(s_i, h_i)`.
    pub fn pchip(s: Vec<f64>, h: Vec<f64>) -> Self {
        let n = s.len();
        let d: Vec<f64> = (0..n - 1).map(|k| s[k + 1] - s[k]).collect();
        let delta: Vec<f64> = (0..n - 1).map(|k| (h[k + 1] - h[k]) / d[k]).collect();
        let mut m = vec![0.0; n];
        if n == 2 {
            m[0] = delta[0];
            m[1] = delta[0];
            return Self { s, h, m };
        }
        for k in 1..n - 1 {
            let (a, b) = (delta[k - 1], delta[k]);
            if a * b > 0.0 {
                // Weighted harmonic mean (Fritsch-Carlson / Brodlie weights).
                let w1 = 2.0 * d[k] + d[k - 1];
                let w2 = d[k] + 2.0 * d[k - 1];
                m[k] = (w1 + w2) / (w1 / a + w2 / b);
            }
        }
        let edge = |h0: f64, h1: f64, d0: f64, d1: f64| {
            let e = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
            if e.signum() != d0.signum() || d0 == 0.0 {
                0.0
            } else if d0.signum() != d1.signum() && e.abs() > 3.0 * d0.abs() {
                3.0 * d0
            } else {
                e
            }
        };
        m[0] = edge(d[0], d[1], delta[0], delta[1]);
        m[n - 1] = edge(d[n - 2], d[n - 3], delta[n - 2], delta[n - 3]);
        Self { s, h, m }
    }

    pub fn first(&self) -> f64 {
        self.s[0]
    }
    pub fn last(&self) -> f64 {
        self.s[self.s.len() - 1]
    }
    pub fn samples(&self) -> &[f64] {
        &self.s
    }
    /// Value and slope at the ends.
    pub fn end_values(&self) -> [(f64, f64); 2] {
        let n = self.s.len();
        [(self.h[0], self.m[0]), (self.h[n - 1], self.m[n - 1])]
    }

    /// `(h, dh/ds)` at `s` within `[first, last]` (beyond: the end cubic extended).
    pub fn eval(&self, s: f64) -> (f64, f64) {
        let n = self.s.len();
        let i = self.s.partition_point(|&v| v <= s).clamp(1, n - 1) - 1;
        let dx = self.s[i + 1] - self.s[i];
        let t = (s - self.s[i]) / dx;
        let (y0, y1, m0, m1) = (self.h[i], self.h[i + 1], self.m[i] * dx, self.m[i + 1] * dx);
        let t2 = t * t;
        let t3 = t2 * t;
        let h = (2.0 * t3 - 3.0 * t2 + 1.0) * y0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * y1
            + (t3 - t2) * m1;
        let dh = (6.0 * t2 - 6.0 * t) * y0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * y1
            + (3.0 * t2 - 2.0 * t) * m1;
        (h, dh / dx)
    }
}

/// A C2 quintic Hermite curve on the uniform grid `s_k = k ds`, `k = 0..=m`, through values
/// `h_k` with exact slopes `m_k` and curvatures `c_k` (generated roads, where all three are
/// known in closed form): value, slope and curvature are continuous at the grid points, so
/// the first jump is in the third derivative, O(ds^3 h^(6)), where the cubic one jumps in
/// the curvature, O(ds^2 h^(4)). A road enters the equations through the tire force, and a
/// variable-order integrator drops to a low order and a short step on the cubic's
/// curvature jumps (one every ds / v seconds); on the quintic it keeps its order.
/// Interpolation error O(ds^6 h^(6)) against the cubic's O(ds^4 h^(4)).
/// Written here for the same reason as [`Hermite`]; the interval index is computed from the
/// uniform spacing rather than searched.
#[derive(Debug, Clone, PartialEq)]
pub struct QuinticGrid {
    ds: f64,
    /// Per grid point: value, slope * ds, curvature * ds^2 (scaled to the unit interval).
    knots: Vec<[f64; 3]>,
}

impl QuinticGrid {
    /// Through `(k ds, h_k)` with slopes `m_k` and curvatures `c_k` (equal lengths >= 2).
    pub fn new(ds: f64, h: &[f64], m: &[f64], c: &[f64]) -> Self {
        debug_assert!(h.len() == m.len() && h.len() == c.len() && h.len() >= 2 && ds > 0.0);
        let knots = (0..h.len())
            .map(|k| [h[k], m[k] * ds, c[k] * ds * ds])
            .collect();
        Self { ds, knots }
    }

    pub fn last(&self) -> f64 {
        (self.knots.len() - 1) as f64 * self.ds
    }

    /// `(h, dh/ds, d2h/ds2)` at `s` within `[0, last]` (beyond: the end quintic extended).
    pub fn eval2(&self, s: f64) -> (f64, f64, f64) {
        let n = self.knots.len();
        let x = s / self.ds;
        // `as usize` saturates (negative and NaN to 0); the min keeps a full interval.
        let i = (x.floor().max(0.0) as usize).min(n - 2);
        let t = x - i as f64;
        let ([y0, m0, c0], [y1, m1, c1]) = (self.knots[i], self.knots[i + 1]);
        // The quintic through both ends' value, slope and curvature, in powers of t:
        // p(t) = y0 + m0 t + c0/2 t^2 + a3 t^3 + a4 t^4 + a5 t^5.
        let d = y1 - y0;
        let a3 = 10.0 * d - 6.0 * m0 - 4.0 * m1 - 1.5 * c0 + 0.5 * c1;
        let a4 = -15.0 * d + 8.0 * m0 + 7.0 * m1 + 1.5 * c0 - c1;
        let a5 = 6.0 * d - 3.0 * (m0 + m1) - 0.5 * c0 + 0.5 * c1;
        let h = y0 + t * (m0 + t * (0.5 * c0 + t * (a3 + t * (a4 + t * a5))));
        let dh = m0 + t * (c0 + t * (3.0 * a3 + t * (4.0 * a4 + t * 5.0 * a5)));
        let d2h = c0 + t * (6.0 * a3 + t * (12.0 * a4 + t * 20.0 * a5));
        (h, dh / self.ds, d2h / (self.ds * self.ds))
    }

    /// `(h, dh/ds)` at `s`.
    pub fn eval(&self, s: f64) -> (f64, f64) {
        let (h, dh, _) = self.eval2(s);
        (h, dh)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_reproduces_cubics_and_is_c1() {
        // A cubic with its exact slopes is reproduced exactly (cubic Hermite basis).
        let f = |s: f64| (0.3 * s * s * s - s * s + 2.0, 0.9 * s * s - 2.0 * s);
        let s: Vec<f64> = vec![0.0, 0.4, 1.1, 2.0, 3.5];
        let c = Hermite::with_slopes(
            s.clone(),
            s.iter().map(|&v| f(v).0).collect(),
            s.iter().map(|&v| f(v).1).collect(),
        );
        for k in 0..=70 {
            let x = 0.05 * k as f64;
            let (h, dh) = c.eval(x);
            // Round-off of a few O(10) terms.
            assert!(
                (h - f(x).0).abs() < 1e-12 && (dh - f(x).1).abs() < 1e-11,
                "{x}"
            );
        }
    }

    #[test]
    fn pchip_is_monotone_and_continuous_in_slope() {
        let s = vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let h = vec![0.0, 0.0, 1.0, 1.0, 1.0, 3.0];
        let c = Hermite::pchip(s.clone(), h.clone());
        let mut prev = c.eval(0.0).0;
        for k in 1..=500 {
            let (v, _) = c.eval(0.01 * k as f64);
            // Monotone data, monotone curve (to round-off).
            assert!(v >= prev - 1e-15, "not monotone at {}", 0.01 * k as f64);
            prev = v;
        }
        // Flat stretches stay flat (no overshoot) and the slope is continuous at samples.
        assert!(c.eval(0.5).0.abs() < 1e-15 && (c.eval(3.5).0 - 1.0).abs() < 1e-15);
        for &x in &s[1..5] {
            let (l, r) = (c.eval(x - 1e-9).1, c.eval(x + 1e-9).1);
            // Slope continuity: difference O(curvature * 1e-9).
            assert!((l - r).abs() < 1e-6, "slope jump at {x}: {l} vs {r}");
        }
        // Interpolates the data.
        for (x, y) in s.iter().zip(&h) {
            assert!((c.eval(*x).0 - y).abs() < 1e-15);
        }
    }

    #[test]
    fn quintic_reproduces_quintics_and_is_c2() {
        // A quintic with its exact slopes and curvatures is reproduced exactly on every
        // interval (the basis spans the quintics): round-off of O(10)-sized terms.
        let f = |s: f64| {
            (
                0.02 * s.powi(5) - 0.3 * s.powi(4) + s * s * s - 2.0 * s + 1.0,
                0.1 * s.powi(4) - 1.2 * s.powi(3) + 3.0 * s * s - 2.0,
                0.4 * s.powi(3) - 3.6 * s * s + 6.0 * s,
            )
        };
        let ds = 0.7;
        let g: Vec<(f64, f64, f64)> = (0..=6).map(|k| f(k as f64 * ds)).collect();
        let c = QuinticGrid::new(
            ds,
            &g.iter().map(|v| v.0).collect::<Vec<_>>(),
            &g.iter().map(|v| v.1).collect::<Vec<_>>(),
            &g.iter().map(|v| v.2).collect::<Vec<_>>(),
        );
        for k in 0..=84 {
            let x = 0.05 * k as f64;
            let (h, dh, d2h) = c.eval2(x);
            let (fh, fd, fdd) = f(x);
            assert!(
                (h - fh).abs() < 1e-12 && (dh - fd).abs() < 1e-11 && (d2h - fdd).abs() < 1e-10,
                "{x}: {h} {dh} {d2h} vs {fh} {fd} {fdd}"
            );
        }
        // Arbitrary data: value, slope and curvature are the data's at every grid point,
        // from both sides (the pieces meet to second order); the third derivative jumps.
        let h = [0.0, 0.3, -0.2, 0.5, 0.1];
        let m = [1.0, -0.5, 0.2, 0.7, -1.0];
        let cv = [0.0, 2.0, -3.0, 1.0, 0.5];
        let c = QuinticGrid::new(0.25, &h, &m, &cv);
        let mut third_jumps = 0;
        for k in 1..4 {
            let x = 0.25 * k as f64;
            let e = 1e-9;
            let (l, r) = (c.eval2(x - e), c.eval2(x + e));
            // Continuity: the change over 2e-9 is O(next derivative * 2e-9), below ~1e-4.
            assert!((l.0 - r.0).abs() < 1e-8 && (l.1 - r.1).abs() < 1e-6, "{x}");
            assert!(
                (l.2 - r.2).abs() < 1e-4,
                "curvature jump at {x}: {} vs {}",
                l.2,
                r.2
            );
            let at = c.eval2(x);
            assert!((at.0 - h[k]).abs() < 1e-15 && (at.1 - m[k]).abs() < 1e-13);
            assert!((at.2 - cv[k]).abs() < 1e-11);
            // The third derivative from curvature differences on each side does jump
            // (the test would pass trivially on a curve that is smoother than claimed).
            let d = 1e-4;
            let t3 = |a: f64, b: f64| (c.eval2(b).2 - c.eval2(a).2) / (b - a);
            if (t3(x - d, x - e) - t3(x + e, x + d)).abs() > 1.0 {
                third_jumps += 1;
            }
        }
        assert!(third_jumps > 0);
    }
}
