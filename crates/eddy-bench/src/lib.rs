//! The dam-break benchmark harness, for any backend: ms per step split
//! into neighbour build and physics, and particle-steps per second, timed
//! over steps 5–24 from rest (see
//! [`dam_break_benchmark`](eddy_solvers::dam_break_benchmark)), and the
//! Markdown tables `cargo bench -p eddy-rayon`, `cargo bench -p eddy-wgpu`
//! and `cargo xtask bench` print; and [`conformance`], the comparisons and
//! tolerances by which two backends compute the same physics. Harness
//! code, kept out of the physics crates; it knows backends only through
//! [`eddy_solvers::Backend`] and their states.
//! It is not a timing framework (divan and `cargo xtask bench` drive it)
//! and holds no physics.
//!
//! # Example
//!
//! ```
//! use eddy_solvers::{Serial, SerialBackend};
//! let rows = eddy_bench::run_sizes(&[8], |setup, particles| {
//!     SerialBackend::new(setup, particles, Serial)
//! });
//! assert_eq!(rows.len(), 1);
//! assert!(rows[0].median_step_ms > 0.0);
//! println!("{}", eddy_bench::table(&rows));
//! ```

pub mod conformance;

use std::time::Instant;

use eddy_solvers::{Backend, SolverError};

/// Steps run before timing starts.
pub const WARM_UP_STEPS: u64 = 4;
/// Steps timed.
pub const TIMED_STEPS: u64 = 20;
/// The sizes of the benchmark: `nx` of the `nx × 2nx × nx` column.
pub const SIZES: [usize; 4] = [20, 32, 51, 80];

/// One benchmark result.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchRow {
    /// Backend name.
    pub backend: String,
    /// Fluid particles.
    pub particles: usize,
    /// Median wall time of one step, ms.
    pub median_step_ms: f64,
    /// Mean wall time of one step, ms: with Verlet lists one step in
    /// several rebuilds them and the median is a step that does not, so
    /// throughput is quoted from the mean.
    pub mean_step_ms: f64,
    /// Mean time in the neighbour pass per step, ms.
    pub neighbours_ms: f64,
    /// Mean time in all other passes per step, ms.
    pub physics_ms: f64,
    /// Mean ms per step of every pass, in pipeline order.
    pub passes: Vec<(&'static str, f64)>,
}

impl BenchRow {
    /// Fluid particle-steps per second at the mean step time (the timed
    /// steps' total).
    pub fn particle_steps_per_second(&self) -> f64 {
        self.particles as f64 / (self.mean_step_ms * 1e-3)
    }
}

/// Runs the warm-up and timed steps on a backend built for the scene.
///
/// # Errors
/// If a step fails.
pub fn run(backend: &mut dyn Backend, particles: usize) -> Result<BenchRow, SolverError> {
    run_steps(backend, particles, TIMED_STEPS)
}

/// [`run`] with `timed` steps after the warm-up: a whole run (1,000 steps
/// is half a second of the dam break, past the impact on the far wall)
/// rather than its first, easiest steps.
///
/// # Errors
/// If a step fails.
pub fn run_steps(
    backend: &mut dyn Backend,
    particles: usize,
    timed: u64,
) -> Result<BenchRow, SolverError> {
    for _ in 0..WARM_UP_STEPS {
        backend.step()?;
    }
    backend.reset_timings();
    let timed = timed.max(1);
    let mut steps: Vec<f64> = (0..timed)
        .map(|_| {
            let start = Instant::now();
            backend.step().map(|_| start.elapsed().as_secs_f64() * 1e3)
        })
        .collect::<Result<_, _>>()?;
    let mean = steps.iter().sum::<f64>() / steps.len() as f64;
    steps.sort_by(f64::total_cmp);
    let timings = backend.timings();
    let per_step = |d: std::time::Duration| d.as_secs_f64() * 1e3 / timed as f64;
    Ok(BenchRow {
        backend: backend.name().to_owned(),
        particles,
        median_step_ms: steps[steps.len() / 2],
        mean_step_ms: mean,
        neighbours_ms: per_step(timings.neighbours()),
        physics_ms: per_step(timings.physics()),
        passes: timings
            .entries()
            .iter()
            .map(|(p, d, _)| (p.name(), per_step(*d)))
            .collect(),
    })
}

/// Runs the benchmark scene at each `nx` of `sizes` on the backend `make`
/// builds for it, saying on stderr how each went; a size whose backend
/// cannot be built or fails to step is reported there and left out.
pub fn run_sizes<B: Backend, E: std::fmt::Display>(
    sizes: &[usize],
    mut make: impl FnMut(eddy_solvers::Setup, eddy_solvers::Particles) -> Result<B, E>,
) -> Vec<BenchRow> {
    let mut rows = Vec::new();
    for &nx in sizes {
        let (setup, particles) = eddy_solvers::dam_break_benchmark(nx);
        let n = particles.len();
        let row = make(setup, particles)
            .map_err(|e| e.to_string())
            .and_then(|mut sim| run(&mut sim, n).map_err(|e| e.to_string()));
        match row {
            Ok(row) => {
                eprintln!(
                    "{n} particles: {:.2} ms/step (median), {:.2} (mean)",
                    row.median_step_ms, row.mean_step_ms
                );
                rows.push(row);
            }
            Err(e) => eprintln!("{n} particles: failed: {e}"),
        }
    }
    rows
}

/// Each row's time per pass, one line per row.
pub fn pass_breakdown(rows: &[BenchRow]) -> String {
    rows.iter()
        .map(|r| {
            let passes: Vec<String> = r
                .passes
                .iter()
                .map(|(n, ms)| format!("{n} {ms:.2}"))
                .collect();
            format!(
                "{} × {}: {} (ms/step)\n",
                r.backend,
                r.particles,
                passes.join(", ")
            )
        })
        .collect()
}

/// The rows as a Markdown table.
pub fn table(rows: &[BenchRow]) -> String {
    let mut out = String::from(
        "| backend | particles | ms/step (median) | ms/step (mean) | neighbours ms | physics ms | particle-steps/s (mean) |\n|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        out.push_str(&format!(
            "| {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} M |\n",
            r.backend,
            r.particles,
            r.median_step_ms,
            r.mean_step_ms,
            r.neighbours_ms,
            r.physics_ms,
            r.particle_steps_per_second() / 1e6
        ));
    }
    out
}
