//! Coupled free-wake runs with the tree code at its default tolerance against direct summation
//! (issue 9 acceptance check): lift and tip deflection histories agree to 1e-6 relative. The
//! rigid cases (rect-ar8, a HALE-like half wing) are checked in nansi-uvlm's tree_runs.rs.

use nansi::analysis::run::{run, Silent};
use nansi::Case;

/// Largest difference of `column` between two runs over the history, relative to the largest
/// |value| of the direct run.
fn relative_difference(direct: &[f64], tree: &[f64]) -> f64 {
    assert_eq!(direct.len(), tree.len());
    let scale = direct.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(
        scale > 0.0,
        "the channel never leaves zero: the check would be empty"
    );
    direct
        .iter()
        .zip(tree)
        .map(|(d, t)| (d - t).abs() / scale)
        .fold(0.0, f64::max)
}

fn tree_against_direct(mut case: Case, name: &str) {
    case.set("wake.induction", "direct").unwrap();
    let direct = run(&case, &mut Silent).unwrap();
    case.set("wake.induction", "tree").unwrap();
    let tree = run(&case, &mut Silent).unwrap();
    assert!(direct.stop.completed && tree.stop.completed);
    for channel in ["lift_N", "tip_uz_m"] {
        let d = direct.history.column(channel).unwrap();
        let t = tree.history.column(channel).unwrap();
        let diff = relative_difference(&d, &t);
        println!(
            "{name}: largest relative {channel} difference tree vs direct {diff:.2e} over {} rows",
            d.len()
        );
        assert!(diff < 1e-6, "{name} {channel}: {diff:.3e}");
    }
}

fn shipped(name: &str) -> Case {
    Case::from_toml(nansi::examples::example(name).unwrap()).unwrap()
}

/// `cases/hale.toml` (the paper's HALE wing, free wake, from its static equilibrium), first
/// 10 s of flight.
#[test]
#[ignore = "about a minute in release mode; run by .ci/run"]
fn hale_10_s_tree_equals_direct() {
    let mut case = shipped("hale");
    case.set("dynamics.t_end_s", 10.0).unwrap();
    tree_against_direct(case, "hale 10 s");
}

/// `cases/goland-gust.toml` on the paper's lattice and step (8 chordwise panels, c/8) with a
/// free wake, whole run: the Goland wing in a 1 − cos gust.
#[test]
#[ignore = "about a minute in release mode; run by .ci/run"]
fn goland_gust_tree_equals_direct() {
    let mut case = shipped("goland-gust");
    case.set("aero.chordwise_panels", 8).unwrap();
    case.set("dynamics.dt_chords", 0.125).unwrap();
    case.set("dynamics.steps", 240).unwrap();
    case.set("wake.model", "free").unwrap();
    case.set("wake.max_rows", 240).unwrap();
    tree_against_direct(case, "goland-gust");
}
