//! The force passes: the CPU twin of `shaders/forces.wgsl`.

use eddy_spatial::CLUSTER;
use glam::Vec3;

use super::Simulation;
use crate::exec::Executor;
use crate::fields::field_acceleration;
use crate::physics::{self, Cluster, Fields, Phases, store3};

/// What the pair forces (pressure and viscosity) borrow of a simulation:
/// the fields they read and the accelerations they write, split once for
/// the fluid's force pass and the mirror images' alike.
pub(super) struct PairForces<'a, E> {
    pub(super) kernels: &'a physics::Kernels,
    pub(super) exec: &'a E,
    pub(super) fields: Fields<'a>,
    pub(super) phases: Phases<'a>,
    pub(super) positions: &'a [Vec3],
    pub(super) accelerations: &'a mut Vec<Vec3>,
    pub(super) lists: &'a eddy_spatial::VerletLists,
    pub(super) mirror: Option<&'a super::Mirror>,
}

impl<E: Executor> Simulation<E> {
    /// The borrows of [`PairForces`], disjoint fields of `self`.
    pub(super) fn pair_forces(&mut self) -> PairForces<'_, E> {
        let p = &mut self.particles;
        PairForces {
            kernels: &self.kernels,
            exec: &self.exec,
            fields: Fields {
                densities: &p.densities,
                pressures: &p.pressures,
                velocities: &p.velocities,
                inverse_kappa: &self.inverse_kappa,
                muller_terms: &self.muller_terms,
                pressure_terms: &self.pressure_terms,
            },
            phases: Phases::new(&p.phases, &self.masses, &self.fluids),
            positions: &p.positions,
            accelerations: &mut p.accelerations,
            lists: &self.lists,
            mirror: self.mirror.as_ref(),
        }
    }

    /// [`Pass::Forces`](crate::Pass::Forces): pressure and viscosity forces, plus gravity.
    pub(super) fn forces(&mut self) {
        let g = self.setup.gravity;
        let PairForces {
            kernels: k,
            exec,
            fields: f,
            phases,
            positions,
            accelerations,
            lists,
            ..
        } = self.pair_forces();
        let s = &lists.query(positions);
        exec.for_each_chunk(accelerations, CLUSTER, |c, out| {
            store3(
                out,
                physics::forces_of(&Cluster { q: s, c }, k, phases, g, f),
            )
        });
    }

    /// [`Pass::SurfaceTension`](crate::Pass::SurfaceTension): colour-field surface tension.
    pub(super) fn surface_tension(&mut self) {
        let k = &self.kernels;
        let exec = &self.exec;
        let p = &mut self.particles;
        let s = self.lists.query(&p.positions);
        let s = &s;
        let rho = &p.densities;
        let phases = Phases::new(&p.phases, &self.masses, &self.fluids);
        exec.for_each_chunk(&mut p.accelerations, CLUSTER, |c, out| {
            let g = Cluster { q: s, c };
            let [x, y, z] = physics::surface_tension_of(&g, k, phases, rho).map(|v| v.to_array());
            for (l, a) in out.iter_mut().enumerate() {
                *a += Vec3::new(x[l], y[l], z[l]);
            }
        });
    }

    /// [`Pass::ExternalFields`](crate::Pass::ExternalFields): the setup's force fields.
    pub(super) fn external_fields(&mut self) {
        let exec = &self.exec;
        let p = &mut self.particles;
        let (fields, x) = (&self.setup.fields, &p.positions);
        exec.for_each(&mut p.accelerations, |i, a| {
            *a += field_acceleration(fields, x[i])
        });
    }
}
