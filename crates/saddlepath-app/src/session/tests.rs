//! The session's tests: commands, undo, rebuilds over frames and what each change builds.

use saddlepath::ModelKind;

use super::*;
use crate::command::Target;
use crate::fit::WeightAction;
use saddlepath::Topology;

fn session() -> Session {
    Session::with_default_document().expect("default")
}

#[test]
fn starts_on_the_learned_circle() {
    let s = session();
    assert_eq!(
        s.document().source,
        PathSource::Preset(Preset::Circle),
        "circle"
    );
    assert!(
        s.derived().smp.cost.total < 2000.0,
        "learned SMP fits: {}",
        s.derived().smp.cost.total
    );
    assert!(
        s.document().smp_weights.as_flat().iter().any(|w| *w != 0.0),
        "learned"
    );
}

#[test]
fn a_drag_is_one_undo_step() {
    let mut s = session();
    let before = s.document().clone();
    moves(&mut s, 7);
    s.end_gesture();
    assert_eq!(s.revision(), 5, "every move counts");
    assert_ne!(s.document(), &before, "changed");
    assert!(s.undo(), "undo");
    assert_eq!(s.document(), &before, "one undo restores the whole drag");
    assert!(s.redo(), "redo");
    let p = s.document().handle(ModelKind::Smp, 3);
    assert!(
        (p[0] - 0.5).abs() < 1e-12 && (p[1] - 0.2).abs() < 1e-12,
        "redo restores {p:?}"
    );
}

#[test]
fn incremental_drag_equals_a_full_rollout() {
    let mut s = session();
    s.apply(
        Command::SetHandle {
            model: ModelKind::Smp,
            kernel: 4,
            point: [0.3, -0.7],
        },
        Some(1),
    )
    .expect("valid");
    let fresh = crate::rebuild::build(s.document()).expect("builds");
    let (a, b) = (s.derived().smp.linear.rollout(), fresh.smp.linear.rollout());
    for d in 0..2 {
        for (x, y) in a.position(d).iter().zip(b.position(d)) {
            assert!((x - y).abs() < 1e-9, "incremental {x} vs full {y}");
        }
    }
    assert!(
        (s.derived().smp.cost.total - fresh.smp.cost.total).abs() < 1e-6,
        "same cost"
    );
}

/// Polls to the end with a frame budget, collecting the stage shown before each frame.
fn stages_until_done(s: &mut Session) -> Vec<String> {
    let mut stages = Vec::new();
    while s.is_busy() {
        stages.extend(s.progress().map(|p| p.stage));
        s.poll();
        assert!(stages.len() < 10_000, "never finishes");
    }
    stages
}

#[test]
fn a_design_runs_one_simulation_a_frame_and_gives_the_one_go_design() {
    let mut s = session();
    s.set_frame_budget(Some(0.001));
    let mut p = s.document().params.clone();
    p.model.kernels = 40;
    p.model.system.steps = 4000; // 40 s: 1 s a saddle
    s.apply(Command::SetParams(p), None).expect("accepted");
    let stages = stages_until_done(&mut s);
    let simulations = stages
        .iter()
        .filter(|st| *st == "SMP timing design")
        .count();
    assert!(simulations >= 2, "{stages:?}");
    let doc = s.document().clone();
    assert_eq!(
        doc.params.model.smp.timing,
        saddlepath::TimingChoice::FitDuration
    );
    let one_go = doc
        .params
        .model
        .uniform_smp()
        .expect("smp")
        .designed(&saddlepath::DwellRequest::Auto, &doc.params.model.system)
        .expect("designed");
    assert_eq!(s.derived().models().smp, one_go);
    // A design that cannot be done (0.05 s a saddle at dt = 0.01) found out over frames
    // falls back to the paper's parameters, as at once.
    let mut p = doc.params.clone();
    p.model.kernels = 200;
    p.model.system.steps = 1000;
    s.apply(Command::SetParams(p), None).expect("accepted");
    let stages = stages_until_done(&mut s);
    assert!(
        stages.iter().any(|st| st == "SMP timing design"),
        "{stages:?}"
    );
    assert_eq!(s.document().params.model.kernels, 200);
    assert_eq!(
        s.document().params.model.smp.timing,
        saddlepath::TimingChoice::Parameters
    );
    assert!(!matches!(s.status(), Status::Error(_)), "{:?}", s.status());
}

#[test]
fn an_explicit_fitted_timing_that_cannot_be_designed_is_refused_over_frames_too() {
    for budget in [None, Some(0.001)] {
        let mut s = session();
        let mut p = s.document().params.clone();
        p.model.kernels = 200;
        s.apply(Command::SetParams(p), None).expect("K = 200");
        s.finish().expect("rebuilt");
        let before = s.document().clone();
        s.set_frame_budget(budget);
        let mut p = before.params.clone();
        p.model.smp.timing = saddlepath::TimingChoice::FitDuration;
        let applied = s.apply(Command::SetParams(p), None);
        stages_until_done(&mut s);
        assert!(
            applied.is_err() || budget.is_some(),
            "without a budget the command itself fails"
        );
        assert!(matches!(s.status(), Status::Error(_)), "{:?}", s.status());
        assert_eq!(s.document(), &before, "nothing changed ({budget:?})");
    }
}

#[test]
fn an_imported_timing_is_designed_by_the_rebuild_and_refused_if_it_cannot_be() {
    let mut doc = session().document().clone();
    doc.params.model.kernels = 200;
    doc.params.model.smp.timing = saddlepath::TimingChoice::FitDuration;
    doc.dmp_weights = saddlepath::Weights::zeros(2, 200).expect("weights");
    doc.smp_weights = doc.dmp_weights.clone();
    let text = doc.to_json().expect("writes");
    // Reading the file checks the request, not its design (0.05 s a saddle is too short
    // for the paper's channel at dt = 0.01 s).
    assert!(Document::from_json(&text).is_ok(), "the file parses");
    for budget in [None, Some(0.001)] {
        let mut s = session();
        s.set_frame_budget(budget);
        let before = s.document().clone();
        let imported = s.import_json(&text);
        stages_until_done(&mut s);
        assert!(
            imported.is_err() || budget.is_some(),
            "without a budget the import itself fails"
        );
        assert!(matches!(s.status(), Status::Error(_)), "{:?}", s.status());
        assert_eq!(s.document(), &before, "nothing changed ({budget:?})");
    }
    // A designable one is designed over frames and taken.
    let mut good = doc.clone();
    good.params.model.kernels = 20;
    good.dmp_weights = saddlepath::Weights::zeros(2, 20).expect("weights");
    good.smp_weights = good.dmp_weights.clone();
    let mut s = sliced();
    s.import_json(&good.to_json().expect("writes"))
        .expect("starts");
    let stages = stages_until_done(&mut s);
    assert!(
        stages.iter().any(|stage| stage == "SMP timing design"),
        "{stages:?}"
    );
    assert_eq!(s.document().params.model.kernels, 20);
    assert_eq!(
        s.document().params.model.smp.timing,
        saddlepath::TimingChoice::FitDuration
    );
}

#[test]
fn k_200_goes_through_with_the_papers_timing_where_fitting_cannot() {
    let mut s = session();
    let mut p = s.document().params.clone();
    p.model.kernels = 200;
    s.apply(Command::SetParams(p), None)
        .expect("K = 200 is accepted");
    s.finish().expect("rebuilt");
    assert_eq!(s.document().params.model.kernels, 200);
    assert_eq!(
        s.document().params.model.smp.timing,
        saddlepath::TimingChoice::Parameters
    );
}

#[test]
fn k_1000_is_learned_in_pieces_over_frames_and_gives_the_one_go_weights() {
    let mut s = session();
    s.set_frame_budget(Some(0.001));
    let mut p = s.document().params.clone();
    p.model.kernels = 1000;
    s.apply(Command::SetParams(p), None)
        .expect("K = 1000 is accepted");
    let mut polls = 0;
    let mut progress = 0.0;
    while s.is_busy() {
        let now = s.progress().map_or(1.0, |p| p.fraction);
        assert!(now >= progress, "progress went back: {progress} -> {now}");
        progress = now;
        s.poll();
        polls += 1;
        assert!(polls < 10_000, "never finishes");
    }
    // Two activations, two views and the SMP's learning are one stage each; the paper's
    // DMP at K = 1000 (rank about 90) learns in more than its catch-up's 7 pieces.
    assert!(polls >= 12, "{polls} polls");
    assert!(s.last_longest_piece_ms() <= s.last_update_ms());
    let stage = s.last_longest_stage();
    assert!(
        ["activations", "learning", "rollout"]
            .iter()
            .any(|what| stage.ends_with(what)),
        "{stage}"
    );
    let doc = s.document().clone();
    assert_eq!(doc.params.model.kernels, 1000);
    let dmp = doc
        .params
        .model
        .models()
        .expect("models")
        .model(ModelKind::Dmp);
    let act = dmp
        .activations(&doc.params.model.system, doc.params.model.seed)
        .expect("activations");
    let one_go =
        crate::fit::learn_weights(&dmp, &act, &doc.params, &doc.trajectory).expect("learns");
    assert_eq!(doc.weights(ModelKind::Dmp), &one_go, "the same weights");
}

#[test]
fn bad_values_leave_the_last_good_state() {
    let mut s = session();
    let before = s.document().clone();
    let mut p = before.params.clone();
    p.model.kernels = 5000;
    assert!(
        s.apply(Command::SetParams(p), None).is_err(),
        "K out of range"
    );
    let mut p = before.params.clone();
    p.model.system.alpha_y = f64::NAN;
    assert!(s.apply(Command::SetParams(p), None).is_err(), "NaN");
    let mut p = before.params.clone();
    p.model.system.dt_secs = 0.5;
    p.model.system.steps = 100;
    // A huge dt makes the system unstable (a step multiplies the error by up to 1.6, so it
    // passes 1e12 within 100 steps): refused, not a NaN rollout.
    assert!(s.apply(Command::SetParams(p), None).is_err(), "unstable dt");
    let far = Command::SetHandle {
        model: ModelKind::Smp,
        kernel: 0,
        point: [1e300, 0.0],
    };
    assert!(s.apply(far, Some(3)).is_err(), "diverging weight");
    assert!(
        s.apply(Command::SetPath(vec![]), None).is_err(),
        "empty stroke"
    );
    assert!(
        s.apply(Command::SetPath(vec![[0.0, 0.0]; 4]), None)
            .is_err(),
        "one distinct point"
    );
    assert!(s.import_json("{not json").is_err(), "corrupt import");
    assert!(s.load_preset_named("square").is_err(), "unknown preset");
    assert_eq!(s.document(), &before, "nothing changed");
    assert!(
        matches!(s.status(), Status::Error(_)),
        "and the status says why"
    );
}

#[test]
fn weight_actions_set_the_targets_only() {
    let mut s = session();
    let dmp = s.document().dmp_weights.clone();
    s.apply(
        Command::Weights {
            target: Target::Smp,
            action: WeightAction::Zero,
        },
        None,
    )
    .expect("valid");
    assert!(
        s.document().smp_weights.as_flat().iter().all(|w| *w == 0.0),
        "SMP zero"
    );
    assert_eq!(s.document().dmp_weights, dmp, "DMP untouched");
    for action in [
        WeightAction::SampleEq9,
        WeightAction::Scale,
        WeightAction::Random { seed: 3 },
        WeightAction::Learn,
    ] {
        s.apply(
            Command::Weights {
                target: Target::Both,
                action,
            },
            None,
        )
        .expect("valid");
    }
    let mut p = s.document().params.clone();
    p.model.kernels = 25;
    s.apply(Command::SetParams(p), None).expect("K = 25");
    assert_eq!(
        s.document().smp_weights.kernels(),
        25,
        "re-learned with the new K"
    );
}

#[test]
fn the_fig4_table_is_the_librarys_experiment() {
    let mut s = session();
    s.apply(Command::LoadPreset(Preset::Heart), None)
        .expect("heart");
    let mut p = s.document().params.clone();
    p.model.kernels = 12;
    p.model.seed = 5;
    s.apply(Command::SetParams(p.clone()), None)
        .expect("K = 12");
    // The experiment of the models the app built (with its timing: fitted away from K = 10).
    let models = s.document().params.model.models().expect("models");
    let expected =
        saddlepath::Experiment::with_models(&p.model, models, saddlepath::CostKind::Script)
            .cost_table(&Preset::Heart.trajectory())
            .expect("the library's table");
    let table = s.derived_mut().cost_table().clone().expect("computes");
    assert_eq!(table, expected, "the same table, bit for bit");
    let bars = s.derived_mut().cost_bars().expect("bars");
    for model in &bars {
        assert_eq!(
            model.bars.len(),
            6,
            "the six rows of `saddlepath reproduce`"
        );
    }
    assert_eq!(
        bars[1].bars[5].1, expected.smp.learned,
        "the last bar is the learned weights'"
    );
    assert!(
        expected.smp.learned.total < expected.smp.zero.total,
        "learning beats zero weights"
    );
}

fn moves(s: &mut Session, gesture: GestureId) {
    for i in 1..=5 {
        let c = Command::SetHandle {
            model: ModelKind::Smp,
            kernel: 3,
            point: [0.1 * f64::from(i), 0.2],
        };
        s.apply(c, Some(gesture)).expect("valid");
    }
}

#[test]
fn a_drag_frame_builds_no_model() {
    let mut s = session();
    let before = s.build_counts();
    let revision = s.revision();
    moves(&mut s, 9);
    assert_eq!(
        s.revision(),
        revision + 5,
        "every frame changed the document"
    );
    assert_eq!(
        s.build_counts(),
        before,
        "no model and no activations built"
    );
    let mut goal = s.document().goal();
    goal[0] += 0.1;
    s.apply(Command::SetGoal(goal), None).expect("goal");
    let after_goal = s.build_counts();
    assert_eq!(
        (after_goal.models, after_goal.activations),
        (before.models, before.activations),
        "a goal move re-learns with the same models"
    );
}

#[test]
fn a_parameter_change_builds_each_model_it_touches_once() {
    let mut s = session();
    type Change = fn(&mut Params);
    // (what, change, DMP rebuilt, SMP rebuilt)
    let changes: [(&str, Change, bool, bool); 6] = [
        ("α_x", |p| p.model.dmp.alpha_x = 0.7, true, false),
        ("K", |p| p.model.kernels = 14, true, true),
        ("ν", |p| p.model.smp.nu = 1.3, false, true),
        (
            "cycle",
            |p| p.model.smp.topology = Topology::Cycle,
            false,
            true,
        ),
        (
            "widths",
            |p| p.model.dmp.widths = saddlepath::KernelWidths::Local,
            true,
            false,
        ),
        ("τ", |p| p.model.system.tau = 1.1, true, true),
    ];
    for (what, change, dmp, smp) in changes {
        let before = s.build_counts();
        let weights = [ModelKind::Dmp, ModelKind::Smp].map(|k| s.document().weights(k).clone());
        let mut p = s.document().params.clone();
        change(&mut p);
        s.apply(Command::SetParams(p.clone()), None).expect("valid");
        let after = s.build_counts();
        let built = u64::from(dmp) + u64::from(smp);
        assert_eq!(after.models - before.models, built, "{what}: models built");
        assert_eq!(
            after.activations - before.activations,
            built,
            "{what}: each rebuilt model's activations once"
        );
        for (i, (kind, touched)) in [(ModelKind::Dmp, dmp), (ModelKind::Smp, smp)]
            .into_iter()
            .enumerate()
        {
            let stages = after.stages[i] - before.stages[i];
            assert_eq!(stages > 0, touched, "{what}: {kind:?} stages {stages}");
            if !touched {
                assert_eq!(
                    s.document().weights(kind),
                    &weights[i],
                    "{what}: {kind:?} not re-learned"
                );
            }
        }
    }
    let before = s.build_counts();
    let mut p = s.document().params.clone();
    p.model.kernels = 5000;
    assert!(s.apply(Command::SetParams(p), None).is_err(), "refused");
    assert_eq!(
        s.build_counts().activations,
        before.activations,
        "nothing computed for a refused value"
    );
}

#[test]
fn a_dwell_drag_runs_no_dmp_stage() {
    let mut s = session();
    let mut p = s.document().params.clone();
    p.model.kernels = 20;
    s.apply(Command::SetParams(p), None).expect("K = 20");
    let mut view = crate::views::ViewState::default();
    let dmp = s.document().dmp_weights.clone();
    let dmp_rollout = s.derived().dmp.linear.rollout().clone();
    for (i, seconds) in [(3, 0.7), (3, 0.8), (5, 0.4)] {
        view.refresh_timing(&s);
        let before = s.build_counts();
        crate::views::timeline::set_dwell(&mut s, &view, i, seconds, Some(11)).expect("set");
        let after = s.build_counts();
        assert_eq!(after.stages[0], before.stages[0], "no DMP stage");
        assert_eq!(after.models - before.models, 1, "the SMP alone is built");
        assert!(after.stages[1] > before.stages[1], "the SMP's stages ran");
        assert_eq!(s.document().dmp_weights, dmp, "the DMP is not re-learned");
        assert_eq!(
            s.derived().dmp.linear.rollout(),
            &dmp_rollout,
            "nor rolled out"
        );
    }
    s.end_gesture();
    assert!(matches!(
        s.document().params.model.smp.timing,
        saddlepath::TimingChoice::PerSaddle(_)
    ));
}

#[test]
fn the_dmp_learns_the_same_whatever_the_smps_timing() {
    let mut s = session();
    s.apply(Command::LoadPreset(Preset::Heart), None)
        .expect("heart");
    let mut p = s.document().params.clone();
    p.model.kernels = 30;
    s.apply(Command::SetParams(p), None).expect("K = 30");
    let dmp = s.document().dmp_weights.clone();
    for timing in [
        saddlepath::TimingChoice::Parameters,
        saddlepath::TimingChoice::PerSaddle(vec![0.3; 30]),
        saddlepath::TimingChoice::FitDuration,
    ] {
        let mut p = s.document().params.clone();
        p.model.smp.timing = timing.clone();
        s.apply(Command::SetParams(p), None).expect("timing");
        // Learning both models again (the Learn button) gives the DMP the same weights.
        s.apply(
            Command::Weights {
                target: Target::Both,
                action: WeightAction::Learn,
            },
            None,
        )
        .expect("learns");
        assert_eq!(s.document().dmp_weights, dmp, "{timing:?}");
    }
}

#[test]
fn the_grid_is_shared_and_follows_k_unless_chosen() {
    use saddlepath::LearningGrid;
    let mut s = session();
    assert_eq!(
        s.document().params.model.grid,
        LearningGrid::Script,
        "K = 10"
    );
    let mut p = s.document().params.clone();
    p.model.kernels = 30;
    s.apply(Command::SetParams(p), None).expect("K = 30");
    assert_eq!(
        s.document().params.model.grid,
        LearningGrid::Steps,
        "K = 30"
    );
    // A grid change is both models': both re-learn.
    let before = s.build_counts();
    let weights = [ModelKind::Dmp, ModelKind::Smp].map(|k| s.document().weights(k).clone());
    let mut p = s.document().params.clone();
    p.model.grid = LearningGrid::Script;
    s.apply(Command::SetParams(p), None)
        .expect("the script's grid");
    let after = s.build_counts();
    assert_eq!(after.models, before.models, "no model built");
    for (i, kind) in [ModelKind::Dmp, ModelKind::Smp].into_iter().enumerate() {
        assert!(after.stages[i] > before.stages[i], "{kind:?} re-learned");
        assert_ne!(s.document().weights(kind), &weights[i], "{kind:?}");
    }
    // Chosen, it stays when K changes.
    let mut p = s.document().params.clone();
    p.model.kernels = 40;
    s.apply(Command::SetParams(p), None).expect("K = 40");
    assert_eq!(s.document().params.model.grid, LearningGrid::Script, "kept");
}

#[test]
fn designs_are_remembered_by_the_derived_state() {
    let mut s = session();
    let mut p = s.document().params.clone();
    p.model.kernels = 12;
    s.apply(Command::SetParams(p), None).expect("K = 12");
    let fitted = s.derived().models().smp.clone();
    let designs = s.build_counts().designs;
    assert!(designs >= 1, "fitted at K = 12");
    // A DMP change or the gains keep the SMP and design nothing.
    let mut p = s.document().params.clone();
    p.model.dmp.alpha_x = 0.9;
    p.model.system.alpha_y = 6.0;
    s.apply(Command::SetParams(p), None).expect("DMP and gains");
    assert_eq!(s.build_counts().designs, designs, "nothing designed");
    assert_eq!(s.derived().models().smp, fitted);
    // Away and back: the design is found among the remembered ones.
    let back = s.document().params.clone();
    let mut p = back.clone();
    p.model.smp.timing = saddlepath::TimingChoice::Parameters;
    s.apply(Command::SetParams(p), None)
        .expect("the parameters");
    s.apply(Command::SetParams(back), None)
        .expect("fitted again");
    assert_eq!(s.build_counts().designs, designs, "remembered");
    assert_eq!(s.derived().models().smp, fitted, "the same design");
    // An SMP change designs again.
    let mut p = s.document().params.clone();
    p.model.smp.nu = 1.3;
    s.apply(Command::SetParams(p), None).expect("ν");
    assert_eq!(s.build_counts().designs, designs + 1, "designed again");
}

/// Both models' weights learned from scratch for the session's document and models.
fn learned_from_scratch(s: &Session) -> [saddlepath::Weights; 2] {
    let doc = s.document();
    [ModelKind::Dmp, ModelKind::Smp].map(|kind| {
        let model = s.derived().models().model(kind);
        let act = s.derived().model(kind).activations();
        crate::fit::learn_weights(&model, act, &doc.params, &doc.trajectory).expect("learns")
    })
}

#[test]
fn the_gains_or_the_goal_changed_reuse_the_activations_and_the_learning_factors() {
    // The pivoted QR at the paper's widths, and the DMP's banded problem of local widths.
    the_gains_or_the_goal_changed_reuse_the_factors_of(|p| p.model.kernels = 100);
    the_gains_or_the_goal_changed_reuse_the_factors_of(|p| {
        p.model.kernels = 300;
        p.model.dmp.widths = saddlepath::KernelWidths::Local;
        p.learner = crate::document::Learner::Ridge;
    });
}

fn the_gains_or_the_goal_changed_reuse_the_factors_of(setting: fn(&mut Params)) {
    let mut s = session();
    let mut p = s.document().params.clone();
    setting(&mut p);
    s.apply(Command::SetParams(p), None).expect("the setting");
    assert!(
        s.derived().factored(ModelKind::Dmp).is_some()
            && s.derived().factored(ModelKind::Smp).is_some(),
        "the pivoted QR and the banded QR keep their factors"
    );
    let params = |change: fn(&mut Params)| {
        move |s: &Session| {
            let mut p = s.document().params.clone();
            change(&mut p);
            Command::SetParams(p)
        }
    };
    let goal = |s: &Session| {
        let mut goal = s.document().goal();
        goal[0] += 0.2;
        Command::SetGoal(goal)
    };
    type Change = Box<dyn Fn(&Session) -> Command>;
    let changes: [(&str, Change, u64); 4] = [
        ("α_y", Box::new(params(|p| p.model.system.alpha_y = 4.5)), 0),
        ("β_y", Box::new(params(|p| p.model.system.beta_y = 1.5)), 0),
        ("goal", Box::new(goal), 0),
        ("τ", Box::new(params(|p| p.model.system.tau = 1.2)), 2),
    ];
    for (what, change, factorised) in changes {
        let before = s.build_counts();
        s.apply(change(&s), None).expect("applies");
        let after = s.build_counts();
        assert_eq!(
            after.factorisations - before.factorisations,
            factorised,
            "{what}: factorisations"
        );
        assert_eq!(
            after.refits - before.refits,
            2 - factorised,
            "{what}: refits"
        );
        if what != "goal" {
            assert_eq!(
                after.activations - before.activations,
                factorised,
                "{what}: activations computed only when τ changed"
            );
        }
        let scratch = learned_from_scratch(&s);
        assert_eq!(s.document().weights(ModelKind::Dmp), &scratch[0], "{what}");
        assert_eq!(s.document().weights(ModelKind::Smp), &scratch[1], "{what}");
        // The rollouts are the weights' own on the activations of the new parameters.
        let fresh = crate::rebuild::build(s.document()).expect("builds");
        for kind in [ModelKind::Dmp, ModelKind::Smp] {
            assert_eq!(
                s.derived().model(kind).linear.rollout(),
                fresh.model(kind).linear.rollout(),
                "{what}: {kind:?} rollout"
            );
        }
    }
}

/// Each model's rank, learned from scratch for the session's document and models.
fn ranks_from_scratch(s: &Session) -> [usize; 2] {
    let doc = s.document();
    [ModelKind::Dmp, ModelKind::Smp].map(|kind| {
        let model = s.derived().models().model(kind);
        let act = s.derived().model(kind).activations();
        crate::fit::WeightsInPieces::start(&model, act, &doc.params, &doc.trajectory, None)
            .and_then(saddlepath::Resumable::finish)
            .expect("learns")
            .rank
    })
}

#[test]
fn the_last_learnings_rank_is_shown_while_the_models_are_the_ones_it_learned() {
    let mut s = session();
    let ranks =
        |s: &Session| [ModelKind::Dmp, ModelKind::Smp].map(|kind| s.derived().learned_rank(kind));
    let mut p = s.document().params.clone();
    p.model.kernels = 100;
    s.apply(Command::SetParams(p), None).expect("K = 100");
    let [dmp, smp] = ranks_from_scratch(&s);
    assert_eq!(ranks(&s), [Some(dmp), Some(smp)]);
    assert!(
        dmp < 100,
        "the paper's widths overlap at K = 100: rank {dmp}"
    );
    // A goal move re-learns on the same design matrices: the same ranks.
    let mut goal = s.document().goal();
    goal[0] += 0.2;
    s.apply(Command::SetGoal(goal), None).expect("goal");
    assert_eq!(ranks(&s), [Some(dmp), Some(smp)], "after the goal moved");
    // Local widths and the ridge: a full-rank problem.
    let mut p = s.document().params.clone();
    p.model.dmp.widths = saddlepath::KernelWidths::Local;
    p.learner = crate::document::Learner::Ridge;
    s.apply(Command::SetParams(p), None).expect("local widths");
    assert_eq!(ranks(&s)[0], Some(100), "the ridge learner at local widths");
    let smp_rank = ranks(&s)[1].expect("the SMP learned too");
    // Other models not learned: no rank to show.
    let mut p = s.document().params.clone();
    p.relearn = false;
    s.apply(Command::SetParams(p), None)
        .expect("no re-learning");
    let mut p = s.document().params.clone();
    p.model.dmp.alpha_x = 0.7;
    s.apply(Command::SetParams(p), None).expect("α_x");
    assert_eq!(ranks(&s)[0], None, "a DMP the last learning did not see");
    assert_eq!(
        ranks(&s)[1],
        Some(smp_rank),
        "the SMP is still the one it learned"
    );
}

/// A session whose budget is so small that each call runs one stage of a change.
fn sliced() -> Session {
    let mut s = session();
    s.set_frame_budget(Some(1e-6));
    s
}

fn big(s: &Session) -> Params {
    let mut p = s.document().params.clone();
    p.model.kernels = 150;
    p.model.system.steps = 6000;
    p
}

#[test]
fn a_long_change_is_spread_over_frames_and_ends_as_at_once() {
    let mut s = sliced();
    let before = s.document().clone();
    s.apply(Command::SetParams(big(&s)), None)
        .expect("accepted");
    assert!(s.is_busy(), "not done within one call");
    let progress = s.progress().expect("progress is shown");
    assert!(progress.fraction < 1.0, "{progress:?}");
    assert_eq!(s.document(), &before, "the last good state stays meanwhile");
    let mut frames = 1;
    let mut last = progress.fraction;
    while s.poll() {
        frames += 1;
        let now = s.progress().map_or(1.0, |p| p.fraction);
        assert!(now >= last || now == 0.0, "progress goes forward");
        last = now;
        assert!(frames < 1000, "finishes");
    }
    assert!(frames > 2, "took several frames: {frames}");
    assert!(s.progress().is_none(), "no progress shown when done");
    let mut at_once = session();
    at_once
        .apply(Command::SetParams(big(&at_once)), None)
        .expect("valid");
    assert_eq!(s.document(), at_once.document(), "the same document");
    for kind in [ModelKind::Dmp, ModelKind::Smp] {
        assert_eq!(
            s.derived().model(kind).cost,
            at_once.derived().model(kind).cost,
            "the same {kind:?} cost"
        );
    }
    assert!(s.undo(), "one undo step");
    s.finish().expect("restores");
    assert_eq!(s.document(), &before, "back");
}

#[test]
fn a_slow_drag_keeps_only_its_latest_move_waiting() {
    let mut s = sliced();
    let before = s.document().clone();
    let mut last = before.params.clone();
    for i in 0..20 {
        last = big(&s);
        last.model.dmp.alpha_x = 0.5 + 0.01 * f64::from(i);
        s.apply(Command::SetParams(last.clone()), Some(4))
            .expect("accepted");
        let p = s.progress().expect("busy");
        assert!(p.queued <= 1, "one move waits at most: {p:?}");
    }
    s.end_gesture();
    s.finish().expect("catches up");
    assert_eq!(s.document().params, last, "the last move wins");
    assert!(s.undo(), "undo");
    s.finish().expect("restores");
    assert_eq!(s.document(), &before, "the whole drag is one undo step");
}

#[test]
fn undo_during_a_long_change_cancels_it() {
    let mut s = sliced();
    let before = s.document().clone();
    s.apply(Command::SetParams(big(&s)), None)
        .expect("accepted");
    assert!(s.is_busy(), "working");
    assert!(s.undo(), "cancels");
    assert!(!s.is_busy(), "nothing left");
    assert_eq!(s.document(), &before, "unchanged");
    assert!(!s.history().can_undo(), "and nothing was recorded");
}

#[test]
fn json_restores_the_same_session_state() {
    let mut s = session();
    s.apply(
        Command::SetHandle {
            model: ModelKind::Smp,
            kernel: 2,
            point: [0.123, 0.456],
        },
        Some(1),
    )
    .expect("valid");
    let json = s.document().to_json().expect("json");
    let restored = Session::new(Document::from_json(&json).expect("reads")).expect("opens");
    assert_eq!(restored.document(), s.document(), "same document");
    assert_eq!(
        restored.derived().smp.cost.total.to_bits(),
        crate::rebuild::build(s.document())
            .expect("b")
            .smp
            .cost
            .total
            .to_bits(),
        "same cost"
    );
}
