//! The SMP's timing as the user chooses it: the uniform parameters, the saddles fitted to the
//! duration, per-saddle dwells, or per-saddle `α_i, β_i, ν_i` (eqs. 6-7, `docs/reference.md` §6).
//!
//! Designs are the library's ([`saddlepath::Smp::designed`]), found by simulation. They are
//! remembered here, per parameter set, so the document's many validations and a drag's frames
//! never design the same channel twice.

use std::cell::RefCell;

use saddlepath::{DwellRequest, ModelParams, Smp, Topology};

/// The paper's `K`, at which the presets keep the paper's parameters by default.
pub const PAPER_KERNELS: usize = 10;
/// The paper's duration in seconds.
pub const PAPER_DURATION_S: f64 = 10.0;

/// How the SMP's saddles are timed (part of the document).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum TimingChoice {
    /// The uniform `α, β, ν` of the SMP parameters (the paper's: about 1.10 s a saddle).
    #[default]
    Parameters,
    /// The `K` saddles fill the duration: every dwell is `duration / K` ("Fit K saddles").
    FitDuration,
    /// Saddle `i` dwells `dwells_s[i]` seconds (designed).
    Dwells(Vec<f64>),
    /// Per-saddle parameters, as typed.
    Saddles {
        /// `α_i`.
        alpha: Vec<f64>,
        /// `β_i`.
        beta: Vec<f64>,
        /// `ν_i`.
        nu: Vec<f64>,
    },
}

impl TimingChoice {
    /// The default for `model`: the paper's parameters at the paper's `K` and duration on the
    /// paper's chain, else the saddles fitted to the duration (so that every saddle is visited,
    /// and a cycle's period is the duration: it plays continuously, learned as one period).
    /// Where the fitted dwell cannot be designed (`duration / K` too short for the integration
    /// step, from about `K = 110` on 10 s at `dt = 0.01`), the paper's parameters: the change
    /// goes through, and the saddles that are never active are named, instead of refusing `K`.
    #[must_use]
    pub fn default_for(model: &ModelParams) -> Self {
        let tentative = Self::tentative_default(model);
        if tentative == Self::FitDuration && smp(model, &tentative).is_err() {
            Self::Parameters
        } else {
            tentative
        }
    }

    /// [`TimingChoice::default_for`] before the design is known (nothing is simulated): the
    /// paper's parameters at the paper's `K` and duration on the paper's chain, else the saddles
    /// fitted to the duration, which fall back to the paper's parameters if they cannot be
    /// designed (a [`crate::rebuild::Rebuild`] finds out, in pieces).
    #[must_use]
    pub fn tentative_default(model: &ModelParams) -> Self {
        let paper_time = (model.system.duration_secs() - PAPER_DURATION_S).abs() < 1e-9;
        let papers =
            model.kernels == PAPER_KERNELS && paper_time && model.smp.topology == Topology::Chain;
        if papers {
            Self::Parameters
        } else {
            Self::FitDuration
        }
    }

    /// The choice that asks what the library's dwell `request` asks, for `K` saddles: `auto`
    /// fits them to the duration, a uniform dwell is that dwell for each.
    #[must_use]
    pub fn from_request(request: &DwellRequest, kernels: usize) -> Self {
        match request {
            DwellRequest::Auto => Self::FitDuration,
            DwellRequest::Uniform(seconds) => Self::Dwells(vec![*seconds; kernels]),
            DwellRequest::PerSaddle(list) => Self::Dwells(list.clone()),
        }
    }

    /// True for the two choices that follow `K` and the duration by themselves.
    #[must_use]
    pub fn is_default_kind(&self) -> bool {
        matches!(self, Self::Parameters | Self::FitDuration)
    }

    /// Whether going from `old` to `new` resets this choice to the default: a change of `K`
    /// (per-saddle values are `K` long), or of the duration or the topology for a default
    /// choice.
    #[must_use]
    pub fn resets(&self, old: &ModelParams, new: &ModelParams) -> bool {
        let k_changed = old.kernels != new.kernels;
        let duration_changed =
            (old.system.duration_secs() - new.system.duration_secs()).abs() > 1e-12;
        let topology_changed = old.smp.topology != new.smp.topology;
        k_changed || ((duration_changed || topology_changed) && self.is_default_kind())
    }

    /// A short description for the UI.
    #[must_use]
    pub fn label(&self) -> &'static str {
        match self {
            Self::Parameters => "uniform α, β, ν",
            Self::FitDuration => "fitted to the duration",
            Self::Dwells(_) => "per-saddle dwells",
            Self::Saddles { .. } => "per-saddle α, β, ν",
        }
    }
}

/// How many designs are remembered.
const CACHE_SIZE: usize = 6;

type CacheEntry = ((ModelParams, TimingChoice), saddlepath::Result<Smp>);

thread_local! {
    static DESIGNS: RefCell<Vec<CacheEntry>> = const { RefCell::new(Vec::new()) };
    static DESIGNS_RUN: core::cell::Cell<u64> = const { core::cell::Cell::new(0) };
}

/// How many designs this thread has computed (not found in the cache): for tests.
#[must_use]
pub fn designs_run() -> u64 {
    DESIGNS_RUN.with(core::cell::Cell::get)
}

/// The SMP `model` describes with `choice` applied.
///
/// # Errors
/// When the library refuses the parameters, or a design cannot reach its dwells (the library's
/// error names the saddle).
pub fn smp(model: &ModelParams, choice: &TimingChoice) -> saddlepath::Result<Smp> {
    match plan(model, choice)? {
        Plan::Ready(smp) => smp,
        Plan::Design(base, request) => {
            let designed = base.designed(&request, &model.system);
            remember(model, choice, designed.clone());
            designed
        }
    }
}

/// How to get the SMP of a timing choice: at once (no design needed, or one remembered), or by
/// a design.
#[derive(Debug, Clone)]
pub enum Plan {
    /// The SMP, or the design's error, known now.
    Ready(saddlepath::Result<Smp>),
    /// The untimed SMP and the request to design it for (then [`remember`] the result).
    Design(Smp, DwellRequest),
}

/// [`smp`] without designing: what needs a design that is not remembered is a
/// [`Plan::Design`].
///
/// # Errors
/// When the library refuses the parameters.
pub fn plan(model: &ModelParams, choice: &TimingChoice) -> saddlepath::Result<Plan> {
    let base = model.smp()?;
    let request = match choice {
        TimingChoice::Parameters => return Ok(Plan::Ready(Ok(base))),
        TimingChoice::Saddles { alpha, beta, nu } => {
            let mut smp = base;
            smp.alpha.clone_from(alpha);
            smp.beta.clone_from(beta);
            smp.nu.clone_from(nu);
            return Ok(Plan::Ready(smp.validate().map(|()| smp)));
        }
        TimingChoice::FitDuration => DwellRequest::Auto,
        TimingChoice::Dwells(dwells) => DwellRequest::PerSaddle(dwells.clone()),
    };
    let key = cache_key(model, choice);
    Ok(
        match DESIGNS.with(|c| {
            c.borrow()
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, v)| v.clone())
        }) {
            Some(hit) => Plan::Ready(hit),
            None => Plan::Design(base, request),
        },
    )
}

/// Remembers the design of `choice` for `model` (a [`Plan::Design`]'s result).
pub fn remember(model: &ModelParams, choice: &TimingChoice, designed: saddlepath::Result<Smp>) {
    DESIGNS_RUN.with(|n| n.set(n.get() + 1));
    let key = cache_key(model, choice);
    DESIGNS.with(|c| {
        let mut c = c.borrow_mut();
        c.retain(|(k, _)| *k != key);
        if c.len() >= CACHE_SIZE {
            drop(c.remove(0));
        }
        c.push((key, designed));
    });
}

/// Only the SMP's parameters and the time grid (`dt`, steps) shape a design: a change of the
/// DMP's or the transformation system's (`α_y`, `β_y`, `τ`) finds it in the cache.
fn cache_key(model: &ModelParams, choice: &TimingChoice) -> (ModelParams, TimingChoice) {
    let mut smp_side = model.clone();
    smp_side.dmp = saddlepath::DmpParams::default();
    let grid = saddlepath::TransformationSystem::default();
    smp_side.system.alpha_y = grid.alpha_y;
    smp_side.system.beta_y = grid.beta_y;
    smp_side.system.tau = grid.tau;
    (smp_side, choice.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn where_the_fitted_dwell_is_too_short_the_default_is_the_papers() {
        let mut model = ModelParams::paper(200);
        assert!(
            smp(&model, &TimingChoice::FitDuration).is_err(),
            "0.05 s at dt = 0.01"
        );
        assert_eq!(TimingChoice::default_for(&model), TimingChoice::Parameters);
        model.system.steps = 4000; // 40 s: 0.2 s a saddle
        assert_eq!(TimingChoice::default_for(&model), TimingChoice::FitDuration);
    }

    #[test]
    fn a_change_that_does_not_touch_the_smp_reuses_its_design() {
        let mut model = ModelParams::paper(12);
        let first = smp(&model, &TimingChoice::FitDuration).expect("designed");
        let before = designs_run();
        model.dmp.alpha_x = 0.9;
        model.dmp.widths = saddlepath::KernelWidths::Local;
        model.system.alpha_y = 6.0;
        model.system.beta_y = 1.5;
        assert_eq!(smp(&model, &TimingChoice::FitDuration), Ok(first));
        assert_eq!(designs_run(), before, "found in the cache");
        model.smp.nu = 1.3;
        smp(&model, &TimingChoice::FitDuration).expect("designed");
        assert_eq!(designs_run(), before + 1, "an SMP change designs again");
    }

    #[test]
    fn the_default_is_the_papers_only_at_the_papers_k_and_duration() {
        let paper = ModelParams::paper(10);
        assert_eq!(TimingChoice::default_for(&paper), TimingChoice::Parameters);
        let mut m = paper.clone();
        m.kernels = 11;
        assert_eq!(TimingChoice::default_for(&m), TimingChoice::FitDuration);
        let mut m = paper.clone();
        m.system.steps = 1200;
        assert_eq!(TimingChoice::default_for(&m), TimingChoice::FitDuration);
        let mut m = paper.clone();
        m.smp.topology = Topology::Cycle;
        assert_eq!(
            TimingChoice::default_for(&m),
            TimingChoice::FitDuration,
            "a cycle's period is the duration"
        );
    }

    #[test]
    fn a_change_of_k_resets_per_saddle_values() {
        let old = ModelParams::paper(10);
        let mut new = old.clone();
        new.kernels = 20;
        let dwells = TimingChoice::Dwells(vec![1.0; 10]);
        assert!(dwells.resets(&old, &new), "per-saddle values are K long");
        let mut longer = old.clone();
        longer.system.steps = 1500;
        assert!(
            !dwells.resets(&old, &longer),
            "a longer movement keeps typed dwells"
        );
        assert!(
            TimingChoice::Parameters.resets(&old, &longer),
            "the default follows the duration"
        );
        assert_eq!(
            TimingChoice::tentative_default(&longer),
            TimingChoice::FitDuration,
            "and becomes the fitted one off the paper's duration"
        );
        let mut nu = old.clone();
        nu.smp.nu = 1.5;
        assert!(!dwells.resets(&old, &nu), "other changes keep it");
        assert!(!TimingChoice::Parameters.resets(&old, &nu));
    }

    #[test]
    fn fitted_saddles_fill_the_duration_and_designs_are_remembered() {
        let model = ModelParams::paper(20);
        let smp = smp(&model, &TimingChoice::FitDuration).expect("designs");
        let timing = smp.timing(&model.system, model.seed).expect("runs");
        assert_eq!(timing.never_active().count(), 0, "every saddle is visited");
        let again = super::smp(&model, &TimingChoice::FitDuration).expect("cached");
        assert_eq!(again, smp, "the same design");
        let paper = super::smp(&ModelParams::paper(10), &TimingChoice::Parameters).expect("paper");
        assert_eq!(
            paper,
            Smp::paper(10).expect("paper"),
            "the paper's SMP unchanged"
        );
    }

    #[test]
    fn the_timing_is_saved_and_files_without_it_mean_the_parameters() {
        let mut doc = crate::session::default_document().expect("default");
        doc.params.timing = TimingChoice::Dwells(vec![0.1 + 0.2; 10]);
        let json = doc.to_json().expect("json");
        let back = crate::document::Document::from_json(&json).expect("reads");
        assert_eq!(back.params.timing, doc.params.timing, "round trip, exact");
        let value: serde_json::Value = serde_json::from_str(&json).expect("json");
        let mut older = value.clone();
        older.as_object_mut().expect("object").remove("timing");
        let older = crate::document::Document::from_json(&older.to_string()).expect("reads");
        assert_eq!(
            older.params.timing,
            TimingChoice::Parameters,
            "no timing: the parameters"
        );
    }

    #[test]
    fn bad_per_saddle_values_are_refused() {
        let model = ModelParams::paper(3);
        let choice = TimingChoice::Saddles {
            alpha: vec![10.0, -1.0, 10.0],
            beta: vec![1.0; 3],
            nu: vec![1.2; 3],
        };
        assert!(smp(&model, &choice).is_err(), "negative α");
        assert!(
            smp(&model, &TimingChoice::Dwells(vec![1.0; 2])).is_err(),
            "two dwells for three saddles"
        );
    }
}
