//! The host structs of `eddy_wgpu::layout` against the WGSL structs they
//! mirror: naga computes each WGSL member's offset and the struct's size
//! from `shaders/sph_prelude.wgsl`; Rust's must be the same.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::mem::{offset_of, size_of};

use eddy_wgpu::layout::{Field, Fluid, Params, Plane};

/// `(member name, offset)` of WGSL struct `name`, and its size.
fn wgsl_layout(name: &str) -> (Vec<(String, u32)>, u32) {
    // The prelude is only compiled composed (its walker uses the
    // neighbour module's query); any composition holds its structs.
    let source = eddy_wgpu::compose::compose(
        |name| eddy_wgpu::shader(name).map(str::to_owned),
        "uniform",
        "density",
    )
    .unwrap();
    let module = naga::front::wgsl::parse_str(&source).unwrap();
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
            pressure_form, any_viscosity, restitution, push_distance, table_step, table_len,
            density_value, pad),
    );
}

#[test]
fn fluid_matches_its_wgsl_struct() {
    check(
        "Fluid",
        size_of::<Fluid>(),
        fields!(Fluid: mass, rest_density, eos, stiffness, gamma, viscosity, surface_tension,
            surface_threshold, clamp_negative, pad),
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
