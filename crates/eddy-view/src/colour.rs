//! What a render colours particles by, and the colours.

use eddy_solvers::Particles;

/// The field a render colours particles by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Field {
    /// Speed |v|, m/s (the default: it shows the flow).
    #[default]
    Speed,
    /// Density, kg/m³.
    Density,
    /// Pressure, Pa.
    Pressure,
    /// Which fluid (one colour each).
    Fluid,
}

impl Field {
    /// Every field, the default first.
    pub const ALL: [Field; 4] = [Field::Speed, Field::Density, Field::Pressure, Field::Fluid];

    /// The name the command line uses (`--field`).
    pub const fn name(self) -> &'static str {
        match self {
            Field::Speed => "speed",
            Field::Density => "density",
            Field::Pressure => "pressure",
            Field::Fluid => "fluid",
        }
    }

    /// The colour bar's title: the name and its units.
    pub const fn label(self) -> &'static str {
        match self {
            Field::Speed => "speed (m/s)",
            Field::Density => "density (kg/m³)",
            Field::Pressure => "pressure (Pa)",
            Field::Fluid => "fluid",
        }
    }

    /// Whether the field's values are categories (fluid indices), coloured
    /// one colour each rather than along a map.
    pub const fn is_categorical(self) -> bool {
        matches!(self, Field::Fluid)
    }

    /// The field's value for every particle, in slot order.
    pub fn values(self, particles: &Particles) -> Vec<f32> {
        match self {
            Field::Speed => particles.velocities.iter().map(|v| v.length()).collect(),
            Field::Density => particles.densities.clone(),
            Field::Pressure => particles.pressures.clone(),
            Field::Fluid => particles.phases.iter().map(|&k| f32::from(k)).collect(),
        }
    }

    /// The range a colour map spans for `values` (finite ones only): from
    /// the 0.5th to the 99.5th percentile, so a few spray particles do not
    /// wash out the rest of the fluid (speed starts from zero: at rest is
    /// dark whatever the fastest); never empty.
    pub fn range_of(self, values: &[f32]) -> (f32, f32) {
        let mut finite: Vec<f32> = values.iter().copied().filter(|v| v.is_finite()).collect();
        if finite.is_empty() {
            return (0.0, 1.0);
        }
        let mut at = |q: f32| {
            let k = ((finite.len() - 1) as f32 * q).round() as usize;
            *finite.select_nth_unstable_by(k, f32::total_cmp).1
        };
        let (mut lo, mut hi) = (at(0.005), at(0.995));
        if self == Field::Speed {
            lo = 0.0;
        }
        if hi - lo <= f32::EPSILON * hi.abs().max(1.0) {
            hi = lo + hi.abs().max(1.0) * 1e-3;
        }
        (lo, hi)
    }
}

impl std::str::FromStr for Field {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Field::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Field::ALL.iter().map(|f| f.name()).collect();
                format!("unknown field `{s}`; expected one of: {}", names.join(", "))
            })
    }
}

/// Viridis (van der Walt & Smith, matplotlib's default map) at eleven
/// evenly spaced points: perceptually uniform, readable in grey and by
/// colour-blind readers.
const VIRIDIS: [[u8; 3]; 11] = [
    [68, 1, 84],
    [72, 36, 117],
    [65, 68, 135],
    [53, 95, 141],
    [42, 120, 142],
    [33, 145, 140],
    [34, 168, 132],
    [68, 191, 112],
    [122, 209, 81],
    [189, 223, 38],
    [253, 231, 37],
];

/// One colour per fluid (Tableau 10's first eight), repeating after.
pub const FLUID_COLOURS: [[u8; 3]; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
];

/// The colour map's colour at `t` in `[0, 1]` (clamped; NaN is the
/// bottom), linear RGB in `[0, 1]`.
pub fn viridis(t: f32) -> [f32; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f32;
    let k = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - k as f32;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    std::array::from_fn(|c| (f32::from(a[c]) * (1.0 - f) + f32::from(b[c]) * f) / 255.0)
}

/// The colour of fluid `k`, RGB in `[0, 1]`.
pub fn fluid_colour(k: usize) -> [f32; 3] {
    FLUID_COLOURS[k % FLUID_COLOURS.len()].map(|c| f32::from(c) / 255.0)
}

/// A field's colour for `value` in the range `(lo, hi)`.
pub fn colour_of(field: Field, value: f32, (lo, hi): (f32, f32)) -> [f32; 3] {
    if field.is_categorical() {
        fluid_colour(value.max(0.0) as usize)
    } else {
        viridis((value - lo) / (hi - lo))
    }
}
