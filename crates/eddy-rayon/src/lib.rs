//! The Eddy solver on every CPU core: the per-particle physics of
//! `eddy-solvers`, scheduled with rayon, and the neighbour structures built
//! in parallel. Each particle gathers from its neighbours and the only
//! reductions are maxima with index tie-breaks, so results are bitwise
//! identical to the serial backend for any thread count. It holds no
//! physics of its own: only the schedule (`eddy-solvers` has the physics).
//!
//! # Example
//!
//! ```
//! use eddy_rayon::{Rayon, RayonBackend};
//! use eddy_solvers::{Backend, Serial, SerialBackend, dam_break_benchmark};
//!
//! let (setup, particles) = dam_break_benchmark(6);
//! let mut parallel = RayonBackend::new(setup.clone(), particles.clone(), Rayon::with_threads(2)?)?;
//! let mut serial = SerialBackend::new(setup, particles, Serial)?;
//! for _ in 0..5 {
//!     parallel.step()?;
//!     serial.step()?;
//! }
//! assert_eq!(parallel.read_state()?, serial.read_state()?);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::sync::Arc;

use eddy_kernels::Lanes;
use eddy_solvers::hooks::{max_each_lanes_in, max_pairs};
use eddy_solvers::{Executor, Simulation};
use eddy_spatial::{CLUSTER, Schedule};
use rayon::prelude::*;

/// Below this many particles a pass runs serially: rayon's fork-join costs
/// more than it saves. (The result is the same either way.)
const MIN_PARALLEL: usize = 2048;

/// Clusters one task of [`Executor::max_each_lanes`] scans (4,096
/// particles at eight lanes).
const MAX_CHUNK: usize = 4096 / CLUSTER;

/// The rayon executor: rayon's global pool, or a pool of its own.
#[derive(Debug, Clone, Default)]
pub struct Rayon {
    pool: Option<Arc<rayon::ThreadPool>>,
}

impl Rayon {
    /// Runs on rayon's global thread pool (all cores, or `RAYON_NUM_THREADS`).
    pub fn global() -> Self {
        Rayon { pool: None }
    }

    /// Runs on a pool of its own with `threads` threads.
    ///
    /// # Errors
    /// If the pool cannot be created.
    pub fn with_threads(threads: usize) -> Result<Self, rayon::ThreadPoolBuildError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        Ok(Rayon {
            pool: Some(Arc::new(pool)),
        })
    }

    fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.pool {
            Some(pool) => pool.install(f),
            None => f(),
        }
    }
}

impl Executor for Rayon {
    fn name(&self) -> &'static str {
        "rayon"
    }

    fn for_each<T: Send, F: Fn(usize, &mut T) + Sync + Send>(&self, out: &mut [T], f: F) {
        if out.len() < MIN_PARALLEL {
            return eddy_solvers::Serial.for_each(out, f);
        }
        self.install(|| out.par_iter_mut().enumerate().for_each(|(i, o)| f(i, o)));
    }

    fn for_each_chunk<T: Send, F: Fn(usize, &mut [T]) + Sync + Send>(
        &self,
        out: &mut [T],
        len: usize,
        f: F,
    ) {
        if out.len() < MIN_PARALLEL {
            return eddy_solvers::Serial.for_each_chunk(out, len, f);
        }
        self.install(|| {
            out.par_chunks_mut(len)
                .enumerate()
                .for_each(|(c, chunk)| f(c, chunk));
        });
    }

    fn for_each_chunk2<A: Send, B: Send, F: Fn(usize, &mut [A], &mut [B]) + Sync + Send>(
        &self,
        a: &mut [A],
        b: &mut [B],
        len: usize,
        f: F,
    ) {
        if a.len() < MIN_PARALLEL {
            return eddy_solvers::Serial.for_each_chunk2(a, b, len, f);
        }
        self.install(|| {
            a.par_chunks_mut(len)
                .zip(b.par_chunks_mut(len))
                .enumerate()
                .for_each(|(c, (a, b))| f(c, a, b));
        });
    }

    fn for_each2<A: Send, B: Send, F: Fn(usize, &mut A, &mut B) + Sync + Send>(
        &self,
        a: &mut [A],
        b: &mut [B],
        f: F,
    ) {
        if a.len() < MIN_PARALLEL {
            return eddy_solvers::Serial.for_each2(a, b, f);
        }
        self.install(|| {
            a.par_iter_mut()
                .zip(b.par_iter_mut())
                .enumerate()
                .for_each(|(i, (a, b))| f(i, a, b));
        });
    }

    fn for_each3<A: Send, B: Send, C: Send, F: Fn(usize, &mut A, &mut B, &mut C) + Sync + Send>(
        &self,
        a: &mut [A],
        b: &mut [B],
        c: &mut [C],
        f: F,
    ) {
        if a.len() < MIN_PARALLEL {
            return eddy_solvers::Serial.for_each3(a, b, c, f);
        }
        self.install(|| {
            a.par_iter_mut()
                .zip(b.par_iter_mut())
                .zip(c.par_iter_mut())
                .enumerate()
                .for_each(|(i, ((a, b), c))| f(i, a, b, c));
        });
    }

    fn max_each_lanes<const N: usize, F: Fn(usize) -> [Lanes; N] + Sync + Send>(
        &self,
        n: usize,
        f: F,
    ) -> [(f32, usize); N] {
        if n < MIN_PARALLEL {
            return eddy_solvers::Serial.max_each_lanes(n, f);
        }
        // Chunks scanned serially, then their maxima combined: `max_pair`
        // is associative and commutative, so the split does not matter.
        let clusters = n.div_ceil(CLUSTER);
        self.install(|| {
            (0..clusters.div_ceil(MAX_CHUNK))
                .into_par_iter()
                .map(|k| {
                    let chunk = k * MAX_CHUNK..((k + 1) * MAX_CHUNK).min(clusters);
                    max_each_lanes_in(chunk, n, &f)
                })
                .reduce(|| [(f32::NEG_INFINITY, 0); N], max_pairs)
        })
    }

    fn schedule(&self, n: usize) -> Schedule {
        if n < MIN_PARALLEL {
            Schedule::Serial
        } else {
            Schedule::Parallel
        }
    }

    fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        Rayon::install(self, f)
    }
}

/// The rayon backend.
pub type RayonBackend = Simulation<Rayon>;
