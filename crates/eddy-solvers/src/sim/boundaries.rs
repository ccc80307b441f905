//! The wall passes: the CPU twin of `shaders/boundaries.wgsl`.

use eddy_kernels::Lanes;
use eddy_spatial::CLUSTER;
use glam::Vec3;

use super::Simulation;
use super::forces::PairForces;
use crate::boundary::{self, Plane};
use crate::exec::Executor;
use crate::physics::{self, Phases};

impl<E: Executor> Simulation<E> {
    /// [`Pass::WallDensity`](crate::Pass::WallDensity): Harada's wall density `Z_wall(d)`.
    pub(super) fn wall_density(&mut self) {
        let exec = &self.exec;
        let p = &mut self.particles;
        let masses = &self.masses;
        if let Some(m) = &self.mirror {
            let (k, x) = (&self.kernels, &p.positions);
            let phases = Phases::new(&p.phases, masses, &self.fluids);
            exec.for_each(&mut p.densities, |i, rho| {
                for image in m.lists.of(i, &m.images, x) {
                    *rho += physics::density_of(&image, k, phases);
                }
            });
            return;
        }
        if let Some(table) = &self.wall_table {
            // The table is for fluid 0's mass; a wall of another
            // fluid's particles weighs in proportion.
            let (planes, x, of) = (&self.setup.walls.planes, &p.positions, &p.phases);
            let scales: Vec<f32> = masses.iter().map(|m| m / masses[0]).collect();
            exec.for_each_chunk(&mut p.densities, CLUSTER, |c, out| {
                // Beyond `h` of every wall the table adds exact
                // zeros to a positive density: skipped, same bits.
                let lanes = physics::cluster_positions(x, c);
                if let Some(wall) = table.density_lanes(planes, lanes) {
                    for (l, (rho, wall)) in out.iter_mut().zip(wall).enumerate() {
                        let scale = scales[usize::from(of[c * CLUSTER + l])];
                        *rho += scale * wall;
                    }
                }
            });
        }
    }

    /// [`Pass::WallPressure`](crate::Pass::WallPressure): the force the walls' density implies.
    pub(super) fn wall_pressure(&mut self) {
        let gravity = self.setup.gravity;
        if let PairForces {
            kernels: k,
            exec,
            fields: f,
            phases,
            positions: x,
            accelerations,
            mirror: Some(m),
            ..
        } = self.pair_forces()
        {
            exec.for_each(accelerations, |i, a| {
                for image in m.lists.of(i, &m.images, x) {
                    let image = image.with_gravity(gravity);
                    *a += Vec3::from_array(physics::forces_of(&image, k, phases, Vec3::ZERO, f));
                }
            });
            return;
        }
        let Some(table) = &self.wall_table else {
            return;
        };
        let (p, masses) = (&mut self.particles, &self.masses);
        let (x, of, rho, pr) = (&p.positions, &p.phases, &p.densities, &p.pressures);
        let planes = &self.setup.walls.planes;
        near_walls(
            &self.exec,
            planes,
            x,
            table.support(),
            &mut p.accelerations,
            |i| {
                let scale = masses[usize::from(of[i])] / masses[0];
                table.pressure_acceleration(planes, x[i], pr[i], rho[i], scale)
            },
        );
    }

    /// [`Pass::WallViscosity`](crate::Pass::WallViscosity): the no-slip walls' viscosity.
    pub(super) fn wall_viscosity(&mut self) {
        let Some(table) = &self.no_slip_table else {
            return;
        };
        let (p, fluids) = (&mut self.particles, &self.fluids);
        let (x, v, of, rho) = (&p.positions, &p.velocities, &p.phases, &p.densities);
        let planes = &self.setup.walls.planes;
        near_walls(
            &self.exec,
            planes,
            x,
            table.support(),
            &mut p.accelerations,
            |i| {
                let mu = fluids[usize::from(of[i])].viscosity;
                table.viscous_acceleration(planes, x[i], v[i], rho[i], mu)
            },
        );
    }

    /// [`Pass::WallCollision`](crate::Pass::WallCollision): Müller's clamp and reflect.
    pub(super) fn wall_collision(&mut self) {
        let exec = &self.exec;
        let p = &mut self.particles;
        if let Some(restitution) = self.setup.walls.model.collision_restitution() {
            let planes = &self.setup.walls.planes;
            exec.for_each2(&mut p.positions, &mut p.velocities, |_, x, v| {
                boundary::collide(planes, restitution, x, v);
            });
        }
    }
}

/// Adds `force(i)` to the acceleration of every particle `i` of a cluster
/// with a lane within `reach` of a wall; a cluster whose lanes are all
/// `reach` from every wall has no wall term and is skipped.
fn near_walls<E: Executor>(
    exec: &E,
    planes: &[Plane],
    x: &[Vec3],
    reach: f32,
    accelerations: &mut [Vec3],
    force: impl Fn(usize) -> Vec3 + Sync,
) {
    exec.for_each_chunk(accelerations, CLUSTER, |c, out| {
        let lanes = physics::cluster_positions(x, c);
        if !Lanes::any(!boundary::beyond_of(planes, reach, lanes)) {
            return;
        }
        for (l, a) in out.iter_mut().enumerate() {
            *a += force(c * CLUSTER + l);
        }
    });
}
