//! The fast SMP step for `K ≤ 16` on AVX-512F: the whole channel in registers.
//!
//! The compiler does not keep a small channel's state in vector registers: it spills the state
//! and the shifted `a_{i−1}` to memory every step, and a step then waits for its own stores
//! (measured: 27 µs for 1000 steps at `K = 10`, where the dependency chain allows about 14). This
//! kernel holds the state, the coefficients and the step's arithmetic in at most two 512-bit
//! registers each, forms `a_{i−1}` with one permutation and the sums with a butterfly.
//!
//! It computes exactly what `fast_step` defines, lane for lane and in the same order, with
//! padding saddles whose numbers are all 0, so it gives the portable path's bits; a test holds the
//! two to the bit on random networks. Only `+`, `−`, `×`, min, max and permutations, never
//! fused.

use core::arch::x86_64::{
    __m512d, __m512i, _CMP_NLE_UQ, _mm512_abs_pd, _mm512_add_pd, _mm512_cmp_pd_mask,
    _mm512_loadu_pd, _mm512_max_pd, _mm512_min_pd, _mm512_mul_pd, _mm512_permute_pd,
    _mm512_permutex_pd, _mm512_permutex2var_pd, _mm512_set1_pd, _mm512_setr_epi64,
    _mm512_setzero_pd, _mm512_shuffle_f64x2, _mm512_storeu_pd, _mm512_sub_pd,
};

use super::SaddleNetwork;
use super::fast_step::LANES;
use crate::error::{DIVERGENCE_LIMIT, Error, Result};
use crate::normals::NormalSource;

/// The largest `K` the kernel takes: two registers of eight.
pub(super) const MAX_KERNELS: usize = 2 * LANES;

/// The steps whose draws are made together.
const CHUNK: usize = 8;

/// The first eight values of `v` (which holds at least eight: the callers' buffer has a tail).
#[target_feature(enable = "avx512f")]
#[inline]
fn load_eight(v: &[f64]) -> __m512d {
    let eight = &v[..LANES];
    // SAFETY: `eight` holds eight `f64`s, the unaligned load reads exactly those.
    #[allow(unsafe_code)]
    unsafe {
        _mm512_loadu_pd(eight.as_ptr())
    }
}

/// Eight lanes from `v[8b …]`, 0 past its end.
#[target_feature(enable = "avx512f")]
#[inline]
fn load(v: &[f64], b: usize) -> __m512d {
    let lanes: [f64; LANES] =
        core::array::from_fn(|l| v.get(b * LANES + l).copied().unwrap_or(0.0));
    // SAFETY: `lanes` holds eight `f64`s, the unaligned load reads exactly those.
    #[allow(unsafe_code)]
    unsafe {
        _mm512_loadu_pd(lanes.as_ptr())
    }
}

/// The sum of the eight lanes in `fast_step::pairwise`'s order, in every lane: adjacent lanes,
/// then pairs, then halves. Addition commutes exactly, so every lane holds the same bits.
#[target_feature(enable = "avx512f")]
#[inline]
fn pairwise_in_every_lane(p: __m512d) -> __m512d {
    let pairs = _mm512_add_pd(p, _mm512_permute_pd::<0b0101_0101>(p));
    let quads = _mm512_add_pd(pairs, _mm512_permutex_pd::<0b0100_1110>(pairs));
    _mm512_add_pd(quads, _mm512_shuffle_f64x2::<0b0100_1110>(quads, quads))
}

/// One block of eight saddles' numbers.
#[derive(Clone, Copy)]
struct Block {
    alpha: __m512d,
    row_alpha: __m512d,
    row_scale: __m512d,
    diagonal: __m512d,
    band: __m512d,
    noise_scale: __m512d,
    column_scale: __m512d,
    weighted_scale: __m512d,
}

impl Block {
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn of(network: &SaddleNetwork, b: usize, sqrt_dt: f64) -> Self {
        let noise: [f64; LANES] = core::array::from_fn(|l| {
            network
                .noise
                .get(b * LANES + l)
                .map_or(0.0, |e| e * sqrt_dt)
        });
        Self {
            alpha: load(&network.alpha, b),
            row_alpha: load(&network.row_alpha, b),
            row_scale: load(&network.row_scale, b),
            diagonal: load(&network.diagonal, b),
            band: load(&network.band, b),
            noise_scale: load(&noise, 0),
            column_scale: load(&network.column_scale, b),
            weighted_scale: load(&network.weighted_scale, b),
        }
    }
}

/// The step's shared numbers, broadcast.
#[derive(Clone, Copy)]
struct Shared {
    dt: __m512d,
    sum: __m512d,
    weighted: __m512d,
    lower: __m512d,
    upper: __m512d,
}

/// `fast_step::next_activation` for eight lanes.
#[target_feature(enable = "avx512f")]
#[inline]
fn next<const NOISY: bool>(
    row: &Block,
    shared: &Shared,
    a: __m512d,
    before: __m512d,
    z: __m512d,
) -> __m512d {
    let h = _mm512_mul_pd(a, shared.dt);
    let own = _mm512_add_pd(a, _mm512_mul_pd(h, row.alpha));
    let neighbours = _mm512_add_pd(
        _mm512_mul_pd(row.diagonal, a),
        _mm512_mul_pd(row.band, before),
    );
    let local = _mm512_sub_pd(own, _mm512_mul_pd(h, neighbours));
    let local = if NOISY {
        _mm512_add_pd(local, _mm512_mul_pd(row.noise_scale, z))
    } else {
        local
    };
    let coupled = _mm512_add_pd(
        _mm512_mul_pd(_mm512_mul_pd(h, row.row_alpha), shared.sum),
        _mm512_mul_pd(_mm512_mul_pd(h, row.row_scale), shared.weighted),
    );
    // max(lower, x) and min(upper, x) return x when x is NaN: `f64::clamp`'s results.
    _mm512_min_pd(
        shared.upper,
        _mm512_max_pd(shared.lower, _mm512_sub_pd(local, coupled)),
    )
}

/// Runs the channel from `a0` for `steps` steps of `dt`, handing each state to `sink(step, a)`.
///
/// # Errors
/// [`Error::Diverged`] at the first step with an activation not finite or beyond 1e12.
#[target_feature(enable = "avx512f")]
pub(super) fn run<const NOISY: bool, const TWO_BLOCKS: bool>(
    network: &SaddleNetwork,
    a0: &[f64],
    dt: f64,
    steps: usize,
    normals: &mut Option<NormalSource>,
    sink: &mut impl FnMut(usize, &[f64]),
) -> Result<()> {
    let k = network.kernels().min(MAX_KERNELS);
    let sqrt_dt = crate::math::sqrt(dt);
    let (low, high) = (
        Block::of(network, 0, sqrt_dt),
        Block::of(network, 1, sqrt_dt),
    );
    let (lower, upper) = network.bounds();
    let limit = _mm512_set1_pd(DIVERGENCE_LIMIT);
    // a_{i−1} for lanes 0 … 15 of (low, high): lane 0 takes a_{K−1}.
    let wrap = k.saturating_sub(1) as i64;
    let before_low: __m512i = _mm512_setr_epi64(wrap, 0, 1, 2, 3, 4, 5, 6);
    let before_high: __m512i = _mm512_setr_epi64(7, 8, 9, 10, 11, 12, 13, 14);
    let (mut a_low, mut a_high) = (load(a0, 0), load(a0, 1));
    // The draws of `CHUNK` steps at a time, K per step in order (the portable path's order); a
    // step's two loads reach into the next step's draws, which meet the padding saddles' zero
    // noise scale, and the buffer's tail keeps them in bounds.
    let mut draws = [0.0; CHUNK * MAX_KERNELS + MAX_KERNELS];
    let mut state = [0.0; MAX_KERNELS];
    for step in 0..steps {
        let (mut z_low, mut z_high) = (_mm512_setzero_pd(), _mm512_setzero_pd());
        if NOISY && let Some(normals) = normals.as_mut() {
            let in_chunk = step % CHUNK;
            if in_chunk == 0 {
                let count = (steps - step).min(CHUNK) * k;
                normals.fill(&mut draws[..count]);
            }
            let at = in_chunk * k;
            (z_low, z_high) = (load_eight(&draws[at..]), load_eight(&draws[at + LANES..]));
        }
        // Each partial sum starts at +0, as in `fast_step::sums`.
        let zero = _mm512_setzero_pd();
        let mut sums = _mm512_add_pd(zero, _mm512_mul_pd(low.column_scale, a_low));
        let mut weighted = _mm512_add_pd(zero, _mm512_mul_pd(low.weighted_scale, a_low));
        if TWO_BLOCKS {
            sums = _mm512_add_pd(sums, _mm512_mul_pd(high.column_scale, a_high));
            weighted = _mm512_add_pd(weighted, _mm512_mul_pd(high.weighted_scale, a_high));
        }
        let shared = Shared {
            dt: _mm512_set1_pd(dt),
            sum: pairwise_in_every_lane(sums),
            weighted: pairwise_in_every_lane(weighted),
            lower: _mm512_set1_pd(lower),
            upper: _mm512_set1_pd(upper),
        };
        let shifted_low = _mm512_permutex2var_pd(a_low, before_low, a_high);
        let shifted_high = _mm512_permutex2var_pd(a_low, before_high, a_high);
        a_low = next::<NOISY>(&low, &shared, a_low, shifted_low, z_low);
        // NaN, ∞ and anything beyond the limit: "not ≤ limit", unordered included.
        let mut bad = _mm512_cmp_pd_mask::<_CMP_NLE_UQ>(_mm512_abs_pd(a_low), limit);
        if TWO_BLOCKS {
            a_high = next::<NOISY>(&high, &shared, a_high, shifted_high, z_high);
            bad |= _mm512_cmp_pd_mask::<_CMP_NLE_UQ>(_mm512_abs_pd(a_high), limit);
        }
        if bad != 0 {
            return Err(Error::Diverged {
                step,
                quantity: "saddle activation",
            });
        }
        let (state_low, state_high) = state.split_at_mut(LANES);
        // SAFETY: each half of `state` holds eight `f64`s, the unaligned store writes exactly those.
        #[allow(unsafe_code)]
        unsafe {
            _mm512_storeu_pd(state_low.as_mut_ptr(), a_low);
            _mm512_storeu_pd(state_high.as_mut_ptr(), a_high);
        }
        sink(step, &state[..k]);
    }
    Ok(())
}
