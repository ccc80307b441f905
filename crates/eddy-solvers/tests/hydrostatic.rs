//! A tank at rest settles towards hydrostatic pressure, `∂p/∂y = −ρ0 g`.
//!
//! Measured, not assumed: a 12 × 16 × 12 tank (h = 2 dx, Tait, Harada
//! walls, μ = 20 Pa·s to damp the sloshing) settles for 2 s, then the
//! layer-mean pressure is averaged over 0.5 s (the column keeps ringing in
//! its lowest acoustic mode). The profile is linear in depth, with a slope
//! 12.5 % steeper than `ρ0 g` for Monaghan's pressure force (the spiky
//! gradient on ~30 disordered neighbours underestimates ∇p) and 2.2 times
//! steeper for Müller's `(p_i + p_j)/2ρ_j` form, which estimates half the
//! gradient. The goal is 5 %; the bounds below are what the solver
//! achieves today, so that a regression fails.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_solvers::{
    Backend, BoundaryModel, EquationOfState, FluidParams, PressureForce, Serial, SerialBackend,
    Setup, TimeStep, Walls, boundary,
};
use eddy_spatial::samples;
use glam::Vec3;

/// Seconds to settle, then to average over.
const SETTLE: f64 = 2.0;
const AVERAGE: f64 = 0.5;

/// Settles the tank and returns the least-squares slope of the layer-mean
/// pressure against height (Pa/m), over layers away from floor, walls and
/// surface, with the mean density fluctuation `|ρ/ρ0 − 1|` there.
fn settled_pressure_slope(form: PressureForce) -> (f64, f64) {
    let (dx, g) = (0.02f32, 9.81f32);
    let [nx, ny, nz] = [12usize, 16, 12];
    let depth = ny as f32 * dx;
    let (width, length) = (nx as f32 * dx, nz as f32 * dx);
    let mut fluid = FluidParams::water(dx);
    fluid.eos = EquationOfState::Tait {
        speed_of_sound: 10.0 * (2.0 * g * depth).sqrt(),
        gamma: 7.0,
    };
    fluid.viscosity = 20.0;
    fluid.pressure_force = form;
    let h = fluid.h;
    let mut setup = Setup::new(fluid, samples::lattice_block([nx, ny, nz], dx, Vec3::ZERO));
    setup.walls = Walls {
        planes: boundary::tank(Vec3::ZERO, Vec3::new(width, 2.0 * depth, length)),
        model: BoundaryModel::Harada {
            push_distance: 0.5 * dx,
        },
    };
    setup.time_step = TimeStep::Adaptive {
        cfl: 0.4,
        max_dt: 1e-3,
    };
    let mut sim = SerialBackend::new(setup, Serial).unwrap();
    while sim.time() < SETTLE {
        sim.step().unwrap();
    }
    // The column keeps ringing in its lowest acoustic mode (about 20 Hz,
    // a few cm/s), which tilts any one snapshot's pressure profile by
    // ±ρ a; average layer by layer over the last AVERAGE seconds.
    const LAYERS: usize = 12;
    let mut sums = [(0.0f64, 0.0f64, 0.0f64, 0usize); LAYERS];
    let mut step = 0;
    while sim.time() < SETTLE + AVERAGE {
        sim.step().unwrap();
        step += 1;
        if step % 5 != 0 {
            continue;
        }
        let state = sim.read_state().unwrap();
        for k in 0..state.len() {
            let p = state.positions[k];
            if !(p.x > h && p.x < width - h && p.z > h && p.z < length - h) {
                continue;
            }
            let layer = (p.y / dx) as usize;
            if (2..LAYERS).contains(&layer) {
                let s = &mut sums[layer];
                s.0 += f64::from(p.y);
                s.1 += f64::from(state.pressures[k]);
                s.2 += f64::from(state.densities[k] / 1000.0 - 1.0).abs();
                s.3 += 1;
            }
        }
    }
    let (mut ys, mut ps, mut fluctuation) = (Vec::new(), Vec::new(), 0.0);
    for (y, p, f, n) in sums.iter().filter(|s| s.3 > 0) {
        let n = *n as f64;
        ys.push(y / n);
        ps.push(p / n);
        fluctuation += f / n;
    }
    assert!(ys.len() >= 8, "only {} layers", ys.len());
    let n = ys.len() as f64;
    let (my, mp) = (ys.iter().sum::<f64>() / n, ps.iter().sum::<f64>() / n);
    let cov: f64 = ys.iter().zip(&ps).map(|(y, p)| (y - my) * (p - mp)).sum();
    let var: f64 = ys.iter().map(|y| (y - my) * (y - my)).sum();
    (cov / var, fluctuation / n)
}

#[test]
fn tank_at_rest_settles_towards_hydrostatic_pressure() {
    let hydrostatic = -1000.0 * 9.81;
    let (monaghan, fluctuation) = settled_pressure_slope(PressureForce::Monaghan);
    eprintln!(
        "Monaghan: dp/dy = {monaghan:.0} Pa/m ({:.1} % off ρ0 g), mean |ρ/ρ0 − 1| = {fluctuation:.4}",
        100.0 * (monaghan / hydrostatic - 1.0)
    );
    assert!(
        (monaghan / hydrostatic - 1.0).abs() < 0.3,
        "slope {monaghan} Pa/m"
    );
    assert!(fluctuation < 0.01, "density fluctuation {fluctuation}");

    let (muller, _) = settled_pressure_slope(PressureForce::Muller);
    let ratio = muller / hydrostatic;
    eprintln!("Müller: dp/dy = {muller:.0} Pa/m ({ratio:.2} × ρ0 g)");
    assert!(
        (1.7..2.7).contains(&ratio),
        "Müller's slope is {ratio} × ρ0 g"
    );
}
