//! Reading back the frames [`write_vtp`](crate::write_vtp) writes, binary
//! or ASCII: what `eddy render` and `eddy surface` start from.

use std::path::Path;

use base64::prelude::{BASE64_STANDARD, Engine as _};
use eddy_solvers::Particles;
use glam::Vec3;

use crate::{FrameMeta, IoError};

/// Reads a `.vtp` frame: its particles (in the file's order, which is
/// stable-id order for Eddy's frames) and what it says about itself.
/// Arrays a frame lacks are zero (`fluid` in frames from before it was
/// written: fluid 0); positions are required.
///
/// # Errors
/// If the file cannot be read, is not VTK XML PolyData, or an array is
/// malformed or of the wrong length.
pub fn read_vtp(path: &Path) -> Result<(FrameMeta, Particles), IoError> {
    let bad = |what: String| {
        IoError::new(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidData, what),
        )
    };
    let text = std::fs::read_to_string(path).map_err(|e| IoError::new(path, e))?;
    let doc = roxmltree::Document::parse(&text).map_err(|e| bad(e.to_string()))?;
    let root = doc.root_element();
    if root.attribute("type") != Some("PolyData") {
        return Err(bad("not a VTK PolyData file".into()));
    }
    if root
        .attribute("byte_order")
        .is_some_and(|o| o != "LittleEndian")
    {
        return Err(bad("only little-endian frames are read".into()));
    }
    let wide_header = root.attribute("header_type") == Some("UInt64");
    let piece = doc
        .descendants()
        .find(|n| n.has_tag_name("Piece"))
        .ok_or_else(|| bad("no <Piece>".into()))?;
    let n: usize = piece
        .attribute("NumberOfPoints")
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| bad("<Piece> has no NumberOfPoints".into()))?;
    // An array by its section (`Points`, `PointData`, `FieldData`) and name
    // (`None`: the section's first), as f64 values.
    let array = |section: &str, name: Option<&str>| -> Result<Option<Vec<f64>>, IoError> {
        let Some(node) = doc
            .descendants()
            .filter(|s| s.has_tag_name(section))
            .flat_map(|s| s.children())
            .find(|a| {
                a.has_tag_name("DataArray") && name.is_none_or(|m| a.attribute("Name") == Some(m))
            })
        else {
            return Ok(None);
        };
        let label = node.attribute("Name").unwrap_or(section);
        let ty = node.attribute("type").unwrap_or("");
        let body = node.text().unwrap_or("");
        let values = match node.attribute("format") {
            Some("ascii") => body
                .split_whitespace()
                .map(|v| v.parse::<f64>())
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| bad(format!("{label}: {e}")))?,
            Some("binary") => {
                let compact: String = body.split_whitespace().collect();
                let bytes = BASE64_STANDARD
                    .decode(compact)
                    .map_err(|e| bad(format!("{label}: {e}")))?;
                let skip = if wide_header { 8 } else { 4 };
                let data = bytes
                    .get(skip..)
                    .ok_or_else(|| bad(format!("{label}: no byte count")))?;
                decode(ty, data).ok_or_else(|| bad(format!("{label}: type {ty} is not read")))?
            }
            other => return Err(bad(format!("{label}: format {other:?} is not read"))),
        };
        Ok(Some(values))
    };
    let sized = |label: &str, values: Vec<f64>, per: usize| {
        if values.len() == n * per {
            Ok(values)
        } else {
            Err(bad(format!(
                "{label}: {} values for {n} points of {per}",
                values.len()
            )))
        }
    };
    let vectors = |label: &str, values: Vec<f64>| -> Result<Vec<Vec3>, IoError> {
        Ok(sized(label, values, 3)?
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32))
            .collect())
    };
    let positions = array("Points", None)?.ok_or_else(|| bad("no <Points>".into()))?;
    let positions = vectors("position", positions)?;
    let velocities = match array("PointData", Some("velocity"))? {
        Some(v) => vectors("velocity", v)?,
        None => vec![Vec3::ZERO; n],
    };
    let mut particles = Particles::new(positions, velocities);
    if let Some(v) = array("PointData", Some("density"))? {
        particles.densities = sized("density", v, 1)?
            .into_iter()
            .map(|x| x as f32)
            .collect();
    }
    if let Some(v) = array("PointData", Some("pressure"))? {
        particles.pressures = sized("pressure", v, 1)?
            .into_iter()
            .map(|x| x as f32)
            .collect();
    }
    if let Some(v) = array("PointData", Some("id"))? {
        particles.ids = sized("id", v, 1)?.into_iter().map(|x| x as u32).collect();
    }
    if let Some(v) = array("PointData", Some("fluid"))? {
        particles.phases = sized("fluid", v, 1)?.into_iter().map(|x| x as u8).collect();
    }
    let field = |name: &str, len: usize| -> Result<Option<Vec<f64>>, IoError> {
        match array("FieldData", Some(name))? {
            Some(v) if v.len() == len => Ok(Some(v)),
            Some(v) => Err(bad(format!("{name}: {} values, not {len}", v.len()))),
            None => Ok(None),
        }
    };
    let meta = FrameMeta {
        time: field("TimeValue", 1)?.map_or(0.0, |v| v[0]),
        tank: field("TankBounds", 6)?.map(|v| {
            let corner = |o: usize| Vec3::new(v[o] as f32, v[o + 1] as f32, v[o + 2] as f32);
            [corner(0), corner(3)]
        }),
        spacing: field("ParticleSpacing", 1)?.map(|v| v[0] as f32),
    };
    Ok((meta, particles))
}

/// Little-endian values of VTK type `ty`, as f64 (`None`: a type Eddy's
/// frames do not use).
fn decode(ty: &str, data: &[u8]) -> Option<Vec<f64>> {
    fn each<const N: usize>(data: &[u8], f: impl Fn([u8; N]) -> f64) -> Vec<f64> {
        data.chunks_exact(N)
            .map(|c| {
                let mut b = [0; N];
                b.copy_from_slice(c);
                f(b)
            })
            .collect()
    }
    Some(match ty {
        "Float32" => each(data, |b| f64::from(f32::from_le_bytes(b))),
        "Float64" => each(data, f64::from_le_bytes),
        "UInt8" => data.iter().map(|&b| f64::from(b)).collect(),
        "UInt32" => each(data, |b| f64::from(u32::from_le_bytes(b))),
        "Int32" => each(data, |b| f64::from(i32::from_le_bytes(b))),
        "Int64" => each(data, |b| i64::from_le_bytes(b) as f64),
        _ => return None,
    })
}
