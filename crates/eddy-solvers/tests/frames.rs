//! Steps that land on a frame's time (`Backend::step_until`): the last
//! step before it is shortened to end on it exactly, no step passes it,
//! none leaves a sliver, and a fixed step that divides the frame time is
//! left as it is, to the bit.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_solvers::{
    Backend, BoundaryModel, DtLimit, FluidParams, Particles, Plane, Serial, SerialBackend, Setup,
    TimeStep, Walls,
};
use eddy_spatial::samples;
use glam::Vec3;

/// A block falling in a tank, with the time-step policy `policy`.
fn falling_block(policy: TimeStep) -> SerialBackend {
    let dx = 0.02;
    let mut setup = Setup::new(FluidParams::water(), dx);
    setup.walls = Walls::new(
        Plane::tank(Vec3::ZERO, Vec3::splat(0.3)),
        BoundaryModel::WallPressure { restitution: 0.0 },
    );
    setup.time_step = policy;
    let x = samples::lattice_block([6, 6, 6], dx, Vec3::new(0.05, 0.1, 0.05));
    SerialBackend::new(setup, Particles::at_rest(x), Serial).unwrap()
}

#[test]
fn adaptive_steps_land_on_every_frame_time() {
    let mut sim = falling_block(TimeStep::default());
    let frame = 0.0073; // no multiple of any step the policy takes
    for k in 1..=6 {
        let target = f64::from(k) * frame;
        let mut steps = Vec::new();
        while sim.time() < target {
            let report = sim.step_until(target).unwrap();
            assert!(
                report.time <= target,
                "frame {k}: step to {} passes {target}",
                report.time
            );
            steps.push(report);
        }
        // The frame's time to the bit, reached by a shortened step.
        assert_eq!(sim.time(), target, "frame {k}");
        let last = steps.last().unwrap();
        assert_eq!(last.limit, DtLimit::Frame, "frame {k}: {last:?}");
        // No sliver: no step of the frame is below a third of the one
        // before the shortening (the last two share what was left).
        let full = steps.iter().map(|r| r.dt).fold(0.0f32, f32::max);
        for r in &steps {
            assert!(
                r.dt > full / 3.0,
                "frame {k}: a step of {} against {full}",
                r.dt
            );
        }
        // The f32 step differs from the time it covers by round-off only.
        let covered: f64 = steps.iter().map(|r| f64::from(r.dt)).sum();
        let since = target - f64::from(k - 1) * frame;
        assert!(
            (covered - since).abs() < 1e-6 * since,
            "{covered} vs {since}"
        );
    }
}

#[test]
fn a_fixed_step_that_divides_the_frame_time_keeps_its_bits() {
    let dt = 5e-4f32;
    let mut plain = falling_block(TimeStep::Fixed(dt));
    let mut framed = falling_block(TimeStep::Fixed(dt));
    for k in 1..=4 {
        let target = f64::from(k) * 0.01; // 20 steps of 0.5 ms
        while framed.time() < target {
            let report = framed.step_until(target).unwrap();
            assert_eq!(report.dt, dt);
            assert_eq!(report.limit, DtLimit::Fixed);
            plain.step().unwrap();
        }
        assert_eq!(framed.time(), target);
        assert_eq!(framed.steps(), plain.steps());
    }
    assert_eq!(
        framed.read_state().unwrap().positions,
        plain.read_state().unwrap().positions
    );
}

#[test]
fn a_fixed_step_that_does_not_divide_the_frame_time_is_shortened() {
    let mut sim = falling_block(TimeStep::Fixed(7e-4));
    let target = 0.01; // 14 2/7 steps
    let mut dts = Vec::new();
    while sim.time() < target {
        dts.push(sim.step_until(target).unwrap().dt);
    }
    assert_eq!(sim.time(), target);
    // Thirteen full steps, then the last 1.29 steps' worth in two halves
    // (not a full step and a sliver of 0.2 ms).
    assert!(dts[..13].iter().all(|&d| d == 7e-4), "{dts:?}");
    assert_eq!(dts.len(), 15, "{dts:?}");
    assert!(
        (dts[13] - 4.5e-4).abs() < 1e-9 && (dts[14] - 4.5e-4).abs() < 1e-9,
        "{dts:?}"
    );
}

#[test]
fn the_tank_a_viewer_frames_is_the_walls_box_closed_by_the_fluid() {
    let dx = 0.02;
    let start = [Vec3::new(0.1, 0.05, 0.2), Vec3::new(0.4, 0.5, 0.25)];
    let mut setup = Setup::new(FluidParams::water(), dx);
    assert_eq!(
        setup.tank_bounds(&start),
        Some(start),
        "no walls: the fluid"
    );
    assert_eq!(setup.tank_bounds(&[]), None, "nothing to frame");
    setup.walls = Walls::new(
        Plane::tank(Vec3::ZERO, Vec3::new(1.6, 0.6, 0.3)),
        BoundaryModel::WallPressure { restitution: 0.0 },
    );
    assert_eq!(
        setup.tank_bounds(&start),
        Some([Vec3::ZERO, Vec3::new(1.6, 0.6, 0.3)])
    );
    // An open top: the fluid's height closes it.
    setup.walls.planes.retain(|p| p.normal != -Vec3::Y);
    assert_eq!(
        setup.tank_bounds(&start),
        Some([Vec3::ZERO, Vec3::new(1.6, 0.5, 0.3)])
    );
    // Periodic along z: the periodic box there.
    setup.walls.planes.retain(|p| p.normal.z == 0.0);
    setup.periodic = Some(
        eddy_spatial::PeriodicBox::new(Vec3::splat(-1.0), Vec3::splat(1.0), [false, false, true])
            .unwrap(),
    );
    let [lo, hi] = setup.tank_bounds(&start).unwrap();
    assert_eq!((lo.z, hi.z), (-1.0, 1.0));
    assert_eq!((lo.x, hi.x), (0.0, 1.6));
}
