//! The other tables, one function each: the model keys of `[simulation]`,
//! `[[emitters]]`, `[tank]` and `[[walls]]`, `[[fields]]`, `[output]`.

use super::*;

/// `[simulation]`'s model keys: the preset, and the kernels, pressure
/// force, viscous form and density form it sets unless `density_kernel`,
/// `gradient_kernel`, `pressure_force`, `viscous_form` or `density_form`
/// override them.
pub(super) fn model_of(ctx: &Ctx<'_>, sim: &RawSimulation) -> Result<Model, SceneError> {
    let preset = match &sim.model {
        Some(v) => ctx.choice("model preset", v, &ModelPreset::ALL.map(|p| (p.name(), p)))?,
        None => ModelPreset::default(),
    };
    let kernel = |v: &Option<Spanned<String>>, what: &str, default: KernelKind| match v {
        Some(v) => ctx.choice(what, v, &KernelKind::ALL.map(|k| (k.name(), k))),
        None => Ok(default),
    };
    let model = Model {
        density_kernel: kernel(
            &sim.density_kernel,
            "density kernel",
            preset.model().density_kernel,
        )?,
        gradient_kernel: kernel(
            &sim.gradient_kernel,
            "gradient kernel",
            preset.model().gradient_kernel,
        )?,
        pressure_force: match &sim.pressure_force {
            Some(v) => ctx.choice(
                "pressure force",
                v,
                &PressureForce::ALL.map(|f| (f.name(), f)),
            )?,
            None => preset.model().pressure_force,
        },
        viscous_form: match &sim.viscous_form {
            Some(v) => ctx.choice("viscous form", v, &ViscousForm::ALL.map(|f| (f.name(), f)))?,
            None => preset.model().viscous_form,
        },
        density_form: match &sim.density_form {
            Some(v) => ctx.choice("density form", v, &DensityForm::ALL.map(|f| (f.name(), f)))?,
            None => preset.model().density_form,
        },
    };
    Ok(model)
}

/// `[[emitters]]`, each inside the tank and pointing into it, its fluid by
/// name (`names`: the fluids' names, fluid 0 first).
pub(super) fn emitters_of(
    ctx: &Ctx<'_>,
    raw_emitters: &[Spanned<RawEmitter>],
    names: &[Option<String>],
    spacing: f32,
    inside: &dyn Fn(Vec3, Vec3) -> bool,
) -> Result<Vec<eddy_solvers::Emitter>, SceneError> {
    let mut emitters = Vec::new();
    for emitter in raw_emitters {
        let e = emitter.get_ref();
        let (position, direction) = (vec3(e.position), vec3(e.direction));
        let bad = |message: String| Err(ctx.error(emitter.span(), message));
        if !(position.is_finite() && direction.is_finite()) {
            return bad(format!(
                "the emitter's position {position} and direction {direction} must be finite"
            ));
        }
        if direction.length() <= 1e-6 {
            return bad("the emitter's direction must not be zero".into());
        }
        if !(e.speed.is_finite() && e.speed > 0.0) {
            return bad(format!(
                "the emitter's speed {} must be above zero",
                e.speed
            ));
        }
        if !(e.radius.is_finite() && e.radius >= 0.5 * spacing) {
            return bad(format!(
                "the emitter's radius {} must be at least half the spacing ({}), or it emits nothing",
                e.radius,
                0.5 * spacing
            ));
        }
        if let Some(start) = e.start.filter(|s| !(s.is_finite() && *s >= 0.0)) {
            return bad(format!(
                "the emitter's start {start} must be zero or more (seconds)"
            ));
        }
        if let Some(d) = e.duration.filter(|d| d.is_nan() || *d <= 0.0) {
            return bad(format!(
                "the emitter's duration {d} must be above zero (seconds)"
            ));
        }
        let phase = match &e.fluid {
            None => 0,
            Some(name) => match names
                .iter()
                .position(|n| n.as_deref() == Some(name.get_ref().as_str()))
            {
                Some(k) => k as u8,
                None => {
                    let known: Vec<&str> = names.iter().flatten().map(String::as_str).collect();
                    let options = if known.is_empty() {
                        "no fluid has a name: give [fluid] or a [[fluids]] entry `name = \"...\"`"
                            .to_owned()
                    } else {
                        format!("the fluids are named: {}", known.join(", "))
                    };
                    return Err(ctx.error(
                        name.span(),
                        format!("no fluid named `{}`; {options}", name.get_ref()),
                    ));
                }
            },
        };
        let direction = direction.normalize();
        // The jet must start inside the tank and point into it.
        let ahead = position + direction * (2.0 * spacing);
        if !inside(position, position) || !inside(ahead, ahead) {
            return Err(ctx.error(
                emitter.span(),
                "the emitter is outside the tank or points out of it",
            ));
        }
        // Its disc, of the radius across the direction, inside the tank too.
        let extent = e.radius
            * (Vec3::ONE - direction * direction)
                .max(Vec3::ZERO)
                .powf(0.5);
        if !inside(position - extent, position + extent) {
            return Err(ctx.error(
                emitter.span(),
                format!(
                    "the emitter's disc (radius {}) reaches out of the tank",
                    e.radius
                ),
            ));
        }
        emitters.push(eddy_solvers::Emitter {
            position,
            direction,
            speed: e.speed,
            radius: e.radius,
            start: e.start.unwrap_or(0.0),
            duration: e.duration.unwrap_or(f32::INFINITY),
            phase,
        });
    }
    Ok(emitters)
}

/// `[tank]`'s six walls and `[[walls]]`, with their model, and where the
/// first no-slip wall was asked for.
pub(super) fn walls_of(
    ctx: &Ctx<'_>,
    tank: Option<&(Vec3, Vec3, &Spanned<RawTank>)>,
    raw_walls: &[Spanned<RawWall>],
    spacing: f32,
) -> Result<(Walls, Option<Range<usize>>), SceneError> {
    let mut planes = Vec::new();
    let mut wall_model = BoundaryModel::WallPressure { restitution: 0.0 };
    // Where the first no-slip wall was asked for (they need a viscosity).
    let mut no_slip_span = None;
    let axes = periodic_of(ctx, tank)?.map_or([false; 3], |b| b.axes());
    if let Some((min, max, t)) = tank {
        let t = t.get_ref();
        // A periodic axis has no walls: its faces are identified.
        planes.extend(
            eddy_solvers::Plane::tank(*min, *max)
                .into_iter()
                .filter(|p| (0..3).all(|a| !(axes[a] && p.normal[a] != 0.0)))
                .map(|p| p.with_no_slip(no_slip(&t.no_slip))),
        );
        let restitution = t.restitution.as_ref().map_or(0.0, |r| *r.get_ref());
        wall_model = BoundaryModel::WallPressure { restitution };
        if let Some(n) = t.no_slip.as_ref().filter(|n| *n.get_ref()) {
            no_slip_span.get_or_insert(n.span());
        }
        if let Some(b) = &t.boundary {
            let models = [
                BoundaryModel::WallPressure { restitution },
                BoundaryModel::Harada {
                    push_distance: 0.5 * spacing,
                },
                BoundaryModel::Muller { restitution },
                BoundaryModel::Mirror { restitution },
            ];
            wall_model = ctx.choice("boundary model", b, &models.map(|m| (m.name(), m)))?;
        }
    }
    for wall in raw_walls {
        let w = wall.get_ref();
        let (point, normal) = (vec3(w.point), vec3(w.normal));
        if !(point.is_finite() && normal.is_finite() && normal.length() > 1e-6) {
            return Err(ctx.error(
                wall.span(),
                "a wall needs a finite point and a non-zero normal",
            ));
        }
        if (0..3).any(|a| axes[a] && normal[a] != 0.0) {
            return Err(ctx.error(
                wall.span(),
                format!(
                    "this wall's normal {normal} has a component along a periodic axis of the tank, which has no ends to wall off"
                ),
            ));
        }
        planes.push(Plane::new(point, normal).with_no_slip(no_slip(&w.no_slip)));
        if let Some(n) = w.no_slip.as_ref().filter(|n| *n.get_ref()) {
            no_slip_span.get_or_insert(n.span());
        }
    }
    Ok((Walls::new(planes, wall_model), no_slip_span))
}

/// The tank's `periodic = ["x", "z"]`: its box, periodic along those axes.
pub(super) fn periodic_of(
    ctx: &Ctx<'_>,
    tank: Option<&(Vec3, Vec3, &Spanned<RawTank>)>,
) -> Result<Option<PeriodicBox>, SceneError> {
    let Some((min, max, t)) = tank else {
        return Ok(None);
    };
    let Some(list) = &t.get_ref().periodic else {
        return Ok(None);
    };
    let mut axes = [false; 3];
    for name in list.get_ref() {
        let a = match name.as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            other => {
                return Err(ctx.error(
                    list.span(),
                    format!(
                        "unknown periodic axis `{other}`; expected a list of \"x\", \"y\" and \"z\""
                    ),
                ));
            }
        };
        if axes[a] {
            return Err(ctx.error(list.span(), format!("axis `{name}` is listed twice")));
        }
        axes[a] = true;
    }
    PeriodicBox::new(*min, *max, axes).map(Some).map_err(|e| {
        ctx.error(
            list.span(),
            format!("{e}; list at least one of \"x\", \"y\", \"z\""),
        )
    })
}

/// `[[fields]]`.
pub(super) fn fields_of(
    ctx: &Ctx<'_>,
    raw_fields: &[Spanned<RawField>],
) -> Result<Vec<ForceField>, SceneError> {
    let mut fields = Vec::new();
    for field in raw_fields {
        fields.push(match *field.get_ref() {
            RawField::Uniform { acceleration } if vec3(acceleration).is_finite() => {
                ForceField::Uniform { acceleration: vec3(acceleration) }
            }
            RawField::Vortex { centre, axis, strength, radius }
                if vec3(centre).is_finite() && vec3(axis).length() > 1e-6 && strength.is_finite() && radius > 0.0 =>
            {
                ForceField::Vortex { centre: vec3(centre), axis: vec3(axis).normalize(), strength, radius }
            }
            _ => {
                return Err(ctx.error(
                    field.span(),
                    "a field needs finite values (a vortex: a non-zero axis and a radius greater than zero)",
                ));
            }
        });
    }
    Ok(fields)
}

/// `[output]`.
pub(super) fn output_of(ctx: &Ctx<'_>, out: &RawOutput) -> Result<OutputSpec, SceneError> {
    let frames = match &out.frames {
        Some(v) if *v.get_ref() == 0 => {
            return Err(ctx.error(v.span(), "frames must be at least 1"));
        }
        Some(v) => *v.get_ref(),
        None => 100,
    };
    let frame_time = match &out.frame_time {
        Some(v) => ctx.positive("frame_time", v)?,
        None => 1.0 / 60.0,
    };
    let formats = match &out.formats {
        Some(list) => list
            .get_ref()
            .iter()
            .map(|v| {
                ctx.choice(
                    "output format",
                    v,
                    &[
                        ("vtk", Format::Vtk),
                        ("ply", Format::Ply),
                        ("csv", Format::Csv),
                    ],
                )
            })
            .collect::<Result<Vec<_>, _>>()?,
        None => vec![Format::Vtk, Format::Csv],
    };
    if let Some(list) = out.formats.as_ref().filter(|_| formats.is_empty()) {
        return Err(ctx.error(
            list.span(),
            "`formats` is empty: the run would write nothing but its checkpoint; list at least one of \"vtk\", \"ply\", \"csv\"",
        ));
    }
    let checkpoint_every = match &out.checkpoint_every {
        Some(v) if *v.get_ref() == 0 => {
            return Err(ctx.error(v.span(), "checkpoint_every must be at least 1 (frames)"));
        }
        Some(v) => *v.get_ref(),
        None => 1,
    };
    Ok(OutputSpec {
        frames,
        frame_time,
        formats,
        checkpoint_every,
    })
}

/// A wall's `no_slip` key (absent: free slip).
pub(super) fn no_slip(key: &Option<Spanned<bool>>) -> bool {
    key.as_ref().is_some_and(|n| *n.get_ref())
}
