//! The fast SMP step (`docs/reference.md` §2.4 with the `O(K)` product of [`SaddleNetwork`]): its arithmetic,
//! written once for every path that takes it.
//!
//! With the sums `S = Σ_j s_j a_j`, `W = Σ_j α_j s_j a_j` and `h_i = a_i dt`, the script's update
//! `a_i + a_i (α_i − (M a)_i) dt + ε_i √dt z_i` is evaluated as
//! `(a_i + h_i α_i − h_i (diagonal_i a_i + band_i a_{i−1}) + (ε_i √dt) z_i)
//! − ((h_i r_i α_i) S + (h_i r_i) W)`, then clamped. It is the same quantity arranged so that only
//! a multiplication, an addition and a subtraction wait for the sums; it agrees with the dense
//! product to rounding (the tests hold the two to 1e-12 over whole runs).
//!
//! The sums go into [`LANES`] partial sums, each starting at `+0`: saddle `j` is added to sum
//! `j mod 8`, in saddle order, then `((v₀ + v₁) + (v₂ + v₃)) + ((v₄ + v₅) + (v₆ + v₇))`. (A
//! zero-padded vector adds `+0` for the missing saddles of the last group: no change, since a
//! sum that started at `+0` is never `−0`.) This one order holds for every `K`, every
//! vector width and the vector kernel (`avx512`), so they all give the same bits.

use super::SaddleNetwork;
use crate::error::diverged;

/// The partial sums of `S` and `W`, and the width of the vector kernel's blocks.
pub(crate) const LANES: usize = 8;

/// `(S, W)` for the state `a` (the order is described in the module documentation).
#[inline(always)]
pub(crate) fn sums(network: &SaddleNetwork, a: &[f64]) -> (f64, f64) {
    (
        partial_sum(a, &network.column_scale),
        partial_sum(a, &network.weighted_scale),
    )
}

/// `Σ_j c_j a_j` in [`LANES`] partial sums from `+0`, then [`pairwise`]. The partial sums are
/// eight separate variables, which the compiler keeps in registers (an array of them went
/// through memory and cost a stall every step).
#[inline(always)]
fn partial_sum(a: &[f64], c: &[f64]) -> f64 {
    let (mut v0, mut v1, mut v2, mut v3) = (0.0, 0.0, 0.0, 0.0);
    let (mut v4, mut v5, mut v6, mut v7) = (0.0, 0.0, 0.0, 0.0);
    let (a_groups, a_rest) = a.as_chunks::<LANES>();
    let (c_groups, c_rest) = c.as_chunks::<LANES>();
    for (a, c) in a_groups.iter().zip(c_groups) {
        v0 += c[0] * a[0];
        v1 += c[1] * a[1];
        v2 += c[2] * a[2];
        v3 += c[3] * a[3];
        v4 += c[4] * a[4];
        v5 += c[5] * a[5];
        v6 += c[6] * a[6];
        v7 += c[7] * a[7];
    }
    let mut rest = a_rest.iter().zip(c_rest).map(|(a, c)| c * a);
    let mut add = |v: &mut f64| {
        if let Some(x) = rest.next() {
            *v += x;
        }
    };
    add(&mut v0);
    add(&mut v1);
    add(&mut v2);
    add(&mut v3);
    add(&mut v4);
    add(&mut v5);
    add(&mut v6);
    pairwise([v0, v1, v2, v3, v4, v5, v6, v7])
}

/// `((v₀ + v₁) + (v₂ + v₃)) + ((v₄ + v₅) + (v₆ + v₇))`.
#[inline(always)]
fn pairwise(v: [f64; LANES]) -> f64 {
    ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7]))
}

/// One saddle's numbers in the fast step.
#[derive(Debug, Clone, Copy)]
struct Row {
    alpha: f64,
    /// `r_i α_i`.
    row_alpha: f64,
    row_scale: f64,
    diagonal: f64,
    band: f64,
    /// `ε_i √dt`.
    noise_scale: f64,
}

/// What every saddle of one step shares.
#[derive(Debug, Clone, Copy)]
struct Shared {
    dt: f64,
    sum: f64,
    weighted: f64,
    lower: f64,
    upper: f64,
}

/// A saddle's next activation from its own `a`, the preceding saddle's `before`, its draw `z`,
/// its input `u` (eq. 6's input term, added as `u dt`) and a graph's extra edges' term `e`
/// (added to the diagonal and band terms). `NOISY = false` leaves the noise out entirely,
/// `DRIVEN = false` the input and `SPARSE = false` the extra term. The clamp is `f64::clamp`, which keeps a NaN (so the
/// divergence check sees it); the bounds are validated, so it cannot panic.
#[inline(always)]
fn next_activation<const NOISY: bool, const DRIVEN: bool, const SPARSE: bool>(
    row: Row,
    shared: Shared,
    a: f64,
    before: f64,
    z: f64,
    u: f64,
    e: f64,
) -> f64 {
    let h = a * shared.dt;
    let near = row.diagonal * a + row.band * before;
    let near = if SPARSE { near + e } else { near };
    let local = (a + h * row.alpha) - h * near;
    let local = if NOISY {
        local + row.noise_scale * z
    } else {
        local
    };
    let local = if DRIVEN { local + u * shared.dt } else { local };
    let coupled = (h * row.row_alpha) * shared.sum + (h * row.row_scale) * shared.weighted;
    (local - coupled).clamp(shared.lower, shared.upper)
}

/// The fast step from `a` into `next` (all `K` long, the draws `z`, the inputs `u` and the
/// extra edges' terms `e` too; `u` is read only when `DRIVEN`, `e` only when `SPARSE`);
/// returns whether any new activation diverged.
#[inline(always)]
pub(crate) fn advance<const NOISY: bool, const DRIVEN: bool, const SPARSE: bool>(
    network: &SaddleNetwork,
    dt: f64,
    a: &[f64],
    z: &[f64],
    u: &[f64],
    e: &[f64],
    next: &mut [f64],
) -> bool {
    let (sum, weighted) = sums(network, a);
    let (lower, upper) = network.bounds();
    let shared = Shared {
        dt,
        sum,
        weighted,
        lower,
        upper,
    };
    let sqrt_dt = crate::math::sqrt(dt);
    let (Some(last), Some((first_next, rest))) = (a.last(), next.split_first_mut()) else {
        return false;
    };
    let n = network;
    let row = |i: usize| Row {
        alpha: n.alpha[i],
        row_alpha: n.row_alpha[i],
        row_scale: n.row_scale[i],
        diagonal: n.diagonal[i],
        band: n.band[i],
        noise_scale: n.noise[i] * sqrt_dt,
    };
    *first_next =
        next_activation::<NOISY, DRIVEN, SPARSE>(row(0), shared, a[0], *last, z[0], u[0], e[0]);
    let mut bad = diverged(*first_next);
    // Rows 1 … K − 1 read a_{i−1} from `a` shifted by one: a plain pass over arrays.
    let coefficients = n.alpha[1..]
        .iter()
        .zip(&n.row_alpha[1..])
        .zip(n.row_scale[1..].iter().zip(&n.diagonal[1..]))
        .zip(n.band[1..].iter().zip(&n.noise[1..]));
    let rows = rest
        .iter_mut()
        .zip(a[1..].iter().zip(a))
        .zip(z[1..].iter().zip(coefficients))
        .zip(u[1..].iter().zip(&e[1..]));
    for (
        ((next, (ai, before)), (z, (((alpha, row_alpha), (row_scale, diagonal)), (band, eps)))),
        (u, extra),
    ) in rows
    {
        let row = Row {
            alpha: *alpha,
            row_alpha: *row_alpha,
            row_scale: *row_scale,
            diagonal: *diagonal,
            band: *band,
            noise_scale: eps * sqrt_dt,
        };
        *next = next_activation::<NOISY, DRIVEN, SPARSE>(row, shared, *ai, *before, *z, *u, *extra);
        bad |= diverged(*next);
    }
    bad
}
