//! The library's numbers in the browser: the convex reference case through wasm32 in headless
//! Chromium (`wasm-bindgen-test-runner`) must give the same numbers as natively.
#![cfg(target_arch = "wasm32")]

use saddlepath::noise::{Stream, seeded};
use saddlepath::smp::Product;
use saddlepath::{Dmp, Preset, Smp, Task, TransformationSystem, Weights, cost, learn, rollout};
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

/// The reference spec's numbers (section c): convex path, K = 10, the script's defaults.
const DMP_LEARNED: f64 = 164.891_491_907_333_57;
const SMP_LEARNED_NOISE0: f64 = 165.769_497_377_162_25;
const DMP_SCALED: f64 = 7_065.782_798_860_519;

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[wasm_bindgen_test]
fn dmp_reference_costs_in_the_browser() {
    let system = TransformationSystem::default();
    let path = Preset::Convex.trajectory();
    let dmp = Dmp::paper(10).expect("dmp");
    let act = dmp.activations(&system).expect("activations");
    let task = Task::reference(&path);
    let learned = learn::reference_dmp(&system, &dmp, &path).expect("learns");
    let c = cost::script_cost(
        &rollout(&system, &act, &learned.weights, &task).expect("rollout"),
        &path,
    )
    .expect("cost");
    assert!(
        relative(c.total, DMP_LEARNED) < 1e-12,
        "learned DMP cost {}",
        c.total
    );
    let scaled = Weights::scaled_from_trajectory(&path, 10, 5.0).expect("scaled");
    let c = cost::script_cost(
        &rollout(&system, &act, &scaled, &task).expect("rollout"),
        &path,
    )
    .expect("cost");
    assert!(
        relative(c.total, DMP_SCALED) < 1e-12,
        "scaled DMP cost {}",
        c.total
    );
}

#[wasm_bindgen_test]
fn smp_reference_cost_without_noise_in_the_browser() {
    let system = TransformationSystem::default();
    let path = Preset::Convex.trajectory();
    let mut smp = Smp::paper(10).expect("smp");
    smp.epsilon.iter_mut().for_each(|e| *e = 0.0);
    let act = smp
        .activations(&system, &mut seeded(1, Stream::RolloutNoise))
        .expect("activations");
    let learned = learn::reference_smp(&system, &smp, &path, &act).expect("learns");
    let c = cost::script_cost(
        &rollout(&system, &act, &learned.weights, &Task::reference(&path)).expect("rollout"),
        &path,
    )
    .expect("cost");
    assert!(
        relative(c.total, SMP_LEARNED_NOISE0) < 1e-9,
        "learned SMP cost {}",
        c.total
    );
}

#[wasm_bindgen_test]
fn the_fast_channel_matches_the_dense_one_in_the_browser() {
    let system = TransformationSystem::default();
    let smp = Smp::paper(25).expect("smp");
    let fast = smp
        .activations_with(&system, &mut seeded(9, Stream::RolloutNoise), Product::Fast)
        .expect("fast");
    let dense = smp
        .activations_with(
            &system,
            &mut seeded(9, Stream::RolloutNoise),
            Product::Dense,
        )
        .expect("dense");
    for i in 0..25 {
        for (a, b) in fast.kernel(i).iter().zip(dense.kernel(i)) {
            assert!((a - b).abs() <= 1e-12, "kernel {i}: {a} vs {b}");
        }
    }
}

/// WebAssembly has its own batch `exp` (`batch_exp/simd128.rs`): it must give the scalar
/// function's bits everywhere, the ends of the range, NaN, infinities and odd lengths included.
#[wasm_bindgen_test]
fn the_simd128_batch_exp_is_the_scalar_exp_bit_for_bit() {
    let mut values: Vec<f64> = (0..20_001)
        .map(|i| -760.0 + 1480.0 * f64::from(i) / 20_000.0)
        .collect();
    values.extend([
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.0,
        -0.0,
        1e-300,
        -745.1,
        -745.2,
        -745.6,
        -708.4,
        709.7,
        709.8,
        710.0,
        -1000.0 * core::f64::consts::LN_2,
        1000.0 * core::f64::consts::LN_2,
    ]);
    let expected: Vec<u64> = values
        .iter()
        .map(|v| saddlepath::batch_exp::exp(*v).to_bits())
        .collect();
    for length in [values.len(), values.len() - 1, 1, 0] {
        let mut batch = values[..length].to_vec();
        saddlepath::batch_exp::exp_in_place(&mut batch);
        let bits: Vec<u64> = batch.iter().map(|v| v.to_bits()).collect();
        assert_eq!(bits, expected[..length], "length {length}");
    }
}
