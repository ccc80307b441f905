//! Runs the dam-break benchmark scene serially, for profilers:
//! `cargo run --release -p eddy-solvers --example profile_step -- [nx] [steps]`.

use eddy_solvers::{Backend, Serial, SerialBackend, dam_break_benchmark};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let nx = args.next().map_or(Ok(32), |a| a.parse())?;
    let steps = args.next().map_or(Ok(20), |a| a.parse())?;
    let mut sim = SerialBackend::new(dam_break_benchmark(nx), Serial)?;
    let start = std::time::Instant::now();
    for _ in 0..steps {
        sim.step()?;
    }
    println!(
        "{} particles, {steps} steps: {:?}",
        sim.particles().len(),
        start.elapsed()
    );
    Ok(())
}
