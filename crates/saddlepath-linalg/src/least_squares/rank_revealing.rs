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
mod tests {
    use super::*;
    use crate::support::{
        assert_close, low_rank, normal_equations_ridge, sample, svd_minimum_norm,
    };
    use alloc::format;
    use nalgebra::DMatrix;

    /// `min ‖A X − B‖²_F + λ ‖X‖²_F` with `A` replaced by its rank-revealing factor's leading part
    /// `Q₁ [R₁₁ R₁₂] Pᵀ` (the columns' remainders below `tolerance` dropped, as [`solve`] drops
    /// them): with `M = [R₁₁ R₁₂]` (`r × K`), `X = P Mᵀ (M Mᵀ + λ I)⁻¹ Q₁ᵀ B`, an `r × r` Cholesky
    /// solve after the `O(L K r)` factorisation, where the ridge's own normal equations are `K × K`.
    /// Repeated columns merge exactly here too (their merged weight pays the same penalty).
    /// `None` for a negative or non-finite `λ`, as [`solve`] otherwise. A solver for the tests:
    /// the learners take it in pieces ([`PivotedQrInPieces`]); this is it in one go.
    fn solve_ridge(
        a: &[f64],
        b: &[f64],
        rows: usize,
        cols: usize,
        tolerance: f64,
        lambda: f64,
    ) -> Option<Solved> {
        solve_with(a, b, rows, cols, tolerance, Some(lambda))
    }

    #[test]
    fn full_rank_problems_give_the_least_squares_solution() {
        for (rows, cols, rhs) in [
            (1, 1, 1),
            (7, 3, 2),
            (1000, 10, 2),
            (53, 53, 1),
            (300, 200, 2),
        ] {
            let (a, b) = (sample(rows, cols, 3), sample(rows, rhs, 5));
            let ours = solve(&a, &b, rows, cols, 1e-13).expect("solves");
            let (reference, rank) = svd_minimum_norm(&a, &b, rows, cols, 1e-13);
            assert_eq!((ours.rank, rank), (cols, cols), "{rows}x{cols}");
            assert_close(&ours.solution, &reference, 1e-9, &format!("{rows}x{cols}"));
        }
    }

    /// Whether `x` is the minimum-norm least-squares solution of `A = U V` (`V` is
    /// `rank × cols`, column-major) for `b`: `Aᵀ(A x − b) = 0` (it minimises the residual) and
    /// `x` lies in the row space of `V`, which is `A`'s (it is the shortest minimiser).
    fn assert_minimum_norm(a: &[f64], v: &[f64], b: &[f64], x: &[f64], rank: usize, what: &str) {
        let rows = b.len();
        let cols = x.len();
        let (am, bm) = (
            DMatrix::from_column_slice(rows, cols, a),
            DMatrix::from_column_slice(rows, 1, b),
        );
        let (vm, xm) = (
            DMatrix::from_column_slice(rank, cols, v),
            DMatrix::from_column_slice(cols, 1, x),
        );
        let gradient = am.transpose() * (&am * &xm - &bm);
        let scale = am.norm() * (am.norm() * xm.norm() + bm.norm());
        assert!(gradient.norm() <= 1e-10 * scale, "{what}: not a minimiser");
        let gram = (&vm * vm.transpose())
            .try_inverse()
            .expect("V has full row rank");
        let projected = vm.transpose() * (gram * (&vm * &xm));
        assert!(
            (&xm - projected).norm() <= 1e-9 * xm.norm(),
            "{what}: not in the row space"
        );
    }

    #[test]
    fn exactly_rank_deficient_problems_give_the_minimum_norm_solution() {
        for (rows, cols, rank) in [(50, 20, 7), (200, 300, 40), (30, 30, 1), (1000, 400, 90)] {
            let (a, v) = low_rank(rows, cols, rank, 11);
            let b = sample(rows, 1, 12);
            let ours = solve(&a, &b, rows, cols, 1e-12).expect("solves");
            let what = format!("{rows}x{cols} of rank {rank}");
            assert_eq!(ours.rank, rank, "{what}");
            assert_minimum_norm(&a, &v, &b, &ours.solution, rank, &what);
            // nalgebra's SVD agrees where it resolves the null space cleanly.
            let (reference, svd_rank) = svd_minimum_norm(&a, &b, rows, cols, 1e-12);
            if rank > 1 {
                assert_eq!(svd_rank, rank, "{what}");
                assert_close(&ours.solution, &reference, 1e-8, &what);
            }
        }
    }

    #[test]
    fn repeated_columns_share_their_weight_as_the_minimum_norm_solution_does() {
        let rows = 40;
        let base = sample(rows, 5, 21);
        // Columns 0..5, then column 1 four more times and column 3 twice more, interleaved.
        let picks = [0, 1, 2, 1, 3, 4, 1, 3, 1];
        let a: Vec<f64> = picks
            .iter()
            .flat_map(|&p| base[p * rows..(p + 1) * rows].iter().copied())
            .collect();
        let b = sample(rows, 2, 22);
        let ours = solve(&a, &b, rows, picks.len(), 1e-13).expect("solves");
        let (reference, rank) = svd_minimum_norm(&a, &b, rows, picks.len(), 1e-13);
        assert_eq!((ours.rank, rank), (5, 5));
        assert_close(&ours.solution, &reference, 1e-10, "repeats");
        for d in 0..2 {
            let w = &ours.solution[d * picks.len()..(d + 1) * picks.len()];
            assert_eq!(w[1], w[3], "the repeats of one column weigh the same");
            assert_eq!(w[1], w[8]);
        }
    }

    #[test]
    fn the_ridge_solution_is_the_normal_equations_at_full_and_low_rank_and_with_repeats() {
        for (rows, cols, rank, lambda) in [
            (60, 20, 20, 1e-3),
            (300, 200, 200, 0.5),
            (50, 120, 8, 1e-2),
            (200, 400, 30, 1.0),
        ] {
            let a = if rank == cols {
                sample(rows, cols, 41)
            } else {
                low_rank(rows, cols, rank, 43).0
            };
            let b = sample(rows, 2, 45);
            let ours = solve_ridge(&a, &b, rows, cols, 1e-13, lambda).expect("solves");
            let reference = normal_equations_ridge(&a, &b, rows, cols, lambda);
            assert_close(
                &ours.solution,
                &reference,
                1e-8,
                &format!("{rows}x{cols} rank {rank}"),
            );
        }
        let rows = 40;
        let base = sample(rows, 5, 51);
        let picks = [0, 1, 2, 1, 3, 4, 1];
        let a: Vec<f64> = picks
            .iter()
            .flat_map(|&p| base[p * rows..(p + 1) * rows].iter().copied())
            .collect();
        let b = sample(rows, 1, 52);
        let ours = solve_ridge(&a, &b, rows, picks.len(), 1e-13, 0.1).expect("solves");
        let reference = normal_equations_ridge(&a, &b, rows, picks.len(), 0.1);
        assert_close(&ours.solution, &reference, 1e-10, "repeats");
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(
                solve_ridge(&a, &b, rows, picks.len(), 1e-13, bad).is_none(),
                "λ = {bad}"
            );
        }
    }

    #[test]
    fn the_pivoting_paused_and_resumed_is_the_pivoting_in_one_go() {
        // A tall problem (a long duration's learning grid): every step updates about
        // `rows × cols` entries, so a piece of `PIVOT_PIECE` takes a few steps.
        let (rows, cols) = (6000, 90);
        for (a, what) in [
            (sample(rows, cols, 41), "full rank"),
            (low_rank(rows, cols, 40, 42).0, "rank 40"),
        ] {
            let b = sample(rows, 2, 43);
            let factor = || Pivoted::new(a.clone(), b.clone(), rows, cols, (0..cols).collect());
            let mut one_go = factor();
            let cut = 1e-12 * one_go.largest_norm();
            assert!(one_go.pivot(cols, cut, usize::MAX), "{what}");
            let mut paused = factor();
            let mut pieces = 1;
            while !paused.pivot(cols, cut, PIVOT_PIECE) {
                pieces += 1;
            }
            // Each piece but the last does at least `PIVOT_PIECE` and less than one more step.
            let work: usize = (0..one_go.steps).map(|j| (rows - j) * (cols - j)).sum();
            assert!(
                pieces <= work / PIVOT_PIECE + 1 && pieces >= work / (PIVOT_PIECE + rows * cols),
                "{what}: {pieces} pieces for {work} entries"
            );
            assert!(pieces > 1, "{what}");
            assert_eq!(paused.steps, one_go.steps, "{what}");
            for (name, x, y) in [
                ("a", &paused.a, &one_go.a),
                ("qtb", &paused.qtb, &one_go.qtb),
                ("diagonal", &paused.diagonal, &one_go.diagonal),
                ("norms", &paused.norms, &one_go.norms),
            ] {
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(x), bits(y), "{what}: {name}");
            }
            assert_eq!(paused.order, one_go.order, "{what}");
        }
    }

    #[test]
    fn the_catch_up_is_the_column_by_column_reflection() {
        // More columns than candidates, full rank: every column is pivoted on eventually, some
        // after the catch-up. The same problem with all columns as candidates (stride 1) goes
        // through `pivot` alone, in another order; both must be the least-squares solution.
        let (rows, cols) = (400, 3 * CANDIDATES);
        let (a, b) = (sample(rows, cols, 31), sample(rows, 1, 32));
        let ours = solve(&a, &b, rows, cols, 1e-13).expect("solves");
        let (reference, _) = svd_minimum_norm(&a, &b, rows, cols, 1e-13);
        assert_eq!(ours.rank, cols);
        assert_close(&ours.solution, &reference, 1e-8, "wide sample");
        // The block update against `reflect`, one reflection after another, at full rank and
        // at low rank (where the later columns' remainders are what the rank test reads).
        for (a, what) in [
            (a, "full rank"),
            (low_rank(rows, cols, 60, 33).0, "rank 60"),
        ] {
            let mut f = Pivoted::new(a.clone(), b.clone(), rows, cols, (0..cols).collect());
            assert!(f.pivot(CANDIDATES, 1e-12 * f.largest_norm(), usize::MAX));
            assert!(f.steps > 0, "{what}");
            let mut by_reflect = f.a.clone();
            let mut qtb = b.clone();
            for j in 0..f.steps {
                let (done, rest) = by_reflect.split_at_mut((j + 1) * rows);
                let (_, later) = rest.split_at_mut((CANDIDATES - j - 1) * rows);
                let v = &done[j * rows + j..];
                super::super::reflect(v, f.vv[j], j, later, &mut qtb, rows);
            }
            let reflector = f.reflector();
            f.catch_up(&reflector, CANDIDATES, cols);
            let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for (c, (x, e)) in f.a[CANDIDATES * rows..]
                .iter()
                .zip(&by_reflect[CANDIDATES * rows..])
                .enumerate()
            {
                assert!(
                    (x - e).abs() <= 1e-12 * scale,
                    "{what}: entry {c}: {x} vs {e}"
                );
            }
            for c in CANDIDATES..cols {
                let tail = &by_reflect[c * rows + f.steps..(c + 1) * rows];
                let n = dot(tail, tail);
                assert!(
                    (f.norms[c] - n).abs() <= 1e-12 * scale * scale * rows as f64,
                    "{what}: remaining norm of column {c}"
                );
            }
        }
    }

    #[test]
    fn in_steps_is_the_solve_in_one_go_bit_for_bit() {
        // Wide enough for several catch-up pieces, at low rank and at full rank, with and
        // without the ridge, and with repeated columns.
        let rows = 300;
        let bits = |m: &Solved| {
            let mut b: Vec<u64> = m.solution.iter().map(|v| v.to_bits()).collect();
            b.push(m.residual.to_bits());
            b.push(m.rank as u64);
            b
        };
        let low = low_rank(rows, 5 * CATCH_UP_PIECE, 70, 71).0;
        let full = sample(rows, 2 * CANDIDATES, 72);
        let mut repeats = full.clone();
        repeats[5 * rows..6 * rows].copy_from_slice(&full[9 * rows..10 * rows]);
        let b = sample(rows, 2, 73);
        for (a, ridge, what) in [
            (&low, None, "low rank"),
            (&low, Some(1e-3), "low rank, ridge"),
            (&full, None, "full rank"),
            (&repeats, Some(0.5), "repeats, ridge"),
        ] {
            let cols = a.len() / rows;
            let one_go = solve_with(a, &b, rows, cols, 1e-12, ridge).expect("solves");
            let mut staged = PivotedQrInPieces::new(a.clone(), b.clone(), rows, cols, 1e-12, ridge)
                .expect("starts");
            let (mut pieces, mut progress) = (1, staged.progress());
            assert_eq!(progress, 0.0, "{what}");
            while !staged.advance() {
                pieces += 1;
                assert!(staged.progress() >= progress, "{what}: progress goes back");
                progress = staged.progress();
            }
            assert_eq!(staged.progress(), 1.0, "{what}");
            let catch_up_pieces = (cols - CANDIDATES.min(cols)).div_ceil(CATCH_UP_PIECE);
            assert!(pieces >= 3 + catch_up_pieces, "{what}: {pieces} pieces");
            let (staged, factors) = staged.finish_factored();
            assert_eq!(bits(&staged.expect("solves")), bits(&one_go), "{what}");
            // Another right-hand side on the factors: the solve from scratch, bit for bit.
            let factors = factors.expect("factors");
            let other = sample(rows, 3, 74);
            let again = factors.solve(&other).expect("solves");
            let scratch = solve_with(a, &other, rows, cols, 1e-12, ridge).expect("solves");
            assert_eq!(bits(&again), bits(&scratch), "{what}, another B");
            assert!(factors.solve(&other[1..]).is_none(), "{what}: B's shape");
        }
        assert!(PivotedQrInPieces::new(low.clone(), b.clone(), rows, 5, 1e-12, None).is_none());
        assert!(
            PivotedQrInPieces::new(low, b, rows, 5 * CATCH_UP_PIECE, 1e-12, Some(-1.0)).is_none()
        );
    }

    /// `‖A X − B‖²_F` from `A` itself.
    fn direct_residual(a: &[f64], b: &[f64], rows: usize, x: &[f64]) -> f64 {
        let cols = a.len() / rows;
        b.chunks_exact(rows)
            .zip(x.chunks_exact(cols))
            .map(|(b, x)| {
                let mut e = b.to_vec();
                for (column, w) in a.chunks_exact(rows).zip(x) {
                    subtract_scaled(&mut e, *w, column);
                }
                dot(&e, &e)
            })
            .sum()
    }

    #[test]
    fn the_residual_from_the_factors_is_the_residual_of_a_itself() {
        // The catch-up's path (more columns than candidates) at low and full rank, repeated
        // columns, the ridge, a right-hand side in A's range (a residual of rounding only),
        // and the factors' solve of another B.
        let rows = 300;
        let low = low_rank(rows, 2 * CANDIDATES + 7, 70, 81).0;
        let full = sample(rows, 90, 82);
        let mut repeats = low.clone();
        repeats[5 * rows..6 * rows].copy_from_slice(&low[200 * rows..201 * rows]);
        repeats[9 * rows..10 * rows].copy_from_slice(&low[200 * rows..201 * rows]);
        let fitted: Vec<f64> = {
            let w = sample(low.len() / rows, 1, 83);
            let mut y = vec![0.0; rows];
            for (column, w) in low.chunks_exact(rows).zip(&w) {
                subtract_scaled(&mut y, -*w, column);
            }
            y
        };
        let noisy = sample(rows, 2, 84);
        for (a, b, ridge, what) in [
            (&low, &noisy, None, "low rank"),
            (&low, &fitted, None, "low rank, b in the range"),
            (&full, &noisy, None, "full rank"),
            (&repeats, &noisy, None, "repeats"),
            (&repeats, &noisy, Some(1e-2), "repeats, ridge"),
            (&low, &fitted, Some(1e-6), "low rank, ridge"),
        ] {
            let cols = a.len() / rows;
            let scale = dot(b, b);
            let solved = solve_with(a, b, rows, cols, 1e-12, ridge).expect("solves");
            let direct = direct_residual(a, b, rows, &solved.solution);
            assert!(
                (solved.residual - direct).abs() <= 1e-12 * scale,
                "{what}: {} vs {direct} (‖b‖² {scale})",
                solved.residual
            );
            let mut staged = PivotedQrInPieces::new(a.clone(), b.clone(), rows, cols, 1e-12, ridge)
                .expect("starts");
            while !staged.advance() {}
            let other = sample(rows, 3, 85);
            let again = staged
                .finish_factored()
                .1
                .expect("factors")
                .solve(&other)
                .expect("solves");
            let direct = direct_residual(a, &other, rows, &again.solution);
            assert!(
                (again.residual - direct).abs() <= 1e-12 * dot(&other, &other),
                "{what}, another B: {} vs {direct}",
                again.residual
            );
        }
        // In the range: only rounding is left.
        let solved = solve_with(&low, &fitted, rows, low.len() / rows, 1e-12, None).expect("x");
        assert!(
            solved.residual <= 1e-20 * dot(&fitted, &fitted),
            "{}",
            solved.residual
        );
    }

    #[test]
    fn the_distinct_columns_are_gathered_in_place_as_a_copy_would_be() {
        let rows = 7;
        let cols = 3 * CANDIDATES + 5;
        let mut a = sample(rows, cols, 86);
        for (to, from) in [(4, 300), (11, 300), (12, 2), (cols - 1, 0)] {
            let column = a[from * rows..(from + 1) * rows].to_vec();
            a[to * rows..(to + 1) * rows].copy_from_slice(&column);
        }
        let repeated = Repeated::of(&a, rows, cols);
        assert_eq!(repeated.len(), cols - 4);
        let (gathered, order, candidates) = distinct_columns(a.clone(), rows, &repeated);
        assert_eq!(gathered.len(), rows * repeated.len());
        assert_eq!(
            candidates,
            repeated.len().div_ceil(repeated.len().div_ceil(CANDIDATES))
        );
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..repeated.len()).collect::<Vec<_>>(), "each once");
        for (column, &g) in gathered.chunks_exact(rows).zip(&order) {
            let source = repeated.first[g];
            let scale = math::sqrt(repeated.count[g] as f64);
            let expected: Vec<u64> = a[source * rows..(source + 1) * rows]
                .iter()
                .map(|v| (v * scale).to_bits())
                .collect();
            let found: Vec<u64> = column.iter().map(|v| v.to_bits()).collect();
            assert_eq!(found, expected, "distinct column {g}");
        }
    }

    #[test]
    fn every_vector_width_gives_the_same_bits() {
        let (rows, cols) = (300, 260);
        let (a, _) = low_rank(rows, cols, 70, 41);
        let b = sample(rows, 2, 42);
        let results = crate::vector_width::in_every_width(
            #[inline(always)]
            || {
                let mut work =
                    Work::start(a.clone(), b.clone(), rows, cols, 1e-12, None).expect("shapes fit");
                let mut phase = Phase::Candidates;
                let solved = loop {
                    phase = match work.step(phase) {
                        Phase::Done(solved) => break solved.expect("finite"),
                        next => next,
                    };
                };
                (
                    work.factor.steps,
                    solved
                        .solution
                        .iter()
                        .chain([&solved.residual])
                        .map(|v| v.to_bits())
                        .collect::<Vec<u64>>(),
                )
            },
        );
        let (_, baseline) = &results[0];
        for (width, result) in &results {
            assert_eq!(result, baseline, "{width}");
        }
    }

    #[test]
    fn bad_shapes_and_zero_matrices_give_none() {
        assert!(solve(&[1.0; 7], &[1.0; 4], 4, 2, 1e-12).is_none(), "shape");
        assert!(solve(&[], &[], 0, 0, 1e-12).is_none(), "empty");
        let zero = solve(&[0.0; 8], &[1.0; 4], 4, 2, 1e-12).expect("zero matrix");
        assert_eq!(zero.rank, 0);
        assert_eq!(
            zero.solution,
            [0.0, 0.0],
            "the minimum-norm answer for A = 0"
        );
    }
}
