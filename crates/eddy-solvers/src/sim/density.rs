//! The density and pressure passes: the CPU twin of `shaders/density.wgsl`.

use eddy_kernels::Lanes;
use eddy_spatial::CLUSTER;

use super::Simulation;
use crate::exec::Executor;
use crate::physics::{self, Cluster, Phases, store};

impl<E: Executor> Simulation<E> {
    /// [`Pass::Density`](crate::Pass::Density): the density sum (and, for the renormalised form, each particle's `1/κ`).
    pub(super) fn density(&mut self) {
        let k = &self.kernels;
        let exec = &self.exec;
        let p = &mut self.particles;
        let s = self.lists.query(&p.positions);
        let s = &s;
        let phases = Phases::new(&p.phases, &self.masses, &self.fluids);
        exec.for_each_chunk(&mut p.densities, CLUSTER, |c, out| {
            store(out, physics::density_of(&Cluster { q: s, c }, k, phases))
        });
        if self.setup.model.pressure_force == crate::PressureForce::MonaghanRenormalised {
            // Positions are fixed for the step: computed with the densities.
            self.inverse_kappa.resize(p.len(), 1.0);
            exec.for_each_chunk(&mut self.inverse_kappa, CLUSTER, |c, out| {
                let g = Cluster { q: s, c };
                store(out, physics::inverse_renormalisation_of(&g, k, phases))
            });
        }
    }

    /// [`Pass::Pressure`](crate::Pass::Pressure): the continuity density's offsets (where the model has it), pressure from the equation of state, and the per-particle terms the force form needs.
    pub(super) fn pressure(&mut self) {
        if self.setup.model.density_form == crate::DensityForm::Continuity {
            // After the walls' density: the offset anchors the whole sum.
            let p = &mut self.particles;
            let (rest, of) = (&self.rest_densities, &p.phases);
            self.exec.for_each2(
                &mut p.densities,
                &mut p.density_offsets,
                |i, rho, offset| {
                    let rest = rest[usize::from(of[i])];
                    *rho = physics::continuity_density(*rho, offset, rest);
                },
            );
        }
        let k = &self.kernels;
        let exec = &self.exec;
        let p = &mut self.particles;
        let fluids = &self.fluids;
        let masses = &self.masses;
        let (rho, of, n) = (&p.densities, &p.phases, p.len());
        // A cluster's lanes at once where there is one fluid (the
        // same bits), else particle by particle.
        let pressure = |c: usize| match fluids.as_slice() {
            [fluid] => fluid.pressure(physics::cluster_lanes(n, c, |i| rho[i])),
            _ => physics::cluster_lanes(n, c, |i| fluids[usize::from(of[i])].pressure(rho[i])),
        };
        if self.setup.model.pressure_force == crate::PressureForce::Muller {
            // Müller's per-particle terms with the pressures.
            self.muller_terms.resize(n, [0.0; 2]);
            let terms = &mut self.muller_terms;
            exec.for_each_chunk2(&mut p.pressures, terms, CLUSTER, |c, pr, terms| {
                let m = match masses.as_slice() {
                    [m] => Lanes::splat(*m),
                    _ => physics::cluster_lanes(n, c, |i| masses[usize::from(of[i])]),
                };
                let (rho, pressure) = (physics::cluster_lanes(n, c, |i| rho[i]), pressure(c));
                store(pr, pressure);
                let [a, b] = physics::muller_terms(k, m, rho, pressure).map(|v| v.to_array());
                for (l, t) in terms.iter_mut().enumerate() {
                    *t = [a[l], b[l]];
                }
            });
        } else {
            // Monaghan's per-particle `p / ρ²` with the pressures.
            self.pressure_terms.resize(n, 0.0);
            let terms = &mut self.pressure_terms;
            exec.for_each_chunk2(&mut p.pressures, terms, CLUSTER, |c, pr, terms| {
                let (rho, pressure) = (physics::cluster_lanes(n, c, |i| rho[i]), pressure(c));
                store(pr, pressure);
                store(terms, pressure / (rho * rho));
            });
        }
    }
}
