//! The table `cargo xtask bench` writes into `docs/performance.md`: the medians of
//! `saddlepath bench --format json`, one row per case and model, one column per `K`, under a line
//! naming the machine and the date, then the targets the report checked. Only the region between the two marker comments is
//! replaced; the prose around it is kept.

use std::time::{SystemTime, UNIX_EPOCH};

use crate::Result;
use crate::json::{self, Value};

/// The document, relative to the workspace root.
pub const DOC: &str = "docs/performance.md";

/// The line before the table.
pub const BEGIN: &str = "<!-- bench-table:begin (written by `cargo xtask bench`) -->";
/// The line after the table.
pub const END: &str = "<!-- bench-table:end -->";

/// One row's cells before formatting: the case and model, then `(K, median in ns)`.
struct Row {
    case: String,
    model: String,
    medians: Vec<(u64, f64)>,
}

/// The table for a `saddlepath bench --format json` report: the machine line, then one row per
/// case and model (in the report's order) with a column for every `K` the report has, then the
/// report's `targets` (what each asks, the value and whether it was met), if it has any.
pub fn render(report: &str, date: &str, quick: bool) -> Result<String> {
    let report = json::parse(report).map_err(|e| format!("saddlepath bench printed {e}"))?;
    let machine = report
        .get("machine")
        .ok_or("the bench report has no `machine`")?;
    let field = |key: &str| text_of(machine, key, "the bench report's machine");
    let cores = machine
        .get("cores")
        .and_then(Value::as_f64)
        .ok_or("the bench report's machine has no `cores`")?;
    let results = report
        .get("results")
        .and_then(Value::as_array)
        .ok_or("the bench report has no `results` array")?;

    let mut rows: Vec<Row> = Vec::new();
    let mut kernel_counts: Vec<u64> = Vec::new();
    let mut steps = None;
    for result in results {
        let text = |key: &str| text_of(result, key, "a bench result");
        let number = |key: &str| {
            result
                .get(key)
                .and_then(Value::as_f64)
                .filter(|n| n.is_finite() && *n >= 0.0)
                .ok_or_else(|| format!("a bench result has no `{key}`"))
        };
        let (case, model) = (text("case")?, text("model")?);
        let kernels = number("kernels")? as u64;
        let median = number("median_ns")?;
        steps = steps.or(result.get("steps").and_then(Value::as_f64));
        if !kernel_counts.contains(&kernels) {
            kernel_counts.push(kernels);
        }
        match rows.iter_mut().find(|r| r.case == case && r.model == model) {
            Some(row) => row.medians.push((kernels, median)),
            None => rows.push(Row {
                case: case.to_owned(),
                model: model.to_owned(),
                medians: vec![(kernels, median)],
            }),
        }
    }
    if rows.is_empty() {
        return Err("the bench report has no results".to_owned());
    }
    kernel_counts.sort_unstable();

    let mut out = format!(
        "Measured on {date} by {}: {}, {} cores, {} kernels; median time of one run \
         (`saddlepath bench`, release build, D = 2, {} steps).\n\n",
        if quick {
            "`cargo xtask bench --quick` (a smoke run: a few runs of the two smallest K, not for \
             comparison)"
        } else {
            "`cargo xtask bench`"
        },
        field("cpu")?,
        cores,
        field("vector_unit")?,
        steps.map_or_else(|| "?".to_owned(), |s| format!("{s}")),
    );
    out.push_str("| case | model |");
    for k in &kernel_counts {
        out.push_str(&format!(" K = {k} |"));
    }
    out.push_str("\n|---|---|");
    out.push_str(&"---:|".repeat(kernel_counts.len()));
    out.push('\n');
    for row in &rows {
        out.push_str(&format!("| {} | {} |", row.case, row.model.to_uppercase()));
        for k in &kernel_counts {
            let cell = row
                .medians
                .iter()
                .find(|(kernels, _)| kernels == k)
                .map_or_else(|| "".to_owned(), |(_, ns)| duration(*ns));
            out.push_str(&format!(" {cell} |"));
        }
        out.push('\n');
    }
    let targets = report
        .get("targets")
        .and_then(Value::as_array)
        .unwrap_or(&[]);
    if !targets.is_empty() {
        out.push_str("\nTargets, from the same run:\n\n");
    }
    for target in targets {
        let field = |key: &str| text_of(target, key, "a bench target");
        let met = target
            .get("met")
            .and_then(Value::as_bool)
            .ok_or("a bench target has no `met`")?;
        out.push_str(&format!(
            "- `{}`: {} ({})\n",
            field("what")?,
            field("value")?,
            if met { "met" } else { "**missed**" }
        ));
    }
    Ok(out)
}

/// The string member `key` of `value`, or an error saying that `owner` has none.
fn text_of<'a>(value: &'a Value, key: &str, owner: &str) -> Result<&'a str> {
    value
        .get(key)
        .and_then(Value::as_str)
        .ok_or_else(|| format!("{owner} has no `{key}`"))
}

/// `doc` with the text between [`BEGIN`] and [`END`] replaced by `table`; everything else is kept
/// byte for byte.
pub fn replace_table(doc: &str, table: &str) -> Result<String> {
    let missing = || format!("{DOC} must have the lines `{BEGIN}` and `{END}` around the table");
    let begin = doc.find(BEGIN).ok_or_else(missing)?;
    let inner_start = begin + BEGIN.len();
    let end = inner_start + doc[inner_start..].find(END).ok_or_else(missing)?;
    Ok(format!(
        "{}\n{}{}",
        &doc[..inner_start],
        table.trim_end_matches('\n').to_owned() + "\n",
        &doc[end..]
    ))
}

/// A duration in nanoseconds as the CLI prints it (`"12.34 µs"`).
fn duration(ns: f64) -> String {
    if ns < 1e3 {
        format!("{ns:.0} ns")
    } else if ns < 1e6 {
        format!("{:.2} µs", ns / 1e3)
    } else if ns < 1e9 {
        format!("{:.2} ms", ns / 1e6)
    } else {
        format!("{:.2} s", ns / 1e9)
    }
}

/// Today's date (UTC) as `YYYY-MM-DD`.
pub fn today() -> Result<String> {
    let seconds = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_err(|_| "the system clock is before 1970")?
        .as_secs();
    Ok(date_of_day(seconds / 86_400))
}

/// The civil date of day `days` after 1970-01-01 (the proleptic Gregorian calendar).
fn date_of_day(days: u64) -> String {
    // Shifted so that the year starts on 1 March: leap days fall at its end.
    let z = days + 719_468;
    let era = z / 146_097;
    let day_of_era = z % 146_097;
    let year_of_era =
        (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let month_index = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * month_index + 2) / 5 + 1;
    let month = if month_index < 10 {
        month_index + 3
    } else {
        month_index - 9
    };
    let year = year_of_era + era * 400 + u64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}")
}

#[cfg(test)]
mod tests {
    use super::{BEGIN, END, date_of_day, render, replace_table};

    const REPORT: &str = r#"{
      "machine": { "cpu": "Example CPU @ 2.00GHz", "cores": 2, "vector_unit": "AVX2" },
      "results": [
        { "case": "pipeline", "model": "dmp", "kernels": 10, "steps": 1000,
          "median_ns": 326000, "min_ns": 300000, "runs": 5 },
        { "case": "pipeline", "model": "dmp", "kernels": 1000, "steps": 1000,
          "median_ns": 7430000000, "min_ns": 7000000000, "runs": 3 },
        { "case": "canonical_fast", "model": "smp", "kernels": 100, "steps": 1000,
          "median_ns": 812, "min_ns": 800, "runs": 9 }
      ],
      "targets": [
        { "what": "pipeline dmp K=1000 / K=10 <= 150", "value": "22791×", "met": false },
        { "what": "pipeline dmp K=10 < 100 µs", "value": "326.00 µs", "met": true }
      ]
    }"#;

    #[test]
    fn renders_one_row_per_case_and_model_and_a_column_per_k() {
        let table = render(REPORT, "2026-01-02", false).expect("renders");
        let lines: Vec<&str> = table.lines().collect();
        assert!(
            lines[0].starts_with("Measured on 2026-01-02 by `cargo xtask bench`: Example CPU"),
            "{}",
            lines[0]
        );
        assert!(lines[0].contains("2 cores, AVX2 kernels"), "{}", lines[0]);
        assert!(lines[0].contains("1000 steps"), "{}", lines[0]);
        assert_eq!(lines[1], "");
        assert_eq!(lines[2], "| case | model | K = 10 | K = 100 | K = 1000 |");
        assert_eq!(lines[3], "|---|---|---:|---:|---:|");
        assert_eq!(lines[4], "| pipeline | DMP | 326.00 µs |  | 7.43 s |");
        assert_eq!(lines[5], "| canonical_fast | SMP |  | 812 ns |  |");
        assert_eq!(lines[6], "");
        assert_eq!(lines[7], "Targets, from the same run:");
        assert_eq!(
            lines[9],
            "- `pipeline dmp K=1000 / K=10 <= 150`: 22791× (**missed**)"
        );
        assert_eq!(lines[10], "- `pipeline dmp K=10 < 100 µs`: 326.00 µs (met)");
        assert_eq!(lines.len(), 11);
        let quick = render(REPORT, "2026-01-02", true).expect("renders");
        assert!(
            quick.contains("`cargo xtask bench --quick` (a smoke run"),
            "a quick table says so"
        );
    }

    #[test]
    fn refuses_reports_without_what_the_table_needs() {
        for bad in [
            "[]",
            "{\"results\": []}",
            "{\"machine\": {\"cpu\": \"x\", \"cores\": 1, \"vector_unit\": \"AVX2\"}, \"results\": []}",
            "{\"machine\": {\"cpu\": \"x\", \"cores\": 1, \"vector_unit\": \"AVX2\"}, \"results\": [{\"case\": \"learn\"}]}",
            "{\"machine\": {\"cpu\": \"x\", \"cores\": 1, \"vector_unit\": \"AVX2\"}, \"results\": [{\"case\": \"learn\", \"model\": \"dmp\", \"kernels\": 10, \"median_ns\": 5}], \"targets\": [{\"what\": \"x\", \"value\": \"1\"}]}",
            "not json",
        ] {
            assert!(render(bad, "2026-01-02", false).is_err(), "{bad}");
        }
    }

    #[test]
    fn replaces_only_the_marked_region() {
        let doc = format!(
            "# Performance\n\nProse before.\n\n{BEGIN}\nold table\nold line\n{END}\n\nProse after.\n"
        );
        let table = render(REPORT, "2026-01-02", false).expect("renders");
        let new = replace_table(&doc, &table).expect("replaces");
        assert!(new.starts_with(&format!("# Performance\n\nProse before.\n\n{BEGIN}\n")));
        assert!(new.ends_with(&format!("\n{END}\n\nProse after.\n")));
        assert!(!new.contains("old table"), "the old table is gone");
        assert!(new.contains(&table), "the new table is in");
        assert_eq!(
            replace_table(&new, &table).expect("again"),
            new,
            "writing the same table twice changes nothing"
        );
        assert!(replace_table("no markers", &table).is_err());
        assert!(replace_table(&format!("{END}\n{BEGIN}\n"), &table).is_err());
    }

    #[test]
    fn dates_follow_the_calendar() {
        assert_eq!(date_of_day(0), "1970-01-01");
        assert_eq!(date_of_day(59), "1970-03-01");
        assert_eq!(date_of_day(11_016), "2000-02-29");
        assert_eq!(date_of_day(19_782), "2024-02-29");
        assert_eq!(date_of_day(20_819), "2027-01-01");
    }
}
