//! Walls and the two boundary models: Müller's (clamp the position,
//! reflect the normal velocity) and Harada's (walls add density through a
//! precomputed wall weight function and push particles back).

use eddy_kernels::Lanes;
use eddy_kernels::{KernelKind, Profile, Real, SmoothingKernel};
use eddy_spatial::CLUSTER;
use glam::Vec3;

use crate::SolverError;
use crate::params::{non_negative, positive};

/// A wall: the plane through `point` with unit normal `normal` pointing
/// into the fluid. The fluid side is `(x − point)·normal > 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// A point on the wall.
    pub point: Vec3,
    /// Unit normal, into the fluid.
    pub normal: Vec3,
    /// A no-slip wall (any boundary model): the wall is a continuation of
    /// the fluid at rest for its viscosity, so a particle within `h` of it
    /// feels `a_i = −(μ/ρ_i) V(d) v_i`, Müller's viscosity force summed
    /// over the wall's lattice (`V`: [`WallWeightTable::viscous`]). The
    /// force only takes kinetic energy away, and needs a fluid viscosity
    /// above zero. `false` (the default): free slip, the wall acts along
    /// its normal only (what a symmetry plane of a 2-D slab needs).
    pub no_slip: bool,
}

impl Plane {
    /// A free-slip wall through `point` facing `normal` (normalised here).
    pub fn new(point: Vec3, normal: Vec3) -> Self {
        Plane {
            point,
            normal: normal.normalize_or_zero(),
            no_slip: false,
        }
    }

    /// The six inward-facing free-slip walls of the box `[min, max]`: a
    /// closed tank.
    pub fn tank(min: Vec3, max: Vec3) -> Vec<Plane> {
        vec![
            Plane::new(min, Vec3::X),
            Plane::new(max, -Vec3::X),
            Plane::new(min, Vec3::Y),
            Plane::new(max, -Vec3::Y),
            Plane::new(min, Vec3::Z),
            Plane::new(max, -Vec3::Z),
        ]
    }

    /// This wall, no-slip where `no_slip` (see [`Plane::no_slip`]).
    pub fn with_no_slip(self, no_slip: bool) -> Self {
        Plane { no_slip, ..self }
    }

    /// Signed distance of `x` from the wall, positive on the fluid side.
    #[inline]
    pub fn distance(&self, x: Vec3) -> f32 {
        self.distance_of(x.to_array())
    }

    /// [`distance`](Self::distance) per lane of a SIMD `R` (`x` as
    /// `[x, y, z]`), the same bits in every lane.
    #[inline(always)]
    pub fn distance_of<R: Real>(&self, x: [R; 3]) -> R {
        let (p, n) = (self.point.to_array(), self.normal.to_array());
        // `Vec3::dot` order: x, y, z.
        (x[0] - R::splat(p[0])) * R::splat(n[0])
            + (x[1] - R::splat(p[1])) * R::splat(n[1])
            + (x[2] - R::splat(p[2])) * R::splat(n[2])
    }
}

/// How walls act on the fluid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BoundaryModel {
    /// Müller 2003: after each step a particle behind a wall is put back on
    /// it and its velocity into the wall reflected, scaled by `restitution`
    /// (0 = stick to the surface, 1 = elastic bounce).
    Muller {
        /// Restitution factor in `[0, 1]`.
        restitution: f32,
    },
    /// Harada et al. 2007: walls contribute `Z_wall(d)` to the density of a
    /// particle at distance `d < h`, and a particle closer than
    /// `push_distance` is pushed back by `F = m (d − |r_iw|) n / dt²`.
    Harada {
        /// Distance below which particles are pushed back; half the
        /// particle spacing is the usual choice.
        push_distance: f32,
    },
    /// Walls that do no work (the default of the built-in scenes): Harada's
    /// wall density `Z_wall(d)`, and the force that density implies, `a_i
    /// = −(p_i/ρ_i²) ∇Z_wall(d_i)` (see
    /// [`WallWeightTable::pressure_acceleration`]). With a consistent model
    /// this is `−∂E/∂x_i` of the internal energy `Σ m e(ρ)` whose
    /// densities include the walls, so fluid and walls together conserve
    /// energy: a particle that approaches a wall is slowed by the pressure
    /// it builds, and gets back what it gave, no more. A particle that
    /// still crosses a wall (a fast impact) is put back on it and its
    /// velocity into the wall scaled by `−restitution`, as in Müller's
    /// model, which only removes energy. Harada's push-back `m (d − |r_iw|)
    /// n / dt²` applied as a force leaves the particle with the velocity it
    /// was given once it is back at `d`, and adds energy at every contact.
    WallPressure {
        /// Restitution of the backstop in `[0, 1]` (0: the normal velocity
        /// into the wall is removed).
        restitution: f32,
    },
    /// Mirror walls: every wall reflects the fluid, and the density and
    /// the pair forces (pressure and viscosity) of a particle near a wall
    /// count its neighbours' mirror images, which move with the fluid and
    /// carry its pressures (reflections in mutually orthogonal walls
    /// compose, so a box's edges and corners see the fluid in every
    /// quadrant). Without gravity and with a consistent model this is the
    /// exact `−∂E/∂x_i` of the internal energy of fluid and images, so the
    /// walls do no net work, as with [`WallPressure`](Self::WallPressure);
    /// unlike a wall density that stays put, images hold a resting layer
    /// half a spacing from the wall (`src/mirror.rs` derives it). Under
    /// gravity an image's pressure is its particle's continued by
    /// hydrostatics past the wall, `p_j + ρ_j g·(g x_j − x_j)` (Adami, Hu &
    /// Adams 2012's extrapolation of wall pressure, eq. 27, for walls at
    /// rest): a plain mirror gives the floor layer's image the floor
    /// layer's own pressure, where hydrostatics has it a layer's weight
    /// higher, and the pressure's central difference across the floor then
    /// misses half a layer's weight, which settles the odd and even layers
    /// above as two chains a few percent apart (the tank's worst layer 3.7
    /// %; with the hydrostatic image 1.6 %). The term is limited to the
    /// particle's own pressure either way, so a particle not pressed
    /// against the wall (`p = 0`: a falling drop) sees a plain mirror. It
    /// is not the gradient of an energy, yet a block dropped onto the floor
    /// gains no total energy on impact, read at each step's start (0.7 %
    /// read with the staggered velocity; tests/tests/energy.rs).
    /// Free slip: an image's tangential velocity is its particle's. A
    /// particle that still crosses a wall is put back as in
    /// [`WallPressure`](Self::WallPressure). The walls are taken as
    /// infinite planes; walls that are not orthogonal reflect one at a
    /// time (still exactly conservative; their corner misses the fluid
    /// beyond both). The colour field of surface tension and the
    /// renormalised form's `κ` do not count images. Cost: the image sums
    /// run particle by particle, not in SIMD lanes (the built-in dam
    /// break's step takes 1.7 times as long as with
    /// [`WallPressure`](Self::WallPressure)).
    Mirror {
        /// Restitution of the backstop in `[0, 1]`.
        restitution: f32,
    },
}

impl BoundaryModel {
    /// The model's name in scene files and reports (its parameters apart).
    pub const fn name(self) -> &'static str {
        match self {
            BoundaryModel::Muller { .. } => "muller",
            BoundaryModel::Harada { .. } => "harada",
            BoundaryModel::WallPressure { .. } => "wall-pressure",
            BoundaryModel::Mirror { .. } => "mirror",
        }
    }

    /// Whether walls add Harada's wall density `Z_wall(d)` (Harada's and
    /// the wall-pressure model).
    pub fn adds_wall_density(self) -> bool {
        matches!(
            self,
            BoundaryModel::Harada { .. } | BoundaryModel::WallPressure { .. }
        )
    }

    /// The restitution of the clamp-and-reflect collision, where the model
    /// has one (Müller's, and the wall-pressure model's backstop).
    pub fn collision_restitution(self) -> Option<f32> {
        match self {
            BoundaryModel::Muller { restitution }
            | BoundaryModel::WallPressure { restitution }
            | BoundaryModel::Mirror { restitution } => Some(restitution),
            BoundaryModel::Harada { .. } => None,
        }
    }
}

/// The most walls [`BoundaryModel::Mirror`] reflects in (one bit each).
pub const MAX_MIRRORS: usize = 64;

/// The walls of a setup and their model.
#[derive(Debug, Clone, PartialEq)]
pub struct Walls {
    /// The wall planes (empty: no walls, and no wall passes).
    pub planes: Vec<Plane>,
    /// Their model.
    pub model: BoundaryModel,
}

impl Walls {
    /// No walls.
    pub fn none() -> Self {
        Walls::new(Vec::new(), BoundaryModel::Muller { restitution: 0.0 })
    }

    /// Walls `planes` with `model`.
    pub fn new(planes: Vec<Plane>, model: BoundaryModel) -> Self {
        Walls { planes, model }
    }

    /// Whether any wall is no-slip ([`Plane::no_slip`]).
    pub fn any_no_slip(&self) -> bool {
        self.planes.iter().any(|p| p.no_slip)
    }

    /// Checks the model's parameters and that every normal is a unit vector.
    ///
    /// # Errors
    /// [`SolverError::InvalidParameter`].
    pub fn validate(&self) -> Result<(), SolverError> {
        for p in &self.planes {
            if !(p.point.is_finite() && (p.normal.length() - 1.0).abs() < 1e-3) {
                return Err(SolverError::InvalidParameter {
                    name: "wall",
                    value: format!("point {} normal {}", p.point, p.normal),
                    expected: "a finite point and a non-zero normal",
                });
            }
        }
        if matches!(self.model, BoundaryModel::Mirror { .. }) && self.planes.len() > MAX_MIRRORS {
            return Err(SolverError::InvalidParameter {
                name: "walls",
                value: self.planes.len().to_string(),
                expected: "at most 64 mirror walls",
            });
        }
        match self.model {
            BoundaryModel::Muller { restitution }
            | BoundaryModel::WallPressure { restitution }
            | BoundaryModel::Mirror { restitution } => {
                non_negative("restitution", restitution)?;
                if restitution > 1.0 {
                    return Err(SolverError::InvalidParameter {
                        name: "restitution",
                        value: restitution.to_string(),
                        expected: "between 0 and 1",
                    });
                }
                Ok(())
            }
            BoundaryModel::Harada { push_distance } => positive("push_distance", push_distance),
        }
    }
}

/// Müller's wall response for one particle: put back on the wall and
/// reflect the velocity's normal part, for every wall it is behind.
#[inline]
pub fn collide(planes: &[Plane], restitution: f32, x: &mut Vec3, v: &mut Vec3) {
    for wall in planes {
        let d = wall.distance(*x);
        if d < 0.0 {
            *x -= d * wall.normal;
            let vn = v.dot(wall.normal);
            if vn < 0.0 {
                *v -= (1.0 + restitution) * vn * wall.normal;
            }
        }
    }
}

/// Harada's push-back acceleration `(d − |r_iw|) n / dt²` from every wall
/// closer than `push_distance` (the force divided by the mass).
#[inline]
pub fn push_back(planes: &[Plane], push_distance: f32, dt: f32, x: Vec3) -> Vec3 {
    Vec3::from_array(push_back_of(planes, push_distance, dt, x.to_array()))
}

/// The lanes of `x` (a SIMD `R`, as `[x, y, z]`) that are at least
/// `reach` from every wall, by [`Plane::distance`]'s arithmetic; a lane
/// with a NaN distance is not (so it is not skipped by a caller that
/// treats the far lanes as done).
#[inline(always)]
pub fn beyond_of<R: Real>(planes: &[Plane], reach: f32, x: [R; 3]) -> R::Mask {
    let reach = R::splat(reach);
    // No walls: every lane is beyond (`reach <= reach` holds unless NaN).
    let mut beyond = reach.le(reach);
    for wall in planes {
        beyond = beyond & reach.le(wall.distance_of(x));
    }
    beyond
}

/// [`push_back`] per lane of a SIMD `R` (`x` and the result as `[x, y,
/// z]`). A wall farther than `push_distance` adds an exact zero, so every
/// lane has the bits of the `f32` evaluation.
#[inline(always)]
pub fn push_back_of<R: Real>(planes: &[Plane], push_distance: f32, dt: f32, x: [R; 3]) -> [R; 3] {
    let zero = R::splat(0.0);
    let (push, dt2) = (R::splat(push_distance), R::splat(dt * dt));
    let mut a = [zero; 3];
    for wall in planes {
        let d = wall.distance_of(x);
        let near = d.lt(push);
        // No lane within reach: this wall adds `±0 · n`, which leaves
        // every sum (from +0.0) as it is; skipped, and its division.
        if !R::any(near) {
            continue;
        }
        let c = R::select(near, (push - d) / dt2, zero);
        let n = wall.normal.to_array();
        for k in 0..3 {
            a[k] += c * R::splat(n[k]);
        }
    }
    a
}

/// Harada's wall weight function `Z_wall(d)`: the density a flat wall adds
/// to a particle at distance `d`, precomputed once by summing the poly6
/// kernel over a lattice of wall particles and read back by linear
/// interpolation.
#[derive(Debug, Clone, PartialEq)]
pub struct WallWeightTable {
    h: f32,
    step: f32,
    values: Vec<f32>,
}

/// Morris, Fox & Zhu 1997's cap on the no-slip wall's mirrored velocity
/// difference `1 + d_w/d` (what keeps it finite at the wall).
const MIRROR_CAP: f32 = 1.5;

/// Table entries over `[0, h]`.
const TABLE_SIZE: usize = 128;

impl WallWeightTable {
    /// Sums `m W` (the density kernel `kind`) over wall particles on the
    /// continuation of a cell-centred lattice of `spacing` beyond a wall at
    /// `y = 0` (layers at `y = −(k + ½) spacing`, columns at `(i + ½, k +
    /// ½) spacing` in x and z), for a point at height `d` above the wall,
    /// averaged over the point's lateral position within one lattice cell
    /// (4 × 4 samples), so that `Z` depends on `d` alone.
    ///
    /// # Errors
    /// If the kernel cannot be built for `h`.
    pub fn new(kind: KernelKind, h: f32, spacing: f32, mass: f32) -> Result<Self, SolverError> {
        let model = crate::Model {
            density_kernel: kind,
            gradient_kernel: kind,
            ..crate::Model::default()
        };
        let kernels = crate::physics::Kernels::new(h, model)?;
        let step = h / (TABLE_SIZE - 1) as f32;
        let values = crate::with_kernel!(kernels, kind, w => (0..TABLE_SIZE)
            .map(|k| WallWeightTable::direct_sum(w, spacing, mass, k as f32 * step))
            .collect());
        Ok(WallWeightTable { h, step, values })
    }

    /// The no-slip table `V(d) = Σ_w (m/ρ0) L(|x − x_w|)`: the model's
    /// viscous Laplacian weight `L` ([`crate::ViscousForm`]: Müller's
    /// `∇²W_viscosity`, or Morris's with the gradient kernel) summed over
    /// the same wall lattice as [`new`](Self::new), each wall particle
    /// weighing the volume of one fluid particle, `volume` (`m/ρ0`, the
    /// same for every fluid of a lattice). A particle at `d` from a wall
    /// at rest has `a = −(μ/ρ) V(d) v` from it (see [`Plane::no_slip`]).
    ///
    /// # Errors
    /// If the kernels cannot be built for `h`.
    pub fn viscous(
        model: crate::Model,
        h: f32,
        spacing: f32,
        volume: f32,
    ) -> Result<Self, SolverError> {
        let kernels = crate::physics::Kernels::new(h, model)?;
        let laplacian = |r2: f32| match model.viscous_form {
            crate::ViscousForm::Muller => kernels.viscosity.laplacian(r2.sqrt()),
            crate::ViscousForm::Morris if r2 < h * h => {
                crate::with_kernel!(kernels, model.gradient_kernel, w =>
                    crate::physics::morris_laplacian(w, r2))
            }
            crate::ViscousForm::Morris => 0.0,
        };
        let step = h / (TABLE_SIZE - 1) as f32;
        let values = (0..TABLE_SIZE)
            .map(|k| {
                let d = k as f32 * step;
                lattice_sum(h, spacing, d, |w| {
                    // Morris et al. 1997: the wall particle at depth `d_w`
                    // moves at −(d_w/d) v, so the difference it makes is
                    // (1 + d_w/d) v, capped at 1.5 v.
                    let mirror = if d > 0.0 {
                        (1.0 + (-w.y - d) / d).min(MIRROR_CAP)
                    } else {
                        MIRROR_CAP
                    };
                    mirror * laplacian(w.length_squared())
                }) as f32
                    * volume
            })
            .collect();
        Ok(WallWeightTable { h, step, values })
    }

    /// The direct sum the table is built from (and tested against).
    pub fn direct_sum<P: Profile>(
        kernel: &SmoothingKernel<P>,
        spacing: f32,
        mass: f32,
        d: f32,
    ) -> f32 {
        lattice_sum(kernel.support(), spacing, d, |w| {
            kernel.value_r2(w.length_squared())
        }) as f32
            * mass
    }

    /// The table: `values()[k]` is `Z_wall(k · step())` (for GPU backends,
    /// which interpolate it the same way as [`value`](Self::value)).
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The distance between table entries, m.
    pub fn step(&self) -> f32 {
        self.step
    }

    /// The support `h`: [`value`](Self::value) is exactly zero from there.
    pub fn support(&self) -> f32 {
        self.h
    }

    /// `Z_wall(d)`: zero for `d ≥ h`, `Z(0)` for particles at or behind the wall.
    #[inline]
    pub fn value(&self, d: f32) -> f32 {
        if d >= self.h {
            return 0.0;
        }
        let t = d.max(0.0) / self.step;
        let k = (t as usize).min(TABLE_SIZE - 2);
        let f = t - k as f32;
        self.values[k] * (1.0 - f) + self.values[k + 1] * f
    }

    /// `dZ/dd`, the slope of [`value`](Self::value)'s interpolation at
    /// `d` (zero where `value` is flat: from `h` on, and behind the wall),
    /// so that a force from it is exactly the derivative of the energy the
    /// interpolated `Z` defines.
    #[inline]
    pub fn slope(&self, d: f32) -> f32 {
        if !(0.0..self.h).contains(&d) {
            return 0.0;
        }
        let k = ((d / self.step) as usize).min(TABLE_SIZE - 2);
        (self.values[k + 1] - self.values[k]) / self.step
    }

    /// The acceleration the walls' density contribution implies for a
    /// particle at `x` with pressure `p` and density `rho`, its wall
    /// density scaled by `scale` (its mass over the table's):
    /// `a = −(p/ρ²) ∇(scale Σ_w Z(d_w)) = −(p/ρ²) scale Σ_w Z'(d_w) n_w`.
    /// It is `−∂/∂x` of the particle's share of the internal energy
    /// `m e(ρ)` through the wall term of its density, so walls do no net
    /// work (see [`BoundaryModel::WallPressure`]).
    #[inline]
    pub fn pressure_acceleration(
        &self,
        planes: &[Plane],
        x: Vec3,
        p: f32,
        rho: f32,
        scale: f32,
    ) -> Vec3 {
        let mut gradient = Vec3::ZERO;
        for w in planes {
            let slope = self.slope(w.distance(x));
            if slope != 0.0 {
                gradient += slope * w.normal;
            }
        }
        if gradient == Vec3::ZERO || p == 0.0 {
            return Vec3::ZERO;
        }
        gradient * (-scale * p / (rho * rho))
    }

    /// The acceleration no-slip walls give a particle at `x` with velocity
    /// `v`, density `rho` and dynamic viscosity `mu`, from this table made
    /// by [`viscous`](Self::viscous): `a = −(μ/ρ) Σ_w V(d_w) v` over the
    /// no-slip walls `w`. `V ≥ 0`, so the walls only take kinetic energy
    /// away (see [`Plane::no_slip`]).
    #[inline]
    pub fn viscous_acceleration(
        &self,
        planes: &[Plane],
        x: Vec3,
        v: Vec3,
        rho: f32,
        mu: f32,
    ) -> Vec3 {
        // The table's sum over the no-slip walls, in plane order.
        let sum = planes
            .iter()
            .filter(|p| p.no_slip)
            .fold(0.0, |sum, p| sum + self.value(p.distance(x)));
        if sum == 0.0 {
            return Vec3::ZERO;
        }
        v * (-mu * sum / rho)
    }

    /// The density all `planes` add at `x`: summed from `+0.0` in plane
    /// order ([`density_lanes`](Self::density_lanes) keeps the order).
    #[inline]
    pub fn density(&self, planes: &[Plane], x: Vec3) -> f32 {
        planes
            .iter()
            .fold(0.0, |sum, p| sum + self.value(p.distance(x)))
    }

    /// [`density`](Self::density) for a cluster's lanes (`x` as `[x, y,
    /// z]`), the same bits in every lane, or `None` where every lane is
    /// at least `h` from every wall (where `density` is `+0.0`). A wall
    /// is read lane by lane only in the lanes within `h` of it: elsewhere
    /// [`value`](Self::value) is `+0.0`, which leaves the sum as it is.
    #[inline]
    pub fn density_lanes(&self, planes: &[Plane], x: [Lanes; 3]) -> Option<[f32; CLUSTER]> {
        let (h, mut sum, mut any) = (Lanes::splat(self.h), [0.0f32; CLUSTER], false);
        for p in planes {
            let d = p.distance_of(x);
            // `value`'s own test, `d >= h`, negated (NaN reads the table).
            let near = !h.le(d).to_bitmask();
            if near & ((1 << CLUSTER) - 1) == 0 {
                continue;
            }
            any = true;
            for (l, (s, d)) in sum.iter_mut().zip(d.to_array()).enumerate() {
                if near >> l & 1 == 1 {
                    *s += self.value(d);
                }
            }
        }
        any.then_some(sum)
    }
}

/// `Σ f(x_w − x)` over the wall lattice of `spacing` beyond a wall at
/// `y = 0` for a point `x` at `d` above it, averaged over the point's
/// lateral position in one cell (see [`WallWeightTable::new`]); `f` is
/// zero from `|x_w − x| = h` on.
fn lattice_sum(h: f32, spacing: f32, d: f32, f: impl Fn(Vec3) -> f32) -> f64 {
    let h = f64::from(h);
    let dx = f64::from(spacing);
    let reach = (h / dx).ceil() as i64 + 1;
    let layers = (h / dx).ceil() as i64 + 1;
    let samples = 4;
    let mut total = 0.0f64;
    for sx in 0..samples {
        for sz in 0..samples {
            let px = (f64::from(sx) + 0.5) / f64::from(samples) * dx;
            let pz = (f64::from(sz) + 0.5) / f64::from(samples) * dx;
            for i in -reach..=reach {
                for j in -reach..=reach {
                    for k in 0..layers {
                        let w = Vec3::new(
                            ((i as f64 + 0.5) * dx - px) as f32,
                            (-(k as f64 + 0.5) * dx - f64::from(d)) as f32,
                            ((j as f64 + 0.5) * dx - pz) as f32,
                        );
                        total += f64::from(f(w));
                    }
                }
            }
        }
    }
    total / f64::from(samples * samples)
}
