//! `cargo xtask bench`: the dam-break benchmark scene on the CPU backends.

use eddy_bench::{self as benchmark, BenchRow, SIZES};
use eddy_rayon::{Rayon, RayonBackend};
use eddy_solvers::{
    Backend, BoundaryModel, ModelPreset, Serial, SerialBackend, dam_break_benchmark,
};

use crate::machine;

/// Options of `cargo xtask bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Only the two smallest sizes (16,000 and 65,536 particles).
    #[arg(long)]
    quick: bool,
    /// Also run the serial reference backend (slow at 1 M particles).
    #[arg(long)]
    serial: bool,
    /// The model preset: `consistent` (the default) or `muller2003`
    /// (the paper, with Harada's push-back walls).
    #[arg(long, default_value = "consistent")]
    model: String,
    /// Steps timed after the warm-up (default 20: steps 5–24); 1000 times
    /// the whole first half second, impact and splash included.
    #[arg(long, default_value_t = benchmark::TIMED_STEPS)]
    steps: u64,
    /// Only the sizes with this many particles per side `nx` (the column
    /// is nx × 2nx × nx; 20, 32, 51, 80).
    #[arg(long)]
    nx: Option<usize>,
}

fn measure(backend: &mut dyn Backend, n: usize, steps: u64) -> Result<BenchRow, String> {
    benchmark::run_steps(backend, n, steps).map_err(|e| e.to_string())
}

/// Runs the benchmark and prints the table.
pub fn run(args: &Args) -> Result<(), String> {
    let chosen: Vec<usize> = match args.nx {
        Some(nx) => vec![nx],
        None if args.quick => SIZES[..2].to_vec(),
        None => SIZES.to_vec(),
    };
    let sizes = &chosen[..];
    let preset = ModelPreset::from_name(&args.model).ok_or_else(|| {
        let names: Vec<&str> = ModelPreset::ALL.iter().map(|p| p.name()).collect();
        format!(
            "unknown model `{}`; expected one of: {}",
            args.model,
            names.join(", ")
        )
    })?;
    let mut rows = Vec::new();
    for &nx in sizes {
        let (mut setup, particles) = dam_break_benchmark(nx);
        setup.model = preset.model();
        if preset == ModelPreset::Muller2003 {
            setup.walls.model = BoundaryModel::Harada {
                push_distance: 0.5 * setup.spacing,
            };
        }
        let n = particles.len();
        eprintln!("  {n} particles ...");
        let mut rayon = RayonBackend::new(setup.clone(), particles.clone(), Rayon::global())
            .map_err(|e| e.to_string())?;
        rows.push(measure(&mut rayon, n, args.steps)?);
        if args.serial {
            let mut serial =
                SerialBackend::new(setup, particles, Serial).map_err(|e| e.to_string())?;
            rows.push(measure(&mut serial, n, args.steps)?);
        }
    }
    println!(
        "dam-break benchmark (steps {}–{} from rest, dt = 0.5 ms, model {}), {}, {} rayon threads\n\n{}\n{}",
        benchmark::WARM_UP_STEPS + 1,
        benchmark::WARM_UP_STEPS + args.steps,
        preset.name(),
        machine::describe(),
        rayon::current_num_threads(),
        benchmark::table(&rows),
        benchmark::pass_breakdown(&rows)
    );
    Ok(())
}
