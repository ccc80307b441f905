//! The host structs of `eddy_wgpu::layout` against the WGSL structs they
//! mirror: naga computes each WGSL member's offset and the struct's size
//! from `shaders/sph_prelude.wgsl`; Rust's must be the same. The codes
//! the host writes (`layout::code`) against the WGSL constants of the
//! same names.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::mem::{offset_of, size_of};

use eddy_wgpu::layout::{Field, Fluid, Params, Plane};

/// The prelude, parsed: it is only compiled composed (its walker uses the
/// neighbour module's query); any composition holds its structs and
/// constants.
fn prelude() -> naga::Module {
    let source = eddy_wgpu::compose::compose(
        |name| eddy_wgpu::shader(name).map(str::to_owned),
        "uniform",
        "density",
    )
    .unwrap();
    naga::front::wgsl::parse_str(&source).unwrap()
}

/// `(member name, offset)` of WGSL struct `name`, and its size.
fn wgsl_layout(name: &str) -> (Vec<(String, u32)>, u32) {
    let module = prelude();
    for (_, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name)
            && let naga::TypeInner::Struct { members, span } = &ty.inner
        {
            let members = members
                .iter()
                .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                .collect();
            return (members, *span);
        }
    }
    panic!("no struct {name} in sph_prelude.wgsl");
}

fn check(name: &str, size: usize, offsets: &[(&str, usize)]) {
    let (members, span) = wgsl_layout(name);
    assert_eq!(span as usize, size, "size of {name}");
    // Every WGSL member has a Rust field at the same offset (padding
    // members of WGSL are named `_pad*`, Rust's `pad`).
    for (member, offset) in &members {
        let rust = member.trim_start_matches('_');
        let rust = if rust.starts_with("pad") { "pad" } else { rust };
        let found = offsets
            .iter()
            .find(|(n, _)| *n == rust)
            .unwrap_or_else(|| panic!("{name}.{member} has no Rust field"));
        if rust != "pad" {
            assert_eq!(found.1, *offset as usize, "offset of {name}.{member}");
        }
    }
}

macro_rules! fields {
    ($t:ty: $($f:ident),*) => {
        &[$((stringify!($f), offset_of!($t, $f))),*]
    };
}

#[test]
fn params_matches_its_wgsl_struct() {
    check(
        "Params",
        size_of::<Params>(),
        fields!(Params: n, fluid_count, plane_count, field_count, cells, slice_count, slots, axis,
            origin, cell, dims, inv_cell, gravity, h, h2, inv_h, inv_h2, poly6_value,
            poly6_curvature, gradient_curvature, viscosity_curvature, dt, integrator, started,
            any_viscosity, restitution, push_distance, table_step, table_len,
            density_value, periodic, shift_scale, shift_inv_w_dx, pad, box_min, box_size),
    );
}

#[test]
fn fluid_matches_its_wgsl_struct() {
    check(
        "Fluid",
        size_of::<Fluid>(),
        fields!(Fluid: mass, rest_density, eos, stiffness, gamma, viscosity, surface_tension,
            surface_threshold, clamp_negative, background_pressure, pad),
    );
}

#[test]
fn plane_and_field_match_their_wgsl_structs() {
    check("Plane", size_of::<Plane>(), fields!(Plane: point, normal));
    check(
        "Field",
        size_of::<Field>(),
        fields!(Field: kind, strength, radius, pad, a, b),
    );
}

/// Every code the host writes has a WGSL constant of the same name and
/// value, and the `PRESSURE_FORM` override defaults to Monaghan's force
/// (the default model's).
#[test]
fn codes_match_their_wgsl_constants() {
    use eddy_wgpu::layout::code;
    let module = prelude();
    let value = |name: &str| -> u32 {
        let (_, c) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no WGSL constant {name}"));
        match module.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v,
            ref other => panic!("{name} = {other:?}"),
        }
    };
    for (name, host) in [
        ("PRESSURE_MULLER", code::PRESSURE_MULLER),
        ("PRESSURE_MONAGHAN", code::PRESSURE_MONAGHAN),
        ("PRESSURE_RENORMALISED", code::PRESSURE_RENORMALISED),
        ("VISCOUS_MULLER", code::VISCOUS_MULLER),
        ("VISCOUS_MORRIS", code::VISCOUS_MORRIS),
        ("DENSITY_SUMMATION", code::DENSITY_SUMMATION),
        ("DENSITY_CONTINUITY", code::DENSITY_CONTINUITY),
        ("INTEGRATOR_EXPLICIT_EULER", code::INTEGRATOR_EXPLICIT_EULER),
        (
            "INTEGRATOR_SYMPLECTIC_EULER",
            code::INTEGRATOR_SYMPLECTIC_EULER,
        ),
        ("INTEGRATOR_LEAP_FROG", code::INTEGRATOR_LEAP_FROG),
        ("EOS_LINEAR", code::EOS_LINEAR),
        ("EOS_TAIT", code::EOS_TAIT),
        ("FIELD_UNIFORM", code::FIELD_UNIFORM),
        ("FIELD_VORTEX", code::FIELD_VORTEX),
        ("MAX_FLUIDS", eddy_solvers::MAX_FLUIDS as u32),
        ("MIRROR_PLANES", eddy_wgpu::MIRROR_PLANES as u32),
    ] {
        assert_eq!(value(name), host, "{name}");
    }
    // Every form and integrator has its own code.
    let forms = eddy_solvers::PressureForce::ALL.map(code::pressure_force);
    let schemes = eddy_solvers::Integrator::ALL.map(code::integrator);
    let viscous = eddy_solvers::ViscousForm::ALL.map(code::viscous_form);
    let density = eddy_solvers::DensityForm::ALL.map(code::density_form);
    for codes in [
        forms.to_vec(),
        schemes.to_vec(),
        viscous.to_vec(),
        density.to_vec(),
    ] {
        let mut sorted = codes.to_vec();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), codes.len());
    }
    for name in ["PRESSURE_FORM", "VISCOUS_FORM", "DENSITY_FORM"] {
        assert!(
            module
                .overrides
                .iter()
                .any(|(_, o)| o.name.as_deref() == Some(name)),
            "{name} is an override"
        );
    }
    // The model's numbers, written out in WGSL: the host's.
    for (name, host) in [
        ("MORRIS_ETA2", eddy_solvers::ViscousForm::MORRIS_ETA2),
        ("SHIFT_TENSILE", eddy_solvers::physics::SHIFT_TENSILE),
        (
            "SHIFT_MIN_CONCENTRATION",
            eddy_solvers::physics::SHIFT_MIN_CONCENTRATION,
        ),
    ] {
        let (_, c) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no WGSL constant {name}"));
        match module.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::F32(v)) => assert_eq!(v, host, "{name}"),
            ref other => panic!("{name} = {other:?}"),
        }
    }
}

/// Each pass's layout as `compose::bindings` gives it: the buffers the
/// pass file names, read-only unless it writes them (`build.rs` checks
/// the table against naga's analysis of every entry point; this checks
/// what the host derives from it). The `fluids` uniform holds every fluid
/// the solver allows, so the host's buffer is as large as the shader's.
#[test]
fn every_pass_binds_params_and_reads_what_it_only_reads() {
    use eddy_wgpu::compose::{self, Access, Buffer};
    for structure in compose::STRUCTURES {
        for spec in &compose::SPH_PASSES {
            let b = compose::bindings(structure, spec);
            assert_eq!(b[0], (Buffer::Params, Access::Uniform), "{}", spec.name);
            let mut numbers: Vec<u32> = b.iter().map(|(x, _)| x.binding()).collect();
            numbers.dedup();
            assert_eq!(
                numbers.len(),
                b.len(),
                "{}: a buffer bound twice",
                spec.name
            );
            for (buffer, access) in &b {
                if spec.writes.contains(buffer) {
                    assert_eq!(*access, Access::ReadWrite, "{}: {buffer:?}", spec.name);
                } else if !matches!(buffer, Buffer::SliceBounds | Buffer::Stats) {
                    assert_ne!(*access, Access::ReadWrite, "{}: {buffer:?}", spec.name);
                }
            }
            // The neighbour walk reads the structure's arrays.
            if spec.neighbours {
                for x in compose::structure_buffers(structure) {
                    assert!(b.iter().any(|(y, _)| y == x), "{}: {x:?}", spec.name);
                }
            }
        }
    }
    assert_eq!(
        size_of::<Fluid>() * eddy_solvers::MAX_FLUIDS,
        256 * 48,
        "the fluids uniform stays within 16 KiB, WebGPU's smallest uniform limit"
    );
}
