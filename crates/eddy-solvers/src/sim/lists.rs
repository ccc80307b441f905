//! The neighbour pass and the Verlet-list policy: when the lists still
//! hold, when to rebuild them, with which skin, and when to reorder the
//! particles by cell (the CPU twin of `shaders/neighbours_*.wgsl`, which
//! rebuilds every step).

use eddy_spatial::NeighbourSearch;

use super::Simulation;
use crate::SolverError;
use crate::exec::Executor;
use crate::physics;

/// Steps Verlet lists must be expected to last for their skin to pay: a
/// list within `1.1 h` costs about 1.6 times one within `h` to build and
/// 1.1 times to read (measured on the dam-break benchmark).
const MIN_REUSE: f32 = 2.0;

impl<E: Executor> Simulation<E> {
    /// Rebuilds the structure and the Verlet lists unless the lists still
    /// hold; every `sort_every` steps also reorders the particles by cell
    /// (a function of the step number alone, so a resumed run sorts on the
    /// same steps), and then rebuilds the lists. Lists are
    /// ascending by index and filtered by `h` on use, so when they are
    /// rebuilt does not change any result.
    pub(super) fn neighbours(&mut self) -> Result<(), SolverError> {
        let h = self.setup.h;
        let skin = h * self.setup.effective_skin();
        let every = u64::from(self.setup.sort_every);
        let sort_now = every > 0 && self.clock.step.is_multiple_of(every);
        let moved = self.displacement2();
        // (Pair by pair where a few particles moved further than the skin
        // tolerates for all: the lists then last until a fast particle
        // meets one it does not list.)
        // (Mirror images are found by a query at each particle's image,
        // which the pair-by-pair test does not cover: with mirror walls
        // the lists hold only while every particle is within half the skin.)
        let hold = moved.is_some_and(|m| {
            (self.mirror.is_none() || m <= self.lists.tolerated_displacement2())
                && self
                    .exec
                    .lists_hold(&self.lists, &self.structure, &self.particles.positions, m)
        });
        if !sort_now && hold {
            return Ok(());
        }
        // A sort step sorts by the cells of the configured skin, whatever
        // the lists' last skin was: the order, and so the bits, depend on
        // the step number alone.
        let skin = if sort_now {
            skin
        } else {
            self.worthwhile_skin(skin, moved)
        };
        let x = &self.particles.positions;
        if sort_now {
            // Into `sorter`: where the order stands and the lists hold,
            // `structure` must still be the lists' own.
            self.exec.build(&mut self.sorter, x, h + skin)?;
            let order = self.sorter.cell_order().into_owned();
            if order.iter().enumerate().any(|(k, &o)| k as u32 != o) {
                // Reordered particles make new clusters: the lists are
                // built again even where they would still hold.
                self.particles.permute_on(&order, &self.exec);
                if self.sorter.renumber_to_cell_order() {
                    std::mem::swap(&mut self.structure, &mut self.sorter);
                } else {
                    self.exec
                        .build(&mut self.structure, &self.particles.positions, h + skin)?;
                }
            } else if hold {
                return Ok(());
            } else {
                std::mem::swap(&mut self.structure, &mut self.sorter);
            }
        } else {
            self.exec.build(&mut self.structure, x, h + skin)?;
        }
        self.lists_step = self.clock.step;
        self.exec.build_lists(
            &mut self.lists,
            &self.structure,
            &self.particles.positions,
            h,
            skin,
        );
        if let Some(m) = &mut self.mirror {
            m.lists.build(
                &self.exec,
                &self.structure,
                &self.particles.positions,
                &self.setup.walls.planes,
                &m.images,
                h + skin,
            );
        }
        Ok(())
    }

    /// The largest squared displacement since the lists were built (NaN
    /// where a position is not finite: never `<=` a tolerance, so the
    /// rebuild reports the position), or `None` if the lists are for other
    /// particles.
    fn displacement2(&self) -> Option<f32> {
        let (lists, x) = (&self.lists, &self.particles.positions);
        if lists.len() != x.len() || lists.is_empty() {
            return None;
        }
        let (reference, periodic) = (lists.reference(), lists.periodic());
        // `(x − x0).length_squared()` per lane: the same sum, in x, y, z
        // order (by the minimum image in a periodic box, as the lists
        // measure it).
        let [(moved, _)] = self.exec.max_each_lanes(x.len(), |c| {
            let [x, y, z] = physics::cluster_positions(x, c);
            let [x0, y0, z0] = physics::cluster_positions(reference, c);
            let d = [x - x0, y - y0, z - z0];
            let [dx, dy, dz] = match periodic {
                Some(domain) => domain.minimum_image_lanes(d),
                None => d,
            };
            [dx * dx + dy * dy + dz * dz]
        });
        Some(moved)
    }

    /// The skin worth building lists with: `skin`, unless at the fastest
    /// particle's pace since the last build the lists would be rebuilt
    /// again within [`MIN_REUSE`] steps, when a wider search costs more
    /// than it saves and the lists are built for `h` alone. (Only the cost
    /// depends on this choice: the lists are filtered by `h` on use.)
    fn worthwhile_skin(&self, skin: f32, moved: Option<f32>) -> f32 {
        let steps = self.clock.step.saturating_sub(self.lists_step).max(1) as f32;
        match moved {
            Some(m) if m.is_finite() && m > 0.0 => {
                let per_step = m.sqrt() / steps;
                if 0.5 * skin >= MIN_REUSE * per_step {
                    skin
                } else {
                    0.0
                }
            }
            _ => skin,
        }
    }
}
