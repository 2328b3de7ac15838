//! The fast versions of the models' hot loops, private to the crate, and where the learners' linear
//! algebra lives.
//!
//! Nothing here defines anything new: each kernel computes something the models define plainly
//! elsewhere, faster, and a test holds it to that definition.
//!
//! | kernel | accelerates | held to |
//! |---|---|---|
//! | [`smp`] | the SMP channel's step (eq. 6): the `O(K)` product, AVX-512 and WebAssembly SIMD versions, and the dispatch | the dense-product step of `crate::smp` (1e-12); the vector kernels to the portable step's bits |
//! | [`exp`] | `exp` over whole columns (the DMP's Gaussians, eq. 4) | within one ulp of `libm::exp`; the WebAssembly version to the portable bits |
//! | [`normals`] | the SMP noise's standard normals, in blocks | their xoshiro256++ lanes and a ziggurat rebuilt in the tests |
//! | `saddlepath_linalg::least_squares` (the `saddlepath-linalg` crate) | the learning problems' least squares (`crate::learn`, `docs/reference.md` §2.7): the semi-normal equations and Householder QR for small full-rank problems | Householder (1e-13), nalgebra's SVD (1e-9) and QR (1e-8, proptest on banded problems); the presets' learning problems in `tests/learning_problems.rs` |
//! | the same crate's rank-revealing solver | the wide and rank-deficient ones (`K` in the hundreds): repeated columns merged exactly, column-pivoted QR and a complete orthogonal decomposition, `O(L K r)` instead of the SVD's `O(L K²)`, its catch-up as a block reflector `I − V T Vᵀ` in pieces of 128 columns; the ridge on the same factor (an `r × r` Cholesky, `saddlepath_linalg::cholesky`) | nalgebra's QR at full rank (1e-8, proptest on banded problems); the ridge to the normal equations (1e-8, full and low rank, repeats); the SVD's minimum-norm solution where the spectrum has a gap at the tolerance (repeated or dependent columns, the presets' SMP problems); where it has none (the DMP from `K ≈ 90`), the same fit with other weights; the pieces to the solve in one go, bit for bit |
//! | `saddlepath_linalg::least_squares::banded` | banded problems (local DMP kernels): Givens QR row by row in `O(L W²)`, with or without a ridge | the normal equations to rounding and nalgebra's SVD (1e-7) on random banded problems; the dense solvers on the DMP's problems (`crate::learn`) |
//! | [`vector_width`] (`saddlepath-linalg`'s, the one dispatch of both crates) | runs a hot loop compiled for AVX-512F or AVX2 when the processor has them | the same bits in every width (tests) |
//!
//! The rule every kernel keeps: no fused multiply-add, and summation orders fixed in the code, so
//! that every vector width, native or WebAssembly, gives the same bits. `saddlepath-linalg`'s
//! crate documentation has its kernels in more detail.

pub(crate) mod exp;
pub(crate) mod normals;
pub(crate) mod smp;
pub(crate) use saddlepath_linalg::vector_width;
