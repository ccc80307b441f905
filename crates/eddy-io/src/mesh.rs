//! Triangle meshes (fluid surfaces): PLY and OBJ writers, and the two
//! checks a surface must pass, closedness and enclosed volume.

use std::collections::HashMap;
use std::path::Path;

use glam::{DVec3, Vec3};

use crate::{IoError, write_atomic};

/// A triangle mesh: vertices, and triangles of vertex indices wound
/// counter-clockwise seen from outside (outward normals).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions, m.
    pub vertices: Vec<Vec3>,
    /// Triangles, as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// Whether the mesh is closed (watertight) and consistently wound:
    /// every edge is used by exactly two triangles, once in each
    /// direction. An empty mesh is closed.
    pub fn is_closed(&self) -> bool {
        self.open_edges() == 0
    }

    /// How many directed edges have no opposite partner, or are used
    /// more than once in one direction (0 for a closed, consistently
    /// wound mesh).
    pub fn open_edges(&self) -> usize {
        let mut uses: HashMap<(u32, u32), i32> = HashMap::new();
        for t in &self.triangles {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                *uses.entry((a, b)).or_default() += 1;
            }
        }
        uses.iter()
            .filter(|&(&(a, b), &n)| n != 1 || uses.get(&(b, a)) != Some(&1))
            .count()
    }

    /// The enclosed volume, m³ (the divergence theorem over the
    /// triangles, in f64; positive for outward winding). Meaningful for a
    /// closed mesh only.
    pub fn volume(&self) -> f64 {
        let v = |i: u32| self.vertices[i as usize].as_dvec3();
        self.triangles
            .iter()
            .map(|t| v(t[0]).dot(v(t[1]).cross(v(t[2]))) / 6.0)
            .sum()
    }

    /// The total surface area, m².
    pub fn area(&self) -> f64 {
        let v = |i: u32| -> DVec3 { self.vertices[i as usize].as_dvec3() };
        self.triangles
            .iter()
            .map(|t| 0.5 * (v(t[1]) - v(t[0])).cross(v(t[2]) - v(t[0])).length())
            .sum()
    }
}

/// Writes a mesh as binary little-endian PLY (`vertex` with float `x y
/// z`, `face` with a uchar-counted list of uint indices): what Blender,
/// MeshLab and ParaView import, at 12 bytes a vertex and 13 a triangle.
///
/// # Errors
/// If the file cannot be written.
pub fn write_mesh_ply(path: &Path, mesh: &TriMesh) -> Result<(), IoError> {
    write_atomic(path, |w| {
        write!(
            w,
            "ply\nformat binary_little_endian 1.0\ncomment written by Eddy\n\
             element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
             element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
            mesh.vertices.len(),
            mesh.triangles.len()
        )?;
        for v in &mesh.vertices {
            for c in v.to_array() {
                w.write_all(&c.to_le_bytes())?;
            }
        }
        for t in &mesh.triangles {
            w.write_all(&[3])?;
            for i in t {
                w.write_all(&i.to_le_bytes())?;
            }
        }
        Ok(())
    })
}

/// Writes a mesh as Wavefront OBJ text (`v x y z`, then `f a b c` with
/// 1-based indices).
///
/// # Errors
/// If the file cannot be written.
pub fn write_mesh_obj(path: &Path, mesh: &TriMesh) -> Result<(), IoError> {
    write_atomic(path, |w| {
        writeln!(
            w,
            "# written by Eddy: {} vertices, {} triangles",
            mesh.vertices.len(),
            mesh.triangles.len()
        )?;
        for v in &mesh.vertices {
            writeln!(w, "v {} {} {}", v.x, v.y, v.z)?;
        }
        for t in &mesh.triangles {
            writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
        }
        Ok(())
    })
}
