//! The backends a report runs on, by kind: one place that makes a
//! boxed [`Backend`] for a setup, so every report builds them alike.

use eddy_rayon::{Rayon, RayonBackend};
use eddy_solvers::{Backend, Particles, Serial, SerialBackend, Setup, SolverError};
use eddy_wgpu::{GpuBackend, GpuContext};

/// Which backend ran a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BackendKind {
    Serial,
    Rayon,
    Wgpu,
}

impl BackendKind {
    pub fn name(self) -> &'static str {
        match self {
            BackendKind::Serial => "serial",
            BackendKind::Rayon => "rayon",
            BackendKind::Wgpu => "wgpu",
        }
    }

    /// The backend for `setup` from `particles` (`gpu`: the adapter, for the wgpu kind).
    ///
    /// # Errors
    /// The backend's own (a setup it refuses), or no adapter for wgpu.
    pub fn make(
        self,
        setup: Setup,
        particles: Particles,
        gpu: Option<&GpuContext>,
    ) -> Result<Box<dyn Backend>, SolverError> {
        Ok(match self {
            BackendKind::Serial => Box::new(SerialBackend::new(setup, particles, Serial)?),
            BackendKind::Rayon => Box::new(RayonBackend::new(setup, particles, Rayon::global())?),
            BackendKind::Wgpu => {
                let gpu = gpu.ok_or_else(|| SolverError::Backend("no GPU adapter".into()))?;
                Box::new(GpuBackend::new(setup, particles, gpu.clone())?)
            }
        })
    }
}
