//! The decision experiment (`docs/reference.md` §8.4): the script mode against Octave's run of
//! the authors' script, and the intended input's target.

use saddlepath::paper::decision::{
    BIASES, DURATIONS, DecisionMode, DecisionTable, THRESHOLDS, TRIALS, run,
};

/// Octave's counts (`tests/data/decision-octave-seed1.txt`, how it was made is written there).
fn octave_counts() -> Vec<Vec<usize>> {
    include_str!("data/decision-octave-seed1.txt")
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .map(|v| v.parse().expect("a count"))
                .collect()
        })
        .collect()
}

/// Whether two binomial counts `a/n` and `b/m` agree within 3σ of the pooled proportion.
fn within_three_sigma(a: usize, n: usize, b: usize, m: usize) -> bool {
    let pooled = (a + b) as f64 / (n + m) as f64;
    let (p, q) = (a as f64 / n as f64, b as f64 / m as f64);
    if pooled == 0.0 || pooled == 1.0 {
        return a * m == b * n;
    }
    let sigma = (pooled * (1.0 - pooled) * (1.0 / n as f64 + 1.0 / m as f64)).sqrt();
    (p - q).abs() <= 3.0 * sigma
}

#[test]
fn the_script_mode_agrees_with_octave_over_the_whole_grid() {
    let octave = octave_counts();
    assert_eq!(octave.len(), DURATIONS.len() * BIASES.len(), "rows");
    let trials = 4 * TRIALS;
    let table: DecisionTable = run(DecisionMode::Script, trials, 11).expect("runs");
    let mut nonzero = 0;
    for (row, counts) in octave.iter().enumerate() {
        assert_eq!(counts.len(), THRESHOLDS.len(), "columns");
        let (d, b) = (row / BIASES.len(), row % BIASES.len());
        for (t, &theirs) in counts.iter().enumerate() {
            let ours = table.count(d, b, t);
            nonzero += usize::from(theirs > 0);
            assert!(
                within_three_sigma(ours, 2 * trials, theirs, 2 * TRIALS),
                "duration {}, bias {:e}, threshold {}: {ours}/{} vs Octave's {theirs}/{}",
                DURATIONS[d],
                BIASES[b],
                THRESHOLDS[t],
                2 * trials,
                2 * TRIALS
            );
        }
    }
    // The comparison has teeth: the script's matches are all at the largest bias.
    assert!(nonzero >= 50, "{nonzero} cells with matches");
}

#[test]
fn a_three_sigma_check_sees_a_real_difference() {
    assert!(within_three_sigma(50, 100, 60, 100));
    assert!(!within_three_sigma(50, 100, 80, 100));
    assert!(!within_three_sigma(0, 100, 40, 400));
}

#[test]
fn the_intended_input_takes_the_biased_route() {
    // The target: at least 99 % of trials take the biased route for a bias of 1e-2 or more
    // held 10 steps or more, wherever the threshold is below the branch saddle's peak (about
    // 0.81 with α = 1; above it the bias comes at the peak, when the rivals have grown apart).
    let trials = 100;
    let table = run(DecisionMode::Intended, trials, 7).expect("runs");
    for (d, &duration) in DURATIONS.iter().enumerate() {
        for (b, &bias) in BIASES.iter().enumerate() {
            for (t, &threshold) in THRESHOLDS.iter().enumerate() {
                let rate = table.count(d, b, t) as f64 / (2 * trials) as f64;
                if bias >= 1e-2 && duration >= 10 && threshold <= 0.7 {
                    assert!(
                        rate >= 0.99,
                        "bias {bias}, {duration} steps, {threshold}: {rate}"
                    );
                }
                if bias >= 1e-2 && duration >= 10 && threshold > 0.7 {
                    // At the peak the rivals have often parted (`docs/reference.md` §8.4):
                    // 89-97 % held 10 steps, 98-100 % held 20 or more.
                    assert!(
                        rate >= 0.85,
                        "bias {bias}, {duration} steps, {threshold}: {rate}"
                    );
                }
                if bias <= 1e-5 {
                    assert!(
                        (0.35..0.65).contains(&rate),
                        "a tiny bias leaves it to the noise: {rate}"
                    );
                }
            }
        }
    }
}
