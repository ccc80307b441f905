//! Output for Eddy simulations: frames ParaView opens (VTK XML PolyData,
//! `.vtp`, with a `.pvd` series), PLY point clouds (Blender, MeshLab),
//! surface meshes (PLY, OBJ), a
//! per-frame CSV of statistics, and checkpoints to resume from. It does
//! not read scenes (that is `eddy-scene`) or step simulations.
//!
//! Every file is written atomically: to a temporary file beside the
//! target, then renamed over it, so an interrupted run never leaves a
//! truncated frame. Frames list particles in stable-id order, so point `k`
//! is the same particle in every frame however the solver reorders them.
//!
//! The VTK and PLY writers, and the frame reader ([`read_vtp`], what
//! `eddy render` starts from), are hand-written: both formats are a page
//! of text, and the crates for them (vtkio, ply-rs) bring dependencies and
//! APIs larger than the little that particles need; the tests read the
//! files back with independent readers (vtkio for frames, binary and
//! ASCII alike, and an XML parser). Frames are binary by default
//! ([`VtkEncoding`]: base64 inside the XML, the numbers to the bit).
//!
//! # Example
//!
//! ```
//! use eddy_io::{FrameMeta, FrameStats, VtkEncoding, read_vtp, write_vtp};
//! use eddy_solvers::Particles;
//! use glam::Vec3;
//!
//! let particles = Particles::new(vec![Vec3::ZERO, Vec3::X], vec![Vec3::ZERO; 2]);
//! let dir = std::env::temp_dir().join(format!("eddy-io-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let frame = dir.join("frame.vtp");
//! write_vtp(&frame, &particles, &FrameMeta::at(0.5), VtkEncoding::Binary)?;
//! let text = std::fs::read_to_string(&frame)?;
//! assert!(text.contains("NumberOfPoints=\"2\""));
//! let (meta, back) = read_vtp(&frame)?;
//! assert_eq!((meta.time, back.positions[1]), (0.5, Vec3::X));
//! let water = eddy_solvers::FluidParams::water();
//! let stats = FrameStats::of(&particles, &[0.001], &[water], Vec3::ZERO, 0.0, None, 0);
//! assert_eq!(stats.particles, 2);
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod atomic;
mod checkpoint;
mod csv;
mod mesh;
mod ply;
mod stats;
mod vtk;
mod vtp_read;

pub use atomic::write_atomic;
pub use checkpoint::{Checkpoint, read_checkpoint, write_checkpoint};
pub use csv::{HEADER as STATS_HEADER, StatsCsv, StatsTable};
pub use mesh::{TriMesh, write_mesh_obj, write_mesh_ply};
pub use ply::write_ply;
pub use stats::FrameStats;
pub use vtk::{FrameMeta, VtkEncoding, read_pvd, write_pvd, write_vtp};
pub use vtp_read::read_vtp;

/// An output error: which file, and what the system said.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct IoError {
    /// The file.
    pub path: String,
    /// The cause.
    pub source: std::io::Error,
}

impl IoError {
    pub(crate) fn new(path: &std::path::Path, source: std::io::Error) -> Self {
        IoError {
            path: path.display().to_string(),
            source,
        }
    }
}
