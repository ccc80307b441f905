//! `eddy render` and `eddy surface`: pictures and meshes of a run's
//! frames (or one frame), and the renderer `eddy run --render` draws each
//! frame with as it is written.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use eddy_io::{FrameMeta, read_pvd, read_vtp, write_mesh_obj, write_mesh_ply};
use eddy_scene::Scene;
use eddy_solvers::Particles;
use eddy_view::{
    BACKGROUND, Field, Image, Render, SurfaceParams, contact_sheet, reconstruct, write_apng,
};
use glam::Vec3;
use rayon::prelude::*;

use crate::BAD_INPUT;
use crate::frames::frame_name;

/// Exit code when a frame cannot be read or an image written.
const FAILED: u8 = 1;

/// The frames at `path`: a run's output folder (its `.pvd` series, else
/// its `frame_*.vtp` in order) or one `.vtp` file; and the run's name
/// where a series beside them gives one.
fn frames_at(path: &Path) -> Result<(Vec<PathBuf>, Option<String>), String> {
    let series_name = |dir: &Path| {
        let entries = std::fs::read_dir(dir).ok()?;
        let pvd = entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .find(|p| p.extension().is_some_and(|e| e == "pvd"))?;
        pvd.file_stem().map(|s| s.to_string_lossy().into_owned())
    };
    if path.is_file() {
        let name = path.parent().and_then(series_name);
        return Ok((vec![path.to_path_buf()], name));
    }
    if !path.is_dir() {
        return Err(format!("{} does not exist", path.display()));
    }
    let entries: Vec<PathBuf> = std::fs::read_dir(path)
        .map_err(|e| format!("{}: {e}", path.display()))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .collect();
    if let Some(pvd) = entries
        .iter()
        .find(|p| p.extension().is_some_and(|e| e == "pvd"))
    {
        let series = read_pvd(pvd).map_err(|e| e.to_string())?;
        let name = pvd.file_stem().map(|s| s.to_string_lossy().into_owned());
        return Ok((
            series.into_iter().map(|(_, f)| path.join(f)).collect(),
            name,
        ));
    }
    let mut frames: Vec<PathBuf> = entries
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "vtp"))
        .collect();
    frames.sort();
    if frames.is_empty() {
        return Err(format!(
            "{} holds no .vtp frames (a run writes them when its scene's output formats include \"vtk\")",
            path.display()
        ));
    }
    Ok((frames, None))
}

/// `x,y,z` as a point.
fn parse_point(text: &str) -> Result<Vec3, String> {
    let v: Vec<f32> = text
        .split(',')
        .map(|c| c.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("`{text}`: {e} (expected x,y,z)"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("`{text}`: expected three finite numbers x,y,z")),
    }
}

/// `lo,hi` as a colour range.
fn parse_range(text: &str) -> Result<(f32, f32), String> {
    let v: Vec<f32> = text
        .split(',')
        .map(|c| c.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("`{text}`: {e} (expected lo,hi)"))?;
    match v[..] {
        [lo, hi] if lo.is_finite() && hi.is_finite() && lo < hi => Ok((lo, hi)),
        _ => Err(format!(
            "`{text}`: expected two finite numbers lo,hi with lo < hi"
        )),
    }
}

/// `WIDTHxHEIGHT` in pixels.
fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{text}`: expected WIDTHxHEIGHT, e.g. 960x540"))?;
    let side = |s: &str| {
        s.trim()
            .parse::<u32>()
            .map_err(|e| format!("`{text}`: {e}"))
    };
    Ok((side(w)?, side(h)?))
}

/// `--field` by its name.
fn parse_field(text: &str) -> Result<Field, String> {
    text.parse()
}

/// The picture options `eddy render` and `eddy run --render` share.
#[derive(Debug, Clone, clap::Args)]
pub struct LookArgs {
    /// What the colours show: speed, density, pressure or fluid.
    #[arg(long, value_parser = parse_field, default_value = "speed")]
    pub field: Field,
    /// Image size, WIDTHxHEIGHT pixels.
    #[arg(long, value_parser = parse_size, default_value = "960x540")]
    pub size: (u32, u32),
    /// The field's values at the colour map's ends, lo,hi (default: the
    /// range over the frames drawn; for `eddy run --render`, the scene's
    /// scale: 0 to √(2 g H) for speed, hydrostatic pressure at the floor).
    #[arg(long, value_parser = parse_range, allow_hyphen_values = true)]
    pub range: Option<(f32, f32)>,
    /// The camera's position, x,y,z in m (default: framing the tank from
    /// the front, right and above).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// The point the camera looks at, x,y,z in m (default: the tank's
    /// centre).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// A particle's disc radius, m (default: half the initial spacing).
    #[arg(long)]
    pub radius: Option<f32>,
}

impl LookArgs {
    /// The render these options ask for, framing `bounds` (the tank) with
    /// discs `radius` wide where no flag says otherwise.
    fn render(
        &self,
        bounds: [Vec3; 2],
        range: (f32, f32),
        radius: f32,
        caption: Option<String>,
    ) -> Result<Render, String> {
        let range = self.range.unwrap_or(range);
        let radius = self.radius.unwrap_or(radius);
        let mut render =
            Render::framed(self.size, bounds, (self.field, range), radius, Some(bounds))
                .map_err(|e| e.to_string())?;
        let target = self.target.unwrap_or(0.5 * (bounds[0] + bounds[1]));
        match self.eye {
            Some(eye) if (eye - target).length() > 0.0 => {
                render.camera.eye = eye;
                render.camera.target = target;
            }
            Some(_) => return Err("--eye and --target must differ".into()),
            None if self.target.is_some() => {
                let from = render.camera.eye - render.camera.target;
                render.camera.target = target;
                render.camera.eye = target + from;
            }
            None => {}
        }
        render.caption = caption;
        Ok(render)
    }
}

/// Options of `eddy render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// A run's output folder, or one `.vtp` frame.
    path: PathBuf,
    #[command(flatten)]
    look: LookArgs,
    /// Where the PNGs go (default: `render/` in the run's folder, or
    /// beside the frame).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write `sheet.png`: up to 12 frames spread over the run, four
    /// to a row, at half size.
    #[arg(long)]
    sheet: bool,
    /// Also write `animation.png`: every frame, as an animated PNG that
    /// browsers play.
    #[arg(long)]
    animate: bool,
    /// Frames a second of the animation.
    #[arg(long, default_value = "20", value_parser = clap::value_parser!(u16).range(1..=100))]
    fps: u16,
}

/// Reads one frame, naming it in the error.
fn read(path: &Path) -> Result<(FrameMeta, Particles), String> {
    read_vtp(path).map_err(|e| format!("cannot read the frame {e}"))
}

/// The bounds of the particles' positions (`None`: none finite).
fn particle_bounds(p: &Particles) -> Option<[Vec3; 2]> {
    let finite = p.positions.iter().filter(|x| x.is_finite());
    let lo = finite.clone().copied().reduce(Vec3::min)?;
    let hi = finite.copied().reduce(Vec3::max)?;
    Some([lo, hi])
}

/// A command's outcome as its exit code, printing the error.
fn finish(outcome: Result<(), (u8, String)>) -> ExitCode {
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, message)) => {
            eprintln!("error: {message}");
            ExitCode::from(code)
        }
    }
}

/// Where a command's files go by default: `sub/` in a run's folder, or
/// beside a frame file.
fn default_out(path: &Path, sub: &str) -> PathBuf {
    if path.is_dir() {
        path.join(sub)
    } else {
        path.parent().unwrap_or(Path::new(".")).to_path_buf()
    }
}

/// Runs `eddy render`.
pub fn render(args: &RenderArgs) -> ExitCode {
    finish(draw_frames(args))
}

fn draw_frames(args: &RenderArgs) -> Result<(), (u8, String)> {
    let bad = |m: String| (BAD_INPUT, m);
    let failed = |m: String| (FAILED, m);
    let (frames, name) = frames_at(&args.path).map_err(bad)?;
    // First pass: what frames them all alike (the tank, else where the
    // particles went), the disc size and the colour range over the run.
    let mut bounds: Option<[Vec3; 2]> = None;
    let mut spacing: Option<f32> = None;
    let mut range: Option<(f32, f32)> = None;
    let mut tank = None;
    let needs_range = args.look.range.is_none() && !args.look.field.is_categorical();
    for (k, file) in frames.iter().enumerate() {
        if k > 0 && !needs_range && (tank.is_some() && spacing.is_some()) {
            break;
        }
        let (meta, particles) = read(file).map_err(failed)?;
        tank = tank.or(meta.tank);
        spacing = spacing.or(meta.spacing);
        if let Some([lo, hi]) = particle_bounds(&particles) {
            bounds = Some(bounds.map_or([lo, hi], |[a, b]| [a.min(lo), b.max(hi)]));
        }
        if needs_range {
            let r = args
                .look
                .field
                .range_of(&args.look.field.values(&particles));
            range = Some(range.map_or(r, |(a, b)| (a.min(r.0), b.max(r.1))));
        }
    }
    let bounds = tank
        .or(bounds)
        .ok_or_else(|| bad("the frames hold no particles to frame".into()))?;
    // Without a recorded spacing: the spacing of the particles filling
    // their box (a fair guess for a block of fluid).
    let radius = spacing.map_or_else(
        || {
            let extent = (bounds[1] - bounds[0]).max(Vec3::splat(1e-6));
            0.5 * (extent.x * extent.y * extent.z / 1000.0).cbrt()
        },
        |s| 0.5 * s,
    );
    let render = args
        .look
        .render(bounds, range.unwrap_or((0.0, 1.0)), radius, name)
        .map_err(bad)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&args.path, "render"));
    std::fs::create_dir_all(&out)
        .map_err(|e| failed(format!("cannot create {}: {e}", out.display())))?;
    let keep = args.sheet || args.animate;
    // Frames are drawn on every core, each read, drawn and written on
    // its own (the images kept, in order, only for a sheet or animation).
    let drawn: Vec<Result<Option<Image>, (u8, String)>> = frames
        .par_iter()
        .map(|file| {
            let (meta, particles) = read(file).map_err(failed)?;
            let image = render.draw(&particles, meta.time);
            let stem = file
                .file_stem()
                .map_or_else(|| "frame".into(), |s| s.to_string_lossy().into_owned());
            let png = out.join(format!("{stem}.png"));
            image.write_png(&png).map_err(|e| failed(e.to_string()))?;
            Ok(keep.then_some(image))
        })
        .collect();
    let mut images = Vec::new();
    for d in drawn {
        images.extend(d?);
    }
    let written = frames.len();
    let (lo, hi) = render.range;
    let what = if render.field.is_categorical() {
        "by fluid".to_string()
    } else {
        format!(
            "{} from {} to {}",
            render.field.label(),
            eddy_view::tick(lo),
            eddy_view::tick(hi)
        )
    };
    println!("rendered {written} frames ({what}) into {}", out.display());
    if args.sheet {
        let picked = spread(&images, 12);
        let sheet = contact_sheet(&picked, 4, 2, BACKGROUND).map_err(|e| failed(e.to_string()))?;
        let path = out.join("sheet.png");
        sheet.write_png(&path).map_err(|e| failed(e.to_string()))?;
        println!("wrote {}", path.display());
    }
    if args.animate {
        let path = out.join("animation.png");
        write_apng(&path, &images, args.fps).map_err(|e| failed(e.to_string()))?;
        println!(
            "wrote {} ({} frames at {} a second)",
            path.display(),
            images.len(),
            args.fps
        );
    }
    Ok(())
}

/// Up to `n` of `images`, evenly spread from the first to the last.
fn spread(images: &[Image], n: usize) -> Vec<Image> {
    if images.len() <= n {
        return images.to_vec();
    }
    (0..n)
        .map(|k| images[k * (images.len() - 1) / (n - 1)].clone())
        .collect()
}

/// What `eddy run --render` draws each frame with.
pub struct RunRenderer {
    render: Render,
    dir: PathBuf,
}

impl RunRenderer {
    /// The renderer of `scene`'s frames into `out/render/`, framing
    /// `tank`, the colours over the scene's own scale unless `look` gives
    /// a range (the range over the run is not known until it ends).
    ///
    /// # Errors
    /// If the options are invalid or the folder cannot be made.
    pub fn new(
        scene: &Scene,
        tank: Option<[Vec3; 2]>,
        look: &LookArgs,
        out: &Path,
    ) -> Result<Self, String> {
        let setup = &scene.setup;
        let bounds =
            tank.ok_or("the scene has nothing to frame (no particles, emitters or walls)")?;
        let g = setup.gravity.length();
        // The height the fluid can fall through, along gravity.
        let height = if g > 0.0 {
            (bounds[1] - bounds[0]).dot(setup.gravity.abs() / g)
        } else {
            0.0
        };
        let fastest = scene
            .particles
            .velocities
            .iter()
            .map(|v| v.length())
            .chain(setup.emitters.iter().map(|e| e.speed))
            .fold(0.0, f32::max);
        let rho = setup.fluid.rest_density;
        let range = match look.field {
            Field::Speed => (0.0, (2.0 * g * height).sqrt().max(fastest).max(0.1)),
            Field::Density => (0.98 * rho, 1.02 * rho),
            Field::Pressure => (0.0, (rho * g * height).max(1.0)),
            Field::Fluid => (0.0, 1.0),
        };
        let render = look.render(bounds, range, 0.5 * setup.spacing, Some(scene.name.clone()))?;
        let dir = out.join("render");
        std::fs::create_dir_all(&dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        Ok(RunRenderer { render, dir })
    }

    /// Draws frame `k`, `particles` at `time`, to `render/frame_kkkk.png`.
    ///
    /// # Errors
    /// If the image cannot be written.
    pub fn draw(&self, k: u32, particles: &Particles, time: f64) -> Result<(), String> {
        let path = self.dir.join(format!("{}.png", frame_name(k)));
        self.render
            .draw(particles, time)
            .write_png(&path)
            .map_err(|e| e.to_string())
    }
}

/// Options of `eddy surface`.
#[derive(Debug, clap::Args)]
pub struct SurfaceArgs {
    /// A run's output folder, or one `.vtp` frame.
    path: PathBuf,
    /// Mesh format: ply (binary) or obj (text).
    #[arg(long, value_parser = ["ply", "obj"], default_value = "ply")]
    format: String,
    /// Where the meshes go (default: `surface/` in the run's folder, or
    /// beside the frame).
    #[arg(long)]
    out: Option<PathBuf>,
    /// A particle's radius, m (default: half the frame's initial spacing).
    #[arg(long)]
    radius: Option<f32>,
    /// The kernel's support, in particle radii.
    #[arg(long, default_value = "4")]
    support: f32,
    /// The marching-cubes cell, in particle radii (smaller: finer and
    /// slower).
    #[arg(long, default_value = "0.75")]
    cube: f32,
    /// The surface is where the density is this fraction of the rest
    /// density.
    #[arg(long, default_value = "0.6")]
    threshold: f32,
}

/// Runs `eddy surface`.
pub fn surface(args: &SurfaceArgs) -> ExitCode {
    finish(mesh_frames(args))
}

fn mesh_frames(args: &SurfaceArgs) -> Result<(), (u8, String)> {
    let bad = |m: String| (BAD_INPUT, m);
    let failed = |m: String| (FAILED, m);
    let (frames, _) = frames_at(&args.path).map_err(bad)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&args.path, "surface"));
    std::fs::create_dir_all(&out)
        .map_err(|e| failed(format!("cannot create {}: {e}", out.display())))?;
    let start = std::time::Instant::now();
    let mut open = 0;
    for file in &frames {
        let (meta, particles) = read(file).map_err(failed)?;
        let radius = match (args.radius, meta.spacing) {
            (Some(r), _) => r,
            (None, Some(s)) => 0.5 * s,
            (None, None) => {
                return Err(bad(format!(
                    "{} does not record its particle spacing; give the radius with --radius",
                    file.display()
                )));
            }
        };
        let params = SurfaceParams {
            particle_radius: radius,
            support: args.support * radius,
            cube_size: args.cube * radius,
            iso_threshold: args.threshold,
        };
        let mesh = reconstruct(&particles.positions, &params).map_err(|e| bad(e.to_string()))?;
        let stem = file
            .file_stem()
            .map_or_else(|| "frame".into(), |s| s.to_string_lossy().into_owned());
        let path = out.join(format!("{stem}.{}", args.format));
        match args.format.as_str() {
            "obj" => write_mesh_obj(&path, &mesh),
            _ => write_mesh_ply(&path, &mesh),
        }
        .map_err(|e| failed(e.to_string()))?;
        if !mesh.is_closed() {
            open += 1;
        }
        println!(
            "{}: {} particles, {} triangles, {:.4} m³ enclosed{}",
            path.display(),
            particles.len(),
            mesh.triangles.len(),
            mesh.volume(),
            if mesh.is_closed() {
                ""
            } else {
                " (not closed)"
            }
        );
    }
    println!(
        "{} surfaces in {:.1} s into {}{}",
        frames.len(),
        start.elapsed().as_secs_f64(),
        out.display(),
        if open > 0 {
            format!("; {open} not closed")
        } else {
            String::new()
        }
    );
    Ok(())
}
