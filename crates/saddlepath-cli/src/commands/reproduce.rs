//! `saddlepath reproduce`: the paper's Fig. 4 table.

use saddlepath::{CostKind, CostTable, ModelCosts, Preset};
use serde::Serialize;

use crate::cli::{Format, ReproduceArgs};
use crate::error::CliResult;
use crate::output;
use crate::params;

/// One trajectory's table in JSON.
#[derive(Debug, Clone, Serialize)]
pub struct ReproduceJson {
    /// The preset's name.
    pub trajectory: &'static str,
    /// `K`.
    pub kernels: usize,
    /// The seed.
    pub seed: u64,
    /// The SMP noise `ε`.
    pub noise: f64,
    /// `"script"` or `"paper-eq8"`.
    pub cost: CostKind,
    /// The DMP's row.
    pub dmp: ModelJson,
    /// The SMP's row.
    pub smp: ModelJson,
}

/// One model's row in JSON: the total cost of each weight choice and the learned weights.
#[derive(Debug, Clone, Serialize)]
pub struct ModelJson {
    /// Zero weights.
    pub zero: f64,
    /// `U(−5, 5)` weights.
    pub random_uniform: f64,
    /// `N(5, variance 10)` weights.
    pub random_normal: f64,
    /// `(α_y + β_y)·p` weights.
    pub scaled: f64,
    /// Eq. (9) weights.
    pub eq9: f64,
    /// Batch-learned weights.
    pub learned: f64,
    /// The learned weights, `D` rows of `K`.
    pub learned_weights: Vec<Vec<f64>>,
}

impl From<&ModelCosts> for ModelJson {
    fn from(c: &ModelCosts) -> Self {
        Self {
            zero: c.zero.total,
            random_uniform: c.random_uniform.total,
            random_normal: c.random_normal.total,
            scaled: c.scaled.total,
            eq9: c.eq9.total,
            learned: c.learned.total,
            learned_weights: c
                .learned_weights
                .weights
                .rows()
                .map(<[f64]>::to_vec)
                .collect(),
        }
    }
}

/// Runs `reproduce`.
///
/// # Errors
/// For bad flags, or a failure of the library.
pub fn run(args: &ReproduceArgs, format: Format) -> CliResult<String> {
    output::no_csv(format, "reproduce")?;
    let kernels = params::kernels(args.kernels)?;
    let noise = args.params.noise()?;
    let experiment = args.params.experiment(kernels, args.cost.into())?;
    let mut tables = Vec::new();
    for preset in args.trajectory.presets() {
        let trajectory = preset.trajectory();
        params::check_work(kernels, args.params.steps, trajectory.len())?;
        tables.push((preset, experiment.cost_table(&trajectory)?));
    }
    let to_json = |(preset, t): &(Preset, CostTable)| ReproduceJson {
        trajectory: preset.name(),
        kernels,
        seed: args.params.seed,
        noise,
        cost: experiment.cost,
        dmp: ModelJson::from(&t.dmp),
        smp: ModelJson::from(&t.smp),
    };
    match format {
        Format::Json if tables.len() == 1 => output::json_pretty(&to_json(&tables[0])),
        Format::Json => output::json_pretty(&tables.iter().map(to_json).collect::<Vec<_>>()),
        _ => Ok(tables
            .iter()
            .map(|t| text_table(&to_json(t)))
            .collect::<Vec<_>>()
            .join("\n")),
    }
}

/// Reads one weight choice's cost from a model's row.
type Column = fn(&ModelJson) -> f64;

/// The readable form of one trajectory's table.
#[must_use]
pub fn text_table(t: &ReproduceJson) -> String {
    let cost = match t.cost {
        CostKind::Script => "the script's cost",
        CostKind::PaperEq8 => "eq. (8) as printed",
    };
    let mut s = format!(
        "{}: K = {}, seed {}, noise {}, {cost}\n",
        t.trajectory,
        t.kernels,
        t.seed,
        output::number(t.noise)
    );
    s.push_str(&format!("  {:<24}{:>16}{:>16}\n", "weights", "DMP", "SMP"));
    let rows: [(&str, Column); 6] = [
        ("zero", |m| m.zero),
        ("random U(-5, 5)", |m| m.random_uniform),
        ("random N(5, var 10)", |m| m.random_normal),
        ("scaled (α_y + β_y)·p", |m| m.scaled),
        ("eq. (9)", |m| m.eq9),
        ("learned", |m| m.learned),
    ];
    for (name, get) in rows {
        // `char` counts, not bytes, so the Greek letters line up.
        let pad = 24usize.saturating_sub(name.chars().count());
        s.push_str(&format!(
            "  {name}{:pad$}{:>16.4}{:>16.4}\n",
            "",
            get(&t.dmp),
            get(&t.smp)
        ));
    }
    s
}
