//! Every built-in scene parses; every bad scene in `tests/bad/` is an
//! error at the line and column its first line names (`# expect: L:C: text`),
//! displayed with the source line and a caret.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_scene::{BUILTINS, LoadError, Scene};

#[test]
fn builtin_scenes_parse() {
    for (name, _) in BUILTINS {
        let scene = Scene::load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(scene.name, name);
        assert!(!scene.particles.positions.is_empty() || !scene.setup.emitters.is_empty());
        assert!(!scene.description.is_empty());
        assert!(
            scene.particles.positions.len() < 40_000,
            "{name}: keep built-ins quick to run"
        );
    }
}

#[test]
fn bad_scenes_are_located_errors() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/bad");
    let mut checked = 0;
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        let source = std::fs::read_to_string(&path).unwrap();
        let expect = source
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .expect("an expect header");
        let mut parts = expect.splitn(3, ':');
        let line: usize = parts.next().unwrap().parse().unwrap();
        let column: usize = parts.next().unwrap().parse().unwrap();
        let text = parts.next().unwrap().trim();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let err = match Scene::load(path.to_str().unwrap()) {
            Err(LoadError::Invalid(e)) => e,
            other => panic!("{name}: expected a scene error, got {other:?}"),
        };
        assert_eq!((err.line, err.column), (line, column), "{name}: {err}");
        assert!(
            err.message.contains(text),
            "{name}: `{}` lacks `{text}`",
            err.message
        );
        let shown = err.to_string();
        assert!(
            shown.starts_with(&format!("{}:{line}:{column}: ", path.to_str().unwrap())),
            "{shown}"
        );
        assert!(
            shown.contains(&err.source_line) && shown.contains('^'),
            "{shown}"
        );
        checked += 1;
    }
    assert!(checked >= 15, "only {checked} bad scenes");
}

#[test]
fn unknown_names_and_missing_files_are_errors() {
    assert!(matches!(
        Scene::load("no-such-scene"),
        Err(LoadError::UnknownScene(_))
    ));
    assert!(matches!(
        Scene::load("/no/such/file.toml"),
        Err(LoadError::Io { .. })
    ));
}

#[test]
fn several_fluids_each_with_their_own_parameters() {
    let scene = Scene::parse(
        r#"
        [fluid]
        name = "water"
        spacing = 0.02
        blocks = [{ min = [0, 0, 0], max = [0.2, 0.2, 0.2] }]

        [[fluids]]
        name = "oil"
        spacing = 0.02
        rest_density = 800.0
        viscosity = 0.5
        blocks = [{ min = [0.3, 0, 0], max = [0.5, 0.2, 0.2] }]

        [[emitters]]
        position = [0.1, 0.5, 0.1]
        direction = [0, -1, 0]
        speed = 1.0
        radius = 0.03
        fluid = "oil"
        "#,
        "two.toml",
    )
    .unwrap();
    let s = &scene.setup;
    assert_eq!(s.more_fluids.len(), 1);
    assert_eq!(s.more_fluids[0].rest_density, 800.0);
    let p = &scene.particles;
    assert_eq!(p.phases.len(), p.positions.len());
    assert_eq!(p.phases.iter().filter(|&&p| p == 0).count(), 1000);
    assert_eq!(p.phases.iter().filter(|&&p| p == 1).count(), 1000);
    assert_eq!(s.emitters[0].phase, 1);
}

/// The setup of a small tank scene with these lines added to its
/// `[simulation]`, `[fluid]` and `[tank]` tables.
fn tank_scene(simulation: &str, fluid: &str, tank: &str) -> eddy_solvers::Setup {
    Scene::parse(
        &format!(
            "[fluid]\nspacing = 0.02\n{fluid}\nblocks = [{{ min = [0, 0, 0], max = [0.2, 0.2, 0.2] }}]\n\
             [tank]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n{tank}\n[simulation]\n{simulation}\n"
        ),
        "tank.toml",
    )
    .unwrap_or_else(|e| panic!("{simulation} {fluid} {tank}: {e}"))
    .setup
}

#[test]
fn model_presets_and_kernel_keys() {
    use eddy_solvers::eddy_kernels::KernelKind;
    use eddy_solvers::{BoundaryModel, DensityForm, ModelPreset, PressureForce, ViscousForm};
    // Nothing said: the consistent preset and walls that do no work.
    let s = tank_scene("", "", "");
    assert_eq!(s.model, ModelPreset::Consistent.model());
    assert_eq!(s.model.pressure_force, PressureForce::Monaghan);
    assert_eq!(s.model.viscous_form, ViscousForm::Morris);
    assert_eq!(s.model.density_form, DensityForm::Continuity);
    assert_eq!(
        s.walls.model,
        BoundaryModel::WallPressure { restitution: 0.0 }
    );
    // The resting tank: the default preset, with mirror walls.
    let tank = Scene::load("tank-at-rest").unwrap().setup;
    assert_eq!(tank.model, ModelPreset::Consistent.model());
    assert_eq!(tank.walls.model, BoundaryModel::Mirror { restitution: 0.0 });
    // The paper, exactly.
    let s = tank_scene("model = \"muller2003\"", "", "boundary = \"harada\"");
    assert_eq!(s.model.density_kernel, KernelKind::Poly6);
    assert_eq!(s.model.gradient_kernel, KernelKind::Spiky);
    assert_eq!(s.model.pressure_force, PressureForce::Muller);
    assert_eq!(s.model.viscous_form, ViscousForm::Muller);
    assert_eq!(s.model.density_form, DensityForm::Summation);
    assert!(matches!(s.walls.model, BoundaryModel::Harada { .. }));
    // Keys override the preset, kernel by kernel and force by force.
    let s = tank_scene(
        "model = \"muller2003\"\ngradient_kernel = \"wendland-c2\"\npressure_force = \"monaghan\"\nviscous_form = \"morris\"",
        "",
        "boundary = \"wall-pressure\"\nrestitution = 0.5",
    );
    assert_eq!(s.model.density_kernel, KernelKind::Poly6);
    assert_eq!(s.model.gradient_kernel, KernelKind::WendlandC2);
    assert_eq!(s.model.pressure_force, PressureForce::Monaghan);
    assert_eq!(s.model.viscous_form, ViscousForm::Morris);
    assert_eq!(
        s.walls.model,
        BoundaryModel::WallPressure { restitution: 0.5 }
    );
    // Mirror walls keep the restitution of their backstop.
    let s = tank_scene("", "", "boundary = \"mirror\"\nrestitution = 0.25");
    assert_eq!(s.walls.model, BoundaryModel::Mirror { restitution: 0.25 });
    // Walls are free-slip unless the tank says otherwise.
    assert!(!s.walls.any_no_slip());
    let s = tank_scene("", "viscosity = 0.1", "no_slip = true");
    assert_eq!(s.walls.planes.len(), 6);
    assert!(s.walls.planes.iter().all(|p| p.no_slip));
}

/// Scene files spell every choice as the solver's own enum names it
/// (`name()`), so the scene, the CLI and the reports agree: each name
/// parses to its value.
#[test]
fn scene_keys_take_the_solvers_own_names() {
    use eddy_solvers::{BoundaryModel, DensityForm, Integrator, PressureForce, ViscousForm};
    use eddy_spatial::StructureKind;
    for f in PressureForce::ALL {
        let s = tank_scene(&format!("pressure_force = \"{}\"", f.name()), "", "");
        assert_eq!(s.model.pressure_force, f);
        assert_eq!(PressureForce::from_name(f.name()), Some(f));
    }
    let s = tank_scene("particle_shifting = 2.0", "", "");
    assert_eq!(s.particle_shifting, 2.0);
    assert_eq!(tank_scene("", "", "").particle_shifting, 0.0);
    for f in ViscousForm::ALL {
        let s = tank_scene(&format!("viscous_form = \"{}\"", f.name()), "", "");
        assert_eq!(s.model.viscous_form, f);
        assert_eq!(ViscousForm::from_name(f.name()), Some(f));
    }
    for f in DensityForm::ALL {
        let s = tank_scene(&format!("density_form = \"{}\"", f.name()), "", "");
        assert_eq!(s.model.density_form, f);
        assert_eq!(DensityForm::from_name(f.name()), Some(f));
    }
    for i in Integrator::ALL {
        let s = tank_scene(&format!("integrator = \"{}\"", i.name()), "", "");
        assert_eq!(s.integrator, i);
        assert_eq!(Integrator::from_name(i.name()), Some(i));
    }
    for k in StructureKind::ALL {
        let s = tank_scene(&format!("neighbours = \"{}\"", k.name()), "", "");
        assert_eq!(s.neighbours, k);
    }
    for name in ["wall-pressure", "harada", "muller", "mirror"] {
        let s = tank_scene("", "", &format!("boundary = \"{name}\""));
        assert_eq!(s.walls.model.name(), name);
    }
    assert!(matches!(
        tank_scene("", "", "").walls.model,
        BoundaryModel::WallPressure { .. }
    ));
}

#[test]
fn periodic_tank_axes_replace_their_walls() {
    let s = tank_scene("", "", "periodic = [\"x\", \"z\"]");
    let b = s.periodic.expect("a periodic box");
    assert_eq!(b.axes(), [true, false, true]);
    assert_eq!((b.min(), b.max()), (glam::Vec3::ZERO, glam::Vec3::ONE));
    // Only the floor and the lid are left.
    assert_eq!(s.walls.planes.len(), 2);
    assert!(s.walls.planes.iter().all(|p| p.normal.y != 0.0));
    assert!(tank_scene("", "", "").periodic.is_none());
}

/// A scene without `name` is named after its file's stem, wherever the
/// file lies, so its output lands in `--out` itself; a name that is not a
/// plain file name is refused.
#[test]
fn scene_names_are_plain_file_names() {
    let body = "[fluid]\nspacing = 0.02\nblocks = [{ min = [0, 0, 0], max = [0.1, 0.1, 0.1] }]\n";
    for file in ["my.toml", "scenes/my.toml", "/abs/dir/my.toml"] {
        assert_eq!(Scene::parse(body, file).unwrap().name, "my", "{file}");
    }
    let long = "x".repeat(300);
    for bad in [
        "a/b",
        "..",
        ".hidden",
        "",
        long.as_str(),
        "tab\there",
        "a b",
    ] {
        let source = format!("name = {bad:?}\n{body}");
        let err = Scene::parse(&source, "s.toml").unwrap_err();
        assert!(
            err.message.contains("cannot name output files"),
            "{bad:?}: {err}"
        );
        assert_eq!(err.line, 1, "{bad:?}");
    }
    let err = Scene::parse(body, "dir/bad name.toml").unwrap_err();
    assert!(err.message.contains("set `name`"), "{err}");
}

/// A start near the speed of sound is valid but warned about: two blocks
/// meeting at 50 m/s with c = 25 m/s (Mach 2); at 1 m/s nothing is said.
#[test]
fn a_start_near_the_speed_of_sound_is_warned_about() {
    let scene = |speed: f32| {
        format!(
            "[fluid]\nspacing = 0.02\neos = {{ kind = \"tait\", speed_of_sound = 25.0, gamma = 7.0 }}\n\
             blocks = [{{ min = [0, 0, 0], max = [0.1, 0.1, 0.1], velocity = [{speed}, 0, 0] }},\n\
             {{ min = [0.2, 0, 0], max = [0.3, 0.1, 0.1], velocity = [-{speed}, 0, 0] }}]\n"
        )
    };
    let fast = Scene::parse(&scene(50.0), "fast.toml").unwrap();
    assert_eq!(fast.warnings.len(), 1, "{:?}", fast.warnings);
    assert!(
        fast.warnings[0].contains("Mach 2.00"),
        "{:?}",
        fast.warnings
    );
    assert!(
        Scene::parse(&scene(1.0), "slow.toml")
            .unwrap()
            .warnings
            .is_empty()
    );
}
