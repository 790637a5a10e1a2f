//! The Adams-Bashforth-Moulton PECE integrator on smooth ODEs with known solutions:
//! convergence order at fixed maximum order, order raised and lowered as the problem
//! asks, tolerance proportionality, and dense output.

use flexvd_mbd::error::Failure;
use flexvd_mbd::integrator::OdeSystem;
use flexvd_mbd::integrator::adams::{Adams, AdamsSettings};

/// Kepler orbit with eccentricity 0.5, period 2 pi: after whole periods the state returns
/// to its initial value exactly.
struct Kepler;
fn kepler_y0(e: f64) -> [f64; 4] {
    [1.0 - e, 0.0, 0.0, ((1.0 + e) / (1.0 - e)).sqrt()]
}
impl OdeSystem for Kepler {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Failure> {
        let r3 = (y[0] * y[0] + y[1] * y[1]).powf(1.5);
        dy[0] = y[2];
        dy[1] = y[3];
        dy[2] = -y[0] / r3;
        dy[3] = -y[1] / r3;
        Ok(())
    }
}

/// Integrate to `t_end`, return (max-norm error vs the initial state, steps, orders used).
fn kepler(e: f64, rtol: f64, max_order: usize, periods: f64) -> (f64, usize, Vec<usize>) {
    let mut a = Adams::new(
        4,
        AdamsSettings {
            rtol,
            atol: rtol,
            max_order,
            h_initial: 0.1,
            ..Default::default()
        },
    );
    a.init(0.0, &kepler_y0(e));
    let t_end = 2.0 * std::f64::consts::PI * periods;
    let mut orders = vec![];
    while a.t() < t_end {
        let s = a.step(&mut Kepler).unwrap();
        orders.push(s.order);
    }
    let mut y = [0.0; 4];
    a.interpolate(t_end, &mut y);
    let err = y
        .iter()
        .zip(kepler_y0(e))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    (err, a.stats.steps, orders)
}

/// Least-squares slope of log(y) against log(x).
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

#[test]
fn convergence_order_matches_the_order_of_the_formula() {
    // With the order capped at k, the global error falls as N^-(k+1) with the number of
    // steps: in Shampine-Gordon's PECE, "order k" is the Adams-Bashforth predictor's order
    // and the corrected value is the order k+1 Adams-Moulton one (local extrapolation);
    // the error estimate controls the order-k difference.
    // The circular orbit (e = 0) keeps the step size uniform, so the steps measure h.
    for (k, tols) in [
        (1usize, [1e-4, 1e-5, 1e-6, 1e-7]),
        (2, [1e-5, 1e-6, 1e-7, 1e-8]),
        (4, [1e-6, 1e-7, 1e-8, 1e-9]),
        (6, [1e-8, 1e-9, 1e-10, 1e-11]),
    ] {
        let mut ns = vec![];
        let mut errs = vec![];
        for &tol in &tols {
            let (err, n, orders) = kepler(0.0, tol, k, 5.0);
            assert!(orders.iter().all(|&o| o <= k));
            ns.push(n as f64);
            errs.push(err);
        }
        let p = -slope(&ns, &errs);
        eprintln!("order cap {k}: steps {ns:?} errors {errs:?} observed order {p:.2}");
        // Variable steps make the observed order approximate; +-0.5 separates k+1 from
        // k and k+2, which is what a wrong coefficient would show.
        assert!(
            (p - (k + 1) as f64).abs() < 0.5,
            "order cap {k}: observed {p}"
        );
    }
}

#[test]
fn global_error_is_proportional_to_the_tolerance() {
    let tols = [1e-6, 1e-8, 1e-10, 1e-12];
    let errs: Vec<f64> = tols.iter().map(|&t| kepler(0.5, t, 12, 2.0).0).collect();
    let p = slope(&tols, &errs);
    eprintln!("tolerance proportionality: errors {errs:?}, slope {p:.3}");
    // Error per step control at order k gives error ~ tol^(k/(k+1)), i.e. 0.9-1.0 at the
    // high orders used here; 0.75..1.15 allows for the order changing with tolerance.
    assert!(p > 0.75 && p < 1.15, "{p}");
    // Proportionality proper: err / tol nearly constant over six decades (it is ~500-2000
    // here: two eccentric orbits accumulate local errors in the phase). A spread above 30
    // would mean the controller does not track the tolerance.
    let ratios: Vec<f64> = errs.iter().zip(&tols).map(|(e, t)| e / t).collect();
    let spread = ratios.iter().cloned().fold(0.0, f64::max)
        / ratios.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread < 30.0, "err/tol ratios {ratios:?}");
}

/// y' = -y + s(t) with s jumping from 0 to 1 at t = 1: smooth on both sides, a jump in y'.
struct Jump;
impl OdeSystem for Jump {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Failure> {
        let s = if t >= 1.0 { 1.0 } else { 0.0 };
        dy[0] = -y[0] + s;
        dy[1] = y[0].cos();
        Ok(())
    }
}

#[test]
fn order_is_raised_on_smooth_parts_and_lowered_at_a_jump() {
    let mut a = Adams::new(
        2,
        AdamsSettings {
            rtol: 1e-10,
            atol: 1e-12,
            h_initial: 0.01,
            ..Default::default()
        },
    );
    a.init(0.0, &[1.0, 0.0]);
    let mut trace = vec![];
    while a.t() < 4.0 {
        let s = a.step(&mut Jump).unwrap();
        trace.push((s.t, s.h, s.order));
    }
    let max_before = trace
        .iter()
        .filter(|(t, _, _)| *t < 0.95)
        .map(|x| x.2)
        .max()
        .unwrap();
    let min_at = trace
        .iter()
        .filter(|(t, _, _)| (*t - 1.0).abs() < 0.05)
        .map(|x| x.2)
        .min()
        .unwrap();
    let max_after = trace
        .iter()
        .filter(|(t, _, _)| *t > 2.0)
        .map(|x| x.2)
        .max()
        .unwrap();
    eprintln!(
        "orders: up to {max_before} before the jump, down to {min_at} at it, up to {max_after} after; rejected {}",
        a.stats.rejected_steps
    );
    assert!(
        max_before >= 7,
        "order raised on the smooth start: {max_before}"
    );
    assert!(min_at <= 2, "order lowered at the jump: {min_at}");
    assert!(max_after >= 7, "order raised again after: {max_after}");
    // Accuracy across the jump without an explicit restart: exact y0 = 1 + (e^-1 - 1) e^-(t-1)
    // for t > 1 (y0(1) = e^-1).
    let mut y = [0.0; 2];
    a.interpolate(4.0, &mut y);
    let exact = 1.0 + ((-1.0f64).exp() - 1.0) * (-3.0f64).exp();
    // rtol 1e-10 with a jump the controller handles by tiny steps: error ~1e-10.
    assert!((y[0] - exact).abs() < 1e-8, "{} vs {exact}", y[0]);
}

#[test]
fn dense_output_is_as_accurate_as_the_steps() {
    // Harmonic oscillator: interpolate on a fine grid inside the steps.
    struct Osc;
    impl OdeSystem for Osc {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Failure> {
            dy[0] = y[1];
            dy[1] = -y[0];
            Ok(())
        }
    }
    let mut a = Adams::new(
        2,
        AdamsSettings {
            rtol: 1e-10,
            atol: 1e-10,
            h_initial: 0.01,
            ..Default::default()
        },
    );
    a.init(0.0, &[1.0, 0.0]);
    let mut err: f64 = 0.0;
    let mut y = [0.0; 2];
    let mut t_out = 0.0;
    while a.t() < 10.0 {
        a.step(&mut Osc).unwrap();
        while t_out <= a.t() {
            a.interpolate(t_out, &mut y);
            err = err
                .max((y[0] - t_out.cos()).abs())
                .max((y[1] + t_out.sin()).abs());
            t_out += 0.0137;
        }
    }
    eprintln!("dense output error {err:e} over {} steps", a.stats.steps);
    // Global error at rtol 1e-10 over 10 s is ~1e-9; the interpolant is of the same order.
    assert!(err < 1e-8, "{err}");
}

/// The event location's rollback: a snapshot of only the difference columns the next step
/// can touch (`copy_step_state_from`), taken before a step and copied back after it, puts
/// the integrator where a full copy does, bit for bit: the next 40 steps (through order
/// changes on the eccentric orbit) and the interpolant agree exactly. The snapshots start
/// from another run's state, so a column left stale would show.
#[test]
fn a_step_snapshot_rolls_back_exactly_as_a_full_copy() {
    let settings = AdamsSettings {
        rtol: 1e-10,
        atol: 1e-10,
        max_order: 12,
        h_initial: 0.01,
        ..Default::default()
    };
    let other = |steps: usize| {
        let mut b = Adams::new(4, settings.clone());
        b.init(0.0, &kepler_y0(0.2));
        for _ in 0..steps {
            b.step(&mut Kepler).unwrap();
        }
        b
    };
    let mut a = Adams::new(4, settings.clone());
    a.init(0.0, &kepler_y0(0.8));
    let mut orders = std::collections::BTreeSet::new();
    for step in 0..300 {
        let mut full = other(30);
        let mut part = other(30);
        full.copy_state_from(&a);
        part.copy_step_state_from(&a);
        a.step(&mut Kepler).unwrap();
        orders.insert(a.last_step().order);
        if step % 10 != 0 {
            continue;
        }
        let (mut from_full, mut from_part) = (a.clone(), a.clone());
        from_full.copy_state_from(&full);
        from_part.copy_step_state_from(&part);
        for _ in 0..40 {
            let (sf, sp) = (
                from_full.step(&mut Kepler).unwrap(),
                from_part.step(&mut Kepler).unwrap(),
            );
            assert_eq!((sf.t, sf.h, sf.order), (sp.t, sp.h, sp.order));
            assert_eq!(from_full.y(), from_part.y());
            let tm = from_full.t() - 0.5 * sf.h;
            let (mut yf, mut yp) = ([0.0; 4], [0.0; 4]);
            from_full.interpolate(tm, &mut yf);
            from_part.interpolate(tm, &mut yp);
            assert_eq!(yf, yp);
        }
    }
    // The comparison covered low and high orders.
    assert!(orders.len() >= 5, "orders used: {orders:?}");
}

/// A system without coordinates has no difference columns: its snapshot copies the scalar
/// state and nothing else (the column count was once `phi.len() / n`, a division by zero).
#[test]
fn a_step_snapshot_of_a_system_without_coordinates_copies_its_time() {
    let mut a = Adams::new(0, AdamsSettings::default());
    a.init(1.5, &[]);
    let mut b = Adams::new(0, AdamsSettings::default());
    b.copy_step_state_from(&a);
    assert_eq!(b.t(), 1.5);
    assert_eq!(b.planned_step(), a.planned_step());
    b.copy_state_from(&a);
    assert_eq!(b.t(), 1.5);
}

/// One damped mode about a non-zero rest point, `x'' + 2 zeta omega x' + omega^2 (x - 1)
/// = 0`: once the transient has decayed below the tolerance, only round-off excites the
/// mode, as on the paper vehicle's flat road.
struct Mode {
    omega: f64,
    zeta: f64,
    rest: f64,
}
impl OdeSystem for Mode {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Failure> {
        dy[0] = y[1];
        dy[1] = -2.0 * self.zeta * self.omega * y[1] - self.omega * self.omega * (y[0] - self.rest);
        Ok(())
    }
}

/// Mean `h omega` and the order histogram (index = order) of the steps of the mode at
/// rest: after the decay, over 400 / omega (~64 periods of the mode).
fn steps_at_rest(omega: f64, zeta: f64, rtol: f64) -> (f64, [usize; 13]) {
    let mut a = Adams::new(
        2,
        AdamsSettings {
            rtol,
            atol: rtol / 100.0,
            h_initial: 1e-4,
            ..Default::default()
        },
    );
    a.init(0.0, &[2.0, 0.0]);
    let mut sys = Mode {
        omega,
        zeta,
        rest: 1.0,
    };
    // The transient's amplitude falls as e^-(zeta omega t): e^-40 by t_rest.
    let t_rest = 40.0 / (zeta * omega);
    let t_end = t_rest + 400.0 / omega;
    let (mut sum, mut n) = (0.0, 0usize);
    let mut orders = [0usize; 13];
    while a.t() < t_end {
        let s = a.step(&mut sys).unwrap();
        if s.t > t_rest {
            sum += s.h * omega;
            n += 1;
            orders[s.order] += 1;
        }
    }
    (sum / n as f64, orders)
}

#[test]
fn at_rest_the_step_is_the_stability_limit_of_the_pece_formulas() {
    // Where nothing but round-off moves a stiff mode, the error control cannot bound the
    // step; the formulas' stability does (docs/vdyn-performance.md, "Ninth round": the
    // paper vehicle on the flat road). Then the step is the same over four decades of
    // tolerance and for a 4x stiffer mode (h omega the same), and it follows the
    // stability limits of the orders the controller takes (`integrator::stability`),
    // the low ones where the limits are largest. An accuracy-bound step of order 3 would
    // change 10x over these tolerances.
    use flexvd_mbd::integrator::stability::pece_stability_limit;
    for zeta in [0.05, 0.29] {
        let limits: Vec<f64> = (0..=12)
            .map(|k| {
                if k == 0 {
                    0.0
                } else {
                    pece_stability_limit(k, zeta)
                }
            })
            .collect();
        let mut seen = vec![];
        for omega in [100.0, 400.0] {
            for rtol in [1e-5, 1e-7, 1e-9] {
                let (hw, orders) = steps_at_rest(omega, zeta, rtol);
                let all: usize = orders.iter().sum();
                // The limit of each step's own order, averaged like h omega (per step).
                let limit =
                    (1..=12).map(|k| orders[k] as f64 * limits[k]).sum::<f64>() / all as f64;
                let ratio = hw / limit;
                eprintln!(
                    "at rest, zeta {zeta} omega {omega} rtol {rtol:e}: h omega {hw:.3}, the orders' limit {limit:.3} (ratio {ratio:.3}), orders {:?}",
                    &orders[1..]
                );
                // The saw-tooth about the limit: grown past it while the perturbation it
                // amplifies is still below the tolerance, then cut. Measured 0.99-1.05
                // over the 12 cases; the bounds leave ~10 % for the saw-tooth's phase,
                // far inside the 10x that would say accuracy.
                assert!(
                    (0.9..=1.15).contains(&ratio),
                    "zeta {zeta} omega {omega} rtol {rtol}: h omega {hw:.3} against the orders' limit {limit:.3}, orders {orders:?}"
                );
                // 90 %: the controller's order stays low, where the limits are largest.
                let low: usize = orders[1..=4].iter().sum();
                assert!(10 * low >= 9 * all, "orders {orders:?}");
                seen.push(hw);
            }
        }
        let (lo, hi) = seen
            .iter()
            .fold((f64::MAX, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
        // 1.2: the saw-tooth's phase at the window's ends and the order mix (measured
        // 1.04 and 1.05); an accuracy-bound step would spread 10x.
        assert!(hi / lo < 1.2, "zeta {zeta}: h omega {seen:?}");
    }
}

#[test]
fn pinned_steps_grow_as_the_amplification_matrix_says() {
    // The integrator itself against `integrator::stability`'s model of it: with the step
    // pinned (h_min ~ h_max = h), the order capped at k and tolerances too loose to reject
    // anything, a damped mode about 0 grows or decays per step at the spectral radius of
    // the model's amplification matrix, on both sides of the stability limit. Only where
    // the controller kept order k through the measured window (checked, to 98 %: beyond the
    // limit at orders above 3 it lowers the order and stays stable, which the at-rest
    // test above relies on). So the growing, parasitic roots are checked at orders 1-3
    // and the limits' place by the sign of rho - 1; at the higher orders the decaying
    // cases check mostly the principal root. The rate over steps 300-600: 3e-3
    // relative, the leftovers of the subdominant roots (measured within 9e-4).
    use flexvd_mbd::integrator::stability::{pece_spectral_radius, pece_stability_limit};
    let cases: [(usize, f64, &[f64]); 9] = [
        (1, 0.29, &[0.5, 0.9, 1.1, 1.3]),
        (2, 0.05, &[0.3, 1.1, 1.3]),
        (3, 0.29, &[0.3, 0.5, 1.1, 1.3]),
        (4, 0.05, &[0.5]),
        (5, 0.29, &[0.5]),
        (6, 0.05, &[0.5]),
        (8, 0.05, &[0.5, 0.9]),
        (8, 0.29, &[0.5]),
        (10, 0.05, &[0.5, 0.9]),
    ];
    for (k, zeta, factors) in cases {
        for &f in factors {
            let omega = 100.0;
            let x = f * pece_stability_limit(k, zeta);
            let h = x / omega;
            let mut a = Adams::new(
                2,
                AdamsSettings {
                    rtol: 1e12,
                    atol: 1e12,
                    max_order: k,
                    h_max: h,
                    h_min: 0.999 * h,
                    h_initial: h,
                },
            );
            a.init(0.0, &[1.0, 0.0]);
            let mut sys = Mode {
                omega,
                zeta,
                rest: 0.0,
            };
            let (mut n300, mut n600, mut at_k, mut same_h) = (0.0, 0.0, 0usize, true);
            for n in 1..=600 {
                let s = a.step(&mut sys).unwrap();
                let y = a.y();
                let norm = y[0].hypot(y[1] / omega);
                if n > 300 {
                    at_k += usize::from(s.order == k);
                    same_h &= (s.h - h).abs() <= 1e-12 * h;
                }
                if n == 300 {
                    n300 = norm;
                }
                n600 = norm;
            }
            // 98 %: a step or two at a lower order while the solution decays leave the rate
            // within the tolerance below.
            assert!(
                same_h && at_k >= 294,
                "k {k} zeta {zeta} x {x}: {at_k} of 300 steps at order {k}, step kept {same_h}"
            );
            let rate = (n600 / n300).powf(1.0 / 300.0);
            let rho = pece_spectral_radius(k, zeta, x);
            eprintln!(
                "pinned k {k} zeta {zeta} h omega {x:.3}: rate {rate:.5}, spectral radius {rho:.5}"
            );
            assert!(
                (rate - rho).abs() < 3e-3 * rho,
                "k {k} zeta {zeta} x {x}: {rate} against {rho}"
            );
            assert_eq!(
                rho > 1.0,
                f > 1.0,
                "k {k}: the limit separates growth from decay"
            );
        }
    }
}
