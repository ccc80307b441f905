//! Scene files: TOML in, a validated [`Setup`](eddy_solvers::Setup) and the
//! [`Particles`](eddy_solvers::Particles) it starts from out.
//! It neither runs simulations nor writes output (the `eddy` command and
//! `eddy-io` do).
//!
//! A scene describes the fluid (parameters; blocks and spheres filled at
//! its spacing), the tank and extra walls, force fields, the simulation
//! (gravity, integrator, time step, neighbour structure) and the output
//! (frame count, frame interval, formats). It is checked once: every
//! mistake — a syntax error, an unknown key, a wrong type, a missing
//! field, a value out of range, a block outside the tank — is a
//! [`SceneError`] naming the file, line and column and what was expected,
//! and displays the source line with a caret under the mistake.
//!
//! The built-in scenes ([`BUILTINS`]) are TOML files inside this crate
//! (`scenes/`), for users to copy.
//!
//! # Example
//!
//! ```
//! let scene = eddy_scene::Scene::parse(r#"
//!     [fluid]
//!     spacing = 0.02
//!     blocks = [{ min = [0, 0, 0], max = [0.2, 0.4, 0.2] }]
//!
//!     [tank]
//!     min = [0, 0, 0]
//!     max = [0.8, 0.6, 0.2]
//! "#, "column.toml")?;
//! assert_eq!(scene.particles.len(), 10 * 20 * 10);
//!
//! let err = eddy_scene::Scene::parse("[fluid]\nspacing = -0.02\n", "bad.toml").unwrap_err();
//! assert_eq!((err.line, err.column), (2, 11));
//! assert!(err.to_string().contains("greater than zero"));
//! # Ok::<(), eddy_scene::SceneError>(())
//! ```

mod build;
mod error;
mod schema;
mod suggest;

use std::path::Path;

pub use build::{MAX_PARTICLES, MAX_STEPS, estimated_steps};
pub use error::{LoadError, SceneError};

/// An output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// VTK XML PolyData (`.vtp`) frames and a `.pvd` series, for ParaView.
    Vtk,
    /// PLY point clouds, for Blender and MeshLab.
    Ply,
    /// A CSV of per-frame statistics.
    Csv,
}

/// What to write and how often.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSpec {
    /// Frames to write after the start (frame 0, the start, is written too;
    /// the run ends at `frames × frame_time`).
    pub frames: u32,
    /// Simulated seconds between frames.
    pub frame_time: f64,
    /// Formats to write.
    pub formats: Vec<Format>,
    /// Save a checkpoint every this many frames (and after the last).
    pub checkpoint_every: u32,
}

/// A validated scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Its name.
    pub name: String,
    /// One line about it.
    pub description: String,
    /// What the solver runs.
    pub setup: eddy_solvers::Setup,
    /// The particles the run starts from (the blocks, spheres and tanks'
    /// fillings; emitters add theirs as the run goes).
    pub particles: eddy_solvers::Particles,
    /// What to write.
    pub output: OutputSpec,
    /// The TOML it was read from.
    pub source: String,
    /// What is valid but likely not what was meant (e.g. a start near the
    /// speed of sound), for the user to see before running.
    pub warnings: Vec<String>,
}

/// The built-in scenes: `(name, TOML source)`.
pub const BUILTINS: [(&str, &str); 5] = [
    ("dam-break", include_str!("../scenes/dam-break.toml")),
    (
        "drop-into-tank",
        include_str!("../scenes/drop-into-tank.toml"),
    ),
    (
        "pour-into-tank",
        include_str!("../scenes/pour-into-tank.toml"),
    ),
    ("swirl", include_str!("../scenes/swirl.toml")),
    ("tank-at-rest", include_str!("../scenes/tank-at-rest.toml")),
];

/// Keys that moved out of the table they once sat in, and where they live
/// now (an old scene file gets told, not only refused).
const MOVED_KEYS: [(&str, &str); 1] = [(
    "pressure_force",
    "is a [simulation] key now: one pressure force for the whole run, beside `model`",
)];

/// The largest scene file read: scenes are a few kilobytes; anything near
/// this is not a scene.
pub const MAX_SCENE_BYTES: u64 = 4 << 20;

/// A scene file's text: only a regular file (not a device such as
/// `/dev/zero` or a FIFO, which could be read forever or block), of at
/// most [`MAX_SCENE_BYTES`].
fn read_scene_file(path: &Path) -> std::io::Result<String> {
    use std::io::Read;
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file",
        ));
    }
    let mut text = String::new();
    std::fs::File::open(path)?
        .take(MAX_SCENE_BYTES + 1)
        .read_to_string(&mut text)?;
    if text.len() as u64 > MAX_SCENE_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "larger than {} MiB: not a scene file",
                MAX_SCENE_BYTES >> 20
            ),
        ));
    }
    Ok(text)
}

/// What differs between two [`Scene::identity`]s, one line a key
/// (`[simulation] dt: 0.0005 → 0.001`); empty when they describe the same
/// run.
pub fn identity_changes(saved: &str, current: &str) -> Vec<String> {
    let parse = |s: &str| toml::from_str::<toml::Table>(s).unwrap_or_default();
    let (a, b) = (parse(saved), parse(current));
    let mut changes = Vec::new();
    let show = |v: Option<&toml::Value>| {
        let text = v.map_or_else(|| "(absent)".to_owned(), |v| v.to_string());
        if text.chars().count() > 60 {
            format!("{}…", text.chars().take(60).collect::<String>())
        } else {
            text
        }
    };
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    for key in keys {
        match (a.get(key), b.get(key)) {
            (Some(toml::Value::Table(x)), Some(toml::Value::Table(y))) => {
                let mut inner: Vec<&String> = x.keys().chain(y.keys()).collect();
                inner.sort();
                inner.dedup();
                for k in inner {
                    if x.get(k) != y.get(k) {
                        changes.push(format!(
                            "[{key}] {k}: {} → {}",
                            show(x.get(k)),
                            show(y.get(k))
                        ));
                    }
                }
            }
            (x, y) if x != y => changes.push(format!("{key}: {} → {}", show(x), show(y))),
            _ => {}
        }
    }
    changes
}

impl Scene {
    /// The fewest steps its run can take (see [`estimated_steps`]).
    pub fn estimated_steps(&self) -> f64 {
        let run_time = f64::from(self.output.frames) * self.output.frame_time;
        estimated_steps(&self.setup, run_time)
    }

    /// Parses and validates a scene from TOML source; `file` names it in errors.
    ///
    /// # Errors
    /// The first mistake, located.
    pub fn parse(source: &str, file: &str) -> Result<Scene, SceneError> {
        let raw: schema::RawScene = toml::from_str(source).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            let mut message = suggest::did_you_mean(e.message().trim());
            // Keys that moved to another table say where they went.
            for (key, home) in MOVED_KEYS {
                if message.starts_with(&format!("unknown field `{key}`")) {
                    message = format!("{message}; `{key}` {home}");
                }
            }
            SceneError::at(file, source, span, message)
        })?;
        build::build(raw, file, source)
    }

    /// What identifies the run this scene makes, for a checkpoint to be
    /// tied to it: its TOML in canonical form, without `description` and
    /// `output.frames` (a run may be extended, or described anew), and
    /// with the neighbour structure the setup really uses (a command-line
    /// choice may differ from the file's). Compare two with
    /// [`identity_changes`].
    pub fn identity(&self) -> String {
        let mut table: toml::Table = toml::from_str(&self.source).unwrap_or_default();
        table.remove("description");
        if let Some(toml::Value::Table(output)) = table.get_mut("output") {
            output.remove("frames");
        }
        let simulation = table
            .entry("simulation")
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if let toml::Value::Table(sim) = simulation {
            sim.insert(
                "neighbours".into(),
                toml::Value::String(self.setup.neighbours.name().into()),
            );
        }
        toml::to_string(&table).unwrap_or_default()
    }

    /// A built-in scene by name, or a `.toml` file by path.
    ///
    /// # Errors
    /// [`LoadError`]: unreadable file, unknown name, or an invalid scene.
    pub fn load(name_or_path: &str) -> Result<Scene, LoadError> {
        if let Some((name, source)) = BUILTINS.iter().find(|(n, _)| *n == name_or_path) {
            return Scene::parse(source, &format!("{name}.toml"))
                .map_err(|e| LoadError::Invalid(Box::new(e)));
        }
        let path = Path::new(name_or_path);
        if path.extension().is_none_or(|e| e != "toml") && !path.exists() {
            return Err(LoadError::UnknownScene(name_or_path.to_owned()));
        }
        let source = read_scene_file(path).map_err(|source| LoadError::Io {
            path: name_or_path.to_owned(),
            source,
        })?;
        Scene::parse(&source, name_or_path).map_err(|e| LoadError::Invalid(Box::new(e)))
    }
}
