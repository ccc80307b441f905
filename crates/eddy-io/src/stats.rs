use eddy_solvers::Particles;

/// The statistics of one frame (a row of the CSV).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameStats {
    /// Simulated time, s.
    pub time: f64,
    /// The last step's dt, s.
    pub dt: f32,
    /// The last step's CFL number.
    pub cfl: f32,
    /// Kinetic energy, J.
    pub kinetic_energy: f64,
    /// Mean `|ρ/ρ0 − 1|`.
    pub mean_density_error: f64,
    /// Largest `|ρ/ρ0 − 1|`.
    pub max_density_error: f64,
    /// Largest speed, m/s.
    pub max_speed: f32,
    /// Particles.
    pub particles: usize,
    /// Particles the neighbour structure dropped (bucket overflow).
    pub drops: usize,
}

impl FrameStats {
    /// Statistics of `particles` (particle mass and rest density of each
    /// fluid in `masses` and `rest_densities`) at `time`, after a step of
    /// `dt` with CFL number `cfl`.
    #[allow(clippy::too_many_arguments)]
    pub fn of(
        particles: &Particles,
        masses: &[f32],
        rest_densities: &[f32],
        time: f64,
        dt: f32,
        cfl: f32,
        drops: usize,
    ) -> Self {
        let n = particles.len();
        let errors = (0..n).map(|k| {
            let rho0 = rest_densities[usize::from(particles.phases[k])];
            f64::from((particles.densities[k] / rho0 - 1.0).abs())
        });
        let (sum, max) = errors.fold((0.0, 0.0f64), |(s, m), e| (s + e, m.max(e)));
        FrameStats {
            time,
            dt,
            cfl,
            kinetic_energy: particles.kinetic_energy(masses),
            mean_density_error: if n > 0 { sum / n as f64 } else { 0.0 },
            max_density_error: max,
            max_speed: particles
                .velocities
                .iter()
                .map(|v| v.length())
                .fold(0.0, f32::max),
            particles: n,
            drops,
        }
    }
}
