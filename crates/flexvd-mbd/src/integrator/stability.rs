//! Linear stability of the constant-step Adams PECE formulas that [`super::adams`] uses
//! (Shampine-Gordon's "order k": the k-step Adams-Bashforth predictor of order k and the
//! k-step Adams-Moulton corrector of order k + 1, then the final evaluation), on the test
//! equation of one damped mode, `x'' + 2 zeta omega x' + omega^2 x = 0` (eigenvalues
//! `omega (-zeta +- i sqrt(1 - zeta^2))`). An explicit method's step on a stiff, lightly
//! damped mode is bounded by `h omega <= limit(k, zeta)` whatever the tolerance; vdyn's
//! `--linear` prints these bounds for the vehicle's highest mode, and
//! docs/vdyn-performance.md ("Ninth round") compares them with the run's steps.
//!
//! `tests/adams.rs` checks the model against the integrator itself: with the step pinned,
//! a mode grows or decays at the model's spectral radius (to 1e-3), and at rest the
//! steps sit at the limits of the orders they take.
//!
//! Written here: the formulas are the integrator's own (no crate gives Adams
//! coefficients or PECE amplification matrices). The eigenvalues come from nalgebra.

use nalgebra::{DMatrix, Matrix2};

/// The k-step Adams coefficients `(ab, am)`: `ab[j]` multiplies `f_{n-j}` in the explicit
/// (Bashforth) formula `y_{n+1} = y_n + h sum_j ab[j] f_{n-j}`, j = 0..k; `am[0]`
/// multiplies `f_{n+1}` and `am[j + 1]` multiplies `f_{n-j}` in the implicit (Moulton)
/// formula of order k + 1. From the integrals over `[0, 1]` (in units of h) of the Lagrange
/// basis polynomials on the nodes `0, -1, ..., -(k-1)` (and `1` for Moulton).
pub fn adams_coefficients(k: usize) -> (Vec<f64>, Vec<f64>) {
    assert!((1..=12).contains(&k), "Adams orders are 1..=12, not {k}");
    let explicit: Vec<f64> = (0..k).map(|j| -(j as f64)).collect();
    let mut implicit = vec![1.0];
    implicit.extend(&explicit);
    (lagrange_integrals(&explicit), lagrange_integrals(&implicit))
}

/// `int_0^1 l_i(s) ds` for the Lagrange basis `l_i` on `nodes` (distinct integers, at most
/// 13: the monomial coefficients stay exact enough in f64, see the tests).
fn lagrange_integrals(nodes: &[f64]) -> Vec<f64> {
    (0..nodes.len())
        .map(|i| {
            // Coefficients of prod_{j != i} (s - x_j) / (x_i - x_j), lowest power first.
            let mut p = vec![1.0];
            for (j, &xj) in nodes.iter().enumerate() {
                if j == i {
                    continue;
                }
                let d = nodes[i] - xj;
                let mut q = vec![0.0; p.len() + 1];
                for (m, &c) in p.iter().enumerate() {
                    q[m + 1] += c / d;
                    q[m] -= c * xj / d;
                }
                p = q;
            }
            p.iter().enumerate().map(|(m, c)| c / (m + 1) as f64).sum()
        })
        .collect()
}

/// The spectral radius of the order-k PECE step's amplification matrix at `z = h A`,
/// `A` the first-order matrix of the damped mode `[[0, 1], [-omega^2, -2 zeta omega]]`
/// scaled to `omega = 1`, i.e. at `h omega = x`. With the derivatives `f_j = A y_j` (the
/// final evaluation), one step is `y_{n+1} = sum_j T_j y_{n-j}` with
/// `T_j = delta_j0 (I + c_0 Z) + c_0 b_j Z^2 + c_{j+1} Z`, a block companion matrix of size
/// `2 k`.
pub fn pece_spectral_radius(k: usize, zeta: f64, x: f64) -> f64 {
    let (b, c) = adams_coefficients(k);
    let z = Matrix2::new(0.0, x, -x, -2.0 * zeta * x);
    let z2 = z * z;
    let n = 2 * k;
    let mut m = DMatrix::zeros(n, n);
    for j in 0..k {
        let mut t = z2 * (c[0] * b[j]) + z * c[j + 1];
        if j == 0 {
            t += Matrix2::identity() + z * c[0];
        }
        m.view_mut((0, 2 * j), (2, 2)).copy_from(&t);
    }
    for r in 2..n {
        m[(r, r - 2)] = 1.0;
    }
    m.complex_eigenvalues()
        .iter()
        .map(|e| e.norm())
        .fold(0.0, f64::max)
}

/// The largest `h omega` up to which the order-k PECE formulas are stable on a mode of
/// damping ratio `zeta >= 0` (overdamped modes too: then both eigenvalues are real),
/// from the origin along the mode's eigenvalue rays: a scan in steps of 0.01, then
/// bisection to 1e-6; stable means a spectral radius at most `1 + 1e-12` (round-off of
/// the eigenvalues where a root sits on the unit circle: undamped modes). The first
/// crossing: the tests check on a finer grid that nothing below it is unstable for
/// `zeta` 0.05 and 0.29. For an undamped mode (`zeta` ~ 0) the limits of orders 1, 4, 5,
/// 8 and 9 are tiny (0.002-0.11): those formulas' stability regions do not contain the
/// imaginary axis next to the origin, so an undamped mode grows, slowly, at any step.
/// They are real limits, not artifacts; a trace of damping (zeta 0.01) lifts order 1's
/// to 0.44.
pub fn pece_stability_limit(k: usize, zeta: f64) -> f64 {
    assert!(zeta >= 0.0, "a damping ratio >= 0, not {zeta}");
    let stable = |x: f64| pece_spectral_radius(k, zeta, x) <= 1.0 + 1e-12;
    let (mut lo, mut hi) = (0.0, 0.01);
    while stable(hi) {
        lo = hi;
        hi += 0.01;
        if hi > 10.0 {
            return lo;
        }
    }
    while hi - lo > 1e-6 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The step limit `min over modes of limit(k, zeta_m) / omega_m` [s] of each order
/// k = 1..=12 for modes given as (natural frequency [Hz], damping ratio), with the index
/// of the mode that sets it; modes at 0 Hz (neutral) do not limit. `None` without a
/// limiting mode.
pub fn step_limits(modes: &[(f64, f64)]) -> Option<[(f64, usize); 12]> {
    let mut out = [(f64::INFINITY, usize::MAX); 12];
    for (m, &(f, zeta)) in modes.iter().enumerate() {
        if !(f > 0.0 && f.is_finite() && zeta >= 0.0) {
            continue;
        }
        let omega = 2.0 * std::f64::consts::PI * f;
        for (i, o) in out.iter_mut().enumerate() {
            let h = pece_stability_limit(i + 1, zeta) / omega;
            if h < o.0 {
                *o = (h, m);
            }
        }
    }
    (out[0].1 != usize::MAX).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_are_the_tabulated_adams_formulas() {
        // Hairer, Norsett & Wanner I, Tables III.1.1 and III.1.2 (exact fractions);
        // 1e-12: the f64 polynomial products of at most 4 factors.
        let close = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
        };
        let (ab, am) = adams_coefficients(1);
        assert!(close(&ab, &[1.0]) && close(&am, &[0.5, 0.5]));
        let (ab, am) = adams_coefficients(2);
        assert!(close(&ab, &[1.5, -0.5]));
        assert!(close(&am, &[5.0 / 12.0, 8.0 / 12.0, -1.0 / 12.0]));
        let (ab, am) = adams_coefficients(4);
        assert!(close(
            &ab,
            &[55.0 / 24.0, -59.0 / 24.0, 37.0 / 24.0, -9.0 / 24.0]
        ));
        assert!(close(
            &am,
            &[
                251.0 / 720.0,
                646.0 / 720.0,
                -264.0 / 720.0,
                106.0 / 720.0,
                -19.0 / 720.0
            ]
        ));
    }

    #[test]
    fn coefficients_agree_with_the_backward_difference_recurrence() {
        // A second derivation: the backward-difference forms y_{n+1} = y_n + h sum_i
        // gamma_i nabla^i f_n (Bashforth, gamma_0 = 1, gamma_j = 1 - sum_{i<j} gamma_i /
        // (j + 1 - i)) and y_n + h sum_i gamma*_i nabla^i f_{n+1} (Moulton, gamma*_0 = 1,
        // gamma*_j = -sum_{i<j} gamma*_i / (j + 1 - i)); with nabla^i f_m = sum_j (-1)^j
        // C(i, j) f_{m-j}, the weight of f_{m-j} is (-1)^j sum_{i>=j} gamma_i C(i, j).
        // 1e-10 of the largest weight: the Lagrange products lose ~5 digits at k = 12
        // (weights ~1e3 from cancelling products of 11 factors).
        let mut g = vec![1.0f64];
        let mut gs = vec![1.0f64];
        for j in 1..=12 {
            g.push(1.0 - (0..j).map(|i| g[i] / (j + 1 - i) as f64).sum::<f64>());
            gs.push(-(0..j).map(|i| gs[i] / (j + 1 - i) as f64).sum::<f64>());
        }
        let binom = |i: usize, j: usize| -> f64 {
            (0..j).fold(1.0, |acc, m| acc * (i - m) as f64 / (m + 1) as f64)
        };
        let weight = |gam: &[f64], top: usize, j: usize| -> f64 {
            let sign = if j.is_multiple_of(2) { 1.0 } else { -1.0 };
            sign * (j..=top).map(|i| gam[i] * binom(i, j)).sum::<f64>()
        };
        for k in 1..=12 {
            let (ab, am) = adams_coefficients(k);
            let scale = am.iter().chain(&ab).fold(0.0f64, |m, v| m.max(v.abs()));
            for (j, &w) in ab.iter().enumerate() {
                let r = weight(&g, k - 1, j);
                assert!(
                    (w - r).abs() < 1e-10 * scale,
                    "AB k={k} j={j}: {w} against {r}"
                );
            }
            for (j, &w) in am.iter().enumerate() {
                let r = weight(&gs, k, j);
                assert!(
                    (w - r).abs() < 1e-10 * scale,
                    "AM k={k} j={j}: {w} against {r}"
                );
            }
            // Consistency: the weights of each formula sum to 1 (exact for f = const).
            assert!((ab.iter().sum::<f64>() - 1.0).abs() < 1e-10 * scale);
            assert!((am.iter().sum::<f64>() - 1.0).abs() < 1e-10 * scale);
        }
    }

    #[test]
    fn order_one_is_heun_and_its_limit_solves_the_closed_form() {
        // k = 1: Euler predictor, trapezoidal corrector, final evaluation: Heun's method,
        // R(z) = 1 + z + z^2/2 on the eigenvalue z = x (-zeta + i s). |R|^2 - 1 as a
        // polynomial in x: with u = -zeta, s^2 = 1 - zeta^2,
        // |R|^2 = (1 + u x + (u^2 - s^2) x^2 / 2)^2 + (s x + u s x^2)^2.
        for zeta in [0.05, 0.29, 0.7] {
            let (u, s2) = (-zeta, 1.0 - zeta * zeta);
            let g = |x: f64| {
                let re = 1.0 + u * x + 0.5 * (u * u - s2) * x * x;
                let im2 = s2 * (x + u * x * x).powi(2);
                re * re + im2 - 1.0
            };
            // The closed form's positive root by bisection (g < 0 just right of 0).
            let (mut lo, mut hi) = (1e-6, 4.0);
            assert!(g(lo) < 0.0 && g(hi) > 0.0);
            for _ in 0..100 {
                let m = 0.5 * (lo + hi);
                if g(m) < 0.0 { lo = m } else { hi = m }
            }
            let lim = pece_stability_limit(1, zeta);
            // 2e-6: the limit's bisection stops at 1e-6.
            assert!((lim - lo).abs() < 2e-6, "zeta {zeta}: {lim} against {lo}");
            // And the matrix's spectral radius is |R| itself.
            let x = 0.7 * lo;
            let r = (g(x) + 1.0).sqrt();
            assert!((pece_spectral_radius(1, zeta, x) - r).abs() < 1e-12);
        }
    }

    #[test]
    fn spectral_radius_is_the_growth_rate_of_the_recurrence() {
        // The eigenvalues against the recurrence itself: run y_{n+1} = sum T_j y_{n-j}
        // from a generic start and measure |y_N|^(1/N). Away from the limit (x = 1.5
        // limit) the dominant root separates, so 400 steps after 400 give its modulus to ~1e-3.
        for (k, zeta) in [(3, 0.05), (8, 0.05), (5, 0.29)] {
            let x = 1.5 * pece_stability_limit(k, zeta);
            let rho = pece_spectral_radius(k, zeta, x);
            let (b, c) = adams_coefficients(k);
            let z = Matrix2::new(0.0, x, -x, -2.0 * zeta * x);
            let mut hist: Vec<nalgebra::Vector2<f64>> = (0..k)
                .map(|j| nalgebra::Vector2::new(1.0, 0.3 * j as f64))
                .collect();
            // The second half only: by then the subdominant roots have died out.
            let steps = 400;
            let mut log_growth = 0.0;
            for n in 0..2 * steps {
                // hist[0] = y_n, hist[j] = y_{n-j}.
                let fsum_p: nalgebra::Vector2<f64> = (0..k).map(|j| z * hist[j] * b[j]).sum();
                let yp = hist[0] + fsum_p;
                let fsum_c: nalgebra::Vector2<f64> = (0..k).map(|j| z * hist[j] * c[j + 1]).sum();
                let y = hist[0] + z * yp * c[0] + fsum_c;
                hist.rotate_right(1);
                hist[0] = y;
                let nrm = hist.iter().map(|v| v.norm()).fold(0.0, f64::max);
                if n >= steps {
                    log_growth += nrm.ln();
                }
                for v in hist.iter_mut() {
                    *v /= nrm;
                }
            }
            let rate = (log_growth / steps as f64).exp();
            assert!(rho > 1.0, "k {k}: beyond the limit the radius exceeds 1");
            assert!(
                (rate - rho).abs() < 2e-3 * rho,
                "k {k}: {rate} against {rho}"
            );
        }
    }

    #[test]
    fn step_limits_take_the_binding_mode_of_each_order() {
        // Two modes, 10 Hz lightly damped and 15 Hz well damped, and a neutral one (no
        // limit). Each order's limit is the smaller of the two ratios limit / omega.
        let modes = [(0.0, 0.0), (10.0, 0.05), (15.0, 0.29)];
        let lim = step_limits(&modes).unwrap();
        for (i, &(h, m)) in lim.iter().enumerate() {
            let k = i + 1;
            let h1 = pece_stability_limit(k, 0.05) / (20.0 * std::f64::consts::PI);
            let h2 = pece_stability_limit(k, 0.29) / (30.0 * std::f64::consts::PI);
            assert_eq!(h, h1.min(h2), "order {k}");
            assert_eq!(m, if h1 < h2 { 1 } else { 2 }, "order {k}");
        }
        // Order 1: 0.80 / (20 pi) = 12.7 ms against 1.62 / (30 pi) = 17.2 ms: the 10 Hz
        // mode binds; order 3: 1.176 / (20 pi) = 18.7 ms against 1.186 / (30 pi) = 12.6
        // ms: the 15 Hz one.
        assert_eq!(lim[0].1, 1);
        assert_eq!(lim[2].1, 2);
        assert!(step_limits(&[(0.0, 0.0)]).is_none());
    }

    #[test]
    fn the_stable_interval_is_connected_from_the_origin() {
        // The limit is the first crossing; check on a 10x finer grid that nothing below it
        // is unstable (1e-12 over 1: the radius at the origin is exactly 1 and falls).
        for k in 1..=12 {
            for zeta in [0.05, 0.29] {
                let lim = pece_stability_limit(k, zeta);
                let mut x = 0.001;
                while x < lim {
                    let r = pece_spectral_radius(k, zeta, x);
                    assert!(r <= 1.0 + 1e-12, "k {k} zeta {zeta} x {x}: {r}");
                    x += 0.001;
                }
            }
        }
    }
}
