//! External force fields, applied directly to particles (no SPH sum).

use glam::Vec3;

/// An external acceleration field. Gravity is separate (a setup constant).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ForceField {
    /// The same acceleration everywhere, m/s².
    Uniform {
        /// The acceleration.
        acceleration: Vec3,
    },
    /// Müller 2003's swirl (Fig. 3): a rotational field about an axis,
    /// `a = strength · axis × (x − centre)`, tangential and growing with the
    /// distance from the axis, as a stirrer drives a glass of water.
    Vortex {
        /// A point on the axis.
        centre: Vec3,
        /// The axis direction (unit).
        axis: Vec3,
        /// Angular acceleration, 1/s².
        strength: f32,
        /// Beyond this distance from the axis the field is zero, m.
        radius: f32,
    },
}

impl ForceField {
    /// The field's acceleration at `x`.
    #[inline]
    pub fn acceleration(&self, x: Vec3) -> Vec3 {
        match *self {
            ForceField::Uniform { acceleration } => acceleration,
            ForceField::Vortex {
                centre,
                axis,
                strength,
                radius,
            } => {
                let r = x - centre;
                let radial = r - axis * r.dot(axis);
                if radial.length_squared() > radius * radius {
                    Vec3::ZERO
                } else {
                    strength * axis.cross(r)
                }
            }
        }
    }
}

/// The sum of all fields at `x`.
#[inline]
pub fn field_acceleration(fields: &[ForceField], x: Vec3) -> Vec3 {
    fields.iter().map(|f| f.acceleration(x)).sum()
}
