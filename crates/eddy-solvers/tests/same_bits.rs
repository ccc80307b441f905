//! The same bits by different routes: every Verlet-list skin, list reuse
//! through sort steps and fast particles give the bits of rebuilding every
//! step, and each SIMD lane of a cluster gives the bits of its particle
//! evaluated alone.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_solvers::{
    Backend, EquationOfState, FluidParams, PressureForce, Serial, SerialBackend, TimeStep,
    WallWeightTable,
};
use eddy_spatial::{CLUSTER, NeighbourSearch, samples};
use glam::Vec3;

mod common;
use common::dam_break;

/// Every bit of a vector array, for exact comparisons.
fn bits(v: &[Vec3]) -> Vec<u32> {
    v.iter()
        .flat_map(|p| p.to_array().map(f32::to_bits))
        .collect()
}

/// The Verlet lists' skin decides only how often the lists are rebuilt:
/// they are filtered by `h` and ascending, so every skin (and rebuilding
/// every step) gives the same bits. A neighbour lost by reusing lists too
/// long would change the densities by percents. (No re-sorting here: the
/// cell order, and so the slot order sums run in, depends on the cell
/// size, which grows with the skin.)
#[test]
fn the_neighbour_skin_changes_no_bit() {
    let steps = 60;
    let mut results = Vec::new();
    for skin in [0.0, 0.05, 0.1, 0.5] {
        let (mut setup, particles) = dam_break(8, 0.02);
        setup.neighbour_skin = skin;
        setup.sort_every = 0;
        let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
        let mut rebuilds = 0;
        let mut last = Vec::new();
        for _ in 0..steps {
            sim.step().unwrap();
            if sim.lists().reference() != last.as_slice() {
                rebuilds += 1;
                last = sim.lists().reference().to_vec();
            }
        }
        let state = sim.read_state().unwrap().clone();
        results.push((skin, rebuilds, state));
    }
    let (_, rebuilt_every_step, reference) = &results[0];
    assert_eq!(*rebuilt_every_step, steps);
    for (skin, rebuilds, state) in &results[1..] {
        assert!(
            *rebuilds < steps / 2,
            "skin {skin}: rebuilt {rebuilds} times"
        );
        assert_eq!(state.ids, reference.ids, "skin {skin}");
        assert_eq!(
            bits(&state.positions),
            bits(&reference.positions),
            "skin {skin}"
        );
        assert_eq!(
            bits(&state.velocities),
            bits(&reference.velocities),
            "skin {skin}"
        );
        let densities = |p: &eddy_solvers::Particles| -> Vec<u32> {
            p.densities.iter().map(|d| d.to_bits()).collect()
        };
        assert_eq!(densities(state), densities(reference), "skin {skin}");
    }
    // The largest skin reuses its lists the longest.
    assert!(results[3].1 <= results[1].1);
}

/// The pairwise reuse test queries the structure the lists were built
/// from: a sort step that leaves the order (and the lists) as they are
/// must leave that structure too. Sorting every step, the structure's
/// offsets are those of the lists' reference positions after every step.
#[test]
fn the_structure_stays_the_lists_own_through_sort_steps() {
    let (mut setup, particles) = dam_break(8, 0.02);
    setup.sort_every = 1;
    setup.time_step = TimeStep::Fixed(5e-4);
    let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
    let mut kept = 0;
    for _ in 0..40 {
        let before = sim.lists().reference().to_vec();
        sim.step().unwrap();
        let reference = sim.lists().reference();
        if reference == before.as_slice() && reference != sim.particles().positions.as_slice() {
            kept += 1;
        }
        for i in (0..reference.len()).step_by(37) {
            NeighbourSearch::for_each_neighbour(sim.structure(), i, |n| {
                assert_eq!(n.r, reference[i] - reference[n.index], "particle {i}");
            });
        }
    }
    assert!(kept > 10, "the lists outlasted only {kept} sort steps");
}

/// Where particles move so fast that lists within `h (1 + skin)` would not
/// last two steps, they are built for `h` alone (a wider search would not
/// pay), and the result is still the same bits as rebuilding every step.
#[test]
fn fast_particles_drop_the_skin_and_change_no_bit() {
    let run = |skin: f32| {
        let (mut setup, mut particles) = dam_break(8, 0.02);
        setup.neighbour_skin = skin;
        setup.sort_every = 0;
        setup.time_step = TimeStep::Fixed(5e-4);
        // 3 m/s sideways: 1.5 mm a step against a skin/2 of 2 mm.
        for (k, v) in particles.velocities.iter_mut().enumerate() {
            *v = Vec3::new(if k % 2 == 0 { 3.0 } else { -3.0 }, 0.0, 0.0);
        }
        let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
        let mut supports = Vec::new();
        for _ in 0..12 {
            sim.step().unwrap();
            supports.push(sim.structure().support());
        }
        (sim.read_state().unwrap().clone(), supports)
    };
    let (reference, _) = run(0.0);
    let (state, supports) = run(0.1);
    let h = 0.04f32;
    assert!(
        supports.contains(&h),
        "never dropped the skin: {supports:?}"
    );
    assert!(
        supports.iter().any(|&s| s > h),
        "never used the skin: {supports:?}"
    );
    assert_eq!(bits(&state.positions), bits(&reference.positions));
    assert_eq!(bits(&state.accelerations), bits(&reference.accelerations));
}

/// The gathers run four particles at a time, one SIMD lane each, over
/// their cluster's shared candidate list; each lane must give exactly the
/// bits of the one-particle evaluation over that particle's own
/// neighbours, for every pressure form, with two fluids, viscosity and
/// surface tension.
#[test]
fn cluster_lanes_give_each_particle_its_own_bits() {
    use eddy_solvers::physics::{self, Cluster, Fields, Kernels, One, Phases};
    use eddy_spatial::{UniformGrid, VerletLists};

    let dx = 0.02;
    // A jittered block (deterministic), 1,001 particles: the last cluster
    // is partly padding.
    let mut x = samples::lattice_block([11, 13, 7], dx, Vec3::splat(0.1));
    for (k, p) in x.iter_mut().enumerate() {
        let s = (k as f32 * 0.618_034).fract() - 0.5;
        *p += Vec3::new(s, -0.7 * s, 0.3 * s) * (0.4 * dx);
    }
    x.truncate(1001);
    let n = x.len();
    let v: Vec<Vec3> = (0..n)
        .map(|k| Vec3::new((k % 7) as f32, (k % 5) as f32 - 2.0, (k % 3) as f32) * 0.1)
        .collect();
    let of: Vec<u8> = (0..n).map(|k| u8::from(k % 3 == 0)).collect();
    let mut water = FluidParams::water();
    water.viscosity = 0.2;
    water.surface_tension = 0.07;
    water.surface_threshold = 1.0;
    let mut oil = water;
    oil.rest_density = 800.0;
    oil.viscosity = 0.5;
    let h = 2.0 * dx;
    let skin = 0.1 * h;
    let mut grid = UniformGrid::default();
    grid.build(&x, h + skin).unwrap();
    let mut lists = VerletLists::default();
    lists.build(&grid, &x, h, skin);
    let q = lists.query(&x);
    let models = [
        eddy_solvers::ModelPreset::Muller2003.model(),
        eddy_solvers::ModelPreset::Consistent.model(),
        eddy_solvers::Model {
            density_kernel: eddy_kernels::KernelKind::WendlandC2,
            gradient_kernel: eddy_kernels::KernelKind::Spiky,
            pressure_force: PressureForce::Monaghan,
            viscous_form: eddy_solvers::ViscousForm::Morris,
            density_form: eddy_solvers::DensityForm::Summation,
        },
    ];
    let forms = [
        PressureForce::Muller,
        PressureForce::Monaghan,
        PressureForce::MonaghanRenormalised,
    ];
    for (model, form) in models.iter().flat_map(|&m| forms.map(|f| (m, f))) {
        let model = eddy_solvers::Model {
            pressure_force: form,
            ..model
        };
        let kernels = Kernels::new(h, model).unwrap();
        let fluids = [water, oil];
        let masses = [water.particle_mass(h, dx), oil.particle_mass(h, dx)];
        let phases = Phases {
            of: &of,
            mass: &masses,
            fluids: &fluids,
        };
        let one = |i| One { s: &q, i };
        let rho: Vec<f32> = (0..n)
            .map(|i| physics::density(&q, &kernels, phases, i))
            .collect();
        let p: Vec<f32> = rho
            .iter()
            .zip(&of)
            .map(|(&r, &o)| fluids[usize::from(o)].pressure(r))
            .collect();
        let kappa: Vec<f32> = (0..n)
            .map(|i| physics::inverse_renormalisation_of(&one(i), &kernels, phases))
            .collect();
        let pressure_terms: Vec<f32> = (0..n).map(|i| p[i] / (rho[i] * rho[i])).collect();
        let terms: Vec<[f32; 2]> = (0..n)
            .map(|i| physics::muller_terms(&kernels, phases.mass_of(i), rho[i], p[i]))
            .collect();
        let f = Fields {
            densities: &rho,
            pressures: &p,
            velocities: &v,
            inverse_kappa: &kappa,
            muller_terms: &terms,
            pressure_terms: &pressure_terms,
        };
        let g = Vec3::new(0.0, -9.81, 0.0);
        for c in 0..lists.clusters() {
            let cluster = Cluster { q: &q, c };
            let lanes_rho = physics::density_of(&cluster, &kernels, phases).to_array();
            let lanes_kappa =
                physics::inverse_renormalisation_of(&cluster, &kernels, phases).to_array();
            let lanes_a =
                physics::forces_of(&cluster, &kernels, phases, g, f).map(|l| l.to_array());
            let lanes_st =
                physics::surface_tension_of(&cluster, &kernels, phases, &rho).map(|l| l.to_array());
            for k in 0..CLUSTER {
                let i = c * CLUSTER + k;
                if i >= n {
                    break;
                }
                let lane = |l: [[f32; CLUSTER]; 3]| Vec3::new(l[0][k], l[1][k], l[2][k]);
                assert_eq!(
                    lanes_rho[k].to_bits(),
                    rho[i].to_bits(),
                    "{form:?}: density of {i}"
                );
                assert_eq!(
                    lanes_kappa[k].to_bits(),
                    kappa[i].to_bits(),
                    "{form:?}: κ of {i}"
                );
                let a = physics::forces(&q, &kernels, phases, g, f, i);
                assert_eq!(
                    bits(&[lane(lanes_a)]),
                    bits(&[a]),
                    "{form:?}: forces on {i}"
                );
                let st = physics::surface_tension(&q, &kernels, phases, &rho, i);
                assert_eq!(
                    bits(&[lane(lanes_st)]),
                    bits(&[st]),
                    "{form:?}: tension on {i}"
                );
            }
        }
        // The comparison means something: forces and tension are not zero.
        assert!(
            (0..n).any(|i| physics::surface_tension(&q, &kernels, phases, &rho, i) != Vec3::ZERO)
        );
        assert!(
            (0..n).any(|i| (physics::forces(&q, &kernels, phases, g, f, i) - g).length() > 1.0)
        );
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

    /// The lane forms of the per-particle wall and pressure passes give
    /// each lane the bits of the `f32` functions: the push-back, which
    /// walls are beyond `h` (where the wall weight is an exact zero), and
    /// the equation of state (whole and fractional Tait exponents, linear,
    /// clamped or not).
    #[test]
    fn wall_and_pressure_lanes_give_the_scalar_bits(
        coords in proptest::collection::vec(-0.05f32..0.45, CLUSTER * 3),
        densities in proptest::collection::vec(900.0f32..1100.0, CLUSTER),
        dt in 1e-4f32..1e-2,
        gamma in proptest::sample::select(vec![7.0f32, 7.5, 1.0]),
        clamp in proptest::bool::ANY,
    ) {
        use eddy_kernels::Lanes;
        let dx = 0.02;
        let planes = eddy_solvers::Plane::tank(Vec3::ZERO, Vec3::new(0.4, 0.3, 0.2));
        let x: Vec<Vec3> = coords.chunks(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
        let lanes = |k: usize| Lanes::from(std::array::from_fn::<f32, CLUSTER, _>(|l| x[l][k]));
        let xl = [lanes(0), lanes(1), lanes(2)];
        let push = eddy_solvers::hooks::push_back_of(&planes, 0.5 * dx, dt, xl).map(|v| v.to_array());
        let table = WallWeightTable::new(eddy_kernels::KernelKind::Poly6, 2.0 * dx, dx, 1.0).unwrap();
        let beyond = eddy_solvers::hooks::beyond_of(&planes, table.support(), xl).to_array();
        for l in 0..CLUSTER {
            let scalar = eddy_solvers::hooks::push_back(&planes, 0.5 * dx, dt, x[l]);
            let lane = Vec3::new(push[0][l], push[1][l], push[2][l]);
            proptest::prop_assert_eq!(bits(&[lane]), bits(&[scalar]), "push-back of {}", l);
            let near = planes.iter().any(|p| p.distance(x[l]) < table.support());
            proptest::prop_assert_eq!(beyond[l].to_bits() != 0, !near, "beyond of {}", l);
            if !near {
                proptest::prop_assert_eq!(table.density(&planes, x[l]).to_bits(), 0);
            }
            // Push-back and wall density, plainly: every wall in order,
            // none skipped (the sum of wall weights as an iterator sum).
            let mut plain = Vec3::ZERO;
            for p in &planes {
                let d = p.distance(x[l]);
                let c = if d < 0.5 * dx { (0.5 * dx - d) / (dt * dt) } else { 0.0 };
                plain += Vec3::new(c * p.normal.x, c * p.normal.y, c * p.normal.z);
            }
            proptest::prop_assert_eq!(bits(&[scalar]), bits(&[plain]), "plain push-back of {}", l);
            let wall: f32 = planes.iter().map(|p| table.value(p.distance(x[l]))).sum();
            proptest::prop_assert_eq!(table.density(&planes, x[l]).to_bits(), wall.to_bits());
            let cluster = table.density_lanes(&planes, xl);
            proptest::prop_assert_eq!(cluster.map(|w| w[l].to_bits()).unwrap_or(0), wall.to_bits());
        }
        let any_near = (0..CLUSTER)
            .any(|l| planes.iter().any(|p| p.distance(x[l]) < table.support()));
        proptest::prop_assert_eq!(table.density_lanes(&planes, xl).is_some(), any_near);
        for eos in [
            EquationOfState::Tait { speed_of_sound: 30.0, gamma },
            EquationOfState::Linear { stiffness: 3.0 },
        ] {
            let mut fluid = FluidParams::water();
            fluid.eos = eos;
            fluid.clamp_negative_pressure = clamp;
            let rho: [f32; CLUSTER] = std::array::from_fn(|l| densities[l]);
            let lanes = fluid.pressure(Lanes::from(rho)).to_array();
            for l in 0..CLUSTER {
                proptest::prop_assert_eq!(
                    lanes[l].to_bits(),
                    fluid.pressure(rho[l]).to_bits(),
                    "{:?}: pressure of {}", eos, rho[l]
                );
            }
        }
    }
}
