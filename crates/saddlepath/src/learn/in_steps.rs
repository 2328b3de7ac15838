//! Batch learning ([`super::reference_dmp`], [`super::ridge_dmp`], the SMP's
//! [`super::reference_smp_run`]) in pieces of bounded work, for a caller that must keep its
//! thread responsive: the app computes in the browser's one thread and draws a frame between
//! pieces. The functions are this run to its end (or give the same bits), so the pieces give
//! their results bit for bit.

use alloc::boxed::Box;

use saddlepath_linalg::least_squares;

use super::refit::{Design, Factored, Factors, Learner};
use super::{
    BANDED_FROM_KERNELS, Learned, NOT_FINITE, SmpProblemInPieces, column_norms, dmp_band,
    dmp_design, dmp_targets, ensure_usable, learned, rank_tolerance,
};
use crate::dmp::Dmp;
use crate::error::{Error, Result};
use crate::noise::{Stream, seeded};
use crate::smp::Smp;
use crate::system::TransformationSystem;
use crate::trajectory::Trajectory;
use crate::work::Resumable;

/// A batch learning in progress: the learning problem is built in the first piece
/// ([`LearningInPieces::advance`]; for the SMP, with its learning channel's run), then solved a
/// piece at a time (the pivoted QR a bounded number of reflections' work at a time, its
/// catch-up a block of columns at a time), so no piece holds the thread for long whatever `K`
/// and the number of samples are (at the paper's widths and `K = 1000`, the DMP's whole
/// learning is about 300 million floating-point operations; on a long duration's step grid,
/// 20 000 samples at `K = 100`, either model's is about 400 million).
///
/// ```
/// use saddlepath::learn::{LearningInPieces, reference_dmp};
/// use saddlepath::{Dmp, Preset, Resumable, TransformationSystem};
///
/// let system = TransformationSystem::default();
/// let dmp = Dmp::paper(10).unwrap();
/// let path = Preset::Circle.trajectory();
/// let mut learning = LearningInPieces::dmp_reference(&system, &dmp, &path).unwrap();
/// while !learning.advance() {
///     // draw a frame, handle input...
/// }
/// assert_eq!(learning.finish().unwrap(), reference_dmp(&system, &dmp, &path).unwrap());
/// ```
#[derive(Debug, Clone)]
pub struct LearningInPieces {
    kernels: usize,
    dimensions: usize,
    /// What the problem's design matrix is a function of.
    design: Design,
    state: State,
    /// Whether the learning ran on earlier factors ([`LearningInPieces::reused`]).
    reused: bool,
}

#[derive(Clone)]
enum State {
    /// Not started: the learner and the system are the [`Design`]'s.
    Start {
        trajectory: Trajectory,
    },
    /// The design matrix factored before ([`LearningInPieces::reusing`]): one piece.
    Refit {
        trajectory: Trajectory,
        factored: Factored,
    },
    /// The SMP's problem, filled as its learning channel runs.
    SmpProblemInPieces(Box<SmpProblemInPieces>),
    Solving {
        solving: Box<least_squares::SolveInPieces>,
        /// Whether a factored solve is kept ([`LearningInPieces::finish_factored`]): not after a
        /// banded try, whose outcome may depend on the targets.
        keep: bool,
        /// The DMP's `Σ_i ψ_i` at each sample, for its targets.
        sums: Option<alloc::vec::Vec<f64>>,
    },
    Done(Result<Learned>, Option<Factored>),
}

impl core::fmt::Debug for State {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Start { .. } => "Start",
            Self::Refit { .. } => "Refit",
            Self::SmpProblemInPieces(_) => "SmpProblemInPieces",
            Self::Solving { .. } => "Solving",
            Self::Done(..) => "Done",
        })
    }
}

impl LearningInPieces {
    /// [`super::reference_dmp`] of `dmp` on `trajectory`, not started.
    ///
    /// # Errors
    /// The validation errors of [`super::reference_dmp`].
    pub fn dmp_reference(
        system: &TransformationSystem,
        dmp: &Dmp,
        trajectory: &Trajectory,
    ) -> Result<Self> {
        Self::dmp(system, dmp, trajectory, None)
    }

    /// [`super::ridge_dmp`] of `dmp` on `trajectory` with the relative ridge `ridge`, not started.
    ///
    /// # Errors
    /// The validation errors of [`super::ridge_dmp`], a bad `ridge` included.
    pub fn dmp_ridge(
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
        Self::dmp(system, dmp, trajectory, Some(ridge))
    }

    /// The SMP's script learning of `smp` on `trajectory` with the learning channel's noise
    /// drawn from `seed` ([`crate::model::Model::learn_reference`], that is [`super::reference_smp_run`]
    /// with `seeded(seed, Stream::LearningNoise)`), not started.
    ///
    /// # Errors
    /// The validation errors of [`super::reference_smp_run`].
    pub fn smp_reference(
        system: &TransformationSystem,
        smp: &Smp,
        trajectory: &Trajectory,
        seed: u64,
    ) -> Result<Self> {
        smp.validate()?;
        Self::new(
            system,
            smp.kernels(),
            trajectory,
            Learner::Smp {
                smp: smp.clone(),
                seed,
            },
        )
    }

    fn dmp(
        system: &TransformationSystem,
        dmp: &Dmp,
        trajectory: &Trajectory,
        ridge: Option<f64>,
    ) -> Result<Self> {
        dmp.validate()?;
        Self::new(
            system,
            dmp.kernels(),
            trajectory,
            Learner::Dmp {
                dmp: dmp.clone(),
                ridge,
            },
        )
    }

    fn new(
        system: &TransformationSystem,
        kernels: usize,
        trajectory: &Trajectory,
        learner: Learner,
    ) -> Result<Self> {
        system.validate()?;
        Ok(Self {
            kernels,
            dimensions: trajectory.dimensions(),
            design: Design {
                learner,
                system: *system,
                samples: trajectory.len(),
            },
            state: State::Start {
                trajectory: trajectory.clone(),
            },
            reused: false,
        })
    }

    /// This learning, solved on `earlier`'s factors when they are of this problem's design
    /// matrix (the same model, samples, `τ`, `dt`, steps and, for the SMP, seed: see
    /// [`Factored`]), in one piece of `O(L r D + L K D)`; otherwise, or once started, as it was.
    /// Either way the same result, bit for bit.
    #[must_use]
    pub fn reusing(mut self, earlier: &Factored) -> Self {
        if let State::Start { trajectory } = &self.state
            && earlier.fits(&self.design)
        {
            self.state = State::Refit {
                trajectory: trajectory.clone(),
                factored: earlier.clone(),
            };
        }
        self
    }

    /// Whether the learning was done on the factors given to [`LearningInPieces::reusing`]
    /// (without a factorisation): `false` while it runs, and where those factors were not of
    /// this problem or learning from scratch had to decide.
    #[must_use]
    pub fn reused(&self) -> bool {
        self.reused
    }

    /// [`LearningInPieces::finish`] with the factors of the design matrix, for a later learning
    /// of the same problem with other targets ([`LearningInPieces::reusing`]); `None` where the
    /// solver keeps none (see [`Factored`]).
    ///
    /// # Errors
    /// As [`LearningInPieces::finish`].
    pub fn finish_factored(mut self) -> Result<(Learned, Option<Factored>)> {
        while !self.advance() {}
        match self.state {
            State::Done(result, factored) => result.map(|learned| (learned, factored)),
            _ => Err(NOT_FINITE),
        }
    }

    /// The SMP's first piece: the problem's start, its learning channel seeded.
    fn start_smp(
        &self,
        system: &TransformationSystem,
        smp: &Smp,
        trajectory: &Trajectory,
        seed: u64,
    ) -> State {
        let rng = &mut seeded(seed, Stream::LearningNoise);
        match SmpProblemInPieces::start(system, smp, trajectory, rng) {
            Ok(problem) => State::SmpProblemInPieces(Box::new(problem)),
            Err(error) => State::Done(Err(error), None),
        }
    }

    /// The SMP's channel's next steps; once it has run, the problem handed to the staged solver.
    fn continue_smp(&self, mut problem: Box<SmpProblemInPieces>) -> State {
        match problem.advance() {
            Ok(false) => return State::SmpProblemInPieces(problem),
            Ok(true) => {}
            Err(error) => return State::Done(Err(error), None),
        }
        let (e, b) = problem.finish();
        if let Err(error) = ensure_usable(e.as_slice(), b.as_slice()) {
            return State::Done(Err(error), None);
        }
        State::Solving {
            solving: staged_solve(e, b, None),
            keep: true,
            sums: None,
        }
    }

    /// The DMP's first piece: the problem, banded where that pays (then solved at once: the
    /// banded solver is linear in `K`), else dense and handed to the staged solver.
    fn start_dmp(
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
        let tried_band = band.is_some();
        if let Some((band, sums)) = band {
            let tolerance = rank_tolerance(band.rows(), band.cols);
            let factored = |factors| {
                let factors = Factors::Banded {
                    factors: Box::new(factors),
                    sums,
                };
                Factored::new(self.design.clone(), factors, k)
            };
            match ridge {
                None => {
                    // Not clearly of full rank: the dense minimum-norm solver decides.
                    if let Some(factors) = least_squares::banded::factor(band, 0.0, tolerance)
                        && let Some(solved) = factors.solve_own()
                    {
                        return match learned(solved, k, dims) {
                            Ok(learned) => State::Done(Ok(learned), Some(factored(factors))),
                            Err(error) => State::Done(Err(error), None),
                        };
                    }
                }
                Some(ridge) => {
                    let result = ensure_usable(&band.values, &band.b).and_then(|()| {
                        let largest = column_norms(&band).into_iter().fold(0.0, f64::max);
                        let lambda = (ridge * largest) * (ridge * largest);
                        let factors = least_squares::banded::factor(band, lambda, tolerance)
                            .ok_or(NOT_FINITE)?;
                        let solved = factors.solve_own().ok_or(NOT_FINITE)?;
                        Ok((learned(solved, k, dims)?, factors))
                    });
                    return match result {
                        Ok((learned, factors)) => State::Done(Ok(learned), Some(factored(factors))),
                        Err(error) => State::Done(Err(error), None),
                    };
                }
            }
        }
        let dense = dmp_design(system, dmp, trajectory).and_then(|(a, sums)| {
            let b = dmp_targets(system, trajectory, &sums);
            ensure_usable(a.as_slice(), b.as_slice())?;
            // The ridge is relative to the largest column (the paper's DMP at large K has rank
            // about 87, and the ridge applies to the pivoted QR's leading part: `docs/reference.md`
            // §7.1 and §7.3).
            let lambda = ridge.map(|ridge| {
                let largest = (0..k).map(|i| a.column(i).norm()).fold(0.0, f64::max);
                (ridge * largest) * (ridge * largest)
            });
            Ok(State::Solving {
                solving: staged_solve(a, b, lambda),
                keep: !tried_band,
                sums: Some(sums),
            })
        });
        dense.unwrap_or_else(|error| State::Done(Err(error), None))
    }
}

impl Resumable for LearningInPieces {
    type Output = Learned;
    type Error = Error;

    /// Runs the next piece; `true` once the learning is done (then [`LearningInPieces::finish`]
    /// returns at once).
    fn advance(&mut self) -> bool {
        let state = core::mem::replace(&mut self.state, State::Done(Err(NOT_FINITE), None));
        self.state = match state {
            State::Start { trajectory } => {
                let system = &self.design.system;
                match &self.design.learner {
                    Learner::Dmp { dmp, ridge } => self.start_dmp(system, dmp, &trajectory, *ridge),
                    Learner::Smp { smp, seed } => self.start_smp(system, smp, &trajectory, *seed),
                }
            }
            State::Refit {
                trajectory,
                factored,
            } => match factored.learn(&self.design.system, &trajectory) {
                Some(Ok(learned)) => {
                    self.reused = true;
                    State::Done(Ok(learned), Some(factored))
                }
                Some(Err(error)) => State::Done(Err(error), None),
                // Not on these factors after all: from scratch, in pieces.
                None => State::Start { trajectory },
            },
            State::SmpProblemInPieces(problem) => self.continue_smp(problem),
            State::Solving {
                mut solving,
                keep,
                sums,
            } => {
                if solving.advance() {
                    let (solved, factors) = solving.finish_factored();
                    match solved
                        .ok_or(NOT_FINITE)
                        .and_then(|s| learned(s, self.kernels, self.dimensions))
                    {
                        Ok(learned) => {
                            let factored = factors.filter(|_| keep).map(|factors| {
                                let factors = Factors::Dense { factors, sums };
                                Factored::new(self.design.clone(), factors, self.kernels)
                            });
                            State::Done(Ok(learned), factored)
                        }
                        Err(error) => State::Done(Err(error), None),
                    }
                } else {
                    State::Solving {
                        solving,
                        keep,
                        sums,
                    }
                }
            }
            done @ State::Done(..) => done,
        };
        matches!(self.state, State::Done(..))
    }

    /// The fraction done, in `[0, 1]` (the problem's build counts as a tenth).
    fn progress(&self) -> f32 {
        match &self.state {
            State::Start { .. } | State::Refit { .. } => 0.0,
            State::SmpProblemInPieces(problem) => 0.1 * problem.progress(),
            State::Solving { solving, .. } => 0.1 + 0.9 * solving.progress(),
            State::Done(..) => 1.0,
        }
    }

    /// The learned weights (running what is left first).
    ///
    /// # Errors
    /// As [`super::reference_dmp`], [`super::ridge_dmp`] or [`super::reference_smp_run`].
    fn finish(self) -> Result<Learned> {
        self.finish_factored().map(|(learned, _)| learned)
    }
}

/// The staged solve of a learning problem `(A, B)` with the learners' rank tolerance.
fn staged_solve(
    a: nalgebra::DMatrix<f64>,
    b: nalgebra::DMatrix<f64>,
    ridge: Option<f64>,
) -> Box<least_squares::SolveInPieces> {
    let (rows, k) = a.shape();
    Box::new(least_squares::SolveInPieces::new(
        a.data.into(),
        b.data.into(),
        rows,
        k,
        rank_tolerance(rows, k),
        ridge,
    ))
}
