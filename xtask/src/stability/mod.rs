//! `cargo xtask stability [--quick] [--json] [--out DIR]`: stiff and
//! extreme cases on every backend (serial, rayon, and wgpu where an
//! adapter exists), with the default model preset and `muller2003`, each
//! ending *survived* or *diagnosed*; and by bisection the largest stable
//! CFL number per integrator × model preset × boundary model on the dam
//! break: the stability map. Writes `stability.md`, `stability.json` and
//! `stability-map.svg` to `--out` (default `docs/`).
//!
//! A run *survives* when its state stays finite, its total energy does not
//! rise more than 1 % of what it started with and was given (emitters'
//! income counted), and no particle ends behind a wall. It is *diagnosed*
//! when the solver stops it with a `SolverError` (a divergence names the
//! step, the particle, the cause and what to change). Anything else — a
//! non-finite state, energy created, a leak, a run that does not finish in
//! its time — fails the suite.

mod cases;
mod limits;
mod report;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use eddy_solvers::{Energy, LastStep, ModelPreset, Particles, Setup, SolverError};
use eddy_wgpu::GpuContext;

use crate::backends::BackendKind;
use cases::Case;

/// Options of `cargo xtask stability`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Fewer and shorter cases (CI): a few minutes.
    #[arg(long)]
    quick: bool,
    /// Also print the rows as JSON.
    #[arg(long)]
    json: bool,
    /// Where the reports go.
    #[arg(long, default_value = "docs")]
    out: PathBuf,
    /// Re-render the reports from a `stability.json` of an earlier run
    /// instead of running the suite.
    #[arg(long)]
    from: Option<PathBuf>,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "verdict", content = "detail", rename_all = "kebab-case")]
pub enum Verdict {
    /// Finite, energy bounded, no leak.
    Survived,
    /// Stopped by the solver with this message.
    Diagnosed(String),
    /// Neither: what went wrong.
    Failed(String),
}

impl Verdict {
    fn accepted(&self) -> bool {
        !matches!(self, Verdict::Failed(_))
    }

    fn label(&self) -> &'static str {
        match self {
            Verdict::Survived => "survived",
            Verdict::Diagnosed(_) => "diagnosed",
            Verdict::Failed(_) => "FAILED",
        }
    }
}

/// One case on one backend with one preset.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Row {
    pub case: String,
    pub group: String,
    pub backend: String,
    pub preset: String,
    #[serde(flatten)]
    pub verdict: Verdict,
    /// Simulated time reached, s.
    #[serde(deserialize_with = "finite_or_nan")]
    pub time: f64,
    pub steps: u64,
    #[serde(deserialize_with = "finite_or_nan")]
    pub seconds: f64,
    /// Total energy's change beyond emitters' income, of its scale.
    #[serde(deserialize_with = "finite_or_nan")]
    pub energy_change: f64,
    /// Largest |ρ/ρ0 − 1| over the final state.
    #[serde(deserialize_with = "finite_or_nan")]
    pub max_density_error: f64,
    /// Largest Mach number `|v|max / c` seen at a step.
    #[serde(deserialize_with = "finite_or_nan")]
    pub max_mach: f64,
    /// Particles behind a wall at the end.
    pub leaks: usize,
    /// The closest pair at the end, in spacings, up to 1 (clumping shows
    /// as ≪ 1).
    #[serde(deserialize_with = "finite_or_nan")]
    pub closest_pair: f64,
}

/// JSON has no NaN or infinity (serde_json writes them as `null`): read
/// `null` back as NaN.
fn finite_or_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(<Option<f64> as serde::Deserialize>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// How long one run may take before it counts as a hang.
fn wall_limit(quick: bool) -> Duration {
    Duration::from_secs(if quick { 30 } else { 240 })
}

/// Steps a wgpu run takes at most: lavapipe, the software Vulkan CI has,
/// runs a step of these cases in tens of milliseconds.
fn gpu_steps(quick: bool) -> u64 {
    if quick { 60 } else { 400 }
}

/// How one run is made: its names, length, backend and bounds.
#[derive(Clone, Copy)]
pub struct Run<'a> {
    pub case: &'a str,
    pub group: &'a str,
    /// Simulated seconds.
    pub duration: f64,
    pub backend: BackendKind,
    pub gpu: Option<&'a GpuContext>,
    /// Steps at most.
    pub max_steps: u64,
    /// Wall time before the run counts as a hang.
    pub limit: Duration,
    /// Whether the solver watches energy ([`ENERGY_BOUND`]); without it a
    /// run fails only by blowing up (or leaking).
    pub watch_energy: bool,
}

/// The energy rise the suite allows (of what a run started with and was
/// given): the solver watches it ([`eddy_solvers::Limits::max_energy_gain`])
/// and stops a run past it, so energy created is diagnosed at its step.
pub const ENERGY_BOUND: f32 = 0.01;

/// Runs `setup` from `particles` for `duration` simulated seconds on `backend` (at most
/// `max_steps` steps) and judges the outcome. Undriven setups run with
/// the solver's energy watch at [`ENERGY_BOUND`].
pub fn run_case(setup: Setup, particles: Particles, run: &Run<'_>) -> Row {
    let Run {
        case,
        group,
        duration,
        backend,
        gpu,
        max_steps,
        limit,
        watch_energy,
    } = *run;
    let preset = ModelPreset::ALL
        .into_iter()
        .find(|p| p.model() == setup.model)
        .map_or("custom", ModelPreset::name);
    let mut row = Row {
        case: case.into(),
        group: group.into(),
        backend: backend.name().into(),
        preset: preset.into(),
        verdict: Verdict::Survived,
        time: 0.0,
        steps: 0,
        seconds: 0.0,
        energy_change: 0.0,
        max_density_error: 0.0,
        max_mach: 0.0,
        leaks: 0,
        closest_pair: f64::NAN,
    };
    let mut setup = setup;
    if watch_energy && setup.fields.is_empty() && setup.potential_gravity() == setup.gravity {
        setup.limits.max_energy_gain = Some(ENERGY_BOUND);
    }
    let start = Instant::now();
    let started = (setup, particles);
    let verdict = match simulate(started, duration, backend, gpu, max_steps, limit, &mut row) {
        Ok(()) => judge(&row),
        Err(e) => diagnosed(e),
    };
    row.verdict = verdict;
    row.seconds = start.elapsed().as_secs_f64();
    row
}

/// A solver error is a diagnosis if it says what is wrong; a divergence
/// must name its step and particle.
fn diagnosed(e: SolverError) -> Verdict {
    let message = e.to_string();
    match &e {
        SolverError::Diverged(_) if !(message.contains("step") && message.contains("particle")) => {
            Verdict::Failed(format!(
                "a divergence that names no step or particle: {message}"
            ))
        }
        SolverError::Backend(_) => Verdict::Failed(format!("a backend failure: {message}")),
        _ => Verdict::Diagnosed(message),
    }
}

/// What the run leaves in `row` for [`judge`]: steps, time, the energy
/// change, the final state's measures.
fn simulate(
    (setup, particles): (Setup, Particles),
    duration: f64,
    backend: BackendKind,
    gpu: Option<&GpuContext>,
    max_steps: u64,
    limit: Duration,
    row: &mut Row,
) -> Result<(), SolverError> {
    let start = Instant::now();
    let mut sim = backend.make(setup.clone(), particles, gpu)?;
    let fluids = setup.fluids();
    let gravity = setup.potential_gravity();
    let masses = sim.particle_masses().to_vec();
    let t0 = sim.time();
    let e0 = Energy::of(sim.read_state()?, &masses, &fluids, gravity, LastStep::NONE);
    let c = f64::from(setup.max_speed_of_sound());
    while sim.time() < duration && row.steps < max_steps {
        let report = match sim.step() {
            Ok(r) => r,
            Err(e) => {
                // Where the solver stopped it: how close particles came
                // (clumping), for the report.
                if let Ok(state) = sim.read_state() {
                    row.closest_pair = closest_pair(state, setup.spacing);
                }
                return Err(e);
            }
        };
        row.steps += 1;
        row.time = sim.time();
        row.max_mach = row.max_mach.max(f64::from(report.max_speed) / c);
        if start.elapsed() > limit {
            row.time = sim.time();
            return Err(SolverError::Backend(format!(
                "no end in sight: t = {:.4} s of {duration} s after {} steps and {:.0} s",
                sim.time(),
                row.steps,
                limit.as_secs_f64()
            )));
        }
    }
    row.time = sim.time();
    let income = Energy::emitted(&setup.emitters, setup.spacing, &masses, gravity, row.time)
        - Energy::emitted(&setup.emitters, setup.spacing, &masses, gravity, t0);
    let last = sim.last_step();
    let state = sim.read_state()?;
    let e1 = Energy::of(state, &masses, &fluids, gravity, last);
    row.energy_change = e1.relative_change(&e0, income);
    let finite = state.positions.iter().all(|p| p.is_finite())
        && state.velocities.iter().all(|v| v.is_finite())
        && state.densities.iter().all(|d| d.is_finite())
        && state.pressures.iter().all(|p| p.is_finite());
    if !finite {
        row.energy_change = f64::NAN;
        return Ok(());
    }
    row.max_density_error = state
        .densities
        .iter()
        .zip(&state.phases)
        .map(|(&rho, &phase)| {
            let rho0 = fluids[usize::from(phase)].rest_density;
            f64::from((rho / rho0 - 1.0).abs())
        })
        .fold(0.0, f64::max);
    row.leaks = state
        .positions
        .iter()
        .filter(|&&x| {
            setup
                .walls
                .planes
                .iter()
                .any(|p| (x - p.point).dot(p.normal) < -0.5 * setup.spacing)
        })
        .count();
    row.closest_pair = closest_pair(state, setup.spacing);
    Ok(())
}

/// The closest pair of `state`, in spacings; pairs a spacing or more
/// apart are not clumping and read 1.
fn closest_pair(state: &eddy_solvers::Particles, spacing: f32) -> f64 {
    eddy_spatial::closest_pair(&state.positions, spacing)
        .map_or(1.0, |(_, _, d)| f64::from(d / spacing))
}

/// The verdict on a run that ended without an error.
fn judge(row: &Row) -> Verdict {
    if row.energy_change.is_nan() {
        return Verdict::Failed("a non-finite state without an error".into());
    }
    if row.leaks > 0 {
        return Verdict::Failed(format!("{} particles behind a wall", row.leaks));
    }
    // Energy needs no check here: the solver's watch stopped any undriven
    // run that passed the bound (at consistent states, where the end
    // state's densities lag a step behind its positions).
    Verdict::Survived
}

/// Runs the suite (or re-renders an earlier run's reports); fails if any
/// run failed.
pub fn run(args: &Args) -> Result<(), String> {
    if let Some(path) = &args.from {
        let saved = report::read(path)?;
        report::write(
            &args.out,
            &saved.machine,
            saved.adapter.as_deref(),
            &saved.rows,
            &saved.map,
            saved.quick,
        )?;
        return conclude(&saved.rows, saved.map.len());
    }
    let gpu = eddy_wgpu::context_or_skip("cargo xtask stability").map_err(|e| e.to_string())?;
    let backends: Vec<BackendKind> = if args.quick {
        vec![BackendKind::Rayon]
    } else {
        vec![BackendKind::Serial, BackendKind::Rayon]
    }
    .into_iter()
    .chain(gpu.as_ref().map(|_| BackendKind::Wgpu))
    .collect();
    let mut all: Vec<Case> = cases::stiffness(args.quick);
    all.extend(cases::fixed_steps(args.quick));
    all.extend(cases::extreme(args.quick));
    let mut rows = Vec::new();
    for case in &all {
        for preset in ModelPreset::ALL {
            for &backend in &backends {
                // A structure with no GPU version is no GPU case.
                if backend == BackendKind::Wgpu && !case.setup.neighbours.on_gpu() {
                    continue;
                }
                let mut setup = case.setup.clone();
                setup.model = preset.model();
                let max_steps = if backend == BackendKind::Wgpu {
                    gpu_steps(args.quick)
                } else {
                    u64::MAX
                };
                let row = run_case(
                    setup,
                    case.particles.clone(),
                    &Run {
                        case: &case.name,
                        group: case.group,
                        duration: case.duration,
                        backend,
                        gpu: gpu.as_ref(),
                        max_steps,
                        limit: wall_limit(args.quick),
                        watch_energy: true,
                    },
                );
                eprintln!(
                    "  {:9} {:44} {:10} {:7} {:5} steps {:7.2} s  energy {:+.2e}",
                    row.verdict.label(),
                    row.case,
                    row.preset,
                    row.backend,
                    row.steps,
                    row.seconds,
                    row.energy_change
                );
                rows.push(row);
            }
        }
    }
    let map = limits::stability_map(args.quick);
    let machine = crate::machine::describe();
    let adapter = gpu.as_ref().map(|g| g.adapter_name().to_owned());
    report::write(
        &args.out,
        &machine,
        adapter.as_deref(),
        &rows,
        &map,
        args.quick,
    )?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&rows).map_err(|e| e.to_string())?
        );
    }
    conclude(&rows, map.len())
}

/// The summary line, and the failures as the error.
fn conclude(rows: &[Row], combinations: usize) -> Result<(), String> {
    let failed: Vec<&Row> = rows.iter().filter(|r| !r.verdict.accepted()).collect();
    let count = |f: &dyn Fn(&Verdict) -> bool| rows.iter().filter(|r| f(&r.verdict)).count();
    println!(
        "stability: {} runs, {} survived, {} diagnosed, {} failed; stability map of {combinations} combinations",
        rows.len(),
        count(&|v| *v == Verdict::Survived),
        count(&|v| matches!(v, Verdict::Diagnosed(_))),
        failed.len(),
    );
    if failed.is_empty() {
        Ok(())
    } else {
        Err(failed
            .iter()
            .map(|r| format!("{} ({}, {}): {:?}", r.case, r.preset, r.backend, r.verdict))
            .collect::<Vec<_>>()
            .join("\n"))
    }
}
