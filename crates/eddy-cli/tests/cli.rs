//! The `eddy` binary as a person uses it: runs write frames, bad scenes
//! are located errors with exit code 2, resume reproduces the
//! uninterrupted run, a killed run leaves only whole frames.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

mod common;
use common::{eddy, eddy_in, frames, interrupt, run_scene, run_scene_with, spawn, temp};

#[test]
fn run_writes_frames_a_series_and_statistics() {
    let out = temp("run");
    let o = eddy(&[
        "run",
        "dam-break",
        "--frames",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Frame 0 (the start) and three more, each at its frame time exactly.
    assert_eq!(frames(&out).len(), 4);
    let pvd = std::fs::read_to_string(out.join("dam-break.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 4);
    let frame_time = eddy_scene::Scene::load("dam-break")
        .unwrap()
        .output
        .frame_time;
    let times: Vec<f64> = pvd
        .split("timestep=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap().parse().unwrap())
        .collect();
    for (k, t) in times.iter().enumerate() {
        let due = k as f64 * frame_time;
        assert!(
            (t - due).abs() <= 1e-12 * due.max(1.0),
            "frame {k} at {t}, due {due}"
        );
    }
    let csv = std::fs::read_to_string(out.join("stats.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("3 frames") && stdout.contains("ms per step"),
        "{stdout}"
    );
}

#[test]
fn bad_scenes_fail_with_location_and_exit_code_2() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../eddy-scene/tests/bad");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let o = eddy(&["check", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", path.display());
        let err = String::from_utf8_lossy(&o.stderr);
        let header = std::fs::read_to_string(&path).unwrap();
        let expect = header
            .lines()
            .next()
            .unwrap()
            .trim_start_matches("# expect: ");
        let location: String = expect.split(':').take(2).collect::<Vec<_>>().join(":");
        assert!(
            err.contains(&format!("{}:{location}:", path.display())),
            "{err}"
        );
        assert!(err.contains('^'), "{err}");
        n += 1;
    }
    assert!(n >= 15);
}

#[test]
fn check_prints_what_would_run() {
    let o = eddy(&["check", "swirl"]);
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("particles") && s.contains("surface tension") && s.contains("external fields"),
        "{s}"
    );
    let o = eddy(&["scenes"]);
    let s = String::from_utf8_lossy(&o.stdout);
    for name in [
        "dam-break",
        "drop-into-tank",
        "pour-into-tank",
        "swirl",
        "tank-at-rest",
    ] {
        assert!(s.contains(name), "{s}");
    }
}

#[test]
fn unknown_names_are_clear_errors() {
    let o = eddy(&["run", "no-such-scene"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("eddy scenes"));
}

#[test]
fn the_wgpu_backend_writes_the_same_kind_of_frames_or_says_why_not() {
    let (gpu_out, cpu_out) = (temp("wgpu"), temp("wgpu-cpu"));
    let run = |backend: &str, out: &Path| {
        eddy(&[
            "run",
            "dam-break",
            "--backend",
            backend,
            "--frames",
            "2",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    // As on a headless machine: Mesa's device-select layer would print
    // "XDG_RUNTIME_DIR is invalid" here; the run must not show it.
    let o = eddy_in(
        &[
            "run",
            "dam-break",
            "--backend",
            "wgpu",
            "--frames",
            "2",
            "--out",
            gpu_out.to_str().unwrap(),
        ],
        &[],
        &["XDG_RUNTIME_DIR", "NODEVICE_SELECT"],
    );
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!stderr.contains("XDG_RUNTIME_DIR"), "{stderr}");
    if eddy_wgpu::context_or_skip("the CLI wgpu run")
        .unwrap()
        .is_none()
    {
        // No adapter: a clear error that names the CPU way out.
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("--backend rayon"), "{stderr}");
        return;
    }
    assert!(o.status.success(), "{stderr}");
    assert!(String::from_utf8_lossy(&o.stdout).contains("wgpu backend"));
    assert!(run("rayon", &cpu_out).status.success());
    let (g, c) = (frames(&gpu_out), frames(&cpu_out));
    assert_eq!(g.len(), 3);
    assert_eq!(
        g.iter().map(|p| p.file_name()).collect::<Vec<_>>(),
        c.iter().map(|p| p.file_name()).collect::<Vec<_>>()
    );
    // The same arrays in every frame (values differ by round-off).
    let arrays = |path: &Path| {
        let text = std::fs::read_to_string(path).unwrap();
        text.split("Name=\"")
            .skip(1)
            .map(|s| s.split('"').next().unwrap().to_owned())
            .collect::<Vec<_>>()
    };
    assert_eq!(arrays(&g[1]), arrays(&c[1]));
    for file in ["stats.csv", "checkpoint.bin", "dam-break.pvd"] {
        assert!(gpu_out.join(file).exists(), "{file}");
    }
    // Unknown adapter names are bad input, listing what there is.
    let o = eddy(&[
        "run",
        "dam-break",
        "--backend",
        "wgpu",
        "--adapter",
        "no-such-gpu-xyz",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("there are"));
}

#[test]
fn a_diverging_run_names_step_and_particle_and_exits_1() {
    let dir = temp("diverge");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("stiff.toml");
    std::fs::write(
        &scene,
        "[fluid]\nspacing = 0.02\neos = { kind = \"linear\", stiffness = 1.0e6 }\nblocks = [{ min = [0, 0, 0], max = [0.1, 0.2, 0.1] }]\n\
         [tank]\nmin = [0, 0, 0]\nmax = [0.4, 0.4, 0.1]\n[simulation]\ntime_step = \"fixed\"\ndt = 0.005\n",
    )
    .unwrap();
    let o = eddy(&[
        "run",
        scene.to_str().unwrap(),
        "--frames",
        "2",
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("step 1") && err.contains("particle id") && err.contains("smaller dt"),
        "{err}"
    );
}

#[test]
fn resume_reproduces_the_uninterrupted_run() {
    let (whole, split) = (temp("whole"), temp("split"));
    let run = |out: &Path, frames: &str, resume: bool| {
        let mut args = vec![
            "run",
            "dam-break",
            "--frames",
            frames,
            "--out",
            out.to_str().unwrap(),
        ];
        if resume {
            args.push("--resume");
        }
        let o = eddy(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&whole, "4", false);
    run(&split, "2", false);
    run(&split, "4", true);
    for name in [
        "frame_0002.vtp",
        "frame_0003.vtp",
        "stats.csv",
        "dam-break.pvd",
    ] {
        let (a, b) = (
            std::fs::read(whole.join(name)).unwrap(),
            std::fs::read(split.join(name)).unwrap(),
        );
        assert!(a == b, "{name} differs after resume");
    }
}

/// Starts a long dam-break run into `out` and returns once it has written
/// `frames_written` frames (or after 10 s).
fn long_run(out: &Path, frames_written: usize) -> std::process::Child {
    let child = spawn(&[
        "run",
        "dam-break",
        "--frames",
        "1000",
        "--out",
        out.to_str().unwrap(),
    ]);
    for _ in 0..200 {
        if out.exists() && frames(out).len() >= frames_written {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    child
}

#[test]
fn a_killed_run_leaves_only_whole_frames() {
    let out = temp("killed");
    // Kill mid-run, once a few frames exist.
    let mut child = long_run(&out, 3);
    child.kill().unwrap();
    child.wait().unwrap();
    let written = frames(&out);
    assert!(written.len() >= 3);
    for f in written {
        let text = std::fs::read_to_string(&f).unwrap();
        assert!(
            text.ends_with("</VTKFile>\n"),
            "{} is truncated",
            f.display()
        );
    }
}

#[test]
fn ctrl_c_stops_after_a_whole_frame_and_the_run_resumes() {
    let out = temp("ctrlc");
    let child = long_run(&out, 2);
    let o = interrupt(child);
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--resume"), "{err}");
    let written = frames(&out).len();
    for f in frames(&out) {
        assert!(
            std::fs::read_to_string(&f)
                .unwrap()
                .ends_with("</VTKFile>\n")
        );
    }
    // The checkpoint is of the last frame written (frame 0 is the start,
    // so `written − 1` frames after it): resuming adds one more.
    let next = written.to_string();
    let o = eddy(&[
        "run",
        "dam-break",
        "--frames",
        &next,
        "--resume",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(frames(&out).len(), written + 1);
}

/// Two blocks colliding in free space, with the given `[simulation]` lines.
fn collision_scene(dir: &Path, simulation: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("collision.toml");
    std::fs::write(
        &path,
        format!(
            r#"name = "collision"
[fluid]
spacing = 0.02
eos = {{ kind = "tait", speed_of_sound = 25.0, gamma = 7.0 }}
blocks = [{{ min = [0.0, 0.0, 0.0], max = [0.16, 0.16, 0.16], velocity = [2.0, 0.0, 0.0] }},
          {{ min = [0.2, 0.0, 0.0], max = [0.36, 0.16, 0.16], velocity = [-2.0, 0.0, 0.0] }}]
[simulation]
gravity = [0.0, 0.0, 0.0]
{simulation}
[output]
frames = 10
frame_time = 0.01
formats = ["csv"]
"#
        ),
    )
    .unwrap();
    path
}

#[test]
fn a_run_reports_its_energy_budget_and_warns_when_it_rises() {
    let dir = temp("energy");
    // The default model: the summary's change is within a percent, no warning.
    let scene = collision_scene(&dir, "");
    let out = dir.join("default");
    let (stdout, stderr) = run_scene(&scene, &out);
    let summary = stdout
        .lines()
        .find(|l| l.starts_with("total energy"))
        .unwrap_or_else(|| panic!("no energy summary in {stdout}"));
    let change: f64 = summary
        .rsplit(": ")
        .next()
        .and_then(|c| c.trim_end_matches(" %").parse().ok())
        .unwrap_or_else(|| panic!("no change in {summary}"));
    assert!(change.abs() < 1.0, "{summary}");
    assert!(!stderr.contains("warning: total energy"), "{stderr}");
    // stats.csv: the budget's columns, total = kinetic + potential + internal.
    let csv = std::fs::read_to_string(out.join("stats.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let row: Vec<&str> = csv.lines().nth(3).unwrap().split(',').collect();
    let value = |name: &str| row[col(name)].parse::<f64>().unwrap();
    let parts = value("kinetic_energy") + value("potential_energy") + value("internal_energy");
    assert!((parts - value("total_energy")).abs() < 1e-9 * parts.abs().max(1.0));
    // The policy's step, not the one shortened to land on the frame;
    // frame 0 took no step.
    assert_eq!(row[col("dt_limit")], "cfl");
    let first: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(first[col("dt_limit")], "none");
    assert_eq!(first[col("time")].parse::<f64>().unwrap(), 0.0);

    // The paper's model gains energy: a warning naming the frame and the cause.
    let scene = collision_scene(&dir, "model = \"muller2003\"");
    let out = dir.join("paper");
    let (_, stderr) = run_scene(&scene, &out);
    assert!(
        stderr.contains("warning: total energy has risen"),
        "{stderr}"
    );
    assert!(stderr.contains("by frame"), "{stderr}");
    assert!(stderr.contains("model = \"consistent\""), "{stderr}");
}

/// A channel periodic along x and z, driven along x by gravity, between
/// no-slip plates: every frame's particles lie in the primary box, the
/// fluid moves along x, and the summary says gravity did work along the
/// periodic axis instead of warning that energy rose.
#[test]
fn a_periodic_channel_keeps_its_frames_in_the_box() {
    let dir = temp("periodic");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("channel.toml");
    std::fs::write(
        &scene,
        r#"name = "channel"
[fluid]
spacing = 0.01
viscosity = 1.0
eos = { kind = "tait", speed_of_sound = 10.0 }
blocks = [{ min = [0.0, 0.0, 0.0], max = [0.12, 0.1, 0.08] }]
[tank]
min = [0.0, 0.0, 0.0]
max = [0.12, 0.1, 0.08]
no_slip = true
periodic = ["x", "z"]
[simulation]
gravity = [2.0, 0.0, 0.0]
[output]
frames = 6
frame_time = 0.05
formats = ["vtk", "csv"]
"#,
    )
    .unwrap();
    let check = eddy(&["check", scene.to_str().unwrap()]);
    let shown = String::from_utf8_lossy(&check.stdout);
    assert!(
        shown.contains("periodic    along x, z") && shown.contains("2 planes"),
        "{shown}"
    );
    let out = dir.join("out");
    // Text frames, to read the numbers here (binary ones hold the same:
    // eddy-io's tests).
    let (stdout, stderr) = run_scene_with(&scene, &out, &["--vtk", "ascii"]);
    assert!(
        stdout.contains("gravity along a periodic axis did work"),
        "{stdout}"
    );
    assert!(!stderr.contains("warning: total energy"), "{stderr}");
    let written = frames(&out);
    assert_eq!(written.len(), 7);
    let mut mean_u = 0.0;
    for frame in &written {
        let text = std::fs::read_to_string(frame).unwrap();
        let points = text
            .split(r#"Name="position""#)
            .nth(1)
            .and_then(|s| s.split_once('\n'))
            .map(|(_, rest)| rest.split("</DataArray>").next().unwrap_or(""))
            .unwrap();
        let mut count = 0;
        for line in points.lines() {
            let x: Vec<f32> = line.split(' ').map(|v| v.parse().unwrap()).collect();
            assert!(
                (0.0..0.12).contains(&x[0]) && (0.0..0.08).contains(&x[2]),
                "{}: {line} is outside the periodic box",
                frame.display()
            );
            count += 1;
        }
        assert_eq!(count, 12 * 10 * 8, "{}", frame.display());
        let velocities = text
            .split(r#"Name="velocity""#)
            .nth(1)
            .and_then(|s| s.split_once('\n'))
            .map(|(_, rest)| rest.split("</DataArray>").next().unwrap_or(""))
            .unwrap();
        mean_u = velocities
            .lines()
            .map(|l| l.split(' ').next().unwrap().parse::<f64>().unwrap())
            .sum::<f64>()
            / count as f64;
    }
    // Driven along x from rest: the last frame flows along +x.
    assert!(mean_u > 0.01, "mean speed along x {mean_u}");
}

/// `eddy plot` draws a run's statistics: one line per series with a point
/// per frame, the time steps as one dot per frame after the start, and a
/// clear error where there are no statistics.
#[test]
fn plot_draws_every_frame_of_a_runs_statistics() {
    let dir = temp("plot");
    let out = dir.join("out");
    let o = eddy(&[
        "run",
        "dam-break",
        "--frames",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = eddy(&["plot", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("stats.svg")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    for title in [
        "energy budget",
        "density error",
        "fastest particle",
        "time step",
    ] {
        assert!(
            doc.descendants()
                .any(|n| n.text().is_some_and(|t| t.contains(title))),
            "no panel {title}"
        );
    }
    // Frame 0 and five more: kinetic, potential, internal, total, mean and
    // max density error, max speed.
    let lines = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter(|n| {
            n.attribute("points")
                .is_some_and(|p| p.split_whitespace().count() == 6)
        })
        .count();
    assert!(lines >= 7, "{lines} series of six points");
    // Five steps' dots (and one in the legend).
    let dots = doc
        .descendants()
        .filter(|n| n.has_tag_name("circle"))
        .count();
    assert_eq!(dots, 6, "{dots} dots");

    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = eddy(&["plot", empty.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("has no statistics"), "{err}");
    let o = eddy(&["plot", dir.join("nowhere").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no such run folder"), "{err}");
}
