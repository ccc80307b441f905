//! `cargo xtask`: Eddy's project automation, in Rust (the xtask pattern).
//!
//! - `cargo xtask neighbours [--quick] [--nx N] [--csv FILE] [--markdown FILE]`:
//!   builds every neighbour structure on a dam-break block and compares
//!   build time, full-pass time, memory, candidates, false candidates,
//!   aliasing, drops and missed neighbours against the reference.
//! - `cargo xtask conformance [--quick] [--json]`: every built-in scene ×
//!   backend × structure compared (bitwise between CPU backends; neighbour
//!   sets against brute force; physics against the uniform grid).
//! - `cargo xtask bench [--quick] [--serial]`: the dam-break benchmark scene
//!   on the CPU backends, the same table as `cargo bench -p eddy-rayon`.
//! - `cargo xtask validate [--quick] [--markdown FILE]`: the dam-break front
//!   against Martin & Moyce 1952 and Koshizuka & Oka 1996, a collision's
//!   energy and a tank's hydrostatics, default model beside `muller2003`.
//! - `cargo xtask accuracy [--quick] [--json] [--problem NAME] [--out DIR]`:
//!   error against run time on the hydrostatic tank, the dam break, the
//!   Taylor–Green vortex and Poiseuille flow, swept over resolution, time
//!   step, model preset, neighbour structure and backend.
//! - `cargo xtask stability [--quick] [--json] [--out DIR]`: stiff and
//!   extreme cases on every backend with both model presets, each ending
//!   survived or diagnosed, and the stability map (the largest stable CFL
//!   factor per integrator × preset × boundary model).

mod accuracy;
mod backends;
mod bench;
mod conformance;
mod machine;
mod neighbours;
mod plot;
mod stability;
mod timing;
mod validate;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(name = "cargo xtask", about = "Eddy project automation")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Compare the neighbour structures on a dam-break block.
    Neighbours(neighbours::Args),
    /// The dam-break benchmark on the CPU backends.
    Bench(bench::Args),
    /// Every built-in scene x backend x neighbour structure, compared.
    Conformance(conformance::Args),
    /// The models against measured and analytic answers.
    Validate(validate::Args),
    /// Error against run time on problems with known answers.
    Accuracy(accuracy::Args),
    /// Stiff and extreme cases on every backend, and the stability map.
    Stability(stability::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Neighbours(args) => neighbours::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Conformance(args) => conformance::run_all(&args),
        Command::Validate(args) => validate::run(&args),
        Command::Accuracy(args) => accuracy::run(&args),
        Command::Stability(args) => stability::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}
