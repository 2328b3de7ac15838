//! Not part of the API: what the crate's own integration tests, benchmarks and fuzz targets need
//! to reach inside. Hidden from the documentation; it may change in any release.

use rand::Rng;

use crate::error::Result;
use crate::kernels::smp::Channel as ChannelState;
pub use crate::kernels::smp::SaddleNetwork;
use crate::smp::{Smp, Topology};

pub use crate::kernels::exp::{exp, exp_in_place};

/// `smp`'s network as the fast kernels take it (validated first).
///
/// # Errors
/// As [`Smp::validate`].
pub fn network(smp: &Smp) -> Result<SaddleNetwork> {
    smp.network()
}

/// A saddle network's state stepped by hand by the portable fast step (the wasm tests compare it
/// with the vector kernels).
#[derive(Debug, Clone)]
pub struct Channel(ChannelState);

impl Channel {
    /// A channel at `smp`'s `a_0`, its noise seeded from `rng`.
    pub fn new<R: Rng + ?Sized>(network: &SaddleNetwork, smp: &Smp, rng: &mut R) -> Self {
        Self(ChannelState::new(network, &smp.a0, rng))
    }

    /// The current activations.
    #[must_use]
    pub fn state(&self) -> &[f64] {
        self.0.state()
    }

    /// One step.
    ///
    /// # Errors
    /// As the channel's step: divergence.
    pub fn step(&mut self, network: &SaddleNetwork, dt: f64, step: usize) -> Result<()> {
        self.0.step(network, dt, step)
    }
}

/// A random saddle network of `kernels` saddles for the channel kernels' bit-for-bit tests
/// (natively and in the browser): rates, dwell shapes and start drawn from `rng`, and by `case`
/// without noise (every third), on a cycle (every other, from three saddles) and without the
/// clamp (every fifth).
///
/// # Panics
/// For `kernels` of zero or beyond the library's range.
pub fn random_network<R: Rng + ?Sized>(rng: &mut R, kernels: usize, case: usize) -> Smp {
    let k = kernels;
    let mut smp = Smp::uniform(k, 1.0, 1.0, 1.2, 0.0).expect("valid");
    for i in 0..k {
        smp.alpha[i] = rng.random_range(1.0..20.0);
        smp.beta[i] = rng.random_range(0.5..2.0);
        smp.nu[i] = rng.random_range(1.05..3.0);
        smp.epsilon[i] = if case.is_multiple_of(3) {
            0.0
        } else {
            rng.random_range(0.0..1e-3)
        };
        smp.a0[i] = rng.random_range(0.0..1.0);
    }
    smp.topology = if case.is_multiple_of(2) || k < 3 {
        Topology::Chain
    } else {
        Topology::Cycle
    };
    smp.raise_saddle_values();
    if case.is_multiple_of(5) {
        smp.clamp = None;
    }
    smp
}

/// The script's DMP learning problem as `reference_dmp` builds it: `A` (`L × K`) and `B`
/// (`L × D`), column-major.
///
/// # Errors
/// As [`crate::learn::reference_dmp`]'s validation.
pub fn dmp_learning_problem(
    system: &crate::system::TransformationSystem,
    dmp: &crate::dmp::Dmp,
    trajectory: &crate::trajectory::Trajectory,
) -> Result<(alloc::vec::Vec<f64>, alloc::vec::Vec<f64>)> {
    let (a, b) = crate::learn::dmp_problem(system, dmp, trajectory)?;
    Ok((a.as_slice().to_vec(), b.as_slice().to_vec()))
}

/// A random branching network of `kernels` saddles (at least 4) for the kernels' tests: a chain
/// with extra edges drawn from `rng` (branches, merges and a way back to saddle 0), per-saddle
/// rates as [`random_network`]'s.
///
/// # Panics
/// For `kernels` below 4 or beyond the library's range.
pub fn random_graph<R: Rng + ?Sized>(rng: &mut R, kernels: usize, case: usize) -> Smp {
    let k = kernels;
    let mut smp = random_network(rng, k, case);
    let mut edges: alloc::vec::Vec<(usize, usize)> = (1..k).map(|i| (i - 1, i)).collect();
    for _ in 0..(k / 3).max(1) {
        let from = rng.random_range(0..k);
        let to = rng.random_range(0..k);
        if from != to && !edges.contains(&(from, to)) {
            edges.push((from, to));
        }
    }
    smp.graph = Some(crate::smp::Graph::new(k, edges).expect("a chain with extra edges"));
    smp.raise_saddle_values();
    smp
}
