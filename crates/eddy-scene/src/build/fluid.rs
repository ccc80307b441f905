//! `[fluid]` and `[[fluids]]`: each fluid's parameters, on the solver's
//! defaults and checks, and the particles of its blocks and spheres.

use super::*;

/// Lattice points of spacing `dx`, cell-centred from `min`, inside `[min, max]`.
pub(super) fn fill_block(block: &RawBlock, dx: f32) -> Vec<Vec3> {
    let (min, max) = (vec3(block.min), vec3(block.max));
    let counts = ((max - min) / dx).floor().max(Vec3::ZERO);
    eddy_spatial::samples::lattice_block(
        [counts.x as usize, counts.y as usize, counts.z as usize],
        dx,
        min,
    )
}

/// Lattice points of spacing `dx` inside the sphere.
pub(super) fn fill_sphere(sphere: &RawSphere, dx: f32) -> Vec<Vec3> {
    let c = vec3(sphere.centre);
    let r = sphere.radius;
    let corner = c - Vec3::splat(r);
    let n = (2.0 * r / dx).floor() as usize;
    eddy_spatial::samples::lattice_block([n, n, n], dx, corner)
        .into_iter()
        .filter(|p| p.distance_squared(c) <= r * r)
        .collect()
}

/// The simulation's resolution from a fluid's table: `spacing`, and `h`
/// (default twice the spacing), checked by the solver.
pub(super) fn resolution_of(ctx: &Ctx<'_>, f: &RawFluid) -> Result<(f32, f32), SceneError> {
    let spacing = *f.spacing.get_ref();
    let h = f.h.as_ref().map_or(2.0 * spacing, |h| *h.get_ref());
    let h_span = f.h.as_ref().map_or(f.spacing.span(), Spanned::span);
    eddy_solvers::Setup::check_resolution(h, spacing).map_err(|e| {
        ctx.solver_error(
            &e,
            &[
                ("spacing", Some(f.spacing.span())),
                ("h", Some(h_span.clone())),
                ("h / spacing", Some(h_span.clone())),
            ],
            f.spacing.span(),
        )
    })?;
    Ok((h, spacing))
}

/// A fluid's material from its table, on the solver's defaults
/// ([`FluidParams::water`]) and checks.
pub(super) fn fluid_params(
    ctx: &Ctx<'_>,
    f: &RawFluid,
    table: Range<usize>,
) -> Result<FluidParams, SceneError> {
    let mut fluid = FluidParams::water();
    let set = |key: &Option<Spanned<f32>>, value: &mut f32| {
        if let Some(v) = key {
            *value = *v.get_ref();
        }
    };
    set(&f.rest_density, &mut fluid.rest_density);
    set(&f.viscosity, &mut fluid.viscosity);
    set(&f.surface_tension, &mut fluid.surface_tension);
    set(&f.surface_threshold, &mut fluid.surface_threshold);
    set(&f.background_pressure, &mut fluid.background_pressure);
    if let Some(e) = &f.eos {
        fluid.eos = match *e.get_ref() {
            RawEos::Linear { stiffness } => EquationOfState::Linear { stiffness },
            RawEos::Tait {
                speed_of_sound,
                gamma,
            } => EquationOfState::Tait {
                speed_of_sound,
                gamma: gamma.unwrap_or(7.0),
            },
        };
    }
    if let Some(c) = f.clamp_negative_pressure {
        fluid.clamp_negative_pressure = c;
    }
    let span = |key: &Option<Spanned<f32>>| key.as_ref().map(Spanned::span);
    let eos = f.eos.as_ref().map(Spanned::span);
    fluid.validate().map_err(|e| {
        ctx.solver_error(
            &e,
            &[
                ("rest_density", span(&f.rest_density)),
                ("viscosity", span(&f.viscosity)),
                ("surface_tension", span(&f.surface_tension)),
                ("surface_threshold", span(&f.surface_threshold)),
                ("background_pressure", span(&f.background_pressure)),
                ("stiffness", eos.clone()),
                ("speed_of_sound", eos.clone()),
                ("gamma", eos.clone()),
            ],
            table.clone(),
        )
    })?;
    Ok(fluid)
}

/// Fills a fluid's blocks and spheres with particles.
pub(super) fn fill(
    ctx: &Ctx<'_>,
    f: &RawFluid,
    spacing: f32,
    inside: &dyn Fn(Vec3, Vec3) -> bool,
    positions: &mut Vec<Vec3>,
    velocities: &mut Vec<Vec3>,
) -> Result<(), SceneError> {
    for block in &f.blocks {
        let b = block.get_ref();
        let (lo, hi) = (vec3(b.min), vec3(b.max));
        if !(lo.is_finite() && hi.is_finite() && vec3(b.velocity).is_finite()) {
            return Err(ctx.error(
                block.span(),
                "a block's min, max and velocity must be finite numbers",
            ));
        }
        if !lo.cmplt(hi).all() {
            return Err(ctx.error(
                block.span(),
                format!("the block's min {lo} must be below its max {hi} on every axis"),
            ));
        }
        if !inside(lo, hi) {
            return Err(ctx.error(
                block.span(),
                format!("the block [{lo}, {hi}] is not inside the tank"),
            ));
        }
        if (hi - lo).min_element() < spacing {
            return Err(ctx.error(
                block.span(),
                format!("the block is thinner than one spacing ({spacing}) on some axis: it would hold no particles"),
            ));
        }
        let count = ((hi - lo) / spacing).floor().as_dvec3();
        let need = count.x * count.y * count.z;
        if need > MAX_PARTICLES as f64 {
            return Err(ctx.error(block.span(), format!("the block would hold {need:.3e} particles, more than a scene may make ({MAX_PARTICLES}); is the spacing too small?")));
        }
        let filled = fill_block(b, spacing);
        velocities.extend(std::iter::repeat_n(vec3(b.velocity), filled.len()));
        positions.extend(filled);
    }
    for sphere in &f.spheres {
        let s = sphere.get_ref();
        let c = vec3(s.centre);
        if !(c.is_finite()
            && s.radius.is_finite()
            && s.radius > 0.0
            && vec3(s.velocity).is_finite())
        {
            return Err(ctx.error(
                sphere.span(),
                "a sphere needs a finite centre and velocity and a radius greater than zero",
            ));
        }
        if s.radius < spacing {
            return Err(ctx.error(sphere.span(), format!("the sphere's radius {} is below the spacing {spacing}: it would hold no particles", s.radius)));
        }
        // The sphere's volume in lattice cells.
        let need =
            4.0 / 3.0 * std::f64::consts::PI * (f64::from(s.radius) / f64::from(spacing)).powi(3);
        if need > MAX_PARTICLES as f64 {
            return Err(ctx.error(sphere.span(), format!("the sphere would hold about {need:.3e} particles, more than a scene may make ({MAX_PARTICLES}); is the spacing too small?")));
        }
        if !inside(c - Vec3::splat(s.radius), c + Vec3::splat(s.radius)) {
            return Err(ctx.error(sphere.span(), "the sphere is not inside the tank"));
        }
        let filled = fill_sphere(s, spacing);
        velocities.extend(std::iter::repeat_n(vec3(s.velocity), filled.len()));
        positions.extend(filled);
    }
    Ok(())
}
