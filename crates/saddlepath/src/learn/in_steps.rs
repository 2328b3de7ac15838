//! The DMP's batch learning ([`super::reference_dmp`], [`super::ridge_dmp`]) in pieces of
//! bounded work, for a caller that must keep its thread responsive: the app computes in the
//! browser's one thread and draws a frame between pieces. Both functions are this run to its
//! end, so the pieces give their results bit for bit.

use alloc::boxed::Box;

use super::{
    BANDED_FROM_KERNELS, Learned, NOT_FINITE, column_norms, dmp_band, dmp_problem, ensure_usable,
    learned, rank_tolerance,
};
use crate::dmp::Dmp;
use crate::error::{Error, Result};
use crate::kernels::least_squares;
use crate::system::TransformationSystem;
use crate::trajectory::Trajectory;

/// A DMP learning in progress: the learning problem is built in the first piece
/// ([`DmpLearning::advance`]), then solved a piece at a time (the pivoted QR's catch-up a block
/// of columns at a time: `O(L r · 128)` for rank `r`), so no piece holds the thread for long
/// whatever `K` is (at the paper's widths and `K = 1000`, the whole learning is about 300
/// million floating-point operations).
///
/// ```
/// use saddlepath::learn::{DmpLearning, reference_dmp};
/// use saddlepath::{Dmp, Preset, TransformationSystem};
///
/// let system = TransformationSystem::default();
/// let dmp = Dmp::paper(10).unwrap();
/// let path = Preset::Circle.trajectory();
/// let mut learning = DmpLearning::reference(&system, &dmp, &path).unwrap();
/// while !learning.advance() {
///     // draw a frame, handle input...
/// }
/// assert_eq!(learning.finish().unwrap(), reference_dmp(&system, &dmp, &path).unwrap());
/// ```
#[derive(Debug, Clone)]
pub struct DmpLearning {
    kernels: usize,
    dimensions: usize,
    state: State,
}

#[derive(Clone)]
enum State {
    Start {
        system: TransformationSystem,
        dmp: Dmp,
        trajectory: Trajectory,
        ridge: Option<f64>,
    },
    Solving(Box<least_squares::Solving>),
    Done(Result<Learned>),
}

impl core::fmt::Debug for State {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Start { .. } => "Start",
            Self::Solving(_) => "Solving",
            Self::Done(_) => "Done",
        })
    }
}

impl DmpLearning {
    /// [`super::reference_dmp`] of `dmp` on `trajectory`, not started.
    ///
    /// # Errors
    /// The validation errors of [`super::reference_dmp`].
    pub fn reference(
        system: &TransformationSystem,
        dmp: &Dmp,
        trajectory: &Trajectory,
    ) -> Result<Self> {
        Self::new(system, dmp, trajectory, None)
    }

    /// [`super::ridge_dmp`] of `dmp` on `trajectory` with the relative ridge `ridge`, not started.
    ///
    /// # Errors
    /// The validation errors of [`super::ridge_dmp`], a bad `ridge` included.
    pub fn ridge(
        system: &TransformationSystem,
        dmp: &Dmp,
        trajectory: &Trajectory,
        ridge: f64,
    ) -> Result<Self> {
        if !(ridge.is_finite() && ridge >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "ridge",
                reason: "must be finite and at least zero",
            });
        }
        Self::new(system, dmp, trajectory, Some(ridge))
    }

    fn new(
        system: &TransformationSystem,
        dmp: &Dmp,
        trajectory: &Trajectory,
        ridge: Option<f64>,
    ) -> Result<Self> {
        dmp.validate()?;
        system.validate()?;
        Ok(Self {
            kernels: dmp.kernels(),
            dimensions: trajectory.dimensions(),
            state: State::Start {
                system: *system,
                dmp: dmp.clone(),
                trajectory: trajectory.clone(),
                ridge,
            },
        })
    }

    /// Runs the next piece; `true` once the learning is done (then [`DmpLearning::finish`]
    /// returns at once).
    pub fn advance(&mut self) -> bool {
        let state = core::mem::replace(&mut self.state, State::Done(Err(NOT_FINITE)));
        self.state = match state {
            State::Start {
                system,
                dmp,
                trajectory,
                ridge,
            } => self.start(&system, &dmp, &trajectory, ridge),
            State::Solving(mut solving) => {
                if solving.advance() {
                    let solved = solving.finish().ok_or(NOT_FINITE);
                    State::Done(solved.and_then(|s| learned(s, self.kernels, self.dimensions)))
                } else {
                    State::Solving(solving)
                }
            }
            done @ State::Done(_) => done,
        };
        matches!(self.state, State::Done(_))
    }

    /// The fraction done, in `[0, 1]` (the problem's build counts as a tenth).
    #[must_use]
    pub fn progress(&self) -> f32 {
        match &self.state {
            State::Start { .. } => 0.0,
            State::Solving(solving) => 0.1 + 0.9 * solving.progress(),
            State::Done(_) => 1.0,
        }
    }

    /// The learned weights (running what is left first).
    ///
    /// # Errors
    /// As [`super::reference_dmp`] or [`super::ridge_dmp`].
    pub fn finish(mut self) -> Result<Learned> {
        while !self.advance() {}
        match self.state {
            State::Done(result) => result,
            _ => Err(NOT_FINITE),
        }
    }

    /// The first piece: the problem, banded where that pays (then solved at once: the banded
    /// solver is linear in `K`), else dense and handed to the staged solver.
    fn start(
        &self,
        system: &TransformationSystem,
        dmp: &Dmp,
        trajectory: &Trajectory,
        ridge: Option<f64>,
    ) -> State {
        let (k, dims) = (self.kernels, self.dimensions);
        let band = match ridge {
            None if dmp.kernels() <= BANDED_FROM_KERNELS => None,
            _ => dmp_band(system, dmp, trajectory),
        };
        if let Some(band) = band {
            match ridge {
                None => {
                    let tolerance = rank_tolerance(band.rows(), band.cols);
                    // Not clearly of full rank: the dense minimum-norm solver decides.
                    if let Some(solved) = least_squares::banded::solve(&band, 0.0, tolerance) {
                        return State::Done(learned(solved, k, dims));
                    }
                }
                Some(ridge) => {
                    let result = ensure_usable(&band.values, &band.b).and_then(|()| {
                        let largest = column_norms(&band).into_iter().fold(0.0, f64::max);
                        let lambda = (ridge * largest) * (ridge * largest);
                        let tolerance = rank_tolerance(band.rows(), band.cols);
                        let solved = least_squares::banded::solve(&band, lambda, tolerance)
                            .ok_or(NOT_FINITE)?;
                        learned(solved, k, dims)
                    });
                    return State::Done(result);
                }
            }
        }
        let dense = dmp_problem(system, dmp, trajectory).and_then(|(a, b)| {
            ensure_usable(a.as_slice(), b.as_slice())?;
            let rows = a.nrows();
            // The ridge is relative to the largest column (the paper's DMP at large K has rank
            // about 87, and the ridge applies to the pivoted QR's leading part: `docs/reference.md`
            // §7.1 and §7.3).
            let lambda = ridge.map(|ridge| {
                let largest = (0..k).map(|i| a.column(i).norm()).fold(0.0, f64::max);
                (ridge * largest) * (ridge * largest)
            });
            Ok(Box::new(least_squares::Solving::new(
                a.data.into(),
                b.data.into(),
                rows,
                k,
                rank_tolerance(rows, k),
                lambda,
            )))
        });
        match dense {
            Ok(solving) => State::Solving(solving),
            Err(error) => State::Done(Err(error)),
        }
    }
}
