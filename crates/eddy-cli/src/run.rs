//! `eddy run`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use eddy_io::{VtkEncoding, read_checkpoint, write_checkpoint};
use eddy_rayon::Rayon;
use eddy_scene::{Format, Scene};
use eddy_solvers::{
    Backend, BoundaryModel, DtLimit, Energy, LastStep, Serial, Simulation, StepReport,
};
use eddy_wgpu::{GpuBackend, GpuContext};
use indicatif::{ProgressBar, ProgressStyle};

use crate::frames::FrameWriter;
use crate::lock::OutputLock;
use crate::view::RunRenderer;
use crate::{BAD_INPUT, BackendChoice, StructureParser, load};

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
    #[arg(long, value_parser = StructureParser)]
    neighbours: Option<eddy_spatial::StructureKind>,
    /// Frames to write (default: the scene's).
    #[arg(long)]
    frames: Option<u32>,
    /// Output folder (default: the scene's name under out/).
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
    /// How `.vtp` frames hold their arrays: `binary` (base64 inside the
    /// XML, the numbers to the bit, about 60 % of the text's size) or
    /// `ascii` (text, readable by eye).
    #[arg(long, value_parser = vtk_encoding, default_value = "binary")]
    vtk: VtkEncoding,
    /// Render each frame to `render/frame_kkkk.png` as it is written
    /// (CPU point splatting; `eddy render` redraws a finished run).
    #[arg(long)]
    render: bool,
    /// How `--render` draws.
    #[command(flatten, next_help_heading = "Rendering (with --render)")]
    look: crate::view::LookArgs,
}

/// A [`VtkEncoding`] by its name.
fn vtk_encoding(name: &str) -> Result<VtkEncoding, String> {
    VtkEncoding::ALL
        .into_iter()
        .find(|e| e.name() == name)
        .ok_or_else(|| {
            let names: Vec<&str> = VtkEncoding::ALL.iter().map(|e| e.name()).collect();
            format!("expected one of: {}", names.join(", "))
        })
}

/// Where a run starts: the scene's particles, or a checkpoint's state.
/// Either is moved into the backend, so a resume copies the state once at
/// most (the GPU's upload).
enum Start {
    Fresh(eddy_solvers::Particles),
    Resume(eddy_io::Checkpoint),
}

fn make<E: eddy_solvers::Executor + 'static>(
    setup: eddy_solvers::Setup,
    start: Start,
    exec: E,
) -> Result<Box<dyn Backend>, String> {
    let sim = match start {
        Start::Resume(c) => Simulation::resume(setup, exec, c.particles, c.steps, c.time),
        Start::Fresh(particles) => Simulation::new(setup, particles, exec),
    };
    sim.map(|s| Box::new(s) as Box<dyn Backend>)
        .map_err(|e| e.to_string())
}

fn make_gpu(
    setup: eddy_solvers::Setup,
    start: Start,
    adapter: Option<&str>,
) -> Result<Box<dyn Backend>, String> {
    let gpu = match adapter {
        Some(name) => GpuContext::with_adapter(Some(name)),
        None => GpuContext::new(),
    }
    .map_err(|e| e.to_string())?;
    eprintln!("GPU: {}", gpu.adapter_name());
    let sim = match start {
        Start::Resume(c) => GpuBackend::resume(setup, gpu, c.particles, c.steps, c.time),
        Start::Fresh(particles) => GpuBackend::new(setup, particles, gpu),
    };
    sim.map(|s| Box::new(s) as Box<dyn Backend>)
        .map_err(|e| e.to_string())
}

/// Mesa's device-select Vulkan layer prints "error: XDG_RUNTIME_DIR is
/// invalid or not set" on every start where that variable is unset (a
/// headless machine, a container), which reads as if the run failed. Only
/// `NODEVICE_SELECT=1` silences it, and the environment cannot be changed
/// safely inside a running process, so such a GPU run continues in a
/// child process with the variable set (wgpu chooses the adapter itself;
/// the layer only reorders devices). `None` where no child is needed.
fn quiet_gpu_child(args: &RunArgs) -> Option<ExitCode> {
    let quiet = std::env::var_os("XDG_RUNTIME_DIR").is_some()
        || std::env::var_os("NODEVICE_SELECT").is_some();
    if !matches!(args.backend, BackendChoice::Wgpu) || quiet {
        return None;
    }
    let exe = std::env::current_exe().ok()?;
    // Ctrl-C at a terminal reaches the child too; a signal sent to this
    // process alone (`kill -INT`) is passed on to it.
    let child_pid = Arc::new(std::sync::atomic::AtomicU32::new(0));
    {
        let pid = child_pid.clone();
        let _ = ctrlc::set_handler(move || {
            let id = pid.load(Ordering::SeqCst);
            if id != 0 {
                let _ = std::process::Command::new("kill")
                    .args(["-INT", &id.to_string()])
                    .status();
            }
        });
    }
    let mut child = std::process::Command::new(exe)
        .args(std::env::args_os().skip(1))
        .env("NODEVICE_SELECT", "1")
        .spawn()
        .ok()?;
    child_pid.store(child.id(), Ordering::SeqCst);
    let status = child.wait().ok()?;
    Some(ExitCode::from(
        status
            .code()
            .and_then(|c| u8::try_from(c).ok())
            .unwrap_or(FAILED),
    ))
}

/// Runs the scene; see the crate docs for exit codes.
pub fn run(args: &RunArgs) -> ExitCode {
    if let Some(code) = quiet_gpu_child(args) {
        return code;
    }
    let mut scene = match load(&args.scene) {
        Ok(s) => s,
        Err(code) => return code,
    };
    if let Some(n) = args.neighbours {
        scene.setup.neighbours = n;
    }
    if let Some(frames) = args.frames {
        if frames == 0 {
            eprintln!("error: --frames must be at least 1");
            return ExitCode::from(BAD_INPUT);
        }
        scene.output.frames = frames;
        let steps = scene.estimated_steps();
        if steps > eddy_scene::MAX_STEPS {
            eprintln!(
                "error: --frames {frames} would take at least {steps:.2e} steps, more than {:.0e}",
                eddy_scene::MAX_STEPS
            );
            return ExitCode::from(BAD_INPUT);
        }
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
    // Held until the run ends: no second run writes here meanwhile.
    let _lock = match OutputLock::take(&out) {
        Ok(lock) => lock,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(FAILED);
        }
    };
    let checkpoint_path = out.join("checkpoint.bin");
    let checkpoint = if args.resume {
        match read_checkpoint(&checkpoint_path)
            .map_err(|e| e.to_string())
            .and_then(|c| resumable(&scene, c, &out))
        {
            Ok(c) => Some(c),
            Err(e) => {
                eprintln!("error: cannot resume: {e} (run without --resume to start afresh)");
                return ExitCode::from(BAD_INPUT);
            }
        }
    } else {
        clear_earlier_run(&out, &scene.name);
        None
    };
    if let Some(c) = &checkpoint
        && c.frames >= scene.output.frames
    {
        println!(
            "nothing to do: {} already holds {} of {} frames; ask for more with --frames",
            out.display(),
            c.frames,
            scene.output.frames
        );
        return ExitCode::SUCCESS;
    }
    let first_frame = checkpoint.as_ref().map_or(0, |c| c.frames);
    // The scene's start, resumed or not, frames every picture of the run.
    let tank = scene.setup.tank_bounds(&scene.particles.positions);
    let renderer = if args.render {
        match RunRenderer::new(&scene, tank, &args.look, &out) {
            Ok(r) => Some(r),
            Err(e) => {
                eprintln!("error: --render: {e}");
                return ExitCode::from(BAD_INPUT);
            }
        }
    } else {
        None
    };
    let start = match checkpoint {
        Some(c) => Start::Resume(c),
        None => Start::Fresh(std::mem::take(&mut scene.particles)),
    };
    let setup = scene.setup.clone();
    let built = match args.backend {
        BackendChoice::Serial => make(setup, start, Serial),
        BackendChoice::Rayon => make(setup, start, Rayon::global()),
        BackendChoice::Wgpu => make_gpu(setup, start, args.adapter.as_deref()),
    };
    let mut sim = match built {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(BAD_INPUT);
        }
    };
    let resume_hint = format!("eddy run {} --out {} --resume", args.scene, out.display());
    match simulate(
        &scene,
        &mut sim,
        Output {
            dir: &out,
            vtk: args.vtk,
            tank,
            renderer,
        },
        first_frame,
        &resume_hint,
    ) {
        Ok(summary) => summary,
        Err(message) => {
            eprintln!("\nerror: {message}");
            ExitCode::from(FAILED)
        }
    }
}

/// `c` if it continues this scene's run: written by the same scene and
/// settings (else the message lists what changed), at a time that fits
/// its frame count.
fn resumable(
    scene: &Scene,
    c: eddy_io::Checkpoint,
    out: &Path,
) -> Result<eddy_io::Checkpoint, String> {
    let changes = eddy_scene::identity_changes(&c.scene, &scene.identity());
    if !changes.is_empty() {
        return Err(format!(
            "the checkpoint in {} was written by another scene or settings; what changed:\n  {}\n",
            out.display(),
            changes.join("\n  ")
        ));
    }
    let due = f64::from(c.frames) * scene.output.frame_time;
    if !(c.time.is_finite() && c.time >= 0.0 && c.time >= due * (1.0 - 1e-9)) {
        return Err(format!(
            "the checkpoint's time {} s does not fit its {} frames of {} s",
            c.time, c.frames, scene.output.frame_time
        ));
    }
    Ok(c)
}

/// Removes what an earlier run left in `out` under the names a run
/// writes (frames, the series, statistics, checkpoint, and the frames'
/// renders in `render/`), so a shorter run does not leave stale frames
/// beside its own series.
fn clear_earlier_run(out: &Path, name: &str) {
    let pvd = format!("{name}.pvd");
    let frame = |file: &str, extensions: &[&str]| {
        file.strip_prefix("frame_")
            .and_then(|rest| extensions.iter().find_map(|e| rest.strip_suffix(e)))
            .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
    };
    let run_files = |file: &str| {
        frame(file, &[".vtp", ".ply"])
            || file == pvd
            || file == "stats.csv"
            || file == "checkpoint.bin"
    };
    let renders = |file: &str| frame(file, &[".png"]);
    let mut removed = 0;
    for (dir, ours) in [
        (out.to_path_buf(), &run_files as &dyn Fn(&str) -> bool),
        (out.join("render"), &renders),
    ] {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.filter_map(Result::ok) {
            let file = entry.file_name().to_string_lossy().into_owned();
            let plain = entry.file_type().is_ok_and(|t| t.is_file());
            if plain && ours(&file) && std::fs::remove_file(entry.path()).is_ok() {
                removed += 1;
            }
        }
    }
    if removed > 0 {
        eprintln!(
            "note: removed {removed} files of an earlier run from {} (use --resume to continue one instead)",
            out.display()
        );
    }
}

/// Where and how a run's frames are written.
struct Output<'a> {
    /// The output folder.
    dir: &'a Path,
    /// How `.vtp` frames hold their arrays.
    vtk: VtkEncoding,
    /// The tank every frame names, for viewers to frame.
    tank: Option<[glam::Vec3; 2]>,
    /// With `--render`: what draws each frame.
    renderer: Option<RunRenderer>,
}

fn simulate(
    scene: &Scene,
    sim: &mut Box<dyn Backend>,
    output: Output<'_>,
    mut written: u32,
    resume_hint: &str,
) -> Result<ExitCode, String> {
    let first_frame = written;
    let out = output.dir;
    let identity = scene.identity();
    let checkpoint = out.join("checkpoint.bin");
    let save = |state: &eddy_solvers::Particles, steps: u64, time: f64, frames: u32| {
        write_checkpoint(&checkpoint, state, steps, time, frames, &identity)
            .map_err(|e| e.to_string())
    };
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second handler cannot be installed (tests run several runs in
        // one process); Ctrl-C then simply ends the process.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let spec = &scene.output;
    let formats = &spec.formats;
    let resumed = written > 0 || sim.steps() > 0;
    let mut frames = FrameWriter::open(
        scene,
        (out, output.vtk, output.tank),
        resumed.then_some(written),
    )?
    .rendering(output.renderer);
    let mut budget = {
        let masses = sim.particle_masses().to_vec();
        let time = sim.time();
        let state = sim.read_state().map_err(|e| e.to_string())?;
        EnergyBudget::start(
            scene,
            &masses,
            // At the start, or resumed (a checkpoint does not keep its
            // last step): the state as it stands.
            Energy::of(
                state,
                &masses,
                &scene.setup.fluids(),
                scene.setup.potential_gravity(),
                LastStep::NONE,
            ),
            time,
        )
    };
    if !resumed {
        // Frame 0: the start, with the densities priming gave it.
        let (masses, drops, time) = (sim.particle_masses().to_vec(), sim.dropped(), sim.time());
        let state = sim.read_state().map_err(|e| e.to_string())?;
        let energy = frames.write(0, (state, &masses), time, None, drops)?;
        budget.check(&energy, 0, time, &masses);
    }
    let bar = ProgressBar::new(u64::from(spec.frames));
    bar.set_style(
        ProgressStyle::with_template("{bar:30} frame {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(u64::from(written));
    let start = Instant::now();
    let first_step = sim.steps();
    let mut last: Option<StepReport> = None;
    let sound = scene.setup.max_speed_of_sound();
    let mut mach_warned = false;
    while written < spec.frames {
        let target = f64::from(written + 1) * spec.frame_time;
        let mut this_frame = false;
        while sim.time() < target {
            if stop.load(Ordering::SeqCst) {
                // Ctrl-C mid-frame: keep the state reached, not the frame.
                let (steps, time) = (sim.steps(), sim.time());
                let state = sim.read_state().map_err(|e| e.to_string())?;
                save(state, steps, time, written)?;
                bar.abandon();
                eprintln!(
                    "stopped by Ctrl-C at t = {time:.4} s, after {written} of {} frames; continue with `{resume_hint}`",
                    spec.frames
                );
                return Ok(ExitCode::from(INTERRUPTED));
            }
            // Shortened where needed to land on the frame's time.
            let report = sim.step_until(target).map_err(|e| e.to_string())?;
            // The weakly compressible model holds density errors to about
            // a percent only well below the speed of sound.
            if !mach_warned && report.max_speed > sound / 3.0 {
                mach_warned = true;
                bar.suspend(|| {
                    eprintln!(
                        "warning: at t = {:.4} s the fastest particle moves at {:.2} m/s, Mach {:.2} against the speed of sound {sound} m/s: density errors will exceed a few percent; raise `speed_of_sound` to at least {:.0} m/s (10 × the flow)",
                        report.time,
                        report.max_speed,
                        report.max_speed / sound,
                        10.0 * report.max_speed
                    );
                });
            }
            // The frame's row reports the policy's last step (what limits
            // the run's dt), not the one shortened to land on the frame,
            // unless every step of the frame was shortened.
            if report.limit != DtLimit::Frame || !this_frame {
                last = Some(report);
                this_frame = true;
            }
            let elapsed = start.elapsed().as_secs_f64().max(1e-9);
            let rate = (sim.steps() - first_step) as f64 / elapsed;
            let time = sim.time();
            let particles = sim.len();
            bar.set_message(format!(
                "t = {time:.4} s, {rate:.0} steps/s, {particles} particles"
            ));
        }
        let drops = sim.dropped();
        let backend = &mut *sim;
        let (time, steps) = (backend.time(), backend.steps());
        let masses = backend.particle_masses().to_vec();
        let state = backend.read_state().map_err(|e| e.to_string())?;
        let energy = frames.write(written + 1, (state, &masses), time, last.as_ref(), drops)?;
        budget.check(&energy, written + 1, time, &masses);
        written += 1;
        let interrupted = stop.load(Ordering::SeqCst);
        if written.is_multiple_of(spec.checkpoint_every) || written == spec.frames || interrupted {
            save(state, steps, time, written)?;
        }
        bar.set_position(u64::from(written));
        if interrupted {
            bar.abandon();
            eprintln!(
                "stopped by Ctrl-C after writing frame {written} of {}; continue with `{resume_hint}`",
                spec.frames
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
    let this_run = written - first_frame;
    let of = if first_frame > 0 {
        format!(
            " (frames {} to {written} of the run, resumed)",
            first_frame + 1
        )
    } else {
        String::new()
    };
    println!(
        "{}: {this_run} frames{of}, {steps} steps in {:.2} s ({per_step:.2} ms per step, {} backend), output in {}",
        scene.name,
        wall.as_secs_f64(),
        sim.name(),
        out.display()
    );
    println!("{}", budget.summary());
    if formats.contains(&Format::Vtk) {
        println!("open {} in ParaView", frames.series_path().display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Total energy over a run: the start, what emitters bring in, and a
/// warning (once) the first frame the total rises more than
/// [`ENERGY_TOLERANCE`] of its start beyond that.
struct EnergyBudget<'a> {
    scene: &'a Scene,
    start: Energy,
    start_time: f64,
    /// What emitters had brought in by `start_time`.
    start_income: f64,
    last: Energy,
    /// What emitters brought in since the start, at the last frame.
    income: f64,
    warned: bool,
}

/// The rise of total energy, as a fraction of what the run started with
/// and was given, that `eddy run` warns about: physically it can only fall.
const ENERGY_TOLERANCE: f64 = 0.01;

impl<'a> EnergyBudget<'a> {
    fn start(scene: &'a Scene, masses: &[f32], start: Energy, time: f64) -> Self {
        let start_income = Self::income_by(scene, masses, time);
        EnergyBudget {
            scene,
            start,
            start_time: time,
            start_income,
            last: start,
            income: 0.0,
            warned: false,
        }
    }

    fn income_by(scene: &Scene, masses: &[f32], t: f64) -> f64 {
        let s = &scene.setup;
        eddy_solvers::Energy::emitted(&s.emitters, s.spacing, masses, s.potential_gravity(), t)
    }

    /// The change of total energy beyond what emitters brought in, as a
    /// fraction of what the run started with and was given.
    fn relative_change(&self) -> f64 {
        self.last.relative_change(&self.start, self.income)
    }

    fn check(&mut self, e: &Energy, frame: u32, time: f64, masses: &[f32]) {
        self.last = *e;
        self.income = Self::income_by(self.scene, masses, time) - self.start_income;
        let change = self.relative_change();
        // Force fields, and gravity along a periodic axis, do work that no
        // budget term counts (a vortex stirs energy in, a body force
        // drives a channel flow): nothing to warn about.
        let fields = self.driven();
        if change > ENERGY_TOLERANCE && !self.warned && !fields {
            self.warned = true;
            eprintln!(
                "\nwarning: total energy has risen {:+.1} % since t = {:.3} s by frame {frame} (t = {time:.3} s), {}; physically it can only fall. {}",
                100.0 * change,
                self.start_time,
                if self.income > 0.0 {
                    "beyond what the emitters brought in"
                } else {
                    "with nothing adding energy"
                },
                self.likely_cause()
            );
        }
    }

    /// Whether something outside the budget does work on the fluid.
    fn driven(&self) -> bool {
        let s = &self.scene.setup;
        !s.fields.is_empty() || s.potential_gravity() != s.gravity
    }

    /// What most likely creates the energy, from what the scene uses.
    fn likely_cause(&self) -> String {
        let s = &self.scene.setup;
        if !s.model.is_conservative() {
            return format!(
                "Likely cause: the model (density kernel {}, pressure gradient {}, {:?} pressure force) is not the gradient of an energy; `model = \"consistent\"` is",
                s.model.density_kernel, s.model.gradient_kernel, s.model.pressure_force
            );
        }
        if matches!(s.walls.model, BoundaryModel::Harada { .. }) && !s.walls.planes.is_empty() {
            return "Likely cause: Harada's push-back force leaves particles with the velocity it gave them; `boundary = \"wall-pressure\"` does no work".to_owned();
        }
        "Likely cause: the time step is too long for the stiffness or the speeds: lower `cfl` or `max_dt`".to_owned()
    }

    fn summary(&self) -> String {
        let mut income = if self.income != 0.0 {
            format!(", emitters brought in {:.4} J", self.income)
        } else {
            String::new()
        };
        if !self.scene.setup.fields.is_empty() {
            income.push_str(", force fields did work on the fluid (not counted)");
        }
        if self.scene.setup.potential_gravity() != self.scene.setup.gravity {
            income.push_str(", gravity along a periodic axis did work on the fluid (not counted)");
        }
        format!(
            "total energy {:.4} J at t = {:.3} s, {:.4} J at the end (kinetic {:.4}, potential {:.4}, internal {:.4}){income}; change beyond what it was given: {:+.2} %",
            self.start.total(),
            self.start_time,
            self.last.total(),
            self.last.kinetic,
            self.last.potential,
            self.last.internal,
            100.0 * self.relative_change()
        )
    }
}
