//! The step's maxima (time step, list reuse, divergence checks) are the
//! same from the serial and the rayon executor, whatever the chunking:
//! each against a plain definition of "the largest value, NaN above all,
//! the lowest index on ties".

#![allow(clippy::unwrap_used)]

use eddy_rayon::Rayon;
use eddy_solvers::{Executor, Serial};
use proptest::prelude::*;

/// The first NaN if there is one, else the largest value and the first
/// index holding it; `(−∞, 0)` for no values.
fn plainly(values: &[f32]) -> (f32, usize) {
    if let Some(i) = values.iter().position(|v| v.is_nan()) {
        return (f32::NAN, i);
    }
    let largest = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let at = values.iter().position(|&v| v == largest).unwrap_or(0);
    (largest, at)
}

/// Few distinct values, so ties are common; NaN and infinities now and then.
fn value() -> impl Strategy<Value = f32> {
    prop_oneof![
        8 => (0..6u8).prop_map(|k| f32::from(k) * 0.5),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NAN),
        1 => Just(-0.0f32),
    ]
}

fn bits((v, i): (f32, usize)) -> (u32, usize) {
    // Every NaN is the same NaN here: only its position matters.
    (if v.is_nan() { u32::MAX } else { v.to_bits() }, i)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Three quantities at once, over sizes from none to several parallel
    /// chunks, with a NaN planted (or not) far into the range.
    #[test]
    fn maxima_agree_with_the_definition(
        seed in proptest::collection::vec((value(), value(), value()), 1..64),
        n in prop_oneof![0..40usize, 2000..20_000usize],
        nan_at in proptest::option::of(0..20_000usize),
        threads in 1..4usize,
    ) {
        let mut q: [Vec<f32>; 3] = [0, 1, 2].map(|k| {
            (0..n)
                .map(|i| {
                    let (a, b, c) = seed[(i * 7 + k) % seed.len()];
                    [a, b, c][(i / seed.len() + k) % 3]
                })
                .collect()
        });
        if let Some(at) = nan_at.filter(|&at| at < n) {
            q[1][at] = f32::NAN;
        }
        let f = |i: usize| [q[0][i], q[1][i], q[2][i]];
        let expected = [0, 1, 2].map(|k| bits(plainly(&q[k])));
        let serial = Serial.max_each(n, f).map(bits);
        let parallel = Rayon::with_threads(threads).unwrap().max_each(n, f).map(bits);
        prop_assert_eq!(serial, expected);
        prop_assert_eq!(parallel, expected);
        let one = Rayon::with_threads(threads).unwrap().max(n, |i| q[2][i]);
        prop_assert_eq!(bits(one), expected[2]);
    }
}
