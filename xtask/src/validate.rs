//! `cargo xtask validate`: the default model against answers known
//! independently of Eddy, beside the paper's model (`muller2003` with
//! Harada's push-back walls):
//!
//! - the dam-break surge front `Z = x/a` against `T = t √(2g/a)` for a
//!   column `a` wide and `2a` high, against the measurements of Martin &
//!   Moyce 1952 and Koshizuka & Oka 1996, with Ritter's inviscid front
//!   `Z = 1 + 2T` as the bound no real front reaches;
//! - two blocks colliding in free space: total energy (kinetic + internal)
//!   can only fall;
//! - the built-in `tank-at-rest`: the settled pressure gradient against
//!   `ρ0 g`.

use std::time::Instant;

use eddy_rayon::{Rayon, RayonBackend};
use eddy_scene::Scene;
use eddy_solvers::{
    Backend, BoundaryModel, Energy, EquationOfState, FluidParams, ModelPreset, Particles, Setup,
    TimeStep, Walls, colliding_blocks,
};
use eddy_spatial::samples;
use glam::Vec3;

/// Options of `cargo xtask validate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Coarse resolution and short runs (CI).
    #[arg(long)]
    quick: bool,
    /// Also write the report as Markdown to this file.
    #[arg(long)]
    markdown: Option<std::path::PathBuf>,
    /// The dam break's particle spacing, m (default 0.01; --quick 0.02).
    #[arg(long)]
    dx: Option<f32>,
}

/// Martin & Moyce 1952, "An experimental study of the collapse of liquid
/// columns on a rigid horizontal plane", Phil. Trans. R. Soc. A 244,
/// 312–324: the surge front of the column with `n² = 2` (height 2a) and
/// `a = 2.25 in`, `(T, Z)`, as digitised in PySPH's dam-break example data
/// (`pysph/examples/db_exp_data.py`).
pub(crate) const MARTIN_MOYCE: [(f64, f64); 6] = [
    (0.832, 1.217),
    (1.219, 1.474),
    (1.997, 2.292),
    (2.547, 2.995),
    (3.345, 4.134),
    (4.034, 4.944),
];

/// Koshizuka & Oka 1996, "Moving-particle semi-implicit method for
/// fragmentation of incompressible fluid", Nucl. Sci. Eng. 123, 421–434:
/// their experiment's surge front, `(T, Z)`, from the same source.
pub(crate) const KOSHIZUKA_OKA: [(f64, f64); 9] = [
    (0.0, 1.000),
    (0.381, 1.111),
    (0.769, 1.252),
    (1.153, 1.505),
    (1.537, 1.892),
    (1.935, 2.241),
    (2.323, 2.615),
    (2.719, 3.003),
    (3.096, 3.624),
];

/// The largest `T` the front error is measured over.
const T_MAX: f64 = 3.0;

/// A model to validate: a name and how it changes a setup.
struct Variant {
    name: &'static str,
    apply: fn(&mut Setup),
}

const VARIANTS: [Variant; 4] = [
    // The built-in scenes' walls: wall-pressure (the dam breaks), mirror
    // (tank-at-rest); each row names its walls.
    Variant {
        name: "consistent, wall-pressure walls",
        apply: |s| {
            if !s.walls.planes.is_empty() {
                s.walls.model = BoundaryModel::WallPressure { restitution: 0.0 };
            }
        },
    },
    Variant {
        name: "consistent, wall-pressure walls, no-slip floor and end walls",
        apply: |s| {
            if !s.walls.planes.is_empty() {
                s.walls.model = BoundaryModel::WallPressure { restitution: 0.0 };
            }
            // The walls across z bound a slab standing for a 2-D flow:
            // they stay free-slip.
            for p in &mut s.walls.planes {
                p.no_slip = p.normal.z == 0.0;
            }
        },
    },
    Variant {
        name: "consistent, mirror walls",
        apply: |s| {
            if !s.walls.planes.is_empty() {
                s.walls.model = BoundaryModel::Mirror { restitution: 0.0 };
            }
        },
    },
    Variant {
        name: "muller2003, Harada push-back",
        apply: |s| {
            s.model = ModelPreset::Muller2003.model();
            if !s.walls.planes.is_empty() {
                s.walls.model = BoundaryModel::Harada {
                    push_distance: 0.5 * s.spacing,
                };
            }
        },
    },
];

/// The front, `(T, Z)` samples, of a dam-break column `a` wide, `2a` high
/// and `depth` deep between walls, at spacing `dx`.
struct Front {
    samples: Vec<(f64, f64)>,
    particles: usize,
    steps: u64,
    seconds: f64,
    energy_rise: f64,
}

/// The column's width `a`, m (the validation's and the accuracy report's).
pub(crate) const COLUMN_WIDTH: f32 = 0.2;

/// `√(2g/a)`: `T = t √(2g/a)`.
pub(crate) fn time_scale(a: f32) -> f64 {
    (2.0 * 9.81 / f64::from(a)).sqrt()
}

/// The surge front `x` of a state, m: the farthest particle that is part
/// of the fluid (at least half the rest density: not a lone drop; any
/// particle before the first step), plus half a spacing.
pub(crate) fn front(p: &eddy_solvers::Particles, dx: f32, started: bool) -> f64 {
    let x = p
        .positions
        .iter()
        .zip(&p.densities)
        .filter(|(_, rho)| !started || **rho >= 500.0)
        .map(|(x, _)| x.x)
        .fold(0.0f32, f32::max);
    f64::from(x + 0.5 * dx)
}

/// The dam break: a column `a` wide and `2a` high, 4 spacings deep
/// between walls, at spacing `dx`, the default model.
pub(crate) fn dam_break_setup(a: f32, dx: f32) -> (Setup, Particles) {
    let g = 9.81f32;
    let (nx, ny, nz) = (
        (a / dx).round() as usize,
        (2.0 * a / dx).round() as usize,
        4usize,
    );
    let depth = nz as f32 * dx;
    let mut fluid = FluidParams::water();
    // Ten times Ritter's largest speed 2 √(g 2a).
    fluid.eos = EquationOfState::Tait {
        speed_of_sound: 20.0 * (2.0 * g * a).sqrt(),
        gamma: 7.0,
    };
    fluid.viscosity = 0.05;
    let mut setup = Setup::new(fluid, dx);
    setup.walls = Walls::new(
        eddy_solvers::Plane::tank(Vec3::ZERO, Vec3::new(6.0 * a, 3.0 * a, depth)),
        BoundaryModel::WallPressure { restitution: 0.0 },
    );
    setup.time_step = TimeStep::Adaptive {
        cfl: 0.4,
        max_dt: 1e-3,
    };
    let particles = Particles::at_rest(samples::lattice_block([nx, ny, nz], dx, Vec3::ZERO));
    (setup, particles)
}

/// The dam break of `variant`, its speed of sound scaled by `sound`.
fn dam_break(a: f32, dx: f32, variant: &Variant, sound: f32) -> Result<Front, String> {
    let (mut setup, particles) = dam_break_setup(a, dx);
    (variant.apply)(&mut setup);
    if let EquationOfState::Tait { speed_of_sound, .. } = &mut setup.fluid.eos {
        *speed_of_sound *= sound;
    }
    let (fluids, gravity) = (setup.fluids(), setup.gravity);
    let mut sim =
        RayonBackend::new(setup, particles, Rayon::global()).map_err(|e| e.to_string())?;
    let masses = sim.particle_masses().to_vec();
    let scale = time_scale(a);
    let start = Instant::now();
    let mut samples = Vec::new();
    let (mut e0, mut e_max) = (None, f64::MIN);
    let mut next = 0.0;
    while sim.time() * scale <= T_MAX + 1e-9 {
        if sim.time() * scale >= next {
            let (time, started, last) = (sim.time(), sim.steps() > 0, sim.last_step());
            let state = sim.read_state().map_err(|e| e.to_string())?;
            samples.push((time * scale, front(state, dx, started) / f64::from(a)));
            let e = Energy::of(state, &masses, &fluids, gravity, last).total();
            e0.get_or_insert(e);
            e_max = e_max.max(e);
            next += 0.05;
        }
        sim.step().map_err(|e| format!("{}: {e}", variant.name))?;
    }
    let e0 = e0.unwrap_or(1.0);
    Ok(Front {
        particles: sim.particles().len(),
        steps: sim.steps(),
        seconds: start.elapsed().as_secs_f64(),
        energy_rise: (e_max - e0) / e0.abs(),
        samples,
    })
}

/// `Z` at `t` by linear interpolation of the samples.
fn at(samples: &[(f64, f64)], t: f64) -> f64 {
    if let Some(&(t0, z0)) = samples.first()
        && t < t0
    {
        return z0;
    }
    for w in samples.windows(2) {
        let ((t0, z0), (t1, z1)) = (w[0], w[1]);
        if t >= t0 && t <= t1 {
            return z0 + (z1 - z0) * (t - t0) / (t1 - t0).max(1e-12);
        }
    }
    samples.last().map_or(f64::NAN, |s| s.1)
}

/// The least-squares slope `dZ/dT` of `(T, Z)` points with `T` in
/// `[2, 3]`: how fast the front moves once the column has collapsed
/// (Ritter's inviscid front: 2).
fn late_speed(points: &[(f64, f64)]) -> f64 {
    let late: Vec<&(f64, f64)> = points
        .iter()
        .filter(|(t, _)| (1.9..=3.1).contains(t))
        .collect();
    let n = late.len().max(1) as f64;
    let (mt, mz) = (
        late.iter().map(|p| p.0).sum::<f64>() / n,
        late.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let cov: f64 = late.iter().map(|(t, z)| (t - mt) * (z - mz)).sum();
    let var: f64 = late.iter().map(|(t, _)| (t - mt) * (t - mt)).sum();
    cov / var.max(1e-30)
}

/// Mean relative front error against `data` over `T ≤ T_MAX`.
pub(crate) fn front_error(samples: &[(f64, f64)], data: &[(f64, f64)]) -> f64 {
    shifted_front_error(samples, data, 0.0)
}

/// [`front_error`] with the simulated front delayed by `shift` in `T`:
/// the data's `(T, Z)` against the simulation's `Z(T − shift)`.
fn shifted_front_error(samples: &[(f64, f64)], data: &[(f64, f64)], shift: f64) -> f64 {
    let points: Vec<f64> = data
        .iter()
        .filter(|(t, _)| *t > 0.0 && *t <= T_MAX)
        .map(|&(t, z)| (at(samples, t - shift) - z).abs() / z)
        .collect();
    points.iter().sum::<f64>() / points.len().max(1) as f64
}

/// The time origin that fits the simulated front to `data` best: the
/// delay `ΔT` in `[0, 1]` (steps of 0.005) that minimises the mean
/// relative error of `Z(T − ΔT)`, and that error.
///
/// A diagnostic beside [`front_error`], not a replacement: it separates an
/// offset of the time origin (an experiment's gate or diaphragm takes a
/// moment to clear the column, and the data start the clock at the
/// release) from an error in the front's course. The goal is stated on
/// the unshifted error.
pub(crate) fn time_origin_fit(samples: &[(f64, f64)], data: &[(f64, f64)]) -> (f64, f64) {
    (0..=200)
        .map(|k| {
            let shift = 0.005 * f64::from(k);
            (shift, shifted_front_error(samples, data, shift))
        })
        .fold(
            (0.0, f64::INFINITY),
            |best, c| if c.1 < best.1 { c } else { best },
        )
}

/// What a run cost: particles, spacing, steps and wall time.
struct Cost {
    particles: usize,
    dx: f32,
    steps: u64,
    seconds: f64,
}

impl Cost {
    fn of(sim: &RayonBackend, dx: f32, start: Instant) -> Self {
        Cost {
            particles: sim.particles().len(),
            dx,
            steps: sim.steps(),
            seconds: start.elapsed().as_secs_f64(),
        }
    }

    fn cells(&self) -> String {
        format!(
            "{} | {} | {} | {:.1}",
            self.particles, self.dx, self.steps, self.seconds
        )
    }
}

/// Largest rise of total energy of two blocks colliding at ±2 m/s:
/// sampled every step, every 10 ms (as `stats.csv` frames would be), and
/// of the kinetic energy alone.
fn collision(variant: &Variant, quick: bool) -> Result<((f64, f64, f64), Cost), String> {
    let (mut setup, particles) = colliding_blocks(if quick { 8 } else { 10 });
    let dx = setup.spacing;
    (variant.apply)(&mut setup);
    let fluids = setup.fluids();
    let mut sim =
        RayonBackend::new(setup, particles, Rayon::global()).map_err(|e| e.to_string())?;
    let masses = sim.particle_masses().to_vec();
    let (mut e0, mut max, mut kinetic0, mut kinetic_max) = (None, f64::MIN, None, f64::MIN);
    let (mut framed_max, mut next) = (f64::MIN, 0.0);
    let start = Instant::now();
    while sim.time() < 0.3 {
        let (time, last) = (sim.time(), sim.last_step());
        let state = sim.read_state().map_err(|e| e.to_string())?;
        let e = Energy::of(state, &masses, &fluids, Vec3::ZERO, last);
        e0.get_or_insert(e.total());
        kinetic0.get_or_insert(e.kinetic);
        max = max.max(e.total());
        kinetic_max = kinetic_max.max(e.kinetic);
        if time >= next {
            framed_max = framed_max.max(e.total());
            next += 0.01;
        }
        sim.step().map_err(|e| e.to_string())?;
    }
    let (e0, k0) = (e0.unwrap_or(1.0), kinetic0.unwrap_or(1.0));
    Ok((
        (
            (max - e0) / e0,
            (framed_max - e0) / e0,
            (kinetic_max - k0) / k0,
        ),
        Cost::of(&sim, dx, start),
    ))
}

/// The settled pressure slope of the built-in `tank-at-rest`, over its
/// last tenth, in units of `ρ0 g`.
fn tank(variant: &Variant, quick: bool) -> Result<(f64, Cost), String> {
    let scene = Scene::load("tank-at-rest").map_err(|e| e.to_string())?;
    let mut setup = scene.setup.clone();
    (variant.apply)(&mut setup);
    let (dx, rho0) = (setup.spacing, setup.fluid.rest_density);
    let g = -setup.gravity.y;
    let mut sim =
        RayonBackend::new(setup, scene.particles, Rayon::global()).map_err(|e| e.to_string())?;
    let end = if quick { 1.0 } else { 2.5 };
    let start = Instant::now();
    let (mut cov, mut var) = (0.0f64, 0.0f64);
    while sim.time() < end {
        sim.step().map_err(|e| e.to_string())?;
        if sim.time() < 0.9 * end || sim.steps() % 10 != 0 {
            continue;
        }
        let s = sim.read_state().map_err(|e| e.to_string())?;
        // Interior particles only: two spacings off the floor and walls.
        let inner: Vec<(f64, f64)> = s
            .positions
            .iter()
            .zip(&s.pressures)
            .filter(|(x, _)| x.y > 2.0 * dx && x.x > 2.0 * dx && x.z > 2.0 * dx)
            .filter(|(x, _)| x.x < 0.24 - 2.0 * dx && x.z < 0.24 - 2.0 * dx)
            .map(|(x, p)| (f64::from(x.y), f64::from(*p)))
            .filter(|(_, p)| *p > 0.0)
            .collect();
        let n = inner.len().max(1) as f64;
        let my = inner.iter().map(|v| v.0).sum::<f64>() / n;
        let mp = inner.iter().map(|v| v.1).sum::<f64>() / n;
        cov += inner.iter().map(|(y, p)| (y - my) * (p - mp)).sum::<f64>();
        var += inner.iter().map(|(y, _)| (y - my) * (y - my)).sum::<f64>();
    }
    let slope = -(cov / var.max(1e-30)) / f64::from(rho0 * g);
    Ok((slope, Cost::of(&sim, dx, start)))
}

/// Runs the report.
pub fn run(args: &Args) -> Result<(), String> {
    let a = COLUMN_WIDTH;
    let dx = args.dx.unwrap_or(if args.quick { 0.02 } else { 0.01 });
    let mut md = String::new();
    let mut line = |s: String| {
        println!("{s}");
        md.push_str(&s);
        md.push('\n');
    };
    line(format!(
        "# Validation\n\nMachine: {}. `cargo xtask validate{}`.\n",
        crate::machine::describe(),
        if args.quick { " --quick" } else { "" }
    ));
    line(format!(
        "## Dam break: surge front, column a = {a} m wide, 2a high, {} spacings deep between walls\n",
        4
    ));
    line("Front `Z = x/a` at `T = t √(2g/a)`; error = mean relative error over the data with `T ≤ 3`. Ritter's inviscid front `Z = 1 + 2T` bounds any real one.\n".to_owned());
    line(format!(
        "Late front speed dZ/dT over 2 ≤ T ≤ 3: Martin & Moyce {:.2}, Koshizuka & Oka {:.2}, Ritter 2.\n",
        late_speed(&MARTIN_MOYCE),
        late_speed(&KOSHIZUKA_OKA)
    ));
    line("The last two columns are a diagnostic, not the error the goal is stated on: the delay ΔT of the simulated front that fits Martin & Moyce's data best, and the error left with it (`time_origin_fit`). A small error left means the front's course is right and the difference is an offset of the time origin.\n".to_owned());
    line("| model | particles | spacing, m | steps | run time, s | error vs Martin & Moyce 1952 | error vs Koshizuka & Oka 1996 | Z at T = 2 (M&M: 2.29, Ritter: 5) | Z at T = 3 | dZ/dT, 2 ≤ T ≤ 3 | largest rise of total energy | fitted delay ΔT | M&M error with it |".to_owned());
    line("|---|---|---|---|---|---|---|---|---|---|---|---|---|".to_owned());
    let mut default_error = f64::NAN;
    for v in &VARIANTS {
        let f = dam_break(a, dx, v, 1.0)?;
        let (mm, ko) = (
            front_error(&f.samples, &MARTIN_MOYCE),
            front_error(&f.samples, &KOSHIZUKA_OKA),
        );
        let (shift, shifted) = time_origin_fit(&f.samples, &MARTIN_MOYCE);
        if default_error.is_nan() {
            default_error = mm;
        }
        line(format!(
            "| {} | {} | {dx} | {} | {:.1} | {:.1} % | {:.1} % | {:.2} | {:.2} | {:.2} | {:+.1} % | {shift:.3} | {:.1} % |",
            v.name,
            f.particles,
            f.steps,
            f.seconds,
            100.0 * mm,
            100.0 * ko,
            at(&f.samples, 2.0),
            at(&f.samples, 3.0),
            late_speed(&f.samples),
            100.0 * f.energy_rise,
            100.0 * shifted
        ));
    }
    let sound = dam_break_setup(a, dx).0.fluid.eos.speed_of_sound();
    line(format!(
        "\n### The dam break's speed of sound\n\nThe same runs with the Tait speed of sound (default {sound:.1} m/s, ten times Ritter's largest speed) halved and doubled: a front that depends on it depends on the fluid's compressibility, which the laboratory's water does not have at these speeds.\n"
    ));
    line("| model | speed of sound × | steps | error vs Martin & Moyce 1952 | error vs Koshizuka & Oka 1996 | fitted delay ΔT | M&M error with it |".to_owned());
    line("|---|---|---|---|---|---|---|".to_owned());
    // The default walls and the mirror walls (no-slip and the paper's
    // model are beside the point here).
    for v in [&VARIANTS[0], &VARIANTS[2]] {
        for sound in [0.5f32, 2.0] {
            let f = dam_break(a, dx, v, sound)?;
            let (shift, shifted) = time_origin_fit(&f.samples, &MARTIN_MOYCE);
            line(format!(
                "| {} | {sound} | {} | {:.1} % | {:.1} % | {shift:.3} | {:.1} % |",
                v.name,
                f.steps,
                100.0 * front_error(&f.samples, &MARTIN_MOYCE),
                100.0 * front_error(&f.samples, &KOSHIZUKA_OKA),
                100.0 * shifted
            ));
        }
    }
    line(
        "\n## Two blocks colliding in free space (±2 m/s, Tait c = 25 m/s, μ = 0, 0.3 s)\n"
            .to_owned(),
    );
    line("Total energy is read at each step's start (`Energy::of` with the step that left the state: positions, densities and the synchronised velocity of one instant), sampled every step and every 10 ms (as frames are). What it still wobbles at the rebound is the time integration's error, which falls as dt²; read with symplectic Euler's staggered velocity it was first order and several times larger (3.5 % every step with the summed density).\n".to_owned());
    line("| model | particles | spacing, m | steps | run time, s | largest rise of total energy, every step | every 10 ms | largest rise of kinetic energy |".to_owned());
    line("|---|---|---|---|---|---|---|---|".to_owned());
    for v in &VARIANTS {
        let ((total, framed, kinetic), cost) = collision(v, args.quick)?;
        line(format!(
            "| {} | {} | {:+.2} % | {:+.2} % | {:+.1} % |",
            v.name,
            cost.cells(),
            100.0 * total,
            100.0 * framed,
            100.0 * kinetic
        ));
    }
    line("\n## tank-at-rest: settled pressure gradient (interior particles, last tenth of the run)\n".to_owned());
    line("The scene's own density form (the continuity density) in every row but `muller2003`'s, which sums; each row's walls as named.\n".to_owned());
    line(
        "| model | particles | spacing, m | steps | run time, s | dp/dy, × ρ0 g | error |"
            .to_owned(),
    );
    line("|---|---|---|---|---|---|---|".to_owned());
    for v in &VARIANTS {
        let (slope, cost) = tank(v, args.quick)?;
        line(format!(
            "| {} | {} | {slope:.3} | {:.1} % |",
            v.name,
            cost.cells(),
            100.0 * (slope - 1.0).abs()
        ));
    }
    if let Some(path) = &args.markdown {
        std::fs::write(path, &md).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if !default_error.is_finite() {
        return Err("the default model's front error is not a number".to_owned());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Martin & Moyce's front, as a simulation would sample it, every 0.05
    /// in `T`, started `delay` earlier (`Z = 1` before their first point,
    /// linear from the start to it).
    fn laboratory_front_ahead_by(delay: f64) -> Vec<(f64, f64)> {
        let data: Vec<(f64, f64)> = std::iter::once((0.0, 1.0)).chain(MARTIN_MOYCE).collect();
        sampled(|t| at(&data, t + delay))
    }

    /// `(T, Z(T))` every 0.05 in `T` up to 4, as the simulation samples.
    fn sampled(z: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
        (0..=80)
            .map(|k| {
                let t = 0.05 * f64::from(k);
                (t, z(t))
            })
            .collect()
    }

    #[test]
    fn the_time_origin_fit_recovers_a_known_delay_and_leaves_no_error() {
        let ahead = laboratory_front_ahead_by(0.25);
        // Ahead by 0.25 in T, the front reads well over the data ...
        assert!(front_error(&ahead, &MARTIN_MOYCE) > 0.05);
        // ... and delayed by the fitted 0.25 it is the data again.
        let (shift, error) = time_origin_fit(&ahead, &MARTIN_MOYCE);
        assert!((shift - 0.25).abs() < 0.006, "fitted delay {shift}");
        assert!(error < 0.002, "error left {error}");
    }

    #[test]
    fn a_front_of_the_wrong_speed_keeps_an_error_that_no_delay_removes() {
        // Ritter's inviscid front is a different course, not a delay.
        let ritter = sampled(|t| 1.0 + 2.0 * t);
        let (_, error) = time_origin_fit(&ritter, &MARTIN_MOYCE);
        assert!(error > 0.1, "error left {error}");
    }
}
