//! What the `eddy` binary's test files share: running it, temporary
//! folders, the frames a run wrote, small scenes.

#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn eddy(args: &[&str]) -> Output {
    eddy_in(args, &[], &[])
}

/// `eddy ARGS` with the variables `set` and without those in `unset`.
pub fn eddy_in(args: &[&str], set: &[(&str, &str)], unset: &[&str]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_eddy"));
    command.args(args).envs(set.iter().copied());
    for name in unset {
        command.env_remove(name);
    }
    command.output().unwrap()
}

pub fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eddy-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

pub fn frames(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "vtp"))
        .collect();
    v.sort();
    v
}

/// `eddy run SCENE --out OUT`, which must succeed: its stdout and stderr.
pub fn run_scene(scene: &Path, out: &Path) -> (String, String) {
    run_scene_with(scene, out, &[])
}

/// [`run_scene`] with more arguments.
pub fn run_scene_with(scene: &Path, out: &Path, more: &[&str]) -> (String, String) {
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(more);
    let o = eddy(&args);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    );
    assert!(o.status.success(), "{stderr}");
    (stdout, stderr)
}

/// A small scene file in `dir` named `file`, with `extra` appended.
pub fn small_scene(dir: &Path, file: &str, extra: &str) -> PathBuf {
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

pub fn run_args(args: &[&str]) -> (Option<i32>, String, String) {
    let o = eddy(args);
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Starts `eddy ARGS` in the background, its stderr captured.
pub fn spawn(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_eddy"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Sends `child` the Ctrl-C signal and waits for it to end.
pub fn interrupt(child: std::process::Child) -> Output {
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    child.wait_with_output().unwrap()
}
