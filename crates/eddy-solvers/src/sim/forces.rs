//! The force passes: the CPU twin of `shaders/forces.wgsl`.

use eddy_spatial::CLUSTER;
use glam::Vec3;

use super::Simulation;
use crate::exec::Executor;
use crate::fields::field_acceleration;
use crate::physics::{self, Cluster, Fields, Phases, store3};

impl<E: Executor> Simulation<E> {
    /// [`Pass::Forces`](crate::Pass::Forces): pressure and viscosity forces, plus gravity.
    pub(super) fn forces(&mut self) {
        let k = &self.kernels;
        let exec = &self.exec;
        let p = &mut self.particles;
        let s = self.lists.query(&p.positions);
        let s = &s;
        let g = self.setup.gravity;
        let f = Fields {
            densities: &p.densities,
            pressures: &p.pressures,
            velocities: &p.velocities,
            inverse_kappa: &self.inverse_kappa,
            muller_terms: &self.muller_terms,
            pressure_terms: &self.pressure_terms,
        };
        let phases = Phases::new(&p.phases, &self.masses, &self.fluids);
        exec.for_each_chunk(&mut p.accelerations, CLUSTER, |c, out| {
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
