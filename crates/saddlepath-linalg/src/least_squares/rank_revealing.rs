//! The minimum-norm least-squares solution of rank-deficient learning problems, by column-pivoted
//! Householder QR and a complete orthogonal decomposition, in `O(L K r)` for rank `r`.
//!
//! With many kernels the learning problems lose rank: the paper's DMP has about 87 independent
//! columns among `K = 200` or `1000` (its Gaussians overlap more and more as `K` grows, on the
//! same thousand samples), the paper's SMP a dozen or fewer (saddles that never become active
//! repeat one column). The SVD's minimum-norm solution costs `O(L K²)` and more; this costs
//! about `4 L K r` (so linear in `K` once the rank stops growing) plus `O(r² K)`:
//!
//! 1. Columns that are equal bit for bit become one, scaled by `√m` ([`super::repeated`]): the
//!    same fit and singular values, and the minimum-norm weights follow exactly.
//! 2. Column-pivoted Householder QR (Businger and Golub; Golub and Van Loan §5.4.2): at each step
//!    the column with the largest remaining norm is the pivot, until every remaining norm is at
//!    most `tolerance · ‖a‖_max` (`‖a‖_max` is the first pivot's norm); the number of steps is
//!    the numerical rank `r`. The norms are downdated (`‖x‖² − x_j²`) and recomputed when the
//!    downdate has cancelled most of them (as LAPACK's `xLAQP2`). The first steps pivot among a
//!    sample of [`CANDIDATES`] evenly spaced columns only, and the other columns then receive
//!    those reflections all at once, as one block reflector `I − V T Vᵀ` (the compact WY form,
//!    [`super::block_reflector`]: two matrix products), before the pivoting continues over every
//!    column: the same reflections and rank test as pivoting over all columns throughout, in
//!    another pivot order.
//! 3. The trapezoid `[R₁₁ R₁₂]` (`r × K`) is reduced to `[T 0]` by Householder reflections from
//!    the right (`xTZRZF`), and `x = Zᵀ [T⁻¹ (Qᵀb)₁; 0]`: the minimum-norm solution of the problem
//!    with the remaining block `R₂₂` (every column norm below the tolerance) set to zero
//!    (Golub and Van Loan §5.5.2, the complete orthogonal decomposition).
//!
//! Where the singular values have a gap at the tolerance (repeated or exactly dependent
//! columns), this is the SVD's minimum-norm solution to rounding. Where they decay smoothly
//! through it (the DMP's Gaussians with `K ≥ 100`), the two truncate slightly different parts of
//! the spectrum: the weights differ while the fits agree to within the tolerance (tests below and
//! in `tests/least_squares.rs`).
//!
//! Held to the definition by tests: against nalgebra's SVD on random and banded problems of full
//! rank, problems with repeated and dependent columns, and the presets' learning problems; the
//! block update against the reflections one by one; the same bits in every vector width (every
//! product is in a fixed order: [`dot`], [`subtract_scaled`] and the block reflector's tiles).

use alloc::vec;
use alloc::vec::Vec;

use super::Solved;
use super::block_reflector::BlockReflector;
use super::repeated::Repeated;
use super::{dot, subtract_scaled};
use crate::math;

/// How many evenly spaced columns the first pivoting pass chooses among (see the module doc).
pub(super) const CANDIDATES: usize = 128;

/// `√ε`: a downdated norm below this fraction of the last exact one is recomputed.
const RECOMPUTE_BELOW: f64 = 1.490_116_119_384_765_6e-8;

/// `min ‖X‖_F` among the minimisers of `‖A X − B‖_F` with `A`'s columns beyond the numerical
/// rank (norm at most `tolerance` times the largest) dropped, for `A` (`rows × cols`,
/// column-major, not changed) and `B` (`rows × rhs`, column-major); rank 0 and `X = 0` for
/// `A = 0`. `None` when the shapes do not fit or the solution is not finite. The residual is
/// from the factorisation (`Pivoted::residual`).
pub fn solve(a: &[f64], b: &[f64], rows: usize, cols: usize, tolerance: f64) -> Option<Solved> {
    solve_with(a, b, rows, cols, tolerance, None)
}

/// [`solve`] (`ridge: None`) or the ridge's solve of [`super::SolveInPieces`] (`ridge: Some(λ)`), in
/// one go.
fn solve_with(
    a: &[f64],
    b: &[f64],
    rows: usize,
    cols: usize,
    tolerance: f64,
    ridge: Option<f64>,
) -> Option<Solved> {
    let mut work = Work::start(a.to_vec(), b.to_vec(), rows, cols, tolerance, ridge)?;
    // The pieces of `PivotedQrInPieces`, one after another.
    crate::vector_width::widest(
        #[inline(always)]
        || {
            let mut phase = Phase::Candidates;
            loop {
                phase = match work.step(phase) {
                    Phase::Done(solved) => break solved,
                    next => next,
                };
            }
        },
    )
}

/// The most columns one piece of the catch-up brings up to date (its products, `s × 128` for
/// `s` reflections, stay in the L2 cache).
const CATCH_UP_PIECE: usize = 128;

/// About how many (row, reflection, column) triples one piece of the catch-up takes: the paper's
/// DMP at `K = 1000` (1000 rows, about 90 reflections) in pieces of [`CATCH_UP_PIECE`] columns.
const CATCH_UP_WORK: usize = 1000 * 90 * CATCH_UP_PIECE;

/// About how many entries one piece of the pivoting updates (a tall problem's reflections: at
/// 20 000 rows and 100 columns the pivoting is 10⁸ of them): a few milliseconds in the browser,
/// comparable with a catch-up piece.
const PIVOT_PIECE: usize = 1 << 21;

/// A [`solve`] or the ridge's solve in progress, owning its problem: the same arithmetic in the
/// same order (so the same bits), in pieces of bounded work, for a caller that must not hold
/// its thread for the whole solve (the app draws a frame between pieces). The pieces: the
/// pivoting among the candidates, the catch-up [`CATCH_UP_PIECE`] columns at a time, the rest
/// of the pivoting, the solution with its residual. `A` is factored where it lies (its
/// distinct columns gathered in place), so a solve holds one copy of it, not two.
#[derive(Clone)]
pub(crate) struct PivotedQrInPieces {
    work: Work,
    phase: Phase,
}

/// Where a solve is: the factorisation's pieces ([`Work::step`]), then the result (`None` if
/// not finite).
#[derive(Clone)]
enum Phase {
    Candidates,
    CatchUp {
        reflector: BlockReflector,
        next: usize,
    },
    Rest,
    Solution,
    Done(Option<Solved>),
}

impl PivotedQrInPieces {
    /// The solve of `min ‖A X − B‖_F` (with `ridge`, the ridge's problem) for `A`
    /// (`rows × cols`) and `B`, column-major, as [`solve`] takes them; `None` where [`solve`]
    /// or [`solve_with`] would give `None` for the shapes or the ridge.
    pub(crate) fn new(
        a: Vec<f64>,
        b: Vec<f64>,
        rows: usize,
        cols: usize,
        tolerance: f64,
        ridge: Option<f64>,
    ) -> Option<Self> {
        let work = Work::start(a, b, rows, cols, tolerance, ridge)?;
        Some(Self {
            work,
            phase: Phase::Candidates,
        })
    }

    /// Runs the next piece; `true` once the solve is done.
    pub(crate) fn advance(&mut self) -> bool {
        let phase = core::mem::replace(&mut self.phase, Phase::Done(None));
        let work = &mut self.work;
        self.phase = crate::vector_width::widest(
            #[inline(always)]
            || work.step(phase),
        );
        matches!(self.phase, Phase::Done(_))
    }

    /// The fraction of the pieces done, in `[0, 1]`.
    pub(crate) fn progress(&self) -> f32 {
        let kept = self.work.kept().max(1);
        let catch_up = |next: usize| next.saturating_sub(self.work.candidates) as f32;
        let pieces = (kept - self.work.candidates.min(kept)) as f32;
        // The pivoting among the candidates is nearly all the work when nothing is left to
        // catch up; its steps are counted against the most it can take.
        let candidates_share = if self.work.candidates < kept {
            0.2
        } else {
            0.9
        };
        let most_steps = self.work.candidates.min(self.work.factor.rows).max(1);
        match &self.phase {
            Phase::Candidates => {
                candidates_share * (self.work.factor.steps.min(most_steps) as f32)
                    / most_steps as f32
            }
            Phase::CatchUp { next, .. } => 0.2 + 0.7 * catch_up(*next) / pieces.max(1.0),
            Phase::Rest => 0.9,
            Phase::Solution => 0.95,
            Phase::Done(_) => 1.0,
        }
    }

    /// The solution once [`PivotedQrInPieces::advance`] said it is done (running what is left first
    /// otherwise), as [`solve_with`] would give it, with the factors of `A` to solve
    /// for other right-hand sides ([`Factors::solve`]); no factors when there is no solution.
    pub(crate) fn finish_factored(mut self) -> (Option<Solved>, Option<Factors>) {
        while !self.advance() {}
        let Phase::Done(Some(solved)) = self.phase else {
            return (None, None);
        };
        let Work {
            repeated,
            cols,
            factor,
            reduced: Some(reduced),
            ..
        } = self.work
        else {
            return (Some(solved), None);
        };
        let factors = Factors {
            factor,
            cols,
            repeated,
            reduced,
        };
        (Some(solved), Some(factors))
    }
}

/// The factors of a finished pivoted-QR solve
/// ([`SolveInPieces::finish_factored`](super::SolveInPieces::finish_factored)): the factored matrix (the
/// reflections' vectors, `R` and the remainder `R₂₂`), the pivot order, the repeated columns
/// and the factors of the solution's last step (the reduced trapezoid, or the ridge's Cholesky
/// factor), all of which depend on `A` alone. [`Factors::solve`] is the solve of `A` with
/// another `B`, bit for bit, in `O(L r D + K r D + L K D)` instead of `O(L K r)`.
#[derive(Clone)]
pub struct Factors {
    /// The finished pivoted QR.
    factor: Pivoted,
    cols: usize,
    repeated: Repeated,
    reduced: Reduced,
}

impl Factors {
    /// The solve of `A` and `B` (`rows × D`, column-major) as solving afresh would give it (the
    /// same bits), or `None` when the shape does not fit or the solution is not finite.
    #[must_use]
    pub fn solve(&self, b: &[f64]) -> Option<Solved> {
        let factor = &self.factor;
        let rows = factor.rows;
        if b.is_empty() || !b.len().is_multiple_of(rows) {
            return None;
        }
        let solution = crate::vector_width::widest(
            #[inline(always)]
            || {
                // Qᵀ B, the reflections in their order, as the pivoting applied them.
                let mut qtb = b.to_vec();
                for (j, vv) in factor.vv.iter().enumerate() {
                    let v = &factor.a[j * rows + j..(j + 1) * rows];
                    super::reflect(v, *vv, j, &mut [], &mut qtb, rows);
                }
                let merged = self.reduced.solve(&qtb, rows, &factor.order)?;
                Some(Solved {
                    residual: factor.residual(&qtb, &merged),
                    solution: spread(&merged, self.cols, &self.repeated)?,
                    rank: factor.steps,
                })
            },
        )?;
        Some(solution)
    }

    /// The bytes the factors hold (the factored matrix mostly).
    #[must_use]
    pub fn bytes(&self) -> usize {
        let reduced = match &self.reduced {
            Reduced::Zero => 0,
            Reduced::Solved { trapezoid, .. } => trapezoid.len(),
            Reduced::Ridge { m, cholesky } => m.len() + cholesky.as_ref().map_or(0, Vec::len),
        };
        let factor = &self.factor;
        let bookkeeping = factor.qtb.len() + factor.norms.len() + factor.exact.len();
        8 * (factor.a.len() + factor.diagonal.len() + factor.vv.len() + bookkeeping + reduced)
    }
}

/// The factorisation of [`solve_with`] and [`PivotedQrInPieces`], step by step.
#[derive(Clone)]
struct Work {
    repeated: Repeated,
    candidates: usize,
    cut: f64,
    cols: usize,
    ridge: Option<f64>,
    factor: Pivoted,
    /// Step 3's factors, once the solution's piece has run.
    reduced: Option<Reduced>,
}

impl Work {
    /// Step 1 of the module doc and the factorisation's start; `None` for shapes that do not fit
    /// or a negative or non-finite ridge.
    fn start(
        a: Vec<f64>,
        b: Vec<f64>,
        rows: usize,
        cols: usize,
        tolerance: f64,
        ridge: Option<f64>,
    ) -> Option<Self> {
        let shapes_fit =
            rows > 0 && cols > 0 && a.len() == rows * cols && b.len().is_multiple_of(rows);
        if !shapes_fit || ridge.is_some_and(|l| !(l.is_finite() && l >= 0.0)) {
            return None;
        }
        let repeated = Repeated::of(&a, rows, cols);
        let kept = repeated.len();
        let (merged, order, candidates) = distinct_columns(a, rows, &repeated);
        let factor = Pivoted::new(merged, b, rows, kept, order);
        let cut = tolerance * factor.largest_norm();
        Some(Self {
            repeated,
            candidates,
            cut,
            cols,
            ridge,
            factor,
            reduced: None,
        })
    }

    /// How many distinct columns.
    fn kept(&self) -> usize {
        self.repeated.len()
    }

    /// The piece `phase` and where the solve is after it: the pivoting among the candidates
    /// (step 2's first part), the catch-up [`CATCH_UP_PIECE`] columns at a time (skipped when
    /// every column was a candidate), the pivoting over every column (step 2's last part), then
    /// step 3 with the residual. [`Phase::Done`] stays as it is.
    #[inline(always)]
    fn step(&mut self, phase: Phase) -> Phase {
        let kept = self.kept();
        match phase {
            Phase::Candidates => {
                if !self.factor.pivot(self.candidates, self.cut, PIVOT_PIECE) {
                    return Phase::Candidates;
                }
                if self.candidates < kept {
                    Phase::CatchUp {
                        reflector: self.factor.reflector(),
                        next: self.candidates,
                    }
                } else {
                    Phase::Rest
                }
            }
            Phase::CatchUp { reflector, next } => {
                // At most `CATCH_UP_PIECE` columns, fewer on tall problems (a long duration's
                // step grid), so that a piece's work stays about `CATCH_UP_WORK`.
                let work = self.factor.rows.saturating_mul(self.factor.steps).max(1);
                let columns = (CATCH_UP_WORK / work).clamp(2, CATCH_UP_PIECE);
                let to = (next + columns).min(kept);
                self.factor.catch_up(&reflector, next, to);
                if to < kept {
                    Phase::CatchUp {
                        reflector,
                        next: to,
                    }
                } else {
                    Phase::Rest
                }
            }
            Phase::Rest => {
                if self.factor.pivot(kept, self.cut, PIVOT_PIECE) {
                    Phase::Solution
                } else {
                    Phase::Rest
                }
            }
            Phase::Solution => Phase::Done(self.solution()),
            done @ Phase::Done(_) => done,
        }
    }

    /// Step 3 (its factors kept for [`Factors`]), the weights back on every column, and the
    /// residual; `None` if not finite.
    #[inline(always)]
    fn solution(&mut self) -> Option<Solved> {
        let reduced = self.factor.reduce(self.ridge);
        let factor = &self.factor;
        let merged = reduced.solve(&factor.qtb, factor.rows, &factor.order);
        self.reduced = Some(reduced);
        let merged = merged?;
        Some(Solved {
            residual: factor.residual(&factor.qtb, &merged),
            solution: spread(&merged, self.cols, &self.repeated)?,
            rank: factor.steps,
        })
    }
}

/// The weights of the distinct columns (column-major `kept × D`) back on every column: each
/// repeat gets its share, `u / √m`; `None` if not finite.
#[inline(always)]
fn spread(merged: &[f64], cols: usize, repeated: &Repeated) -> Option<Vec<f64>> {
    let kept = repeated.len();
    let rhs = merged.len() / kept.max(1);
    let mut solution = vec![0.0; cols * rhs];
    for d in 0..rhs {
        for (c, g) in repeated.group.iter().enumerate() {
            let scale = math::sqrt(repeated.count[*g] as f64);
            solution[d * cols + c] = merged[d * kept + *g] / scale;
        }
    }
    solution.iter().all(|x| x.is_finite()).then_some(solution)
}

/// The distinct columns of `a` (moved in: gathered where they lie), each scaled by `√(its
/// count)`, the evenly spaced candidates first (column-major); which distinct column each
/// position holds; how many candidates.
fn distinct_columns(
    mut a: Vec<f64>,
    rows: usize,
    repeated: &Repeated,
) -> (Vec<f64>, Vec<usize>, usize) {
    let (kept, cols) = (repeated.len(), a.len() / rows.max(1));
    let stride = kept.div_ceil(CANDIDATES).max(1);
    let order: Vec<usize> = (0..kept)
        .filter(|g| g % stride == 0)
        .chain((0..kept).filter(|g| g % stride != 0))
        .collect();
    // Position `p` takes column `source[p]`: the distinct columns in `order`, then the repeats
    // (dropped), which makes `source` a permutation to follow cycle by cycle.
    let mut source: Vec<usize> = order.iter().map(|&g| repeated.first[g]).collect();
    let mut taken = vec![false; cols];
    for &c in &source {
        taken[c] = true;
    }
    source.extend((0..cols).filter(|&c| !taken[c]));
    let mut placed = vec![false; cols];
    let mut held = vec![0.0; rows];
    for start in 0..cols {
        if placed[start] || source[start] == start {
            continue;
        }
        held.copy_from_slice(&a[start * rows..(start + 1) * rows]);
        let mut p = start;
        loop {
            placed[p] = true;
            let from = source[p];
            if from == start {
                a[p * rows..(p + 1) * rows].copy_from_slice(&held);
                break;
            }
            a.copy_within(from * rows..(from + 1) * rows, p * rows);
            p = from;
        }
    }
    a.truncate(rows * kept);
    for (column, &g) in a.chunks_exact_mut(rows).zip(&order) {
        if repeated.count[g] > 1 {
            let scale = math::sqrt(repeated.count[g] as f64);
            column.iter_mut().for_each(|v| *v *= scale);
        }
    }
    (a, order, kept.div_ceil(stride))
}

/// A column-pivoted Householder QR in progress.
#[derive(Clone)]
struct Pivoted {
    /// The matrix being factored, column-major: `v_j` on and below the diagonal of column `j`,
    /// `R`'s strict upper part above it.
    a: Vec<f64>,
    /// `Qᵀ B` so far, column-major.
    qtb: Vec<f64>,
    rows: usize,
    cols: usize,
    /// Which distinct column each position holds.
    order: Vec<usize>,
    /// Remaining squared norms (rows `steps..`) of the columns that are up to date.
    norms: Vec<f64>,
    /// The squared norm each was last computed at exactly.
    exact: Vec<f64>,
    /// `R_jj` for each step.
    diagonal: Vec<f64>,
    /// `vᵀv` of each step's reflection.
    vv: Vec<f64>,
    /// Reflections done.
    steps: usize,
}

impl Pivoted {
    fn new(a: Vec<f64>, qtb: Vec<f64>, rows: usize, cols: usize, order: Vec<usize>) -> Self {
        let norms: Vec<f64> = a.chunks_exact(rows).map(|c| dot(c, c)).collect();
        Self {
            exact: norms.clone(),
            norms,
            a,
            qtb,
            rows,
            cols,
            order,
            diagonal: Vec::new(),
            vv: Vec::new(),
            steps: 0,
        }
    }

    /// The largest column norm.
    fn largest_norm(&self) -> f64 {
        math::sqrt(self.norms.iter().fold(0.0f64, |m, n| m.max(*n)))
    }

    /// Pivoted steps over the up-to-date columns `steps..end` until every remaining norm is at
    /// most `cut` or the rows run out (`true`), or until the steps' work (entries updated) has
    /// passed `work` (`false`: the next call goes on where this one stopped, with the same
    /// arithmetic as one call).
    #[inline(always)]
    fn pivot(&mut self, end: usize, cut: f64, work: usize) -> bool {
        let rows = self.rows;
        let mut done = 0usize;
        while self.steps < end.min(rows) {
            if done >= work {
                return false;
            }
            let j = self.steps;
            done = done.saturating_add((rows - j).saturating_mul(end - j));
            // The first largest, so every width picks the same pivot.
            let (p, largest) = (j..end).fold((j, f64::NEG_INFINITY), |(p, m), c| {
                if self.norms[c] > m {
                    (c, self.norms[c])
                } else {
                    (p, m)
                }
            });
            if largest.is_nan() || largest <= cut * cut {
                return true;
            }
            self.swap(j, p);
            let (done, rest) = self.a.split_at_mut((j + 1) * rows);
            let v = &mut done[j * rows + j..];
            let squares = dot(v, v);
            let norm = math::sqrt(squares);
            if norm <= cut || !norm.is_finite() {
                // The downdated norm overstated it: record the exact one and choose again.
                self.norms[j] = if norm.is_finite() { squares } else { 0.0 };
                self.exact[j] = self.norms[j];
                continue;
            }
            let alpha = if v[0] > 0.0 { -norm } else { norm };
            v[0] -= alpha;
            let vv = 2.0 * norm * math::abs(v[0]);
            let later = &mut rest[..(end - j - 1) * rows];
            super::reflect(v, vv, j, later, &mut self.qtb, rows);
            self.diagonal.push(alpha);
            self.vv.push(vv);
            self.steps += 1;
            for c in j + 1..end {
                let column = &self.a[c * rows..(c + 1) * rows];
                let x = column[j];
                let downdated = self.norms[c] - x * x;
                self.norms[c] = if downdated > RECOMPUTE_BELOW * self.exact[c] {
                    downdated
                } else {
                    let exact = dot(&column[j + 1..], &column[j + 1..]);
                    self.exact[c] = exact;
                    exact
                };
            }
        }
        true
    }

    /// Swaps columns `i` and `j` with their bookkeeping.
    fn swap(&mut self, i: usize, j: usize) {
        if i == j {
            return;
        }
        let rows = self.rows;
        let (low, high) = self.a.split_at_mut(j * rows);
        low[i * rows..(i + 1) * rows].swap_with_slice(&mut high[..rows]);
        self.order.swap(i, j);
        self.norms.swap(i, j);
        self.exact.swap(i, j);
    }

    /// The reflections so far as one block `H_0 ⋯ H_{s−1} = I − V T Vᵀ` (the compact WY form,
    /// [`BlockReflector`]).
    #[inline(always)]
    fn reflector(&self) -> BlockReflector {
        let rows = self.rows;
        let vectors: Vec<&[f64]> = (0..self.steps)
            .map(|j| &self.a[j * rows + j..(j + 1) * rows])
            .collect();
        BlockReflector::new(&vectors, &self.vv, rows)
    }

    /// Brings the columns `from..to` (all after the reflections' own) up to date with
    /// `reflector`, all at once: `A₂ ← A₂ − V (Tᵀ (Vᵀ A₂))`, two matrix products instead of a
    /// dot product and an update per reflection and column; then their remaining norms. Each
    /// column's result is the same whichever columns go with it.
    #[inline(always)]
    fn catch_up(&mut self, reflector: &BlockReflector, from: usize, to: usize) {
        let (rows, steps) = (self.rows, self.steps);
        let to = to.min(self.cols);
        if from >= to {
            return;
        }
        reflector.apply_transpose(&mut self.a[from * rows..to * rows]);
        for c in from..to {
            let column = &self.a[c * rows + steps..(c + 1) * rows];
            let n = dot(column, column);
            self.norms[c] = n;
            self.exact[c] = n;
        }
    }

    /// `‖A X − B‖²_F` from the factorisation, for `X` spread from the distinct columns'
    /// weights `merged` (column-major `kept × D`, in the distinct columns' own order) and
    /// `qtb = Qᵀ B`: `Qᵀ` keeps norms, and `Qᵀ A P` is the factored matrix with its
    /// reflections' vectors taken out (`R₁₁` and `R₁₂` on top, the remainder `R₂₂` below), so
    /// the residual is `‖[R₁₁ R₁₂; 0 R₂₂] Pᵀ u − Qᵀ B‖²` (a repeated column's weights times the
    /// column are the merged column times its weight). The same `O(L K D)` as `A X − B` itself,
    /// without keeping `A`: the remainder `R₂₂` is in the factored matrix, every column having
    /// received every reflection.
    #[inline(always)]
    fn residual(&self, qtb: &[f64], merged: &[f64]) -> f64 {
        let (rows, kept, rank) = (self.rows, self.order.len(), self.steps);
        let mut total = 0.0;
        for (qtb, u) in qtb.chunks_exact(rows).zip(merged.chunks_exact(kept)) {
            let mut e = qtb.to_vec();
            for (position, column) in self.a.chunks_exact(rows).enumerate() {
                let w = u[self.order[position]];
                if position < rank {
                    // R's column: above the diagonal, then R_jj (its vector lies below).
                    subtract_scaled(&mut e[..position], w, &column[..position]);
                    e[position] -= w * self.diagonal[position];
                } else {
                    subtract_scaled(&mut e, w, column);
                }
            }
            total += dot(&e, &e);
        }
        total
    }

    /// `[R₁₁ R₁₂]` row by row (row-major, `r × cols`).
    fn trapezoid(&self) -> Vec<f64> {
        let (rows, cols, r) = (self.rows, self.cols, self.steps);
        let mut trapezoid = vec![0.0; r * cols];
        for (i, row) in trapezoid.chunks_exact_mut(cols).enumerate() {
            row[i] = self.diagonal[i];
            for (c, x) in row.iter_mut().enumerate().skip(i + 1) {
                *x = self.a[c * rows + i];
            }
        }
        trapezoid
    }

    /// Step 3's factors from the pivoted QR: for the minimum-norm solution `[R₁₁ R₁₂]` reduced
    /// to `[T 0]`; for the ridge's, `M = [R₁₁ R₁₂]` and the Cholesky factor of
    /// `M Mᵀ + λ I`. They depend on `A` alone, not on `B`.
    #[inline(always)]
    fn reduce(&self, ridge: Option<f64>) -> Reduced {
        let (cols, r) = (self.cols, self.steps);
        if r == 0 {
            return Reduced::Zero;
        }
        match ridge {
            None => {
                // [R₁₁ R₁₂], reduced to [T 0] from the bottom row up.
                let mut trapezoid = self.trapezoid();
                let reflections = reduce_trapezoid(&mut trapezoid, r, cols);
                Reduced::Solved {
                    trapezoid,
                    reflections,
                }
            }
            Some(lambda) => {
                let m = self.trapezoid();
                let cholesky = ridge_cholesky(&m, r, cols, lambda);
                Reduced::Ridge { m, cholesky }
            }
        }
    }
}

/// The Cholesky factor (lower triangle, row-major `r × r`) of `G = M Mᵀ + λ I` for `M`
/// (row-major `r × cols`), or `None` if `G` is not positive definite (`λ = 0` at a rank the
/// rounding made singular).
#[inline(always)]
fn ridge_cholesky(m: &[f64], r: usize, cols: usize, lambda: f64) -> Option<Vec<f64>> {
    // G's lower triangle (the factorisation reads no more), then its Cholesky factor.
    let mut g = vec![0.0; r * r];
    for i in 0..r {
        for j in 0..=i {
            g[i * r + j] = dot(&m[i * cols..(i + 1) * cols], &m[j * cols..(j + 1) * cols]);
        }
        g[i * r + i] += lambda;
    }
    crate::cholesky::cholesky(g, r)
}

/// Step 3 of the module doc apart from `Qᵀ B`: what the solution needs of the factorisation,
/// computed once for `A` ([`Pivoted::reduce`]) and applied to `Qᵀ B` for each right-hand side.
/// Its rows are `cols` long, one entry per distinct column.
#[derive(Clone)]
enum Reduced {
    /// Rank 0: the solution is zero.
    Zero,
    /// `[R₁₁ R₁₂]` reduced to `[T 0]` (row-major `r × cols`, [`reduce_trapezoid`]) with its
    /// reflections.
    Solved {
        trapezoid: Vec<f64>,
        reflections: Vec<Option<(f64, f64)>>,
    },
    /// `M = [R₁₁ R₁₂]` (row-major `r × cols`) and the Cholesky factor of `M Mᵀ + λ I`
    /// ([`ridge_cholesky`]; `None`: not positive definite).
    Ridge {
        m: Vec<f64>,
        cholesky: Option<Vec<f64>>,
    },
}

impl Reduced {
    /// The solution (column-major `cols × D`, in the distinct columns' own order) for `Qᵀ B`
    /// (`rows × D`, column-major) and the pivot order `order` (one position per distinct
    /// column), or `None` if it is not finite.
    #[inline(always)]
    fn solve(&self, qtb: &[f64], rows: usize, order: &[usize]) -> Option<Vec<f64>> {
        let (cols, rhs) = (order.len(), qtb.len() / rows);
        let solution = match self {
            Self::Zero => vec![0.0; cols * rhs],
            Self::Solved {
                trapezoid,
                reflections,
            } => minimum_norm(trapezoid, reflections, cols, qtb, rows, order),
            Self::Ridge { m, cholesky } => ridge(m, cholesky.as_ref()?, cols, qtb, rows, order),
        };
        solution.iter().all(|x| x.is_finite()).then_some(solution)
    }
}

/// The minimum-norm solution from `[T 0]` and its reflections ([`reduce_trapezoid`]).
#[inline(always)]
fn minimum_norm(
    trapezoid: &[f64],
    reflections: &[Option<(f64, f64)>],
    cols: usize,
    qtb: &[f64],
    rows: usize,
    order: &[usize],
) -> Vec<f64> {
    let (r, rhs) = (reflections.len(), qtb.len() / rows);
    let mut solution = vec![0.0; cols * rhs];
    for d in 0..rhs {
        let c = &qtb[d * rows..d * rows + r];
        let mut u = vec![0.0; cols];
        // T y = (Qᵀb)₁ by back substitution.
        for i in (0..r).rev() {
            let row = &trapezoid[i * cols..i * cols + r];
            let mut sum = c[i];
            for k in i + 1..r {
                sum -= row[k] * u[k];
            }
            u[i] = sum / row[i];
        }
        // x = H_{r−1} ⋯ H_0 [y; 0].
        for (i, reflection) in reflections.iter().enumerate() {
            if let Some((head, vv)) = reflection {
                let tail = &trapezoid[i * cols + r..(i + 1) * cols];
                let (front, back) = u.split_at_mut(r);
                let s = 2.0 * (head * front[i] + dot(tail, back)) / vv;
                front[i] -= s * head;
                subtract_scaled(back, s, tail);
            }
        }
        for (position, x) in u.iter().enumerate() {
            solution[d * cols + order[position]] = *x;
        }
    }
    solution
}

/// The ridge's solution `P Mᵀ (M Mᵀ + λ I)⁻¹ (Qᵀb)₁` from `M` and the Cholesky factor `g`.
#[inline(always)]
fn ridge(m: &[f64], g: &[f64], cols: usize, qtb: &[f64], rows: usize, order: &[usize]) -> Vec<f64> {
    let r = m.len() / cols;
    let rhs = qtb.len() / rows;
    let mut solution = vec![0.0; cols * rhs];
    for d in 0..rhs {
        // z = G⁻¹ (Qᵀb)₁ by the two triangular solves, then y = Mᵀ z.
        let mut z = qtb[d * rows..d * rows + r].to_vec();
        for i in 0..r {
            let mut v = z[i];
            for k in 0..i {
                v -= g[i * r + k] * z[k];
            }
            z[i] = v / g[i * r + i];
        }
        for i in (0..r).rev() {
            let mut v = z[i];
            for k in i + 1..r {
                v -= g[k * r + i] * z[k];
            }
            z[i] = v / g[i * r + i];
        }
        let mut y = vec![0.0; cols];
        for (row, zi) in m.chunks_exact(cols).zip(&z) {
            subtract_scaled(&mut y, -zi, row);
        }
        for (position, x) in y.iter().enumerate() {
            solution[d * cols + order[position]] = *x;
        }
    }
    solution
}

/// Reduces the upper trapezoid `[R₁₁ R₁₂]` (row-major `r × cols`) to `[T 0]` by a reflection
/// from the right for each row, bottom up: `H_i` acts on column `i` and the columns `r..`, and
/// its vector's tail is left in row `i`'s columns `r..`. Returns each reflection's head and
/// `vᵀv` (`None` when the row's tail is already zero).
#[inline(always)]
fn reduce_trapezoid(t: &mut [f64], r: usize, cols: usize) -> Vec<Option<(f64, f64)>> {
    let mut reflections = vec![None; r];
    if cols == r {
        return reflections;
    }
    for i in (0..r).rev() {
        let (above, from_i) = t.split_at_mut(i * cols);
        let row = &mut from_i[..cols];
        let tail_squares = dot(&row[r..], &row[r..]);
        if tail_squares == 0.0 {
            continue;
        }
        let x = row[i];
        let norm = math::sqrt(x * x + tail_squares);
        let alpha = if x > 0.0 { -norm } else { norm };
        let head = x - alpha;
        let vv = 2.0 * norm * math::abs(head);
        row[i] = alpha;
        let tail = &row[r..];
        for k in above.chunks_exact_mut(cols) {
            let (front, back) = k.split_at_mut(r);
            let s = 2.0 * (head * front[i] + dot(tail, back)) / vv;
            front[i] -= s * head;
            subtract_scaled(back, s, tail);
        }
        reflections[i] = Some((head, vv));
    }
    reflections
}

#[cfg(test)]
mod tests;
