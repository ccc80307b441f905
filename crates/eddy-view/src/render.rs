//! Point splatting: each particle a depth-tested, sphere-shaded disc seen
//! through a pinhole camera, fogged by depth, with the tank's edges, the
//! time and a colour bar drawn over.

use eddy_solvers::Particles;
use glam::Vec3;

use crate::colour::{Field, colour_of, fluid_colour, viridis};
use crate::text::{draw_text, text_width};
use crate::{Image, ViewError};

/// A pinhole camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Where it is, m.
    pub eye: Vec3,
    /// The point at the image's centre, m.
    pub target: Vec3,
    /// Which way is up in the image (need not be exactly perpendicular to
    /// the view).
    pub up: Vec3,
    /// The vertical field of view, degrees.
    pub fov_y_degrees: f32,
}

impl Camera {
    /// The direction a framed camera looks from (target to eye): in
    /// front (+z), a little to the right (+x) and above (+y, the scenes'
    /// up), so a tank's floor, front and one side are all in view.
    pub const VIEW_FROM: Vec3 = Vec3::new(0.45, 0.55, 1.0);

    /// The vertical field of view of a framed camera, degrees.
    pub const FOV_Y_DEGREES: f32 = 35.0;

    /// A camera at `eye` looking at `target`, +y up.
    pub fn looking_at(eye: Vec3, target: Vec3) -> Camera {
        Camera {
            eye,
            target,
            up: Vec3::Y,
            fov_y_degrees: Self::FOV_Y_DEGREES,
        }
    }

    /// The camera that looks from `from` (target to eye; `VIEW_FROM`
    /// when `None`) at the box `[min, max]`'s centre, just far enough away
    /// that all eight corners are inside a view `aspect` (width / height)
    /// wide, with a small margin.
    pub fn framing([min, max]: [Vec3; 2], aspect: f32, from: Option<Vec3>) -> Camera {
        let centre = 0.5 * (min + max);
        let d = from
            .unwrap_or(Self::VIEW_FROM)
            .try_normalize()
            .unwrap_or(Vec3::Z);
        let mut camera = Camera::looking_at(centre + d, centre);
        let (right, up, _) = camera.basis();
        let tan_y = (0.5 * Self::FOV_Y_DEGREES.to_radians()).tan();
        let tan_x = tan_y * aspect.max(1e-3);
        let mut distance: f32 = 0.0;
        for k in 0..8 {
            let corner = Vec3::new(
                if k & 1 == 0 { min.x } else { max.x },
                if k & 2 == 0 { min.y } else { max.y },
                if k & 4 == 0 { min.z } else { max.z },
            ) - centre;
            // The corner's depth is distance − corner·d; it is in view
            // when |corner·right| ≤ depth tan_x, and likewise upwards.
            let need =
                corner.dot(d) + (corner.dot(right).abs() / tan_x).max(corner.dot(up).abs() / tan_y);
            distance = distance.max(need);
        }
        let size = (max - min).length().max(1e-6);
        camera.eye = centre + d * (distance * 1.08).max(0.1 * size);
        camera
    }

    /// The camera's right, up and backward unit vectors (a right-handed
    /// frame; it looks along −backward).
    fn basis(&self) -> (Vec3, Vec3, Vec3) {
        let back = (self.eye - self.target).try_normalize().unwrap_or(Vec3::Z);
        let right = self.up.cross(back).try_normalize().unwrap_or(Vec3::X);
        (right, back.cross(right), back)
    }
}

/// How to draw frames: the image, the camera, and what the colours mean.
#[derive(Debug, Clone, PartialEq)]
pub struct Render {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// The camera.
    pub camera: Camera,
    /// What the colours show.
    pub field: Field,
    /// The field's values at the colour map's ends (ignored for
    /// categorical fields).
    pub range: (f32, f32),
    /// A particle's radius, m (half the spacing fills the fluid).
    pub radius: f32,
    /// The tank, whose edges are drawn (`None`: none).
    pub tank: Option<[Vec3; 2]>,
    /// A line of text under the time (a scene's name, say).
    pub caption: Option<String>,
    /// Whether to draw the time, caption and colour bar.
    pub overlay: bool,
}

/// A camera's projection onto the plot area.
struct Projection {
    eye: Vec3,
    right: Vec3,
    up: Vec3,
    back: Vec3,
    /// The focal length, pixels.
    focal: f32,
    /// The plot area's centre, pixels.
    centre: (f32, f32),
    /// Nearer than this is behind the camera, m.
    near: f32,
}

impl Projection {
    /// Camera coordinates: right, up, and depth in front of the eye.
    fn camera(&self, x: Vec3) -> Vec3 {
        let r = x - self.eye;
        Vec3::new(r.dot(self.right), r.dot(self.up), -r.dot(self.back))
    }

    /// The pixel position of a point in camera coordinates.
    fn screen(&self, c: Vec3) -> (f32, f32) {
        (
            self.centre.0 + self.focal * c.x / c.z,
            self.centre.1 - self.focal * c.y / c.z,
        )
    }
}

/// The background, and the colour depth fogs towards.
pub const BACKGROUND: [u8; 3] = [24, 27, 33];
/// The overlay's text.
const INK: [u8; 3] = [235, 235, 235];
/// The tank's edges.
const EDGE: [u8; 3] = [120, 126, 138];
/// The light, in camera coordinates (right, up, towards the viewer):
/// from the upper left, behind the viewer.
const LIGHT: Vec3 = Vec3::new(-0.4, 0.6, 0.7);
/// The fraction of a disc's colour the light does not change.
const AMBIENT: f32 = 0.3;
/// How far the farthest particle is faded towards the background.
const FOG: f32 = 0.5;

impl Render {
    /// A `width × height` render of `field` over `range`, its camera
    /// framing `bounds`, discs of `radius`, the tank's edges drawn if one
    /// is given.
    ///
    /// # Errors
    /// If the size is zero, the radius is not positive or the bounds are
    /// not finite.
    pub fn framed(
        (width, height): (u32, u32),
        bounds: [Vec3; 2],
        (field, range): (Field, (f32, f32)),
        radius: f32,
        tank: Option<[Vec3; 2]>,
    ) -> Result<Render, ViewError> {
        if width < 16 || height < 16 || width > 16384 || height > 16384 {
            return Err(ViewError::Input(format!(
                "image size {width}×{height}: each side must be 16 to 16384 pixels"
            )));
        }
        if !(radius.is_finite() && radius > 0.0) {
            return Err(ViewError::Input(format!(
                "particle radius {radius} must be above zero"
            )));
        }
        if !(bounds[0].is_finite() && bounds[1].is_finite()) {
            return Err(ViewError::Input(
                "the bounds to frame are not finite".into(),
            ));
        }
        let mut render = Render {
            width,
            height,
            camera: Camera::looking_at(Vec3::Z, Vec3::ZERO),
            field,
            range,
            radius,
            tank,
            caption: None,
            overlay: true,
        };
        render.frame(bounds, None);
        Ok(render)
    }

    /// Points the camera at `bounds` from `from` (see
    /// [`Camera::framing`]) for the part of the image the particles are
    /// drawn in: call it again after turning the overlay on or off.
    pub fn frame(&mut self, bounds: [Vec3; 2], from: Option<Vec3>) {
        let (w, h) = self.plot_size();
        self.camera = Camera::framing(bounds, w as f32 / h as f32, from);
    }

    /// The legend's width on the right, pixels (none without the overlay).
    fn legend_width(&self) -> u32 {
        if self.overlay {
            (self.width / 6).clamp(90, 180).min(self.width / 2)
        } else {
            0
        }
    }

    /// The part of the image the particles are drawn in (left of the
    /// legend).
    fn plot_size(&self) -> (u32, u32) {
        (self.width - self.legend_width(), self.height)
    }

    /// The pinhole projection of the camera onto the plot area.
    fn projection(&self) -> Projection {
        let (pw, ph) = self.plot_size();
        let (right, up, back) = self.camera.basis();
        let eye = self.camera.eye;
        Projection {
            eye,
            right,
            up,
            back,
            focal: 0.5 * ph as f32 / (0.5 * self.camera.fov_y_degrees.to_radians()).tan(),
            centre: (0.5 * pw as f32, 0.5 * ph as f32),
            near: 1e-4 * (self.camera.target - eye).length().max(1e-6),
        }
    }

    /// Draws `particles` at `time`.
    pub fn draw(&self, particles: &Particles, time: f64) -> Image {
        let mut image = Image::filled(self.width, self.height, BACKGROUND);
        let (pw, ph) = self.plot_size();
        let view = self.projection();
        let (focal, near) = (view.focal, view.near);
        let to_camera = |x: Vec3| view.camera(x);
        let screen = |c: Vec3| view.screen(c);
        let values = self.field.values(particles);
        let seen: Vec<(Vec3, f32)> = particles
            .positions
            .iter()
            .zip(&values)
            .map(|(&x, &v)| (to_camera(x), v))
            .filter(|(c, _)| c.z > near && c.is_finite())
            .collect();
        let (z_lo, z_hi) = seen
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), (c, _)| {
                (lo.min(c.z), hi.max(c.z))
            });
        let light = LIGHT.normalize();
        let background = BACKGROUND.map(f32::from);
        let mut depth = vec![f32::INFINITY; (pw * ph) as usize];
        for &(c, value) in &seen {
            let (sx, sy) = screen(c);
            let rs = focal * self.radius / c.z;
            if sx + rs < 0.0 || sy + rs < 0.0 || sx - rs > pw as f32 || sy - rs > ph as f32 {
                continue;
            }
            let base = colour_of(self.field, value, self.range);
            let fog = if z_hi > z_lo {
                FOG * (c.z - z_lo) / (z_hi - z_lo)
            } else {
                0.0
            };
            let x0 = (sx - rs).floor().max(0.0) as u32;
            let x1 = ((sx + rs).ceil().max(0.0) as u32).min(pw);
            let y0 = (sy - rs).floor().max(0.0) as u32;
            let y1 = ((sy + rs).ceil().max(0.0) as u32).min(ph);
            // A disc of at least a pixel's width, so far particles show.
            let rs = rs.max(0.5);
            for py in y0..y1 {
                for px in x0..x1 {
                    let dx = (px as f32 + 0.5 - sx) / rs;
                    let dy = (py as f32 + 0.5 - sy) / rs;
                    let d2 = dx * dx + dy * dy;
                    if d2 > 1.0 {
                        continue;
                    }
                    // The sphere's surface under this pixel.
                    let nz = (1.0 - d2).sqrt();
                    let z = c.z - self.radius * nz;
                    let k = (py * pw + px) as usize;
                    if z >= depth[k] {
                        continue;
                    }
                    depth[k] = z;
                    let lit =
                        AMBIENT + (1.0 - AMBIENT) * Vec3::new(dx, -dy, nz).dot(light).max(0.0);
                    image.pixels[(py * self.width + px) as usize] = std::array::from_fn(|i| {
                        let shaded = 255.0 * base[i] * lit;
                        (shaded * (1.0 - fog) + background[i] * fog)
                            .round()
                            .clamp(0.0, 255.0) as u8
                    });
                }
            }
        }
        if let Some(tank) = self.tank {
            self.draw_edges(&mut image, &depth, tank, &view);
        }
        if self.overlay {
            self.draw_overlay(&mut image, particles, time);
        }
        image
    }

    /// The tank's twelve edges, hidden where particles are in front.
    fn draw_edges(
        &self,
        image: &mut Image,
        depth: &[f32],
        [min, max]: [Vec3; 2],
        view: &Projection,
    ) {
        let (pw, ph) = self.plot_size();
        let corner = |k: usize| {
            Vec3::new(
                if k & 1 == 0 { min.x } else { max.x },
                if k & 2 == 0 { min.y } else { max.y },
                if k & 4 == 0 { min.z } else { max.z },
            )
        };
        for a in 0..8 {
            for bit in [1, 2, 4] {
                if a & bit != 0 {
                    continue;
                }
                let (ca, cb) = (view.camera(corner(a)), view.camera(corner(a | bit)));
                if ca.z <= view.near || cb.z <= view.near {
                    continue;
                }
                let ((ax, ay), (bx, by)) = (view.screen(ca), view.screen(cb));
                let steps = (bx - ax).abs().max((by - ay).abs()).ceil().clamp(1.0, 1e5) as u32;
                for s in 0..=steps {
                    let t = s as f32 / steps as f32;
                    let (x, y) = (ax + (bx - ax) * t, ay + (by - ay) * t);
                    // Perspective-correct depth along the edge.
                    let z = 1.0 / ((1.0 - t) / ca.z + t / cb.z);
                    if x < 0.0 || y < 0.0 || x >= pw as f32 || y >= ph as f32 {
                        continue;
                    }
                    let (px, py) = (x as u32, y as u32);
                    if z < depth[(py * pw + px) as usize] {
                        image.blend(i64::from(px), i64::from(py), EDGE, 0.9);
                    }
                }
            }
        }
    }

    /// The time, the caption and the colour bar (or the fluids' swatches).
    fn draw_overlay(&self, image: &mut Image, particles: &Particles, time: f64) {
        let size = (self.height as f32 / 30.0).clamp(11.0, 28.0);
        draw_text(
            image,
            (0.6 * size, 1.4 * size),
            size,
            &format!("t = {time:.3} s"),
            INK,
        );
        if let Some(caption) = &self.caption {
            draw_text(image, (0.6 * size, 2.7 * size), 0.8 * size, caption, INK);
        }
        let legend = self.legend_width() as f32;
        let small = 0.75 * size;
        let x_bar = self.width as f32 - legend + 0.15 * legend;
        let title = self.field.label();
        let title_x = (self.width as f32 - text_width(title, small) - 0.3 * size).min(x_bar);
        let top = 0.15 * self.height as f32;
        draw_text(image, (title_x, top - 0.6 * size), small, title, INK);
        if self.field.is_categorical() {
            let count = particles
                .phases
                .iter()
                .copied()
                .max()
                .map_or(1, |k| usize::from(k) + 1);
            for k in 0..count.min(8) {
                let y = top + k as f32 * 1.4 * size;
                let swatch = fluid_colour(k).map(|c| (255.0 * c).round() as u8);
                fill_rect(image, (x_bar, y), (size, size), swatch);
                draw_text(
                    image,
                    (x_bar + 1.4 * size, y + 0.85 * size),
                    small,
                    &format!("fluid {k}"),
                    INK,
                );
            }
            return;
        }
        let (lo, hi) = self.range;
        let bottom = 0.85 * self.height as f32;
        let bar_w = (0.12 * legend).max(8.0);
        for y in top as u32..bottom as u32 {
            let t = (bottom - y as f32) / (bottom - top);
            let c = viridis(t).map(|c| (255.0 * c).round() as u8);
            fill_rect(image, (x_bar, y as f32), (bar_w, 1.0), c);
        }
        for (t, v) in [(0.0, lo), (0.5, 0.5 * (lo + hi)), (1.0, hi)] {
            let y = bottom - t * (bottom - top);
            fill_rect(image, (x_bar + bar_w, y), (0.3 * size, 1.0), INK);
            draw_text(
                image,
                (x_bar + bar_w + 0.45 * size, y + 0.35 * small),
                small,
                &tick(v),
                INK,
            );
        }
    }
}

/// Fills the rectangle with top left `(x, y)` and size `(w, h)`.
fn fill_rect(image: &mut Image, (x, y): (f32, f32), (w, h): (f32, f32), colour: [u8; 3]) {
    for py in y.round() as i64..(y + h).round() as i64 {
        for px in x.round() as i64..(x + w).round() as i64 {
            image.blend(px, py, colour, 1.0);
        }
    }
}

/// A colour-bar label: three significant figures, exponent form outside
/// 0.01 to 10⁴.
pub fn tick(v: f32) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-2..1e4).contains(&a) {
        format!("{v:.2e}")
    } else {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    }
}
