//! Renders checked pixel by pixel against pinhole geometry: coverage,
//! colour, depth order, framing, and the overlay.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_solvers::Particles;
use eddy_view::{BACKGROUND, Camera, Field, Image, Render, contact_sheet, viridis, write_apng};
use glam::Vec3;

const W: u32 = 400;
const H: u32 = 300;

/// A render without overlay or tank from a camera at `(0, 0, distance)`
/// looking at the origin, so a particle at the origin is at the image's
/// centre at depth `distance`.
fn plain(distance: f32, radius: f32, field: Field) -> Render {
    let mut r = Render::framed(
        (W, H),
        [Vec3::splat(-1.0), Vec3::ONE],
        (field, (0.0, 1.0)),
        radius,
        None,
    )
    .unwrap();
    r.overlay = false;
    r.camera = Camera::looking_at(Vec3::new(0.0, 0.0, distance), Vec3::ZERO);
    r
}

/// Particles at `positions` moving at `speeds` along x.
fn particles(positions: &[Vec3], speeds: &[f32]) -> Particles {
    let velocities = speeds.iter().map(|&s| Vec3::new(s, 0.0, 0.0)).collect();
    Particles::new(positions.to_vec(), velocities)
}

fn covered(image: &Image) -> usize {
    image.pixels.iter().filter(|&&p| p != BACKGROUND).count()
}

/// The pinhole's focal length in pixels for the render's height.
fn focal(r: &Render) -> f32 {
    0.5 * r.height as f32 / (0.5 * r.camera.fov_y_degrees.to_radians()).tan()
}

#[test]
fn a_particle_covers_the_disc_its_radius_projects_to() {
    for (distance, radius) in [(2.0, 0.1), (4.0, 0.1), (3.0, 0.05)] {
        let r = plain(distance, radius, Field::Speed);
        let image = r.draw(&particles(&[Vec3::ZERO], &[0.5]), 0.0);
        let rs = focal(&r) * radius / distance;
        let expected = std::f32::consts::PI * rs * rs;
        let got = covered(&image) as f32;
        assert!(
            (got - expected).abs() < 0.03 * expected + 2.0 * std::f32::consts::PI * rs,
            "distance {distance}, radius {radius}: {got} pixels, π r² = {expected}"
        );
        // Centred on the image's centre.
        assert_ne!(image.get(W / 2, H / 2), BACKGROUND);
        assert_eq!(image.get(W / 2 + rs.ceil() as u32 + 2, H / 2), BACKGROUND);
        assert_eq!(image.get(W / 2, H / 2 - rs.ceil() as u32 - 2), BACKGROUND);
    }
}

/// The pixel's hue as channel fractions (shading scales all three alike).
fn hue(p: [u8; 3]) -> [f32; 3] {
    let sum: f32 = p.iter().map(|&c| f32::from(c)).sum();
    p.map(|c| f32::from(c) / sum)
}

fn close(a: [f32; 3], b: [f32; 3], tol: f32) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() < tol)
}

#[test]
fn colours_follow_the_map_and_shading_keeps_the_hue() {
    let r = plain(2.0, 0.1, Field::Speed);
    for (speed, t) in [(0.0, 0.0), (0.5, 0.5), (1.0, 1.0), (3.0, 1.0)] {
        let image = r.draw(&particles(&[Vec3::ZERO], &[speed]), 0.0);
        let centre = image.get(W / 2, H / 2);
        let want = viridis(t);
        let sum: f32 = want.iter().sum();
        assert!(
            close(hue(centre), want.map(|c| c / sum), 0.02),
            "speed {speed}: centre {centre:?}, map {want:?}"
        );
        // Lit from the upper left: brighter there than at the lower right.
        let bright = |p: [u8; 3]| p.iter().map(|&c| u32::from(c)).sum::<u32>();
        let off = (0.5 * focal(&r) * 0.1 / 2.0) as u32;
        assert!(
            bright(image.get(W / 2 - off, H / 2 - off))
                > bright(image.get(W / 2 + off, H / 2 + off))
        );
    }
}

#[test]
fn nearer_particles_hide_farther_ones_whatever_their_order() {
    let r = plain(3.0, 0.2, Field::Speed);
    // Slow (dark purple) in front, fast (yellow) behind, overlapping.
    let front = Vec3::new(0.0, 0.0, 0.5);
    let back = Vec3::new(0.15, 0.0, -0.5);
    for order in [[front, back], [back, front]] {
        let speeds = if order[0] == front {
            [0.0, 1.0]
        } else {
            [1.0, 0.0]
        };
        let image = r.draw(&particles(&order, &speeds), 0.0);
        let centre = image.get(W / 2, H / 2);
        let slow = viridis(0.0);
        let sum: f32 = slow.iter().sum();
        assert!(
            close(hue(centre), slow.map(|c| c / sum), 0.03),
            "{centre:?}"
        );
        // The far one shows where the near one does not reach (to the
        // right) and is fogged: darker than the near one would be there.
        let rs_front = focal(&r) * 0.2 / 2.5;
        let x = (W as f32 / 2.0 + rs_front + 3.0) as u32;
        let beside = image.get(x, H / 2);
        let distance = |a: [f32; 3], b: [f32; 3]| -> f32 {
            a.iter().zip(&b).map(|(x, y)| (x - y).abs()).sum()
        };
        let (fast, slow) = (viridis(1.0), viridis(0.0));
        let (fs, ss): (f32, f32) = (fast.iter().sum(), slow.iter().sum());
        assert_ne!(beside, BACKGROUND);
        assert!(
            distance(hue(beside), fast.map(|c| c / fs))
                < distance(hue(beside), slow.map(|c| c / ss)),
            "{beside:?} is not the far particle's yellow"
        );
    }
}

#[test]
fn fluids_get_their_own_colours() {
    let r = plain(3.0, 0.15, Field::Fluid);
    let mut p = particles(
        &[Vec3::new(-0.5, 0.0, 0.0), Vec3::new(0.5, 0.0, 0.0)],
        &[0.0, 0.0],
    );
    p.phases = vec![0, 1];
    let image = r.draw(&p, 0.0);
    let f = focal(&r) * 0.5 / 3.0;
    let left = image.get((W as f32 / 2.0 - f) as u32, H / 2);
    let right = image.get((W as f32 / 2.0 + f) as u32, H / 2);
    let palette = |k: usize| {
        let c = eddy_view::fluid_colour(k);
        let s: f32 = c.iter().sum();
        c.map(|x| x / s)
    };
    assert!(close(hue(left), palette(0), 0.03), "{left:?}");
    assert!(close(hue(right), palette(1), 0.03), "{right:?}");
}

#[test]
fn a_framed_camera_sees_every_corner_of_the_box() {
    for (min, max, size) in [
        (Vec3::ZERO, Vec3::new(1.6, 0.6, 0.6), (960, 540)),
        (
            Vec3::new(-1.0, 0.0, -0.1),
            Vec3::new(1.0, 3.0, 0.1),
            (300, 600),
        ),
        (Vec3::ZERO, Vec3::splat(0.2), (200, 200)),
    ] {
        let mut r =
            Render::framed(size, [min, max], (Field::Speed, (0.0, 1.0)), 0.01, None).unwrap();
        r.overlay = false;
        r.frame([min, max], None);
        let mut seen = 0;
        for k in 0..8 {
            let corner = Vec3::new(
                if k & 1 == 0 { min.x } else { max.x },
                if k & 2 == 0 { min.y } else { max.y },
                if k & 4 == 0 { min.z } else { max.z },
            );
            let image = r.draw(&particles(&[corner], &[1.0]), 0.0);
            if covered(&image) > 0 {
                seen += 1;
            }
        }
        assert_eq!(seen, 8, "box {min} to {max} in {size:?}");
        // And it is not far away: the box spans most of the view.
        let fill: Vec<Vec3> = (0..=20)
            .flat_map(|i| (0..=20).map(move |j| (i, j)))
            .map(|(i, j)| min + (max - min) * Vec3::new(i as f32 / 20.0, j as f32 / 20.0, 1.0))
            .collect();
        let image = r.draw(&particles(&fill, &vec![1.0; fill.len()]), 0.0);
        let (mut x0, mut x1, mut y0, mut y1) = (u32::MAX, 0, u32::MAX, 0);
        for y in 0..image.height {
            for x in 0..image.width {
                if image.get(x, y) != BACKGROUND {
                    (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
                }
            }
        }
        let spans =
            (x1 - x0) as f32 / size.0 as f32 > 0.5 || (y1 - y0) as f32 / size.1 as f32 > 0.5;
        assert!(spans, "the front face spans only {x0}..{x1} × {y0}..{y1}");
    }
}

#[test]
fn the_overlay_writes_the_time_and_a_colour_bar() {
    let mut r = plain(2.0, 0.1, Field::Speed);
    r.overlay = true;
    let p = particles(&[Vec3::ZERO], &[0.5]);
    let (a, b) = (r.draw(&p, 0.0), r.draw(&p, 1.25));
    // The time's corner differs between the two; the rest of the left
    // half is the same.
    let corner_differs = (0..H / 10).any(|y| (0..W / 3).any(|x| a.get(x, y) != b.get(x, y)));
    assert!(corner_differs, "the time is not written");
    // The colour bar runs from the map's bottom to its top.
    let column: Vec<[u8; 3]> = (0..H)
        .map(|y| a.get(W - (W / 6).clamp(90, 180) + 15, y))
        .collect();
    let near = |t: f32| {
        let want = viridis(t).map(|c| 255.0 * c);
        move |c: &[u8; 3]| {
            c.iter()
                .zip(&want)
                .all(|(&a, &b)| (f32::from(a) - b).abs() < 4.0)
        }
    };
    let top_row = column
        .iter()
        .position(near(1.0))
        .expect("no colour bar top");
    let bottom_row = column
        .iter()
        .rposition(near(0.0))
        .expect("no colour bar bottom");
    assert!(top_row < bottom_row, "the bar's high end is at the top");
}

#[test]
fn bad_settings_are_refused_with_a_reason() {
    let err = Render::framed(
        (8, 8),
        [Vec3::ZERO, Vec3::ONE],
        (Field::Speed, (0.0, 1.0)),
        0.1,
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("16"), "{err}");
    let err = Render::framed(
        (64, 64),
        [Vec3::ZERO, Vec3::ONE],
        (Field::Speed, (0.0, 1.0)),
        0.0,
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("radius"), "{err}");
    assert!(
        "colour"
            .parse::<Field>()
            .unwrap_err()
            .contains("speed, density, pressure, fluid")
    );
}

#[test]
fn animations_and_contact_sheets_hold_every_frame() {
    let r = plain(2.0, 0.1, Field::Speed);
    let frames: Vec<Image> = (0..5)
        .map(|k| {
            r.draw(
                &particles(&[Vec3::new(0.1 * k as f32, 0.0, 0.0)], &[0.2 * k as f32]),
                0.1 * k as f64,
            )
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("eddy-view-anim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.png");
    write_apng(&path, &frames, 10).unwrap();
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let control = reader.info().animation_control.expect("an animated PNG");
    assert_eq!(control.num_frames, 5);
    // Each frame decodes to the image it was made from.
    let mut buffer = vec![0; reader.output_buffer_size().unwrap()];
    for frame in &frames {
        reader.next_frame(&mut buffer).unwrap();
        let bytes: Vec<u8> = frame.pixels.iter().flatten().copied().collect();
        assert_eq!(&buffer[..bytes.len()], &bytes[..]);
    }
    let sheet = contact_sheet(&frames, 3, 2, BACKGROUND).unwrap();
    assert_eq!(
        (sheet.width, sheet.height),
        (3 * (W / 2 + 4) + 4, 2 * (H / 2 + 4) + 4)
    );
    assert_eq!(
        sheet.get(4 + W / 4, 4 + H / 4),
        frames[0].shrunk(2).get(W / 4, H / 4)
    );
    assert!(contact_sheet(&[], 3, 2, BACKGROUND).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn colour_ranges_ignore_a_few_outliers() {
    let mut speeds: Vec<f32> = (0..1000).map(|k| k as f32 / 1000.0).collect();
    speeds.extend([50.0, 80.0, f32::NAN]);
    let (lo, hi) = Field::Speed.range_of(&speeds);
    assert_eq!(lo, 0.0);
    assert!((0.98..1.0).contains(&hi), "{hi}");
    let densities: Vec<f32> = (0..1000).map(|k| 990.0 + k as f32 / 50.0).collect();
    let (lo, hi) = Field::Density.range_of(&densities);
    assert!(
        (990.0..990.2).contains(&lo) && (1009.8..1010.0).contains(&hi),
        "{lo} {hi}"
    );
    // One value, or none: still a range.
    let (lo, hi) = Field::Pressure.range_of(&[5.0]);
    assert!(lo == 5.0 && hi > lo);
    assert_eq!(Field::Pressure.range_of(&[]), (0.0, 1.0));
}
