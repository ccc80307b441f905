//! Surfaces of known particle sets: closed, of the right volume, and
//! written as PLY and OBJ that independent parsers (ply-rs, tobj) read.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_io::{TriMesh, write_mesh_obj, write_mesh_ply};
use eddy_view::{SurfaceParams, reconstruct};
use glam::Vec3;

/// The lattice points `dx` apart inside the ball of `radius` at `centre`.
fn ball(centre: Vec3, radius: f32, dx: f32) -> Vec<Vec3> {
    let n = (radius / dx).ceil() as i32;
    let mut out = Vec::new();
    for i in -n..=n {
        for j in -n..=n {
            for k in -n..=n {
                let p = Vec3::new(i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.5) * dx;
                if p.length() < radius {
                    out.push(centre + p);
                }
            }
        }
    }
    out
}

fn sphere_volume(r: f32) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * f64::from(r).powi(3)
}

#[test]
fn a_ball_of_particles_has_a_closed_surface_of_the_balls_volume() {
    let (dx, radius) = (0.02, 0.2);
    let positions = ball(Vec3::new(0.3, 0.5, -0.1), radius, dx);
    let mesh = reconstruct(&positions, &SurfaceParams::for_spacing(dx)).unwrap();
    assert!(
        mesh.triangles.len() > 1000,
        "{} triangles",
        mesh.triangles.len()
    );
    assert_eq!(
        mesh.open_edges(),
        0,
        "the surface has holes or flipped triangles"
    );
    let (volume, want) = (mesh.volume(), sphere_volume(radius));
    eprintln!(
        "ball of {} particles: mesh volume {volume:.6} m³, ball {want:.6} m³ ({:+.2} %), area {:.5} m² (sphere {:.5})",
        positions.len(),
        100.0 * (volume / want - 1.0),
        mesh.area(),
        4.0 * std::f64::consts::PI * f64::from(radius).powi(2)
    );
    assert!(
        (volume / want - 1.0).abs() < 0.05,
        "volume {volume} against {want}"
    );
    // Every vertex lies near the ball's surface.
    for v in &mesh.vertices {
        let r = (*v - Vec3::new(0.3, 0.5, -0.1)).length();
        assert!((r - radius).abs() < 1.5 * dx, "vertex at radius {r}");
    }
}

#[test]
fn two_drops_apart_are_two_closed_shells() {
    let dx = 0.02;
    let mut positions = ball(Vec3::ZERO, 0.1, dx);
    positions.extend(ball(Vec3::new(0.5, 0.0, 0.0), 0.14, dx));
    let mesh = reconstruct(&positions, &SurfaceParams::for_spacing(dx)).unwrap();
    assert!(mesh.is_closed());
    let want = sphere_volume(0.1) + sphere_volume(0.14);
    assert!(
        (mesh.volume() / want - 1.0).abs() < 0.06,
        "{} against {want}",
        mesh.volume()
    );
    // No vertex between the drops.
    assert!(mesh.vertices.iter().all(|v| v.x < 0.15 || v.x > 0.33));
}

#[test]
fn no_particles_no_triangles_and_bad_settings_are_refused() {
    let mesh = reconstruct(&[], &SurfaceParams::for_spacing(0.02)).unwrap();
    assert!(mesh.triangles.is_empty() && mesh.is_closed());
    let mut bad = SurfaceParams::for_spacing(0.02);
    bad.cube_size = 0.0;
    assert!(
        reconstruct(&[Vec3::ZERO], &bad)
            .unwrap_err()
            .to_string()
            .contains("cube size")
    );
    let err = reconstruct(&[Vec3::ZERO, Vec3::NAN], &SurfaceParams::for_spacing(0.02))
        .unwrap_err()
        .to_string();
    assert!(err.contains("particle 1"), "{err}");
}

#[test]
fn an_open_or_flipped_mesh_is_not_closed() {
    // A tetrahedron, outward wound: closed, volume 1/6.
    let mut tet = TriMesh {
        vertices: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    };
    assert!(tet.is_closed());
    assert!((tet.volume() - 1.0 / 6.0).abs() < 1e-12);
    tet.triangles[3].swap(1, 2);
    assert!(!tet.is_closed(), "one face flipped");
    tet.triangles.pop();
    assert!(!tet.is_closed(), "one face missing");
}

fn mesh_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("eddy-view-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn ply_and_obj_meshes_open_in_independent_readers() {
    let dx = 0.02;
    let mesh = reconstruct(&ball(Vec3::ZERO, 0.12, dx), &SurfaceParams::for_spacing(dx)).unwrap();
    let dir = mesh_dir("formats");

    // PLY, binary little-endian, read by ply-rs.
    let ply = dir.join("surface.ply");
    write_mesh_ply(&ply, &mesh).unwrap();
    let parser = ply_rs::parser::Parser::<ply_rs::ply::DefaultElement>::new();
    let mut file = std::io::BufReader::new(std::fs::File::open(&ply).unwrap());
    let read = parser.read_ply(&mut file).unwrap();
    let vertices = &read.payload["vertex"];
    let faces = &read.payload["face"];
    assert_eq!(vertices.len(), mesh.vertices.len());
    assert_eq!(faces.len(), mesh.triangles.len());
    let float = |e: &ply_rs::ply::DefaultElement, k: &str| match e[k] {
        ply_rs::ply::Property::Float(v) => v,
        ref other => panic!("{k}: {other:?}"),
    };
    for (e, v) in vertices.iter().zip(&mesh.vertices) {
        assert_eq!([float(e, "x"), float(e, "y"), float(e, "z")], v.to_array());
    }
    for (e, t) in faces.iter().zip(&mesh.triangles) {
        match &e["vertex_indices"] {
            ply_rs::ply::Property::ListUInt(list) => assert_eq!(list[..], t[..]),
            other => panic!("{other:?}"),
        }
    }

    // OBJ, read by tobj.
    let obj = dir.join("surface.obj");
    write_mesh_obj(&obj, &mesh).unwrap();
    let (models, _) = tobj::load_obj(&obj, &tobj::LoadOptions::default()).unwrap();
    assert_eq!(models.len(), 1);
    let m = &models[0].mesh;
    assert_eq!(m.positions.len(), 3 * mesh.vertices.len());
    assert_eq!(m.indices.len(), 3 * mesh.triangles.len());
    // The mesh as tobj read it: same triangles, same volume.
    let back = TriMesh {
        vertices: m
            .positions
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect(),
        triangles: m
            .indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
    };
    assert!(back.is_closed());
    assert!((back.volume() - mesh.volume()).abs() < 1e-6 * mesh.volume());
    std::fs::remove_dir_all(&dir).unwrap();
}
