use std::path::Path;

use eddy_solvers::Particles;

use crate::{IoError, write_atomic};

/// Writes a PLY point cloud (ASCII): `x y z`, velocity, density, pressure
/// and id per vertex, in stable-id order. Blender and MeshLab import it.
///
/// # Errors
/// If the file cannot be written.
pub fn write_ply(path: &Path, particles: &Particles) -> Result<(), IoError> {
    let slots = particles.slots_by_id();
    write_atomic(path, |w| {
        writeln!(w, "ply\nformat ascii 1.0\ncomment written by Eddy")?;
        writeln!(w, "element vertex {}", slots.len())?;
        for p in ["x", "y", "z", "vx", "vy", "vz", "density", "pressure"] {
            writeln!(w, "property float {p}")?;
        }
        writeln!(w, "property uint id\nend_header")?;
        for &k in &slots {
            let (x, v) = (particles.positions[k], particles.velocities[k]);
            writeln!(
                w,
                "{} {} {} {} {} {} {} {} {}",
                x.x,
                x.y,
                x.z,
                v.x,
                v.y,
                v.z,
                particles.densities[k],
                particles.pressures[k],
                particles.ids[k]
            )?;
        }
        Ok(())
    })
}
