//! `cargo bench -p eddy-rayon`: the dam-break benchmark scene on the rayon
//! backend (all cores) at 16,000 to 1,024,000 particles: median ms per step
//! over steps 5–24 from rest, split into neighbour build and physics, and
//! particle-steps per second. Pass `--quick` for the two smaller sizes.

use eddy_rayon::{Rayon, RayonBackend};
use eddy_solvers::benchmark::{self, SIZES};
use eddy_solvers::dam_break_benchmark;

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let sizes = if quick { &SIZES[..2] } else { &SIZES[..] };
    let mut rows = Vec::new();
    for &nx in sizes {
        let setup = dam_break_benchmark(nx);
        let n = setup.positions.len();
        let row = RayonBackend::new(setup, Rayon::global())
            .map_err(|e| e.to_string())
            .and_then(|mut sim| benchmark::run(&mut sim, n).map_err(|e| e.to_string()));
        match row {
            Ok(row) => {
                eprintln!("{n} particles: {:.2} ms/step", row.median_step_ms);
                rows.push(row);
            }
            Err(e) => eprintln!("{n} particles: failed: {e}"),
        }
    }
    println!(
        "dam-break benchmark, rayon backend, {} threads\n\n{}\n{}",
        rayon::current_num_threads(),
        benchmark::table(&rows),
        benchmark::pass_breakdown(&rows)
    );
}
