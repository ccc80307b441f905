//! Checkpoints: the full particle state, step and time, little-endian
//! binary with a magic number and version.

use std::io::Read;
use std::path::Path;

use eddy_solvers::Particles;
use glam::Vec3;

use crate::{IoError, write_atomic};

const MAGIC: &[u8; 8] = b"EDDYCKPT";
const VERSION: u32 = 2;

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
}

/// Saves the state.
///
/// # Errors
/// If the file cannot be written.
pub fn write_checkpoint(
    path: &Path,
    particles: &Particles,
    steps: u64,
    time: f64,
    frames: u32,
) -> Result<(), IoError> {
    write_atomic(path, |w| {
        w.write_all(MAGIC)?;
        w.write_all(&VERSION.to_le_bytes())?;
        w.write_all(&steps.to_le_bytes())?;
        w.write_all(&time.to_le_bytes())?;
        w.write_all(&frames.to_le_bytes())?;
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
        for v in [&particles.densities, &particles.pressures] {
            for x in v.iter() {
                w.write_all(&x.to_le_bytes())?;
            }
        }
        for id in &particles.ids {
            w.write_all(&id.to_le_bytes())?;
        }
        w.write_all(&particles.phases)?;
        Ok(())
    })
}

fn invalid(message: &str) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidData, message.to_owned())
}

/// Restores a checkpoint.
///
/// # Errors
/// If the file is missing, truncated, or not an Eddy checkpoint of this version.
pub fn read_checkpoint(path: &Path) -> Result<Checkpoint, IoError> {
    let read = || -> std::io::Result<Checkpoint> {
        let mut bytes = Vec::new();
        std::fs::File::open(path)?.read_to_end(&mut bytes)?;
        let mut r = bytes.as_slice();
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
        for _ in 0..2 {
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
        let (densities, pressures) = (next_s(), next_s());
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
            },
            steps,
            time,
            frames,
        })
    };
    read().map_err(|e| IoError::new(path, e))
}
