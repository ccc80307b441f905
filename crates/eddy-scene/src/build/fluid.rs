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

/// A filled region, for the overlap check: a box or a ball, and where the
/// scene file gives it.
#[derive(Debug, Clone)]
pub(super) struct Region {
    shape: Shape,
    span: std::ops::Range<usize>,
}

#[derive(Debug, Clone, Copy)]
enum Shape {
    Block { lo: Vec3, hi: Vec3 },
    Sphere { centre: Vec3, radius: f32 },
}

impl Shape {
    /// Whether the two regions share more than a sliver (half a spacing
    /// deep), where their particles would sit on top of each other;
    /// blocks that only touch are fine.
    fn overlaps(&self, other: &Shape, spacing: f32) -> bool {
        let depth = 0.5 * spacing;
        match (*self, *other) {
            (Shape::Block { lo: a0, hi: a1 }, Shape::Block { lo: b0, hi: b1 }) => {
                (a1.min(b1) - a0.max(b0)).min_element() > depth
            }
            (
                Shape::Sphere {
                    centre: c,
                    radius: r,
                },
                Shape::Block { lo, hi },
            )
            | (
                Shape::Block { lo, hi },
                Shape::Sphere {
                    centre: c,
                    radius: r,
                },
            ) => c.clamp(lo, hi).distance(c) < r - depth && (hi - lo).min_element() > depth,
            (
                Shape::Sphere {
                    centre: a,
                    radius: ra,
                },
                Shape::Sphere {
                    centre: b,
                    radius: rb,
                },
            ) => a.distance(b) < ra + rb - depth,
        }
    }

    /// The largest coordinate magnitude it reaches.
    fn reach(&self) -> f32 {
        match *self {
            Shape::Block { lo, hi } => lo.abs().max(hi.abs()).max_element(),
            Shape::Sphere { centre, radius } => centre.abs().max_element() + radius,
        }
    }
}

/// Refuses `shape` where it overlaps a region filled before, or lies so
/// far from the origin that f32 positions cannot resolve the spacing.
fn admit(
    ctx: &Ctx<'_>,
    filled: &mut Vec<Region>,
    shape: Shape,
    span: std::ops::Range<usize>,
    spacing: f32,
) -> Result<(), SceneError> {
    let what = match shape {
        Shape::Block { .. } => "block",
        Shape::Sphere { .. } => "sphere",
    };
    if let Some(earlier) = filled.iter().find(|r| r.shape.overlaps(&shape, spacing)) {
        let line = ctx.source[..earlier.span.start.min(ctx.source.len())]
            .matches('\n')
            .count()
            + 1;
        return Err(ctx.error(
            span,
            format!(
                "the {what} overlaps the region filled on line {line}: their particles would sit on top of each other (twice the density); move one, or make them only touch"
            ),
        ));
    }
    // The solver's rule (Setup::farthest_position), here at the region.
    let reach = shape.reach();
    let limit = Setup::farthest_position(spacing);
    if reach > limit {
        return Err(ctx.error(
            span,
            format!(
                "the {what} reaches {reach} m from the origin, where f32 positions are only good to {:.2e} m, more than 1/100 of the spacing {spacing} (at most {limit:.0} m): move the scene near the origin",
                reach * f32::EPSILON
            ),
        ));
    }
    filled.push(Region { shape, span });
    Ok(())
}

/// The particles every block and sphere of `fluids` would hold, counted
/// before any is filled, so that a scene past [`MAX_PARTICLES`] is refused
/// without allocating them: the first region at which the running total
/// passes the limit, with the total so far.
pub(super) fn over_budget<'a>(
    fluids: impl IntoIterator<Item = &'a RawFluid>,
    spacing: f32,
) -> Option<(std::ops::Range<usize>, f64)> {
    let mut total = 0.0;
    for f in fluids {
        let blocks = f.blocks.iter().map(|b| {
            let (lo, hi) = (vec3(b.get_ref().min), vec3(b.get_ref().max));
            let count = ((hi - lo) / spacing).floor().max(Vec3::ZERO).as_dvec3();
            (b.span(), count.x * count.y * count.z)
        });
        let spheres = f.spheres.iter().map(|s| {
            let r = f64::from(s.get_ref().radius) / f64::from(spacing);
            (
                s.span(),
                4.0 / 3.0 * std::f64::consts::PI * r.max(0.0).powi(3),
            )
        });
        for (span, need) in blocks.chain(spheres) {
            // NaN counts (non-finite corners) are refused by `fill`.
            total += if need.is_finite() { need } else { 0.0 };
            if total > MAX_PARTICLES as f64 {
                return Some((span, total));
            }
        }
    }
    None
}

/// Fills a fluid's blocks and spheres with particles of fluid `phase`,
/// appended to `particles` (`filled`: the regions filled so far, of every
/// fluid; [`over_budget`] has bounded their count).
pub(super) fn fill(
    ctx: &Ctx<'_>,
    (f, phase): (&RawFluid, u8),
    spacing: f32,
    inside: &dyn Fn(Vec3, Vec3) -> bool,
    filled: &mut Vec<Region>,
    particles: &mut Particles,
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
        admit(ctx, filled, Shape::Block { lo, hi }, block.span(), spacing)?;
        let filled = fill_block(b, spacing);
        for x in filled {
            particles.push(x, vec3(b.velocity), phase);
        }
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
        if !inside(c - Vec3::splat(s.radius), c + Vec3::splat(s.radius)) {
            return Err(ctx.error(sphere.span(), "the sphere is not inside the tank"));
        }
        admit(
            ctx,
            filled,
            Shape::Sphere {
                centre: c,
                radius: s.radius,
            },
            sphere.span(),
            spacing,
        )?;
        let filled = fill_sphere(s, spacing);
        for x in filled {
            particles.push(x, vec3(s.velocity), phase);
        }
    }
    Ok(())
}
