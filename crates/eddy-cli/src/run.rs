//! `eddy run`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use eddy_io::{
    FrameStats, StatsCsv, read_checkpoint, read_pvd, write_checkpoint, write_ply, write_pvd,
    write_vtp,
};
use eddy_rayon::Rayon;
use eddy_scene::{Format, Scene};
use eddy_solvers::{Backend, Serial, Simulation, StepReport};
use eddy_wgpu::{GpuBackend, GpuContext};
use indicatif::{ProgressBar, ProgressStyle};

use crate::{BAD_INPUT, BackendChoice, NeighboursChoice, load};

/// Exit code when the simulation fails.
const FAILED: u8 = 1;
/// Exit code after Ctrl-C.
const INTERRUPTED: u8 = 130;

/// Options of `eddy run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// A built-in scene (see `eddy scenes`) or a scene file.
    scene: String,
    /// Where to compute.
    #[arg(long, value_enum, default_value = "rayon")]
    backend: BackendChoice,
    /// Neighbour structure (default: the scene's).
    #[arg(long, value_enum)]
    neighbours: Option<NeighboursChoice>,
    /// Frames to write (default: the scene's).
    #[arg(long)]
    frames: Option<u32>,
    /// Output folder (default: out/<scene name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// With `--backend wgpu`: the first GPU adapter whose name contains
    /// this (default: `WGPU_ADAPTER_NAME`, else the high-performance one;
    /// `WGPU_BACKEND` picks the API, e.g. vulkan).
    #[arg(long)]
    adapter: Option<String>,
    /// Continue from the checkpoint in the output folder.
    #[arg(long)]
    resume: bool,
}

fn make<E: eddy_solvers::Executor + 'static>(
    scene: &Scene,
    exec: E,
    checkpoint: Option<&eddy_io::Checkpoint>,
) -> Result<Box<dyn Backend>, String> {
    let sim = match checkpoint {
        Some(c) => Simulation::resume(
            scene.setup.clone(),
            exec,
            c.particles.clone(),
            c.steps,
            c.time,
        ),
        None => Simulation::new(scene.setup.clone(), exec),
    };
    sim.map(|s| Box::new(s) as Box<dyn Backend>)
        .map_err(|e| e.to_string())
}

fn make_gpu(
    scene: &Scene,
    adapter: Option<&str>,
    checkpoint: Option<&eddy_io::Checkpoint>,
) -> Result<Box<dyn Backend>, String> {
    let gpu = match adapter {
        Some(name) => GpuContext::with_adapter(Some(name)),
        None => GpuContext::new(),
    }
    .map_err(|e| e.to_string())?;
    eprintln!("GPU: {}", gpu.adapter_name());
    let sim = match checkpoint {
        Some(c) => GpuBackend::resume(
            scene.setup.clone(),
            gpu,
            c.particles.clone(),
            c.steps,
            c.time,
        ),
        None => GpuBackend::new(scene.setup.clone(), gpu),
    };
    sim.map(|s| Box::new(s) as Box<dyn Backend>)
        .map_err(|e| e.to_string())
}

fn frame_name(k: u32) -> String {
    format!("frame_{k:04}")
}

/// Runs the scene; see the crate docs for exit codes.
pub fn run(args: &RunArgs) -> ExitCode {
    let mut scene = match load(&args.scene) {
        Ok(s) => s,
        Err(code) => return code,
    };
    if let Some(n) = args.neighbours {
        scene.setup.neighbours = n.kind();
    }
    if let Some(frames) = args.frames {
        if frames == 0 {
            eprintln!("error: --frames must be at least 1");
            return ExitCode::from(BAD_INPUT);
        }
        scene.output.frames = frames;
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&scene.name));
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!(
            "error: cannot create the output folder {}: {e}",
            out.display()
        );
        return ExitCode::from(FAILED);
    }
    let checkpoint_path = out.join("checkpoint.bin");
    let checkpoint = if args.resume {
        match read_checkpoint(&checkpoint_path) {
            Ok(c) => Some(c),
            Err(e) => {
                eprintln!("error: cannot resume: {e} (run without --resume to start afresh)");
                return ExitCode::from(BAD_INPUT);
            }
        }
    } else {
        None
    };
    let built = match args.backend {
        BackendChoice::Serial => make(&scene, Serial, checkpoint.as_ref()),
        BackendChoice::Rayon => make(&scene, Rayon::global(), checkpoint.as_ref()),
        BackendChoice::Wgpu => make_gpu(&scene, args.adapter.as_deref(), checkpoint.as_ref()),
    };
    let mut sim = match built {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    match simulate(
        &scene,
        &mut sim,
        &out,
        checkpoint.as_ref().map_or(0, |c| c.frames),
    ) {
        Ok(summary) => summary,
        Err(message) => {
            eprintln!("\nerror: {message}");
            ExitCode::from(FAILED)
        }
    }
}

fn simulate(
    scene: &Scene,
    sim: &mut Box<dyn Backend>,
    out: &Path,
    mut written: u32,
) -> Result<ExitCode, String> {
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second handler cannot be installed (tests run several runs in
        // one process); Ctrl-C then simply ends the process.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let spec = &scene.output;
    let formats = &spec.formats;
    let csv_path = out.join("stats.csv");
    let mut csv = if written > 0 && formats.contains(&Format::Csv) {
        StatsCsv::resume(&csv_path, written as usize).map_err(|e| e.to_string())?
    } else {
        StatsCsv::new(&csv_path)
    };
    let pvd_path = out.join(format!("{}.pvd", scene.name));
    let mut series: Vec<(f64, String)> = if written > 0 && formats.contains(&Format::Vtk) {
        let mut s = read_pvd(&pvd_path).map_err(|e| e.to_string())?;
        s.truncate(written as usize);
        s
    } else {
        Vec::new()
    };
    let rest: Vec<f32> = scene
        .setup
        .fluids()
        .iter()
        .map(|f| f.rest_density)
        .collect();
    let bar = ProgressBar::new(u64::from(spec.frames));
    bar.set_style(
        ProgressStyle::with_template("{bar:30} frame {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(u64::from(written));
    let start = Instant::now();
    let first_step = sim.steps();
    let mut last: Option<StepReport> = None;
    while written < spec.frames {
        let target = f64::from(written + 1) * f64::from(spec.frame_time);
        while sim.time() < target {
            let report = sim.step().map_err(|e| e.to_string())?;
            last = Some(report);
            let elapsed = start.elapsed().as_secs_f64().max(1e-9);
            let rate = (sim.steps() - first_step) as f64 / elapsed;
            let time = sim.time();
            let particles = sim.read_state().map_or(0, |s| s.len());
            bar.set_message(format!(
                "t = {time:.4} s, {rate:.0} steps/s, {particles} particles"
            ));
        }
        let drops = sim.dropped();
        let backend = &mut *sim;
        let (time, steps) = (backend.time(), backend.steps());
        let masses = backend.particle_masses().to_vec();
        let state = backend.read_state().map_err(|e| e.to_string())?;
        let name = frame_name(written);
        if formats.contains(&Format::Vtk) {
            write_vtp(&out.join(format!("{name}.vtp")), state, time).map_err(|e| e.to_string())?;
            series.push((time, format!("{name}.vtp")));
            write_pvd(&pvd_path, &series).map_err(|e| e.to_string())?;
        }
        if formats.contains(&Format::Ply) {
            write_ply(&out.join(format!("{name}.ply")), state).map_err(|e| e.to_string())?;
        }
        if formats.contains(&Format::Csv) {
            let (dt, cfl) = last.map_or((0.0, 0.0), |r| (r.dt, r.cfl));
            csv.push(FrameStats::of(state, &masses, &rest, time, dt, cfl, drops))
                .map_err(|e| e.to_string())?;
        }
        written += 1;
        let interrupted = stop.load(Ordering::SeqCst);
        if written.is_multiple_of(spec.checkpoint_every) || written == spec.frames || interrupted {
            write_checkpoint(&out.join("checkpoint.bin"), state, steps, time, written)
                .map_err(|e| e.to_string())?;
        }
        bar.set_position(u64::from(written));
        if interrupted {
            bar.abandon();
            eprintln!(
                "stopped by Ctrl-C after writing frame {written} of {}; continue with `eddy run {} --resume`",
                spec.frames, scene.name
            );
            return Ok(ExitCode::from(INTERRUPTED));
        }
    }
    bar.finish();
    let steps = sim.steps() - first_step;
    let wall = start.elapsed();
    let per_step = if steps > 0 {
        wall.as_secs_f64() * 1e3 / steps as f64
    } else {
        0.0
    };
    println!(
        "{}: {written} frames, {steps} steps in {:.2} s ({per_step:.2} ms per step, {} backend), output in {}",
        scene.name,
        wall.as_secs_f64(),
        sim.name(),
        out.display()
    );
    if formats.contains(&Format::Vtk) {
        println!(
            "open {} in ParaView",
            out.join(format!("{}.pvd", scene.name)).display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
