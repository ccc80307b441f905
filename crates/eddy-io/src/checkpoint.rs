//! Checkpoints: the full particle state, step and time, and the identity
//! of the run that wrote it (for Eddy's CLI, the scene), little-endian
//! binary with a magic number and version, ending in a checksum of all
//! that comes before it.

use std::io::{Read, Write};
use std::path::Path;

use eddy_solvers::Particles;
use glam::Vec3;

use crate::{IoError, write_atomic};

const MAGIC: &[u8; 8] = b"EDDYCKPT";
// 4: a run's frame count starts from its frame at t = 0.
// 5: each particle's continuity-density offset.
const VERSION: u32 = 5;

/// FNV-1a, 64 bits: enough to catch a damaged or edited file (it is no
/// defence against someone who recomputes it).
fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// A restored checkpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// The particles, in the order they were saved.
    pub particles: Particles,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time, s.
    pub time: f64,
    /// Frames written so far.
    pub frames: u32,
    /// What made the run (for `eddy run`, its scene's identity), so that a
    /// resume can refuse another; opaque here.
    pub scene: String,
}

/// Saves the state, and `scene`, what made the run.
///
/// # Errors
/// If the file cannot be written.
pub fn write_checkpoint(
    path: &Path,
    particles: &Particles,
    steps: u64,
    time: f64,
    frames: u32,
    scene: &str,
) -> Result<(), IoError> {
    write_atomic(path, |out| {
        // Into memory first, for the checksum (the state is a few tens of
        // bytes a particle).
        let mut buffer = Vec::with_capacity(64 + scene.len() + 70 * particles.len());
        let w = &mut buffer;
        w.write_all(MAGIC)?;
        w.write_all(&VERSION.to_le_bytes())?;
        w.write_all(&steps.to_le_bytes())?;
        w.write_all(&time.to_le_bytes())?;
        w.write_all(&frames.to_le_bytes())?;
        w.write_all(&(scene.len() as u64).to_le_bytes())?;
        w.write_all(scene.as_bytes())?;
        w.write_all(&(particles.len() as u64).to_le_bytes())?;
        for v in [
            &particles.positions,
            &particles.velocities,
            &particles.half_velocities,
            &particles.accelerations,
        ] {
            for x in v.iter().flat_map(|p| p.to_array()) {
                w.write_all(&x.to_le_bytes())?;
            }
        }
        for v in [
            &particles.densities,
            &particles.pressures,
            &particles.density_offsets,
        ] {
            for x in v.iter() {
                w.write_all(&x.to_le_bytes())?;
            }
        }
        for id in &particles.ids {
            w.write_all(&id.to_le_bytes())?;
        }
        w.write_all(&particles.phases)?;
        let sum = checksum(&buffer);
        out.write_all(&buffer)?;
        out.write_all(&sum.to_le_bytes())
    })
}

fn invalid(message: &str) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidData, message.to_owned())
}

/// Restores a checkpoint.
///
/// # Errors
/// If the file is missing, truncated, damaged (its checksum does not
/// match), or not an Eddy checkpoint of this version.
pub fn read_checkpoint(path: &Path) -> Result<Checkpoint, IoError> {
    let read = || -> std::io::Result<Checkpoint> {
        let mut bytes = Vec::new();
        std::fs::File::open(path)?.read_to_end(&mut bytes)?;
        if bytes.len() >= 12 && &bytes[..8] == MAGIC {
            let version = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
            if version != VERSION {
                return Err(invalid(&format!(
                    "checkpoint version {version} is not this eddy's ({VERSION}); start afresh"
                )));
            }
        }
        let Some(split) = bytes.len().checked_sub(8) else {
            return Err(invalid("the checkpoint is truncated"));
        };
        let (body, sum) = bytes.split_at(split);
        let sum = u64::from_le_bytes(sum.try_into().map_err(|_| invalid("truncated"))?);
        if &body[..body.len().min(8)] == MAGIC && checksum(body) != sum {
            return Err(invalid(
                "the checkpoint is damaged or was edited (its checksum does not match)",
            ));
        }
        let mut r = body;
        let mut take = |n: usize| -> std::io::Result<&[u8]> {
            if r.len() < n {
                return Err(invalid("the checkpoint is truncated"));
            }
            let (head, tail) = r.split_at(n);
            r = tail;
            Ok(head)
        };
        if take(8)? != MAGIC {
            return Err(invalid("not an Eddy checkpoint"));
        }
        let u32_of = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        let u64_of =
            |b: &[u8]| u64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]);
        if u32_of(take(4)?) != VERSION {
            return Err(invalid("checkpoint version not supported"));
        }
        let steps = u64_of(take(8)?);
        let time = f64::from_bits(u64_of(take(8)?));
        let frames = u32_of(take(4)?);
        let scene_len =
            usize::try_from(u64_of(take(8)?)).map_err(|_| invalid("scene too large"))?;
        let scene = String::from_utf8(take(scene_len)?.to_vec())
            .map_err(|_| invalid("the checkpoint's scene is not UTF-8"))?;
        let n =
            usize::try_from(u64_of(take(8)?)).map_err(|_| invalid("particle count too large"))?;
        if n > bytes.len() {
            return Err(invalid("the checkpoint is truncated"));
        }
        let f32_of = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        let mut vectors = Vec::new();
        for _ in 0..4 {
            let raw = take(12 * n)?;
            vectors.push(
                raw.chunks_exact(12)
                    .map(|c| Vec3::new(f32_of(&c[0..4]), f32_of(&c[4..8]), f32_of(&c[8..12])))
                    .collect::<Vec<_>>(),
            );
        }
        let mut scalars = Vec::new();
        for _ in 0..3 {
            scalars.push(take(4 * n)?.chunks_exact(4).map(f32_of).collect::<Vec<_>>());
        }
        let ids: Vec<u32> = take(4 * n)?.chunks_exact(4).map(u32_of).collect();
        let phases: Vec<u8> = take(n)?.to_vec();
        let mut vectors = vectors.into_iter();
        let mut scalars = scalars.into_iter();
        let mut next_v = || vectors.next().unwrap_or_default();
        let (positions, velocities, half_velocities, accelerations) =
            (next_v(), next_v(), next_v(), next_v());
        let mut next_s = || scalars.next().unwrap_or_default();
        let (densities, pressures, density_offsets) = (next_s(), next_s(), next_s());
        Ok(Checkpoint {
            particles: Particles {
                positions,
                velocities,
                half_velocities,
                densities,
                pressures,
                accelerations,
                ids,
                phases,
                density_offsets,
            },
            steps,
            time,
            frames,
            scene,
        })
    };
    read().map_err(|e| IoError::new(path, e))
}
