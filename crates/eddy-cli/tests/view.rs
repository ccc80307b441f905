//! Seeing a run: `eddy run --render`, `eddy render` (stills, a contact
//! sheet, an animated PNG) and `eddy surface` (meshes that independent
//! PLY and OBJ readers open), as a person uses them.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

mod common;
use common::{eddy, temp};

/// A PNG's size and RGB pixels (decoded by the png crate).
fn decode(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let pixels = buf[..info.buffer_size()]
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width, info.height, pixels)
}

/// The rightmost column (in the particles' part of the image, below the
/// text) holding fluid 0's blue, and how many pixels hold it.
fn fluid_extent(path: &Path) -> (u32, usize) {
    let (w, h, pixels) = decode(path);
    let plot = w - (w / 6).clamp(90, 180);
    let mut right = 0;
    let mut count = 0;
    for y in h / 8..h {
        for x in 0..plot {
            let [r, g, b] = pixels[(y * w + x) as usize];
            // Shaded or fogged, fluid 0's blue keeps blue well above red.
            if i32::from(b) > i32::from(r) + 20 && b > g {
                right = right.max(x);
                count += 1;
            }
        }
    }
    (right, count)
}

fn run_dam_break(out: &Path, frames: &str, more: &[&str]) {
    let mut args = vec![
        "run",
        "dam-break",
        "--frames",
        frames,
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(more);
    let o = eddy(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn run_render_draws_the_column_collapsing() {
    let out = temp("run-render");
    run_dam_break(
        &out,
        "20",
        &["--render", "--field", "fluid", "--size", "480x270"],
    );
    let render = out.join("render");
    let pngs: Vec<PathBuf> = (0..=20)
        .map(|k| render.join(format!("frame_{k:04}.png")))
        .collect();
    assert!(
        pngs.iter().all(|p| p.is_file()),
        "one PNG a frame, frame 0 included"
    );
    let (w, h, _) = decode(&pngs[0]);
    assert_eq!((w, h), (480, 270));
    let (start_right, start_count) = fluid_extent(&pngs[0]);
    let (late_right, late_count) = fluid_extent(&pngs[20]);
    assert!(start_count > 2000, "the column covers {start_count} pixels");
    assert!(late_count > 1000, "{late_count}");
    // At t = 0.33 s the surge has run along the floor towards the far wall.
    assert!(
        late_right > start_right + w / 4,
        "the fluid reaches column {late_right} after starting at {start_right}"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn render_writes_stills_a_sheet_and_an_animation() {
    let out = temp("render");
    run_dam_break(&out, "4", &[]);
    let o = eddy(&[
        "render",
        out.to_str().unwrap(),
        "--field",
        "pressure",
        "--size",
        "320x200",
        "--sheet",
        "--animate",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("rendered 5 frames (pressure (Pa) from"),
        "{stdout}"
    );
    let render = out.join("render");
    for k in 0..=4 {
        assert_eq!(decode(&render.join(format!("frame_{k:04}.png"))).0, 320);
    }
    let (sw, sh, _) = decode(&render.join("sheet.png"));
    assert_eq!((sw, sh), (4 * (160 + 4) + 4, 2 * (100 + 4) + 4));
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(render.join("animation.png")).unwrap(),
    ));
    let reader = decoder.read_info().unwrap();
    assert_eq!(reader.info().animation_control.unwrap().num_frames, 5);

    // One frame file, with the camera set by hand, into a folder of choice.
    let one = out.join("one");
    let o = eddy(&[
        "render",
        out.join("frame_0002.vtp").to_str().unwrap(),
        "--eye",
        "0.5,0.4,-2",
        "--target",
        "0.5,0.2,0.1",
        "--out",
        one.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(decode(&one.join("frame_0002.png")).0, 960);
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn render_and_surface_refuse_bad_input_with_a_reason() {
    let missing = temp("render-missing");
    for command in ["render", "surface"] {
        let o = eddy(&[command, missing.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains("does not exist"));
    }
    let out = temp("render-bad");
    run_dam_break(&out, "1", &[]);
    let dir = out.to_str().unwrap();
    for (args, says) in [
        (vec!["render", dir, "--size", "8x8"], "16 to 16384"),
        (vec!["render", dir, "--range", "5,1"], "lo < hi"),
        (
            vec!["render", dir, "--field", "colour"],
            "speed, density, pressure, fluid",
        ),
        (vec!["render", dir, "--eye", "1,2"], "x,y,z"),
        (vec!["surface", dir, "--cube", "0"], "cube size"),
    ] {
        let o = eddy(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
    }
    let empty = out.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = eddy(&["render", empty.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds no .vtp frames"));
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn surface_meshes_open_in_independent_readers_and_are_closed() {
    let out = temp("surface");
    run_dam_break(&out, "2", &[]);
    let o = eddy(&["surface", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ply = out.join("surface").join("frame_0002.ply");
    let parser = ply_rs::parser::Parser::<ply_rs::ply::DefaultElement>::new();
    let read = parser
        .read_ply(&mut std::io::BufReader::new(
            std::fs::File::open(&ply).unwrap(),
        ))
        .unwrap();
    assert!(read.payload["vertex"].len() > 1000);
    assert!(read.payload["face"].len() > 2000);

    let o = eddy(&[
        "surface",
        out.join("frame_0000.vtp").to_str().unwrap(),
        "--format",
        "obj",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (models, _) =
        tobj::load_obj(out.join("frame_0000.obj"), &tobj::LoadOptions::default()).unwrap();
    let m = &models[0].mesh;
    let mesh = eddy_io::TriMesh {
        vertices: m
            .positions
            .chunks_exact(3)
            .map(|c| glam::Vec3::new(c[0], c[1], c[2]))
            .collect(),
        triangles: m
            .indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
    };
    assert!(mesh.is_closed(), "{} open edges", mesh.open_edges());
    // The column at rest: the mesh holds about its particles' volume.
    let scene = eddy_scene::Scene::load("dam-break").unwrap();
    let fluid = scene.particles.len() as f64 * f64::from(scene.setup.spacing).powi(3);
    assert!(
        (mesh.volume() / fluid - 1.0).abs() < 0.1,
        "{} against {fluid}",
        mesh.volume()
    );
    std::fs::remove_dir_all(&out).unwrap();
}
