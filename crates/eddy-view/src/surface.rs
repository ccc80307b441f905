//! The fluid's surface as a triangle mesh: splashsurf_lib's marching
//! cubes over the SPH density of the particles.

use eddy_io::TriMesh;
use glam::Vec3;
use splashsurf_lib::nalgebra::Vector3;

use crate::ViewError;

/// How a surface is reconstructed (absolute lengths, m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceParams {
    /// A particle's radius: its volume is taken as the cube `(2r)³`, so
    /// half the initial spacing gives the fluid its rest density.
    pub particle_radius: f32,
    /// The support radius of the density kernel the surface is drawn
    /// through (splashsurf's cubic spline).
    pub support: f32,
    /// The marching-cubes cell size.
    pub cube_size: f32,
    /// The surface is where the density is this fraction of the rest
    /// density.
    pub iso_threshold: f32,
}

impl SurfaceParams {
    /// splashsurf's recommended settings for particles `spacing` apart:
    /// radius `spacing / 2`, support four radii, cubes of three quarters
    /// of a radius, the surface at 0.6 of the rest density.
    pub fn for_spacing(spacing: f32) -> Self {
        let r = 0.5 * spacing;
        SurfaceParams {
            particle_radius: r,
            support: 4.0 * r,
            cube_size: 0.75 * r,
            iso_threshold: 0.6,
        }
    }

    /// Checks that every length is positive and the threshold in (0, 1].
    ///
    /// # Errors
    /// Naming the value that is not.
    pub fn validate(&self) -> Result<(), ViewError> {
        for (name, v) in [
            ("particle radius", self.particle_radius),
            ("support radius", self.support),
            ("cube size", self.cube_size),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ViewError::Input(format!(
                    "surface {name} {v} must be above zero"
                )));
            }
        }
        if !(self.iso_threshold > 0.0 && self.iso_threshold <= 1.0) {
            return Err(ViewError::Input(format!(
                "surface threshold {} must be in (0, 1]",
                self.iso_threshold
            )));
        }
        if self.cube_size > self.support {
            return Err(ViewError::Input(format!(
                "surface cube size {} is larger than the support {}: the mesh would miss the fluid",
                self.cube_size, self.support
            )));
        }
        Ok(())
    }
}

/// The surface of the fluid the particles at `positions` make up: closed
/// (every component of fluid is wrapped) and wound with outward normals.
/// No particles, no triangles.
///
/// # Errors
/// If the parameters are invalid, a position is not finite, or the
/// reconstruction fails (splashsurf's message is given).
pub fn reconstruct(positions: &[Vec3], params: &SurfaceParams) -> Result<TriMesh, ViewError> {
    params.validate()?;
    if let Some(k) = positions.iter().position(|p| !p.is_finite()) {
        return Err(ViewError::Input(format!(
            "particle {k} is at {}, not a finite position",
            positions[k]
        )));
    }
    if positions.is_empty() {
        return Ok(TriMesh::default());
    }
    let points: Vec<Vector3<f32>> = positions
        .iter()
        .map(|p| Vector3::new(p.x, p.y, p.z))
        .collect();
    let mut parameters =
        splashsurf_lib::Parameters::new(params.particle_radius, params.support, params.cube_size);
    parameters.iso_surface_threshold = params.iso_threshold;
    let surface = splashsurf_lib::reconstruct_surface::<i64, f32>(&points, &parameters)
        .map_err(|e| ViewError::Surface(e.to_string()))?;
    let raw = splashsurf_lib::mesh::TriMesh3d::from(surface);
    let vertices = raw
        .vertices
        .iter()
        .map(|v| Vec3::new(v.x, v.y, v.z))
        .collect();
    let index = |i: usize| {
        u32::try_from(i).map_err(|_| ViewError::Surface("more than 2³² mesh vertices".into()))
    };
    let triangles = raw
        .triangles
        .iter()
        .map(|t| Ok([index(t[0])?, index(t[1])?, index(t[2])?]))
        .collect::<Result<Vec<_>, ViewError>>()?;
    let mut mesh = TriMesh {
        vertices,
        triangles,
    };
    // Outward normals whichever way marching cubes wound them.
    if mesh.volume() < 0.0 {
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
    }
    Ok(mesh)
}
