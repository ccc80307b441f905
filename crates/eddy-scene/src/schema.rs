//! The scene file's shape, as serde reads it. Every table refuses unknown
//! keys; values a check needs to point at are `Spanned`.

use serde::Deserialize;
use toml::Spanned;

/// `[x, y, z]`: exactly three numbers (a longer or shorter array is an
/// error at its place, never cut or padded).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Vector(pub [f32; 3]);

impl<'de> Deserialize<'de> for Vector {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<f32>::deserialize(d)?;
        <[f32; 3]>::try_from(v.as_slice())
            .map(Vector)
            .map_err(|_| serde::de::Error::invalid_length(v.len(), &"three numbers [x, y, z]"))
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScene {
    pub name: Option<Spanned<String>>,
    pub description: Option<String>,
    pub fluid: Spanned<RawFluid>,
    #[serde(default)]
    pub fluids: Vec<Spanned<RawFluid>>,
    pub tank: Option<Spanned<RawTank>>,
    #[serde(default)]
    pub walls: Vec<Spanned<RawWall>>,
    #[serde(default)]
    pub fields: Vec<Spanned<RawField>>,
    #[serde(default)]
    pub emitters: Vec<Spanned<RawEmitter>>,
    #[serde(default)]
    pub simulation: RawSimulation,
    #[serde(default)]
    pub output: RawOutput,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFluid {
    pub name: Option<String>,
    pub rest_density: Option<Spanned<f32>>,
    pub spacing: Spanned<f32>,
    pub h: Option<Spanned<f32>>,
    pub eos: Option<Spanned<RawEos>>,
    pub viscosity: Option<Spanned<f32>>,
    pub surface_tension: Option<Spanned<f32>>,
    pub surface_threshold: Option<Spanned<f32>>,
    pub clamp_negative_pressure: Option<bool>,
    pub background_pressure: Option<Spanned<f32>>,
    #[serde(default)]
    pub blocks: Vec<Spanned<RawBlock>>,
    #[serde(default)]
    pub spheres: Vec<Spanned<RawSphere>>,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RawEos {
    Linear {
        stiffness: f32,
    },
    Tait {
        speed_of_sound: f32,
        gamma: Option<f32>,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBlock {
    pub min: Vector,
    pub max: Vector,
    #[serde(default)]
    pub velocity: Vector,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSphere {
    pub centre: Vector,
    pub radius: f32,
    #[serde(default)]
    pub velocity: Vector,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTank {
    pub min: Vector,
    pub max: Vector,
    pub boundary: Option<Spanned<String>>,
    pub restitution: Option<Spanned<f32>>,
    pub no_slip: Option<Spanned<bool>>,
    pub periodic: Option<Spanned<Vec<String>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawWall {
    pub point: Vector,
    pub normal: Vector,
    pub no_slip: Option<Spanned<bool>>,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RawField {
    Uniform {
        acceleration: Vector,
    },
    Vortex {
        centre: Vector,
        axis: Vector,
        strength: f32,
        radius: f32,
    },
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSimulation {
    pub gravity: Option<Spanned<Vector>>,
    pub integrator: Option<Spanned<String>>,
    pub time_step: Option<Spanned<String>>,
    pub dt: Option<Spanned<f32>>,
    pub cfl: Option<Spanned<f32>>,
    pub max_dt: Option<Spanned<f32>>,
    pub neighbours: Option<Spanned<String>>,
    pub sort_every: Option<u32>,
    pub neighbour_skin: Option<Spanned<f32>>,
    pub particle_shifting: Option<Spanned<f32>>,
    pub max_density_ratio: Option<Spanned<f32>>,
    pub max_energy_gain: Option<Spanned<f32>>,
    pub max_cfl: Option<Spanned<f32>>,
    pub model: Option<Spanned<String>>,
    pub pressure_force: Option<Spanned<String>>,
    pub density_kernel: Option<Spanned<String>>,
    pub gradient_kernel: Option<Spanned<String>>,
    pub viscous_form: Option<Spanned<String>>,
    pub density_form: Option<Spanned<String>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOutput {
    pub frames: Option<Spanned<u32>>,
    pub frame_time: Option<Spanned<f64>>,
    pub formats: Option<Spanned<Vec<Spanned<String>>>>,
    pub checkpoint_every: Option<Spanned<u32>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawEmitter {
    pub position: Vector,
    pub direction: Vector,
    pub speed: f32,
    pub radius: f32,
    pub start: Option<f32>,
    pub duration: Option<f32>,
    pub fluid: Option<Spanned<String>>,
}
