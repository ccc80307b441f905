use std::path::{Path, PathBuf};

use crate::{FrameStats, IoError, write_atomic};

/// The per-frame statistics CSV. Each frame rewrites the whole file
/// atomically (it is small), so it is never half-written.
#[derive(Debug, Clone)]
pub struct StatsCsv {
    path: PathBuf,
    rows: Vec<FrameStats>,
}

const HEADER: &str =
    "time,dt,cfl,kinetic_energy,mean_density_error,max_density_error,max_speed,particles,drops";

impl StatsCsv {
    /// A CSV at `path`, starting empty (or with `rows` from a resumed run).
    pub fn new(path: &Path, rows: Vec<FrameStats>) -> Self {
        StatsCsv {
            path: path.to_owned(),
            rows,
        }
    }

    /// Adds a row and rewrites the file.
    ///
    /// # Errors
    /// If the file cannot be written.
    pub fn push(&mut self, row: FrameStats) -> Result<(), IoError> {
        self.rows.push(row);
        let rows = &self.rows;
        write_atomic(&self.path, |w| {
            writeln!(w, "{HEADER}")?;
            for r in rows {
                writeln!(
                    w,
                    "{},{},{},{},{},{},{},{},{}",
                    r.time,
                    r.dt,
                    r.cfl,
                    r.kinetic_energy,
                    r.mean_density_error,
                    r.max_density_error,
                    r.max_speed,
                    r.particles,
                    r.drops
                )?;
            }
            Ok(())
        })
    }

    /// The rows so far.
    pub fn rows(&self) -> &[FrameStats] {
        &self.rows
    }
}
