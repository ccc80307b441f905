use std::io::Write;
use std::path::Path;

use base64::prelude::{BASE64_STANDARD, Engine as _};
use eddy_solvers::Particles;

use crate::{IoError, write_atomic};

/// How a `.vtp` frame holds its arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VtkEncoding {
    /// Each array's little-endian bytes, base64-encoded inside its
    /// element (VTK's inline `binary` format, with a 64-bit byte count
    /// before the bytes): 5⅓ characters a 4-byte value where decimal text
    /// takes 9 to 13, exact to the bit, and still well-formed XML (raw
    /// bytes appended after the XML would be a quarter smaller again, but
    /// are no longer XML: many readers, vtkio among them, then trip on a
    /// byte that looks like `<`). The default.
    #[default]
    Binary,
    /// Decimal text inside the XML, readable by eye and by any XML tool.
    Ascii,
}

impl VtkEncoding {
    /// Every encoding, the default first.
    pub const ALL: [VtkEncoding; 2] = [VtkEncoding::Binary, VtkEncoding::Ascii];

    /// The name the command line uses (`eddy run --vtk`).
    pub const fn name(self) -> &'static str {
        match self {
            VtkEncoding::Binary => "binary",
            VtkEncoding::Ascii => "ascii",
        }
    }
}

/// What a frame says about itself besides its particles: when it is, and
/// what a viewer needs to frame and size it (`eddy render` reads both
/// back; ParaView shows them as field data).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrameMeta {
    /// The simulated time, s (field `TimeValue`, which ParaView reads).
    pub time: f64,
    /// The tank, `[min, max]`, m (field `TankBounds`): the box a camera
    /// frames so every frame of a run is seen from the same place.
    pub tank: Option<[glam::Vec3; 2]>,
    /// The particles' initial spacing, m (field `ParticleSpacing`): a
    /// renderer's disc size.
    pub spacing: Option<f32>,
}

impl FrameMeta {
    /// A frame at `time` that says nothing else.
    pub fn at(time: f64) -> Self {
        FrameMeta {
            time,
            ..FrameMeta::default()
        }
    }
}

/// One point-data array of a frame, in stable-id order.
enum Values {
    Vectors(Vec<glam::Vec3>),
    Floats(Vec<f32>),
    Ids(Vec<u32>),
    Bytes(Vec<u8>),
    Int32(Vec<i32>),
    Int64(Vec<i64>),
}

impl Values {
    fn ty(&self) -> &'static str {
        match self {
            Values::Vectors(_) | Values::Floats(_) => "Float32",
            Values::Ids(_) => "UInt32",
            Values::Bytes(_) => "UInt8",
            Values::Int32(_) => "Int32",
            Values::Int64(_) => "Int64",
        }
    }

    fn components(&self) -> usize {
        if matches!(self, Values::Vectors(_)) {
            3
        } else {
            1
        }
    }

    fn bytes(&self) -> Vec<u8> {
        match self {
            Values::Vectors(v) => v
                .iter()
                .flat_map(|p| p.to_array())
                .flat_map(f32::to_le_bytes)
                .collect(),
            Values::Floats(v) => v.iter().copied().flat_map(f32::to_le_bytes).collect(),
            Values::Ids(v) => v.iter().copied().flat_map(u32::to_le_bytes).collect(),
            Values::Bytes(v) => v.clone(),
            Values::Int32(v) => v.iter().copied().flat_map(i32::to_le_bytes).collect(),
            Values::Int64(v) => v.iter().copied().flat_map(i64::to_le_bytes).collect(),
        }
    }

    fn write_ascii(&self, w: &mut dyn Write) -> std::io::Result<()> {
        match self {
            Values::Vectors(v) => v
                .iter()
                .try_for_each(|p| writeln!(w, "{} {} {}", p.x, p.y, p.z)),
            Values::Floats(v) => v.iter().try_for_each(|x| writeln!(w, "{x}")),
            Values::Ids(v) => v.iter().try_for_each(|x| writeln!(w, "{x}")),
            Values::Bytes(v) => v.iter().try_for_each(|x| writeln!(w, "{x}")),
            Values::Int32(v) => v.iter().try_for_each(|x| writeln!(w, "{x}")),
            Values::Int64(v) => v.iter().try_for_each(|x| writeln!(w, "{x}")),
        }
    }
}

/// Writes one frame as VTK XML PolyData: points, one vertex cell per
/// particle (so ParaView draws them), and point data `velocity`,
/// `density`, `pressure`, `id` and `fluid`, in stable-id order, the
/// arrays encoded as `encoding` says; `meta` goes in as field data
/// (ASCII either way). [`read_vtp`](crate::read_vtp) reads it back.
///
/// # Errors
/// If the file cannot be written.
pub fn write_vtp(
    path: &Path,
    particles: &Particles,
    meta: &FrameMeta,
    encoding: VtkEncoding,
) -> Result<(), IoError> {
    let slots = particles.slots_by_id();
    let n = slots.len();
    let p = particles;
    let gather = |v: &[glam::Vec3]| slots.iter().map(|&k| v[k]).collect();
    let floats = |v: &[f32]| slots.iter().map(|&k| v[k]).collect();
    let position = [("position", Values::Vectors(gather(&p.positions)))];
    let point_data = [
        ("velocity", Values::Vectors(gather(&p.velocities))),
        ("density", Values::Floats(floats(&p.densities))),
        ("pressure", Values::Floats(floats(&p.pressures))),
        ("id", Values::Ids(slots.iter().map(|&k| p.ids[k]).collect())),
        (
            "fluid",
            Values::Bytes(slots.iter().map(|&k| p.phases[k]).collect()),
        ),
    ];
    // The vertex cells' indices: 32-bit where they fit (half the bytes).
    let verts = match i32::try_from(n) {
        Ok(n) => [
            ("connectivity", Values::Int32((0..n).collect())),
            ("offsets", Values::Int32((1..=n).collect())),
        ],
        Err(_) => [
            ("connectivity", Values::Int64((0..n as i64).collect())),
            ("offsets", Values::Int64((1..=n as i64).collect())),
        ],
    };
    write_atomic(path, |w| {
        // Binary arrays start with their byte count, as a UInt64.
        let header = match encoding {
            VtkEncoding::Binary => r#" header_type="UInt64""#,
            VtkEncoding::Ascii => "",
        };
        writeln!(w, r#"<?xml version="1.0"?>"#)?;
        writeln!(
            w,
            r#"<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian"{header}>"#
        )?;
        writeln!(w, "<PolyData>")?;
        writeln!(w, "<FieldData>")?;
        let field = |w: &mut dyn Write, name: &str, values: &[f64]| {
            let text: Vec<String> = values.iter().map(f64::to_string).collect();
            writeln!(
                w,
                r#"<DataArray type="Float64" Name="{name}" NumberOfComponents="{}" NumberOfTuples="1" format="ascii">{}</DataArray>"#,
                values.len(),
                text.join(" ")
            )
        };
        field(w, "TimeValue", &[meta.time])?;
        if let Some([lo, hi]) = meta.tank {
            let corners: Vec<f64> = [lo, hi]
                .iter()
                .flat_map(|c| c.to_array())
                .map(f64::from)
                .collect();
            field(w, "TankBounds", &corners)?;
        }
        if let Some(s) = meta.spacing {
            field(w, "ParticleSpacing", &[f64::from(s)])?;
        }
        writeln!(w, "</FieldData>")?;
        writeln!(
            w,
            r#"<Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="0">"#
        )?;
        let array = |w: &mut dyn Write, name: &str, values: &Values| -> std::io::Result<()> {
            let (ty, c) = (values.ty(), values.components());
            let format = encoding.name();
            writeln!(
                w,
                r#"<DataArray type="{ty}" Name="{name}" NumberOfComponents="{c}" format="{format}">"#
            )?;
            match encoding {
                VtkEncoding::Ascii => values.write_ascii(w)?,
                VtkEncoding::Binary => {
                    // One base64 stream: the byte count, then the bytes.
                    let bytes = values.bytes();
                    let mut block = Vec::with_capacity(8 + bytes.len());
                    block.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
                    block.extend_from_slice(&bytes);
                    writeln!(w, "{}", BASE64_STANDARD.encode(&block))?;
                }
            }
            writeln!(w, "</DataArray>")
        };
        writeln!(w, "<Points>")?;
        for (name, v) in &position {
            array(w, name, v)?;
        }
        writeln!(w, "</Points>")?;
        writeln!(w, r#"<PointData Scalars="density" Vectors="velocity">"#)?;
        for (name, v) in &point_data {
            array(w, name, v)?;
        }
        writeln!(w, "</PointData>")?;
        writeln!(w, "<Verts>")?;
        for (name, v) in &verts {
            array(w, name, v)?;
        }
        writeln!(w, "</Verts>")?;
        writeln!(w, "</Piece>\n</PolyData>")?;
        writeln!(w, "</VTKFile>")
    })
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
