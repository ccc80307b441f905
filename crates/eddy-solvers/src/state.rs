//! Particle state, structure-of-arrays.

use glam::Vec3;

use crate::exec::Executor;

/// The particles, one array per quantity, kept in cell order by the
/// simulation (so array index is not identity: compare by [`ids`](Self::ids)).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    /// Positions, m.
    pub positions: Vec<Vec3>,
    /// Velocities, m/s.
    pub velocities: Vec<Vec3>,
    /// Leap-frog half-step velocities `v(t − dt/2)` (unused by the Euler schemes).
    pub half_velocities: Vec<Vec3>,
    /// Densities from the last step, kg/m³.
    pub densities: Vec<f32>,
    /// Pressures from the last step, Pa.
    pub pressures: Vec<f32>,
    /// Accelerations from the last step, m/s².
    pub accelerations: Vec<Vec3>,
    /// Stable particle ids: `ids[k]` is the id of the particle in slot `k`.
    pub ids: Vec<u32>,
    /// Which fluid each particle is (an index into the setup's fluids).
    pub phases: Vec<u8>,
    /// The continuity density's per-particle offset, kg/m³
    /// ([`DensityForm::Continuity`](crate::DensityForm::Continuity)): its
    /// fluid's rest density minus its summed density at its first step,
    /// added to the sum every step after. [`Particles::UNANCHORED`] until
    /// that first step, and for good under the summation form.
    pub density_offsets: Vec<f32>,
}

impl Particles {
    /// A [`density_offsets`](Self::density_offsets) entry not yet set: the
    /// particle has not had a step (any finite offset is a set one).
    pub const UNANCHORED: f32 = f32::INFINITY;

    /// Particles at rest-state-less initial positions and velocities, ids
    /// `0..n` in the given order.
    pub fn new(positions: Vec<Vec3>, velocities: Vec<Vec3>) -> Self {
        let n = positions.len();
        Particles {
            half_velocities: velocities.clone(),
            positions,
            velocities,
            densities: vec![0.0; n],
            pressures: vec![0.0; n],
            accelerations: vec![Vec3::ZERO; n],
            ids: (0..n as u32).collect(),
            phases: vec![0; n],
            density_offsets: vec![Self::UNANCHORED; n],
        }
    }

    /// Particles at rest at `positions`, every one fluid 0 (set
    /// [`phases`](Self::phases) for others), ids `0..n`.
    pub fn at_rest(positions: Vec<Vec3>) -> Self {
        let velocities = vec![Vec3::ZERO; positions.len()];
        Particles::new(positions, velocities)
    }

    /// The state a run starts from: these positions, velocities and phases
    /// (empty phases: every particle fluid 0), ids `0..n` in this order,
    /// the leap-frog half-step velocities equal to the velocities, and
    /// density, pressure and acceleration zero until the first step.
    pub fn into_start(self) -> Self {
        let phases = self.phases;
        let mut start = Particles::new(self.positions, self.velocities);
        if !phases.is_empty() {
            start.phases = phases;
        }
        start
    }

    /// Appends a particle of fluid `phase` with the next id.
    pub fn push(&mut self, position: Vec3, velocity: Vec3, phase: u8) {
        self.ids.push(self.positions.len() as u32);
        self.phases.push(phase);
        self.positions.push(position);
        self.velocities.push(velocity);
        self.half_velocities.push(velocity);
        self.densities.push(0.0);
        self.pressures.push(0.0);
        self.accelerations.push(Vec3::ZERO);
        self.density_offsets.push(Self::UNANCHORED);
    }

    /// Checks a saved state before a backend resumes from it: arrays of
    /// equal length, ids a permutation of `0..n`, and a finite `time`.
    ///
    /// # Errors
    /// [`SolverError::InvalidParameter`](crate::SolverError::InvalidParameter).
    pub fn check_resumable(&self, time: f64) -> Result<(), crate::SolverError> {
        let n = self.len();
        let lengths = [
            self.velocities.len(),
            self.half_velocities.len(),
            self.densities.len(),
            self.pressures.len(),
            self.accelerations.len(),
            self.ids.len(),
            self.phases.len(),
            self.density_offsets.len(),
        ];
        let mut seen = vec![false; n];
        let ids_ok = self.ids.iter().all(|&id| {
            let fresh = (id as usize) < n && !seen[id as usize];
            if fresh {
                seen[id as usize] = true;
            }
            fresh
        });
        if lengths.iter().any(|&l| l != n) || !ids_ok || !(time.is_finite() && time >= 0.0) {
            return Err(crate::SolverError::InvalidParameter {
                name: "checkpoint",
                value: format!("{n} particles"),
                expected: "arrays of equal length, ids a permutation of 0..n, and a finite time of at least 0",
            });
        }
        Ok(())
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Reorders every array by `order` (`new[k] = old[order[k]]`).
    pub fn permute(&mut self, order: &[u32]) {
        self.permute_on(order, &crate::Serial);
    }

    /// [`permute`](Self::permute), the gathers scheduled by `exec`.
    pub fn permute_on(&mut self, order: &[u32], exec: &impl Executor) {
        fn apply<T: Copy + Default + Send + Sync>(
            exec: &impl Executor,
            order: &[u32],
            v: &mut Vec<T>,
        ) {
            let mut out = vec![T::default(); order.len()];
            exec.for_each(&mut out, |k, o| *o = v[order[k] as usize]);
            *v = out;
        }
        apply(exec, order, &mut self.positions);
        apply(exec, order, &mut self.velocities);
        apply(exec, order, &mut self.half_velocities);
        apply(exec, order, &mut self.densities);
        apply(exec, order, &mut self.pressures);
        apply(exec, order, &mut self.accelerations);
        apply(exec, order, &mut self.ids);
        apply(exec, order, &mut self.phases);
        apply(exec, order, &mut self.density_offsets);
    }

    /// Slot of each id: `slots[id] = k` (ids are `0..n`).
    pub fn slots_by_id(&self) -> Vec<usize> {
        let mut slots = vec![0; self.len()];
        for (k, &id) in self.ids.iter().enumerate() {
            slots[id as usize] = k;
        }
        slots
    }

    /// Mass of the particle in slot `k`, from the masses of each fluid.
    #[inline]
    pub fn mass(&self, masses: &[f32], k: usize) -> f32 {
        masses[usize::from(self.phases[k])]
    }

    /// Total linear momentum `Σ m v` (masses per fluid), summed in f64 in id order.
    pub fn momentum(&self, masses: &[f32]) -> glam::DVec3 {
        self.slots_by_id()
            .iter()
            .map(|&k| self.velocities[k].as_dvec3() * f64::from(self.mass(masses, k)))
            .sum()
    }

    /// Kinetic energy `Σ ½ m |v|²` (masses per fluid), in f64.
    pub fn kinetic_energy(&self, masses: &[f32]) -> f64 {
        (0..self.len())
            .map(|k| {
                0.5 * f64::from(self.mass(masses, k))
                    * f64::from(self.velocities[k].length_squared())
            })
            .sum()
    }

    /// The whole-fluid quantities backends are compared on.
    pub fn aggregates(&self, masses: &[f32]) -> Aggregates {
        let n = self.len();
        let mass = (0..n).map(|k| f64::from(self.mass(masses, k))).sum();
        let density: f64 = self.densities.iter().map(|&d| f64::from(d)).sum();
        Aggregates {
            particles: n,
            mass,
            momentum: self.momentum(masses),
            kinetic_energy: self.kinetic_energy(masses),
            mean_density: if n > 0 { density / n as f64 } else { 0.0 },
        }
    }

    /// How far `other` is from `self` particle by particle, matched by id
    /// (never by slot: backends order particles differently), positions
    /// by the minimum image in a `periodic` box. `None` if the two do not
    /// hold the same ids.
    pub fn difference_by_id(
        &self,
        other: &Particles,
        periodic: Option<&eddy_spatial::PeriodicBox>,
    ) -> Option<StateDifference> {
        if self.len() != other.len() {
            return None;
        }
        let mut d = StateDifference::default();
        let theirs = other.slots_by_id();
        for (&id, k) in self.ids.iter().zip(0..) {
            let j = *theirs.get(id as usize)?;
            if other.ids[j] != id {
                return None;
            }
            let rho = f64::from(self.densities[k]);
            let relative = (rho - f64::from(other.densities[j])).abs() / rho.abs().max(1e-30);
            d.density_relative = d.density_relative.max(relative);
            let da = (self.accelerations[k] - other.accelerations[j]).as_dvec3();
            d.acceleration = d.acceleration.max(da.length());
            d.largest_acceleration = d
                .largest_acceleration
                .max(f64::from(self.accelerations[k].length()));
            let r = self.positions[k] - other.positions[j];
            let dx = periodic.map_or(r, |b| b.minimum_image(r)).as_dvec3();
            d.position = d.position.max(dx.length());
        }
        Some(d)
    }
}

/// Whole-fluid quantities of a state (see [`Particles::aggregates`]), in f64.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Aggregates {
    /// Particles.
    pub particles: usize,
    /// Total mass, kg.
    pub mass: f64,
    /// Total momentum, kg·m/s.
    pub momentum: glam::DVec3,
    /// Kinetic energy, J.
    pub kinetic_energy: f64,
    /// Mean density, kg/m³.
    pub mean_density: f64,
}

/// The largest per-particle differences between two states (see
/// [`Particles::difference_by_id`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StateDifference {
    /// Largest `|Δρ| / ρ`.
    pub density_relative: f64,
    /// Largest `|Δa|`, m/s².
    pub acceleration: f64,
    /// Largest `|a|` of the first state, m/s² (the scale of `acceleration`).
    pub largest_acceleration: f64,
    /// Largest `|Δx|`, m.
    pub position: f64,
}
