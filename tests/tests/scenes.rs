//! Every built-in scene runs 100 steps on the rayon backend with every
//! neighbour structure, and its first frame reads back (with an
//! independent XML parser) with the right particle count and fields.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_rayon::{Rayon, RayonBackend};
use eddy_scene::{BUILTINS, Scene};
use eddy_solvers::Backend;
use eddy_spatial::StructureKind;

#[test]
fn every_builtin_scene_runs_with_every_structure() {
    let dir = std::env::temp_dir().join(format!("eddy-scenes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, _) in BUILTINS {
        for kind in StructureKind::ALL {
            let mut scene = Scene::load(name).unwrap();
            scene.setup.neighbours = kind;
            let mut sim = RayonBackend::new(scene.setup, scene.particles, Rayon::global()).unwrap();
            for step in 0..100 {
                if let Err(e) = sim.step() {
                    panic!("{name} with the {kind}: step {step}: {e}");
                }
            }
            let time = sim.time();
            let state = sim.read_state().unwrap();
            let n = state.len();
            assert!(n > 0, "{name}: no particles after 100 steps");
            assert!(state.positions.iter().all(|p| p.is_finite()));
            if kind != StructureKind::Uniform {
                continue;
            }
            let path = dir.join(format!("{name}.vtp"));
            eddy_io::write_vtp(
                &path,
                state,
                &eddy_io::FrameMeta::at(time),
                eddy_io::VtkEncoding::Ascii,
            )
            .unwrap();
            let text = std::fs::read_to_string(&path).unwrap();
            let doc = roxmltree::Document::parse(&text).unwrap();
            let piece = doc.descendants().find(|n| n.has_tag_name("Piece")).unwrap();
            assert_eq!(
                piece.attribute("NumberOfPoints"),
                Some(n.to_string().as_str()),
                "{name}"
            );
            for field in ["position", "velocity", "density", "pressure", "id"] {
                let array = doc
                    .descendants()
                    .find(|d| d.has_tag_name("DataArray") && d.attribute("Name") == Some(field))
                    .unwrap_or_else(|| panic!("{name}: no {field}"));
                let values = array.text().unwrap().split_whitespace().count();
                let per = if matches!(field, "position" | "velocity") {
                    3
                } else {
                    1
                };
                assert_eq!(values, per * n, "{name}: {field}");
            }
        }
    }
}
