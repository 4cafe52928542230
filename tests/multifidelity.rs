//! The multi-fidelity search on toy pairs of models with known answers: a cheap function and a
//! shifted, scaled "truth".
use magswim::optimize::multifidelity::{Ending, Models, MultiFidelity, Role, Run, Settings};
use magswim::optimize::problem::{Evaluator, Outcome};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Maximize −a((x − cx)² + (y − cy)²) + b subject to x + y ≤ s on [0, 1]².
struct Bowl {
    a: f64,
    b: f64,
    center: (f64, f64),
    sum: f64,
    /// Sets the flag after this many evaluations (a kill mid-round).
    interrupt_after: Option<(usize, Arc<AtomicBool>)>,
    count: AtomicUsize,
}

fn bowl(a: f64, b: f64, center: (f64, f64), sum: f64) -> Bowl {
    Bowl {
        a,
        b,
        center,
        sum,
        interrupt_after: None,
        count: AtomicUsize::new(0),
    }
}

impl Evaluator for Bowl {
    fn constraint_names(&self) -> Vec<String> {
        vec!["sum".into()]
    }
    fn evaluate(&self, x: &[f64]) -> anyhow::Result<Outcome> {
        let n = self.count.fetch_add(1, Ordering::SeqCst) + 1;
        if let Some((after, flag)) = &self.interrupt_after
            && n >= *after
        {
            flag.store(true, Ordering::SeqCst);
        }
        let c = self.sum - x[0] - x[1];
        let (cx, cy) = self.center;
        Ok(Outcome {
            objective: self.b - self.a * ((x[0] - cx).powi(2) + (x[1] - cy).powi(2)),
            constraints: vec![c],
            feasible: c >= 0.0,
            status: None,
        })
    }
}

/// The cheap model: its constrained optimum is its unconstrained one, (0.3, 0.3).
fn cheap() -> Arc<dyn Evaluator> {
    Arc::new(bowl(1.0, 0.0, (0.3, 0.3), 1.0))
}

/// The truth: twice as curved, shifted by +0.5, centred at (0.8, 0.7), with the tighter
/// constraint x + y ≤ 0.9. Its constrained optimum is the projection of (0.8, 0.7) onto
/// x + y = 0.9: (0.5, 0.4), objective 0.5 − 2(0.09 + 0.09) = 0.14.
fn truth() -> Bowl {
    bowl(2.0, 0.5, (0.8, 0.7), 0.9)
}

fn settings() -> Settings {
    Settings::new(vec![0.0, 0.0], vec![1.0, 1.0], 60)
}

fn run(search: &mut MultiFidelity, models: &Models, file: Option<&std::path::Path>) -> Run {
    search
        .run(models, file, &AtomicBool::new(false), &|| {}, &|_| {})
        .unwrap()
}

fn models(full: Bowl) -> Models {
    Models {
        cheap: cheap(),
        full: Arc::new(full),
        batch: None,
        final_check: None,
    }
}

/// From (0.1, 0.1) the search ends confirmed at the truth's constrained optimum (0.5, 0.4),
/// not at the cheap model's (0.3, 0.3), within 0.02 in x and 2 % in the objective.
#[test]
fn ends_at_the_truths_constrained_optimum() {
    let m = models(truth());
    let mut s = MultiFidelity::new(settings(), vec![vec![0.1, 0.1]]).unwrap();
    assert_eq!(run(&mut s, &m, None), Run::Ended);
    let best = s.best().unwrap();
    assert!(
        matches!(s.end, Some(Ending::Confirmed(_))),
        "{:?} after {} full runs",
        s.end,
        s.records.len()
    );
    let (x, f) = (&best.x, best.full.objective);
    assert!(
        (x[0] - 0.5).abs() < 0.02 && (x[1] - 0.4).abs() < 0.02,
        "ended at {x:?}"
    );
    assert!((f - 0.14).abs() < 0.02 * 0.14, "objective {f}");
    assert!(best.full.feasible);
    // A gradient run better on the full model than the round's incumbent becomes the incumbent
    // (the toy's budget always holds the next round).
    let mut before = 0; // the one start
    for round in &s.rounds {
        let best_gradient = s
            .records
            .iter()
            .enumerate()
            .filter(|(_, r)| r.round == round.round && r.role == Role::Gradient)
            .max_by(|a, b| a.1.full.objective.total_cmp(&b.1.full.objective));
        if let Some((k, r)) = best_gradient
            && r.full.feasible
            && r.full.objective > s.records[before].full.objective
        {
            assert_eq!(
                round.step, "moved to a gradient run",
                "round {}",
                round.round
            );
            assert_eq!(round.incumbent, k, "round {}", round.round);
        }
        before = round.incumbent;
    }
    let moves = s
        .rounds
        .iter()
        .filter(|r| r.step == "moved to a gradient run")
        .count();
    println!(
        "{x:?} {f}: {} full runs, {} cheap, {} rounds ({moves} moved to a gradient run)",
        s.records.len(),
        s.cheap_evaluations,
        s.rounds.len()
    );
}

/// A truth infeasible everywhere can never be confirmed: the search ends unconfirmed within
/// its budget.
#[test]
fn an_unconfirmable_problem_ends_unconfirmed() {
    let m = models(bowl(2.0, 0.5, (0.8, 0.7), -1.0));
    let mut s = MultiFidelity::new(settings(), vec![vec![0.1, 0.1]]).unwrap();
    assert_eq!(run(&mut s, &m, None), Run::Ended);
    assert!(matches!(s.end, Some(Ending::Unconfirmed(_))), "{:?}", s.end);
    assert!(s.full_evaluations() <= 60);
}

/// A final check that fails keeps the search from confirming.
#[test]
fn a_failed_final_check_is_unconfirmed() {
    let mut m = models(truth());
    m.final_check = Some(Arc::new(bowl(0.0, 0.0, (0.0, 0.0), -1.0)));
    let mut s = MultiFidelity::new(settings(), vec![vec![0.1, 0.1]]).unwrap();
    run(&mut s, &m, None);
    match &s.end {
        Some(Ending::Unconfirmed(why)) => assert!(why.contains("final check"), "{why}"),
        e => panic!("{e:?}"),
    }
}

/// Interrupted after the fifth full-model run (mid-round) and resumed from its file, the search
/// ends at the same point with the same full-model runs as one uninterrupted search.
#[test]
fn resume_after_a_kill_mid_round_gives_the_same_answer() {
    let whole = {
        let m = models(truth());
        let mut s = MultiFidelity::new(settings(), vec![vec![0.1, 0.1]]).unwrap();
        run(&mut s, &m, None);
        s
    };
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("multifidelity.json");
    let flag = Arc::new(AtomicBool::new(false));
    let mut killed = truth();
    killed.interrupt_after = Some((5, flag.clone()));
    let m = models(killed);
    let mut s = MultiFidelity::new(settings(), vec![vec![0.1, 0.1]]).unwrap();
    let first = s.run(&m, Some(&file), &flag, &|| {}, &|_| {}).unwrap();
    assert_eq!(first, Run::Interrupted);
    let done_before = s.records.len();
    assert!(done_before >= 5 && done_before < whole.records.len());
    let mut resumed = MultiFidelity::load(&file).unwrap().unwrap();
    assert_eq!(resumed.records.len(), done_before, "finished runs are kept");
    run(&mut resumed, &models(truth()), Some(&file));
    assert_eq!(resumed.end, whole.end);
    assert_eq!(resumed.records.len(), whole.records.len());
    assert_eq!(resumed.best().unwrap().x, whole.best().unwrap().x);
}

/// The cheap model with a margin only it has, x ≤ limit (as the surrogate's stability is in
/// the rounds: the full model checks it only at the end).
struct CheapWithOwnMargin(Bowl, f64);

impl Evaluator for CheapWithOwnMargin {
    fn constraint_names(&self) -> Vec<String> {
        vec!["sum".into(), "own".into()]
    }
    fn evaluate(&self, x: &[f64]) -> anyhow::Result<Outcome> {
        let mut o = self.0.evaluate(x)?;
        o.constraints.push(self.1 - x[0]);
        o.feasible &= x[0] <= self.1;
        Ok(o)
    }
}

/// A gradient run that swims better on the full model but breaks a margin only the surrogate
/// has never becomes the incumbent: every incumbent keeps x ≤ 0.45, and the search ends at the
/// truth's optimum under it, (0.45, 0.45) (objective 0.5 − 2(0.1225 + 0.0625) = 0.13).
#[test]
fn a_gradient_run_breaking_a_surrogate_only_margin_is_not_adopted() {
    let m = Models {
        cheap: Arc::new(CheapWithOwnMargin(bowl(1.0, 0.0, (0.3, 0.3), 1.0), 0.45)),
        ..models(truth())
    };
    let mut s = MultiFidelity::new(settings(), vec![vec![0.1, 0.1]]).unwrap();
    assert_eq!(run(&mut s, &m, None), Run::Ended);
    for round in &s.rounds {
        let x = &s.records[round.incumbent].x;
        assert!(
            x[0] <= 0.45 + 1e-12,
            "round {}: incumbent at {x:?}",
            round.round
        );
    }
    // The case arose: a gradient run past the margin beat the optimum under it.
    assert!(
        s.records
            .iter()
            .any(|r| { r.role == Role::Gradient && r.x[0] > 0.45 && r.full.objective > 0.13 })
    );
    let best = s.best().unwrap();
    assert!(matches!(s.end, Some(Ending::Confirmed(_))), "{:?}", s.end);
    assert!(
        (best.full.objective - 0.13).abs() < 0.02 * 0.13,
        "{:?}",
        best.x
    );
}

/// A final check that finds the cheap model's own margin met everywhere (margin 1).
struct OwnMetEverywhere;

impl Evaluator for OwnMetEverywhere {
    fn constraint_names(&self) -> Vec<String> {
        vec!["own".into()]
    }
    fn evaluate(&self, _: &[f64]) -> anyhow::Result<Outcome> {
        Ok(Outcome {
            objective: 0.0,
            constraints: vec![1.0],
            feasible: true,
            status: None,
        })
    }
}

/// When the final check (the full model's verdict on the margins only the surrogate has in the
/// rounds) finds the vetoed gradient run fine, the run is adopted and the margin corrected
/// there: the search ends confirmed at the truth's optimum (0.5, 0.4), past the cheap model's
/// x ≤ 0.35.
#[test]
fn a_gradient_run_the_final_check_clears_is_adopted() {
    let m = Models {
        cheap: Arc::new(CheapWithOwnMargin(bowl(1.0, 0.0, (0.3, 0.3), 1.0), 0.35)),
        final_check: Some(Arc::new(OwnMetEverywhere)),
        ..models(truth())
    };
    let mut s = MultiFidelity::new(settings(), vec![vec![0.1, 0.1]]).unwrap();
    assert_eq!(run(&mut s, &m, None), Run::Ended);
    assert!(matches!(s.end, Some(Ending::Confirmed(_))), "{:?}", s.end);
    let best = s.best().unwrap();
    let x = &best.x;
    assert!(
        (x[0] - 0.5).abs() < 0.02 && (x[1] - 0.4).abs() < 0.02,
        "ended at {x:?}"
    );
    assert!(
        s.rounds
            .iter()
            .any(|r| r.step == "moved to a gradient run the full model checked")
    );
}

/// A final check whose margin is x ≤ 0.35, where the cheap model sees none (x ≤ 1).
struct OwnBelow(f64);

impl Evaluator for OwnBelow {
    fn constraint_names(&self) -> Vec<String> {
        vec!["own".into()]
    }
    fn evaluate(&self, x: &[f64]) -> anyhow::Result<Outcome> {
        let c = self.0 - x[0];
        Ok(Outcome {
            objective: 0.0,
            constraints: vec![c],
            feasible: c >= 0.0,
            status: None,
        })
    }
}

/// A failed final check does not end a search that has budget left: the failed margin is
/// corrected at the incumbent and the search trades objective for it, ending confirmed at the
/// truth's optimum under the check's margin x ≤ 0.35: (0.35, 0.55), objective
/// 0.5 − 2(0.2025 + 0.0225) = 0.05.
#[test]
fn a_failed_final_check_moves_the_search_to_where_the_check_holds() {
    let m = Models {
        cheap: Arc::new(CheapWithOwnMargin(bowl(1.0, 0.0, (0.3, 0.3), 1.0), 1.0)),
        final_check: Some(Arc::new(OwnBelow(0.35))),
        ..models(truth())
    };
    let mut s = MultiFidelity::new(settings(), vec![vec![0.1, 0.1]]).unwrap();
    assert_eq!(run(&mut s, &m, None), Run::Ended);
    assert!(matches!(s.end, Some(Ending::Confirmed(_))), "{:?}", s.end);
    assert!(
        s.rounds
            .iter()
            .any(|r| r.step.starts_with("final check failed"))
    );
    let best = s.best().unwrap();
    let x = &best.x;
    assert!(
        (x[0] - 0.35).abs() < 0.02 && (x[1] - 0.55).abs() < 0.02,
        "ended at {x:?}"
    );
    assert!((best.full.objective - 0.05).abs() < 0.1 * 0.05);
}
