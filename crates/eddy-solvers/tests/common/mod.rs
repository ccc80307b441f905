//! Setups shared by the solver's test files.

use eddy_solvers::{BoundaryModel, FluidParams, Particles, Setup, Walls};
use eddy_spatial::samples;
use glam::Vec3;

/// A dam-break block of `nx` particles a side at spacing `dx` in a tank
/// four blocks long and three high, with Harada walls, and its particles.
pub fn dam_break(nx: usize, dx: f32) -> (Setup, Particles) {
    let mut setup = Setup::new(FluidParams::water(), dx);
    let particles = Particles::at_rest(samples::dam_break_block(nx, dx));
    let w = nx as f32 * dx;
    setup.walls = Walls::new(
        eddy_solvers::Plane::tank(Vec3::ZERO, Vec3::new(4.0 * w, 3.0 * w, w)),
        BoundaryModel::Harada {
            push_distance: 0.5 * dx,
        },
    );
    (setup, particles)
}
