//! `cargo bench -p eddy-wgpu`: the dam-break benchmark scene on the wgpu
//! backend, on the adapter found (named in the output), at 16,000 to
//! 1,024,000 particles: median ms per step over steps 5–24 from rest, split
//! into neighbour build and physics, and particle-steps per second; each
//! size with a wait after every pass (`wgpu`: real per-pass times) and
//! batched (`wgpu (batched)`: passes only submitted, the step's true total).
//! `--quick`: the two smaller sizes. `--large`: also 16,000,000 particles
//! (nx = 200), to show a large GPU takes them. On lavapipe the numbers only
//! show that it runs.

use eddy_bench::{self as benchmark, SIZES};
use eddy_wgpu::GpuBackend;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let has = |flag: &str| args.iter().any(|a| a == flag);
    let gpu = match eddy_wgpu::context_or_skip("the wgpu benchmark") {
        Ok(Some(gpu)) => gpu,
        Ok(None) => return,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let mut sizes: Vec<usize> = if has("--quick") {
        SIZES[..2].to_vec()
    } else {
        SIZES.to_vec()
    };
    if has("--large") {
        sizes.push(200);
    }
    let info = gpu.adapter_info();
    let adapter = format!(
        "{} ({:?}, driver {})",
        info.name, info.backend, info.driver_info
    );
    eprintln!(
        "adapter: {adapter}; it takes at most {} particles",
        GpuBackend::max_particles(&gpu)
    );
    // Each size twice: with a wait after every pass (real per-pass times),
    // and batched (passes only submitted; the step's true total).
    let mut rows = Vec::new();
    for waits in [true, false] {
        rows.extend(benchmark::run_sizes(&sizes, |setup, particles| {
            GpuBackend::new(setup, particles, gpu.clone()).map(|mut sim| {
                sim.set_pass_waits(waits);
                sim
            })
        }));
    }
    println!(
        "dam-break benchmark, wgpu backend on {adapter}\n\n{}\n{}",
        benchmark::table(&rows),
        benchmark::pass_breakdown(&rows)
    );
}
