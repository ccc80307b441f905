//! The frames of `eddy run`: frame `k` of a run is its state at `k`
//! frame times (frame 0 the start), written in each format the scene asks
//! for, with the `.pvd` series and `stats.csv` kept in step.

use std::path::{Path, PathBuf};

use eddy_io::{
    FrameMeta, FrameStats, StatsCsv, VtkEncoding, read_pvd, write_ply, write_pvd, write_vtp,
};
use eddy_scene::{Format, Scene};
use eddy_solvers::{Energy, FluidParams, LastStep, Particles, StepReport};
use glam::Vec3;

use crate::view::RunRenderer;

/// A frame's file name, without its extension.
pub fn frame_name(k: u32) -> String {
    format!("frame_{k:04}")
}

/// Where a run's frames go, and the series and statistics written so far.
pub struct FrameWriter<'a> {
    out: &'a Path,
    vtk: VtkEncoding,
    formats: &'a [Format],
    pvd_path: PathBuf,
    series: Vec<(f64, String)>,
    csv: StatsCsv,
    fluids: Vec<FluidParams>,
    gravity: Vec3,
    /// What every frame says besides its time.
    meta: FrameMeta,
    /// With `eddy run --render`: draws each frame as a PNG.
    renderer: Option<RunRenderer>,
}

impl<'a> FrameWriter<'a> {
    /// The writer of `scene`'s frames into `out` (`.vtp` frames encoded
    /// as `vtk` says, each naming `tank` as its tank), where frames `0..=done`
    /// exist already (a resumed run: the series and statistics keep theirs
    /// and drop anything after), or none (`done` is `None`).
    ///
    /// # Errors
    /// If the earlier run's series or statistics cannot be read.
    pub fn open(
        scene: &'a Scene,
        (out, vtk, tank): (&'a Path, VtkEncoding, Option<[Vec3; 2]>),
        done: Option<u32>,
    ) -> Result<Self, String> {
        let formats = &scene.output.formats;
        let kept = done.map_or(0, |k| k as usize + 1);
        let csv_path = out.join("stats.csv");
        let csv = if kept > 0 && formats.contains(&Format::Csv) {
            StatsCsv::resume(&csv_path, kept).map_err(|e| e.to_string())?
        } else {
            StatsCsv::new(&csv_path)
        };
        let pvd_path = out.join(format!("{}.pvd", scene.name));
        let series = if kept > 0 && formats.contains(&Format::Vtk) {
            let mut s = read_pvd(&pvd_path).map_err(|e| e.to_string())?;
            s.truncate(kept);
            s
        } else {
            Vec::new()
        };
        Ok(FrameWriter {
            out,
            vtk,
            formats,
            pvd_path,
            series,
            csv,
            fluids: scene.setup.fluids(),
            gravity: scene.setup.potential_gravity(),
            meta: FrameMeta {
                time: 0.0,
                tank,
                spacing: Some(scene.setup.spacing),
            },
            renderer: None,
        })
    }

    /// The same writer, drawing each frame with `renderer` too.
    pub fn rendering(self, renderer: Option<RunRenderer>) -> Self {
        FrameWriter { renderer, ..self }
    }

    /// Writes frame `k`, the `state` at `time` (after `last`, the step
    /// that reached it, if any, with `drops` bucket drops), and returns its
    /// energy for the run's budget.
    ///
    /// # Errors
    /// If a file cannot be written.
    pub fn write(
        &mut self,
        k: u32,
        (state, masses): (&Particles, &[f32]),
        time: f64,
        last: Option<&StepReport>,
        drops: usize,
    ) -> Result<Energy, String> {
        let name = frame_name(k);
        if self.formats.contains(&Format::Vtk) {
            let file = format!("{name}.vtp");
            let meta = FrameMeta { time, ..self.meta };
            write_vtp(&self.out.join(&file), state, &meta, self.vtk).map_err(|e| e.to_string())?;
            self.series.push((time, file));
            write_pvd(&self.pvd_path, &self.series).map_err(|e| e.to_string())?;
        }
        if self.formats.contains(&Format::Ply) {
            write_ply(&self.out.join(format!("{name}.ply")), state).map_err(|e| e.to_string())?;
        }
        if let Some(renderer) = &self.renderer {
            renderer.draw(k, state, time)?;
        }
        let (fluids, gravity) = (&self.fluids, self.gravity);
        if self.formats.contains(&Format::Csv) {
            let stats = FrameStats::of(state, masses, fluids, gravity, time, last, drops);
            let energy = stats.energy;
            self.csv.push(stats).map_err(|e| e.to_string())?;
            Ok(energy)
        } else {
            let last = last.map_or(LastStep::NONE, LastStep::from);
            Ok(Energy::of(state, masses, fluids, gravity, last))
        }
    }

    /// The `.pvd` series' path.
    pub fn series_path(&self) -> &Path {
        &self.pvd_path
    }
}
