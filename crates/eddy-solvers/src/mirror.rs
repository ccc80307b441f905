//! Mirror walls ([`BoundaryModel::Mirror`](crate::BoundaryModel::Mirror)):
//! every wall reflects the fluid, and a particle's density and forces
//! count its neighbours' mirror images as fluid particles.
//!
//! Why it conserves energy exactly (without gravity; under gravity the
//! images' pressures carry the hydrostatic term of
//! [`BoundaryModel::Mirror`](crate::BoundaryModel::Mirror) as well, which
//! is not an energy's gradient): the images are the fluid's own
//! particles seen through isometries `g` that are their own inverses
//! (reflections, and compositions of reflections in mutually orthogonal
//! walls), the same set `G` for every particle. The internal energy `E =
//! Σ_i m e(ρ_i)` with `ρ_i = Σ_{g ∈ {1} ∪ G} Σ_j m W(x_i − g x_j)` is then
//! a function of the fluid's positions alone, and its gradient is
//! Monaghan's symmetric pair force summed over the images too, `−∂E/∂x_i
//! = −m Σ_g Σ_j m (p_i/ρ_i² + p_j/ρ_j²) ∇W(x_i − g x_j)` (with `j = i`
//! for `g ≠ 1`: a particle's own image). A wall-weight table (Harada's
//! `Z_wall`) holds the wall's density still while the fluid next to it
//! moves, so its gradient carries only the particle's own pressure and
//! the layer next to a wall sinks into it; images move with the fluid,
//! carry their particles' pressures, and hold a resting layer half a
//! spacing from the wall.
//!
//! Images are found with the neighbour structure: `g x_j` is within `h`
//! of `x_i` exactly where `x_j` is within `h` of `g x_i`, so one point
//! query at `g x_i` finds them. Only particles within reach of the walls
//! of `g` query at all. Candidates are kept, like Verlet lists, within
//! `h + skin` of the reference positions, and filtered by `h` on use.

use eddy_spatial::{NeighbourSearch, PeriodicBox};
use glam::{Mat3, Vec3};

use crate::boundary::{MAX_MIRRORS, Plane};
use crate::exec::Executor;

/// One image map `x ↦ L x + t`: a reflection in a wall, or the
/// composition of reflections in mutually orthogonal walls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reflection {
    /// The linear part `L` (orthogonal, `L² = 1`).
    pub linear: Mat3,
    /// The translation `t`.
    pub offset: Vec3,
    /// The walls reflected in, as bits of their index in the planes.
    pub walls: u64,
}

impl Reflection {
    /// The reflection in `plane`, wall number `k`.
    fn of(plane: &Plane, k: usize) -> Self {
        let n = plane.normal;
        Reflection {
            linear: Mat3::IDENTITY - 2.0 * Mat3::from_cols(n * n.x, n * n.y, n * n.z),
            offset: 2.0 * plane.point.dot(n) * n,
            walls: 1 << k,
        }
    }

    /// `self ∘ other`.
    fn then(&self, other: &Reflection) -> Self {
        Reflection {
            linear: self.linear * other.linear,
            offset: self.linear * other.offset + self.offset,
            walls: self.walls | other.walls,
        }
    }

    /// The image of a point.
    #[inline]
    pub fn point(&self, x: Vec3) -> Vec3 {
        self.linear * x + self.offset
    }

    /// The image of a vector (a velocity).
    #[inline]
    pub fn vector(&self, v: Vec3) -> Vec3 {
        self.linear * v
    }
}

/// Walls whose normals are closer than this to orthogonal compose into
/// corner images.
const ORTHOGONAL: f32 = 1e-4;

/// The image maps of `planes` (at most 64 walls are mirrored; the rest
/// are ignored, which [`Walls::validate`](crate::Walls::validate) rules
/// out): one reflection per wall, and the composition of every set of two
/// or three mutually orthogonal walls (a box's edges and corners), so
/// that a corner sees the fluid continued into every quadrant.
pub fn reflections(planes: &[Plane]) -> Vec<Reflection> {
    let single: Vec<Reflection> = planes
        .iter()
        .take(MAX_MIRRORS)
        .enumerate()
        .map(|(k, p)| Reflection::of(p, k))
        .collect();
    let orthogonal = |a: usize, b: usize| planes[a].normal.dot(planes[b].normal).abs() < ORTHOGONAL;
    let mut all = single.clone();
    for a in 0..single.len() {
        for b in a + 1..single.len() {
            if !orthogonal(a, b) {
                continue;
            }
            all.push(single[a].then(&single[b]));
            for c in b + 1..single.len() {
                if orthogonal(a, c) && orthogonal(b, c) {
                    all.push(single[a].then(&single[b]).then(&single[c]));
                }
            }
        }
    }
    all
}

/// One particle's candidates through one image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Segment {
    image: u32,
    start: u32,
    end: u32,
}

/// Particles per [`Chunk`]: the unit the lists are built in, in parallel.
const CHUNK: usize = 256;

/// The image candidates of particles `c·CHUNK..(c + 1)·CHUNK`.
#[derive(Debug, Clone, Default)]
struct Chunk {
    /// Per particle of the chunk, its segments: `segments[first[k]..first[k + 1]]`.
    first: Vec<u32>,
    segments: Vec<Segment>,
    candidates: Vec<u32>,
}

impl Chunk {
    fn build(
        &mut self,
        s: &impl NeighbourSearch,
        positions: &[Vec3],
        planes: &[Plane],
        images: &[Reflection],
        reach: f32,
    ) {
        self.first.clear();
        self.segments.clear();
        self.candidates.clear();
        for &x in positions {
            self.first.push(self.segments.len() as u32);
            // The walls this particle is within reach of.
            let mut near = 0u64;
            for (k, p) in planes.iter().take(MAX_MIRRORS).enumerate() {
                if p.distance(x) < reach {
                    near |= 1 << k;
                }
            }
            if near == 0 {
                continue;
            }
            for (g, image) in images.iter().enumerate() {
                if image.walls & !near != 0 {
                    continue;
                }
                let start = self.candidates.len() as u32;
                s.for_each_neighbour_of_point(image.point(x), |n| {
                    self.candidates.push(n.index as u32);
                });
                let end = self.candidates.len() as u32;
                if end > start {
                    // Ascending, so the sums do not depend on the structure.
                    self.candidates[start as usize..].sort_unstable();
                    self.segments.push(Segment {
                        image: g as u32,
                        start,
                        end,
                    });
                }
            }
        }
        self.first.push(self.segments.len() as u32);
    }
}

/// Every particle's image candidates: for each particle near walls, for
/// each image it can see, the particles `j` whose image `g x_j` was within
/// `h + skin` of it at the build.
#[derive(Debug, Clone, Default)]
pub struct ImageLists {
    chunks: Vec<Chunk>,
    /// The particles the lists are for.
    len: usize,
    h2: f32,
    periodic: Option<PeriodicBox>,
}

impl ImageLists {
    /// Empty lists for neighbours within `h`, in the periodic box
    /// `periodic` if there is one.
    pub fn new(h: f32, periodic: Option<PeriodicBox>) -> Self {
        ImageLists {
            h2: h * h,
            periodic,
            ..ImageLists::default()
        }
    }

    /// Builds the lists for `positions` from `s`, built on them with
    /// support `reach` (`h + skin`), chunk by chunk on `exec`.
    pub fn build<E: Executor>(
        &mut self,
        exec: &E,
        s: &impl NeighbourSearch,
        positions: &[Vec3],
        planes: &[Plane],
        images: &[Reflection],
        reach: f32,
    ) {
        self.len = positions.len();
        self.chunks
            .resize_with(positions.len().div_ceil(CHUNK), Chunk::default);
        exec.for_each(&mut self.chunks, |c, chunk| {
            let end = ((c + 1) * CHUNK).min(positions.len());
            chunk.build(s, &positions[c * CHUNK..end], planes, images, reach);
        });
    }

    /// Particle `i`'s images, each as a [`Group`](crate::physics::Group)
    /// of one particle.
    pub fn of<'a>(
        &'a self,
        i: usize,
        images: &'a [Reflection],
        positions: &'a [Vec3],
    ) -> impl Iterator<Item = Imaged<'a>> + 'a {
        // (None for a particle the lists were not built for.)
        let chunk = self.chunks.get(i / CHUNK).filter(|_| i < self.len);
        let (segments, candidates): (&[Segment], &[u32]) = match chunk {
            Some(c) => {
                let k = i % CHUNK;
                (
                    &c.segments[c.first[k] as usize..c.first[k + 1] as usize],
                    &c.candidates,
                )
            }
            None => (&[], &[]),
        };
        segments.iter().map(move |s| Imaged {
            i,
            image: &images[s.image as usize],
            candidates: &candidates[s.start as usize..s.end as usize],
            positions,
            h2: self.h2,
            periodic: self.periodic,
            gravity: Vec3::ZERO,
        })
    }
}

/// Particle `i` and the images `g x_j` of its candidates through one
/// image `g`: a [`Group`](crate::physics::Group) whose neighbours are
/// images (so it holds no self term, and its neighbours' velocities are
/// reflected).
#[derive(Debug, Clone, Copy)]
pub struct Imaged<'a> {
    i: usize,
    image: &'a Reflection,
    candidates: &'a [u32],
    positions: &'a [Vec3],
    h2: f32,
    periodic: Option<PeriodicBox>,
    /// The gravity whose hydrostatic pressure the images carry (zero for
    /// the density, which no pressure enters).
    gravity: Vec3,
}

impl Imaged<'_> {
    /// The same images, their pressures those of hydrostatic equilibrium
    /// under `gravity` continued past the walls (see
    /// [`BoundaryModel::Mirror`](crate::BoundaryModel::Mirror)).
    pub fn with_gravity(self, gravity: Vec3) -> Self {
        Imaged { gravity, ..self }
    }
}

impl crate::physics::Group for Imaged<'_> {
    type R = f32;
    const FLUID: bool = false;

    #[inline(always)]
    fn load(&self, f: impl Fn(usize) -> f32) -> f32 {
        f(self.i)
    }

    #[inline(always)]
    fn for_each<F: FnMut(usize, [f32; 3], f32, bool)>(&self, mut f: F) {
        let x = self.positions[self.i];
        for &j in self.candidates {
            let j = j as usize;
            let mut r = x - self.image.point(self.positions[j]);
            if let Some(b) = &self.periodic {
                r = b.minimum_image(r);
            }
            let r2 = r.length_squared();
            // (A particle's own image at the wall itself, r = 0, counts
            // in the density; the force loops skip r = 0.)
            if r2 < self.h2 {
                f(j, r.to_array(), r2, true);
            }
        }
    }

    #[inline(always)]
    fn velocity(&self, v: Vec3) -> Vec3 {
        self.image.vector(v)
    }

    #[inline(always)]
    fn image_pressure(&self, j: usize, rho: f32, p: f32) -> f32 {
        let x = self.positions[j];
        // At most the particle's own pressure either way: a particle not
        // pressed against the wall (p = 0) sees a plain mirror.
        let p = p.max(0.0);
        (rho * self.gravity.dot(self.image.point(x) - x)).clamp(-p, p)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-5
    }

    #[test]
    fn a_box_has_six_faces_twelve_edges_and_eight_corners_of_images() {
        let planes = Plane::tank(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0));
        let images = reflections(&planes);
        let by_count = |k: u32| images.iter().filter(|g| g.walls.count_ones() == k).count();
        assert_eq!((by_count(1), by_count(2), by_count(3)), (6, 12, 8));
        // No image reflects in two opposite (parallel) walls.
        for g in &images {
            for pair in [0b11u64, 0b1100, 0b11_0000] {
                assert_ne!(g.walls & pair, pair, "{g:?}");
            }
        }
        let x = Vec3::new(0.3, 0.7, 1.1);
        for g in &images {
            // Each is its own inverse and an isometry.
            assert!(close(g.point(g.point(x)), x), "{g:?}");
            assert!(close(g.vector(g.vector(x)), x), "{g:?}");
            let y = Vec3::new(0.9, 0.1, 2.5);
            let (d, e) = (x.distance(y), g.point(x).distance(g.point(y)));
            assert!((d - e).abs() < 1e-5, "{g:?}");
        }
    }

    #[test]
    fn a_reflection_fixes_its_wall_and_flips_the_side() {
        let wall = Plane::new(Vec3::new(0.0, 0.5, 0.0), Vec3::new(0.0, 1.0, 1.0));
        let [g] = reflections(std::slice::from_ref(&wall))[..] else {
            panic!("one wall, one image")
        };
        let on = Vec3::new(2.0, 0.5, 0.0) + Vec3::new(0.0, 1.0, -1.0);
        assert!(close(g.point(on), on));
        let x = Vec3::new(0.1, 0.9, 0.3);
        assert!((wall.distance(g.point(x)) + wall.distance(x)).abs() < 1e-5);
    }

    #[test]
    fn walls_that_are_not_orthogonal_reflect_one_at_a_time() {
        let planes = [
            Plane::new(Vec3::ZERO, Vec3::Y),
            Plane::new(Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0)),
        ];
        let images = reflections(&planes);
        assert_eq!(images.len(), 2);
        assert!(images.iter().all(|g| g.walls.count_ones() == 1));
    }
}
