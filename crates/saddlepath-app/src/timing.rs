//! The SMP's timing as the app offers it: the library's [`TimingChoice`], kept in the document
//! as is (`params.model.smp.timing`, eqs. 6-7, `docs/reference.md` §6), with the app's rules for
//! when a change of `K`, the duration or the topology resets it to the library's default
//! ([`saddlepath::ModelParams::default_timing`]). Designs are the library's
//! ([`saddlepath::Smp::designed`]); those already done are remembered by the derived state
//! ([`crate::derived::Designs`]).

use saddlepath::{LearningGrid, ModelParams, TimingChoice};

/// True for the two choices that follow `K` and the duration by themselves.
#[must_use]
pub fn is_default_kind(choice: &TimingChoice) -> bool {
    matches!(choice, TimingChoice::Parameters | TimingChoice::FitDuration)
}

/// Whether going from `old` to `new` resets `choice` to the default: a change of `K`
/// (per-saddle values are `K` long), or of the duration or the topology for a default choice.
#[must_use]
pub fn resets(choice: &TimingChoice, old: &ModelParams, new: &ModelParams) -> bool {
    let k_changed = old.kernels != new.kernels;
    let topology_changed = old.smp.topology != new.smp.topology;
    k_changed || ((duration_changed(old, new) || topology_changed) && is_default_kind(choice))
}

/// Whether going from `old` to `new` resets the learning grid to its default: a change of `K`
/// or of the duration, for a grid that was the default.
#[must_use]
pub fn resets_grid(grid: LearningGrid, old: &ModelParams, new: &ModelParams) -> bool {
    grid == old.default_grid() && (old.kernels != new.kernels || duration_changed(old, new))
}

fn duration_changed(old: &ModelParams, new: &ModelParams) -> bool {
    (old.system.duration_secs() - new.system.duration_secs()).abs() > 1e-12
}

/// A short description for the UI.
#[must_use]
pub fn label(choice: &TimingChoice) -> &'static str {
    match choice {
        TimingChoice::Parameters => "uniform α, β, ν",
        TimingChoice::FitDuration => "fitted to the duration",
        TimingChoice::Uniform(_) => "one dwell for every saddle",
        TimingChoice::PerSaddle(_) => "per-saddle dwells",
        TimingChoice::Saddles { .. } => "per-saddle α, β, ν",
    }
}

/// A short description of a learning grid for the UI, and what it is (hover text).
#[must_use]
pub fn grid_label(grid: LearningGrid) -> (&'static str, &'static str) {
    match grid {
        LearningGrid::Script => (
            "the path's points",
            "Both models learn on the path's own points, as the paper's script does (the \
             default at K = 10 over 10 s)",
        ),
        LearningGrid::Steps => (
            "every step",
            "Both models learn on the path resampled at every integration step: a kernel or a \
             saddle that lasts only a few of the path's points is still fitted (the default \
             away from K = 10 over 10 s)",
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_change_of_k_resets_per_saddle_values() {
        let old = ModelParams::paper(10);
        let mut new = old.clone();
        new.kernels = 20;
        let dwells = TimingChoice::PerSaddle(vec![1.0; 10]);
        assert!(resets(&dwells, &old, &new), "per-saddle values are K long");
        let mut longer = old.clone();
        longer.system.steps = 1500;
        assert!(
            !resets(&dwells, &old, &longer),
            "a longer movement keeps typed dwells"
        );
        assert!(
            resets(&TimingChoice::Parameters, &old, &longer),
            "the default follows the duration"
        );
        assert_eq!(
            longer.default_timing(),
            TimingChoice::FitDuration,
            "and becomes the fitted one off the paper's duration"
        );
        let mut nu = old.clone();
        nu.smp.nu = 1.5;
        assert!(!resets(&dwells, &old, &nu), "other changes keep it");
        assert!(!resets(&TimingChoice::Parameters, &old, &nu));
    }

    #[test]
    fn the_grid_follows_k_and_the_duration_unless_chosen() {
        let old = ModelParams::paper(10);
        let mut new = old.clone();
        new.kernels = 20;
        assert!(resets_grid(LearningGrid::Script, &old, &new), "the default");
        assert!(!resets_grid(LearningGrid::Steps, &old, &new), "chosen");
        let mut nu = old.clone();
        nu.smp.nu = 1.5;
        assert!(!resets_grid(LearningGrid::Script, &old, &nu), "not K");
    }
}
