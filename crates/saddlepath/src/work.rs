//! Resumable work: a computation split into pieces of bounded size, for a caller that must keep
//! its thread responsive (the web app draws a frame between pieces).
//!
//! Every such computation has one shape: it is *started* by a constructor of its own (which
//! checks its inputs), [`Resumable::advance`] runs its next piece, [`Resumable::progress`] says
//! how far it is, and [`Resumable::finish`] runs what is left and returns the result. A piece is
//! bounded by the type's own measure of work (saddle-steps, updated matrix entries, kernel-steps),
//! documented on the type; the caller's budget is how many pieces it runs before it yields. The
//! one-go functions of the library are the same work advanced to the end, so both give the same
//! bits.
//!
//! An error found in a piece ends the work: `advance` then returns `true` and `finish` returns
//! the error.

/// A computation in pieces of bounded work (see the module documentation).
pub trait Resumable: Sized {
    /// What the finished work gives.
    type Output;

    /// What it fails with (the library's [`crate::Error`] for the library's work).
    type Error;

    /// Runs the next piece; `true` once nothing is left (then [`Resumable::finish`] returns at
    /// once).
    fn advance(&mut self) -> bool;

    /// The fraction done, in `[0, 1]`.
    fn progress(&self) -> f32;

    /// The result, running what is left first.
    ///
    /// # Errors
    /// The work's own: whatever its one-go function returns.
    fn finish(self) -> Result<Self::Output, Self::Error>;
}
