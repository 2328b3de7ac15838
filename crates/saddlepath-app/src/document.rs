//! The document: everything a user makes and keeps (path, goal, parameters, weights), versioned.
//!
//! A [`Document`] changes only through [`crate::command::Command`]s. It holds no egui types and
//! no derived data: activations, rollouts and costs live in [`crate::derived::Derived`].

use saddlepath::{ModelKind, ModelParams, Preset, Trajectory, Weights};

use crate::error::{AppError, AppResult};

/// The largest document file or link the app reads, in bytes.
pub const MAX_DOCUMENT_BYTES: usize = 2 * 1024 * 1024;

/// The fewest kernels the K slider allows.
pub const MIN_KERNELS: usize = 2;
/// The most kernels the K slider allows (the library takes more). Above about 100 a change takes
/// longer than a frame: the session then works on it across frames and shows its progress.
pub const MAX_KERNELS: usize = 1000;
/// The most integration steps the app allows.
pub const MAX_STEPS: usize = 20_000;
/// The most `K × steps` (each model keeps `K` unit responses of `steps` steps: about 64 MB here).
pub const MAX_KERNEL_STEPS: usize = 2_000_000;
/// The most points a path may have in the app.
pub const MAX_PATH_POINTS: usize = 2_000;
/// The fewest points a drawn stroke is resampled to.
pub const MIN_STROKE_POINTS: usize = 5;
/// The most points a drawn stroke is resampled to.
pub const MAX_STROKE_POINTS: usize = 500;

/// The task-space paths the app works with have two dimensions (x, y).
pub const DIMENSIONS: usize = 2;

/// How the weights are learned from the path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Learner {
    /// The authors' script: one least-squares pass on the desired forcing (`docs/reference.md` §2.7).
    #[default]
    Reference,
    /// Least squares on the rollout itself (`saddlepath::learn::rollout_fit`): fits better.
    RolloutFit,
    /// The script's, with a small ridge term on the DMP's weights
    /// (`saddlepath::learn::ridge_dmp`, `saddlepath::learn::DEFAULT_RIDGE`): well posed at any `K`, and
    /// linear in `K` with local kernels. The SMP learns as in the script.
    Ridge,
}

impl Learner {
    /// A short label for the UI.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Reference => "paper (batch least squares)",
            Self::RolloutFit => "rollout fit (better)",
            Self::Ridge => "paper + ridge on the DMP (any K)",
        }
    }
}

/// Everything the user chooses: the models' parameters (the library's one parameter type, also
/// the command line's: the SMP's timing and the learning grid included) and how the app learns
/// and draws.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// The system (eq. 1), `K`, the DMP's and the SMP's parameters and the seed.
    pub model: ModelParams,
    /// How "Learn" fits the weights.
    pub learner: Learner,
    /// How many evenly spaced points a drawn stroke becomes.
    pub stroke_points: usize,
    /// Re-learn both models whenever the path, the goal or a parameter changes.
    pub relearn: bool,
}

impl Default for Params {
    /// The paper's values with `K = 10`.
    fn default() -> Self {
        Self {
            model: ModelParams::paper(10),
            learner: Learner::Reference,
            stroke_points: 60,
            relearn: true,
        }
    }
}

impl Params {
    /// `K`.
    #[must_use]
    pub fn kernels(&self) -> usize {
        self.model.kernels
    }

    /// `α_y β_y`: a weight `w` moves its handle by `w / (α_y β_y)` from the goal.
    #[must_use]
    pub fn stiffness(&self) -> f64 {
        self.model.stiffness()
    }

    /// Checks the app's own limits (the library checks the rest when it builds the models:
    /// [`ModelParams::models`]).
    ///
    /// # Errors
    /// [`AppError::Invalid`] naming the first value out of the app's range.
    pub fn check_limits(&self) -> AppResult<()> {
        let (k, steps) = (self.model.kernels, self.model.system.steps);
        if !(MIN_KERNELS..=MAX_KERNELS).contains(&k) {
            return Err(AppError::Invalid(format!(
                "K must be between {MIN_KERNELS} and {MAX_KERNELS}, got {k}"
            )));
        }
        if steps > MAX_STEPS {
            return Err(AppError::Invalid(format!(
                "at most {MAX_STEPS} steps (duration / dt), got {steps}"
            )));
        }
        if k.saturating_mul(steps) > MAX_KERNEL_STEPS {
            return Err(AppError::Invalid(format!(
                "K × steps is at most {MAX_KERNEL_STEPS}, got {k} × {steps}"
            )));
        }
        if !(MIN_STROKE_POINTS..=MAX_STROKE_POINTS).contains(&self.stroke_points) {
            return Err(AppError::Invalid(format!(
                "a stroke is resampled to {MIN_STROKE_POINTS} to {MAX_STROKE_POINTS} points, got {}",
                self.stroke_points
            )));
        }
        Ok(())
    }

    /// Checks every value: the app's limits, then the library builds both models (the models are
    /// dropped: callers that keep them call [`ModelParams::models`] themselves). A timing that
    /// needs a design is checked as a request (its dwells' number and values), not designed:
    /// the design is a rebuild's first stage, over frames, and a rebuild whose design fails
    /// refuses the document.
    ///
    /// # Errors
    /// [`AppError::Invalid`] or [`AppError::Model`] naming the first bad value.
    pub fn validate(&self) -> AppResult<()> {
        self.check_limits()?;
        self.model.dmp()?;
        if let (base, Some(request)) = self.model.smp_to_design()? {
            saddlepath::smp::DesignInPieces::start(&base, &request, &self.model.system)?;
        }
        Ok(())
    }
}

/// The number of integration steps of `duration_s` at `dt_s`, rounded; 0 (refused by the
/// checks) for values that give none, `usize::MAX` (refused too) for huge ones.
#[must_use]
pub fn steps_for(duration_s: f64, dt_s: f64) -> usize {
    let steps = (duration_s / dt_s).round();
    if steps.is_finite() && steps >= 0.0 {
        // Saturating float-to-int cast: huge values become usize::MAX.
        steps as usize
    } else {
        0
    }
}

/// Where the path came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathSource {
    /// One of the paper's paths.
    Preset(Preset),
    /// Drawn by hand, or imported.
    Drawn,
}

/// The persisted state: path, goal, parameters and both models' weights. Its file form (and the
/// format version) is [`crate::format`]'s.
#[derive(Debug, Clone, PartialEq)]
pub struct Document {
    /// Where the path came from.
    pub source: PathSource,
    /// The desired path and its goal `g` (2-D).
    pub trajectory: Trajectory,
    /// Parameters of both models.
    pub params: Params,
    /// DMP weights, `2 × K`.
    pub dmp_weights: Weights,
    /// SMP weights, `2 × K`.
    pub smp_weights: Weights,
    /// A pose document's demonstration and hand-placed saddles (`None` for a planar one); the
    /// path above is then its x-y projection.
    pub pose: Option<crate::pose_doc::PoseDoc>,
    /// A second route branching off the path (`None`: one route, as before branches;
    /// [`crate::routes`]).
    pub routes: Option<crate::routes::Branch>,
}

impl Document {
    /// A document for `trajectory` with zero weights (call a learn command to fit them).
    ///
    /// # Errors
    /// When the parameters or the path are refused.
    pub fn unlearned(
        source: PathSource,
        trajectory: Trajectory,
        params: Params,
    ) -> AppResult<Self> {
        let k = params.kernels();
        let doc = Self {
            source,
            dmp_weights: Weights::zeros(trajectory.dimensions(), k)?,
            smp_weights: Weights::zeros(trajectory.dimensions(), k)?,
            trajectory,
            params,
            pose: None,
            routes: None,
        };
        doc.validate()?;
        Ok(doc)
    }

    /// The weights of one model.
    #[must_use]
    pub fn weights(&self, kind: ModelKind) -> &Weights {
        match kind {
            ModelKind::Dmp => &self.dmp_weights,
            ModelKind::Smp => &self.smp_weights,
        }
    }

    /// The weights of one model, for changing.
    pub fn weights_mut(&mut self, kind: ModelKind) -> &mut Weights {
        match kind {
            ModelKind::Dmp => &mut self.dmp_weights,
            ModelKind::Smp => &mut self.smp_weights,
        }
    }

    /// The goal `g` as a point.
    #[must_use]
    pub fn goal(&self) -> [f64; 2] {
        let g = self.trajectory.goal();
        [
            g.first().copied().unwrap_or(0.0),
            g.get(1).copied().unwrap_or(0.0),
        ]
    }

    /// Where kernel `i`'s weight pulls: `p_i = g + w_i / (α_y β_y)`. For an SMP this is where the
    /// system settles while saddle `i` is active (`a_i ≈ 1`, eqs. 1 and 5).
    #[must_use]
    pub fn handle(&self, kind: ModelKind, kernel: usize) -> [f64; 2] {
        let w = self.weights(kind);
        let g = self.goal();
        let s = self.params.stiffness();
        if kernel >= w.kernels() || w.dimensions() < DIMENSIONS {
            return g;
        }
        [g[0] + w.get(0, kernel) / s, g[1] + w.get(1, kernel) / s]
    }

    /// The weight that puts kernel `i`'s handle at `point`: `w_i = (p − g) α_y β_y`.
    #[must_use]
    pub fn weight_for_handle(&self, point: [f64; 2]) -> [f64; 2] {
        let g = self.goal();
        let s = self.params.stiffness();
        [(point[0] - g[0]) * s, (point[1] - g[1]) * s]
    }

    /// Checks the document as a whole: parameters, a 2-D path of bounded size, and weights of the
    /// right shape. The models are built once here; use [`Document::check_shape`] where they are
    /// built anyway.
    ///
    /// # Errors
    /// The first problem found.
    pub fn validate(&self) -> AppResult<()> {
        self.params.validate()?;
        self.check_shape()
    }

    /// [`Document::validate`] without building the models: the app's limits, the path and the
    /// weights' shape.
    ///
    /// # Errors
    /// The first problem found.
    pub fn check_shape(&self) -> AppResult<()> {
        self.params.check_limits()?;
        if self.trajectory.dimensions() != DIMENSIONS {
            return Err(AppError::Invalid(format!(
                "the app works with 2-D paths, this one has {} dimensions",
                self.trajectory.dimensions()
            )));
        }
        if self.trajectory.len() > MAX_PATH_POINTS {
            return Err(AppError::Invalid(format!(
                "a path may have at most {MAX_PATH_POINTS} points, this one has {}",
                self.trajectory.len()
            )));
        }
        if let Some(branch) = &self.routes {
            branch.check(&self.trajectory)?;
        }
        let k = self.params.kernels();
        for kind in [ModelKind::Dmp, ModelKind::Smp] {
            let w = self.weights(kind);
            if w.dimensions() != DIMENSIONS || w.kernels() != k {
                return Err(AppError::Invalid(format!(
                    "the {} weights are {} × {}, expected {DIMENSIONS} × {k} (K)",
                    kind.name().to_uppercase(),
                    w.dimensions(),
                    w.kernels(),
                )));
            }
        }
        Ok(())
    }
}

/// The preset named `name` (`circle`, `heart`, `elongated-heart`, ...).
///
/// # Errors
/// [`AppError::Invalid`] listing the names for an unknown one.
pub fn preset_named(name: &str) -> AppResult<Preset> {
    Preset::ALL
        .into_iter()
        .find(|p| p.name() == name.trim().to_lowercase().replace(['_', ' '], "-"))
        .ok_or_else(|| {
            AppError::Invalid(format!(
                "unknown preset `{name}`: expected convex, concave, circle, heart or elongated-heart"
            ))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle() -> Document {
        Document::unlearned(
            PathSource::Preset(Preset::Circle),
            Preset::Circle.trajectory(),
            Params::default(),
        )
        .expect("valid")
    }

    #[test]
    fn json_round_trip_is_exact() {
        let mut doc = circle();
        doc.smp_weights.set(1, 3, 0.1 + 0.2).expect("in range");
        let text = doc.to_json().expect("serializes");
        assert_eq!(
            Document::from_json(&text).expect("reads back"),
            doc,
            "round trip"
        );
    }

    /// `doc` written as version 2 (the format before the grid): no `grid`, version 2.
    fn as_version_2(doc: &Document) -> serde_json::Value {
        let mut file: serde_json::Value =
            serde_json::from_str(&doc.to_json().expect("serializes")).expect("JSON");
        let object = file.as_object_mut().expect("an object");
        assert!(object.remove("grid").is_some(), "version 3 has a grid");
        object.insert("version".into(), serde_json::json!(2));
        file
    }

    #[test]
    fn a_files_dwell_request_loads_as_the_same_timing_and_is_not_written_back() {
        use saddlepath::{LearningGrid, TimingChoice};
        let text = circle().to_json().expect("serializes");
        assert!(
            !text.contains("\"dwell\""),
            "the app writes its timing, not a request"
        );
        let tenths: Vec<f64> = (1..=10).map(|i| 0.1 * f64::from(i)).collect();
        for (request, timing) in [
            (serde_json::json!("auto"), TimingChoice::FitDuration),
            (
                serde_json::json!({"uniform": 0.7}),
                TimingChoice::PerSaddle(vec![0.7; 10]),
            ),
            (
                serde_json::json!({"per-saddle": tenths.clone()}),
                TimingChoice::PerSaddle(tenths.clone()),
            ),
        ] {
            let mut file = as_version_2(&circle());
            file["smp"]["dwell"] = request;
            let read = Document::from_json(&file.to_string()).expect("loads");
            assert_eq!(read.params.model.smp.timing, timing);
            assert_eq!(
                read.params.model.grid,
                LearningGrid::Steps,
                "version 2 learned a designed timing on the step grid"
            );
        }
    }

    #[test]
    fn version_2_files_load_with_the_grid_they_learned_on() {
        use saddlepath::{LearningGrid, TimingChoice};
        let paper = Document::from_json(&as_version_2(&circle()).to_string()).expect("loads");
        assert_eq!(paper, circle(), "the paper's parameters: the path's points");
        for timing in [
            TimingChoice::FitDuration,
            TimingChoice::PerSaddle(vec![0.9; 10]),
            TimingChoice::Saddles {
                alpha: vec![9.0; 10],
                beta: vec![1.0; 10],
                nu: vec![1.2; 10],
            },
        ] {
            let mut doc = circle();
            doc.params.model.smp.timing = timing.clone();
            let read = Document::from_json(&as_version_2(&doc).to_string()).expect("loads");
            assert_eq!(read.params.model.smp.timing, timing, "{timing:?}");
            assert_eq!(read.params.model.grid, LearningGrid::Steps, "{timing:?}");
        }
        // Version 3 keeps any pair, a uniform dwell included.
        let mut doc = circle();
        doc.params.model.smp.timing = TimingChoice::Uniform(0.9);
        doc.params.model.grid = LearningGrid::Script;
        let text = doc.to_json().expect("serializes");
        assert!(text.contains("\"grid\": \"script\"") && text.contains("\"uniform\": 0.9"));
        assert_eq!(
            Document::from_json(&text).expect("reads"),
            doc,
            "round trip"
        );
        let compact = doc.to_json_compact().expect("a link's JSON");
        assert_eq!(Document::from_json(&compact).expect("reads"), doc, "a link");
        let no_grid = text.replacen("\"grid\": \"script\"", "\"other\": 1", 1);
        assert!(
            Document::from_json(&no_grid).is_err(),
            "version 3 must say its grid"
        );
    }

    #[test]
    fn local_widths_and_the_ridge_learner_round_trip_and_old_files_get_the_papers() {
        let mut doc = circle();
        doc.params.model.dmp.widths = saddlepath::KernelWidths::Local;
        doc.params.learner = Learner::Ridge;
        let text = doc.to_json().expect("serializes");
        assert!(text.contains("\"widths\": \"local\"") && text.contains("\"ridge\""));
        assert_eq!(Document::from_json(&text).expect("reads back"), doc);
        // A version-2 file written before the widths existed has none: the paper's.
        let mut old = as_version_2(&circle());
        let dmp = old
            .pointer_mut("/dmp")
            .and_then(serde_json::Value::as_object_mut)
            .expect("a dmp object");
        assert!(dmp.remove("widths").is_some(), "the file has the field");
        let old = old.to_string();
        let read = Document::from_json(&old).expect("an older version-2 file loads");
        assert_eq!(
            read.params.model.dmp.widths,
            saddlepath::KernelWidths::Paper
        );
    }

    #[test]
    fn other_versions_are_refused() {
        let text = circle().to_json().expect("serializes");
        let newer = text.replacen("\"version\": 4", "\"version\": 5", 1);
        assert!(
            matches!(
                Document::from_json(&newer),
                Err(AppError::Version { found: 5, .. })
            ),
            "newer version"
        );
        let older = text.replacen("\"version\": 4", "\"version\": 1", 1);
        assert!(
            Document::from_json(&older).is_err(),
            "a version-4 body under version 1"
        );
        let none = text.replacen("\"version\": 4,", "", 1);
        assert!(Document::from_json(&none).is_err(), "no version");
    }

    #[test]
    fn corrupt_files_are_refused() {
        assert!(Document::from_json("").is_err(), "empty");
        assert!(
            Document::from_json("{\"version\":4}").is_err(),
            "fields missing"
        );
        assert!(
            Document::from_json(&"x".repeat(MAX_DOCUMENT_BYTES + 1)).is_err(),
            "too large"
        );
        let text = circle().to_json().expect("serializes");
        let k_bad = text.replacen("\"kernels\": 10", "\"kernels\": 5000", 1);
        assert!(Document::from_json(&k_bad).is_err(), "K out of range");
        let nan = text.replacen("\"alpha_y\": 4.0", "\"alpha_y\": -4.0", 1);
        assert!(Document::from_json(&nan).is_err(), "negative alpha_y");
    }

    #[test]
    fn handles_invert_weights() {
        let mut doc = circle();
        let w = doc.weight_for_handle([0.3, -0.2]);
        doc.smp_weights.set(0, 2, w[0]).expect("in range");
        doc.smp_weights.set(1, 2, w[1]).expect("in range");
        let p = doc.handle(ModelKind::Smp, 2);
        assert!(
            (p[0] - 0.3).abs() < 1e-12 && (p[1] + 0.2).abs() < 1e-12,
            "{p:?}"
        );
    }

    #[test]
    fn preset_names_parse() {
        assert_eq!(
            preset_named("elongated-heart").ok(),
            Some(Preset::ElongatedHeart),
            "kebab"
        );
        assert_eq!(preset_named("Circle").ok(), Some(Preset::Circle), "case");
        assert!(preset_named("square").is_err(), "unknown");
    }
}
