//! Time-history figures (plotters, embedded DejaVu Sans): the chassis centre-of-mass
//! height, the A-B deflection, tire and spring forces, and the integrator diagnostics. A
//! figure is built as data first ([`Figure`]: panels of series, exactly what is drawn) and
//! rendered second ([`render_figure`] to pixels, [`render_svg`] to SVG), so tests can check
//! the plotted numbers. Titles say what is plotted; the paper's figure numbers are added by
//! the caller only for the paper's own figure set (`vpost --paper`).

use crate::error::{PostError, Result};
use crate::run_log::RunLog;
use plotters::coord::Shift;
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
    /// Logarithmic y axis (residuals, step size): non-positive values are left out.
    pub log_y: bool,
}

/// A vertical line at an event time with a short label (a wheel reaching the bump).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    pub t: f64,
    pub label: String,
}

/// Panels stacked top to bottom, sharing the time axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub name: String,
    pub panels: Vec<Panel>,
    /// Drawn on every panel.
    pub markers: Vec<Marker>,
}

impl Figure {
    /// Keeps the samples with `from <= t <= to` (either bound optional) and the markers
    /// inside; errors if that leaves a series empty.
    pub fn window(mut self, from: Option<f64>, to: Option<f64>) -> Result<Figure> {
        let lo = from.unwrap_or(f64::NEG_INFINITY);
        let hi = to.unwrap_or(f64::INFINITY);
        for p in &mut self.panels {
            for s in &mut p.series {
                let keep: Vec<usize> = (0..s.t.len())
                    .filter(|&i| s.t[i] >= lo && s.t[i] <= hi)
                    .collect();
                if keep.is_empty() {
                    return Err(PostError::Option {
                        option: "--from/--to".into(),
                        value: format!("{lo}..{hi}"),
                        expected: format!(
                            "a window that holds samples of '{}' (logged {} to {} s)",
                            s.label,
                            s.t.first().copied().unwrap_or(f64::NAN),
                            s.t.last().copied().unwrap_or(f64::NAN)
                        ),
                    });
                }
                s.t = keep.iter().map(|&i| s.t[i]).collect();
                s.y = keep.iter().map(|&i| s.y[i]).collect();
            }
        }
        self.markers.retain(|m| m.t >= lo && m.t <= hi);
        Ok(self)
    }
}

fn panel(title: &str, y_label: &str, series: Vec<Series>) -> Panel {
    Panel {
        title: title.into(),
        x_label: "time t [s]".into(),
        y_label: y_label.into(),
        series,
        log_y: false,
    }
}

fn figure(name: &str, panels: Vec<Panel>) -> Figure {
    Figure {
        name: name.into(),
        panels,
        markers: vec![],
    }
}

/// Vertical (Y) position of the chassis centre of mass, one series per log (the paper's
/// Fig. 7).
pub fn com_height(logs: &[&RunLog]) -> Figure {
    let series = logs
        .iter()
        .map(|l| Series {
            label: l.label.clone(),
            t: l.t.clone(),
            y: l.chassis.com.iter().map(|c| c[1]).collect(),
        })
        .collect();
    figure(
        "com-height",
        vec![panel(
            "chassis centre of mass, vertical position",
            "Y of centre of mass [m]",
            series,
        )],
    )
}

/// Vertical deflection of A relative to B, one series per log (the paper's Figs. 8-9).
pub fn ab_deflection(name: &str, title: &str, logs: &[&RunLog]) -> Figure {
    let series = logs
        .iter()
        .map(|l| Series {
            label: l.label.clone(),
            t: l.t.clone(),
            y: l.chassis.ab_deflection.iter().map(|d| d * 1e3).collect(),
        })
        .collect();
    figure(
        name,
        vec![panel(title, "deflection of A relative to B [mm]", series)],
    )
}

fn need<'a, T>(v: &'a Option<T>, log: &RunLog, topic: &str) -> Result<&'a T> {
    v.as_ref().ok_or_else(|| PostError::MissingChannel {
        path: log.path.clone(),
        topic: topic.into(),
        found: "not enough messages for every sample".into(),
    })
}

/// Tire vertical forces and spring-damper forces [kN], the latter with compression
/// positive (the suspension engineer's sign; the log's `/forces` holds tensions).
pub fn forces(log: &RunLog) -> Result<Figure> {
    let f = need(&log.forces, log, "/forces")?;
    let to_series = |list: &[crate::run_log::NamedSeries], sign: f64| -> Vec<Series> {
        list.iter()
            .map(|s| Series {
                label: s.name.clone(),
                t: log.t.clone(),
                y: s.values.iter().map(|v| sign * v / 1e3).collect(),
            })
            .collect()
    };
    Ok(figure(
        "forces",
        vec![
            panel(
                &format!("tire vertical forces: {}", log.label),
                "tire force [kN]",
                to_series(&f.tires, 1.0),
            ),
            panel(
                &format!("suspension spring-damper forces: {}", log.label),
                "compression force [kN]",
                to_series(&f.springs, -1.0),
            ),
        ],
    ))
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

/// Energy balance, constraint residuals, step size (both on log axes) and order.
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
    let abs = |v: &[f64]| -> Vec<f64> { v.iter().map(|x| x.abs()).collect() };
    let mut residuals = panel(
        "constraint residuals",
        "residual",
        vec![
            s("position [m]", abs(&d.position_residual)),
            s("velocity [m/s]", abs(&d.velocity_residual)),
            s("normalization [-]", abs(&d.normalization_residual)),
        ],
    );
    residuals.log_y = true;
    let mut step = panel(
        "integrator step size",
        "step size [s]",
        vec![s("step size", d.step_size.clone())],
    );
    step.log_y = true;
    Ok(figure(
        "diagnostics",
        vec![
            panel(
                &format!(
                    "energy balance: {}; the tire force over the bump is not conservative",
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
            residuals,
            step,
            panel(
                "integrator order",
                "order",
                vec![s("order", d.order.clone())],
            ),
        ],
    ))
}

/// The series palette (also flexvd-sweep's report plots).
pub const COLOURS: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];

/// Registers the embedded DejaVu Sans as plotters' "sans-serif" (once; no system fonts).
pub fn register_font() {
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

/// Gap between the legend box and the plot frame, and the legend's inner padding, in
/// output pixels (times the supersampling factor when drawn at a larger scale).
const LEGEND_INSET: f64 = 10.0;
const LEGEND_PAD: f64 = 8.0;

/// Size of a panel's legend box in drawing pixels, as plotters lays it out: the label
/// column (widest label in the embedded font, one line of 1.2 font sizes each), the sample
/// line area and the padding on both sides.
fn legend_box(p: &Panel, font: f64, px: f64) -> (f64, f64) {
    let text_w = p
        .series
        .iter()
        .map(|s| crate::text::text_width(&s.label, font as f32) as f64)
        .fold(0.0, f64::max);
    let lines = p.series.len() as f64;
    (
        text_w + 28.0 * px + 2.0 * LEGEND_PAD * px,
        lines * 1.2 * font + 2.0 * LEGEND_PAD * px,
    )
}

/// The corner of the plot frame for a panel's legend: the one whose legend-sized box
/// (`frac` of the frame's width and height) covers the fewest data points and event
/// labels, preferring upper left, upper right, lower left, lower right on ties. Returns
/// ((right, lower), how many points it hides).
fn legend_corner(
    p: &Panel,
    markers: &[Marker],
    x: (f64, f64),
    y: (f64, f64),
    frac: (f64, f64),
) -> ((bool, bool), usize) {
    let ty = |v: f64| {
        if p.log_y {
            v.max(f64::MIN_POSITIVE).log10()
        } else {
            v
        }
    };
    let (ya, yb) = (ty(y.0), ty(y.1));
    let u = |t: f64| (t - x.0) / (x.1 - x.0);
    let v = |val: f64| (ty(val) - ya) / (yb - ya);
    let corners = [(false, false), (true, false), (false, true), (true, true)];
    let inside = |(right, lower): (bool, bool), uu: f64, vv: f64| {
        let in_u = if right {
            uu >= 1.0 - frac.0
        } else {
            uu <= frac.0
        };
        let in_v = if lower {
            vv <= frac.1
        } else {
            vv >= 1.0 - frac.1
        };
        in_u && in_v
    };
    let mut best = (usize::MAX, corners[0]);
    for c in corners {
        let mut n = 0;
        for s in &p.series {
            for (t, val) in s.t.iter().zip(&s.y) {
                if val.is_finite() && inside(c, u(*t), v(*val)) {
                    n += 1;
                }
            }
        }
        // An event label is drawn at the top, to the right of its line: count it heavily.
        for m in markers {
            if inside(c, u(m.t), 1.0) || inside(c, u(m.t) + 0.1, 1.0) {
                n += 1000;
            }
        }
        if n < best.0 {
            best = (n, c);
        }
    }
    (best.1, best.0)
}

fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (1e-3, 1.0) } else { (0.0, 1.0) };
    }
    if log {
        // Whole decades: the axis reads as powers of ten.
        return (
            10f64.powf(lo.log10().floor()),
            10f64.powf(hi.log10().ceil().max(lo.log10().floor() + 1.0)),
        );
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.06 * span
    } else {
        0.5 * lo.abs().max(1e-3)
    };
    (lo - pad, hi + pad)
}

/// A number as a tick label: `decimals` places, and U+2212 for the minus sign.
/// More places (up to three) where a tick needs them: plotters may put the ticks at a finer
/// step than [`tick_decimals`] foresees (every 0.5 where it foresaw 1), and a tick at 2.5
/// must not read "2".
pub fn tick_label(v: f64, decimals: usize) -> String {
    let decimals = places(v, decimals);
    let v = if v.abs() < 0.5 * 10f64.powi(-(decimals as i32)) {
        0.0
    } else {
        v
    };
    format!("{v:.decimals$}").replace('-', "\u{2212}")
}

/// Decimal places that tell an axis' ticks apart, the same for every tick: plotters puts
/// about `ticks` ticks on multiples of the smallest 1, 2 or 5 times a power of ten that is
/// at least `(hi - lo) / ticks`; that step's decimals.
pub fn tick_decimals(lo: f64, hi: f64, ticks: usize) -> usize {
    let raw = (hi - lo).abs() / ticks.max(1) as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return 0;
    }
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * p);
    (-step.log10().floor()).clamp(0.0, 12.0) as usize
}

/// Decimal places for a linear axis over `lo..hi` in the mesh's default configuration
/// (11 labels): those every tick that plotters draws there needs (its key points for 11
/// labels, computed by plotters itself), the same for all. [`tick_decimals`] alone can be
/// one short: over Fig. 9's axis plotters puts a tick every 0.5 mm where 10 ticks of the
/// smallest nice step at least a tenth of the range foresee 1 mm.
pub fn axis_decimals(lo: f64, hi: f64) -> usize {
    use plotters::coord::ranged1d::Ranged;
    let d = tick_decimals(lo, hi, 10);
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return d;
    }
    let points = plotters::coord::types::RangedCoordf64::from(lo..hi).key_points(MESH_LABELS);
    points.iter().map(|v| places(*v, d)).max().unwrap_or(d)
}

/// Labels per axis of plotters' mesh (its default, which the figures keep).
const MESH_LABELS: usize = 11;

/// The places `v` needs from `decimals` on (at most three more); see [`tick_label`].
fn places(v: f64, decimals: usize) -> usize {
    let (mut decimals, most) = (decimals, decimals + 3);
    while decimals < most {
        // Within 5 % of the last place: on the labels' grid (up to rounding noise, or an
        // offset too small to show, such as -1e-5 at one place, which reads 0.0).
        let scaled = v * 10f64.powi(decimals as i32);
        if (scaled - scaled.round()).abs() <= 0.05 {
            break;
        }
        decimals += 1;
    }
    decimals
}

/// A power of ten as a tick label: `10^k` written `1e−k`.
pub fn decade_label(v: f64) -> String {
    let k = v.log10().round() as i32;
    format!("1e{k}").replace('-', "\u{2212}")
}

/// Draws `fig` into `root`; `px` is the size of one design pixel (supersampling).
fn draw_figure<DB: DrawingBackend>(
    fig: &Figure,
    root: &DrawingArea<DB, Shift>,
    h: u32,
    px: f64,
) -> Result<()> {
    register_font();
    let err = |m: String| PostError::Plot {
        title: fig.name.clone(),
        message: m,
    };
    if fig.panels.is_empty() || fig.panels.iter().any(|p| p.series.is_empty()) {
        return Err(err("nothing to plot".into()));
    }
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let areas = root.split_evenly((fig.panels.len(), 1));
    let font = (h as f64 / fig.panels.len() as f64 / 18.0).clamp(11.0, 22.0) * px;
    let width = (2.0 * px).round().max(1.0) as u32;
    for (area, p) in areas.iter().zip(&fig.panels) {
        let (x0, x1) = range(p.series.iter().flat_map(|s| s.t.iter().copied()), false);
        let (y0, mut y1) = range(p.series.iter().flat_map(|s| s.y.iter().copied()), p.log_y);
        // The legend's corner (and headroom for it when every corner would hide data):
        // the plotting area estimated from the panel minus the label areas, caption and
        // margins set below.
        let (aw, ah) = area.dim_in_pixel();
        let plot_w = (aw as f64 - font * 4.6 - 16.0 * px).max(1.0);
        let plot_h = (ah as f64 - font * 2.6 - font * 1.15 * 1.6 - 16.0 * px).max(1.0);
        let legend = legend_box(p, font, px);
        let frac = (
            (legend.0 + 2.0 * LEGEND_INSET * px) / plot_w,
            (legend.1 + 2.0 * LEGEND_INSET * px) / plot_h,
        );
        let (mut corner, hidden) = legend_corner(p, &fig.markers, (x0, x1), (y0, y1), frac);
        if hidden > 0 && frac.1 < 0.6 {
            // A free band on top, as tall as the legend.
            let grow = frac.1 / (1.0 - frac.1);
            y1 = if p.log_y {
                10f64.powf(y1.log10() + (y1.log10() - y0.log10()) * grow)
            } else {
                y1 + (y1 - y0) * grow
            };
            corner = legend_corner(p, &fig.markers, (x0, x1), (y0, y1), frac).0;
        }
        let mut builder = ChartBuilder::on(area);
        builder
            .caption(&p.title, ("sans-serif", font * 1.15))
            .margin(8.0 * px)
            .x_label_area_size(font * 2.6)
            .y_label_area_size(font * 4.6);
        let xd = axis_decimals(x0, x1);
        let yd = axis_decimals(y0, y1);
        macro_rules! body {
            ($chart:ident, $ylab:expr) => {{
                $chart
                    .configure_mesh()
                    .x_desc(&p.x_label)
                    .y_desc(&p.y_label)
                    .x_label_formatter(&|v| tick_label(*v, xd))
                    .y_label_formatter(&$ylab)
                    .label_style(("sans-serif", font))
                    .axis_desc_style(("sans-serif", font))
                    .axis_style(BLACK.stroke_width((px.round() as u32).max(1)))
                    .bold_line_style(
                        RGBColor(225, 225, 225).stroke_width((px.round() as u32).max(1)),
                    )
                    .light_line_style(WHITE)
                    .draw()
                    .map_err(|e| err(e.to_string()))?;
                for m in &fig.markers {
                    let grey = RGBColor(120, 120, 120);
                    $chart
                        .draw_series(LineSeries::new(
                            [(m.t, y0), (m.t, y1)],
                            grey.stroke_width((px.round() as u32).max(1)),
                        ))
                        .map_err(|e| err(e.to_string()))?;
                    $chart
                        .draw_series(std::iter::once(Text::new(
                            m.label.clone(),
                            (m.t, y1),
                            ("sans-serif", font * 0.8).into_font().color(&grey),
                        )))
                        .map_err(|e| err(e.to_string()))?;
                }
                for (i, s) in p.series.iter().enumerate() {
                    let c = COLOURS[i % COLOURS.len()];
                    // Non-finite values (and, on a log axis, non-positive ones) break the
                    // line into runs.
                    let pts: Vec<(f64, f64)> =
                        s.t.iter().copied().zip(s.y.iter().copied()).collect();
                    let mut first = true;
                    for run in pts
                        .split(|q| !q.1.is_finite() || (p.log_y && q.1 <= 0.0))
                        .filter(|r| !r.is_empty())
                    {
                        let ann = $chart
                            .draw_series(LineSeries::new(
                                run.iter().copied(),
                                c.stroke_width(width),
                            ))
                            .map_err(|e| err(e.to_string()))?;
                        if first {
                            ann.label(&s.label).legend(move |(x, y)| {
                                PathElement::new(
                                    vec![(x, y), (x + (20.0 * px) as i32, y)],
                                    c.stroke_width(width),
                                )
                            });
                            first = false;
                        }
                    }
                }
                let (area_w, area_h) = $chart.plotting_area().dim_in_pixel();
                let (right, lower) = corner;
                let inset = LEGEND_INSET * px;
                let lx = if right {
                    area_w as f64 - legend.0 - inset
                } else {
                    inset
                };
                let ly = if lower {
                    area_h as f64 - legend.1 - inset
                } else {
                    inset
                };
                $chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::Coordinate(lx as i32, ly as i32))
                    .margin((LEGEND_PAD * px) as u32)
                    .label_font(("sans-serif", font))
                    .legend_area_size((28.0 * px) as i32)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|e| err(e.to_string()))?;
            }};
        }
        if p.log_y {
            let mut chart = builder
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(|e| err(e.to_string()))?;
            body!(chart, |v: &f64| decade_label(*v));
        } else {
            let mut chart = builder
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| err(e.to_string()))?;
            body!(chart, |v: &f64| tick_label(*v, yd));
        }
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// Supersampling factor of bitmap figures: plotters' bitmap lines are not anti-aliased,
/// so the figure is drawn at 3x and averaged down (3x3 box filter).
const SUPERSAMPLE: u32 = 3;

/// Renders a figure to an anti-aliased RGB image of `w x h` pixels.
pub fn render_figure(fig: &Figure, w: u32, h: u32) -> Result<image::RgbImage> {
    let k = SUPERSAMPLE;
    let (bw, bh) = (w * k, h * k);
    let mut buf = vec![255u8; (bw * bh * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (bw, bh)).into_drawing_area();
        draw_figure(fig, &root, h, k as f64)?;
    }
    // Box-filter down: each output pixel is the mean of its k x k block.
    let mut out = vec![0u8; (w * h * 3) as usize];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..k {
                    let row = ((y * k + dy) * bw) as usize;
                    for dx in 0..k {
                        sum += buf[(row + (x * k + dx) as usize) * 3 + c] as u32;
                    }
                }
                out[((y * w + x) * 3) as usize + c] = ((sum + k * k / 2) / (k * k)) as u8;
            }
        }
    }
    Ok(image::RgbImage::from_raw(w, h, out).expect("buffer sized w x h x 3"))
}

/// Renders a figure as SVG text of `w x h` user units (text as `<text>` in the
/// "sans-serif" family: a viewer draws it with its own fonts).
pub fn render_svg(fig: &Figure, w: u32, h: u32) -> Result<String> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (w, h)).into_drawing_area();
        draw_figure(fig, &root, h, 1.0)?;
    }
    Ok(s)
}

/// Renders a figure as a one-page vector PDF of `w x h` points: the SVG of
/// [`render_svg`] converted by svg2pdf with the embedded DejaVu Sans as the "sans-serif"
/// family, so the text is real (selectable, searchable) text in the same font as the PNG.
pub fn render_pdf(fig: &Figure, w: u32, h: u32) -> Result<Vec<u8>> {
    use svg2pdf::usvg;
    let svg = render_svg(fig, w, h)?;
    let mut options = usvg::Options::default();
    {
        let db = options.fontdb_mut();
        db.load_font_data(crate::text::font_bytes().to_vec());
        db.set_sans_serif_family("DejaVu Sans");
    }
    let bad = |what: &str, e: String| PostError::Plot {
        title: fig.name.clone(),
        message: format!("{what}: {e}"),
    };
    let tree =
        usvg::Tree::from_str(&svg, &options).map_err(|e| bad("SVG for the PDF", e.to_string()))?;
    svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions::default(),
    )
    .map_err(|e| bad("PDF conversion", e.to_string()))
}

/// PNG bytes of an RGB image.
pub fn encode_rgb_png(img: &image::RgbImage) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png)
        .expect("in-memory PNG encoding does not fail");
    out.into_inner()
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::coord::ranged1d::Ranged;
    use plotters::coord::types::RangedCoordf64;

    /// The labels plotters' mesh draws (its bold key points, 11 by default) read apart, on
    /// ranges like the figures' (Fig. 9's A-B deflection in mm, times, forces): the same
    /// label twice would be a misread axis. Fig. 9 drew "3, 2, 2, 2, 1" for ticks every
    /// 0.5 mm before the labels took more places where a tick needs them.
    #[test]
    fn every_tick_label_is_distinct() {
        for (lo, hi) in [
            (-2.56, 3.06),
            (-2.56, 3.5),
            (0.0, 4.0),
            (-1.76, 3.03),
            (2121.0, 4890.0),
            (0.0, 20.0),
            (-0.013, 0.021),
        ] {
            let d = axis_decimals(lo, hi);
            let points = RangedCoordf64::from(lo..hi).key_points(MESH_LABELS);
            let labels: Vec<String> = points.iter().map(|v| tick_label(*v, d)).collect();
            let mut unique = labels.clone();
            unique.dedup();
            assert_eq!(unique, labels, "range {lo}..{hi}: {labels:?}");
            let fixed: Vec<String> = points.iter().map(|v| tick_label_fixed(*v, d)).collect();
            assert_eq!(fixed, labels, "range {lo}..{hi}: one precision for all");
        }
        // Fig. 9's axis (ticks every 0.5 mm: one place) and Figs. 8-9's (every 1 mm: none).
        assert_eq!(axis_decimals(-1.96, 3.3), 1);
        assert_eq!(axis_decimals(-2.2, 3.5), 0);
        assert_eq!(tick_label(2.5, 0), "2.5");
        assert_eq!(tick_label(2.0, 0), "2");
        assert_eq!(tick_label(-0.5, 0), "\u{2212}0.5");
        assert_eq!(
            tick_label(1.0 / 3.0, 0),
            "0.333",
            "at most three places more"
        );
        assert_eq!(tick_label(-0.00001, 1), "0.0", "noise does not add places");
        assert_eq!(axis_decimals(0.0, 4.0), 1);
    }

    /// The label at exactly `decimals` places.
    fn tick_label_fixed(v: f64, decimals: usize) -> String {
        let v = if v.abs() < 0.5 * 10f64.powi(-(decimals as i32)) {
            0.0
        } else {
            v
        };
        format!("{v:.decimals$}").replace('-', "\u{2212}")
    }
}
