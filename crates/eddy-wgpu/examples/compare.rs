//! Scratch: one step serial vs wgpu for every built-in and structure.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]
use eddy_solvers::{Backend, Serial, SerialBackend};
use eddy_spatial::StructureKind;
fn main() {
    let steps: usize = std::env::args().nth(1).map_or(1, |s| s.parse().unwrap());
    for (name, _) in eddy_scene::BUILTINS {
        let scene = eddy_scene::Scene::load(name).unwrap();
        for kind in StructureKind::ALL {
            let mut setup = scene.setup.clone();
            setup.neighbours = kind;
            let mut cpu = SerialBackend::new(setup.clone(), Serial).unwrap();
            let gpu = eddy_wgpu::GpuContext::new().unwrap();
            let t = std::time::Instant::now();
            let mut g = eddy_wgpu::GpuBackend::new(setup, gpu).unwrap();
            for _ in 0..steps {
                cpu.step().unwrap();
                g.step().unwrap();
            }
            let a = cpu.read_state().unwrap().clone();
            let b = g.read_state().unwrap().clone();
            let (sa, sb) = (a.slots_by_id(), b.slots_by_id());
            let mut drho = 0f32;
            let mut dacc = 0f32;
            let mut amax = 0f32;
            for (&i, &j) in sa.iter().zip(&sb) {
                drho = drho.max((a.densities[i] - b.densities[j]).abs() / a.densities[i]);
                dacc = dacc.max((a.accelerations[i] - b.accelerations[j]).length());
                amax = amax.max(a.accelerations[i].length());
            }
            println!(
                "{name:16} {:8} n={} {} drho={drho:.2e} dacc={dacc:.2e} amax={amax:.2e} drops cpu {} gpu {} ({:.0} ms)",
                kind.name(),
                a.len(),
                b.len(),
                cpu.dropped(),
                g.dropped(),
                t.elapsed().as_secs_f64() * 1e3
            );
        }
    }
}
