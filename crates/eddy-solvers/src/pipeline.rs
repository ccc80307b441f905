//! The step pipeline, assembled from a setup: a scene computes only what it
//! needs.

use crate::boundary::BoundaryModel;
use crate::setup::Setup;

/// One pass of a step, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Pass {
    /// Build the neighbour structure (and every `sort_every` steps reorder
    /// the particles by cell).
    Neighbours,
    /// Density by poly6 summation over the fluid.
    Density,
    /// Harada and wall-pressure walls: add `Z_wall(d)` to densities;
    /// mirror walls: add the images' density.
    WallDensity,
    /// The continuity density's offsets
    /// ([`DensityForm::Continuity`](crate::DensityForm::Continuity)), and
    /// pressure from the equation of state.
    Pressure,
    /// Pressure and viscosity forces, plus gravity.
    Forces,
    /// Wall-pressure walls: the force the walls' density implies; mirror
    /// walls: the images' pressure and viscosity forces.
    WallPressure,
    /// No-slip walls: the viscosity force of walls at rest.
    WallViscosity,
    /// Colour-field surface tension.
    SurfaceTension,
    /// External force fields.
    ExternalFields,
    /// Choose `dt`, check for divergence.
    TimeStep,
    /// Harada walls: push-back force.
    WallPushBack,
    /// Particle shifting ([`Setup::particle_shifting`]).
    Shift,
    /// Advance positions and velocities.
    Integrate,
    /// Müller walls: clamp and reflect.
    WallCollision,
    /// Emitters add the layers due by the new time.
    Emit,
}

impl Pass {
    /// Name for timing reports.
    pub const fn name(self) -> &'static str {
        match self {
            Pass::Neighbours => "neighbours",
            Pass::Density => "density",
            Pass::WallDensity => "wall density",
            Pass::Pressure => "pressure",
            Pass::Forces => "forces",
            Pass::WallPressure => "wall pressure",
            Pass::WallViscosity => "wall viscosity",
            Pass::SurfaceTension => "surface tension",
            Pass::ExternalFields => "external fields",
            Pass::TimeStep => "time step",
            Pass::WallPushBack => "wall push-back",
            Pass::Shift => "particle shifting",
            Pass::Integrate => "integrate",
            Pass::WallCollision => "wall collision",
            Pass::Emit => "emit",
        }
    }

    /// The passes `setup` needs, in order: no walls, no wall passes; no
    /// surface tension, no colour-field pass; no fields, no field pass; no
    /// emitters, no emission pass; no shifting, no shifting pass.
    pub fn plan(setup: &Setup) -> Vec<Pass> {
        let walls = !setup.walls.planes.is_empty();
        let model = setup.walls.model;
        Pass::ALL
            .into_iter()
            .filter(|pass| match pass {
                Pass::WallDensity => {
                    walls
                        && (model.adds_wall_density()
                            || matches!(model, BoundaryModel::Mirror { .. }))
                }
                Pass::WallPushBack => walls && matches!(model, BoundaryModel::Harada { .. }),
                Pass::WallPressure => {
                    walls
                        && matches!(
                            model,
                            BoundaryModel::WallPressure { .. } | BoundaryModel::Mirror { .. }
                        )
                }
                Pass::WallViscosity => setup.walls.any_no_slip(),
                Pass::WallCollision => walls && model.collision_restitution().is_some(),
                Pass::SurfaceTension => setup.fluid.surface_tension > 0.0,
                Pass::ExternalFields => !setup.fields.is_empty(),
                Pass::Emit => !setup.emitters.is_empty(),
                Pass::Shift => setup.particle_shifting > 0.0,
                _ => true,
            })
            .collect()
    }

    /// Every pass, in pipeline order.
    pub const ALL: [Pass; 15] = [
        Pass::Neighbours,
        Pass::Density,
        Pass::WallDensity,
        Pass::Pressure,
        Pass::Forces,
        Pass::WallPressure,
        Pass::WallViscosity,
        Pass::SurfaceTension,
        Pass::ExternalFields,
        Pass::TimeStep,
        Pass::WallPushBack,
        Pass::Shift,
        Pass::Integrate,
        Pass::WallCollision,
        Pass::Emit,
    ];
}
