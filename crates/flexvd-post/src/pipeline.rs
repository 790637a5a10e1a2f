//! vpost's jobs as library calls: load and pair the inputs, render a list of frames in
//! parallel, the default paper figures, the exports. Every file is written atomically
//! (`flexvd_files::write_atomic`), so an interrupted run leaves no half-written picture.

use crate::camera::View;
use crate::error::{PostError, Result};
use crate::export::{csv, vtk};
use crate::plots::{self, Figure};
use crate::render::{FrameOptions, Framing, encode_png, render_frame};
use crate::run_log::RunLog;
use crate::scene::{FrameModel, FrameState, Scene, check_pair};
use flexvd_files::ModesFile;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Logs paired with the modes file they were run with.
pub struct Inputs {
    pub logs: Vec<RunLog>,
    pub modes: ModesFile,
    pub modes_path: PathBuf,
}

impl Inputs {
    pub fn load(logs: &[PathBuf], modes_path: &Path, allow_truncated: bool) -> Result<Inputs> {
        let modes = ModesFile::read(modes_path)?;
        let logs = logs
            .iter()
            .map(|p| {
                let log = RunLog::read(p, allow_truncated)?;
                check_pair(&log, &modes, modes_path)?;
                Ok(log)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Inputs {
            logs,
            modes,
            modes_path: modes_path.to_owned(),
        })
    }

    /// The run drawn in frames: the first damped log, else the first.
    pub fn primary(&self) -> &RunLog {
        self.logs
            .iter()
            .find(|l| l.label != "undamped")
            .unwrap_or(&self.logs[0])
    }
}

/// Creates `dir` (and parents) or says why it cannot.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| PostError::Write {
        path: dir.to_owned(),
        source,
    })?;
    // Creating succeeds on an existing read-only folder: probe that files can be made.
    let probe = dir.join(format!(".vpost-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|source| PostError::Write {
        path: dir.to_owned(),
        source,
    })?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    flexvd_files::write_atomic(path, bytes).map_err(|source| PostError::Write {
        path: path.to_owned(),
        source,
    })
}

/// Times every `1 / fps` seconds over the log (both ends included when they fall on the
/// grid).
pub fn times_every(log: &RunLog, fps: f64) -> Result<Vec<f64>> {
    if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
        return Err(PostError::Option {
            option: "--every".into(),
            value: fps.to_string(),
            expected: "frames per second in (0, 1000]".into(),
        });
    }
    let (t0, t1) = log.t_range();
    let n = ((t1 - t0) * fps + 1e-9).floor() as usize;
    Ok((0..=n).map(|i| t0 + i as f64 / fps).collect())
}

pub fn frame_name(view: View, t: f64) -> String {
    format!("deformed-{}-t{:08.4}.png", view.name(), t)
}

/// Renders `times` of `log` as PNGs into `dir`, in parallel; `tick` is called once per
/// finished frame (a progress bar). Returns the files in time order.
pub fn render_frames(
    log: &RunLog,
    model: &FrameModel,
    times: &[f64],
    opts: &FrameOptions,
    dir: &Path,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<PathBuf>> {
    for &t in times {
        log.locate(t)?;
    }
    let framing = Framing::new(
        model,
        &FrameState::at(log, model, log.t[0])?,
        opts.magnification,
    );
    times
        .par_iter()
        .map(|&t| {
            let st = FrameState::at(log, model, t)?;
            let pix = render_frame(model, &st, &framing, opts)?;
            let path = dir.join(frame_name(opts.view, t));
            write_file(&path, &encode_png(&pix))?;
            tick();
            Ok(path)
        })
        .collect()
}

/// Writes the VTK series of `times` into `dir` (`chassis-NNNNN.vtu` + `chassis.pvd`).
pub fn export_vtk(
    log: &RunLog,
    model: &FrameModel,
    times: &[f64],
    magnification: f64,
    dir: &Path,
) -> Result<PathBuf> {
    let names = times
        .par_iter()
        .enumerate()
        .map(|(i, &t)| {
            let st = FrameState::at(log, model, t)?;
            let scene = Scene::build(model, &st, magnification);
            let mut def = vec![];
            model.curves.deformation(&st.p, &mut def);
            let inertial: Vec<_> = def.iter().map(|d| st.a * d).collect();
            let name = format!("chassis-{i:05}.vtu");
            write_file(&dir.join(&name), vtk::vtu(&scene, &inertial).as_bytes())?;
            Ok((t, name))
        })
        .collect::<Result<Vec<_>>>()?;
    let pvd = dir.join("chassis.pvd");
    write_file(&pvd, vtk::pvd(&names).as_bytes())?;
    Ok(pvd)
}

fn save_figure(fig: &Figure, dir: &Path, w: u32, h: u32) -> Result<PathBuf> {
    let img = plots::render_figure(fig, w, h)?;
    let path = dir.join(format!("{}.png", fig.name));
    write_file(&path, &plots::encode_rgb_png(&img))?;
    Ok(path)
}

/// The time of the largest |A-B deflection|: where Fig. 10's deformed shape is most telling.
pub fn time_of_max_deflection(log: &RunLog) -> f64 {
    let i = log
        .chassis
        .ab_deflection
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .map_or(0, |x| x.0);
    log.t[i]
}

/// Settings of the default figure set.
#[derive(Debug, Clone, Copy)]
pub struct DefaultSet {
    pub plot_size: (u32, u32),
    pub frame_size: (u32, u32),
    pub magnification: f64,
}

/// The paper's figures from our run: Fig. 7, Figs. 8-9 (each log and, with two, overlaid),
/// forces, diagnostics, Fig. 10 (deformed chassis at the largest A-B deflection, in the
/// four views), and the CSV of every log. Returns what was written.
pub fn default_figures(inp: &Inputs, dir: &Path, set: &DefaultSet) -> Result<Vec<PathBuf>> {
    let (pw, ph) = set.plot_size;
    let mut out = vec![];
    let all: Vec<&RunLog> = inp.logs.iter().collect();
    out.push(save_figure(&plots::fig7_com_height(&all), dir, pw, ph)?);
    for log in &inp.logs {
        let (name, title) = if log.label == "undamped" {
            (
                "fig8-ab-undamped",
                "Fig. 8: deflection of A relative to B, undamped",
            )
        } else {
            (
                "fig9-ab-damped",
                "Fig. 9: deflection of A relative to B, damped",
            )
        };
        let title = format!("{title} ({})", log.label);
        out.push(save_figure(
            &plots::ab_deflection(name, &title, &[log]),
            dir,
            pw,
            ph,
        )?);
    }
    if inp.logs.len() > 1 {
        out.push(save_figure(
            &plots::ab_deflection(
                "fig8-9-ab-overlay",
                "Figs. 8-9: deflection of A relative to B",
                &all,
            ),
            dir,
            pw,
            ph,
        )?);
    }
    let primary = inp.primary();
    out.push(save_figure(&plots::forces(primary)?, dir, pw, ph * 3 / 2)?);
    out.push(save_figure(&plots::diagnostics(primary)?, dir, pw, ph * 2)?);
    let model = FrameModel::new(primary, &inp.modes)?;
    let t = time_of_max_deflection(primary);
    for view in View::ALL {
        let opts = FrameOptions {
            view,
            width: set.frame_size.0,
            height: set.frame_size.1,
            magnification: set.magnification,
            draw_undeformed: true,
        };
        let files = render_frames(primary, &model, &[t], &opts, dir, &|| {})?;
        for f in files {
            let named = dir.join(format!("fig10-deformed-{}.png", view.name()));
            std::fs::rename(&f, &named).map_err(|source| PostError::Write {
                path: named.clone(),
                source,
            })?;
            out.push(named);
        }
    }
    for log in &inp.logs {
        let stem = log
            .path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "log".into());
        let path = dir.join(format!("{stem}.csv"));
        write_file(&path, csv::time_histories(log).as_bytes())?;
        out.push(path);
    }
    Ok(out)
}
