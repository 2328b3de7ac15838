//! The SMP as the paper prints it (eqs. 5-7, with the script's integration, `docs/reference.md`
//! §2.4): the definition that every fast kernel in `crate::kernels::smp` is tested against.
//!
//! - **Eq. (5), the forcing:** `f_d = Σ_i a_i w_{d,i}`, the activations after the step times the
//!   weights, with no normalisation ([`forcing`]).
//! - **Eq. (6), the channel:** `ȧ_i = a_i (α_i − Σ_j ρ_ij a_j) + ε_i ξ_i + u_i` (`u` is the input
//!   term `Σ_j C_ij z_j`), integrated as the script does, by explicit Euler with additive noise
//!   and a clamp after every step ([`step`]):
//!   `a ← clamp(a + a ⊙ (α − ρ a) dt + ε ⊙ √dt z + u dt, lower, upper)`, `z ~ N(0, 1)^K`.
//!   The script has no `τ` here and no input; it bounds every activation to `[0.0005, 1]`
//!   (`docs/reference.md` §3.4).
//! - **Eq. (7), the connection matrix,** entry by entry for per-saddle `α`, `β`, `ν`
//!   ([`rho_entry`]): `ρ_ii = α_i/β_i`; for the saddle `j` that hands over to `i`,
//!   `ρ_ij = (α_i − α_j/ν_j)/β_j` (SHCTools' indexing, `docs/reference.md` §3.5 and §5.3);
//!   `(α_i + α_j)/β_j` for every other pair in a cycle, `(α_i + α_j)/β_i` in the script's chain.
//!   A graph ([`super::Graph`], `docs/reference.md` §8.1) generalises the cycle: every
//!   predecessor `j` of `i` gets the hand-over entry (clipped at 0), every other pair (rivals on
//!   a branch among them) the cycle's `(α_i + α_j)/β_j`.
//!
//! `ρ` here is the matrix of the usual form `Σ_j ρ_ij a_j` (row `i` acts on saddle `i`). The
//! script multiplies the row vector `a ρ`, so its chain matrix is this one's transpose
//! (`docs/reference.md` §2.2); SHCTools' cycle (`shc_lv_createcycle(α, β, ν, −1)`, §5.3) is this
//! one as it stands. In a chain saddle `i − 1` hands over to `i` and the last saddle is a sink;
//! in a cycle saddle `K` also hands over to saddle 1.

use alloc::vec;
use alloc::vec::Vec;

use rand::Rng;

use super::{Smp, Topology};
use crate::error::{Error, Result, diverged};
use crate::kernels::smp::Draws;
use crate::math;
use crate::system::TransformationSystem;

/// Eq. (7): `ρ_ij`, the effect of saddle `j`'s activation on saddle `i`'s growth (row `i`,
/// column `j`, 0-based; see the module documentation for the cases). `i` and `j` must be below
/// `K`.
#[must_use]
pub fn rho_entry(smp: &Smp, i: usize, j: usize) -> f64 {
    let (alpha, beta, nu) = (&smp.alpha, &smp.beta, &smp.nu);
    let k = smp.kernels();
    if let Some(graph) = &smp.graph {
        return if i == j {
            alpha[i] / beta[i]
        } else if graph.hands_over(j, i) {
            ((alpha[i] - alpha[j] / nu[j]) / beta[j]).max(0.0)
        } else {
            (alpha[i] + alpha[j]) / beta[j]
        };
    }
    let hands_over = match smp.topology {
        Topology::Chain => j + 1 == i,
        Topology::Cycle => k > 1 && (j + 1) % k == i,
    };
    if i == j {
        alpha[i] / beta[i]
    } else if hands_over {
        let entry = (alpha[i] - alpha[j] / nu[j]) / beta[j];
        match smp.topology {
            // Validation keeps it at or above 0 (`docs/reference.md` §6.6).
            Topology::Chain => entry,
            // SHCTools clips the matrix at 0.
            Topology::Cycle => entry.max(0.0),
        }
    } else {
        match smp.topology {
            // The script's ρ_ji = (α_j + α_i)/β_i, read transposed (`docs/reference.md` §2.2).
            Topology::Chain => (alpha[i] + alpha[j]) / beta[i],
            Topology::Cycle => (alpha[i] + alpha[j]) / beta[j],
        }
    }
}

/// Eq. (7): the whole `K × K` matrix `ρ`, row-major (`ρ[i K + j] = ρ_ij`).
#[must_use]
pub fn rho(smp: &Smp) -> Vec<f64> {
    let k = smp.kernels();
    (0..k * k)
        .map(|index| rho_entry(smp, index / k, index % k))
        .collect()
}

/// `ρ a` with the dense matrix (`rho` from [`rho`]), each row summed in saddle order.
pub fn rho_times(rho: &[f64], a: &[f64], out: &mut [f64]) {
    let k = a.len();
    for (o, row) in out.iter_mut().zip(rho.chunks_exact(k)) {
        *o = row.iter().zip(a).map(|(r, x)| r * x).sum();
    }
}

/// Eq. (6), one step of the script's integration: `next = clamp(a + a ⊙ (α − ρ a) dt +
/// ε ⊙ √dt z + u dt)` with the SMP's clamp (none if it has none). `rho` is [`rho`]`(smp)`;
/// `z` and `u` have `K` values (`u` may be empty for no input). Returns whether any new
/// activation diverged (not finite, or beyond `crate::error::DIVERGENCE_LIMIT`).
#[must_use]
pub fn step(
    smp: &Smp,
    rho: &[f64],
    dt: f64,
    a: &[f64],
    z: &[f64],
    u: &[f64],
    next: &mut [f64],
) -> bool {
    let k = a.len();
    let mut product = vec![0.0; k];
    rho_times(rho, a, &mut product);
    let (lower, upper) = smp
        .clamp
        .map_or((f64::NEG_INFINITY, f64::INFINITY), |c| (c.lower, c.upper));
    let sqrt_dt = math::sqrt(dt);
    let mut bad = false;
    for i in 0..k {
        let drift = a[i] + a[i] * (smp.alpha[i] - product[i]) * dt;
        let noisy = drift + smp.epsilon[i] * sqrt_dt * z[i];
        let driven = match u.get(i) {
            Some(u) => noisy + u * dt,
            None => noisy,
        };
        next[i] = driven.clamp(lower, upper);
        bad |= diverged(next[i]);
    }
    bad
}

/// Eq. (5): one dimension's forcing `f_d = Σ_i a_i w_{d,i}` from the activations `a` after the
/// step and that dimension's weights (the sum both models share:
/// [`crate::activations::forcing_at`]).
#[must_use]
pub fn forcing(a: &[f64], weights: &[f64]) -> f64 {
    crate::activations::forcing_at(weights, a)
}

/// The definition's run: every step of `system` from `smp.a0` by [`step`], each state handed to
/// `sink(k, a_{k+1})`, with the same draws as the fast kernels (`K` standard normals a step from
/// the noise seeded by `rng`; none drawn without noise). `smp` must be valid.
///
/// # Errors
/// [`Error::Diverged`] naming the step where an activation diverged.
pub(crate) fn run<R: Rng + ?Sized>(
    smp: &Smp,
    system: &TransformationSystem,
    rng: &mut R,
    sink: &mut impl FnMut(usize, &[f64]),
) -> Result<()> {
    let k = smp.kernels();
    let rho = rho(smp);
    let noisy = smp.epsilon.iter().any(|e| *e != 0.0);
    let mut draws = Draws::new(k, noisy, rng);
    let (mut a, mut next) = (smp.a0.clone(), vec![0.0; k]);
    for index in 0..system.steps {
        let z = draws.next_step(k);
        let bad = step(smp, &rho, system.dt_secs, &a, z, &[], &mut next);
        core::mem::swap(&mut a, &mut next);
        if bad {
            return Err(Error::Diverged {
                step: index,
                quantity: "saddle activation",
            });
        }
        sink(index, &a);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use rand::Rng;

    use super::*;
    use crate::internals::random_network;
    use crate::noise::{Stream, seeded};

    /// The largest relative difference between the fast `O(K)` product and the printed `ρ a`.
    fn worst_product_error(
        smp: &Smp,
        network: &crate::kernels::smp::SaddleNetwork,
        seed: u64,
    ) -> f64 {
        let k = smp.kernels();
        let rho = rho(smp);
        let mut rng = seeded(seed, Stream::Weights);
        let mut worst: f64 = 0.0;
        for _ in 0..8 {
            let a: Vec<f64> = (0..k).map(|_| rng.random_range(0.0..1.0)).collect();
            let (mut fast, mut printed) = (vec![0.0; k], vec![0.0; k]);
            network.product_fast(&a, &mut fast);
            rho_times(&rho, &a, &mut printed);
            let scale = rho.iter().map(|r| r.abs()).sum::<f64>() / k as f64;
            for (f, p) in fast.iter().zip(&printed) {
                worst = worst.max((f - p).abs() / scale);
            }
        }
        worst
    }

    /// Random per-saddle `α`, `β`, `ν` (as timing design gives them), chains and cycles, at `K`
    /// where the portable fast step runs (above the vector kernels' 16) and below.
    fn random_smps() -> impl Iterator<Item = Smp> {
        let mut rng = seeded(77, Stream::Weights);
        (0..60).map(move |case| {
            let k = [3, 5, 8, 16, 17, 33, 64, 150][case % 8];
            random_network(&mut rng, k, case)
        })
    }

    #[test]
    fn the_fast_network_is_the_printed_rho_for_per_saddle_parameters() {
        let (mut chains, mut cycles) = (0, 0);
        for smp in random_smps() {
            match smp.topology {
                Topology::Chain => chains += 1,
                Topology::Cycle => cycles += 1,
            }
            let network = smp.network().expect("valid random network");
            let error = worst_product_error(&smp, &network, 5);
            assert!(error < 1e-13, "relative error {error:e} for {smp:?}");
        }
        assert!(
            chains > 10 && cycles > 10,
            "{chains} chains, {cycles} cycles"
        );
    }

    #[test]
    fn the_fast_network_is_the_printed_rho_on_branching_graphs() {
        let mut rng = seeded(78, Stream::Weights);
        let mut sparse = 0;
        for case in 0..40 {
            let k = [4, 5, 9, 17, 40, 150][case % 6];
            let smp = crate::internals::random_graph(&mut rng, k, case);
            let network = smp.network().expect("valid random graph");
            sparse += usize::from(network.sparse());
            let error = worst_product_error(&smp, &network, 6);
            assert!(error < 1e-13, "relative error {error:e} for {smp:?}");
        }
        assert!(sparse > 30, "{sparse} graphs with edges beyond the band");
    }

    #[test]
    fn the_decision_networks_rho_is_the_scripts() {
        // 0 → {1, 2} → 3 → 0 with α = β = ν = 1: the hand-overs 0, everything else 2 (rivals
        // included), the diagonal 1 (`docs/reference.md` §8.4).
        let mut smp = Smp::uniform(4, 1.0, 1.0, 1.0, 0.0).expect("valid");
        let edges = alloc::vec![(0, 1), (0, 2), (1, 3), (2, 3), (3, 0)];
        smp.graph = Some(super::super::Graph::new(4, edges.clone()).expect("valid"));
        let m = rho(&smp);
        for i in 0..4 {
            for j in 0..4 {
                let expected = if i == j {
                    1.0
                } else if edges.contains(&(j, i)) {
                    0.0
                } else {
                    2.0
                };
                assert_eq!(m[i * 4 + j], expected, "ρ[{i}][{j}]");
            }
        }
    }

    #[test]
    fn whole_runs_on_branching_graphs_follow_the_definition() {
        let system = TransformationSystem::default();
        let mut rng = seeded(79, Stream::Weights);
        for case in 0..12 {
            let k = [4, 9, 17, 40][case % 4];
            let smp = crate::internals::random_graph(&mut rng, k, case);
            let fast = smp.activations_with(
                &system,
                &mut seeded(case as u64, Stream::RolloutNoise),
                super::super::StepRule::Fast,
            );
            let printed = smp.activations_with(
                &system,
                &mut seeded(case as u64, Stream::RolloutNoise),
                super::super::StepRule::Definition,
            );
            match (fast, printed) {
                (Ok(fast), Ok(printed)) => {
                    for i in 0..k {
                        for (f, p) in fast.kernel(i).iter().zip(printed.kernel(i)) {
                            assert!((f - p).abs() < 1e-12, "case {case}, saddle {i}: {f} vs {p}");
                        }
                    }
                }
                (Err(a), Err(b)) => assert_eq!(a, b, "case {case}"),
                (a, b) => panic!("case {case}: fast {:?}, definition {:?}", a.err(), b.err()),
            }
        }
    }

    #[test]
    fn one_changed_entry_of_the_fast_network_is_caught() {
        // The comparison above is sharp enough to see a single wrong coefficient.
        for smp in random_smps().take(16) {
            let mut network = smp.network().expect("valid random network");
            let i = smp.kernels() / 2;
            network.band[i] += 1e-6 * network.band[i].abs().max(1.0);
            let error = worst_product_error(&smp, &network, 5);
            assert!(error > 1e-10, "a changed band entry went unseen: {error:e}");
        }
    }

    #[test]
    fn the_printed_rho_is_the_scripts_for_the_papers_saddles() {
        // `docs/reference.md` §2.2: the script's ρ_ii = 10, ρ_{i,i+1} = 1.667 (no wrap), 20
        // elsewhere; this ρ is its transpose.
        let smp = Smp::paper(4).expect("valid");
        let m = rho(&smp);
        for i in 0..4 {
            for j in 0..4 {
                let expected = match (i, j) {
                    _ if i == j => 10.0,
                    _ if i == j + 1 => 10.0 - 10.0 / 1.2,
                    _ => 20.0,
                };
                assert_eq!(m[i * 4 + j], expected, "ρ[{i}][{j}]");
            }
        }
        let mut cycle = smp.clone();
        cycle.topology = Topology::Cycle;
        assert_eq!(
            rho_entry(&cycle, 0, 3),
            10.0 - 10.0 / 1.2,
            "saddle 4 hands over to 1"
        );
    }

    #[test]
    fn whole_runs_of_the_fast_kernels_follow_the_definition() {
        let system = TransformationSystem::default();
        for (case, smp) in random_smps().enumerate().take(24) {
            let fast = smp.activations_with(
                &system,
                &mut seeded(case as u64, Stream::RolloutNoise),
                super::super::StepRule::Fast,
            );
            let printed = smp.activations_with(
                &system,
                &mut seeded(case as u64, Stream::RolloutNoise),
                super::super::StepRule::Definition,
            );
            match (fast, printed) {
                (Ok(fast), Ok(printed)) => {
                    for i in 0..smp.kernels() {
                        for (f, p) in fast.kernel(i).iter().zip(printed.kernel(i)) {
                            assert!((f - p).abs() < 1e-12, "case {case}, saddle {i}: {f} vs {p}");
                        }
                    }
                }
                // An unclamped random network may blow up: both must then, at the same step.
                (Err(a), Err(b)) => assert_eq!(a, b, "case {case}"),
                (a, b) => panic!("case {case}: fast {:?}, definition {:?}", a.err(), b.err()),
            }
        }
    }
}
