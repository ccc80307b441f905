//! Emitters: nozzles that pour particles into the scene at a rate.

use glam::Vec3;

use crate::SolverError;
use crate::params::{non_negative, positive};

/// A nozzle: a disc of radius `radius` at `position`, facing `direction`,
/// that emits layers of particles (on a square lattice of the fluid's
/// spacing across the disc) moving at `speed`, one layer each time the
/// previous one has travelled a spacing, from `start` for `duration`
/// seconds. The flow rate is `speed × disc area` (m³/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Emitter {
    /// Centre of the nozzle, m.
    pub position: Vec3,
    /// Direction of the jet (unit).
    pub direction: Vec3,
    /// Jet speed, m/s.
    pub speed: f32,
    /// Nozzle radius, m.
    pub radius: f32,
    /// When emission starts, s.
    pub start: f32,
    /// How long it lasts, s (`f32::INFINITY`: forever).
    pub duration: f32,
    /// Which of the setup's fluids it emits.
    pub phase: u8,
}

impl Emitter {
    /// Checks the values.
    ///
    /// # Errors
    /// [`SolverError::InvalidParameter`].
    pub fn validate(&self, spacing: f32) -> Result<(), SolverError> {
        if !(self.position.is_finite()
            && self.direction.is_finite()
            && (self.direction.length() - 1.0).abs() < 1e-3)
        {
            return Err(SolverError::InvalidParameter {
                name: "emitter",
                value: format!("position {} direction {}", self.position, self.direction),
                expected: "a finite position and a unit direction",
            });
        }
        positive("emitter speed", self.speed)?;
        non_negative("emitter start", self.start)?;
        if self.duration.is_nan() || self.duration <= 0.0 {
            return Err(SolverError::InvalidParameter {
                name: "emitter duration",
                value: self.duration.to_string(),
                expected: "greater than zero (or infinite)",
            });
        }
        if !(self.radius.is_finite() && self.radius >= 0.5 * spacing) {
            return Err(SolverError::InvalidParameter {
                name: "emitter radius",
                value: self.radius.to_string(),
                expected: "at least half the particle spacing",
            });
        }
        Ok(())
    }

    /// Seconds between layers.
    pub fn period(&self, spacing: f32) -> f64 {
        f64::from(spacing) / f64::from(self.speed)
    }

    /// Layers due by time `t`: a function of time alone, so a resumed run
    /// knows how many were emitted.
    pub fn layers_due(&self, spacing: f32, t: f64) -> u64 {
        let start = f64::from(self.start);
        if t < start {
            return 0;
        }
        let end = start + f64::from(self.duration);
        let last = if end.is_finite() {
            ((end - start) / self.period(spacing)).ceil() as u64
        } else {
            u64::MAX
        };
        (((t.min(end) - start) / self.period(spacing)).floor() as u64 + 1).min(last.max(1))
    }

    /// The lattice offsets of one layer across the disc.
    pub fn layer(&self, spacing: f32) -> Vec<Vec3> {
        let d = self.direction;
        let helper = if d.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
        let u = d.cross(helper).normalize();
        let v = d.cross(u);
        let n = (self.radius / spacing).floor() as i32;
        let mut out = Vec::new();
        for i in -n..=n {
            for j in -n..=n {
                let offset = u * (i as f32 * spacing) + v * (j as f32 * spacing);
                if offset.length() <= self.radius {
                    out.push(offset);
                }
            }
        }
        out
    }

    /// Positions of layer `k` at time `t`: it left the nozzle at
    /// `start + k · period` and has travelled since.
    pub fn layer_positions(&self, spacing: f32, k: u64, t: f64, layer: &[Vec3]) -> Vec<Vec3> {
        let born = f64::from(self.start) + k as f64 * self.period(spacing);
        let travelled = ((t - born).max(0.0) * f64::from(self.speed)) as f32;
        let centre = self.position + self.direction * travelled;
        layer.iter().map(|&o| centre + o).collect()
    }
}

/// A particle to emit: position, velocity, fluid.
pub type NewParticle = (Vec3, Vec3, u8);

/// Whether any of `emitters` owes a layer at time `t` beyond `emitted`.
pub fn any_due(emitters: &[Emitter], spacing: f32, t: f64, emitted: &[u64]) -> bool {
    emitters
        .iter()
        .zip(emitted)
        .any(|(e, &done)| e.layers_due(spacing, t) > done)
}

/// Every particle of `emitters`' layers due by time `t` that `emitted`
/// (layers emitted so far, one count per emitter) does not count yet, as
/// `(position, velocity, fluid)` in emission order, and `emitted`
/// updated. Every backend emits through this, so the particles and their
/// ids agree.
///
/// # Errors
/// `(emitter, k)` where half or more of an emitter's new particles would
/// land within half a spacing of existing fluid (`existing[k]` is some of
/// it): the fluid has reached the nozzle, and nothing is emitted.
pub fn emit_due(
    emitters: &[Emitter],
    spacing: f32,
    t: f64,
    emitted: &mut [u64],
    existing: &[Vec3],
) -> Result<Vec<NewParticle>, (usize, usize)> {
    let mut fresh = Vec::new();
    let mut counts = emitted.to_vec();
    for (index, (emitter, done)) in emitters.iter().zip(counts.iter_mut()).enumerate() {
        let due = emitter.layers_due(spacing, t);
        if due <= *done {
            continue;
        }
        let layer = emitter.layer(spacing);
        let velocity = emitter.direction * emitter.speed;
        let first = fresh.len();
        for k in *done..due {
            for x in emitter.layer_positions(spacing, k, t, &layer) {
                fresh.push((x, velocity, emitter.phase));
            }
        }
        if let Some(k) = blocked(&fresh[first..], existing, 0.5 * spacing) {
            return Err((index, k));
        }
        *done = due;
    }
    emitted.copy_from_slice(&counts);
    Ok(fresh)
}

/// An index into `existing` of fluid in the way where at least half of
/// `fresh` would land within `reach` of it: the fluid has reached the
/// nozzle. A droplet passing the nozzle covers a few sites and does not
/// count. A scan of the points in the new particles' box (emission is
/// rare, a layer small).
fn blocked(fresh: &[NewParticle], existing: &[Vec3], reach: f32) -> Option<usize> {
    let (&(first, _, _), _) = fresh.split_first()?;
    let (lo, hi) = fresh.iter().fold((first, first), |(lo, hi), &(x, _, _)| {
        (lo.min(x), hi.max(x))
    });
    let (lo, hi) = (lo - Vec3::splat(reach), hi + Vec3::splat(reach));
    let near: Vec<usize> = (0..existing.len())
        .filter(|&k| existing[k].cmpge(lo).all() && existing[k].cmple(hi).all())
        .collect();
    let mut in_the_way = None;
    let mut covered = 0;
    for &(x, _, _) in fresh {
        if let Some(&k) = near
            .iter()
            .find(|&&k| x.distance_squared(existing[k]) < reach * reach)
        {
            covered += 1;
            in_the_way.get_or_insert(k);
        }
    }
    if 2 * covered >= fresh.len() {
        in_the_way
    } else {
        None
    }
}

/// Layers each of `emitters` has emitted by time `t` (what a resumed run
/// counts as done: emission depends on time alone).
pub fn layers_emitted(emitters: &[Emitter], spacing: f32, t: f64) -> Vec<u64> {
    emitters.iter().map(|e| e.layers_due(spacing, t)).collect()
}
