//! The `eddy` binary keeps its promises about files and time: the output
//! folder is the run's own, a checkpoint resumes only its scene, Ctrl-C is
//! honoured within a step, and absurd or unsafe input stops at once.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;

mod common;
use common::{eddy_in, frames, interrupt, run_args, run_scene, small_scene, spawn, temp};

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
    assert_eq!(frames(&out).len(), 4, "frame 0 and three more");
    assert!(!out.join(".eddy.lock").exists(), "the lock is released");

    // A shorter fresh run leaves no stale frames beside its series.
    let (code, _, err) = run_args(&["run", s, "--out", o, "--frames", "1"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(frames(&out).len(), 2, "{err}");
    assert!(err.contains("removed"), "{err}");

    // A live run's lock (this test's own process) keeps a second run out.
    std::fs::write(out.join(".eddy.lock"), std::process::id().to_string()).unwrap();
    let (code, _, err) = run_args(&["run", s, "--out", o]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("another eddy run"), "{err}");
    assert_eq!(frames(&out).len(), 2, "nothing was written");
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
    assert_eq!(frames(&out).len(), 4, "no frame was overwritten");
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
    let child = spawn(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let o = interrupt(child);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    let written = frames(&out);
    assert_eq!(
        written.len(),
        1,
        "only frame 0, the start: frame 1 was not due yet"
    );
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
    let o = eddy_in(
        &[
            "run",
            "dam-break",
            "--backend",
            "wgpu",
            "--frames",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
        &[("WGPU_BACKEND", "bogus")],
        &[],
    );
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

/// On a headless machine a GPU run continues in a child process (to
/// silence Mesa's device-select layer); Ctrl-C sent to the process the
/// user started still stops the run, with its checkpoint and hint.
#[test]
fn ctrl_c_reaches_a_gpu_run_on_a_headless_machine() {
    if eddy_wgpu::context_or_skip("the headless GPU run's Ctrl-C")
        .unwrap()
        .is_none()
    {
        return;
    }
    let out = temp("ctrlc-gpu");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_eddy"))
        .args([
            "run",
            "dam-break",
            "--backend",
            "wgpu",
            "--frames",
            "1000",
            "--out",
        ])
        .arg(&out)
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Until the first frame is written, or 60 s.
    for _ in 0..600 {
        if out.exists() && !frames(&out).is_empty() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let o = interrupt(child);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("--resume"), "{err}");
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
}
