//! See an Eddy fluid without ParaView: point-splat renders on the CPU
//! ([`Render`]: depth-tested, sphere-shaded discs coloured by a
//! [`Field`], with the time and a colour bar), PNG stills, animated PNGs
//! and contact sheets ([`Image`], [`write_apng`], [`contact_sheet`]), and
//! the fluid's surface as a triangle mesh ([`reconstruct`], by
//! splashsurf_lib's marching cubes over the SPH density), which
//! `eddy_io` writes as PLY or OBJ.
//!
//! It reads particles (`eddy_solvers::Particles`, from a running
//! simulation or a frame read back by `eddy_io::read_vtp`) and knows
//! nothing of scenes or backends: `eddy render`, `eddy surface` and
//! `eddy run --render` are its front ends.
//!
//! # Example
//!
//! ```
//! use eddy_solvers::Particles;
//! use eddy_view::{Field, Render, SurfaceParams, reconstruct};
//! use glam::Vec3;
//!
//! // A small block of fluid, moving faster towards the top.
//! let dx = 0.05;
//! let positions: Vec<Vec3> = (0..512)
//!     .map(|k| Vec3::new((k % 8) as f32, (k / 8 % 8) as f32, (k / 64) as f32) * dx)
//!     .collect();
//! let velocities = positions.iter().map(|p| Vec3::new(p.y, 0.0, 0.0)).collect();
//! let particles = Particles::new(positions, velocities);
//!
//! let speeds = Field::Speed.values(&particles);
//! let bounds = [Vec3::ZERO, Vec3::splat(0.35)];
//! let range = Field::Speed.range_of(&speeds);
//! let render = Render::framed((320, 200), bounds, (Field::Speed, range), 0.5 * dx, Some(bounds))?;
//! let image = render.draw(&particles, 0.25);
//! assert_eq!((image.width, image.height), (320, 200));
//! let png = image.to_png()?;
//! assert_eq!(&png[1..4], b"PNG");
//!
//! let mesh = reconstruct(&particles.positions, &SurfaceParams::for_spacing(dx))?;
//! assert!(mesh.is_closed());
//! # Ok::<(), eddy_view::ViewError>(())
//! ```

mod colour;
mod image;
mod render;
mod surface;
mod text;

pub use colour::{FLUID_COLOURS, Field, colour_of, fluid_colour, viridis};
pub use image::{Image, contact_sheet, write_apng};
pub use render::{BACKGROUND, Camera, Render, tick};
pub use surface::{SurfaceParams, reconstruct};
pub use text::{draw_text, text_width};

/// What can go wrong seeing a fluid.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// A setting or input that cannot be drawn or meshed, and why.
    #[error("{0}")]
    Input(String),
    /// A file could not be written (or read).
    #[error(transparent)]
    Io(#[from] eddy_io::IoError),
    /// The PNG encoder failed.
    #[error("PNG encoding: {0}")]
    Png(#[from] png::EncodingError),
    /// splashsurf_lib could not reconstruct the surface.
    #[error("surface reconstruction: {0}")]
    Surface(String),
}
