//! The command line, declared with clap's derive API.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use saddlepath::{CostKind, KernelWidths, ModelKind, Preset, Topology};

use crate::bench::CaseKind;
use crate::timing::TimingArgs;

/// DMPs and SMPs (Lotka-Volterra saddle chains) from the command line: the paper's table,
/// learning, evaluation, rollouts and benchmarks.
#[derive(Debug, Clone, Parser)]
#[command(name = "saddlepath", version, propagate_version = true)]
pub struct Cli {
    /// Output format: a readable table, JSON for machines, or CSV (learn and rollout only).
    #[arg(long, value_enum, default_value_t = Format::Text, global = true)]
    pub format: Format,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Clone, Subcommand)]
pub enum Command {
    /// The paper's Fig. 4 table: the cost of each weight choice, for the DMP and the SMP.
    Reproduce(ReproduceArgs),
    /// Learns weights for a preset or a CSV path and prints them.
    Learn(LearnArgs),
    /// The cost of given weights on a path.
    Eval(EvalArgs),
    /// Time, position, velocity and forcing at every step of a rollout.
    Rollout(RolloutArgs),
    /// Each SMP saddle's parameters, and its predicted and measured dwell.
    Timing(TimingCommandArgs),
    /// The decision experiment of a branching network: how often a bias on one successor
    /// decides the branch, over biases, thresholds and durations.
    Decide(DecideArgs),
    /// Times the library's primitives in-process (the same cases as the criterion benches).
    Bench(BenchArgs),
}

/// How results are printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A readable table.
    Text,
    /// JSON.
    Json,
    /// CSV (learn: one row of weights per dimension; rollout: one row per step).
    Csv,
}

/// `--model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    /// Dynamic Movement Primitive.
    Dmp,
    /// SHC-based Movement Primitive.
    Smp,
}

impl From<ModelArg> for ModelKind {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::Dmp => Self::Dmp,
            ModelArg::Smp => Self::Smp,
        }
    }
}

/// A preset path (`--trajectory`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PresetArg {
    /// Line into a convex quarter arc (27 points).
    Convex,
    /// Line into a concave quarter arc (27 points).
    Concave,
    /// Line into 1.05 turns of a circle (77 points).
    Circle,
    /// The heart curve (78 points).
    Heart,
    /// The later script's elongated heart (49 points).
    ElongatedHeart,
}

impl From<PresetArg> for Preset {
    fn from(p: PresetArg) -> Self {
        match p {
            PresetArg::Convex => Self::Convex,
            PresetArg::Concave => Self::Concave,
            PresetArg::Circle => Self::Circle,
            PresetArg::Heart => Self::Heart,
            PresetArg::ElongatedHeart => Self::ElongatedHeart,
        }
    }
}

/// `reproduce --trajectory`: a preset or all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ReproduceTrajectory {
    /// Line into a convex quarter arc.
    Convex,
    /// Line into a concave quarter arc.
    Concave,
    /// Line into 1.05 turns of a circle.
    Circle,
    /// The heart curve.
    Heart,
    /// The later script's elongated heart.
    ElongatedHeart,
    /// Every preset, in this order.
    All,
}

impl ReproduceTrajectory {
    /// The presets this choice stands for.
    #[must_use]
    pub fn presets(self) -> Vec<Preset> {
        match self {
            Self::Convex => vec![Preset::Convex],
            Self::Concave => vec![Preset::Concave],
            Self::Circle => vec![Preset::Circle],
            Self::Heart => vec![Preset::Heart],
            Self::ElongatedHeart => vec![Preset::ElongatedHeart],
            Self::All => Preset::ALL.to_vec(),
        }
    }
}

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// The script's one least-squares pass on a coarse grid (`docs/reference.md` §2.7).
    Reference,
    /// Least squares on the rollout itself (linear in the weights).
    RolloutFit,
    /// The DMP's: the script's problem with a 1e-6 relative ridge, well posed at any K
    /// (`docs/reference.md` §7.3).
    Ridge,
}

/// `--cost`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CostArg {
    /// The script's cost, which the paper's figures show (`docs/reference.md` §2.5).
    Script,
    /// Eq. (8) as the paper prints it.
    PaperEq8,
}

impl From<CostArg> for CostKind {
    fn from(c: CostArg) -> Self {
        match c {
            CostArg::Script => Self::Script,
            CostArg::PaperEq8 => Self::PaperEq8,
        }
    }
}

/// `--topology`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TopologyArg {
    /// The paper's open chain; the last saddle is a sink.
    Chain,
    /// SHCTools' closed cycle.
    Cycle,
}

impl From<TopologyArg> for Topology {
    fn from(t: TopologyArg) -> Self {
        match t {
            TopologyArg::Chain => Self::Chain,
            TopologyArg::Cycle => Self::Cycle,
        }
    }
}

/// `--dmp-widths`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WidthsArg {
    /// The paper's widths, the same at every K (wide Gaussians at large K).
    Paper,
    /// Each Gaussian as wide as its spacing: banded learning, linear in K.
    Local,
}

impl From<WidthsArg> for KernelWidths {
    fn from(w: WidthsArg) -> Self {
        match w {
            WidthsArg::Paper => Self::Paper,
            WidthsArg::Local => Self::Local,
        }
    }
}

/// The seed, the SMP noise and every model constant; the defaults are the paper's.
#[derive(Debug, Clone, Args)]
#[command(next_help_heading = "Model parameters")]
pub struct Params {
    /// Seed of every random draw (SMP noise, random weights).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// SMP noise magnitude ε (every saddle).
    #[arg(long, default_value_t = 1e-9, allow_negative_numbers = true)]
    pub noise: f64,
    /// Integration step in seconds.
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    pub dt: f64,
    /// Number of integration steps.
    #[arg(long, default_value_t = 1000)]
    pub steps: usize,
    /// Transformation system damping α_y.
    #[arg(long, default_value_t = 4.0, allow_negative_numbers = true)]
    pub alpha_y: f64,
    /// Transformation system stiffness β_y.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub beta_y: f64,
    /// Time scale τ.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub tau: f64,
    /// DMP phase decay α_x.
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub alpha_x: f64,
    /// DMP kernel widths.
    #[arg(long, value_enum, default_value_t = WidthsArg::Paper)]
    pub dmp_widths: WidthsArg,
    /// SMP growth rate α (every saddle).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub smp_alpha: f64,
    /// SMP saddle magnitude β (every saddle).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub smp_beta: f64,
    /// SMP saddle value ν (every saddle).
    #[arg(long, default_value_t = 1.2, allow_negative_numbers = true)]
    pub smp_nu: f64,
    /// How the SMP's saddles are linked.
    #[arg(long, value_enum, default_value_t = TopologyArg::Chain)]
    pub topology: TopologyArg,
}

/// Where the desired path comes from: a preset or a CSV file.
#[derive(Debug, Clone, Args)]
#[group(required = true, multiple = false)]
pub struct Source {
    /// A preset path.
    #[arg(long, value_enum)]
    pub trajectory: Option<PresetArg>,
    /// A CSV file: one point per line (any number of columns), an optional header line. With
    /// --network, one per route (in the network's order).
    #[arg(long, value_name = "FILE.csv")]
    pub input: Vec<PathBuf>,
}

/// `reproduce`.
#[derive(Debug, Clone, Args)]
pub struct ReproduceArgs {
    /// Which preset, or all of them.
    #[arg(long, value_enum, default_value_t = ReproduceTrajectory::All)]
    pub trajectory: ReproduceTrajectory,
    /// Number of kernels K.
    #[arg(long, short = 'k', default_value_t = 10)]
    pub kernels: usize,
    /// Which cost.
    #[arg(long, value_enum, default_value_t = CostArg::Script)]
    pub cost: CostArg,
    /// Model parameters.
    #[command(flatten)]
    pub params: Params,
}

/// What `learn`, `eval` and `rollout` share: a model and a desired path with its goal.
#[derive(Debug, Clone, Args)]
pub struct TaskArgs {
    /// Which model.
    #[arg(long, value_enum)]
    pub model: ModelArg,
    /// The desired path.
    #[command(flatten)]
    pub source: Source,
    /// The goal, one coordinate per dimension (default: the path's last point); with --pose
    /// x,y,z (the last orientation kept) or x,y,z,qw,qx,qy,qz.
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    pub goal: Option<String>,
    /// Read --input as poses: rows x,y,z,qw,qx,qy,qz (any quaternion sign; a non-unit one is
    /// normalised and said so), an optional header, whose first column `t` gives each pose's
    /// time in seconds (the demonstration is then taken at those times, stretched over the
    /// run's duration). Position and orientation are learned together: weights 6 × K (x, y, z,
    /// then the rotation vector's three components).
    #[arg(long, requires = "input")]
    pub pose: bool,
}

/// `learn`.
#[derive(Debug, Clone, Args)]
pub struct LearnArgs {
    /// The model and the path it follows.
    #[command(flatten)]
    pub task: TaskArgs,
    /// Number of kernels K.
    #[arg(long, short = 'k', default_value_t = 10)]
    pub kernels: usize,
    /// How to learn.
    #[arg(long, value_enum, default_value_t = MethodArg::Reference)]
    pub method: MethodArg,
    /// A branching SMP from a network file (JSON: saddles, edges, optional routes and weights;
    /// `docs/reference.md` §8.5) instead of --topology.
    /// The file sets K, the topology and the saddles' timing (or --dwell designs it along the
    /// routes), and its routes learn by the rollout fit: the flags for those are refused
    /// beside it.
    #[arg(
        long,
        value_name = "FILE.json",
        conflicts_with_all = ["kernels", "method", "topology", "pose", "grid", "hold", "periods"]
    )]
    pub network: Option<PathBuf>,
    /// Model parameters.
    #[command(flatten)]
    pub params: Params,
    /// SMP timing.
    #[command(flatten)]
    pub timing: TimingArgs,
}

/// `eval`.
#[derive(Debug, Clone, Args)]
pub struct EvalArgs {
    /// The model and the path it follows.
    #[command(flatten)]
    pub task: TaskArgs,
    /// The weights: JSON `{"weights": [[...], ...]}` or CSV with one row per dimension.
    #[arg(long, value_name = "FILE")]
    pub weights: PathBuf,
    /// Number of kernels K (default: as many as the weights file has per row).
    #[arg(long, short = 'k')]
    pub kernels: Option<usize>,
    /// Which cost.
    #[arg(long, value_enum, default_value_t = CostArg::Script)]
    pub cost: CostArg,
    /// A branching SMP from a network file (JSON: saddles, edges, optional routes and weights;
    /// `docs/reference.md` §8.5) instead of --topology.
    /// The file sets K, the topology and the saddles' timing (or --dwell designs it along the
    /// routes), and its routes learn by the rollout fit: the flags for those are refused
    /// beside it.
    #[arg(
        long,
        value_name = "FILE.json",
        conflicts_with_all = ["kernels", "topology", "pose", "grid", "hold", "periods"]
    )]
    pub network: Option<PathBuf>,
    /// Model parameters.
    #[command(flatten)]
    pub params: Params,
    /// SMP timing.
    #[command(flatten)]
    pub timing: TimingArgs,
}

/// `rollout`.
#[derive(Debug, Clone, Args)]
pub struct RolloutArgs {
    /// The model and the path it follows.
    #[command(flatten)]
    pub task: TaskArgs,
    /// The weights file (JSON or CSV); without it or --learn the weights are zero.
    #[arg(long, value_name = "FILE", conflicts_with = "learn")]
    pub weights: Option<PathBuf>,
    /// Learn the weights first (with --method).
    #[arg(long)]
    pub learn: bool,
    /// How to learn (with --learn).
    #[arg(long, value_enum, default_value_t = MethodArg::Reference)]
    pub method: MethodArg,
    /// Number of kernels K (default: 10, or as many as the weights file has per row).
    #[arg(long, short = 'k')]
    pub kernels: Option<usize>,
    /// Also print every kernel's value at every step: CSV columns a0..a{K-1}, JSON
    /// "activations" (the SMP's a_i, the DMP's normalised kernels).
    #[arg(long)]
    pub activations: bool,
    /// A branching SMP from a network file (JSON: saddles, edges, optional routes and weights;
    /// `docs/reference.md` §8.5) instead of --topology.
    /// The file sets K, the topology and the saddles' timing (or --dwell designs it along the
    /// routes), and its routes learn by the rollout fit: the flags for those are refused
    /// beside it.
    #[arg(
        long,
        value_name = "FILE.json",
        conflicts_with_all = ["kernels", "method", "topology", "pose", "grid", "hold", "periods"]
    )]
    pub network: Option<PathBuf>,
    /// Decide a branch (with --network): bias saddle SADDLE from the step its predecessor,
    /// the active saddle, reaches THRESHOLD (default 0), for STEPS steps (default: while it
    /// stays active). Repeat for several branches, in order.
    #[arg(long, value_name = "SADDLE[@THRESHOLD][:STEPS]", requires = "network")]
    pub decide: Vec<String>,
    /// Replay a route (with --network): the saddles it passes from saddle 0, comma-separated;
    /// the channel is steered along it as `learn` steers each demonstration (a bias at each
    /// branch, `docs/reference.md` §8.3).
    #[arg(
        long,
        value_name = "S0,S1,...",
        requires = "network",
        conflicts_with = "decide"
    )]
    pub route: Option<String>,
    /// Give an end of the network its own goal (with --network): the end saddle SADDLE and the
    /// point, comma-separated. The saddles that lead only to that end move with it
    /// (`docs/reference.md` §8.3); repeat for several ends.
    #[arg(long, value_name = "SADDLE=X,Y,...", requires = "network")]
    pub end_goal: Vec<String>,
    /// The bias of --decide: eq. (6)'s input on the chosen saddle, per second.
    #[arg(
        long,
        default_value_t = 1.0,
        allow_negative_numbers = true,
        requires = "decide"
    )]
    pub bias: f64,
    /// Model parameters.
    #[command(flatten)]
    pub params: Params,
    /// SMP timing.
    #[command(flatten)]
    pub timing: TimingArgs,
}

/// `timing`.
#[derive(Debug, Clone, Args)]
pub struct TimingCommandArgs {
    /// Number of saddles K.
    #[arg(long, short = 'k', default_value_t = 10)]
    pub kernels: usize,
    /// A branching SMP from a network file (JSON: saddles, edges, optional routes and weights;
    /// `docs/reference.md` §8.5) instead of --topology.
    /// The file sets K, the topology and the saddles' timing (or --dwell designs it along the
    /// routes), and its routes learn by the rollout fit: the flags for those are refused
    /// beside it.
    #[arg(
        long,
        value_name = "FILE.json",
        conflicts_with_all = ["kernels", "input", "pose", "method", "topology", "grid", "hold", "periods"]
    )]
    pub network: Option<PathBuf>,
    /// A pose file (as `learn --pose`): the SMP learns it (with --method) and each saddle's
    /// keyframe pose is printed beside its timing.
    #[arg(long, value_name = "FILE.csv", requires = "pose")]
    pub input: Option<PathBuf>,
    /// With --input: read it as poses (the only kind of file `timing` takes).
    #[arg(long, requires = "input")]
    pub pose: bool,
    /// How to learn the keyframes (with --input).
    #[arg(long, value_enum, default_value_t = MethodArg::Reference)]
    pub method: MethodArg,
    /// Model parameters.
    #[command(flatten)]
    pub params: Params,
    /// SMP timing.
    #[command(flatten)]
    pub timing: TimingArgs,
}

/// `decide --mode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DecideMode {
    /// As the authors' script computes: threshold on the successors, the bias at the first
    /// step and at the crossing, a match when the favoured saddle reaches 0.8.
    Script,
    /// As the experiment intends: threshold on the branch saddle, the bias held for the
    /// duration, a match when the favoured successor leads first.
    Intended,
}

/// `decide`.
#[derive(Debug, Clone, Args)]
pub struct DecideArgs {
    /// Which reading of the experiment.
    #[arg(long, value_enum, default_value_t = DecideMode::Script)]
    pub mode: DecideMode,
    /// Trials per successor and cell (the script's: 50).
    #[arg(long, default_value_t = 50)]
    pub trials: usize,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// `bench`.
#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    /// A few-second smoke run: the two smallest K of each case, a few runs each.
    #[arg(long)]
    pub quick: bool,
    /// Only this case.
    #[arg(long, value_enum)]
    pub case: Option<CaseKind>,
    /// Only this model.
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// Only this number of kernels.
    #[arg(long, short = 'k')]
    pub kernels: Option<usize>,
}
