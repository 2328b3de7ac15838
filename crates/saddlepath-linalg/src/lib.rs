//! The linear algebra of Saddlepath's learners: least squares (dense, ridge and banded, with
//! the factors kept to solve again for new right-hand sides) and a Cholesky factorisation.
//!
//! The learners of the `saddlepath` library (`docs/reference.md` §2.7: the DMP's `A = x̂ ⊙ Ψ`,
//! the SMP's `E` from its learning channel; §7.3 for the ridge) hand their problems here. They
//! are tall and thin at the paper's `K = 10` on a thousand samples, and wide and rank-deficient
//! with hundreds of kernels, so the solvers are chosen for both, and written to give the same
//! bits on every target.
//!
//! # Entry points, one per problem
//! | problem | entry point | how |
//! |---|---|---|
//! | `min ‖A X − B‖_F`, the minimum-norm solution where `A` is rank-deficient | [`least_squares::solve`] | the semi-normal equations or Householder QR for small problems of full rank, column-pivoted QR and a complete orthogonal decomposition otherwise |
//! | the same, in pieces of bounded work, with `A`'s factors kept | [`least_squares::SolveInPieces`] (`ridge: None`) | as [`least_squares::solve`], bit for bit |
//! | the ridge, `min ‖A X − B‖²_F + λ ‖X‖²_F` on `A`'s rank-revealing factor | [`least_squares::SolveInPieces`] (`ridge: Some(λ)`) | the pivoted QR, then an `r × r` [`cholesky`] |
//! | a banded `A` (each row nonzero on a short run of columns), with or without a ridge | [`least_squares::banded::factor`], then [`Factors::solve_own`](least_squares::banded::Factors::solve_own) | Givens QR row by row, `O(L W²)` |
//! | the same `A` with new right-hand sides | [`least_squares::Factors::solve`], [`least_squares::banded::Factors::solve`] | the kept reflections or rotations replayed on `B`: the same bits as solving afresh |
//! | `G = L Lᵀ` for a symmetric positive definite `G` | [`cholesky::cholesky`] | column by column |
//!
//! `tests/entry_points.rs` holds each to its problem through this API (nalgebra's SVD, the
//! normal equations, nalgebra's Cholesky; the pieces and the kept factors to the solve in one go,
//! bit for bit; bad input to `None`).
//!
//! # Conventions
//! - Matrices are flat `f64` slices: `A` (`L × K`) and `B` (`L × D`) column-major, as nalgebra
//!   stores them; a solution `X` is column-major `K × D` (column `d` is the weights of
//!   dimension `d`). The banded problem's rows and right-hand sides are row-major, as they are
//!   built; small square factors (the Cholesky's) are row-major.
//! - The rank tolerance is relative: a column (or `R`'s diagonal entry) at most `tolerance` times
//!   the largest counts as zero. The learners pass `max(L, K) ε`.
//! - Bad shapes, a negative or non-finite ridge and non-finite solutions give `None`, never a
//!   panic.
//! - No fused multiply-add, and every sum in an order fixed in the code (partial sums added
//!   pairwise, tiles of products whose entries are each the same dot product), so every vector
//!   width (SSE2, AVX2, AVX-512F, WebAssembly SIMD) gives the same bits. With the `std`
//!   feature, x86-64 picks the widest at run time; `saddlepath`'s `std` feature turns it on, and
//!   its own kernels dispatch through this crate's, so both always pick the same width.
//! - `no_std` with `alloc`; the elementary functions are `libm`'s.
//!
//! # Kernels
//! Each kernel computes something defined plainly elsewhere, faster, and a test holds it to
//! that definition (the module's own tests unless another file is named).
//!
//! | kernel | accelerates | held to |
//! |---|---|---|
//! | Householder QR (`least_squares.rs`) | small tall problems of full rank (`K ≤ 64`, the paper's `K = 10`): the reflections on contiguous columns, dot products with sixteen partial sums, four columns a pass; on AVX-512F a tile of dot products in one pass (`least_squares/avx512.rs`) | nalgebra's SVD (1e-9); the tile to the dot products one by one, bit for bit; the same bits in every width; `tests/least_squares.rs`: nalgebra's QR on random banded problems (1e-8, proptest) |
//! | the semi-normal equations (`least_squares/semi_normal.rs`) | tall, well-conditioned problems (`L ≥ 2K`, `K ≤ 16`): `AᵀA` by [`cholesky`], one step of refinement, three passes over `A` | Householder (1e-13; 1e-11 near the condition limit); refused beyond it; the same bits in every width |
//! | repeated columns (`least_squares/repeated.rs`) | rank-deficient problems whose columns repeat (the SMP's inactive saddles): equal columns merged exactly before the factorisation | grouping tests; the minimum-norm weights shared equally (`rank_revealing.rs`, `tests/least_squares.rs`) |
//! | column-pivoted QR and a complete orthogonal decomposition (`least_squares/rank_revealing.rs`) | the wide and rank-deficient problems (`K` in the hundreds), `O(L K r)` instead of the SVD's `O(L K²)`; the ridge on the same factor (an `r × r` [`cholesky`]) | nalgebra's SVD at full rank (1e-9) and at exactly low rank (1e-8); the ridge to the normal equations (1e-8); the pieces ([`least_squares::SolveInPieces`]) to the solve in one go and the kept factors to a fresh solve, bit for bit; `tests/least_squares.rs`: nalgebra's QR on banded problems (proptest) and the SVD's minimum-norm solution with repeated columns; `saddlepath`'s `tests/learning_problems.rs`: the presets' learning problems |
//! | the block reflector (`least_squares/block_reflector.rs`) | the pivoted QR's catch-up (the first pivots' reflections brought to every other column, the bulk of its work at `K = 1000`): the reflections as one block `I − V T Vᵀ`, two tiled matrix products, in pieces of 128 columns | the reflections applied one by one (1e-12); half the Gram products to the whole, bit for bit; the same bits in every width |
//! | banded Givens QR (`least_squares/banded.rs`) | banded problems (local DMP kernels): row by row in `O(L W²)`, with or without a ridge, the rotations kept | the normal equations to rounding and nalgebra's SVD (1e-7) on random banded problems; the kept factors to a fresh solve, bit for bit; `saddlepath`'s `learn.rs`: the dense solvers on the DMP's problems |
//! | the Cholesky factorisation ([`cholesky`]) | the small symmetric systems of the semi-normal equations (`AᵀA`, `K ≤ 16`) and of the ridge (`M Mᵀ + λ I`, `r × r`) | `L Lᵀ = G` (1e-13); `tests/entry_points.rs`: nalgebra's Cholesky (1e-13); through its callers, Householder and the normal equations |
//! | the vector width (`vector_width.rs`, hidden) | runs a hot loop compiled for AVX-512F or AVX2 when the processor has them | the same bits in every width (each kernel's tests) |
#![no_std]

extern crate alloc;
#[cfg(any(feature = "std", test))]
extern crate std;

pub mod cholesky;
pub mod least_squares;
#[doc(hidden)]
pub mod vector_width;

mod math;

/// The test support the unit tests share with the integration tests.
#[cfg(test)]
#[path = "../tests/support/mod.rs"]
mod support;
