//! Particle arrangements for benchmarks, comparisons and examples.

use glam::Vec3;

/// A block of `counts[0] × counts[1] × counts[2]` particles on a
/// cell-centred cubic lattice of spacing `spacing` whose lower corner is
/// `origin`: particle `(i, j, k)` sits at `origin + (i + ½, j + ½, k + ½)·spacing`,
/// so no particle lies on a cell boundary of a grid anchored at `origin`.
/// Ordered with `x` fastest, then `y`, then `z`.
pub fn lattice_block(counts: [usize; 3], spacing: f32, origin: Vec3) -> Vec<Vec3> {
    let [nx, ny, nz] = counts;
    let mut out = Vec::with_capacity(nx * ny * nz);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let c = Vec3::new(i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.5);
                out.push(origin + c * spacing);
            }
        }
    }
    out
}

/// The dam-break column of the benchmark scene: `nx × 2nx × nx` particles
/// (x, y up, z) at spacing `dx`, in the corner at the origin.
/// `nx = 20, 32, 51, 80` give 16,000, 65,536, 265,302 and 1,024,000 particles.
pub fn dam_break_block(nx: usize, dx: f32) -> Vec<Vec3> {
    lattice_block([nx, 2 * nx, nx], dx, Vec3::ZERO)
}

/// The `nx` whose [`dam_break_block`] has at least `n` particles.
pub fn dam_break_nx(n: usize) -> usize {
    let mut nx = 1;
    while 2 * nx * nx * nx < n {
        nx += 1;
    }
    nx
}

/// The particle distributions the neighbour-structure study measures
/// (`cargo xtask neighbours`), each at any size: the seed's claims for
/// each structure are about different ones (the hashed grid for sparse
/// fluid in a large domain, buckets that drop a fifth particle, the
/// sliced grid covering only where the fluid is).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Distribution {
    /// The benchmark's dam-break column: a dense block on a lattice.
    Dense,
    /// A dam break in mid-flow, as its surge hits the far wall (splash,
    /// thin sheets, spray): Eddy's built-in run at t = 0.45 s, scaled up
    /// by tiling each particle's cell with `k³` particles.
    DamBreak,
    /// The dense block's count scattered uniformly over a box 10 times
    /// the block's size in each dimension.
    Spray10,
    /// The same over a box 100 times the block's size.
    Spray100,
    /// Eight dense balls at the corners of a cube 10⁴ spacings across.
    Drops,
    /// Uniformly random in a cube at the lattice's mean density.
    Random,
    /// One lattice layer in the x–z plane: a 2-D sheet in 3-D.
    Sheet,
}

/// The mid-flow dam break's positions (3,456 particles at spacing 0.02 m).
const DAM_BREAK_IMPACT: &str = include_str!("../fixtures/dam-break-impact.txt");

/// The fixture's spacing, m.
const FIXTURE_SPACING: f32 = 0.02;

impl Distribution {
    /// Every distribution.
    pub const ALL: [Distribution; 7] = [
        Distribution::Dense,
        Distribution::DamBreak,
        Distribution::Spray10,
        Distribution::Spray100,
        Distribution::Drops,
        Distribution::Random,
        Distribution::Sheet,
    ];

    /// The short name (`--distribution`).
    pub const fn name(self) -> &'static str {
        match self {
            Distribution::Dense => "dense",
            Distribution::DamBreak => "dam-break",
            Distribution::Spray10 => "spray-10",
            Distribution::Spray100 => "spray-100",
            Distribution::Drops => "drops",
            Distribution::Random => "random",
            Distribution::Sheet => "sheet",
        }
    }

    /// A sentence for reports.
    pub const fn description(self) -> &'static str {
        match self {
            Distribution::Dense => "the dam-break column, a lattice block nx × 2nx × nx",
            Distribution::DamBreak => {
                "a dam break in mid-flow (t = 0.45 s, the surge on the far wall), tiled k³"
            }
            Distribution::Spray10 => "uniform random over a box 10× the block in each dimension",
            Distribution::Spray100 => "uniform random over a box 100× the block in each dimension",
            Distribution::Drops => "eight lattice balls at the corners of a cube 10⁴ spacings wide",
            Distribution::Random => "uniform random in a cube at the lattice's density",
            Distribution::Sheet => "one lattice layer in the x–z plane",
        }
    }

    /// About `n` particles (at least `n`, within a few percent) at
    /// spacing `dx` (the lattice's; the mean spacing of the random ones),
    /// the same every call.
    pub fn points(self, n: usize, dx: f32) -> Vec<Vec3> {
        let n = n.max(1);
        let mut rng = SplitMix(0x5eed_0000 + self as u64);
        let block = || {
            let nx = dam_break_nx(n) as f32;
            Vec3::new(nx, 2.0 * nx, nx) * dx
        };
        let scatter = |rng: &mut SplitMix, size: Vec3| -> Vec<Vec3> {
            (0..n)
                .map(|_| Vec3::new(rng.unit(), rng.unit(), rng.unit()) * size)
                .collect()
        };
        match self {
            Distribution::Dense => dam_break_block(dam_break_nx(n), dx),
            Distribution::DamBreak => {
                let fixture: Vec<Vec3> = DAM_BREAK_IMPACT
                    .lines()
                    .filter(|l| !l.starts_with('#'))
                    .filter_map(|l| {
                        let v: Vec<f32> = l
                            .split_whitespace()
                            .filter_map(|c| c.parse().ok())
                            .collect();
                        (v.len() == 3).then(|| Vec3::new(v[0], v[1], v[2]) * (dx / FIXTURE_SPACING))
                    })
                    .collect();
                let k = ((n as f64 / fixture.len() as f64).cbrt().ceil() as usize).max(1);
                let mut out = Vec::with_capacity(fixture.len() * k * k * k);
                for p in &fixture {
                    for c in 0..k {
                        for b in 0..k {
                            for a in 0..k {
                                let offset = Vec3::new(a as f32, b as f32, c as f32) * dx;
                                out.push(*p * k as f32 + offset);
                            }
                        }
                    }
                }
                out
            }
            Distribution::Spray10 => scatter(&mut rng, 10.0 * block()),
            Distribution::Spray100 => scatter(&mut rng, 100.0 * block()),
            Distribution::Random => scatter(&mut rng, Vec3::splat((n as f32).cbrt() * dx)),
            Distribution::Drops => {
                let per = n.div_ceil(8);
                let radius_in = ((per as f64 * 3.0 / (4.0 * std::f64::consts::PI)).cbrt()) as f32;
                let mut r = radius_in.max(1.0);
                // The ball of lattice points within r spacings, grown until
                // it holds at least `per`.
                let ball = loop {
                    let m = r.ceil() as i32;
                    let mut ball = Vec::new();
                    for i in -m..=m {
                        for j in -m..=m {
                            for k in -m..=m {
                                let c = Vec3::new(i as f32, j as f32, k as f32);
                                if c.length() <= r {
                                    ball.push(c * dx);
                                }
                            }
                        }
                    }
                    if ball.len() >= per {
                        ball.truncate(per);
                        break ball;
                    }
                    r *= 1.02;
                };
                let side = 1e4 * dx;
                (0..8)
                    .flat_map(|corner| {
                        let centre = Vec3::new(
                            (corner & 1) as f32,
                            ((corner >> 1) & 1) as f32,
                            ((corner >> 2) & 1) as f32,
                        ) * side;
                        ball.iter().map(move |&p| centre + p)
                    })
                    .collect()
            }
            Distribution::Sheet => {
                let side = (n as f64).sqrt().ceil() as usize;
                lattice_block([side, 1, side], dx, Vec3::ZERO)
            }
        }
    }
}

impl std::str::FromStr for Distribution {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Distribution::ALL
            .into_iter()
            .find(|d| d.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Distribution::ALL.iter().map(|d| d.name()).collect();
                format!(
                    "unknown distribution `{s}`; expected one of: {}",
                    names.join(", ")
                )
            })
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): a small deterministic generator,
/// so every run of the study measures the same points.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
}
