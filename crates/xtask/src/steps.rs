//! Named, timed steps with a summary table: what ran, how long it took, where it stopped.

use std::time::{Duration, Instant};

use crate::Result;

/// The record of one finished step.
struct Record {
    name: String,
    elapsed: Duration,
    passed: bool,
}

/// Runs steps in order, prints each step's time, and prints a summary when one fails.
pub struct Steps {
    records: Vec<Record>,
    started: Instant,
}

impl Steps {
    /// An empty list of steps; the total time counts from now.
    pub fn new() -> Self {
        Self {
            records: Vec::new(),
            started: Instant::now(),
        }
    }

    /// Runs `step` under `name`, timing it. On failure, prints the summary and returns an error
    /// naming the step, so callers stop with `?`.
    pub fn run<T>(&mut self, name: &str, step: impl FnOnce() -> Result<T>) -> Result<T> {
        println!("\n==> {name}");
        let start = Instant::now();
        let result = step();
        let elapsed = start.elapsed();
        let passed = result.is_ok();
        println!(
            "<== {name}: {} in {:.1} s",
            if passed { "ok" } else { "FAILED" },
            elapsed.as_secs_f64()
        );
        self.records.push(Record {
            name: name.to_owned(),
            elapsed,
            passed,
        });
        result.map_err(|message| {
            self.print_summary();
            format!("step `{name}` failed: {message}")
        })
    }

    /// Prints every step so far with its result and seconds, and the total.
    pub fn print_summary(&self) {
        let width = self
            .records
            .iter()
            .map(|record| record.name.len())
            .max()
            .unwrap_or(0);
        println!("\nsummary:");
        for record in &self.records {
            println!(
                "  {:<width$}  {:>6}  {:>7.1} s",
                record.name,
                if record.passed { "ok" } else { "FAILED" },
                record.elapsed.as_secs_f64(),
            );
        }
        println!(
            "  {:<width$}  {:>6}  {:>7.1} s",
            "total",
            "",
            self.started.elapsed().as_secs_f64()
        );
    }
}
