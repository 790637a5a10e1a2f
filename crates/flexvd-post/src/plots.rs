//! Time-history figures (plotters, bitmap backend, embedded DejaVu Sans): Fig. 7 (chassis
//! centre of mass height), Figs. 8-9 (A-B deflection), tire and spring forces, and the
//! integrator diagnostics. A figure is built as data first ([`Figure`]: panels of series,
//! exactly what is drawn) and rendered second, so tests can check the plotted numbers.

use crate::error::{PostError, Result};
use crate::run_log::RunLog;
use plotters::prelude::*;
use std::sync::OnceLock;

#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub t: Vec<f64>,
    pub y: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// Panels stacked top to bottom, sharing the time axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub name: String,
    pub panels: Vec<Panel>,
}

fn panel(title: &str, y_label: &str, series: Vec<Series>) -> Panel {
    Panel {
        title: title.into(),
        x_label: "time t [s]".into(),
        y_label: y_label.into(),
        series,
    }
}

/// Fig. 7: vertical (Y) position of the chassis centre of mass.
pub fn fig7_com_height(logs: &[&RunLog]) -> Figure {
    let series = logs
        .iter()
        .map(|l| Series {
            label: l.label.clone(),
            t: l.t.clone(),
            y: l.chassis.com.iter().map(|c| c[1]).collect(),
        })
        .collect();
    Figure {
        name: "fig7-com-height".into(),
        panels: vec![panel(
            "Fig. 7: chassis centre of mass, vertical position",
            "Y of centre of mass [m]",
            series,
        )],
    }
}

/// Figs. 8-9: vertical deflection of A relative to B, one series per log.
pub fn ab_deflection(name: &str, title: &str, logs: &[&RunLog]) -> Figure {
    let series = logs
        .iter()
        .map(|l| Series {
            label: l.label.clone(),
            t: l.t.clone(),
            y: l.chassis.ab_deflection.iter().map(|d| d * 1e3).collect(),
        })
        .collect();
    Figure {
        name: name.into(),
        panels: vec![panel(title, "deflection of A relative to B [mm]", series)],
    }
}

fn need<'a, T>(v: &'a Option<T>, log: &RunLog, topic: &str) -> Result<&'a T> {
    v.as_ref().ok_or_else(|| PostError::MissingChannel {
        path: log.path.clone(),
        topic: topic.into(),
        found: "not enough messages for every sample".into(),
    })
}

/// Tire vertical forces and spring tensions [kN].
pub fn forces(log: &RunLog) -> Result<Figure> {
    let f = need(&log.forces, log, "/forces")?;
    let to_series = |list: &[crate::run_log::NamedSeries]| -> Vec<Series> {
        list.iter()
            .map(|s| Series {
                label: s.name.clone(),
                t: log.t.clone(),
                y: s.values.iter().map(|v| v / 1e3).collect(),
            })
            .collect()
    };
    Ok(Figure {
        name: "forces".into(),
        panels: vec![
            panel(
                &format!("tire vertical forces ({})", log.label),
                "tire force [kN]",
                to_series(&f.tires),
            ),
            panel(
                &format!("suspension spring-damper tensions ({})", log.label),
                "tension [kN]",
                to_series(&f.springs),
            ),
        ],
    })
}

/// Cumulative trapezoid integral of `y` over `t`.
pub fn cumulative_integral(t: &[f64], y: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(t.len());
    let mut acc = 0.0;
    for i in 0..t.len() {
        if i > 0 {
            acc += 0.5 * (y[i] + y[i - 1]) * (t[i] - t[i - 1]);
        }
        out.push(acc);
    }
    out
}

/// Energy balance, constraint residuals, step size and order.
pub fn diagnostics(log: &RunLog) -> Result<Figure> {
    let e = need(&log.energy, log, "/energy")?;
    let d = need(&log.diagnostics, log, "/diagnostics")?;
    let t = &log.t;
    let e0 = e.total[0];
    let dissipated = cumulative_integral(t, &e.dissipation_rate);
    let s = |label: &str, y: Vec<f64>| Series {
        label: label.into(),
        t: t.clone(),
        y,
    };
    // Zero (an exact residual, the first sample's step) has no logarithm: left out (NaN),
    // the line breaks there.
    let log10 = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .map(|x| if *x == 0.0 { f64::NAN } else { x.abs().log10() })
            .collect()
    };
    Ok(Figure {
        name: "diagnostics".into(),
        panels: vec![
            panel(
                &format!(
                    "energy balance ({}); the tire force over the bump is not conservative",
                    log.label
                ),
                "energy [J]",
                vec![
                    s("total - total(0)", e.total.iter().map(|x| x - e0).collect()),
                    s("- dissipated", dissipated.iter().map(|x| -x).collect()),
                    s(
                        "total + dissipated - total(0)",
                        e.total
                            .iter()
                            .zip(&dissipated)
                            .map(|(x, w)| x + w - e0)
                            .collect(),
                    ),
                ],
            ),
            panel(
                "constraint residuals",
                "log10 residual",
                vec![
                    s("position [m]", log10(&d.position_residual)),
                    s("velocity [m/s]", log10(&d.velocity_residual)),
                    s("normalization [-]", log10(&d.normalization_residual)),
                ],
            ),
            panel(
                "integrator step size",
                "log10 step [s]",
                vec![s("step size", log10(&d.step_size))],
            ),
            panel(
                "integrator order",
                "order",
                vec![s("order", d.order.clone())],
            ),
        ],
    })
}

const COLOURS: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];

fn register_font() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        // The embedded font is valid TrueType; plotters keeps the reference.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            crate::text::font_bytes(),
        );
    });
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.06 * span
    } else {
        0.5 * lo.abs().max(1e-3)
    };
    (lo - pad, hi + pad)
}

/// Renders a figure to an RGB image of `w x h` pixels.
pub fn render_figure(fig: &Figure, w: u32, h: u32) -> Result<image::RgbImage> {
    register_font();
    let err = |m: String| PostError::Plot {
        title: fig.name.clone(),
        message: m,
    };
    if fig.panels.is_empty() || fig.panels.iter().any(|p| p.series.is_empty()) {
        return Err(err("nothing to plot".into()));
    }
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let areas = root.split_evenly((fig.panels.len(), 1));
        let font = (h as f64 / fig.panels.len() as f64 / 18.0).clamp(11.0, 22.0);
        for (area, p) in areas.iter().zip(&fig.panels) {
            let (x0, x1) = range(p.series.iter().flat_map(|s| s.t.iter().copied()));
            let (y0, y1) = range(p.series.iter().flat_map(|s| s.y.iter().copied()));
            let mut chart = ChartBuilder::on(area)
                .caption(&p.title, ("sans-serif", font * 1.15))
                .margin(8)
                .x_label_area_size(font * 2.6)
                .y_label_area_size(font * 4.6)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| err(e.to_string()))?;
            chart
                .configure_mesh()
                .x_desc(&p.x_label)
                .y_desc(&p.y_label)
                .label_style(("sans-serif", font))
                .axis_desc_style(("sans-serif", font))
                .light_line_style(WHITE)
                .draw()
                .map_err(|e| err(e.to_string()))?;
            for (i, s) in p.series.iter().enumerate() {
                let c = COLOURS[i % COLOURS.len()];
                // Non-finite values break the line into runs.
                let pts: Vec<(f64, f64)> = s.t.iter().copied().zip(s.y.iter().copied()).collect();
                let mut first = true;
                for run in pts.split(|p| !p.1.is_finite()).filter(|r| !r.is_empty()) {
                    let ann = chart
                        .draw_series(LineSeries::new(run.iter().copied(), c.stroke_width(2)))
                        .map_err(|e| err(e.to_string()))?;
                    if first {
                        ann.label(&s.label).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                        });
                        first = false;
                    }
                }
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .label_font(("sans-serif", font))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(|e| err(e.to_string()))?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok(image::RgbImage::from_raw(w, h, buf).expect("buffer sized w x h x 3"))
}

/// PNG bytes of an RGB image.
pub fn encode_rgb_png(img: &image::RgbImage) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .expect("in-memory PNG encoding does not fail");
    out.into_inner()
}
