//! The fast SMP step for `K ≤ 16` on AVX-512F: the whole channel in registers.
//!
//! The compiler does not keep a small channel's state in vector registers: it spills the state
//! and the shifted `a_{i−1}` to memory every step, and a step then waits for its own stores
//! (about twice what the step's dependency chain allows). This
//! kernel holds the state, the coefficients and the step's arithmetic in at most two 512-bit
//! registers each, forms `a_{i−1}` with one permutation and the sums with a butterfly.
//!
//! It computes exactly what `step` defines, lane for lane and in the same order, with
//! padding saddles whose numbers are all 0, so it gives the portable path's bits; a test holds the
//! two to the bit on random networks. Only `+`, `−`, `×`, min, max and permutations, never
//! fused.
//!
//! The noise is made inside the step loop too. A step's arithmetic is one dependency chain that
//! leaves most of the processor idle, and the draws do not depend on it; made in a pass of their
//! own, the draws were a large part of a `K = 10` run (`docs/performance.md`). Here each step also
//! makes a block or two of the next chunk's draws: the [`NormalSource`]'s eight xoshiro lanes
//! stepped in four registers, the ziggurat's fast path on eight words at once with no branch (the
//! layers' edges by plain loads: gathers were no faster), and the few refused words left for the
//! slow path, in order, between chunks (a call inside the step loop would send the channel's
//! registers to memory). The draws are those `NormalSource::fill` gives, in the same order.

use core::arch::x86_64::{
    __m512d, __m512i, _CMP_LT_OQ, _CMP_NLE_UQ, _mm512_abs_pd, _mm512_add_epi64, _mm512_add_pd,
    _mm512_castsi512_pd, _mm512_cmp_pd_mask, _mm512_loadu_pd, _mm512_loadu_si512, _mm512_max_pd,
    _mm512_min_pd, _mm512_mul_pd, _mm512_or_si512, _mm512_permute_pd, _mm512_permutex_pd,
    _mm512_permutex2var_pd, _mm512_rol_epi64, _mm512_set1_epi64, _mm512_set1_pd, _mm512_setr_epi64,
    _mm512_setr_pd, _mm512_setzero_pd, _mm512_shuffle_f64x2, _mm512_slli_epi64, _mm512_srli_epi64,
    _mm512_storeu_pd, _mm512_storeu_si512, _mm512_sub_pd, _mm512_xor_si512,
};

use super::SaddleNetwork;
use super::step::LANES;
use crate::error::{DIVERGENCE_LIMIT, Error, Result};
use crate::kernels::normals::{LANES as DRAW_LANES, LAYER_WIDTH, NormalSource};

/// The largest `K` the kernel takes: two registers of eight.
pub(super) const MAX_KERNELS: usize = 2 * LANES;

/// The steps whose draws are made together: a whole number of blocks of eight for any `K`.
const CHUNK: usize = DRAW_LANES;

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

/// The sum of the eight lanes in `step::pairwise`'s order, in every lane: adjacent lanes,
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

/// `step::next_activation` for eight lanes.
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

/// The eight xoshiro256++ lanes of a [`NormalSource`] in four registers (word `w` of every lane
/// in `s[w]`), stepped as `XoshiroLanes::next` steps them, so lane `l` of a result is the word
/// lane `l` makes there.
#[derive(Clone, Copy)]
struct Lanes {
    s: [__m512i; 4],
}

impl Lanes {
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn of(state: &[[u64; DRAW_LANES]; 4]) -> Self {
        Self {
            s: core::array::from_fn(|w| {
                // SAFETY: `state[w]` holds eight `u64`s, the unaligned load reads exactly those.
                #[allow(unsafe_code)]
                unsafe {
                    _mm512_loadu_si512(state[w].as_ptr().cast())
                }
            }),
        }
    }

    /// Every lane's next word: `rotl(s₀ + s₃, 23) + s₀`, then the state moves on.
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn next(&mut self) -> __m512i {
        let [s0, s1, s2, s3] = &mut self.s;
        let out = _mm512_add_epi64(_mm512_rol_epi64::<23>(_mm512_add_epi64(*s0, *s3)), *s0);
        let t = _mm512_slli_epi64::<17>(*s1);
        *s2 = _mm512_xor_si512(*s2, *s0);
        *s3 = _mm512_xor_si512(*s3, *s1);
        *s1 = _mm512_xor_si512(*s1, *s2);
        *s0 = _mm512_xor_si512(*s0, *s3);
        *s2 = _mm512_xor_si512(*s2, t);
        *s3 = _mm512_rol_epi64::<45>(*s3);
        out
    }
}

/// A chunk's draws, `CHUNK` steps of `K`, and what it takes to finish them: the words and which
/// of them the fast path refused (bit `l` of `refused[b]` for word `l` of block `b`).
struct ChunkDraws {
    draws: [f64; CHUNK * MAX_KERNELS + MAX_KERNELS],
    words: [u64; CHUNK * MAX_KERNELS],
    refused: [u8; MAX_KERNELS],
}

impl ChunkDraws {
    const fn new() -> Self {
        Self {
            draws: [0.0; CHUNK * MAX_KERNELS + MAX_KERNELS],
            words: [0; CHUNK * MAX_KERNELS],
            refused: [0; MAX_KERNELS],
        }
    }

    /// The refused words' draws from the slow path, in order, as `NormalSource::fill` makes them.
    fn finish(&mut self, normals: &mut NormalSource) {
        for (b, refused) in self.refused.iter_mut().enumerate() {
            while *refused != 0 {
                let i = b * DRAW_LANES + refused.trailing_zeros() as usize;
                if let (Some(z), Some(word)) = (self.draws.get_mut(i), self.words.get(i)) {
                    *z = normals.refused_draw(*word);
                }
                *refused &= *refused - 1;
            }
        }
    }
}

/// Block `b`'s eight draws by the fast path, from the lanes' next words, marking the words it
/// refuses. No call and no branch on the words; written as a macro so that it is inlined into
/// the step loop (a call there sends the channel's registers to memory).
macro_rules! make_block {
    ($chunk:expr, $lanes:expr, $b:expr) => {{
        let (chunk, b): (&mut ChunkDraws, usize) = ($chunk, $b);
        let at = b * DRAW_LANES;
        if let (Some(words), Some(draws), Some(refused)) = (
            chunk.words.get_mut(at..at + DRAW_LANES),
            chunk.draws.get_mut(at..at + DRAW_LANES),
            chunk.refused.get_mut(b),
        ) {
            let w = $lanes.next();
            // SAFETY: `words` holds eight `u64`s, the unaligned store writes exactly those.
            #[allow(unsafe_code)]
            unsafe {
                _mm512_storeu_si512(words.as_mut_ptr().cast(), w);
            }
            // The layers' edges by plain loads (a word's low 8 bits, at most 255, index a table
            // of 257), then `Point::of` and the core test on all eight lanes at once.
            let layer = |l: usize| usize::from(words[l] as u8);
            let width = _mm512_setr_pd(
                LAYER_WIDTH[layer(0)],
                LAYER_WIDTH[layer(1)],
                LAYER_WIDTH[layer(2)],
                LAYER_WIDTH[layer(3)],
                LAYER_WIDTH[layer(4)],
                LAYER_WIDTH[layer(5)],
                LAYER_WIDTH[layer(6)],
                LAYER_WIDTH[layer(7)],
            );
            let edge = _mm512_setr_pd(
                LAYER_WIDTH[layer(0) + 1],
                LAYER_WIDTH[layer(1) + 1],
                LAYER_WIDTH[layer(2) + 1],
                LAYER_WIDTH[layer(3) + 1],
                LAYER_WIDTH[layer(4) + 1],
                LAYER_WIDTH[layer(5) + 1],
                LAYER_WIDTH[layer(6) + 1],
                LAYER_WIDTH[layer(7) + 1],
            );
            let bits = _mm512_or_si512(
                _mm512_srli_epi64::<12>(w),
                _mm512_set1_epi64(0x4000_0000_0000_0000),
            );
            let u = _mm512_sub_pd(_mm512_castsi512_pd(bits), _mm512_set1_pd(3.0));
            let x = _mm512_mul_pd(u, width);
            let inside = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(_mm512_abs_pd(x), edge);
            // SAFETY: `draws` holds eight `f64`s, the unaligned store writes exactly those.
            #[allow(unsafe_code)]
            unsafe {
                _mm512_storeu_pd(draws.as_mut_ptr(), x);
            }
            *refused = !inside;
        }
    }};
}

/// Runs the channel from `a0` for `steps` steps of `dt`, handing each state to `sink(step, a)`.
///
/// With noise, the draws of each `CHUNK` steps (K per step, in the portable path's order) are
/// made during the chunk before, a block of eight or two a step, with the lanes' state in
/// registers and no branch on the words: they do not wait on the channel, so the processor
/// overlaps them with its dependency chain. The few words the fast path refuses get their draws
/// from the slow path between chunks, in order. The source is this run's own (it is consumed), and
/// the draws made past the last step are never seen.
///
/// # Errors
/// [`Error::Diverged`] at the first step with an activation not finite or beyond 1e12.
#[target_feature(enable = "avx512f")]
pub(super) fn run<const NOISY: bool, const TWO_BLOCKS: bool>(
    network: &SaddleNetwork,
    a0: &[f64],
    dt: f64,
    steps: usize,
    mut normals: Option<NormalSource>,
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
    // A chunk is CHUNK · K draws: K blocks of eight. A step's two loads reach into the next
    // step's draws, which meet the padding saddles' zero noise scale, and the buffer's tail keeps
    // them in bounds.
    let blocks = k * CHUNK / DRAW_LANES;
    let mut chunks = [ChunkDraws::new(), ChunkDraws::new()];
    let mut lanes = normals
        .as_ref()
        .and_then(NormalSource::lanes_state)
        .map(|s| Lanes::of(&s));
    if NOISY && let Some(normals) = normals.as_mut() {
        start_chunk(
            &mut chunks[0],
            &mut lanes,
            normals,
            blocks,
            steps.min(CHUNK) * k,
        );
    }
    let mut state = [0.0; MAX_KERNELS];
    for first in (0..steps).step_by(CHUNK) {
        let [even, odd] = &mut chunks;
        let (now, ahead) = if (first / CHUNK).is_multiple_of(2) {
            (even, odd)
        } else {
            (odd, even)
        };
        let more = NOISY && first + CHUNK < steps;
        for step in first..steps.min(first + CHUNK) {
            let in_chunk = step - first;
            let (mut z_low, mut z_high) = (_mm512_setzero_pd(), _mm512_setzero_pd());
            if NOISY {
                let at = in_chunk * k;
                (z_low, z_high) = (
                    load_eight(&now.draws[at..]),
                    load_eight(&now.draws[at + LANES..]),
                );
                // This step's share of the next chunk's blocks.
                if more && let Some(lanes) = lanes.as_mut() {
                    for b in blocks * in_chunk / CHUNK..blocks * (in_chunk + 1) / CHUNK {
                        make_block!(&mut *ahead, lanes, b);
                    }
                }
            }
            // Each partial sum starts at +0, as in `step::sums`.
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
        if more && let Some(normals) = normals.as_mut() {
            let count = (steps - first - CHUNK).min(CHUNK) * k;
            if lanes.is_some() {
                ahead.finish(normals);
            } else {
                normals.fill(&mut ahead.draws[..count]);
            }
        }
    }
    Ok(())
}

/// The first chunk's draws, before any step: made whole, from the lanes in registers when the
/// kernel has them (`lanes`), else through [`NormalSource::fill`] (`count` of them).
#[target_feature(enable = "avx512f")]
#[inline]
fn start_chunk(
    chunk: &mut ChunkDraws,
    lanes: &mut Option<Lanes>,
    normals: &mut NormalSource,
    blocks: usize,
    count: usize,
) {
    if let Some(lanes) = lanes.as_mut() {
        for b in 0..blocks {
            make_block!(&mut *chunk, lanes, b);
        }
        chunk.finish(normals);
    } else {
        normals.fill(&mut chunk.draws[..count]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::smp::Coefficients;
    use crate::noise::{Stream, seeded};
    use alloc::vec;
    use alloc::vec::Vec;

    /// The script's step (0.01 s).
    const DT: f64 = 0.01;

    /// `K` of the paper's saddles (`α = 10, β = 1, ν = 1.2`) with noise `1e-3`, a chain clamped
    /// to the script's bounds, from the script's `a_0`.
    fn paper_like(k: usize) -> (SaddleNetwork, Vec<f64>) {
        let network = SaddleNetwork::new(&Coefficients {
            alpha: &vec![10.0; k],
            beta: &vec![1.0; k],
            nu: &vec![1.2; k],
            epsilon: &vec![1e-3; k],
            cycle: false,
            graph: None,
            bounds: (0.0005, 1.0),
        });
        let a0 = (0..k)
            .map(|i| match i {
                0 => 1.0,
                1 => 0.1,
                _ => 1e-9,
            })
            .collect();
        (network, a0)
    }

    /// The portable step fed from `normals` by `fill`, K draws a step: the reference for a
    /// source in any state.
    fn portable_states(k: usize, steps: usize, mut normals: NormalSource) -> Vec<u64> {
        let (network, a0) = paper_like(k);
        let dt = DT;
        let (mut a, mut next) = (a0, vec![0.0; k]);
        let mut z = vec![0.0; k];
        let mut bits = Vec::new();
        for _ in 0..steps {
            normals.fill(&mut z);
            assert!(!super::super::step::advance::<true, false, false>(
                &network, dt, &a, &z, &z, &z, &mut next
            ));
            core::mem::swap(&mut a, &mut next);
            bits.extend(a.iter().map(|v| v.to_bits()));
        }
        bits
    }

    fn kernel_states(k: usize, steps: usize, normals: NormalSource) -> Vec<u64> {
        let (network, a0) = paper_like(k);
        let dt = DT;
        let mut bits = Vec::new();
        let mut sink = |_: usize, state: &[f64]| bits.extend(state.iter().map(|v| v.to_bits()));
        assert!(
            std::is_x86_feature_detected!("avx512f"),
            "the caller checks first"
        );
        // SAFETY: the processor has AVX-512F, checked on the line above.
        #[allow(unsafe_code)]
        let run = unsafe {
            if k > LANES {
                run::<true, true>(&network, &a0, dt, steps, Some(normals), &mut sink)
            } else {
                run::<true, false>(&network, &a0, dt, steps, Some(normals), &mut sink)
            }
        };
        run.expect("runs");
        bits
    }

    #[test]
    fn a_source_in_any_state_gives_the_portable_draws() {
        if !std::is_x86_feature_detected!("avx512f") {
            return;
        }
        for (k, steps, used) in [
            (10, 100, 0),
            (10, 101, 1),
            (3, 37, 31),
            (16, 9, 5),
            (1, 20, 0),
        ] {
            let mut normals = NormalSource::from_rng(&mut seeded(7, Stream::RolloutNoise));
            // `used` draws taken first leave a block part used (the kernel then takes its draws
            // through `fill`); none leaves the lanes to the kernel.
            for _ in 0..used {
                normals.sample();
            }
            assert_eq!(
                kernel_states(k, steps, normals.clone()),
                portable_states(k, steps, normals),
                "K = {k}, {steps} steps, {used} draws used before"
            );
        }
    }
}
