//! Eq. (6)'s input term `Σ_j C_ij z_j`: an input `u_i` per saddle and step, added as `u_i dt`
//! before the clamp. The paper defines the term and never uses it; the script has none
//! (`docs/reference.md` §3.4). Its first use here is holding a saddle (`docs/reference.md` §6.4).
//!
//! Holding saddle `k` is feedback on its successor `s`: `u_s = −2 (α_k/ν_k) a_s`. Near saddle `k`
//! the successor grows at `α_k/ν_k` (the unstable eigenvalue), so the input turns that growth into
//! a decay of the same rate: the state stays at saddle `k` (at the clamp floor, `a_s` is simply
//! held there), and on release `a_s` starts growing again from where it is, so the next saddle
//! takes over after about one dwell.

use alloc::vec::Vec;

use rand::Rng;

use super::Smp;
use crate::activations::Activations;
use crate::error::{Error, Result, ensure_finite};
use crate::kernels::smp::Channel;
use crate::system::TransformationSystem;

/// How much faster than the successor grows a hold makes it decay: 2 turns `+λ` into `−λ`.
pub const HOLD_GAIN: f64 = 2.0;

/// Saddle `saddle` held from `from_s` until `until_s` (seconds from the start): a step `k` (from
/// `k dt` to `(k + 1) dt`) is held when `from_s ≤ k dt < until_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Hold {
    /// The saddle held, 0-based.
    pub saddle: usize,
    /// When the hold starts, in seconds.
    pub from_s: f64,
    /// When it ends, in seconds.
    pub until_s: f64,
}

impl Hold {
    /// Checks the saddle index against `K` and the times.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a saddle `≥ K` or times that are not finite, negative, or
    /// out of order.
    pub fn validate(&self, kernels: usize) -> Result<()> {
        ensure_saddle(kernels, self.saddle)?;
        let times_ok = self.from_s.is_finite()
            && self.until_s.is_finite()
            && self.from_s >= 0.0
            && self.from_s <= self.until_s;
        if !times_ok {
            return Err(Error::InvalidParameter {
                name: "hold",
                reason: "times must be finite, at least 0 and in order (from <= until)",
            });
        }
        Ok(())
    }

    /// Whether the step starting at `time_s` is held.
    #[must_use]
    pub fn covers(&self, time_s: f64) -> bool {
        self.from_s <= time_s && time_s < self.until_s
    }
}

/// Adds the input that holds the channel at `saddle` to `u` (`K` values), given the state `a`:
/// on each of its successors (one on a chain or cycle, every rival at a branch). Nothing for a
/// saddle without a successor (the last of a chain already is a sink).
pub(crate) fn add_hold(smp: &Smp, a: &[f64], saddle: usize, u: &mut [f64]) {
    let growth = smp
        .alpha
        .get(saddle)
        .zip(smp.nu.get(saddle))
        .map(|(a, n)| a / n);
    let Some(growth) = growth else { return };
    for next in smp.successors(saddle) {
        if let (Some(u), Some(a)) = (u.get_mut(next), a.get(next)) {
            *u -= HOLD_GAIN * growth * a.max(0.0);
        }
    }
}

/// Checks a held saddle's index against `K`.
pub(crate) fn ensure_saddle(kernels: usize, saddle: usize) -> Result<()> {
    if saddle < kernels {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "hold",
            reason: "the saddle index must be below K",
        })
    }
}

/// Checks an input vector: `K` finite values.
pub(crate) fn ensure_input(kernels: usize, u: &[f64]) -> Result<()> {
    crate::error::ensure_len("inputs (one per saddle)", kernels, u.len())?;
    ensure_finite("input", u)
}

impl Smp {
    /// The activations after every step (as [`Smp::activations`]) with the channel held where
    /// `holds` say. Steps that no hold covers are the plain step, so with no holds this is
    /// [`Smp::activations`] bit for bit; the steps of a [`crate::runner::Runner`] given the same holds
    /// are these bit for bit.
    ///
    /// # Errors
    /// Validation errors (of the SMP, the system or a hold), or [`Error::Diverged`].
    pub fn activations_with_holds<R: Rng + ?Sized>(
        &self,
        system: &TransformationSystem,
        rng: &mut R,
        holds: &[Hold],
    ) -> Result<Activations> {
        if holds.is_empty() {
            return self.activations(system, rng);
        }
        system.validate()?;
        let network = self.network()?;
        let k = self.kernels();
        for hold in holds {
            hold.validate(k)?;
        }
        let mut channel = Channel::new(&network, &self.a0, rng);
        let mut act = Activations::zeroed(k, system.steps);
        let mut writer = act.by_steps();
        let mut u: Vec<f64> = alloc::vec![0.0; k];
        for step in 0..system.steps {
            let time_s = step as f64 * system.dt_secs;
            let mut held = false;
            u.fill(0.0);
            for hold in holds.iter().filter(|h| h.covers(time_s)) {
                add_hold(self, channel.state(), hold.saddle, &mut u);
                held = true;
            }
            if held {
                channel.step_driven(&network, system.dt_secs, step, &u)?;
            } else {
                channel.step(&network, system.dt_secs, step)?;
            }
            writer.push(step, channel.state());
        }
        writer.finish();
        Ok(act)
    }
}
