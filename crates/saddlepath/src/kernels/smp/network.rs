//! The interaction matrix of eqs. (6) and (7) in the shape that makes its product with the state
//! cost `O(K)`, built from plain coefficients (the printed matrix is `crate::smp::model::rho`,
//! which the tests hold this one to).

use alloc::vec;
use alloc::vec::Vec;

/// A saddle network's coefficients as plain numbers: what the fast kernels need to know of an
/// SMP, and nothing more.
#[derive(Debug, Clone, Copy)]
pub struct Coefficients<'a> {
    /// Growth rates `α_i`.
    pub alpha: &'a [f64],
    /// Saddle magnitudes `β_i`.
    pub beta: &'a [f64],
    /// Saddle values `ν_i`.
    pub nu: &'a [f64],
    /// Noise magnitudes `ε_i`.
    pub epsilon: &'a [f64],
    /// Whether the last saddle hands over to the first (a cycle) or is a sink (a chain).
    pub cycle: bool,
    /// A graph's edges `(from, to)` (then `cycle` is not read: the generic entries are the
    /// cycle's, `(α_i + α_j)/β_j`, and every edge's entry is clipped at 0), or `None` for the
    /// chain or cycle.
    pub graph: Option<&'a [(usize, usize)]>,
    /// The bounds put on every activation after each step (infinite for none).
    pub bounds: (f64, f64),
}

/// `M`'s structure, precomputed: `M_ij = r_i (α_i + α_j) s_j` off the band, where the chain has
/// `r_i = 1/β_i, s_j = 1` and the cycle `r_i = 1, s_j = 1/β_j`; plus a correction on the diagonal
/// and on one band entry per row, which comes from the preceding saddle `i − 1` (mod `K`). So
/// `(M a)_i = r_i (α_i Σ_j s_j a_j + Σ_j α_j s_j a_j) + diagonal_i a_i + band_i a_{i−1}`:
/// exactly `O(K)`.
#[derive(Debug, Clone, PartialEq)]
pub struct SaddleNetwork {
    pub(crate) alpha: Vec<f64>,
    pub(crate) row_scale: Vec<f64>,
    pub(crate) column_scale: Vec<f64>,
    pub(crate) diagonal: Vec<f64>,
    /// Row `i`'s entry for saddle `i − 1` (mod `K`), 0 where there is none (the chain's first
    /// row, or `K = 1`).
    pub(crate) band: Vec<f64>,
    /// `r_i α_i`.
    pub(crate) row_alpha: Vec<f64>,
    /// `α_j s_j`.
    pub(crate) weighted_scale: Vec<f64>,
    pub(crate) noise: Vec<f64>,
    /// A graph's edges that the band does not hold (`j → i` with `j ≠ i − 1 mod K`), as
    /// corrections `(row i, column j, value)` to the generic entry, sorted by row (stable in
    /// the edges' order): empty for a chain or cycle. `O(edges)` a step.
    pub(crate) extra: Vec<(usize, usize, f64)>,
    /// Whether any `ε_i` is non-zero (no draws at all otherwise).
    pub(crate) noisy: bool,
    bounds: (f64, f64),
}

impl SaddleNetwork {
    /// The network of `c` (the coefficients are taken as valid: the model checks them).
    #[must_use]
    pub fn new(c: &Coefficients<'_>) -> Self {
        let k = c.alpha.len();
        let (alpha, beta, nu) = (c.alpha, c.beta, c.nu);
        let cycle_like = c.cycle || c.graph.is_some();
        let (row_scale, column_scale): (Vec<f64>, Vec<f64>) = if cycle_like {
            (vec![1.0; k], beta.iter().map(|b| 1.0 / b).collect())
        } else {
            (beta.iter().map(|b| 1.0 / b).collect(), vec![1.0; k])
        };
        let generic = |i: usize, j: usize| row_scale[i] * (alpha[i] + alpha[j]) * column_scale[j];
        // Which rows' band entry is an edge of the graph (`i − 1 mod K → i`).
        let mut band_edge = vec![false; k];
        for &(j, i) in c.graph.unwrap_or(&[]) {
            if k > 1 && j == (i + k - 1) % k {
                band_edge[i] = true;
            }
        }
        let mut diagonal = Vec::with_capacity(k);
        let mut band = Vec::with_capacity(k);
        for i in 0..k {
            diagonal.push(alpha[i] / beta[i] - generic(i, i));
            // The band entry of row i comes from the saddle that hands over to i, `j = i − 1`:
            // `(α_i − α_j/ν_j)/β_j`, clipped at 0 on a cycle (as `crate::smp::model::rho`).
            let j = (i + k - 1) % k;
            let value = (alpha[i] - alpha[j] / nu[j]) / beta[j];
            let value = match (c.graph, c.cycle, i) {
                (Some(_), _, _) => band_edge[i].then(|| value.max(0.0)),
                (None, false, 0) => None,
                (None, false, _) => Some(value),
                (None, true, _) if k > 1 => Some(value.max(0.0)),
                (None, true, _) => None,
            };
            band.push(value.map_or(0.0, |v| v - generic(i, j)));
        }
        let mut extra: Vec<(usize, usize, f64)> = c
            .graph
            .unwrap_or(&[])
            .iter()
            .filter(|&&(j, i)| j != (i + k - 1) % k)
            .map(|&(j, i)| {
                let value = ((alpha[i] - alpha[j] / nu[j]) / beta[j]).max(0.0);
                (i, j, value - generic(i, j))
            })
            .collect();
        extra.sort_by_key(|&(i, _, _)| i);
        Self {
            alpha: alpha.to_vec(),
            row_alpha: row_scale.iter().zip(alpha).map(|(r, a)| r * a).collect(),
            weighted_scale: alpha
                .iter()
                .zip(&column_scale)
                .map(|(a, s)| a * s)
                .collect(),
            row_scale,
            column_scale,
            diagonal,
            band,
            noise: c.epsilon.to_vec(),
            extra,
            noisy: c.epsilon.iter().any(|e| *e != 0.0),
            bounds: c.bounds,
        }
    }

    /// `K`.
    #[must_use]
    pub fn kernels(&self) -> usize {
        self.alpha.len()
    }

    /// `(M a)` into `out` in `O(K)`, with the fast step's sums.
    pub fn product_fast(&self, a: &[f64], out: &mut [f64]) {
        let (sum, weighted) = super::step::sums(self, a);
        let k = a.len();
        for (i, o) in out.iter_mut().enumerate().take(k) {
            let before = a[(i + k - 1) % k];
            *o = self.row_scale[i] * (self.alpha[i] * sum + weighted)
                + self.diagonal[i] * a[i]
                + self.band[i] * before;
        }
        for &(i, j, value) in &self.extra {
            out[i] += value * a[j];
        }
    }

    /// Whether the network has edges beyond the band (a graph with a branch or merge): then
    /// only the portable step takes it.
    #[must_use]
    pub fn sparse(&self) -> bool {
        !self.extra.is_empty()
    }

    /// The extra edges' terms `Σ_j extra_ij a_j` per row into `out` (`K` values), in the
    /// fixed order of [`SaddleNetwork::extra`].
    #[inline(always)]
    pub(crate) fn extra_terms(&self, a: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for &(i, j, value) in &self.extra {
            if let (Some(o), Some(x)) = (out.get_mut(i), a.get(j)) {
                *o += value * x;
            }
        }
    }

    /// The clamp bounds (infinite without a clamp).
    pub(crate) fn bounds(&self) -> (f64, f64) {
        self.bounds
    }

    /// Whether any saddle has noise.
    #[must_use]
    pub fn noisy(&self) -> bool {
        self.noisy
    }
}
