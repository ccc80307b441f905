//! A tank at rest settles to hydrostatic pressure, `∂p/∂y = −ρ0 g`.
//!
//! Measured, not assumed: a 12 × 16 × 12 tank (h = 2 dx, Tait, Harada
//! walls, μ = 20 Pa·s to damp the sloshing) settles for 2 s, then the
//! layer-mean pressure is averaged over 1 s (the particles' pressures keep
//! ringing by ±30 % from sample to sample at the floor, at velocities of
//! mm/s: a half-second average moved a layer's mean by a few tenths of a
//! percent). The profile is linear in depth.
//!
//! The default model (cubic spline density and gradient, Monaghan's force,
//! the continuity density), wall-pressure walls: slope 0.7 % steeper than
//! `ρ0 g`, every layer from two spacings up to four below the surface
//! within 4.3 % of `ρ0 g (H − y)` (with the summed density: 2.1 %, 2.2
//! %). `tank-at-rest`'s (the default model with mirror walls whose images
//! carry hydrostatic pressure): slope 1.5 % shallower (the cubic spline's
//! gradient sum reads a linear field 2 % steep, so the settled gradient is
//! that much shallower), every layer below the top one within 1.6 %.
//!
//! The paper's kernels (poly6 density, spiky gradient) with Harada's
//! push-back walls: 12.2 % steeper with plain Monaghan (the spiky gradient
//! on ~30 settled neighbours underestimates ∇p: by 5.3 % on a perfect
//! lattice, more off it); with the renormalised form 8.3 % (2.6 % before
//! Monaghan's sum was reordered; re-sorting every 5, 20 or 40 steps
//! instead of 10, which changes only the order of the sums, gave 5.1 %,
//! 2.4 % and 8.6 %: round-off decides how the particles pack, and the
//! scalar renormalisation corrects the gradient's magnitude, not its
//! dependence on the neighbour arrangement); 2.2 times steeper with
//! Müller's `(p_i + p_j)/2ρ_j` form, which estimates half the gradient.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_solvers::{
    Backend, BoundaryModel, DensityForm, EquationOfState, FluidParams, ModelPreset, Particles,
    PressureForce, Serial, SerialBackend, Setup, TimeStep, Walls,
};
use eddy_spatial::samples;
use glam::Vec3;

/// Seconds to settle, then to average over.
const SETTLE: f64 = 2.0;
const AVERAGE: f64 = 1.0;

/// What a settled tank shows, over the layers away from floor, walls and
/// surface.
struct Settled {
    /// Least-squares slope of layer-mean pressure against height, Pa/m.
    slope: f64,
    /// Mean density fluctuation `|ρ/ρ0 − 1|`.
    fluctuation: f64,
    /// Largest `|p − ρ0 g (H − y)| / ρ0 g (H − y)` over the layers, with
    /// `H` the free surface (the top particles' mean height + dx/2).
    worst_layer: f64,
    /// The same for the particle layer on the floor (`y < dx`), which
    /// the layers above leave out.
    floor: f64,
    /// The worst of every layer below the top one, floor and the
    /// shallowest included.
    every_layer: f64,
}

/// Harada's walls as published and `preset`'s kernels with pressure `form`.
fn paper_walls(preset: ModelPreset, form: PressureForce) -> impl FnOnce(&mut Setup) {
    move |s| {
        s.model = preset.model();
        s.model.pressure_force = form;
        s.walls.model = BoundaryModel::Harada {
            push_distance: 0.5 * s.spacing,
        };
    }
}

/// Settles the tank and measures its pressure profile.
fn settled_pressure_slope(configure: impl FnOnce(&mut Setup)) -> Settled {
    let (dx, g) = (0.02f32, 9.81f32);
    let [nx, ny, nz] = [12usize, 16, 12];
    let depth = ny as f32 * dx;
    let (width, length) = (nx as f32 * dx, nz as f32 * dx);
    let mut fluid = FluidParams::water();
    fluid.eos = EquationOfState::Tait {
        speed_of_sound: 10.0 * (2.0 * g * depth).sqrt(),
        gamma: 7.0,
    };
    fluid.viscosity = 20.0;
    let h = 2.0 * dx;
    let mut setup = Setup::new(fluid, dx);
    let particles = Particles::at_rest(samples::lattice_block([nx, ny, nz], dx, Vec3::ZERO));
    setup.walls = Walls::new(
        eddy_solvers::Plane::tank(Vec3::ZERO, Vec3::new(width, 2.0 * depth, length)),
        BoundaryModel::Harada {
            push_distance: 0.5 * dx,
        },
    );
    setup.time_step = TimeStep::Adaptive {
        cfl: 0.4,
        max_dt: 1e-3,
    };
    configure(&mut setup);
    let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
    while sim.time() < SETTLE {
        sim.step().unwrap();
    }
    // The column keeps ringing in its lowest acoustic mode (about 20 Hz,
    // a few cm/s), which tilts any one snapshot's pressure profile by
    // ±ρ a; average layer by layer over the last AVERAGE seconds.
    // Layers from two spacings up to this are fitted; all are measured.
    const LAYERS: usize = 12;
    let mut sums = vec![(0.0f64, 0.0f64, 0.0f64, 0usize); ny];
    let mut step = 0;
    let (mut top, mut samples) = (0.0f64, 0usize);
    while sim.time() < SETTLE + AVERAGE {
        sim.step().unwrap();
        step += 1;
        if step % 5 != 0 {
            continue;
        }
        let state = sim.read_state().unwrap();
        // The surface: the mean height of the top particle layer (the
        // highest nx·nz particles), plus half a spacing below. (The highest
        // 10 % mixed in most of the second layer, 0.3 dx lower: that put H
        // 6 mm low and every layer's expected pressure 60 Pa low.)
        let mut heights: Vec<f32> = state.positions.iter().map(|p| p.y).collect();
        heights.sort_by(f32::total_cmp);
        let highest = &heights[heights.len() - nx * nz..];
        top += highest.iter().map(|&y| f64::from(y)).sum::<f64>() / highest.len() as f64;
        samples += 1;
        for k in 0..state.len() {
            let p = state.positions[k];
            if !(p.x > h && p.x < width - h && p.z > h && p.z < length - h) {
                continue;
            }
            let layer = (p.y / dx) as usize;
            if let Some(s) = sums.get_mut(layer) {
                s.0 += f64::from(p.y);
                s.1 += f64::from(state.pressures[k]);
                s.2 += f64::from(state.densities[k] / 1000.0 - 1.0).abs();
                s.3 += 1;
            }
        }
    }
    // The floor layer apart: the fit and the worst layer are over the
    // layers from two spacings up.
    let (floor_y, floor_p) = (sums[0].0 / sums[0].3 as f64, sums[0].1 / sums[0].3 as f64);
    let (mut ys, mut ps, mut fluctuation) = (Vec::new(), Vec::new(), 0.0);
    for (y, p, f, n) in sums[2..LAYERS].iter().filter(|s| s.3 > 0) {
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
    let surface = top / samples as f64 + 0.5 * f64::from(dx);
    let rho_g = 1000.0 * f64::from(g);
    let worst_layer = ys
        .iter()
        .zip(&ps)
        .map(|(y, p)| {
            let expected = rho_g * (surface - y);
            (p - expected).abs() / expected
        })
        .fold(0.0, f64::max);
    let floor = (floor_p - rho_g * (surface - floor_y)).abs() / (rho_g * (surface - floor_y));
    let every_layer = sums
        .iter()
        .filter(|s| s.3 > 0)
        .map(|s| (s.0 / s.3 as f64, s.1 / s.3 as f64))
        .filter(|(y, _)| surface - y > f64::from(dx))
        .map(|(y, p)| {
            let expected = rho_g * (surface - y);
            eprintln!(
                "  layer at {:.2} dx: {p:.0} Pa, ρ0 g (H − y) = {expected:.0} Pa",
                y / f64::from(dx)
            );
            (p - expected).abs() / expected
        })
        .fold(0.0, f64::max);
    eprintln!(
        "floor layer at y = {:.2} dx: p = {floor_p:.0} Pa, {:.1} % off ρ0 g (H − y)",
        floor_y / f64::from(dx),
        100.0 * floor
    );
    Settled {
        slope: cov / var,
        fluctuation: fluctuation / n,
        worst_layer,
        floor,
        every_layer,
    }
}

#[test]
fn tank_at_rest_settles_towards_hydrostatic_pressure() {
    let hydrostatic = -1000.0 * 9.81;
    let Settled {
        slope: monaghan,
        fluctuation,
        ..
    } = settled_pressure_slope(paper_walls(
        ModelPreset::Muller2003,
        PressureForce::Monaghan,
    ));
    eprintln!(
        "Monaghan: dp/dy = {monaghan:.0} Pa/m ({:.1} % off ρ0 g), mean |ρ/ρ0 − 1| = {fluctuation:.4}",
        100.0 * (monaghan / hydrostatic - 1.0)
    );
    // What plain Monaghan achieves (a regression bound, not a goal).
    assert!(
        (monaghan / hydrostatic - 1.0).abs() < 0.2,
        "slope {monaghan} Pa/m"
    );

    let Settled {
        slope: renormalised,
        fluctuation,
        worst_layer,
        ..
    } = settled_pressure_slope(paper_walls(
        ModelPreset::Muller2003,
        PressureForce::MonaghanRenormalised,
    ));
    let off = renormalised / hydrostatic - 1.0;
    eprintln!(
        "renormalised: dp/dy = {renormalised:.0} Pa/m ({:.1} % off ρ0 g), mean |ρ/ρ0 − 1| = {fluctuation:.4}, \
         worst layer {:.1} % off ρ0 g (H − y)",
        100.0 * off,
        100.0 * worst_layer
    );
    // Measured 2.4–8.6 % as round-off changes the packing (see above): a
    // regression bound for a configuration that is no longer the default.
    assert!(
        off.abs() < 0.10,
        "slope {renormalised} Pa/m, {:.1} % off",
        100.0 * off
    );
    // Layer by layer the shallowest layers are off most (the SPH free
    // surface is diffuse, so H is uncertain by a fraction of dx): measured
    // 10.6 %; a regression bound.
    assert!(worst_layer < 0.15, "worst layer {worst_layer}");
    assert!(fluctuation < 0.01, "density fluctuation {fluctuation}");

    let muller =
        settled_pressure_slope(paper_walls(ModelPreset::Muller2003, PressureForce::Muller)).slope;
    let ratio = muller / hydrostatic;
    eprintln!("Müller: dp/dy = {muller:.0} Pa/m ({ratio:.2} × ρ0 g)");
    assert!(
        (1.7..2.7).contains(&ratio),
        "Müller's slope is {ratio} × ρ0 g"
    );
}

/// The default model (the consistent preset: cubic spline density and
/// gradient, Monaghan's force, the continuity density) with wall-pressure
/// walls. Measured: slope 0.7 % steeper than `ρ0 g`, worst layer from two
/// spacings up 4.3 % off `ρ0 g (H − y)`, mean `|ρ/ρ0 − 1|` 0.0026 (with
/// the summed density: 2.1 %, 2.2 %, 0.0027). The floor layer is the
/// defect: the wall density stays put while the fluid moves, so its
/// gradient carries only the particle's own pressure (half what the
/// missing fluid's would), and the layer sinks to 0.23 spacings off the
/// floor, where it reads 74 % above `ρ0 g (H − y)` (78 % summed). Mirror
/// walls (below) fix it. Regression bounds, and the defect recorded.
#[test]
fn default_model_settles_towards_hydrostatic_pressure() {
    let hydrostatic = -1000.0 * 9.81;
    let s = settled_pressure_slope(|s| {
        s.walls.model = BoundaryModel::WallPressure { restitution: 0.0 };
    });
    let off = s.slope / hydrostatic - 1.0;
    eprintln!(
        "default: dp/dy = {:.0} Pa/m ({:.1} % off ρ0 g), mean |ρ/ρ0 − 1| = {:.4}, worst layer {:.1} %",
        s.slope,
        100.0 * off,
        s.fluctuation,
        100.0 * s.worst_layer
    );
    assert!(off.abs() < 0.05, "slope {:.1} % off", 100.0 * off);
    assert!(s.worst_layer < 0.06, "worst layer {}", s.worst_layer);
    assert!(
        s.fluctuation < 0.01,
        "density fluctuation {}",
        s.fluctuation
    );
    // Recorded: if this fails, the floor layer got better; say so above.
    assert!(s.floor > 0.3, "floor layer {}", s.floor);
}

/// `tank-at-rest`, and the goal: every layer below the top one
/// within 2 % of `ρ0 g (H − y)`, with the default preset. Its continuity
/// density ([`DensityForm::Continuity`]) starts the top layer at rest
/// density; the walls are mirror walls, whose images move with the fluid,
/// so the floor layer rests half a spacing up, and carry its pressure
/// continued by hydrostatics past the wall (Adami et al. 2012). Measured:
/// every layer below the top within 1.6 % (floor 1.5 %), slope 1.5 %
/// shallower than `ρ0 g`, mean `|ρ/ρ0 − 1|` 0.0027.
///
/// Each of the two is needed. A layer's pair forces reach only the layers
/// next to it (the support is two spacings), so a layer's balance fixes
/// the difference of the pressures above and below it, and the odd and
/// even layers form two chains, each anchored at the surface and at the
/// floor. With the summed density the top layer reads 15 % short, its
/// pressure clamped to zero, so it carries none of its weight: the two
/// chains settle half a layer's weight apart, worst layer 10.8 %. With the
/// continuity density but plain mirror images (the floor layer's image at
/// the floor layer's own pressure, where hydrostatics has it a layer's
/// weight higher) the floor anchors them apart instead: worst layer 3.7 %,
/// the odd layers low.
#[test]
fn tank_at_rest_holds_every_layer_near_hydrostatic_pressure() {
    let hydrostatic = -1000.0 * 9.81;
    let s = settled_pressure_slope(|s| {
        s.walls.model = BoundaryModel::Mirror { restitution: 0.0 };
        assert_eq!(s.model.density_form, DensityForm::Continuity);
    });
    let off = s.slope / hydrostatic - 1.0;
    eprintln!(
        "mirror: dp/dy = {:.0} Pa/m ({:.1} % off ρ0 g), mean |ρ/ρ0 − 1| = {:.4}, worst layer {:.1} %, floor {:.1} %, every layer below the top within {:.1} %",
        s.slope,
        100.0 * off,
        s.fluctuation,
        100.0 * s.worst_layer,
        100.0 * s.floor,
        100.0 * s.every_layer
    );
    assert!(s.floor < 0.02, "floor layer {:.1} % off", 100.0 * s.floor);
    assert!(off.abs() < 0.02, "slope {:.1} % off", 100.0 * off);
    assert!(
        s.every_layer < 0.02,
        "a layer below the top {:.1} % off",
        100.0 * s.every_layer
    );
    assert!(
        s.fluctuation < 0.01,
        "density fluctuation {}",
        s.fluctuation
    );
}
