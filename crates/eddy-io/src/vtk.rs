use std::io::Write;
use std::path::Path;

use eddy_solvers::Particles;

use crate::{IoError, write_atomic};

/// Writes one frame as VTK XML PolyData (ASCII): points, one vertex cell
/// per particle (so ParaView draws them), and point data `velocity`,
/// `density`, `pressure` and `id`, in stable-id order.
///
/// # Errors
/// If the file cannot be written.
pub fn write_vtp(path: &Path, particles: &Particles, time: f64) -> Result<(), IoError> {
    let slots = particles.slots_by_id();
    let n = slots.len();
    write_atomic(path, |w| {
        writeln!(w, r#"<?xml version="1.0"?>"#)?;
        writeln!(
            w,
            r#"<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">"#
        )?;
        writeln!(w, "<PolyData>")?;
        writeln!(
            w,
            r#"<FieldData><DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">{time}</DataArray></FieldData>"#
        )?;
        writeln!(
            w,
            r#"<Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="0">"#
        )?;
        writeln!(w, "<Points>")?;
        vector_array(w, "position", slots.iter().map(|&k| particles.positions[k]))?;
        writeln!(w, "</Points>")?;
        writeln!(w, r#"<PointData Scalars="density" Vectors="velocity">"#)?;
        vector_array(
            w,
            "velocity",
            slots.iter().map(|&k| particles.velocities[k]),
        )?;
        scalar_array(
            w,
            "density",
            "Float32",
            slots.iter().map(|&k| particles.densities[k].to_string()),
        )?;
        scalar_array(
            w,
            "pressure",
            "Float32",
            slots.iter().map(|&k| particles.pressures[k].to_string()),
        )?;
        scalar_array(
            w,
            "id",
            "UInt32",
            slots.iter().map(|&k| particles.ids[k].to_string()),
        )?;
        writeln!(w, "</PointData>")?;
        writeln!(w, "<Verts>")?;
        scalar_array(w, "connectivity", "Int64", (0..n).map(|i| i.to_string()))?;
        scalar_array(w, "offsets", "Int64", (1..=n).map(|i| i.to_string()))?;
        writeln!(w, "</Verts>")?;
        writeln!(w, "</Piece>\n</PolyData>\n</VTKFile>")
    })
}

fn vector_array(
    w: &mut dyn Write,
    name: &str,
    values: impl Iterator<Item = glam::Vec3>,
) -> std::io::Result<()> {
    writeln!(
        w,
        r#"<DataArray type="Float32" Name="{name}" NumberOfComponents="3" format="ascii">"#
    )?;
    for v in values {
        writeln!(w, "{} {} {}", v.x, v.y, v.z)?;
    }
    writeln!(w, "</DataArray>")
}

fn scalar_array(
    w: &mut dyn Write,
    name: &str,
    ty: &str,
    values: impl Iterator<Item = String>,
) -> std::io::Result<()> {
    writeln!(w, r#"<DataArray type="{ty}" Name="{name}" format="ascii">"#)?;
    for v in values {
        writeln!(w, "{v}")?;
    }
    writeln!(w, "</DataArray>")
}

/// Writes a ParaView `.pvd` collection listing `(time, file)` frames
/// (file names relative to the `.pvd`'s folder).
///
/// # Errors
/// If the file cannot be written.
pub fn write_pvd(path: &Path, frames: &[(f64, String)]) -> Result<(), IoError> {
    write_atomic(path, |w| {
        writeln!(w, r#"<?xml version="1.0"?>"#)?;
        writeln!(
            w,
            r#"<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">"#
        )?;
        writeln!(w, "<Collection>")?;
        for (time, file) in frames {
            writeln!(
                w,
                r#"<DataSet timestep="{time}" group="" part="0" file="{file}"/>"#
            )?;
        }
        writeln!(w, "</Collection>\n</VTKFile>")
    })
}

/// Reads back the `(time, file)` entries of a `.pvd` written by
/// [`write_pvd`] (to continue a series when a run resumes).
///
/// # Errors
/// If the file cannot be read or an entry is malformed.
pub fn read_pvd(path: &Path) -> Result<Vec<(f64, String)>, IoError> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::new(path, e))?;
    let attribute = |line: &str, name: &str| -> Option<String> {
        let start = line.find(&format!("{name}=\""))? + name.len() + 2;
        let end = start + line[start..].find('"')?;
        Some(line[start..end].to_owned())
    };
    text.lines()
        .filter(|l| l.trim_start().starts_with("<DataSet"))
        .map(|l| {
            let time = attribute(l, "timestep").and_then(|t| t.parse().ok());
            match (time, attribute(l, "file")) {
                (Some(t), Some(f)) => Ok((t, f)),
                _ => Err(IoError::new(
                    path,
                    std::io::Error::new(
                        std::io::ErrorKind::InvalidData,
                        format!("malformed entry: {l}"),
                    ),
                )),
            }
        })
        .collect()
}
