//! The `eddy` binary as a person uses it: runs write frames, bad scenes
//! are located errors with exit code 2, resume reproduces the
//! uninterrupted run, a killed run leaves only whole frames.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn eddy(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eddy"))
        .args(args)
        .output()
        .unwrap()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eddy-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn frames(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "vtp"))
        .collect();
    v.sort();
    v
}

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
    assert_eq!(frames(&out).len(), 3);
    let pvd = std::fs::read_to_string(out.join("dam-break.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 3);
    let csv = std::fs::read_to_string(out.join("stats.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4);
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
    let o = Command::new(env!("CARGO_BIN_EXE_eddy"))
        .args([
            "run",
            "dam-break",
            "--backend",
            "wgpu",
            "--frames",
            "2",
            "--out",
        ])
        .arg(&gpu_out)
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .output()
        .unwrap();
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
    assert_eq!(g.len(), 2);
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
    let child = Command::new(env!("CARGO_BIN_EXE_eddy"))
        .args([
            "run",
            "dam-break",
            "--frames",
            "1000",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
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
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let o = child.wait_with_output().unwrap();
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
    // The checkpoint is of the last frame written: resuming adds one more.
    let next = (written + 1).to_string();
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
/// `eddy run SCENE --out OUT`, which must succeed: its stdout and stderr.
fn run_scene(scene: &Path, out: &Path) -> (String, String) {
    let o = eddy(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    );
    assert!(o.status.success(), "{stderr}");
    (stdout, stderr)
}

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
    assert_eq!(row[col("dt_limit")], "cfl");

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
    let (stdout, stderr) = run_scene(&scene, &out);
    assert!(
        stdout.contains("gravity along a periodic axis did work"),
        "{stdout}"
    );
    assert!(!stderr.contains("warning: total energy"), "{stderr}");
    let written = frames(&out);
    assert_eq!(written.len(), 6);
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

/// A small scene file in `dir` named `file`, with `extra` appended.
fn small_scene(dir: &Path, file: &str, extra: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join(file);
    std::fs::write(
        &path,
        format!(
            "[fluid]\nspacing = 0.02\nblocks = [{{ min = [0, 0, 0], max = [0.1, 0.1, 0.1] }}]\n\
             [tank]\nmin = [0, 0, 0]\nmax = [0.2, 0.2, 0.2]\n{extra}"
        ),
    )
    .unwrap();
    path
}

fn run_args(args: &[&str]) -> (Option<i32>, String, String) {
    let o = eddy(args);
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Output goes into `--out` under the scene file's stem wherever the file
/// lies; a second run into a folder a live run holds stops at once; a
/// fresh run clears a longer earlier run's frames.
#[test]
fn the_output_folder_is_the_runs_own() {
    let dir = temp("folder");
    let scene = small_scene(
        &dir.join("scenes"),
        "my.toml",
        "[output]\nframes = 3\nframe_time = 0.002\n",
    );
    let out = dir.join("results");
    let s = scene.to_str().unwrap();
    let o = out.to_str().unwrap();
    let (code, _, err) = run_args(&["run", s, "--out", o]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.join("my.pvd").exists());
    assert_eq!(frames(&out).len(), 3);
    assert!(!out.join(".eddy.lock").exists(), "the lock is released");

    // A shorter fresh run leaves no stale frames beside its series.
    let (code, _, err) = run_args(&["run", s, "--out", o, "--frames", "1"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(frames(&out).len(), 1, "{err}");
    assert!(err.contains("removed"), "{err}");

    // A live run's lock (this test's own process) keeps a second run out.
    std::fs::write(out.join(".eddy.lock"), std::process::id().to_string()).unwrap();
    let (code, _, err) = run_args(&["run", s, "--out", o]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("another eddy run"), "{err}");
    assert_eq!(frames(&out).len(), 1, "nothing was written");
    // A dead run's lock is taken over (where /proc shows processes).
    if Path::new("/proc/self").exists() {
        std::fs::write(out.join(".eddy.lock"), u32::MAX.to_string()).unwrap();
        let (code, _, err) = run_args(&["run", s, "--out", o]);
        assert_eq!(code, Some(0), "{err}");
    }
}

/// A checkpoint resumes only the run that wrote it: another scene or
/// setting is refused with what changed.
#[test]
fn a_resume_refuses_a_changed_scene() {
    let dir = temp("identity");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let output = "[output]\nframes = 2\nframe_time = 0.002\n";
    let scene = small_scene(&dir, "same.toml", output);
    let s = scene.to_str().unwrap();
    assert_eq!(run_args(&["run", s, "--out", o]).0, Some(0));
    // More frames continue it; a different density or frame time does not.
    let (code, out_text, err) = run_args(&["run", s, "--out", o, "--frames", "3", "--resume"]);
    assert_eq!(code, Some(0), "{err}");
    // The summary counts this run's frames, and says it resumed.
    assert!(
        out_text.contains("1 frames (frames 3 to 3 of the run, resumed)"),
        "{out_text}"
    );
    let changed = small_scene(
        &dir,
        "same.toml",
        "[output]\nframes = 4\nframe_time = 0.004\n",
    );
    let (code, _, err) = run_args(&["run", changed.to_str().unwrap(), "--out", o, "--resume"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("[output] frame_time: 0.002 → 0.004"), "{err}");
    let (code, _, err) = run_args(&["run", s, "--out", o, "--resume", "--neighbours", "hashed"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("neighbours: \"uniform\" → \"hashed\""),
        "{err}"
    );
    assert_eq!(frames(&out).len(), 3, "no frame was overwritten");
}

/// Ctrl-C is honoured within a step, not only between frames: a run whose
/// first frame takes far longer than the test stops before writing it,
/// keeps the state it reached, and the hint it prints resumes it.
#[test]
fn ctrl_c_is_honoured_within_a_frame() {
    let dir = temp("ctrlc-frame");
    let scene = small_scene(
        &dir,
        "slow.toml",
        "[output]\nframes = 1\nframe_time = 300.0\n",
    );
    let out = dir.join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_eddy"))
        .args([
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(frames(&out).is_empty(), "no frame was due yet");
    assert!(out.join("checkpoint.bin").exists());
    let hint = err
        .split('`')
        .nth(1)
        .unwrap_or_else(|| panic!("no hint in {err}"));
    assert!(
        hint.contains("slow.toml") && hint.contains("--out") && hint.ends_with("--resume"),
        "{hint}"
    );
}

/// A `WGPU_BACKEND` wgpu does not know is named, not silently ignored.
#[test]
fn an_unknown_wgpu_backend_variable_is_named() {
    let out = temp("bogus-backend");
    let o = Command::new(env!("CARGO_BIN_EXE_eddy"))
        .args([
            "run",
            "dam-break",
            "--backend",
            "wgpu",
            "--frames",
            "1",
            "--out",
        ])
        .arg(&out)
        .env("WGPU_BACKEND", "bogus")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("WGPU_BACKEND=\"bogus\""), "{err}");
}

/// A flow that outruns a third of its speed of sound is warned about once,
/// with the speed to set.
#[test]
fn a_flow_near_its_speed_of_sound_is_warned_about() {
    let dir = temp("mach");
    let scene = small_scene(
        &dir,
        "slow-sound.toml",
        "[output]\nframes = 4\nframe_time = 0.05\nformats = [\"csv\"]\n",
    );
    let text = std::fs::read_to_string(&scene).unwrap().replace(
        "spacing = 0.02\n",
        "spacing = 0.02\neos = { kind = \"tait\", speed_of_sound = 2.0, gamma = 7.0 }\n",
    );
    std::fs::write(&scene, text).unwrap();
    let (_, stderr) = run_scene(&scene, &dir.join("out"));
    assert_eq!(stderr.matches("warning: at t =").count(), 1, "{stderr}");
    assert!(stderr.contains("raise `speed_of_sound`"), "{stderr}");
}

/// A `--frames` that would need more steps than a run may take is refused
/// at once, and a scene path that is not a regular file is not read.
#[test]
fn absurd_runs_and_non_files_are_refused_at_once() {
    let (code, _, err) = run_args(&["run", "dam-break", "--frames", "4000000000"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("would take at least"), "{err}");
    if Path::new("/dev/zero").exists() {
        let (code, _, err) = run_args(&["check", "/dev/zero"]);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains("not a regular file"), "{err}");
    }
}
