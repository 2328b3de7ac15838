//! The document file format: plain serde types of the app's own, converted to and from the
//! library's types at the boundary ([`to_json`], [`from_json`]), so renaming a library field
//! never changes what a saved file or a link means.
//!
//! Version 4 is what the app writes: version 3 and, for a pose document, its demonstration and
//! hand-placed saddles (`"pose"`: times, poses as `[x, y, z, qw, qx, qy, qz]`, the goal and the
//! saddles' keyframes), and an optional second route (`"routes"`:
//! `{"branch": {"at": i, "points": [[x, y], …]}}`, absent for one route). Version 3 is still
//! read (as version 4 without poses or a branch): version 2 and the learning grid (`"grid"`), with one dwell
//! for every saddle as a timing of its own. Version 2 is still read: it had no grid, and both
//! models learned on the path's points with the paper's parameters and on the step grid with a
//! designed timing, so its files load with that grid. Version 1 (the library's serde form of
//! the first app's document) is read too, and converted on the way in. A field added to
//! version 2 later takes a serde default, so version 2 files written before it keep loading.
//! Links hold the same JSON, compact, so old links keep opening as well.

use saddlepath::{
    Clamp, DmpParams, DwellRequest, KernelSpacing, KernelWidths, LearningGrid, ModelParams,
    SmpParams, TimingChoice, Topology, Trajectory, TransformationSystem, Weights,
};
use serde::{Deserialize, Serialize};

use crate::document::{Document, Learner, MAX_DOCUMENT_BYTES, Params, PathSource, preset_named};
use crate::error::{AppError, AppResult};

/// The format version this app writes.
pub const DOCUMENT_VERSION: u32 = 4;

/// The oldest format version this app reads.
pub const OLDEST_VERSION: u32 = 1;

/// A version-4 file (a version-3 file has no `routes`, a version-2 file no `grid` either).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct FileV2 {
    version: u32,
    path: PathFile,
    kernels: usize,
    system: SystemFile,
    dmp: DmpFile,
    smp: SmpFileV2,
    seed: u64,
    learning: LearningFile,
    stroke_points: usize,
    weights: WeightsFile,
    /// The SMP's timing; files written before it existed mean the uniform parameters.
    #[serde(default)]
    timing: TimingFile,
    /// The learning grid (version 3; version 2 files have none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    grid: Option<GridFile>,
    /// A pose document's demonstration and hand-placed saddles (version 4; none for a planar
    /// document and in older files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pose: Option<PoseFile>,
    /// A second route (version 4); none: one route.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    routes: Option<RoutesFile>,
}

/// The routes beyond the path: one branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RoutesFile {
    branch: BranchFile,
}

/// A branch: the path point it starts at (0-based) and its stroke.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BranchFile {
    at: usize,
    points: Vec<[f64; 2]>,
}

/// A pose as `[x, y, z, qw, qx, qy, qz]`.
type PoseRow = [f64; 7];

/// The pose part of a version-4 document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct PoseFile {
    name: String,
    /// The demonstration's times (seconds).
    times: Vec<f64>,
    poses: Vec<PoseRow>,
    goal: PoseRow,
    /// SMP saddles placed by hand.
    #[serde(default)]
    saddles: Vec<SaddlePoseFile>,
}

/// One hand-placed SMP saddle (0-based) and its keyframe.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct SaddlePoseFile {
    saddle: usize,
    pose: PoseRow,
}

impl From<&crate::pose_doc::PoseDoc> for PoseFile {
    fn from(p: &crate::pose_doc::PoseDoc) -> Self {
        Self {
            name: p.name.clone(),
            times: p.demo.times().to_vec(),
            poses: p
                .demo
                .poses()
                .iter()
                .map(saddlepath::pose::Pose::to_row)
                .collect(),
            goal: p.demo.goal().to_row(),
            saddles: p
                .saddles
                .iter()
                .map(|(&saddle, pose)| SaddlePoseFile {
                    saddle,
                    pose: pose.to_row(),
                })
                .collect(),
        }
    }
}

/// A pose exactly as written (a file's quaternions are unit already; the library checks them).
fn pose_of(row: &PoseRow) -> AppResult<saddlepath::pose::Pose> {
    let pose = saddlepath::pose::Pose {
        position: glam::DVec3::new(row[0], row[1], row[2]),
        orientation: glam::DQuat::from_xyzw(row[4], row[5], row[6], row[3]),
    };
    pose.validate()?;
    Ok(pose)
}

impl PoseFile {
    fn into_pose_doc(self) -> AppResult<crate::pose_doc::PoseDoc> {
        let poses = self
            .poses
            .iter()
            .map(pose_of)
            .collect::<AppResult<Vec<_>>>()?;
        let demo = saddlepath::pose::PoseTrajectory::new(self.times, poses)?
            .with_goal(pose_of(&self.goal)?)?;
        let mut doc = crate::pose_doc::PoseDoc::new(self.name, demo);
        for s in &self.saddles {
            doc.saddles.insert(s.saddle, pose_of(&s.pose)?);
        }
        Ok(doc)
    }
}

/// `"script"` or `"steps"` (`saddlepath::LearningGrid`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum GridFile {
    Script,
    Steps,
}

/// How the SMP's saddles are timed (`saddlepath::TimingChoice`): `"parameters"`,
/// `"fit-duration"`, `{"uniform": s}` (version 3), `{"dwells": [s, …]}` or
/// `{"saddles": {"alpha": […], "beta": […], "nu": […]}}`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum TimingFile {
    #[default]
    Parameters,
    FitDuration,
    Uniform(f64),
    Dwells(Vec<f64>),
    Saddles {
        alpha: Vec<f64>,
        beta: Vec<f64>,
        nu: Vec<f64>,
    },
}

impl From<&TimingChoice> for TimingFile {
    fn from(t: &TimingChoice) -> Self {
        match t {
            TimingChoice::Parameters => Self::Parameters,
            TimingChoice::FitDuration => Self::FitDuration,
            TimingChoice::Uniform(t) => Self::Uniform(*t),
            TimingChoice::PerSaddle(d) => Self::Dwells(d.clone()),
            TimingChoice::Saddles { alpha, beta, nu } => Self::Saddles {
                alpha: alpha.clone(),
                beta: beta.clone(),
                nu: nu.clone(),
            },
        }
    }
}

impl From<TimingFile> for TimingChoice {
    fn from(t: TimingFile) -> Self {
        match t {
            TimingFile::Parameters => Self::Parameters,
            TimingFile::FitDuration => Self::FitDuration,
            TimingFile::Uniform(t) => Self::Uniform(t),
            TimingFile::Dwells(d) => Self::PerSaddle(d),
            TimingFile::Saddles { alpha, beta, nu } => Self::Saddles { alpha, beta, nu },
        }
    }
}

/// Where the path came from, its points and its goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct PathFile {
    source: SourceFile,
    points: Vec<[f64; 2]>,
    goal: [f64; 2],
}

/// `{"preset": "circle"}` or `"drawn"` (the same in both versions).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum SourceFile {
    Preset(String),
    Drawn,
}

/// Eq. (1) and its time grid (the same in both versions).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct SystemFile {
    alpha_y: f64,
    beta_y: f64,
    tau: f64,
    dt_secs: f64,
    steps: usize,
}

/// The DMP's parameters (the same in both versions).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct DmpFile {
    alpha_x: f64,
    spacing: SpacingFile,
    /// Added within version 2: files without it have the paper's widths.
    #[serde(default)]
    widths: WidthsFile,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum WidthsFile {
    #[default]
    Paper,
    Local,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum SpacingFile {
    Logarithmic,
    EqualTime,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum TopologyFile {
    Chain,
    Cycle,
}

/// The SMP's parameters in version 2: version 1's and the clamp.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct SmpFileV2 {
    alpha: f64,
    beta: f64,
    nu: f64,
    epsilon: f64,
    topology: TopologyFile,
    /// `null` for no clamp.
    #[serde(default = "script_clamp")]
    clamp: Option<ClampFile>,
    /// A dwell request (the library's former `SmpParams::dwell`), read but no longer written:
    /// the app's timing is `timing`, and a file with a request and no timing of its own loads
    /// with the equivalent timing (`TimingChoice::from_request`).
    #[serde(default, skip_serializing)]
    dwell: Option<DwellFile>,
}

/// `"auto"`, `{"uniform": 0.5}` or `{"per-saddle": [0.5, 0.7, ...]}` (seconds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum DwellFile {
    Auto,
    Uniform(f64),
    PerSaddle(Vec<f64>),
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct ClampFile {
    lower: f64,
    upper: f64,
}

#[allow(clippy::unnecessary_wraps)] // serde's default must return the field's type
fn script_clamp() -> Option<ClampFile> {
    let c = Clamp::default();
    Some(ClampFile {
        lower: c.lower,
        upper: c.upper,
    })
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum LearnerFile {
    Reference,
    RolloutFit,
    Ridge,
}

/// How the app learns.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct LearningFile {
    learner: LearnerFile,
    relearn: bool,
}

/// Both models' weights, `D` rows of `K`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct WeightsFile {
    dmp: Vec<Vec<f64>>,
    smp: Vec<Vec<f64>>,
}

/// A version-1 file, field for field as the first app wrote it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
struct FileV1 {
    source: SourceFile,
    trajectory: TrajectoryV1,
    params: ParamsV1,
    dmp_weights: Vec<Vec<f64>>,
    smp_weights: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
struct TrajectoryV1 {
    points: Vec<[f64; 2]>,
    goal: [f64; 2],
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
struct ParamsV1 {
    kernels: usize,
    system: SystemFile,
    dmp: DmpFile,
    smp: SmpV1,
    seed: u64,
    learner: LearnerFile,
    stroke_points: usize,
    relearn: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
struct SmpV1 {
    alpha: f64,
    beta: f64,
    nu: f64,
    epsilon: f64,
    topology: TopologyFile,
}

impl From<FileV1> for FileV2 {
    /// Version 1 had no clamp setting: every SMP used the script's.
    fn from(v1: FileV1) -> Self {
        let p = v1.params;
        Self {
            version: DOCUMENT_VERSION,
            path: PathFile {
                source: v1.source,
                points: v1.trajectory.points,
                goal: v1.trajectory.goal,
            },
            kernels: p.kernels,
            system: p.system,
            dmp: p.dmp,
            smp: SmpFileV2 {
                alpha: p.smp.alpha,
                beta: p.smp.beta,
                nu: p.smp.nu,
                epsilon: p.smp.epsilon,
                topology: p.smp.topology,
                clamp: script_clamp(),
                dwell: None,
            },
            seed: p.seed,
            learning: LearningFile {
                learner: p.learner,
                relearn: p.relearn,
            },
            stroke_points: p.stroke_points,
            weights: WeightsFile {
                dmp: v1.dmp_weights,
                smp: v1.smp_weights,
            },
            timing: TimingFile::Parameters,
            grid: None,
            pose: None,
            routes: None,
        }
    }
}

impl From<&Document> for FileV2 {
    fn from(doc: &Document) -> Self {
        let m = &doc.params.model;
        let s = &m.system;
        let points = doc
            .trajectory
            .as_flat()
            .chunks_exact(2)
            .map(|p| [p[0], p[1]])
            .collect();
        Self {
            version: DOCUMENT_VERSION,
            path: PathFile {
                source: match doc.source {
                    PathSource::Preset(p) => SourceFile::Preset(p.name().into()),
                    PathSource::Drawn => SourceFile::Drawn,
                },
                points,
                goal: doc.goal(),
            },
            kernels: m.kernels,
            system: SystemFile {
                alpha_y: s.alpha_y,
                beta_y: s.beta_y,
                tau: s.tau,
                dt_secs: s.dt_secs,
                steps: s.steps,
            },
            dmp: DmpFile {
                alpha_x: m.dmp.alpha_x,
                spacing: match m.dmp.spacing {
                    KernelSpacing::Logarithmic => SpacingFile::Logarithmic,
                    KernelSpacing::EqualTime => SpacingFile::EqualTime,
                },
                widths: match m.dmp.widths {
                    KernelWidths::Paper => WidthsFile::Paper,
                    KernelWidths::Local => WidthsFile::Local,
                },
            },
            smp: SmpFileV2 {
                alpha: m.smp.alpha,
                beta: m.smp.beta,
                nu: m.smp.nu,
                epsilon: m.smp.epsilon,
                topology: match m.smp.topology {
                    Topology::Chain => TopologyFile::Chain,
                    Topology::Cycle => TopologyFile::Cycle,
                },
                clamp: m.smp.clamp.map(|c| ClampFile {
                    lower: c.lower,
                    upper: c.upper,
                }),
                dwell: None,
            },
            seed: m.seed,
            learning: LearningFile {
                learner: match doc.params.learner {
                    Learner::Reference => LearnerFile::Reference,
                    Learner::RolloutFit => LearnerFile::RolloutFit,
                    Learner::Ridge => LearnerFile::Ridge,
                },
                relearn: doc.params.relearn,
            },
            stroke_points: doc.params.stroke_points,
            weights: WeightsFile {
                dmp: rows(&doc.dmp_weights),
                smp: rows(&doc.smp_weights),
            },
            timing: (&m.smp.timing).into(),
            grid: Some(match m.grid {
                LearningGrid::Script => GridFile::Script,
                LearningGrid::Steps => GridFile::Steps,
            }),
            pose: doc.pose.as_ref().map(PoseFile::from),
            routes: doc.routes.as_ref().map(|b| RoutesFile {
                branch: BranchFile {
                    at: b.at,
                    points: b.points.clone(),
                },
            }),
        }
    }
}

fn rows(w: &Weights) -> Vec<Vec<f64>> {
    w.rows().map(<[f64]>::to_vec).collect()
}

impl FileV2 {
    /// The library's types, each checked by its constructor (the document as a whole is checked
    /// by [`Document::validate`]). A file without a grid (versions 1 and 2) learned on the
    /// path's points with the uniform parameters and on the step grid with any other timing.
    fn into_document(self) -> AppResult<Document> {
        let source = match self.path.source {
            SourceFile::Preset(name) => PathSource::Preset(preset_named(&name)?),
            SourceFile::Drawn => PathSource::Drawn,
        };
        let trajectory = Trajectory::new(
            2,
            self.path.points.into_iter().flatten().collect(),
            self.path.goal.to_vec(),
        )?;
        let s = self.system;
        let model = ModelParams {
            system: TransformationSystem {
                alpha_y: s.alpha_y,
                beta_y: s.beta_y,
                tau: s.tau,
                dt_secs: s.dt_secs,
                steps: s.steps,
            },
            kernels: self.kernels,
            dmp: DmpParams {
                alpha_x: self.dmp.alpha_x,
                spacing: match self.dmp.spacing {
                    SpacingFile::Logarithmic => KernelSpacing::Logarithmic,
                    SpacingFile::EqualTime => KernelSpacing::EqualTime,
                },
                widths: match self.dmp.widths {
                    WidthsFile::Paper => KernelWidths::Paper,
                    WidthsFile::Local => KernelWidths::Local,
                },
            },
            smp: SmpParams {
                alpha: self.smp.alpha,
                beta: self.smp.beta,
                nu: self.smp.nu,
                epsilon: self.smp.epsilon,
                clamp: self.smp.clamp.map(|c| Clamp {
                    lower: c.lower,
                    upper: c.upper,
                }),
                topology: match self.smp.topology {
                    TopologyFile::Chain => Topology::Chain,
                    TopologyFile::Cycle => Topology::Cycle,
                },
                timing: TimingChoice::Parameters,
            },
            seed: self.seed,
            grid: LearningGrid::Script,
        };
        let requested = self.smp.dwell.map(|d| match d {
            DwellFile::Auto => DwellRequest::Auto,
            DwellFile::Uniform(t) => DwellRequest::Uniform(t),
            DwellFile::PerSaddle(list) => DwellRequest::PerSaddle(list),
        });
        let mut model = model;
        model.smp.timing = match (TimingChoice::from(self.timing), requested) {
            // A request is per saddle in the app (a version-2 file's uniform one included).
            (TimingChoice::Parameters, Some(DwellRequest::Uniform(t))) => {
                TimingChoice::PerSaddle(vec![t; self.kernels])
            }
            (TimingChoice::Parameters, Some(request)) => TimingChoice::from_request(&request),
            (choice, _) => choice,
        };
        model.grid = match self.grid {
            Some(GridFile::Script) => LearningGrid::Script,
            Some(GridFile::Steps) => LearningGrid::Steps,
            None if model.smp.timing == TimingChoice::Parameters => LearningGrid::Script,
            None => LearningGrid::Steps,
        };
        Ok(Document {
            source,
            trajectory,
            params: Params {
                model,
                learner: match self.learning.learner {
                    LearnerFile::Reference => Learner::Reference,
                    LearnerFile::RolloutFit => Learner::RolloutFit,
                    LearnerFile::Ridge => Learner::Ridge,
                },
                stroke_points: self.stroke_points,
                relearn: self.learning.relearn,
            },
            dmp_weights: Weights::from_rows(&self.weights.dmp)?,
            smp_weights: Weights::from_rows(&self.weights.smp)?,
            pose: self.pose.map(PoseFile::into_pose_doc).transpose()?,
            routes: self.routes.map(|r| crate::routes::Branch {
                at: r.branch.at,
                points: r.branch.points,
            }),
        })
    }
}

impl Document {
    /// The document as pretty JSON in the current format (the export and storage format).
    ///
    /// # Errors
    /// [`AppError::Io`] if serialization fails (it should not).
    pub fn to_json(&self) -> AppResult<String> {
        to_json(self, true)
    }

    /// The document as compact JSON in the current format (links).
    ///
    /// # Errors
    /// [`AppError::Io`] if serialization fails (it should not).
    pub fn to_json_compact(&self) -> AppResult<String> {
        to_json(self, false)
    }

    /// Reads and validates a document of any version this app reads ([`from_json`]). Nothing is
    /// replaced until all of it passed.
    ///
    /// # Errors
    /// [`AppError::Import`] or [`AppError::Version`] saying why the file was refused.
    pub fn from_json(text: &str) -> AppResult<Self> {
        from_json(text)
    }
}

/// `doc` as JSON in the current format, pretty (files, storage) or compact (links).
///
/// # Errors
/// [`AppError::Io`] if serialization fails (it should not).
pub fn to_json(doc: &Document, pretty: bool) -> AppResult<String> {
    let file = FileV2::from(doc);
    if pretty {
        serde_json::to_string_pretty(&file)
    } else {
        serde_json::to_string(&file)
    }
    .map_err(|e| AppError::Io(format!("cannot write JSON: {e}")))
}

/// Reads a document of any version this app reads: at most [`MAX_DOCUMENT_BYTES`], a numeric
/// `version`, well-formed fields of that version (converted to the current one), values the
/// library accepts, then [`Document::validate`].
///
/// # Errors
/// [`AppError::Import`] or [`AppError::Version`] saying why the file was refused.
pub fn from_json(text: &str) -> AppResult<Document> {
    if text.len() > MAX_DOCUMENT_BYTES {
        return Err(AppError::Import(format!(
            "the document is {} KB, the limit is {} KB",
            text.len() / 1024,
            MAX_DOCUMENT_BYTES / 1024
        )));
    }
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| AppError::Import(format!("not valid JSON: {e}")))?;
    let version = value
        .get("version")
        .and_then(serde_json::Value::as_u64)
        .ok_or_else(|| {
            AppError::Import("not a Saddlepath document: no numeric `version` field".into())
        })?;
    let invalid =
        |e: &dyn std::fmt::Display| AppError::Import(format!("the document is not valid: {e}"));
    let file: FileV2 = match version {
        1 => serde_json::from_value::<FileV1>(value)
            .map_err(|e| invalid(&e))?
            .into(),
        2 => FileV2 {
            // Version 2 had neither a grid nor a uniform timing of its own, nor routes.
            grid: None,
            routes: None,
            ..serde_json::from_value::<FileV2>(value).map_err(|e| invalid(&e))?
        },
        3 | 4 => {
            let file: FileV2 = serde_json::from_value(value).map_err(|e| invalid(&e))?;
            if file.grid.is_none() {
                return Err(invalid(&"missing field `grid`"));
            }
            if version == 3 && file.routes.is_some() {
                return Err(invalid(
                    &"version 3 has no routes (they came with version 4)",
                ));
            }
            // Poses came with version 4.
            FileV2 {
                pose: if version == 4 { file.pose } else { None },
                ..file
            }
        }
        _ => {
            return Err(AppError::Version {
                found: version,
                supported: DOCUMENT_VERSION,
            });
        }
    };
    let doc = file.into_document().map_err(|e| invalid(&e))?;
    doc.validate().map_err(|e| invalid(&e))?;
    Ok(doc)
}
