use super::*;
use crate::document::{Params, PathSource};
use saddlepath::Preset;

/// The circle with a straight branch leaving it outwards at its middle point.
pub(crate) fn circle_with_branch() -> Document {
    let mut doc = Document::unlearned(
        PathSource::Preset(Preset::Circle),
        Preset::Circle.trajectory(),
        Params::default(),
    )
    .expect("valid");
    let at = doc.trajectory.len() / 2;
    let p = doc.trajectory.point(at);
    let (x, y) = (p[0], p[1]);
    let points: Vec<[f64; 2]> = (0..20)
        .map(|i| {
            let s = 1.0 + 0.06 * f64::from(i);
            [x * s, y * s]
        })
        .collect();
    doc.routes = Some(Branch { at, points });
    doc
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[test]
fn both_routes_are_learned_and_each_run_ends_at_its_own_end() {
    let doc = circle_with_branch();
    let derived = crate::rebuild::build(&doc).expect("builds");
    let view = derived.routes.as_ref().expect("a branch gives routes");
    let k = doc.params.kernels();
    let s = view.network.branch_saddle;
    assert!(s + 1 < k, "branch saddle {s}");
    assert_eq!(
        view.network.smp.kernels(),
        k + (k - 1 - s),
        "the branch's saddles"
    );
    assert_eq!(view.weights.kernels(), view.network.smp.kernels());
    for r in 0..2 {
        assert_eq!(view.runs[r].taken, Some(r), "route {}", r + 1);
        assert!(
            view.runs[r].saddles.starts_with(&view.network.routes[r]),
            "route {} passes its saddles: {:?}",
            r + 1,
            view.runs[r].saddles
        );
    }
    let steps = doc.params.model.system.steps;
    let ends = [
        doc.goal(),
        *doc.routes
            .as_ref()
            .and_then(|b| b.points.last())
            .expect("points"),
    ];
    let size = 2.0; // the circle's extent
    for r in 0..2 {
        let end = view.runs[r].position(steps);
        let own = distance(end, ends[r]);
        let other = distance(end, ends[1 - r]);
        assert!(own < 0.1 * size, "route {} ends {own} from its end", r + 1);
        assert!(own < other, "route {} ends nearer its own end", r + 1);
    }
    // The shared part is shared: both runs agree until the routes part.
    let before = view.branch_step.min(view.part_step);
    for step in 0..before {
        let d = distance(view.runs[0].position(step), view.runs[1].position(step));
        assert!(
            d < 1e-2,
            "step {step}: the runs differ by {d} before the branch"
        );
    }
    assert!(
        view.branch_step < view.part_step && view.part_step <= view.deadline_step + 200,
        "branch {} part {} deadline {}",
        view.branch_step,
        view.part_step,
        view.deadline_step
    );
}

#[test]
fn a_decision_before_the_deadline_takes_its_route_and_a_late_one_is_refused() {
    let doc = circle_with_branch();
    let derived = crate::rebuild::build(&doc).expect("builds");
    let view = derived.routes.as_ref().expect("routes");
    let mut d = Decisions::default();
    d.sync(derived.generation, Some(view));
    assert_eq!(d.taken(), Some(0), "route 1 by default");
    d.decide(view, 1, view.deadline_step).expect("in time");
    assert_eq!(d.taken(), Some(1));
    d.decide(view, 0, view.branch_step)
        .expect("back to route 1, in time");
    assert_eq!(d.taken(), Some(0));
    let before = d.clone();
    let late = d.decide(view, 1, view.deadline_step + 1);
    assert!(
        matches!(&late, Err(AppError::Invalid(m)) if m.contains("too late")),
        "{late:?}"
    );
    assert_eq!(d, before, "a refused decision changes nothing");
    assert!(d.decide(view, 2, 0).is_err(), "route 3");
    assert_eq!(d, before);
}

#[test]
fn a_branch_point_is_on_the_path_past_the_start() {
    let path = Preset::Circle.trajectory();
    let p = path.point(10);
    assert_eq!(branch_point(&path, [p[0], p[1]], 0.01), Some(10));
    let q = path.point(0);
    assert_eq!(
        branch_point(&path, [q[0], q[1]], 1e-9),
        None,
        "the first point is not a branch point"
    );
    assert_eq!(branch_point(&path, [50.0, 50.0], 0.1), None, "off the path");
}

#[test]
fn bad_branches_are_refused() {
    let doc = circle_with_branch();
    let n = doc.trajectory.len();
    let mut b = doc.routes.clone().expect("branch");
    b.at = n - 2;
    assert!(b.check(&doc.trajectory).is_err(), "at the end");
    b.at = 0;
    assert!(b.check(&doc.trajectory).is_err(), "at the start");
    b.at = 5;
    b.points = vec![[0.0, f64::NAN], [1.0, 1.0]];
    assert!(b.check(&doc.trajectory).is_err(), "NaN");
    let mut cycle = doc.clone();
    cycle.params.model.smp.topology = Topology::Cycle;
    assert!(
        crate::rebuild::build(&cycle).is_err(),
        "a cycle has no branch"
    );
}

#[test]
fn a_branch_round_trips_in_version_4_and_version_3_files_still_load_without_one() {
    let doc = circle_with_branch();
    let text = doc.to_json().expect("writes");
    assert!(text.contains("\"version\": 4") && text.contains("\"routes\""));
    assert_eq!(Document::from_json(&text).expect("reads"), doc, "exact");
    let compact = doc.to_json_compact().expect("a link");
    assert_eq!(Document::from_json(&compact).expect("reads"), doc, "a link");
    // Version 3: the same without routes loads as one route; with routes it is refused.
    let mut plain = doc.clone();
    plain.routes = None;
    let v3 = plain
        .to_json()
        .expect("writes")
        .replacen("\"version\": 4", "\"version\": 3", 1);
    assert_eq!(Document::from_json(&v3).expect("version 3 loads"), plain);
    let v3_routes = text.replacen("\"version\": 4", "\"version\": 3", 1);
    assert!(
        Document::from_json(&v3_routes).is_err(),
        "routes need version 4"
    );
    // A branch that does not fit the path is refused with the file.
    let mut file: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    file["routes"]["branch"]["at"] = serde_json::json!(0);
    assert!(
        Document::from_json(&file.to_string()).is_err(),
        "at the start"
    );
    file["routes"]["branch"]["at"] = serde_json::json!(5);
    file["routes"]["branch"]["extra"] = serde_json::json!(1);
    assert!(
        Document::from_json(&file.to_string()).is_err(),
        "unknown field"
    );
}

#[test]
fn branch_commands_are_undoable_and_a_new_path_drops_the_branch() {
    use crate::command::Command;
    use crate::session::{Session, Status};
    let mut session = Session::with_default_document().expect("default");
    let plain = session.document().clone();
    let branch = circle_with_branch().routes.expect("branch");
    session
        .apply(Command::SetBranch(branch.clone()), None)
        .expect("learned");
    assert_eq!(session.document().routes.as_ref(), Some(&branch));
    assert!(session.derived().routes.is_some());
    let with = session.document().clone();
    // The DMP and the one-route SMP are unchanged: the network is learned beside them.
    assert_eq!(with.dmp_weights, plain.dmp_weights);
    assert_eq!(with.smp_weights, plain.smp_weights);
    assert!(session.undo());
    assert_eq!(session.document(), &plain);
    assert!(session.derived().routes.is_none());
    assert!(session.redo());
    assert_eq!(session.document(), &with);
    assert!(session.derived().routes.is_some());
    // Bad input: nothing changes, the status line says why.
    let mut bad = branch.clone();
    bad.at = 0;
    assert!(session.apply(Command::SetBranch(bad), None).is_err());
    assert_eq!(session.document(), &with);
    assert!(matches!(session.status(), Status::Error(m) if m.starts_with("Branch refused")));
    session.apply(Command::RemoveBranch, None).expect("removed");
    assert!(session.document().routes.is_none());
    assert!(
        session.apply(Command::RemoveBranch, None).is_err(),
        "nothing to remove"
    );
    session
        .apply(Command::SetBranch(branch), None)
        .expect("again");
    session
        .apply(
            Command::SetPath(vec![
                [0.0, 0.0],
                [0.5, 0.2],
                [1.0, 0.0],
                [1.5, 0.3],
                [2.0, 0.0],
            ]),
            None,
        )
        .expect("a new path");
    assert!(
        session.document().routes.is_none() && session.derived().routes.is_none(),
        "a branch belongs to the path it left"
    );
}

#[test]
fn a_change_that_leaves_the_branch_alone_keeps_its_learning() {
    use crate::command::Command;
    use crate::session::Session;
    let mut session = Session::new(circle_with_branch()).expect("a session");
    let first = session.derived().routes.clone().expect("routes");
    // The DMP's α_x: nothing of the routes depends on it.
    let mut params = session.document().params.clone();
    params.model.dmp.alpha_x *= 1.5;
    session
        .apply(Command::SetParams(params), None)
        .expect("applies");
    let kept = session.derived().routes.clone().expect("routes");
    assert_eq!(kept, first, "kept as they were");
    // The goal moves the first route's end: learned again.
    session
        .apply(Command::SetGoal([0.1, 0.05]), None)
        .expect("moves");
    let moved = session.derived().routes.clone().expect("routes");
    assert_ne!(moved.weights, first.weights, "re-learned");
    // K beyond the branch's limit is refused, with the branch kept.
    let mut params = session.document().params.clone();
    params.model.kernels = MAX_BRANCH_KERNELS + 1;
    assert!(session.apply(Command::SetParams(params), None).is_err());
    assert!(session.document().routes.is_some());
}

#[test]
fn moving_a_branchs_end_bends_its_stroke_from_the_branch_point() {
    let doc = circle_with_branch();
    let branch = doc.routes.clone().expect("a branch");
    let moved = branch.with_end_moved([0.3, -0.2]);
    assert_eq!(moved.at, branch.at);
    assert_eq!(moved.points.len(), branch.points.len());
    assert_eq!(
        moved.points[0], branch.points[0],
        "it still leaves the path there"
    );
    let (end, was) = (moved.end().expect("an end"), branch.end().expect("an end"));
    assert!((end[0] - was[0] - 0.3).abs() < 1e-12 && (end[1] - was[1] + 0.2).abs() < 1e-12);
    // Half-way along the stroke, half the move.
    let j = (branch.points.len() - 1) / 2;
    let u = j as f64 / (branch.points.len() - 1) as f64;
    assert!((moved.points[j][0] - branch.points[j][0] - 0.3 * u).abs() < 1e-12);
    // The moved branch is learned, and route 2 ends near its new end.
    let mut doc = doc;
    doc.routes = Some(moved);
    let derived = crate::rebuild::build(&doc).expect("builds");
    let view = derived.routes.as_ref().expect("a branch gives routes");
    assert!(distance(*view.runs[1].positions.last().expect("a run"), end) < 0.05);
}
