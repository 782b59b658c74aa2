//! Options a user sets and outputs a user reads: the magnitude of gravity, the reference area
//! of CL, the tip position, and the stall mode that only a time march can honour.

use nansi::analysis::{statics, sweep, trim};
use nansi::case::Case;

fn example(name: &str) -> Case {
    Case::from_toml(nansi::examples::example(name).unwrap()).unwrap()
}

fn summary(case: &Case) -> serde_json::Value {
    statics::static_of(case).unwrap().summary_json()
}

fn vector(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The root reaction of a clamped beam under its own weight is the weight: doubling `g_m_s2`
/// doubles it (a dead load, so the deformed shape does not enter the total).
#[test]
fn gravity_magnitude_scales_the_weight() {
    let mut case = example("hale-beam");
    let standard = vector(&summary(&case)["root_reaction_force_N"])[2];
    case.set("beam.g_m_s2", 2.0 * 9.80665).unwrap();
    let double = vector(&summary(&case)["root_reaction_force_N"])[2];
    assert!(standard > 4000.0, "{standard}");
    assert!(
        (double / standard - 2.0).abs() < 1e-12,
        "{double} / {standard}"
    );
}

/// hale-beam: 24.384 m along y, then 12.192 m at 10° dihedral.
#[test]
fn static_tip_position_is_the_undeformed_tip_plus_its_displacement() {
    let s = summary(&example("hale-beam"));
    let (at, du) = (
        vector(&s["tip_position_m"]),
        vector(&s["tip_displacement_m"]),
    );
    let d = 10f64.to_radians();
    let tip = [0.0, 24.384 + 12.192 * d.cos(), 12.192 * d.sin()];
    for k in 0..3 {
        assert!((at[k] - du[k] - tip[k]).abs() < 1e-12, "{at:?} - {du:?}");
    }
    assert!(du[2] < -10.0, "the HALE wing sags under its weight: {du:?}");
}

/// The coupled CL is referred to the undeformed planform unless the case asks for the
/// deformed one; the lift itself does not depend on the choice.
#[test]
fn coupled_cl_reference_area_is_the_undeformed_planform_by_default() {
    let mut case = example("goland-gust");
    case.gust = None;
    case.dynamics = None;
    case.set("flow.alpha_deg", 5.0).unwrap();
    let undeformed = summary(&case);
    case.set("aero.cl_reference", "deformed").unwrap();
    let deformed = summary(&case);
    // Goland wing: both halves of 6.096 m x 1.8288 m, no dihedral or twist.
    let planform = 2.0 * 6.096 * 1.8288;
    let area = |s: &serde_json::Value| s["reference_area_m2"].as_f64().unwrap();
    let cl = |s: &serde_json::Value| s["CL"].as_f64().unwrap();
    assert!((area(&undeformed) / planform - 1.0).abs() < 1e-12);
    assert!(
        area(&deformed) < planform * (1.0 - 1e-6),
        "bent and twisted, the wing's projection shrinks: {}",
        area(&deformed)
    );
    assert_eq!(undeformed["lift_N"], deformed["lift_N"]);
    let ratio = cl(&deformed) / cl(&undeformed);
    assert!(
        (ratio - planform / area(&deformed)).abs() < 1e-12,
        "{ratio}"
    );
    case.set("aero.reference_area_m2", 10.0).unwrap();
    assert_eq!(area(&summary(&case)), 10.0);
}

/// `stall.mode = "circulation"` acts through the wake shed in time: the steady analyses
/// refuse it naming the key instead of giving the loads-mode answer.
#[test]
fn steady_analyses_refuse_the_circulation_stall_mode() {
    let mut wing = example("rect-ar6-naca0012");
    wing.set("stall.mode", "circulation").unwrap();
    let e = statics::static_of(&wing).err().unwrap().to_string();
    assert!(e.starts_with("stall.mode: "), "{e}");
    let e = sweep::lift_curve(&wing, &[5.0]).err().unwrap().to_string();
    assert!(e.starts_with("stall.mode: "), "{e}");
    let mut hale = example("hale-stall");
    hale.set("stall.mode", "circulation").unwrap();
    let e = trim::trim(&hale).err().unwrap().to_string();
    assert!(e.starts_with("stall.mode: "), "{e}");
}

/// Regressions found by fuzzing the Python layer, whose calls reach the library without the
/// command line's checks: a lift curve at 1e300 degrees gave a lift coefficient, a pool of
/// 1e5 threads took minutes to start, and a flutter sweep whose every speed failed returned
/// NaN tracks and no crossing, which reads as "stable over the range".
#[test]
fn library_calls_refuse_what_the_command_line_refuses() {
    let rigid = example("rect-ar8");
    for a in [1e300, 100.0, f64::NAN] {
        let e = sweep::lift_curve(&rigid, &[a]).unwrap_err().to_string();
        assert!(e.starts_with("--alpha-deg"), "{e}");
    }
    let many = vec![1.0; 10_001];
    assert!(sweep::lift_curve(&rigid, &many).is_err());
    let e = nansi::analysis::with_threads(Some(100_000), || ()).unwrap_err();
    assert!(e.to_string().contains("1 to 1024"), "{e}");
    let mut soft = example("hale-flutter");
    soft.set("beam.sections[0].gj_n_m2", 1.0).unwrap();
    let e = nansi::analysis::flutter::flutter(&soft, Some("9:13:2"))
        .err()
        .expect("every speed fails")
        .to_string();
    assert!(e.contains("every one of the 3 speeds failed"), "{e}");
}

/// Regression (fuzzing): a half wing that the loads fold across y = 0 was reported under the
/// vortex-lattice library's field `uvlm.symmetry`, which no case file has.
#[test]
fn a_half_wing_folded_across_its_plane_of_symmetry_names_aero_symmetry() {
    let light = include_str!("data/small_wing.toml")
        .replace("mu_kg_m = 5.0", "mu_kg_m = 1e-6")
        .replace(
            "inertia_kg_m = [1.0, 0.1, 0.9]",
            "inertia_kg_m = [1e-7, 1e-8, 9e-8]",
        )
        .replace("speed_m_s = 20.0", "speed_m_s = 1000.0");
    let e = statics::static_of(&Case::from_toml(&light).unwrap())
        .err()
        .expect("the wing folds past y = 0")
        .to_string();
    assert!(e.contains("aero.symmetry") && !e.contains("uvlm."), "{e}");
}
