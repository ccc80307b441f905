//! `eddy`: run SPH scenes, built in or from a TOML file, on any backend,
//! writing frames, statistics and checkpoints. A thin front end: the
//! physics, scenes and output are the library crates'.
//!
//! ```text
//! eddy run <built-in name | file.toml> [--backend serial|rayon|wgpu]
//!          [--neighbours uniform|hashed|buckets|sliced|brute] [--frames N]
//!          [--out DIR] [--resume] [--adapter NAME]
//!          [--render [--field speed|density|pressure|fluid] ...]
//! eddy render <run dir | frame.vtp> [--field F] [--size WxH] [--range lo,hi]
//!          [--eye x,y,z] [--target x,y,z] [--sheet] [--animate] [--out DIR]
//! eddy surface <run dir | frame.vtp> [--format ply|obj] [--out DIR]
//! eddy plot <run dir | stats.csv> [--out FILE.svg]
//! eddy scenes
//! eddy check <file.toml>
//! ```
//!
//! Exit codes: 0 success; 1 the simulation failed (diverged, or output
//! could not be written); 2 bad input (a scene error, an unknown name, a
//! bad flag); 130 stopped by Ctrl-C (after writing the current frame).

mod frames;
mod lock;
mod plot;
mod run;
mod view;

use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use eddy_scene::{BUILTINS, LoadError, Scene};
use eddy_spatial::StructureKind;

/// Exit code for bad input.
const BAD_INPUT: u8 = 2;

#[derive(Debug, Parser)]
#[command(
    name = "eddy",
    version,
    about = "Particle-based fluid simulation (SPH)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scene and write its frames.
    Run(run::RunArgs),
    /// Plot a run's statistics (energy budget, density error, dt and
    /// what decided it, fastest particle) against time, as an SVG.
    Plot(plot::PlotArgs),
    /// Render a run's frames (or one frame) to PNG on the CPU: shaded
    /// particle discs coloured by a field, with the time and a colour bar;
    /// a contact sheet and an animated PNG on request.
    Render(view::RenderArgs),
    /// Reconstruct the fluid's surface in a run's frames (or one frame)
    /// as triangle meshes (PLY or OBJ) for Blender, MeshLab or ParaView.
    Surface(view::SurfaceArgs),
    /// List the built-in scenes.
    Scenes,
    /// Validate a scene file and print what it would run.
    Check {
        /// A scene file (or a built-in scene name).
        scene: String,
    },
}

/// The CPU and GPU backends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BackendChoice {
    /// One thread: the reference.
    Serial,
    /// All cores; the same bits as serial.
    Rayon,
    /// The GPU, through wgpu (Vulkan, Metal, DX12 or GL).
    Wgpu,
}

/// `--neighbours`: the structures' own names ([`StructureKind::name`],
/// parsed by its `FromStr`), so the command line and scene files spell
/// them alike, each listed with its description.
#[derive(Debug, Clone, Copy)]
pub struct StructureParser;

impl clap::builder::TypedValueParser for StructureParser {
    type Value = StructureKind;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        _arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<StructureKind, clap::Error> {
        let unknown = |text: String| {
            clap::Error::raw(clap::error::ErrorKind::InvalidValue, format!("{text}\n"))
                .with_cmd(cmd)
        };
        let text = value
            .to_str()
            .ok_or_else(|| unknown(format!("{} is not UTF-8", value.display())))?;
        text.parse()
            .map_err(|e: eddy_spatial::UnknownStructure| unknown(e.to_string()))
    }

    fn possible_values(
        &self,
    ) -> Option<Box<dyn Iterator<Item = clap::builder::PossibleValue> + '_>> {
        Some(Box::new(StructureKind::ALL.into_iter().map(|k| {
            clap::builder::PossibleValue::new(k.name()).help(k.description())
        })))
    }
}

/// Loads a scene, printing a located error.
pub fn load(name: &str) -> Result<Scene, ExitCode> {
    let scene = Scene::load(name).map_err(|e| {
        match &e {
            LoadError::Invalid(err) => eprintln!("error: {err}"),
            other => eprintln!("error: {other}"),
        }
        ExitCode::from(BAD_INPUT)
    })?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    Ok(scene)
}

fn check(name: &str) -> ExitCode {
    let scene = match load(name) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let setup = &scene.setup;
    let passes: Vec<&str> = eddy_solvers::Pass::plan(setup)
        .iter()
        .map(|p| p.name())
        .collect();
    println!("{}: {}", scene.name, scene.description);
    println!("  particles   {} at the start", scene.particles.len());
    for e in &setup.emitters {
        println!(
            "  emitter     at {} towards {}, {} m/s, radius {} m, from {} s for {} s",
            e.position, e.direction, e.speed, e.radius, e.start, e.duration
        );
    }
    println!("  h           {} m (spacing {} m)", setup.h, setup.spacing);
    println!(
        "  steps       at least {:.0} for {} frames of {} s",
        scene.estimated_steps().ceil(),
        scene.output.frames,
        scene.output.frame_time
    );
    let no_slip = setup.walls.planes.iter().filter(|p| p.no_slip).count();
    println!(
        "  walls       {} planes ({no_slip} no-slip), {} ({:?})",
        setup.walls.planes.len(),
        setup.walls.model.name(),
        setup.walls.model
    );
    if let Some(b) = &setup.periodic {
        let axes: Vec<&str> = ["x", "y", "z"]
            .into_iter()
            .zip(b.axes())
            .filter_map(|(name, on)| on.then_some(name))
            .collect();
        println!(
            "  periodic    along {} in the box {} to {}",
            axes.join(", "),
            b.min(),
            b.max()
        );
    }
    println!(
        "  model       {} density by {}, pressure gradient {}, {} pressure force, {} viscosity{}",
        setup.model.density_form.name(),
        setup.model.density_kernel,
        setup.model.gradient_kernel,
        setup.model.pressure_force.name(),
        setup.model.viscous_form.name(),
        if setup.model.is_conservative() {
            " (conserves energy)"
        } else {
            " (not the gradient of an energy)"
        }
    );
    println!("  integrator  {}", setup.integrator.name());
    println!("  time step   {:?}", setup.time_step);
    println!("  neighbours  {}", setup.neighbours);
    println!("  passes      {}", passes.join(", "));
    println!(
        "  output      {} frames every {} s: {:?}",
        scene.output.frames, scene.output.frame_time, scene.output.formats
    );
    ExitCode::SUCCESS
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run(args) => run::run(&args),
        Command::Plot(args) => plot::plot(&args),
        Command::Render(args) => view::render(&args),
        Command::Surface(args) => view::surface(&args),
        Command::Scenes => {
            for (name, _) in BUILTINS {
                match Scene::load(name) {
                    Ok(scene) => println!(
                        "{name:16} {:>7} particles  {}",
                        scene.particles.len(),
                        scene.description
                    ),
                    Err(e) => println!("{name:16} (invalid: {e})"),
                }
            }
            ExitCode::SUCCESS
        }
        Command::Check { scene } => check(&scene),
    }
}
