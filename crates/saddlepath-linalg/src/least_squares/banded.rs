//! Least squares for banded problems: each row of `A` nonzero only on a short run of columns
//! (local kernels: the DMP's Gaussians when their widths follow their spacing), in `O(L W²)` for
//! runs of at most `W` columns instead of the dense solvers' `O(L K²)` or `O(L K r)`.
//!
//! The rows are rotated one at a time into an upper-triangular `R` by Givens rotations (Golub and
//! Van Loan §5.2.3 and §5.3.6, the row-sequential QR of a banded matrix), with the right-hand
//! sides rotated alongside into `c = Qᵀ B`; `R X = c` is then solved by back substitution. With
//! the rows taken in order of their first column, `R`'s row `i` is nonzero only from column `i`
//! to the furthest column any earlier row reached, so `R` keeps a band of at most `W` columns and
//! nothing fills in beyond it.
//!
//! A ridge term `λ ‖X‖²_F` is the `K` rows `√λ eᵢᵀ` (right-hand side zero) stacked under `A`:
//! they are the starting `R = √λ I`, which leaves the band as it is. Without it (`λ = 0`), a
//! problem whose estimated condition number exceeds the inverse of the rank tolerance is refused
//! (`None`), so that the caller can take a rank-revealing solver.
//!
//! Held to nalgebra's dense QR and to the dense solvers of this module by tests (random banded
//! problems with and without the ridge, and the DMP's learning problems in `saddlepath`'s
//! `learn`).
//!
//! The entry point is [`factor`]; [`Factors::solve_own`] then solves the problem, and
//! [`Factors::solve`] the same `A` with other right-hand sides.

use alloc::vec;
use alloc::vec::Vec;

use super::Solved;
use crate::math;

/// A matrix whose row `j` is nonzero only on columns `first[j] ..first[j] + len_j`, with its
/// right-hand sides.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BandedRows {
    /// The number of columns `K`.
    pub cols: usize,
    /// The number of right-hand sides `D`.
    pub rhs: usize,
    /// Each row's first column.
    pub first: Vec<usize>,
    /// Where each row's values start in `values` (one more entry than rows: the end).
    pub offsets: Vec<usize>,
    /// The rows' values, one run after another.
    pub values: Vec<f64>,
    /// The right-hand sides, row-major `L × D`.
    pub b: Vec<f64>,
}

impl BandedRows {
    /// An empty problem with `cols` columns and `rhs` right-hand sides.
    #[must_use]
    pub fn new(cols: usize, rhs: usize) -> Self {
        Self {
            cols,
            rhs,
            first: Vec::new(),
            offsets: vec![0],
            values: Vec::new(),
            b: Vec::new(),
        }
    }

    /// The number of rows `L`.
    #[must_use]
    pub fn rows(&self) -> usize {
        self.first.len()
    }

    /// Appends a row: its first column, its values (their columns follow on), its right-hand sides.
    pub fn push(&mut self, first: usize, values: &[f64], b: &[f64]) {
        self.first.push(first);
        self.values.extend_from_slice(values);
        self.offsets.push(self.values.len());
        self.b.extend_from_slice(b);
    }

    /// Row `j`'s values.
    ///
    /// # Panics
    /// For `j` of no row.
    #[must_use]
    pub fn row(&self, j: usize) -> &[f64] {
        &self.values[self.offsets[j]..self.offsets[j + 1]]
    }

    /// Whether the rows fit the shapes: every run inside the `K` columns, `D` right-hand sides a row.
    fn fits(&self) -> bool {
        self.cols > 0
            && self.offsets.len() == self.rows() + 1
            && self.b.len() == self.rows() * self.rhs
            && (0..self.rows()).all(|j| self.first[j] + self.row(j).len() <= self.cols)
    }

    /// `‖A X − B‖²_F` for `X` column-major `K × D` and `B` row-major `L × D` (as [`Self::b`]).
    fn residual_of(&self, x: &[f64], b: &[f64]) -> f64 {
        let mut total = 0.0;
        for j in 0..self.rows() {
            let (first, row) = (self.first[j], self.row(j));
            for d in 0..self.rhs {
                let column = &x[d * self.cols + first..d * self.cols + first + row.len()];
                let fitted: f64 = row.iter().zip(column).map(|(a, x)| a * x).sum();
                let r = fitted - b[j * self.rhs + d];
                total += r * r;
            }
        }
        total
    }
}

/// A banded `A` (with the ridge) factored into `R`, with the rotations that took each row into
/// it: a right-hand side depends on `A` only through them, so [`Factors::solve`] replays them on
/// it and back-substitutes, in `O(L W D)`, with the same bits as factoring the problem with
/// that right-hand side afresh (the factorisation's `O(L W²)` is not repeated).
#[derive(Debug, Clone)]
pub struct Factors {
    /// `A`'s rows (with the right-hand sides they came with), for the residual.
    rows: BandedRows,
    /// The rows in the order they were rotated in.
    order: Vec<usize>,
    /// `R`, row-major with `width` entries a row.
    r: Vec<f64>,
    width: usize,
    /// What each row did, in `order`: the `n`-th row met `R`'s rows from its first column on,
    /// one step each, `steps[offsets[n]..offsets[n + 1]]` (a rotation's `(cos, sin)`,
    /// [`SKIPPED`] or [`BECAME`]; 16 bytes a step, as the factorisation's memory is what a
    /// fresh solve pays for keeping them).
    steps: Vec<[f64; 2]>,
    offsets: Vec<usize>,
}

/// The step of a row whose entry at `R`'s row was zero already (no rotation has `cos = sin = 0`).
const SKIPPED: [f64; 2] = [0.0, 0.0];

/// The step of a row that met an empty row of `R` and became it (its last step).
const BECAME: [f64; 2] = [f64::INFINITY, f64::INFINITY];

/// The banded problem: `min ‖A X − B‖²_F + λ ‖X‖²_F` for banded `A` (`problem`'s rows, in any
/// order) and the ridge `λ = ridge`, factored: Givens QR row by row (the module doc), the
/// rotations kept; [`Factors::solve_own`] then gives the solution for the problem's own `B`.
/// `None` when the shapes do not fit, for a negative or non-finite ridge, or when `λ = 0` and
/// `A` is not of full column rank to `tolerance` (its estimated condition number above
/// `1 / tolerance`).
#[must_use]
pub fn factor(problem: BandedRows, ridge: f64, tolerance: f64) -> Option<Factors> {
    if !(problem.fits() && ridge >= 0.0 && ridge.is_finite()) {
        return None;
    }
    let cols = problem.cols;
    // The rows in order of their first column, and the band `R` needs: row `i` of `R` reaches
    // from column `i` to the furthest column any row taken so far reaches.
    let mut order: Vec<usize> = (0..problem.rows()).collect();
    order.sort_by_key(|&j| problem.first[j]);
    // With it, how many steps the rows take at most: one a column from a row's first to its reach.
    let mut reach = 0;
    let mut width = 1;
    let mut most = 0;
    for &j in &order {
        let first = problem.first[j];
        reach = reach.max(first + problem.row(j).len());
        width = width.max(reach - first);
        most += reach - first;
    }
    // `R` row-major with `width` entries a row (entry `o` of row `i` is column `i + o`).
    let mut r = vec![0.0; cols * width];
    let root = math::sqrt(ridge);
    for i in 0..cols {
        r[i * width] = root;
    }
    let mut work = vec![0.0; width];
    let mut steps = Vec::with_capacity(most);
    let mut offsets = Vec::with_capacity(order.len() + 1);
    offsets.push(0);
    let mut reach = 0;
    for &j in &order {
        let (first, row) = (problem.first[j], problem.row(j));
        reach = reach.max(first + row.len());
        let span = reach - first;
        work[..row.len()].copy_from_slice(row);
        work[row.len()..span].fill(0.0);
        for i in first..reach {
            let lead = work[i - first];
            if lead == 0.0 {
                steps.push(SKIPPED);
                continue;
            }
            // The row's entries from column `i` on, against `R`'s row `i` from its diagonal.
            let tail = &mut work[i - first..span];
            let r_row = &mut r[i * width..i * width + tail.len()];
            let diagonal = r_row[0];
            if diagonal == 0.0 {
                // `R`'s row `i` is empty: the row becomes it, and nothing is left to rotate.
                r_row.copy_from_slice(tail);
                steps.push(BECAME);
                break;
            }
            let norm = hypot(diagonal, lead);
            let (cos, sin) = (diagonal / norm, lead / norm);
            rotate(r_row, tail, cos, sin);
            r_row[0] = norm;
            tail[0] = 0.0;
            steps.push([cos, sin]);
        }
        offsets.push(steps.len());
    }
    let band = Band { r: &r, cols, width };
    if ridge == 0.0 && !band.well_conditioned(tolerance) {
        return None;
    }
    Some(Factors {
        rows: problem,
        order,
        r,
        width,
        steps,
        offsets,
    })
}

impl Factors {
    /// The solution for `b` (row-major `L × D`, as [`BandedRows::b`]), as [`factor`] and
    /// [`Factors::solve_own`] give it for the problem with these rows and `b`; `None` when `b`
    /// does not fit or the solution is not finite.
    #[must_use]
    pub fn solve(&self, b: &[f64]) -> Option<Solved> {
        let (cols, rhs) = (self.rows.cols, self.rows.rhs);
        if b.len() != self.rows.rows() * rhs {
            return None;
        }
        // `c = Qᵀ B`, row-major `K × D`: each row's right-hand sides rotated as the row was.
        let mut c = vec![0.0; cols * rhs];
        let mut work_b = vec![0.0; rhs];
        for (n, &j) in self.order.iter().enumerate() {
            work_b.copy_from_slice(&b[j * rhs..(j + 1) * rhs]);
            let steps = &self.steps[self.offsets[n]..self.offsets[n + 1]];
            for (row, &step) in (self.rows.first[j]..).zip(steps) {
                let c_row = &mut c[row * rhs..(row + 1) * rhs];
                if step == BECAME {
                    c_row.copy_from_slice(&work_b);
                } else if step != SKIPPED {
                    rotate(c_row, &mut work_b, step[0], step[1]);
                }
            }
        }
        let band = Band {
            r: &self.r,
            cols,
            width: self.width,
        };
        let mut x = vec![0.0; cols * rhs];
        for d in 0..rhs {
            let column = &mut x[d * cols..(d + 1) * cols];
            for (i, v) in column.iter_mut().enumerate() {
                *v = c[i * rhs + d];
            }
            band.back_substitute(column);
        }
        if x.iter().any(|v| !v.is_finite()) {
            return None;
        }
        Some(Solved {
            residual: self.rows.residual_of(&x, b),
            solution: x,
            rank: cols,
        })
    }

    /// The solution for the right-hand sides the rows came with (`R X = Qᵀ B` by back
    /// substitution), its residual `‖A X − B‖²_F` and the rank `K`; `None` when it is not
    /// finite.
    #[must_use]
    pub fn solve_own(&self) -> Option<Solved> {
        self.solve(&self.rows.b)
    }

    /// The bytes the factors hold (`R`, the rotations and `A`'s rows).
    #[must_use]
    pub fn bytes(&self) -> usize {
        8 * (self.r.len() + self.rows.values.len() + self.rows.b.len() + 2 * self.rows.first.len())
            + 16 * self.steps.len()
            + 8 * (self.order.len() + self.offsets.len())
    }
}

/// The upper-triangular `R`, row-major with `width` entries a row (entry `o` of row `i` is
/// column `i + o`).
struct Band<'a> {
    r: &'a [f64],
    cols: usize,
    width: usize,
}

impl Band<'_> {
    fn diagonal(&self, i: usize) -> f64 {
        self.r[i * self.width]
    }

    /// `v ← R⁻¹ v`.
    fn back_substitute(&self, v: &mut [f64]) {
        for i in (0..self.cols).rev() {
            let row = &self.r[i * self.width..(i + 1) * self.width];
            let reach = self.width.min(self.cols - i);
            let known: f64 = row[1..reach]
                .iter()
                .zip(&v[i + 1..i + reach])
                .map(|(a, x)| a * x)
                .sum();
            v[i] = (v[i] - known) / row[0];
        }
    }

    /// Whether `κ_∞(R) ≤ 1 / tolerance`, with `‖R⁻¹‖_∞` estimated as LINPACK does (Cline,
    /// Moler, Stewart and Wilkinson 1979; Golub and Van Loan §3.5.4): `Rᵀ y = e` with the signs
    /// of `e = ±1` chosen to make `y` grow, then `‖R⁻¹ y‖ / ‖y‖`. A triangular factor's
    /// diagonal alone does not reveal rank (Kahan's matrix), so the refusal rests on this.
    fn well_conditioned(&self, tolerance: f64) -> bool {
        let (cols, width) = (self.cols, self.width);
        if (0..cols).any(|i| self.diagonal(i) == 0.0) {
            return false;
        }
        let mut y = vec![0.0; cols];
        for i in 0..cols {
            let above = (i + 1).saturating_sub(width)..i;
            let s: f64 = above.map(|k| self.r[k * width + (i - k)] * y[k]).sum();
            let e = if s > 0.0 { -1.0 } else { 1.0 };
            y[i] = (e - s) / self.diagonal(i);
        }
        let y_norm = y.iter().fold(0.0_f64, |m, v| m.max(math::abs(*v)));
        self.back_substitute(&mut y);
        let inverse_norm = y.iter().fold(0.0_f64, |m, v| m.max(math::abs(*v))) / y_norm;
        let norm = (0..cols)
            .map(|i| {
                self.r[i * width..(i + 1) * width]
                    .iter()
                    .map(|v| math::abs(*v))
                    .sum()
            })
            .fold(0.0_f64, f64::max);
        let condition = norm * inverse_norm;
        condition.is_finite() && condition * tolerance <= 1.0
    }
}

/// `(x, y) ← (cos x + sin y, −sin x + cos y)`, entry by entry.
#[inline]
fn rotate(x: &mut [f64], y: &mut [f64], cos: f64, sin: f64) {
    for (x, y) in x.iter_mut().zip(y.iter_mut()) {
        let (a, b) = (*x, *y);
        *x = cos * a + sin * b;
        *y = cos * b - sin * a;
    }
}

/// `√(a² + b²)` without overflow or underflow on the way.
fn hypot(a: f64, b: f64) -> f64 {
    let (a, b) = (math::abs(a), math::abs(b));
    let (big, small) = if a >= b { (a, b) } else { (b, a) };
    let ratio = small / big;
    big * math::sqrt(1.0 + ratio * ratio)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;
    use rand::{Rng, SeedableRng};

    /// `min ‖A X − B‖²_F + λ ‖X‖²_F` for banded `A` (the rows in any order). `None` when the
    /// shapes do not fit, when `λ = 0` and `A` is not of full column rank to `tolerance` (its
    /// estimated condition number above `1 / tolerance`), or when the solution is not finite:
    /// [`factor`], then [`Factors::solve`] on `B`. A solver for the tests (the learners keep
    /// the factors).
    fn solve(problem: &BandedRows, ridge: f64, tolerance: f64) -> Option<Solved> {
        factor(problem.clone(), ridge, tolerance)?.solve_own()
    }

    /// A random banded problem: `rows × cols`, each row a run of 1 to `band` columns starting
    /// near `j · cols / rows`, with `rhs` right-hand sides; and the same problem dense.
    fn random_problem(
        seed: u64,
        rows: usize,
        cols: usize,
        band: usize,
        rhs: usize,
    ) -> (BandedRows, DMatrix<f64>, DMatrix<f64>) {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let mut problem = BandedRows::new(cols, rhs);
        let (mut a, mut b) = (DMatrix::zeros(rows, cols), DMatrix::zeros(rows, rhs));
        for j in 0..rows {
            let centre = j * cols / rows;
            let first = centre
                .saturating_sub(rng.random_range(0..band))
                .min(cols - 1);
            let len = rng.random_range(1..=band).min(cols - first);
            let values: Vec<f64> = (0..len).map(|_| rng.random_range(-1.0..1.0)).collect();
            let right: Vec<f64> = (0..rhs).map(|_| rng.random_range(-2.0..2.0)).collect();
            for (o, v) in values.iter().enumerate() {
                a[(j, first + o)] = *v;
            }
            for (d, v) in right.iter().enumerate() {
                b[(j, d)] = *v;
            }
            problem.push(first, &values, &right);
        }
        (problem, a, b)
    }

    fn dense_solution(a: &DMatrix<f64>, b: &DMatrix<f64>, ridge: f64) -> DMatrix<f64> {
        let (rows, cols) = a.shape();
        let mut stacked = DMatrix::zeros(rows + cols, cols);
        stacked.rows_mut(0, rows).copy_from(a);
        for i in 0..cols {
            stacked[(rows + i, i)] = ridge.sqrt();
        }
        let mut right = DMatrix::zeros(rows + cols, b.ncols());
        right.rows_mut(0, rows).copy_from(b);
        stacked
            .svd(true, true)
            .solve(&right, 0.0)
            .expect("the SVD solves")
    }

    /// The banded solution satisfies the problem's normal equations `(AᵀA + λI) X = AᵀB` (to
    /// rounding), is the SVD's (to the SVD's own accuracy, which is the looser of the two) and
    /// reports its residual.
    fn assert_solves(
        banded: &Solved,
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        ridge: f64,
        svd: &DMatrix<f64>,
    ) {
        let cols = a.ncols();
        let x = DMatrix::from_column_slice(cols, b.ncols(), &banded.solution);
        let gram = a.transpose() * a + DMatrix::identity(cols, cols) * ridge;
        let right = a.transpose() * b;
        let optimality = (&gram * &x - &right).amax();
        let scale = gram.amax() * x.amax() + right.amax();
        assert!(
            optimality <= 1e-12 * scale,
            "normal equations off by {optimality:e}"
        );
        assert!(
            (&x - svd).amax() <= 1e-7 * svd.amax().max(1.0),
            "not the SVD's solution"
        );
        let residual = (a * &x - b).norm_squared();
        assert!((banded.residual - residual).abs() <= 1e-12 * residual.max(1.0));
    }

    #[test]
    fn full_rank_banded_problems_agree_with_the_svd() {
        for seed in 0..40 {
            let (rows, cols) = (30 + (seed as usize * 7) % 90, 5 + (seed as usize * 3) % 25);
            let (problem, a, b) = random_problem(seed, rows, cols, 4, 2);
            let dense = dense_solution(&a, &b, 0.0);
            let singular = a.clone().svd(false, false).singular_values;
            if singular.min() < 1e-6 * singular.max() {
                continue; // too close to rank-deficient for a 1e-9 comparison
            }
            let banded = solve(&problem, 0.0, 1e-12).expect("full rank");
            assert_solves(&banded, &a, &b, 0.0, &dense);
        }
    }

    #[test]
    fn the_ridge_solution_is_the_stacked_problems_and_exists_at_any_rank() {
        for seed in 0..40 {
            // More columns than rows: never of full column rank without the ridge.
            let (rows, cols) = (10 + seed as usize % 20, 40);
            let (problem, a, b) = random_problem(100 + seed, rows, cols, 6, 3);
            assert!(solve(&problem, 0.0, 1e-12).is_none(), "rank-deficient");
            for ridge in [1e-8, 1e-3, 1.0] {
                let banded = solve(&problem, ridge, 1e-12).expect("the ridge makes it well posed");
                assert_solves(&banded, &a, &b, ridge, &dense_solution(&a, &b, ridge));
            }
        }
    }

    #[test]
    fn the_factors_solve_other_right_hand_sides_as_solving_afresh_does_bit_for_bit() {
        for (seed, ridge) in [(3, 0.0), (4, 1e-6), (5, 1.0)] {
            let (problem, _, _) = random_problem(200 + seed, 80, 25, 5, 2);
            let (other, _, _) = random_problem(300 + seed, 80, 25, 5, 2);
            let mut again = problem.clone();
            again.b.clone_from(&other.b);
            let factors = factor(problem.clone(), ridge, 1e-12).expect("full rank or the ridge");
            for p in [&problem, &again] {
                assert_eq!(
                    factors.solve(&p.b),
                    solve(p, ridge, 1e-12),
                    "seed {seed}, ridge {ridge}"
                );
            }
            assert!(factors.solve(&problem.b[1..]).is_none(), "a short b");
            let mut huge = problem.b.clone();
            huge[0] = f64::MAX;
            huge[2] = -f64::MAX;
            let fresh = {
                let mut p = problem.clone();
                p.b.clone_from(&huge);
                solve(&p, ridge, 1e-12)
            };
            assert_eq!(factors.solve(&huge), fresh, "an overflowing b as afresh");
            assert!(factors.bytes() > 8 * factors.r.len());
        }
    }

    #[test]
    fn row_order_does_not_matter() {
        let (problem, _, _) = random_problem(7, 60, 20, 5, 2);
        let mut reversed = BandedRows::new(problem.cols, problem.rhs);
        for j in (0..problem.rows()).rev() {
            reversed.push(
                problem.first[j],
                problem.row(j),
                &problem.b[j * 2..(j + 1) * 2],
            );
        }
        let (x, y) = (solve(&problem, 1e-6, 0.0), solve(&reversed, 1e-6, 0.0));
        let (x, y) = (x.expect("solves"), y.expect("solves"));
        for (a, b) in x.solution.iter().zip(&y.solution) {
            assert!((a - b).abs() <= 1e-10 * a.abs().max(1.0));
        }
    }

    #[test]
    fn bad_shapes_and_ridges_are_refused() {
        let mut problem = BandedRows::new(3, 1);
        problem.push(2, &[1.0, 2.0], &[1.0]);
        assert!(
            solve(&problem, 1.0, 0.0).is_none(),
            "a run past the last column"
        );
        let mut empty_cols = BandedRows::new(0, 1);
        empty_cols.push(0, &[], &[1.0]);
        assert!(solve(&empty_cols, 1.0, 0.0).is_none());
        let mut fine = BandedRows::new(2, 1);
        fine.push(0, &[1.0, 1.0], &[1.0]);
        for ridge in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(solve(&fine, ridge, 0.0).is_none(), "ridge {ridge}");
        }
        assert!(solve(&fine, 0.0, 1e-12).is_none(), "one row, two columns");
    }
}
