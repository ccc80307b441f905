//! A kernel named at run time, for code that lets its user choose one
//! (a scene file, a command-line flag) and then dispatches once to the
//! concrete, monomorphised [`SmoothingKernel`](crate::SmoothingKernel).

use crate::Profile;
use crate::profiles::{CubicSplineProfile, Poly6Profile, SpikyProfile, WendlandC2Profile};

/// The kernels a density sum or a pressure gradient can be built from.
/// (Müller's viscosity kernel is left out: its value is infinite at the
/// centre, so it serves only its Laplacian.)
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum KernelKind {
    /// [`Poly6`](crate::Poly6).
    Poly6,
    /// [`Spiky`](crate::Spiky).
    Spiky,
    /// [`CubicSpline`](crate::CubicSpline).
    CubicSpline,
    /// [`WendlandC2`](crate::WendlandC2).
    WendlandC2,
}

impl KernelKind {
    /// Every kind, in a fixed order.
    pub const ALL: [KernelKind; 4] = [
        KernelKind::Poly6,
        KernelKind::Spiky,
        KernelKind::CubicSpline,
        KernelKind::WendlandC2,
    ];

    /// The kernel's name, as its profile gives it: `"poly6"`, `"spiky"`,
    /// `"cubic-spline"`, `"wendland-c2"`.
    pub const fn name(self) -> &'static str {
        match self {
            KernelKind::Poly6 => Poly6Profile::NAME,
            KernelKind::Spiky => SpikyProfile::NAME,
            KernelKind::CubicSpline => CubicSplineProfile::NAME,
            KernelKind::WendlandC2 => WendlandC2Profile::NAME,
        }
    }

    /// The kind named `name` (one of [`name`](Self::name)'s answers).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// A small code for the kind (its index in [`ALL`](Self::ALL)), for
    /// code that passes the choice on as a number (a GPU shader constant).
    pub const fn code(self) -> u32 {
        self as u32
    }
}

impl std::fmt::Display for KernelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
