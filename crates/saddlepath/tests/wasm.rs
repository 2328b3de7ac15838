//! The library's numbers in the browser: the convex reference case through wasm32 in headless
//! Chromium (`wasm-bindgen-test-runner`) must give the same numbers as natively.
#![cfg(target_arch = "wasm32")]

use saddlepath::StepRule;
use saddlepath::internals::Channel;
use saddlepath::noise::{Stream, seeded};
use saddlepath::{Dmp, Preset, Smp, Task, TransformationSystem, Weights, cost, learn, rollout};
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

/// The reference numbers (`docs/reference.md` §4.1): convex path, K = 10, the script's defaults.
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
        .activations_with(
            &system,
            &mut seeded(9, Stream::RolloutNoise),
            StepRule::Fast,
        )
        .expect("fast");
    let dense = smp
        .activations_with(
            &system,
            &mut seeded(9, Stream::RolloutNoise),
            StepRule::Definition,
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
        .map(|v| saddlepath::internals::exp(*v).to_bits())
        .collect();
    for length in [values.len(), values.len() - 1, 1, 0] {
        let mut batch = values[..length].to_vec();
        saddlepath::internals::exp_in_place(&mut batch);
        let bits: Vec<u64> = batch.iter().map(|v| v.to_bits()).collect();
        assert_eq!(bits, expected[..length], "length {length}");
    }
}

/// Every state of a run through a [`Channel`] stepped by hand (the portable step), as bits, and
/// the step it diverged at, if it did.
fn portable_run(smp: &Smp, system: &TransformationSystem, seed: u64) -> (Vec<u64>, Option<usize>) {
    let network = saddlepath::internals::network(smp).expect("valid");
    let mut channel = Channel::new(&network, smp, &mut seeded(seed, Stream::RolloutNoise));
    let mut bits = Vec::new();
    for step in 0..system.steps {
        if channel.step(&network, system.dt_secs, step).is_err() {
            return (bits, Some(step));
        }
        bits.extend(channel.state().iter().map(|v| v.to_bits()));
    }
    (bits, None)
}

/// The same through [`Smp::activations`], which takes the WebAssembly SIMD kernel for K ≤ 16.
fn dispatched_run(
    smp: &Smp,
    system: &TransformationSystem,
    seed: u64,
) -> (Vec<u64>, Option<usize>) {
    match smp.activations(system, &mut seeded(seed, Stream::RolloutNoise)) {
        Ok(act) => {
            let bits = (0..act.steps())
                .flat_map(|step| (0..act.kernels()).map(move |i| (step, i)))
                .map(|(step, i)| act.at(step, i).to_bits())
                .collect();
            (bits, None)
        }
        Err(saddlepath::Error::Diverged { step, .. }) => (Vec::new(), Some(step)),
        Err(e) => panic!("unexpected error {e}"),
    }
}

/// The WebAssembly SIMD channel (`smp/simd128.rs`) must give the portable step's bits: every K it
/// takes (odd ones have a padding saddle), both topologies, with and without noise and clamp,
/// and the same step when a run diverges.
#[wasm_bindgen_test]
fn the_simd128_channel_gives_the_portable_bits() {
    use rand::Rng;
    let mut rng = seeded(23, Stream::Weights);
    let system = TransformationSystem {
        steps: 300,
        ..TransformationSystem::default()
    };
    for case in 0..96 {
        let k = case % 17 + 1;
        let smp = saddlepath::internals::random_network(&mut rng, k, case);
        let seed = rng.random();
        let (portable, diverged) = portable_run(&smp, &system, seed);
        let (dispatched, dispatched_diverged) = dispatched_run(&smp, &system, seed);
        assert_eq!(dispatched_diverged, diverged, "case {case}: {smp:?}");
        if diverged.is_none() {
            assert_eq!(dispatched, portable, "case {case}: {smp:?}");
        }
    }
    // A run that blows up without a clamp: both stop at the same step.
    let mut smp = Smp::paper(10).expect("valid");
    smp.clamp = None;
    smp.a0 = vec![50.0; 10];
    smp.alpha = vec![400.0; 10];
    let (_, diverged) = portable_run(&smp, &system, 3);
    assert!(diverged.is_some(), "the network diverges");
    assert_eq!(dispatched_run(&smp, &system, 3).1, diverged);
}
