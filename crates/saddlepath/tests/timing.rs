//! SMP timing: designed dwells are measured dwells, over the grid the library promises.

use saddlepath::{DwellRequest, Smp, Topology, TransformationSystem};

/// The worst relative error of the designed saddles' measured dwells (all but a chain's sink).
fn worst_error(smp: &Smp, system: &TransformationSystem, dwells: &[f64]) -> (usize, f64) {
    let timing = smp.timing(system, 1).expect("runs");
    let last = match smp.topology {
        Topology::Chain => dwells.len() - 1,
        Topology::Cycle => dwells.len(),
    };
    let mut worst = (0, 0.0);
    for (s, want) in timing.saddles.iter().zip(dwells).take(last) {
        assert!(s.enter_s.is_some(), "saddle {} is never active", s.index);
        let error = (s.measured_s / want - 1.0).abs();
        if error > worst.1 {
            worst = (s.index, error);
        }
    }
    worst
}

#[test]
fn uniform_dwells_over_the_grid_are_met_within_5_percent() {
    let mut overall: f64 = 0.0;
    for kernels in [2, 10, 100] {
        for dwell in [0.2, 0.5, 1.0, 2.0, 3.0] {
            for nu in [1.05, 1.2, 2.0, 3.0] {
                let base = Smp::uniform(kernels, 10.0, 1.0, nu, 1e-9).expect("valid");
                let system = TransformationSystem {
                    steps: ((kernels as f64 * dwell + 2.0) / 0.01) as usize,
                    ..TransformationSystem::default()
                };
                let smp = base
                    .designed(&DwellRequest::Uniform(dwell), &system)
                    .unwrap_or_else(|e| panic!("K={kernels} T={dwell} nu={nu}: {e}"));
                let dwells = vec![dwell; kernels];
                let (saddle, error) = worst_error(&smp, &system, &dwells);
                eprintln!("K={kernels} T={dwell} nu={nu}: worst {error:.4} at {saddle}");
                assert!(
                    error < 0.05,
                    "K={kernels} T={dwell} nu={nu}: saddle {saddle} off by {error}"
                );
                overall = overall.max(error);
            }
        }
    }
    eprintln!("worst over the grid: {overall:.4}");
}

#[test]
fn per_saddle_dwells_are_met_within_5_percent() {
    use rand::{Rng, SeedableRng};
    let mut rng = saddlepath::noise::SeededRng::seed_from_u64(5);
    for case in 0..12 {
        let kernels = [3, 5, 10, 30][case % 4];
        let nu = rng.random_range(1.05..3.0);
        // Neighbouring dwells within a factor of about 2.7 of each other (see
        // `a_long_dwell_before_a_much_shorter_one_is_an_error` for why).
        let base = rng.random_range(0.33..1.8);
        let dwells: Vec<f64> = (0..kernels)
            .map(|_| base * rng.random_range(0.6..1.6))
            .collect();
        let mut smp_base = Smp::uniform(kernels, 10.0, 1.0, nu, 1e-9).expect("valid");
        if case % 3 == 0 {
            smp_base.topology = Topology::Cycle;
        }
        let total: f64 = dwells.iter().sum();
        let system = TransformationSystem {
            steps: ((total * 2.0 + 2.0) / 0.01) as usize,
            ..TransformationSystem::default()
        };
        let smp = smp_base
            .designed(&DwellRequest::PerSaddle(dwells.clone()), &system)
            .unwrap_or_else(|e| panic!("case {case} K={kernels} {:?}: {e}", smp_base.topology));
        smp.validate().expect("a designed channel is valid");
        let (saddle, error) = worst_error(&smp, &system, &dwells);
        eprintln!(
            "case {case} K={kernels} nu={nu:.2} {:?}: worst {error:.4} at {saddle}",
            smp_base.topology
        );
        assert!(
            error < 0.05,
            "case {case}: saddle {saddle} off by {error}: {dwells:?}"
        );
    }
}

#[test]
fn auto_fills_the_duration_with_every_saddle() {
    let system = TransformationSystem::default();
    for kernels in [2, 5, 10, 20, 40, 100] {
        let smp = Smp::paper(kernels)
            .and_then(|s| s.designed(&DwellRequest::Auto, &system))
            .unwrap_or_else(|e| panic!("K={kernels}: {e}"));
        let timing = smp.timing(&system, 1).expect("runs");
        assert_eq!(
            timing.never_active().count(),
            0,
            "K={kernels}: every saddle leads"
        );
        let want = system.duration_secs() / kernels as f64;
        for s in &timing.saddles {
            let error = (s.measured_s / want - 1.0).abs();
            assert!(
                error < 0.05,
                "K={kernels} saddle {}: {} vs {want}",
                s.index,
                s.measured_s
            );
        }
    }
}

#[test]
fn the_reference_parameters_stay_the_paper_s() {
    // DesignInPieces is opt-in: the paper's SMP is untouched (α = 10 everywhere, the script's a_0).
    let smp = Smp::paper(10).expect("valid");
    assert!(smp.alpha.iter().all(|a| *a == 10.0), "paper α");
    assert_eq!(smp.a0, saddlepath::smp::reference_a0(10), "paper a_0");
}

#[test]
fn a_channel_that_would_stall_is_an_error_naming_the_saddle() {
    let mut smp = Smp::paper(5).expect("valid");
    smp.alpha[3] = 5.0; // below α_2 / ν_2 = 8.33
    match smp.validate() {
        Err(saddlepath::Error::InvalidSaddle { saddle, .. }) => {
            assert_eq!(saddle, 2, "names saddle 2")
        }
        other => panic!("expected InvalidSaddle, got {other:?}"),
    }
    smp.raise_saddle_values();
    assert!(smp.validate().is_ok(), "raising nu_2 repairs it");
}

#[test]
fn any_dwells_are_met_or_refused_never_missed() {
    // Through the clamp floor every saddle feels all the others: a saddle followed by a much
    // faster one settles short of β, and the fast successor then escapes early, whatever the
    // first one's own rates. Such requests may be refused; a returned channel must meet them.
    use rand::{Rng, SeedableRng};
    let mut rng = saddlepath::noise::SeededRng::seed_from_u64(9);
    let (mut met, mut refused) = (0, 0);
    for case in 0..24 {
        let kernels = [3, 5, 10][case % 3];
        let dwells: Vec<f64> = (0..kernels).map(|_| rng.random_range(0.2..3.0)).collect();
        let mut base = Smp::paper(kernels).expect("valid");
        if case % 2 == 1 {
            base.topology = Topology::Cycle;
        }
        let total: f64 = dwells.iter().sum();
        let system = TransformationSystem {
            steps: ((total * 2.0 + 2.0) / 0.01) as usize,
            ..TransformationSystem::default()
        };
        match base.designed(&DwellRequest::PerSaddle(dwells.clone()), &system) {
            Ok(smp) => {
                let (saddle, error) = worst_error(&smp, &system, &dwells);
                assert!(
                    error < 0.05,
                    "case {case}: saddle {saddle} off by {error}: {dwells:?}"
                );
                met += 1;
            }
            Err(saddlepath::Error::UnreachableDwell { .. }) => refused += 1,
            Err(e) => panic!("case {case}: unexpected error {e}"),
        }
    }
    eprintln!("independent dwells in [0.2, 3] s: {met} met, {refused} refused");
    assert!(met >= 12, "most requests are met: {met} of 24");
}

#[test]
fn with_auto_timing_and_the_step_grid_the_learned_cost_falls_as_k_grows_no_saddle_idle() {
    use saddlepath::{Model, Preset, Task, cost, rollout};
    let system = TransformationSystem::default();
    for preset in [Preset::Circle, Preset::Heart] {
        let path = preset.trajectory();
        let mut costs = Vec::new();
        for kernels in [10, 20, 40] {
            let smp = Smp::paper(kernels)
                .and_then(|s| s.designed(&DwellRequest::Auto, &system))
                .expect("designs");
            assert_eq!(
                smp.timing(&system, 1).expect("runs").never_active().count(),
                0,
                "{preset} K={kernels}: every saddle leads"
            );
            let model = Model::Smp(smp);
            let grid = saddlepath::learn::step_grid(&path, &system).expect("resamples");
            let learned = model.learn_reference(&system, &grid, 1).expect("learns");
            assert_eq!(
                learned.rank, kernels,
                "{preset} K={kernels}: every saddle's weight comes from the data"
            );
            let act = model.activations(&system, 1).expect("runs");
            let run = rollout(&system, &act, &learned.weights, &Task::reference(&path))
                .expect("rolls out");
            let c = cost::script_cost(&run, &path).expect("costs").total;
            eprintln!("{preset} K={kernels}: learned SMP cost {c:.1}");
            costs.push(c);
        }
        assert!(
            costs[0] > costs[1] && costs[1] > costs[2],
            "{preset}: costs fall with K: {costs:?}"
        );
    }
}

#[test]
fn a_dwell_too_short_for_the_step_is_an_error_that_says_so() {
    let system = TransformationSystem::default();
    for request in [DwellRequest::Uniform(0.01), DwellRequest::Uniform(0.05)] {
        match Smp::paper(10).and_then(|s| s.designed(&request, &system)) {
            Err(saddlepath::Error::UnreachableDwell { reason, .. }) => {
                assert!(reason.contains("integration step"), "{request:?}: {reason}");
            }
            other => panic!("{request:?}: expected UnreachableDwell, got {other:?}"),
        }
    }
    let thousand = Smp::paper(1000).and_then(|s| s.designed(&DwellRequest::Auto, &system));
    assert!(
        matches!(thousand, Err(saddlepath::Error::UnreachableDwell { .. })),
        "1000 saddles in 10 s at dt = 0.01: {thousand:?}"
    );
}
