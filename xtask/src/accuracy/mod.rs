//! `cargo xtask accuracy`: error against run time, on problems whose
//! answers are known (see [`problems`]).
//!
//! For each problem a sweep: three resolution levels (each doubling the
//! particles per length) for the default consistent preset and for
//! `muller2003`, each at two CFL numbers, and the consistent preset with
//! Wendland C2 in place of the cubic spline; every neighbour structure at the
//! middle level (same physics, different time); the serial backend beside
//! rayon at the first level, and wgpu where an adapter exists. One row per
//! run; the observed convergence order between levels; a Markdown table,
//! CSV and JSON; and an SVG plot per problem of error against wall time,
//! the Pareto front marked. `--quick` runs the first level of each problem
//! on rayon and fails if its error passes the problem's stated bound.

mod plot;
pub(crate) mod problems;
mod report;

use std::path::PathBuf;
use std::time::Instant;

use eddy_solvers::eddy_kernels::KernelKind;
use eddy_solvers::{Backend, ModelPreset, Particles, Setup, TimeStep};
use eddy_spatial::StructureKind;
use eddy_wgpu::GpuContext;

use crate::backends::BackendKind;

use problems::{Measured, Observed, Problem};
use report::{Report, write_reports};

/// Options of `cargo xtask accuracy`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The first level of each problem on rayon only, each error checked
    /// against its bound (CI).
    #[arg(long)]
    pub(super) quick: bool,
    /// Print the rows as JSON instead of the Markdown table.
    #[arg(long)]
    pub(super) json: bool,
    /// Only this problem (hydrostatic, dam-break, taylor-green, poiseuille, laplace).
    #[arg(long)]
    problem: Option<String>,
    /// Only this resolution level (0, 1 or 2; with --quick in place of 0).
    #[arg(long)]
    level: Option<usize>,
    /// Make the report from the rows of an earlier run's accuracy.json
    /// instead of running (with --out: the Markdown and plots again).
    #[arg(long)]
    from: Option<PathBuf>,
    /// Write docs/accuracy.md-style Markdown, CSV, JSON and SVG plots into
    /// this directory (the plots as `accuracy-PROBLEM.svg`).
    #[arg(long)]
    pub(super) out: Option<PathBuf>,
}

/// One configuration of a problem.
#[derive(Debug, Clone, Copy)]
struct Config {
    level: usize,
    preset: ModelPreset,
    /// A kernel for density and gradient in place of the preset's.
    kernel: Option<KernelKind>,
    /// Particle shifting (coefficient [`SHIFTING`]) on top of the preset.
    shifting: bool,
    cfl: f32,
    structure: StructureKind,
    backend: BackendKind,
}

impl Config {
    /// The family a row belongs to in the plots: what changes between
    /// levels stays.
    fn family(&self) -> String {
        format!(
            "{}{}{}, CFL {}, {}, {}",
            self.preset.name(),
            self.kernel
                .map_or(String::new(), |k| format!(" ({})", k.name())),
            if self.shifting { " + shifting" } else { "" },
            self.cfl,
            self.structure.name(),
            self.backend.name()
        )
    }
}

/// One run.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub(crate) struct Row {
    pub problem: String,
    pub family: String,
    pub preset: String,
    pub cfl: f32,
    pub structure: String,
    pub backend: String,
    /// The kernel for density and gradient where it is not the preset's.
    #[serde(default)]
    pub kernel_override: Option<String>,
    /// Whether particle shifting was on.
    #[serde(default)]
    pub shifting: bool,
    pub level: usize,
    pub resolution: usize,
    pub particles: usize,
    pub steps: u64,
    pub seconds: f64,
    pub error: f64,
    pub secondary: f64,
    /// `log2(error(level − 1) / error(level))` within the family.
    pub order: Option<f64>,
}

/// The configurations of a full sweep (or `--quick`'s one).
fn configs(quick: bool, gpu: bool) -> Vec<Config> {
    let base = Config {
        level: 0,
        preset: ModelPreset::Consistent,
        kernel: None,
        shifting: false,
        cfl: TimeStep::DEFAULT_CFL,
        structure: StructureKind::Uniform,
        backend: BackendKind::Rayon,
    };
    if quick {
        return vec![base];
    }
    let mut out = Vec::new();
    for preset in [ModelPreset::Consistent, ModelPreset::Muller2003] {
        for cfl in [TimeStep::DEFAULT_CFL, 0.5 * TimeStep::DEFAULT_CFL] {
            for level in 0..3 {
                out.push(Config {
                    level,
                    preset,
                    cfl,
                    ..base
                });
            }
        }
    }
    // The kernel choice where it differs: Wendland C2 for density and
    // gradient in the consistent preset.
    for level in 0..3 {
        out.push(Config {
            level,
            kernel: Some(KernelKind::WendlandC2),
            ..base
        });
    }
    // Particle shifting, which keeps the Taylor–Green vortex's strain from
    // stretching the particles into lines (a free surface or a wall is
    // left unshifted, so the other problems show what it costs there).
    for level in 0..3 {
        out.push(Config {
            level,
            shifting: true,
            ..base
        });
    }
    for structure in [
        StructureKind::Hashed,
        StructureKind::Buckets,
        StructureKind::Sliced,
    ] {
        out.push(Config {
            level: 1,
            structure,
            ..base
        });
    }
    out.push(Config {
        structure: StructureKind::BruteForce,
        ..base
    });
    out.push(Config {
        backend: BackendKind::Serial,
        ..base
    });
    if gpu {
        for level in 0..2 {
            out.push(Config {
                level,
                backend: BackendKind::Wgpu,
                ..base
            });
        }
    }
    out
}

/// The problem's setup for a configuration.
fn setup_of(problem: &Problem, c: &Config) -> (Setup, Particles) {
    let (mut s, particles) = (problem.setup)(problem.levels[c.level]);
    // The preset's kernels and forces; the consistent rows keep the
    // problem's density form (the hydrostatic tank's is tank-at-rest's
    // continuity density), `muller2003` is the paper's (summed).
    let density_form = s.model.density_form;
    s.model = c.preset.model();
    if c.preset == ModelPreset::Consistent {
        s.model.density_form = density_form;
    }
    if let Some(k) = c.kernel {
        s.model.density_kernel = k;
        s.model.gradient_kernel = k;
    }
    if c.preset == ModelPreset::Muller2003 && !s.walls.planes.is_empty() {
        // The paper's walls (its no-slip flags stay).
        s.walls.model = eddy_solvers::BoundaryModel::Harada {
            push_distance: 0.5 * s.spacing,
        };
    }
    if let TimeStep::Adaptive { max_dt, .. } = s.time_step {
        s.time_step = TimeStep::Adaptive { cfl: c.cfl, max_dt };
    }
    s.neighbours = c.structure;
    if c.shifting {
        s.particle_shifting = SHIFTING;
    }
    (s, particles)
}

/// The shifting coefficient of the `+ shifting` family: Sun et al. 2017's.
const SHIFTING: f32 = 2.0;

/// Steps `sim` to each of `times` and keeps the state there.
fn observe(sim: &mut dyn Backend, times: &[f64]) -> Result<(Observed, u64), String> {
    let mut states = Vec::new();
    for &t in times {
        while sim.time() < t - 1e-9 {
            sim.step().map_err(|e| e.to_string())?;
        }
        states.push((
            sim.time(),
            sim.read_state().map_err(|e| e.to_string())?.clone(),
        ));
    }
    Ok((Observed { states }, sim.steps()))
}

fn run_one(problem: &Problem, c: &Config, gpu: Option<&GpuContext>) -> Result<Row, String> {
    let (setup, start_state) = setup_of(problem, c);
    let times = (problem.times)(&setup);
    let particles = start_state.len();
    let start = Instant::now();
    let mut sim = c
        .backend
        .make(setup.clone(), start_state, gpu)
        .map_err(|e| e.to_string())?;
    let (observed, steps) = observe(sim.as_mut(), &times)?;
    let seconds = start.elapsed().as_secs_f64();
    let Measured { error, secondary } = (problem.measure)(&setup, &observed);
    Ok(Row {
        problem: problem.name.into(),
        family: c.family(),
        preset: c.preset.name().into(),
        cfl: c.cfl,
        structure: c.structure.name().into(),
        backend: c.backend.name().into(),
        kernel_override: c.kernel.map(|k| k.name().to_owned()),
        shifting: c.shifting,
        level: c.level,
        resolution: problem.levels[c.level],
        particles,
        steps,
        seconds,
        error,
        secondary,
        order: None,
    })
}

/// Fills each row's observed order from the level below it in its family.
fn convergence_orders(rows: &mut [Row]) {
    for k in 0..rows.len() {
        let below = rows[..k].iter().rev().find(|r| {
            r.problem == rows[k].problem
                && r.family == rows[k].family
                && r.level + 1 == rows[k].level
        });
        rows[k].order = below.map(|b| (b.error / rows[k].error).log2());
    }
}

/// Runs the sweep.
pub fn run(args: &Args) -> Result<(), String> {
    let problems: Vec<Problem> = problems::all()
        .into_iter()
        .filter(|p| args.problem.as_deref().is_none_or(|n| n == p.name))
        .collect();
    if problems.is_empty() {
        let names: Vec<&str> = problems::all().iter().map(|p| p.name).collect();
        return Err(format!(
            "unknown problem `{}`; expected one of: {}",
            args.problem.as_deref().unwrap_or(""),
            names.join(", ")
        ));
    }
    if let Some(file) = &args.from {
        let text = std::fs::read_to_string(file).map_err(|e| format!("{}: {e}", file.display()))?;
        // A report, or the bare rows of one (measured here).
        let report: Report = serde_json::from_str(&text)
            .or_else(|_| {
                serde_json::from_str(&text).map(|rows| Report {
                    machine: crate::machine::describe(),
                    rows,
                })
            })
            .map_err(|e| format!("{}: {e}", file.display()))?;
        let rows: Vec<Row> = report
            .rows
            .into_iter()
            .filter(|r| problems.iter().any(|p| p.name == r.problem))
            .collect();
        return write_reports(args, &problems, &rows, &report.machine);
    }
    let gpu = if args.quick {
        None
    } else {
        eddy_wgpu::context_or_skip("the wgpu rows of cargo xtask accuracy")
            .map_err(|e| e.to_string())?
    };
    let mut configs = configs(args.quick, gpu.is_some());
    if let Some(level) = args.level {
        if level > 2 {
            return Err(format!("--level {level}: the levels are 0, 1 and 2"));
        }
        if args.quick {
            configs.iter_mut().for_each(|c| c.level = level);
        }
        configs.retain(|c| c.level == level);
    }
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for problem in &problems {
        for c in &configs {
            let row = run_one(problem, c, gpu.as_ref())
                .map_err(|e| format!("{} ({}): {e}", problem.name, c.family()))?;
            eprintln!(
                "{:<13} {:<48} level {} ({:>3}/unit, {:>6} particles): error {:.4}, {:.1} s",
                row.problem,
                row.family,
                row.level,
                row.resolution,
                row.particles,
                row.error,
                row.seconds
            );
            // (A NaN error fails too.)
            if args.quick && (row.error.is_nan() || row.error > problem.quick_bound) {
                failures.push(format!(
                    "{}: error {:.4} at level 0 is over its bound {}",
                    problem.name, row.error, problem.quick_bound
                ));
            }
            rows.push(row);
        }
    }
    convergence_orders(&mut rows);
    write_reports(args, &problems, &rows, &crate::machine::describe())?;
    if failures.is_empty() {
        Ok(())
    } else {
        Err(failures.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Taylor–Green vortex at the first level: plain WCSPH loses it
    /// (its strain stretches the particles into lines), particle shifting
    /// keeps it, and its kinetic energy then decays at the viscous rate
    /// within 40 % (31 % measured; 0.4 % at the finest level).
    #[test]
    fn particle_shifting_keeps_the_taylor_green_vortex_decaying_at_its_viscous_rate() {
        let problem = problems::all()
            .into_iter()
            .find(|p| p.name == "taylor-green")
            .expect("the Taylor–Green problem");
        let base = configs(true, false)[0];
        let with = |shifting| {
            run_one(&problem, &Config { shifting, ..base }, None)
                .expect("runs")
                .error
        };
        let (plain, shifted) = (with(false), with(true));
        assert!(shifted < 0.4, "decay-rate error with shifting {shifted}");
        assert!(plain > 2.0 * shifted, "without {plain}, with {shifted}");
    }
}
