//! `cargo bench -p eddy-rayon`: the dam-break benchmark scene on the rayon
//! backend (all cores) at 16,000 to 1,024,000 particles: median ms per step
//! over steps 5–24 from rest, split into neighbour build and physics, and
//! particle-steps per second. Pass `--quick` for the two smaller sizes.

use eddy_bench::{self as benchmark, SIZES};
use eddy_rayon::{Rayon, RayonBackend};

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let sizes = if quick { &SIZES[..2] } else { &SIZES[..] };
    let rows = benchmark::run_sizes(sizes, |setup, particles| {
        RayonBackend::new(setup, particles, Rayon::global())
    });
    println!(
        "dam-break benchmark, rayon backend, {} threads\n\n{}\n{}",
        rayon::current_num_threads(),
        benchmark::table(&rows),
        benchmark::pass_breakdown(&rows)
    );
}
