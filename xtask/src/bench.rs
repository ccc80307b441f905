//! `cargo xtask bench`: the dam-break benchmark scene on the CPU backends.

use eddy_rayon::{Rayon, RayonBackend};
use eddy_solvers::benchmark::{self, BenchRow, SIZES};
use eddy_solvers::{Backend, Serial, SerialBackend, dam_break_benchmark};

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
}

fn measure(backend: &mut dyn Backend, n: usize) -> Result<BenchRow, String> {
    benchmark::run(backend, n).map_err(|e| e.to_string())
}

/// Runs the benchmark and prints the table.
pub fn run(args: &Args) -> Result<(), String> {
    let sizes = if args.quick { &SIZES[..2] } else { &SIZES[..] };
    let mut rows = Vec::new();
    for &nx in sizes {
        let setup = dam_break_benchmark(nx);
        let n = setup.positions.len();
        eprintln!("  {n} particles ...");
        let mut rayon =
            RayonBackend::new(setup.clone(), Rayon::global()).map_err(|e| e.to_string())?;
        rows.push(measure(&mut rayon, n)?);
        if args.serial {
            let mut serial = SerialBackend::new(setup, Serial).map_err(|e| e.to_string())?;
            rows.push(measure(&mut serial, n)?);
        }
    }
    println!(
        "dam-break benchmark (steps 5–24 from rest, dt = 0.5 ms), {}, {} rayon threads\n\n{}\n{}",
        machine::describe(),
        rayon::current_num_threads(),
        benchmark::table(&rows),
        benchmark::pass_breakdown(&rows)
    );
    Ok(())
}
