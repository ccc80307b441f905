//! No-slip walls against independent truth: the wall table against the
//! analytic half-space integral of the viscosity Laplacian (with Morris's
//! mirrored wall velocity), and a slab
//! sliding over a floor against Stokes' first problem (the momentum a
//! semi-infinite fluid loses to a wall at rest, `2 ρ U √(ν t / π)` per unit
//! area), with energy that only falls; free-slip walls take no momentum.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_solvers::{
    Backend, BoundaryModel, Energy, FluidParams, Particles, Pass, Serial, SerialBackend, Setup,
    SolverError, TimeStep, ViscousForm, WallWeightTable, Walls,
};
use eddy_spatial::samples;
use glam::Vec3;

/// `∫ β L dV` over the half-space beyond a wall at distance `d`, for a
/// radial Laplacian weight `L(r)` (zero from `h`), with Morris's mirrored
/// velocity difference `β = min(1 + d_w/d, 1.5)` for a point `d_w` deep in
/// the wall: a shell of radius `r` meets the half-space where `cos θ ≥
/// d/r` (θ from the wall's inward normal, reversed), at depth `d_w = r cos
/// θ − d`, so `β = min(r cos θ / d, 1.5)` and the shell adds `2π r² L(r)
/// ∫ β d(cos θ)`, integrated in closed form; Simpson over `r` (f64).
fn half_space(h: f64, d: f64, laplacian: impl Fn(f64) -> f64) -> f64 {
    let shell = |r: f64| {
        let c0 = d / r;
        let beta = if d == 0.0 {
            1.5
        } else {
            // β reaches its cap at cos θ = 1.5 d / r.
            let c1 = (1.5 * d / r).min(1.0);
            r / (2.0 * d) * (c1 * c1 - c0 * c0) + 1.5 * (1.0 - c1)
        };
        2.0 * std::f64::consts::PI * r * r * laplacian(r) * beta
    };
    let n = 2000;
    let step = (h - d) / f64::from(n);
    let mut sum = shell(d.max(1e-12)) + shell(h);
    for k in 1..n {
        sum += shell(d + f64::from(k) * step) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * step / 3.0
}

/// Müller's viscosity-kernel Laplacian `45/(π h⁶) (h − r)`, in f64.
fn muller_laplacian(h: f64) -> impl Fn(f64) -> f64 {
    move |r| 45.0 / (std::f64::consts::PI * h.powi(6)) * (h - r)
}

/// Morris's `−2 r W'(r) / (r² + η²)` for the cubic spline of support `h`
/// (`W = σ (6q³ − 6q² + 1)` to `q = ½`, `2σ (1 − q)³` beyond, `σ = 8/(π
/// h³)`), written out in f64.
fn morris_laplacian(h: f64) -> impl Fn(f64) -> f64 {
    move |r| {
        let (q, sigma) = (r / h, 8.0 / (std::f64::consts::PI * h.powi(3)));
        let dw = if q <= 0.5 {
            sigma / h * (18.0 * q * q - 12.0 * q)
        } else {
            -6.0 * sigma / h * (1.0 - q) * (1.0 - q)
        };
        -2.0 * r * dw / (r * r + f64::from(eddy_solvers::ViscousForm::MORRIS_ETA2) * h * h)
    }
}

/// The table of `form` against its half-space integral: exact at the
/// wall's scale within `tolerance` of `V(0)`, falling to zero at `h`.
fn check_table(form: ViscousForm, laplacian: impl Fn(f64) -> f64, tolerance: f64) -> f64 {
    let (dx, h) = (0.01f32, 0.02f32);
    let volume = dx * dx * dx;
    let model = eddy_solvers::Model {
        viscous_form: form,
        ..eddy_solvers::Model::default()
    };
    let table = WallWeightTable::viscous(model, h, dx, volume).unwrap();
    let scale = half_space(f64::from(h), 0.0, &laplacian);
    let mut last = f32::INFINITY;
    for k in 0..=10 {
        let d = k as f32 * 0.1 * h;
        let (v, exact) = (
            table.value(d),
            half_space(f64::from(h), f64::from(d), &laplacian),
        );
        // A lattice two spacings deep is a coarse quadrature of the
        // integral.
        assert!(
            (f64::from(v) - exact).abs() < tolerance * scale,
            "{form:?}, d = {d}: table {v}, integral {exact}"
        );
        assert!(v <= last && v >= 0.0, "V falls to zero from the wall");
        last = v;
    }
    assert_eq!(table.value(h), 0.0);
    scale
}

#[test]
fn the_no_slip_table_is_the_half_space_integral_of_the_viscous_laplacian() {
    let h = 0.02f64;
    let scale = check_table(ViscousForm::Muller, muller_laplacian(h), 0.06);
    // At the wall itself: 1.5 × half the full-space integral 15/h².
    assert!((scale - 1.5 * 7.5 / (h * h)).abs() < 1e-6 * scale);
    check_table(ViscousForm::Morris, morris_laplacian(h), 0.06);
    // Morris's weight is a Laplacian: applied to `½ x²` over the whole
    // space, `∫ L(r) ½ x² dV = ∫ L(r) r²/6 4π r² dr`, it gives ∇²(½ x²) =
    // 1 (a little less for η > 0).
    let (n, l) = (2000, morris_laplacian(h));
    let f = |r: f64| l(r) * r * r / 6.0 * 4.0 * std::f64::consts::PI * r * r;
    let step = h / f64::from(n);
    let mut sum = f(1e-12) + f(h);
    for k in 1..n {
        sum += f(f64::from(k) * step) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    let laplacian = sum * step / 3.0;
    assert!(
        (0.98..=1.0).contains(&laplacian),
        "Morris's weight on ½ x²: {laplacian}"
    );
}

/// A slab `depth` deep sliding at `u` along x over a floor at y = 0, no
/// gravity, viscosity `mu`; the floor no-slip or not.
fn sliding_slab(no_slip: bool, mu: f32) -> (Setup, Particles) {
    let dx = 0.01;
    let mut fluid = FluidParams::water();
    fluid.viscosity = mu;
    let positions = samples::lattice_block([40, 20, 10], dx, Vec3::ZERO);
    let mut setup = Setup::new(fluid, dx);
    let mut particles = Particles::at_rest(positions);
    particles.velocities = vec![Vec3::X; particles.positions.len()];
    setup.gravity = Vec3::ZERO;
    setup.walls = Walls::new(
        vec![eddy_solvers::Plane::new(Vec3::ZERO, Vec3::Y).with_no_slip(no_slip)],
        BoundaryModel::WallPressure { restitution: 0.0 },
    );
    setup.time_step = TimeStep::Adaptive {
        cfl: 0.4,
        max_dt: 1e-3,
    };
    (setup, particles)
}

/// Momentum along x per unit floor area, and total energy, every 10 ms
/// to `end`.
fn slide((setup, particles): (Setup, Particles), end: f64) -> Vec<(f64, f64, f64)> {
    let (fluids, area) = (setup.fluids(), 40.0 * 10.0 * 0.01 * 0.01);
    let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
    let mass = f64::from(sim.particle_masses()[0]);
    let mut out = Vec::new();
    let mut next = 0.0;
    loop {
        if sim.time() >= next - 1e-9 {
            let p = sim.particles();
            let momentum: f64 = p.velocities.iter().map(|v| f64::from(v.x)).sum::<f64>() * mass;
            let e = Energy::of(
                p,
                sim.particle_masses(),
                &fluids,
                Vec3::ZERO,
                sim.last_step(),
            );
            let e = e.total();
            out.push((sim.time(), momentum / area, e));
            next += 0.01;
        }
        if sim.time() >= end {
            return out;
        }
        sim.step().unwrap();
    }
}

#[test]
fn a_slab_sliding_over_a_no_slip_floor_loses_the_momentum_of_stokes_first_problem() {
    // ν = 0.01 m²/s: the boundary layer √(ν t) is 5 spacings deep at the
    // end, a quarter of the slab, whose top it has not reached.
    let (mu, rho0, u, end) = (10.0f32, 1000.0, 1.0, 0.25);
    let nu = f64::from(mu) / rho0;
    let run = slide(sliding_slab(true, mu), end);
    let p0 = run[0].1;
    for w in run.windows(2) {
        let ((_, p_a, e_a), (t, p_b, e_b)) = (w[0], w[1]);
        assert!(p_b <= p_a, "t = {t}: the floor only takes momentum");
        assert!(e_b <= e_a * (1.0 + 1e-4), "t = {t}: energy {e_a} -> {e_b}");
    }
    // From 50 ms on (the layer 2 spacings deep), within 15 % of Stokes'
    // answer, and growing as √t: the ratio stays within 5 %.
    let ratios: Vec<f64> = run
        .iter()
        .skip(5)
        .map(|&(t, p, _)| {
            let exact = 2.0 * rho0 * u * (nu * t / std::f64::consts::PI).sqrt();
            println!("t = {t:.2}: lost {:.2} kg/(m s), Stokes {exact:.2}", p0 - p);
            (p0 - p) / exact
        })
        .collect();
    for r in &ratios {
        assert!((r - 1.0).abs() < 0.15, "lost / Stokes = {r}");
    }
    let (lo, hi) = ratios
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), &r| (lo.min(r), hi.max(r)));
    assert!(hi / lo < 1.05, "not √t: ratios {lo}..{hi}");

    // A free-slip floor takes nothing along it (the slab's own viscosity
    // moves no momentum in a uniform flow).
    let free = slide(sliding_slab(false, mu), 0.1);
    let (first, last) = (free[0].1, free[free.len() - 1].1);
    assert!((first - last).abs() < 1e-4 * first, "{first} -> {last}");
}

#[test]
fn no_slip_walls_plan_their_pass_and_need_a_viscosity() {
    let (setup, _) = sliding_slab(true, 1.0);
    assert!(eddy_solvers::Pass::plan(&setup).contains(&Pass::WallViscosity));
    let (free, _) = sliding_slab(false, 1.0);
    assert!(!eddy_solvers::Pass::plan(&free).contains(&Pass::WallViscosity));
    let (viscous_free, particles) = sliding_slab(true, 0.0);
    match SerialBackend::new(viscous_free, particles, Serial) {
        Err(SolverError::InvalidParameter { name, .. }) => assert_eq!(name, "no_slip"),
        other => panic!("expected an error, got {:?}", other.map(|_| ())),
    }
}
