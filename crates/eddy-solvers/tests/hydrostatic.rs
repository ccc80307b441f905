//! A tank at rest settles towards hydrostatic pressure, `∂p/∂y = −ρ0 g`.
//!
//! Measured, not assumed: after 2.5 s of a 12 × 16 × 12 tank (h = 2 dx,
//! Tait, Harada walls, μ = 20 Pa·s to damp the sloshing), the layer-mean
//! pressure is linear in depth, with a slope about 20 % steeper than `ρ0 g` for
//! Monaghan's pressure force (the spiky gradient on ~30 disordered
//! neighbours underestimates ∇p) and about 2.1 times steeper for Müller's
//! `(p_i + p_j)/2ρ_j` form, which estimates half the gradient. The issue's
//! goal is 5 %; the bounds below are what the solver achieves today, so
//! that a regression fails.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_solvers::{
    Backend, BoundaryModel, EquationOfState, FluidParams, PressureForce, Serial, SerialBackend,
    Setup, TimeStep, Walls, boundary,
};
use eddy_spatial::samples;
use glam::Vec3;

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
    while sim.time() < 2.5 {
        sim.step().unwrap();
    }
    let state = sim.read_state().unwrap();
    let (mut ys, mut ps, mut fluctuation) = (Vec::new(), Vec::new(), 0.0);
    for layer in 2..12 {
        let (lo, hi) = (layer as f32 * dx, (layer + 1) as f32 * dx);
        let members: Vec<usize> = (0..state.len())
            .filter(|&k| {
                let p = state.positions[k];
                p.y >= lo && p.y < hi && p.x > h && p.x < width - h && p.z > h && p.z < length - h
            })
            .collect();
        if members.is_empty() {
            continue;
        }
        let n = members.len() as f64;
        ys.push(
            members
                .iter()
                .map(|&k| f64::from(state.positions[k].y))
                .sum::<f64>()
                / n,
        );
        ps.push(
            members
                .iter()
                .map(|&k| f64::from(state.pressures[k]))
                .sum::<f64>()
                / n,
        );
        fluctuation += members
            .iter()
            .map(|&k| f64::from(state.densities[k] / 1000.0 - 1.0).abs())
            .sum::<f64>()
            / n;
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
