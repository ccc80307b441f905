//! The stability map: by bisection, the largest CFL number `λ` (the
//! adaptive policy's factor, `dt = λ h / (c + |v|max)` and the other
//! bounds) at which the dam break stays stable, per integrator × model
//! preset × boundary model. Stable = the run survives (finite, energy
//! at most 1 % above its start, no particle behind a wall) and the solver
//! did not stop it (density within the setup's limit).

use std::time::Duration;

use eddy_solvers::{BoundaryModel, Integrator, ModelPreset, TimeStep};

use super::{Run, Verdict, cases, run_case};
use crate::backends::BackendKind;

/// One combination's answer.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Limit {
    pub integrator: String,
    pub preset: String,
    pub boundary: String,
    /// The largest stable `λ` found (the lower end of the last bracket),
    /// or 0 where even the smallest tried failed.
    pub stable_cfl: f64,
    /// The smallest unstable `λ` found (the upper end), if any was.
    pub unstable_cfl: Option<f64>,
    /// Why the first unstable run failed.
    pub failure: Option<String>,
    /// The largest `λ` at which the run at least does not blow up (energy
    /// not watched: finite, density within its limit, no leak).
    pub bounded_cfl: f64,
}

/// The bracket searched.
const LOW: f64 = 0.05;
const HIGH: f64 = 3.0;

fn boundaries(spacing: f32) -> [BoundaryModel; 4] {
    [
        BoundaryModel::WallPressure { restitution: 0.0 },
        BoundaryModel::Mirror { restitution: 0.0 },
        BoundaryModel::Harada {
            push_distance: 0.5 * spacing,
        },
        BoundaryModel::Muller { restitution: 0.0 },
    ]
}

/// One combination of the map, and whether energy counts.
#[derive(Clone, Copy)]
struct Combo {
    integrator: Integrator,
    preset: ModelPreset,
    boundary: BoundaryModel,
    watch_energy: bool,
}

/// Whether the dam break is stable at `λ`, and if not why.
fn stable(combo: Combo, cfl: f64, quick: bool) -> Result<(), String> {
    let Combo {
        integrator,
        preset,
        boundary,
        watch_energy,
    } = combo;
    let (mut setup, particles) = cases::dam_break();
    setup.integrator = integrator;
    setup.model = preset.model();
    setup.walls.model = boundary;
    setup.time_step = TimeStep::Adaptive {
        cfl: cfl as f32,
        max_dt: 1.0,
    };
    // The CFL guard would stop the run above 1 whatever happens.
    setup.limits.max_cfl = 1e3;
    let duration = if quick { 0.1 } else { 0.3 };
    let row = run_case(
        setup,
        particles,
        &Run {
            case: "stability map",
            group: "map",
            duration,
            backend: BackendKind::Serial,
            gpu: None,
            max_steps: u64::MAX,
            limit: Duration::from_secs(120),
            watch_energy,
        },
    );
    match row.verdict {
        Verdict::Survived => Ok(()),
        Verdict::Diagnosed(m) | Verdict::Failed(m) => Err(m),
    }
}

/// Bisects `combo`'s stability in log `λ` between [`LOW`] and [`HIGH`]:
/// the largest stable `λ` found (0 if even `LOW` fails), the smallest
/// unstable one, and why that failed.
fn bisect(combo: Combo, rounds: usize, quick: bool) -> (f64, Option<f64>, Option<String>) {
    let (mut lo, mut hi, mut failure) = (0.0, None::<f64>, None);
    let (mut a, mut b) = (LOW.ln(), HIGH.ln());
    match stable(combo, HIGH, quick) {
        Ok(()) => lo = HIGH,
        Err(m) => {
            hi = Some(HIGH);
            failure = Some(m);
            for _ in 0..rounds {
                let mid = 0.5 * (a + b);
                match stable(combo, mid.exp(), quick) {
                    Ok(()) => {
                        a = mid;
                        lo = mid.exp();
                    }
                    Err(m) => {
                        b = mid;
                        hi = Some(mid.exp());
                        failure = Some(m);
                    }
                }
            }
            if lo == 0.0 && stable(combo, LOW, quick).is_ok() {
                lo = LOW;
            }
        }
    }
    (lo, hi, failure)
}

/// The map: every integrator × preset × boundary (quick: the default
/// integrator and preset with every boundary), each bisected `rounds`
/// times.
pub fn stability_map(quick: bool) -> Vec<Limit> {
    let rounds = if quick { 3 } else { 6 };
    let integrators: Vec<Integrator> = if quick {
        vec![Integrator::default()]
    } else {
        Integrator::ALL.to_vec()
    };
    let presets: Vec<ModelPreset> = if quick {
        vec![ModelPreset::default()]
    } else {
        ModelPreset::ALL.to_vec()
    };
    let spacing = cases::dam_break().0.spacing;
    let mut out = Vec::new();
    for &integrator in &integrators {
        for &preset in &presets {
            for boundary in boundaries(spacing) {
                let combo = Combo {
                    integrator,
                    preset,
                    boundary,
                    watch_energy: true,
                };
                let (lo, hi, failure) = bisect(combo, rounds, quick);
                let bounded = Combo {
                    watch_energy: false,
                    ..combo
                };
                let (bounded_cfl, _, _) = bisect(bounded, rounds, quick);
                eprintln!(
                    "  map: {} / {} / {}: stable to λ = {lo:.3}{}; bounded to {bounded_cfl:.3}",
                    integrator.name(),
                    preset.name(),
                    boundary.name(),
                    hi.map_or(String::new(), |h| format!(", unstable at {h:.3}"))
                );
                out.push(Limit {
                    integrator: integrator.name().into(),
                    preset: preset.name().into(),
                    boundary: boundary.name().into(),
                    stable_cfl: lo,
                    unstable_cfl: hi,
                    failure,
                    bounded_cfl,
                });
            }
        }
    }
    out
}
