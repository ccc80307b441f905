//! `cargo xtask conformance`: every built-in scene × backend × neighbour
//! structure, compared with numbers. The CPU backends must agree bit for
//! bit; every structure must find brute force's neighbours (buckets: minus
//! what they drop) and give the same physics as the uniform grid within
//! stated f32 tolerances; the wgpu backend must match the serial one
//! within the tolerances of `eddy_bench::conformance` (per particle by id
//! after one step, whole-fluid quantities after 100 steps). Without a GPU
//! adapter the wgpu rows are skipped, loudly; with `EDDY_REQUIRE_GPU=1` a
//! missing adapter fails the run.

use std::fmt::Write as _;
use std::time::Instant;

use eddy_bench::conformance;
use eddy_rayon::{Rayon, RayonBackend};
use eddy_scene::{BUILTINS, Scene};
use eddy_solvers::{Backend, Particles, Serial, SerialBackend, Setup};
use eddy_spatial::{AnyStructure, NeighbourSearch, Periodic, StructureKind};
use eddy_wgpu::{GpuBackend, GpuContext};

/// Options of `cargo xtask conformance`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Fewer steps (CPU 10 instead of 50; wgpu aggregates after 20 instead
    /// of 100): the CI size.
    #[arg(long)]
    quick: bool,
    /// Print the rows as JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// One comparison.
#[derive(Debug, Clone)]
struct Row {
    scene: String,
    subject: String,
    quantity: &'static str,
    error: f64,
    tolerance: f64,
    ms: f64,
}

impl Row {
    fn pass(&self) -> bool {
        self.error <= self.tolerance
    }
}

fn run(backend: &mut dyn Backend, steps: usize) -> Result<Particles, String> {
    for _ in 0..steps {
        backend.step().map_err(|e| e.to_string())?;
    }
    backend.read_state().cloned().map_err(|e| e.to_string())
}

/// Values that differ in any bit, between two states (compared by slot:
/// both backends keep the same order).
fn bit_differences(a: &Particles, b: &Particles) -> f64 {
    if a.len() != b.len() || a.ids != b.ids {
        return f64::INFINITY;
    }
    let vectors = [
        (&a.positions, &b.positions),
        (&a.velocities, &b.velocities),
        (&a.accelerations, &b.accelerations),
    ];
    let mut differ = 0usize;
    for (x, y) in vectors {
        differ += x
            .iter()
            .zip(y)
            .filter(|(p, q)| p.to_array().map(f32::to_bits) != q.to_array().map(f32::to_bits))
            .count();
    }
    for (x, y) in [(&a.densities, &b.densities), (&a.pressures, &b.pressures)] {
        differ += x
            .iter()
            .zip(y)
            .filter(|(p, q)| p.to_bits() != q.to_bits())
            .count();
    }
    differ as f64
}

/// Neighbour sets of every particle, sorted.
fn sets(s: &impl NeighbourSearch) -> Vec<Vec<usize>> {
    (0..s.len())
        .map(|i| {
            let mut v = Vec::new();
            s.for_each_neighbour(i, |n| v.push(n.index));
            v.sort_unstable();
            v
        })
        .collect()
}

/// The wgpu rows of one scene and structure: one step by id, then the
/// aggregates after `steps` (`AGGREGATE_STEPS`, or fewer for `--quick`:
/// the tests run the full 100 in CI already).
fn gpu_rows(
    name: &str,
    (setup, particles): (&Setup, &Particles),
    (gpu, steps): (&GpuContext, usize),
    rows: &mut Vec<Row>,
) -> Result<(), String> {
    let subject = format!("serial vs wgpu, {}", setup.neighbours.name());
    let start = Instant::now();
    let mut cpu =
        SerialBackend::new(setup.clone(), particles.clone(), Serial).map_err(|e| e.to_string())?;
    let mut wgpu = match GpuBackend::new(setup.clone(), particles.clone(), gpu.clone()) {
        Ok(wgpu) => wgpu,
        // Lavapipe's loop limit: brute force would be silently wrong
        // there, so the backend refuses; said, not compared.
        Err(e @ eddy_wgpu::GpuError::LoopLimit { .. }) => {
            println!("  {name}, {subject}: skipped on this adapter: {e}");
            return Ok(());
        }
        Err(e) => return Err(e.to_string()),
    };
    let reference = run(&mut cpu, 1)?;
    let state = run(&mut wgpu, 1)?;
    let checks = conformance::one_step(setup, &reference, &state);
    let ms = start.elapsed().as_secs_f64() * 1e3;
    for c in checks {
        rows.push(Row {
            scene: name.into(),
            subject: format!("{subject}, 1 step"),
            quantity: c.quantity,
            error: c.error,
            tolerance: c.tolerance,
            ms,
        });
    }
    let start = Instant::now();
    let more = steps.max(1) - 1;
    let reference = run(&mut cpu, more)?;
    let state = run(&mut wgpu, more)?;
    let masses = cpu.particle_masses().to_vec();
    let mut checks = conformance::aggregates(
        &reference.aggregates(&masses),
        &state.aggregates(&masses),
        (cpu.dropped(), wgpu.dropped()),
    )
    .to_vec();
    checks.push(conformance::energy(
        setup,
        &masses,
        (&reference, cpu.last_step()),
        (&state, wgpu.last_step()),
    ));
    let ms = start.elapsed().as_secs_f64() * 1e3;
    for c in checks {
        rows.push(Row {
            scene: name.into(),
            subject: format!("{subject}, {steps} steps"),
            quantity: c.quantity,
            error: c.error,
            tolerance: c.tolerance,
            ms,
        });
    }
    Ok(())
}

fn scene_rows(
    name: &str,
    (setup, particles): (&Setup, &Particles),
    steps: usize,
    gpu: Option<(&GpuContext, usize)>,
    rows: &mut Vec<Row>,
) -> Result<(), String> {
    let h = setup.h;
    // One-step physics by the uniform grid: the reference for the others.
    let mut uniform = setup.clone();
    uniform.neighbours = StructureKind::Uniform;
    let mut reference =
        SerialBackend::new(uniform, particles.clone(), Serial).map_err(|e| e.to_string())?;
    let reference = run(&mut reference, 1)?;
    // Neighbour sets on the state after that step (emitter scenes start empty).
    let positions = &reference.positions;
    let mut brute = Periodic::new(AnyStructure::new(StructureKind::BruteForce), setup.periodic);
    brute.build(positions, h).map_err(|e| e.to_string())?;
    let truth = sets(&brute);
    for kind in StructureKind::ALL {
        let mut s = setup.clone();
        s.neighbours = kind;
        let subject = kind.name().to_owned();

        let start = Instant::now();
        let serial = run(
            &mut SerialBackend::new(s.clone(), particles.clone(), Serial)
                .map_err(|e| e.to_string())?,
            steps,
        )?;
        let rayon = run(
            &mut RayonBackend::new(s.clone(), particles.clone(), Rayon::global())
                .map_err(|e| e.to_string())?,
            steps,
        )?;
        rows.push(Row {
            scene: name.into(),
            subject: format!("serial vs rayon, {subject}"),
            quantity: "values differing in any bit",
            error: bit_differences(&serial, &rayon),
            tolerance: 0.0,
            ms: start.elapsed().as_secs_f64() * 1e3,
        });

        match gpu {
            Some(gpu) if kind.on_gpu() => gpu_rows(name, (&s, particles), gpu, rows)?,
            Some(_) => {
                println!("  {name}: the {kind} has no GPU version; its wgpu rows are not run")
            }
            None => {}
        }

        // Brute force is the reference for neighbour sets.
        let mut dropped = std::collections::HashSet::new();
        if kind != StructureKind::BruteForce {
            let start = Instant::now();
            let mut structure = Periodic::new(AnyStructure::new(kind), setup.periodic);
            structure.build(positions, h).map_err(|e| e.to_string())?;
            dropped = structure.dropped().iter().map(|&d| d as usize).collect();
            let found = sets(&structure);
            let wrong: usize = truth
                .iter()
                .zip(&found)
                .map(|(t, f)| {
                    let expected: Vec<usize> =
                        t.iter().copied().filter(|j| !dropped.contains(j)).collect();
                    usize::from(expected != *f)
                })
                .sum();
            rows.push(Row {
                scene: name.into(),
                subject: format!("{subject} vs brute"),
                quantity: "particles with wrong neighbour sets",
                error: wrong as f64,
                tolerance: 0.0,
                ms: start.elapsed().as_secs_f64() * 1e3,
            });
        }

        if kind != StructureKind::Uniform && dropped.is_empty() {
            let start = Instant::now();
            let one = run(
                &mut SerialBackend::new(s, particles.clone(), Serial).map_err(|e| e.to_string())?,
                1,
            )?;
            let (rho, acc) = reference
                .difference_by_id(&one, setup.periodic.as_ref())
                .map_or((f64::INFINITY, f64::INFINITY), |d| {
                    (d.density_relative, d.acceleration)
                });
            let ms = start.elapsed().as_secs_f64() * 1e3;
            rows.push(Row {
                scene: name.into(),
                subject: format!("{subject} vs uniform"),
                quantity: "density, relative",
                error: rho,
                tolerance: 1e-5,
                ms,
            });
            // A density difference δρ/ρ becomes c²(δρ/ρ)/h of acceleration.
            let tolerance = f64::from(setup.acceleration_round_off(2e-6));
            rows.push(Row {
                scene: name.into(),
                subject: format!("{subject} vs uniform"),
                quantity: "acceleration, m/s²",
                error: acc,
                tolerance,
                ms,
            });
        }
    }
    Ok(())
}

/// Runs the comparison.
pub fn run_all(args: &Args) -> Result<(), String> {
    let steps = if args.quick { 10 } else { 50 };
    let gpu_steps = if args.quick {
        20
    } else {
        conformance::AGGREGATE_STEPS
    };
    let mut rows = Vec::new();
    let gpu = eddy_wgpu::context_or_skip("the wgpu rows of cargo xtask conformance")
        .map_err(|e| e.to_string())?;
    if let Some(gpu) = &gpu {
        eprintln!("wgpu rows on: {}", gpu.adapter_name());
    }
    for (name, _) in BUILTINS {
        let scene = Scene::load(name).map_err(|e| e.to_string())?;
        eprintln!("  {name} ...");
        scene_rows(
            name,
            (&scene.setup, &scene.particles),
            steps,
            gpu.as_ref().map(|g| (g, gpu_steps)),
            &mut rows,
        )?;
    }
    // What the built-ins do not cover (integrators, equation of state,
    // pressure forms, fields, two fluids), on the GPU.
    if let Some(gpu) = &gpu {
        for (name, base, particles) in conformance::variants() {
            eprintln!("  {name} ...");
            for kind in [StructureKind::Uniform, StructureKind::Buckets] {
                let mut setup = base.clone();
                setup.neighbours = kind;
                gpu_rows(name, (&setup, &particles), (gpu, gpu_steps), &mut rows)?;
            }
        }
    }
    if args.json {
        let mut out = String::from("[\n");
        for (k, r) in rows.iter().enumerate() {
            let _ = writeln!(
                out,
                "  {{\"scene\": \"{}\", \"subject\": \"{}\", \"quantity\": \"{}\", \"error\": {}, \"tolerance\": {}, \"pass\": {}, \"ms\": {:.3}}}{}",
                r.scene,
                r.subject,
                r.quantity,
                json_number(r.error),
                json_number(r.tolerance),
                r.pass(),
                r.ms,
                if k + 1 < rows.len() { "," } else { "" }
            );
        }
        out.push(']');
        println!("{out}");
    } else {
        println!(
            "| scene | compared | quantity | max error | tolerance | pass | ms |\n|---|---|---|---:|---:|---|---:|"
        );
        for r in &rows {
            println!(
                "| {} | {} | {} | {:.3e} | {:.1e} | {} | {:.1} |",
                r.scene,
                r.subject,
                r.quantity,
                r.error,
                r.tolerance,
                if r.pass() { "pass" } else { "FAIL" },
                r.ms
            );
        }
    }
    match rows.iter().find(|r| !r.pass()) {
        Some(r) => Err(format!(
            "conformance failed: {} / {} / {}: {} > {}",
            r.scene, r.subject, r.quantity, r.error, r.tolerance
        )),
        None => {
            eprintln!(
                "conformance: {} rows, all pass (CPU steps: {steps}{})",
                rows.len(),
                if gpu.is_some() {
                    ""
                } else {
                    "; wgpu rows SKIPPED, no adapter"
                }
            );
            Ok(())
        }
    }
}

fn json_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "null".into()
    }
}
