//! Frames read back with an independent XML parser; checkpoints restore
//! every bit; an interrupted write leaves no partial file.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;

use eddy_io::{
    FrameMeta, FrameStats, StatsCsv, VtkEncoding, read_checkpoint, read_vtp, write_atomic,
    write_checkpoint, write_ply, write_pvd, write_vtp,
};
use eddy_solvers::Particles;
use glam::Vec3;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eddy-io-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Particles stored out of id order, as the solver keeps them.
fn shuffled() -> Particles {
    let n = 50;
    let positions = (0..n)
        .map(|i| Vec3::new(i as f32 * 0.1, (i % 7) as f32, -0.5 * i as f32))
        .collect();
    let velocities = (0..n).map(|i| Vec3::new(0.0, -(i as f32), 0.25)).collect();
    let mut p = Particles::new(positions, velocities);
    p.densities = (0..n).map(|i| 1000.0 + i as f32).collect();
    p.pressures = (0..n).map(|i| 3.5 * i as f32).collect();
    // Some set, some not yet (the last: Particles::UNANCHORED).
    p.density_offsets = (0..n)
        .map(|i| {
            if i < 40 {
                0.5 * i as f32 - 7.0
            } else {
                Particles::UNANCHORED
            }
        })
        .collect();
    let order: Vec<u32> = (0..n as u32).rev().collect();
    p.permute(&order);
    p
}

/// A named DataArray's values, parsed as f32: the writer prints each f32's
/// shortest round-trip form, so parsing recovers it exactly.
fn array(doc: &roxmltree::Document<'_>, name: &str) -> Vec<f32> {
    let node = doc
        .descendants()
        .find(|n| n.has_tag_name("DataArray") && n.attribute("Name") == Some(name))
        .unwrap_or_else(|| panic!("no DataArray {name}"));
    node.text()
        .unwrap_or("")
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect()
}

#[test]
fn vtp_frames_read_back_in_id_order() {
    let dir = temp_dir("vtp");
    let p = shuffled();
    let path = dir.join("frame_0000.vtp");
    write_vtp(&path, &p, &FrameMeta::at(0.25), VtkEncoding::Ascii).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let piece = doc.descendants().find(|n| n.has_tag_name("Piece")).unwrap();
    assert_eq!(piece.attribute("NumberOfPoints"), Some("50"));
    let (positions, ids, density) = (
        array(&doc, "position"),
        array(&doc, "id"),
        array(&doc, "density"),
    );
    assert_eq!(positions.len(), 150);
    assert_eq!(ids, (0..50).map(|i| i as f32).collect::<Vec<_>>());
    let slots = p.slots_by_id();
    for id in 0..50 {
        let k = slots[id];
        assert_eq!(positions[3 * id..3 * id + 3], p.positions[k].to_array());
        assert_eq!(density[id], p.densities[k]);
    }
    assert_eq!(array(&doc, "velocity").len(), 150);
    assert_eq!(array(&doc, "pressure").len(), 50);
    assert_eq!(array(&doc, "offsets").last(), Some(&50.0));

    write_pvd(
        &dir.join("run.pvd"),
        &[
            (0.0, "frame_0000.vtp".into()),
            (0.25, "frame_0001.vtp".into()),
        ],
    )
    .unwrap();
    let text = std::fs::read_to_string(dir.join("run.pvd")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let files: Vec<&str> = doc
        .descendants()
        .filter_map(|n| n.attribute("file"))
        .collect();
    assert_eq!(files, ["frame_0000.vtp", "frame_0001.vtp"]);
    let back = eddy_io::read_pvd(&dir.join("run.pvd")).unwrap();
    assert_eq!(
        back,
        [
            (0.0, "frame_0000.vtp".to_owned()),
            (0.25, "frame_0001.vtp".to_owned())
        ]
    );
}

#[test]
fn ply_and_csv() {
    let dir = temp_dir("ply");
    let p = shuffled();
    write_ply(&dir.join("f.ply"), &p).unwrap();
    let text = std::fs::read_to_string(dir.join("f.ply")).unwrap();
    let body: Vec<&str> = text.split("end_header\n").nth(1).unwrap().lines().collect();
    assert!(text.starts_with("ply\nformat ascii 1.0") && text.contains("element vertex 50"));
    assert_eq!(body.len(), 50);
    assert!(body[0].ends_with(" 0") && body[49].ends_with(" 49"));

    let mut csv = StatsCsv::new(&dir.join("stats.csv"));
    for t in 0..3 {
        let report = eddy_solvers::StepReport {
            step: 1,
            time: f64::from(t),
            dt: 1e-3,
            cfl: 0.3,
            max_speed: 0.0,
            max_acceleration: 0.0,
            max_density_ratio: 1.0,
            limit: eddy_solvers::DtLimit::Cfl,
            integrator: eddy_solvers::Integrator::SymplecticEuler,
        };
        let water = eddy_solvers::FluidParams::water();
        csv.push(FrameStats::of(
            &p,
            &[0.008],
            &[water],
            Vec3::new(0.0, -9.81, 0.0),
            f64::from(t),
            Some(&report),
            0,
        ))
        .unwrap();
    }
    let text = std::fs::read_to_string(dir.join("stats.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(lines[0].starts_with(
        "time,dt,cfl,dt_limit,kinetic_energy,potential_energy,internal_energy,total_energy"
    ));
    assert!(lines[3].starts_with("2,0.001,0.3,cfl,"));
    // total = kinetic + potential + internal, as written.
    let v: Vec<f64> = lines[3]
        .split(',')
        .skip(4)
        .take(4)
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((v[0] + v[1] + v[2] - v[3]).abs() <= 1e-9 * v[3].abs().max(1.0));
    let resumed = StatsCsv::resume(&dir.join("stats.csv"), 2).unwrap();
    assert_eq!(resumed.len(), 2);
    // Read back by column name.
    let table = eddy_io::StatsTable::read(&dir.join("stats.csv")).unwrap();
    assert_eq!(table.len(), 3);
    assert_eq!(table.numbers("time").unwrap(), [0.0, 1.0, 2.0]);
    assert_eq!(table.text("dt_limit").unwrap(), ["cfl"; 3]);
    assert_eq!(table.numbers("total_energy").unwrap()[2], v[3]);
    assert!(table.numbers("no such column").is_none());
    std::fs::write(dir.join("bad.csv"), "a,b\n1,2\n3\n").unwrap();
    let e = eddy_io::StatsTable::read(&dir.join("bad.csv")).unwrap_err();
    assert!(e.to_string().contains("line 3: 1 fields"), "{e}");
}

#[test]
fn checkpoints_restore_every_bit() {
    let dir = temp_dir("ckpt");
    let p = shuffled();
    let scene = "name = \"ckpt\"\n[fluid]\nspacing = 0.02\n";
    write_checkpoint(&dir.join("c.bin"), &p, 123, 0.456, 7, scene).unwrap();
    let c = read_checkpoint(&dir.join("c.bin")).unwrap();
    assert_eq!((c.steps, c.time, c.frames), (123, 0.456, 7));
    assert_eq!(c.particles, p);
    assert_eq!(c.scene, scene);
    // Truncated, edited and foreign files are errors, not panics.
    let bytes = std::fs::read(dir.join("c.bin")).unwrap();
    std::fs::write(dir.join("short.bin"), &bytes[..bytes.len() / 2]).unwrap();
    let short = read_checkpoint(&dir.join("short.bin"))
        .unwrap_err()
        .to_string();
    assert!(short.contains("damaged"), "{short}");
    // The frame count in the header, edited from 7 to 0.
    let mut edited = bytes.clone();
    let frames_at = 8 + 4 + 8 + 8;
    assert_eq!(edited[frames_at], 7);
    edited[frames_at] = 0;
    std::fs::write(dir.join("edited.bin"), &edited).unwrap();
    let err = read_checkpoint(&dir.join("edited.bin"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("checksum"), "{err}");
    // An older version says so.
    let mut old = bytes.clone();
    old[8] = 2;
    std::fs::write(dir.join("old.bin"), &old).unwrap();
    let err = read_checkpoint(&dir.join("old.bin"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("version 2"), "{err}");
    std::fs::write(dir.join("other.bin"), b"hello").unwrap();
    assert!(read_checkpoint(&dir.join("other.bin")).is_err());
}

#[test]
fn an_interrupted_write_leaves_no_partial_file() {
    let dir = temp_dir("atomic");
    let target = dir.join("frame.vtp");
    std::fs::write(&target, "previous frame").unwrap();
    let err = write_atomic(&target, |w| {
        w.write_all(b"half a frame")?;
        Err(std::io::Error::other("killed"))
    });
    assert!(err.is_err());
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "previous frame");
    let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(leftovers.len(), 1, "the temporary file was removed");
}

/// A link planted where a temporary file could go is never written
/// through: its target keeps its contents, the write still lands.
#[cfg(unix)]
#[test]
fn planted_links_at_temporary_names_are_not_followed() {
    let dir = temp_dir("links");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    let target = dir.join("frame_0000.vtp");
    let pid = std::process::id();
    // The old fixed name, and the first names this process would try.
    for name in [
        ".frame_0000.vtp.tmp".to_owned(),
        format!(".frame_0000.vtp.{pid}.0.tmp"),
        format!(".frame_0000.vtp.{pid}.1.tmp"),
    ] {
        std::os::unix::fs::symlink(&victim, dir.join(name)).unwrap();
    }
    write_atomic(&target, |w| w.write_all(b"frame")).unwrap();
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "frame");
}

/// Every point-data array of a `.vtp` and its points, as f64, read by
/// vtkio (an independent VTK reader).
fn read_with_vtkio(path: &std::path::Path) -> Vec<(String, Vec<f64>)> {
    use vtkio::model::{Attribute, DataSet, Piece};
    let vtk = vtkio::Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        panic!("not PolyData");
    };
    let piece = match pieces.into_iter().next().unwrap() {
        Piece::Inline(p) => *p,
        other => panic!("{other:?}"),
    };
    let mut out = vec![(
        "position".to_owned(),
        piece.points.cast_into::<f64>().unwrap(),
    )];
    for a in piece.data.point {
        if let Attribute::DataArray(d) = a {
            out.push((d.name, d.data.cast_into::<f64>().unwrap()));
        }
    }
    out
}

#[test]
fn binary_and_ascii_frames_hold_the_same_numbers() {
    let dir = temp_dir("binary");
    let p = shuffled();
    let (binary, ascii) = (dir.join("binary.vtp"), dir.join("ascii.vtp"));
    write_vtp(&binary, &p, &FrameMeta::at(0.25), VtkEncoding::Binary).unwrap();
    write_vtp(&ascii, &p, &FrameMeta::at(0.25), VtkEncoding::Ascii).unwrap();
    let (b, a) = (read_with_vtkio(&binary), read_with_vtkio(&ascii));
    let names: Vec<&str> = b.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        ["position", "velocity", "density", "pressure", "id", "fluid"]
    );
    assert_eq!(b, a, "the same numbers, to the bit");
    // And they are the state's, in id order.
    let slots = p.slots_by_id();
    let density = &b[2].1;
    for id in 0..p.len() {
        assert_eq!(density[id], f64::from(p.densities[slots[id]]));
    }
    // Binary is well-formed XML too (any XML tool reads its structure).
    let text = std::fs::read_to_string(&binary).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    assert!(
        doc.descendants()
            .any(|n| n.attribute("format") == Some("binary"))
    );
    let size = |f: &std::path::Path| std::fs::metadata(f).unwrap().len();
    eprintln!(
        "50 particles: binary {} bytes, ascii {}",
        size(&binary),
        size(&ascii)
    );
}

#[test]
fn read_vtp_gives_back_the_state_and_its_meta_in_either_encoding() {
    let dir = temp_dir("read");
    let mut p = shuffled();
    for (k, phase) in p.phases.iter_mut().enumerate() {
        *phase = (k % 3) as u8;
    }
    let meta = FrameMeta {
        time: 1.0 / 60.0,
        tank: Some([Vec3::new(-1.0, 0.0, -0.5), Vec3::new(2.0, 1.5, 0.5)]),
        spacing: Some(0.02),
    };
    let slots = p.slots_by_id();
    for encoding in VtkEncoding::ALL {
        let path = dir.join(format!("{}.vtp", encoding.name()));
        write_vtp(&path, &p, &meta, encoding).unwrap();
        let (back_meta, back) = read_vtp(&path).unwrap();
        assert_eq!(back_meta, meta, "{encoding:?}");
        assert_eq!(back.len(), p.len());
        for (id, &k) in slots.iter().enumerate() {
            assert_eq!(back.ids[id], p.ids[k]);
            assert_eq!(back.positions[id], p.positions[k], "{encoding:?}");
            assert_eq!(back.velocities[id], p.velocities[k]);
            assert_eq!(back.densities[id], p.densities[k]);
            assert_eq!(back.pressures[id], p.pressures[k]);
            assert_eq!(back.phases[id], p.phases[k]);
        }
    }
    // A frame that says nothing about its tank reads back as such.
    let path = dir.join("bare.vtp");
    write_vtp(&path, &p, &FrameMeta::at(2.0), VtkEncoding::Binary).unwrap();
    assert_eq!(read_vtp(&path).unwrap().0, FrameMeta::at(2.0));
    // Not a frame: a clear error naming the file.
    std::fs::write(&path, "<VTKFile type=\"UnstructuredGrid\"/>").unwrap();
    let err = read_vtp(&path).unwrap_err().to_string();
    assert!(
        err.contains("bare.vtp") && err.contains("PolyData"),
        "{err}"
    );
}
