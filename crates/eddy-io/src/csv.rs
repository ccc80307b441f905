use std::path::{Path, PathBuf};

use crate::{FrameStats, IoError, write_atomic};

/// The per-frame statistics CSV. Each frame rewrites the whole file
/// atomically (it is small), so it is never half-written.
#[derive(Debug, Clone)]
pub struct StatsCsv {
    path: PathBuf,
    rows: Vec<String>,
}

/// The columns: energies in J (`total_energy` = kinetic + potential +
/// internal), `dt_limit` the bound that decided the last step's `dt`.
pub const HEADER: &str = "time,dt,cfl,dt_limit,kinetic_energy,potential_energy,internal_energy,total_energy,mean_density_error,max_density_error,max_speed,particles,drops";

impl StatsCsv {
    /// A new, empty CSV at `path`.
    pub fn new(path: &Path) -> Self {
        StatsCsv {
            path: path.to_owned(),
            rows: Vec::new(),
        }
    }

    /// The CSV of a resumed run: its first `frames` rows are kept.
    ///
    /// # Errors
    /// If the file cannot be read.
    pub fn resume(path: &Path, frames: usize) -> Result<Self, IoError> {
        let text = std::fs::read_to_string(path).map_err(|e| IoError::new(path, e))?;
        let rows = text
            .lines()
            .skip(1)
            .take(frames)
            .map(str::to_owned)
            .collect();
        Ok(StatsCsv {
            path: path.to_owned(),
            rows,
        })
    }

    /// Adds a row and rewrites the file.
    ///
    /// # Errors
    /// If the file cannot be written.
    pub fn push(&mut self, r: FrameStats) -> Result<(), IoError> {
        let e = r.energy;
        self.rows.push(format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.time,
            r.dt,
            r.cfl,
            r.dt_limit.map_or("none", |l| l.name()),
            e.kinetic,
            e.potential,
            e.internal,
            e.total(),
            r.mean_density_error,
            r.max_density_error,
            r.max_speed,
            r.particles,
            r.drops
        ));
        let rows = &self.rows;
        write_atomic(&self.path, |w| {
            writeln!(w, "{HEADER}")?;
            for row in rows {
                writeln!(w, "{row}")?;
            }
            Ok(())
        })
    }

    /// Rows written so far.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether no row was written.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }
}

/// A statistics CSV read back: its header and rows, by column name.
#[derive(Debug, Clone, PartialEq)]
pub struct StatsTable {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl StatsTable {
    /// Reads the CSV at `path` (one written by [`StatsCsv`], or any CSV
    /// with a header line).
    ///
    /// # Errors
    /// If it cannot be read, has no header, or a row has another number
    /// of fields than the header.
    pub fn read(path: &Path) -> Result<Self, IoError> {
        let text = std::fs::read_to_string(path).map_err(|e| IoError::new(path, e))?;
        let bad = |message: String| {
            IoError::new(
                path,
                std::io::Error::new(std::io::ErrorKind::InvalidData, message),
            )
        };
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| bad("empty: no header line".into()))?
            .split(',')
            .map(str::to_owned)
            .collect();
        let rows = lines
            .enumerate()
            .map(|(k, line)| {
                let row: Vec<String> = line.split(',').map(str::to_owned).collect();
                if row.len() == header.len() {
                    Ok(row)
                } else {
                    Err(bad(format!(
                        "line {}: {} fields where the header has {}",
                        k + 2,
                        row.len(),
                        header.len()
                    )))
                }
            })
            .collect::<Result<_, _>>()?;
        Ok(StatsTable { header, rows })
    }

    /// Rows read.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Column `name` as text (`None` if there is no such column).
    pub fn text(&self, name: &str) -> Option<Vec<&str>> {
        let k = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[k].as_str()).collect())
    }

    /// Column `name` as numbers (`None` if there is no such column; a
    /// field that is not a number reads as NaN).
    pub fn numbers(&self, name: &str) -> Option<Vec<f64>> {
        Some(
            self.text(name)?
                .into_iter()
                .map(|v| v.trim().parse().unwrap_or(f64::NAN))
                .collect(),
        )
    }
}
