//! The logged time histories as one CSV table, one row per output sample, SI units in the
//! column names. Hand-written: the cells are numbers and fixed identifiers, so nothing
//! needs quoting (names from the log are checked for separators).

use crate::run_log::RunLog;
use std::fmt::Write;

fn safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The CSV text: time, chassis (com, R, th, p, A-B deflection), forces, energy,
/// diagnostics (the last three when logged).
pub fn time_histories(log: &RunLog) -> String {
    let mut cols: Vec<(String, Vec<f64>)> = vec![("t_s".into(), log.t.clone())];
    let ch = &log.chassis;
    for (k, ax) in ["x", "y", "z"].iter().enumerate() {
        cols.push((format!("com_{ax}_m"), ch.com.iter().map(|c| c[k]).collect()));
    }
    for (k, ax) in ["x", "y", "z"].iter().enumerate() {
        cols.push((format!("R_{ax}_m"), ch.r.iter().map(|c| c[k]).collect()));
    }
    for k in 0..4 {
        cols.push((format!("th{k}"), ch.th.iter().map(|c| c[k]).collect()));
    }
    for a in 0..log.modes_used {
        cols.push((
            format!("p{}_sqrtkg_m", a + 1),
            ch.p.iter().map(|p| p[a]).collect(),
        ));
    }
    cols.push(("ab_deflection_m".into(), ch.ab_deflection.clone()));
    if let Some(f) = &log.forces {
        for s in &f.tires {
            cols.push((format!("{}_force_N", safe(&s.name)), s.values.clone()));
        }
        for s in &f.springs {
            cols.push((format!("{}_tension_N", safe(&s.name)), s.values.clone()));
        }
    }
    if let Some(e) = &log.energy {
        for (n, v) in [
            ("kinetic", &e.kinetic),
            ("gravity", &e.gravity),
            ("springs", &e.springs),
            ("tires", &e.tires),
            ("strain", &e.strain),
            ("total", &e.total),
        ] {
            cols.push((format!("energy_{n}_J"), v.clone()));
        }
        cols.push(("dissipation_rate_W".into(), e.dissipation_rate.clone()));
    }
    if let Some(d) = &log.diagnostics {
        for (n, v) in [
            ("position_residual_m", &d.position_residual),
            ("velocity_residual_m_per_s", &d.velocity_residual),
            ("normalization_residual", &d.normalization_residual),
            ("step_size_s", &d.step_size),
            ("order", &d.order),
        ] {
            cols.push((n.to_string(), v.clone()));
        }
    }
    let mut out = String::new();
    let header: Vec<&str> = cols.iter().map(|c| c.0.as_str()).collect();
    out.push_str(&header.join(","));
    out.push('\n');
    for i in 0..log.t.len() {
        for (j, c) in cols.iter().enumerate() {
            if j > 0 {
                out.push(',');
            }
            // `{:e}` round-trips an f64 exactly (shortest representation).
            let _ = write!(out, "{:e}", c.1[i]);
        }
        out.push('\n');
    }
    out
}
