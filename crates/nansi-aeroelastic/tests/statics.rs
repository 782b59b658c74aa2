//! Static aeroelastic equilibrium: the stiff-wing limit and static vs time-marched equilibrium.

mod common;

use nansi_aeroelastic::{
    solve_rigid, solve_static_aeroelastic, AeroelasticModel, CoupledSimulation, DynamicSettings,
    Start, StaticAeroSettings, WingSpec,
};
use nansi_beam::BeamState;
use nansi_uvlm::{Atmosphere, Freestream, WakeModel};

/// A HALE wing 1e4 times stiffer (all stiffnesses) gives the rigid wing's UVLM loads within
/// 0.1 % (the acceptance check): total lift and every strip's lift.
#[test]
fn stiff_wing_gives_rigid_loads() {
    let beam = common::hale_beam(8, 4, 1e4);
    let model = AeroelasticModel::new(
        beam,
        WingSpec::constant(common::HALE_CHORD, 0.25, 4),
        common::hale_uvlm(10),
    )
    .unwrap();
    let fs = Freestream::from_alpha(common::HALE_SPEED, 6f64.to_radians()).unwrap();
    let s = StaticAeroSettings::default();
    let rigid = solve_rigid(&model, &fs, &s).unwrap();
    let flex = solve_static_aeroelastic(&model, &fs, &s, None).unwrap();
    let (lr, lf) = (rigid.total_force_n()[2], flex.lift_n());
    let e = (lf - lr).abs() / lr;
    let strip = |l: &nansi_uvlm::Loads, j: usize| -> f64 {
        (0..l.nc).map(|i| l.panel_force_n[i * l.ns + j][2]).sum()
    };
    let smax = (0..rigid.ns)
        .map(|j| strip(&rigid, j).abs())
        .fold(0.0, f64::max);
    let es = (0..rigid.ns)
        .map(|j| (strip(&rigid, j) - strip(&flex.loads, j)).abs() / smax)
        .fold(0.0, f64::max);
    println!(
        "stiff wing: rigid lift {lr:.6} N, flexible {lf:.6} N, difference {:.3e} %, largest strip difference {:.3e} % of the peak; {} iterations, tip rise {:.3e} m",
        100.0 * e,
        100.0 * es,
        flex.iterations,
        flex.state.u.last().unwrap().z
    );
    common::report(
        "HALE wing 1e4 times stiffer vs rigid UVLM, 6°",
        "rigid loads",
        &format!("lift {:.2e} %, worst strip {:.2e} %", 100.0 * e, 100.0 * es),
        "< 0.1 %",
        "stiff_wing_gives_rigid_loads",
    );
    assert!(e < 1e-3 && es < 1e-3);
}

/// Static equilibrium from the static solver and from a long time march to steady state agree:
/// tip rise within 1 % (the check). The HALE wing on a coarse mesh (12 elements, 4 x 12
/// panels) at 6.5° (about the paper's flexible trim, Table 2), gravity on, impulsive start,
/// prescribed wake (so that its steady shape is the static solver's flat wake) of the same length
/// as the static flat wake: 200 rows of U dt.
#[test]
fn static_and_time_marched_equilibria_agree() {
    let model = common::hale(8, 4, 4, 1, 200);
    let model = AeroelasticModel {
        uvlm: nansi_uvlm::UvlmParams {
            wake_model: WakeModel::Prescribed,
            ..model.uvlm
        },
        ..model
    };
    let alpha = 6.5f64.to_radians();
    let fs = Freestream::from_alpha(common::HALE_SPEED, alpha).unwrap();
    let dt = common::HALE_CHORD / 4.0 / common::HALE_SPEED;
    let wake = 200.0 * common::HALE_SPEED * dt;
    let st = solve_static_aeroelastic(
        &model,
        &fs,
        &StaticAeroSettings {
            wake_length_m: Some(wake),
            ..Default::default()
        },
        None,
    )
    .unwrap();
    let z_static = st.state.u.last().unwrap().z;
    println!(
        "static: tip rise {z_static:.5} m, lift {:.3} N, {} iterations, residual {:.2e}, history {:?}",
        st.lift_n(),
        st.iterations,
        st.residual,
        st.residual_history
    );
    let settings = DynamicSettings {
        dt_s: dt,
        beam: nansi_beam::TimeSettings {
            alpha: 0.6,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut sim = CoupledSimulation::new(
        &model,
        Box::new(Atmosphere::calm(fs)),
        Start::Impulsive(BeamState::undeformed(&model.beam)),
        0.0,
        settings,
    )
    .unwrap();
    let mut hist = Vec::new();
    let sum = sim.run(40.0, |r, _| {
        hist.push((r.time_s, r.tip_displacement_m[2], r.subiterations));
        true
    });
    for k in (0..hist.len()).step_by(50) {
        println!(
            "t = {:.2} s: tip rise {:.5} m, {} sub-iterations",
            hist[k].0, hist[k].1, hist[k].2
        );
    }
    let z_dyn = hist.last().unwrap().1;
    let e = (z_dyn - z_static).abs() / z_static.abs();
    println!(
        "time march: tip rise {z_dyn:.5} m at t = {:.1} s vs static {z_static:.5} m: {:.3} %; {:?}, {:.2} sub-iterations per step, timing {:?} fractions {:?}",
        sim.time_s(),
        100.0 * e,
        sum.stop,
        sum.mean_subiterations,
        sum.timing,
        sum.timing.fractions()
    );
    common::report(
        "coarse HALE wing 6.5°: static vs time march to steady state",
        &format!("{z_static:.5} m (static aeroelastic)"),
        &format!("{z_dyn:.5} m"),
        &format!("{:.4} %", 100.0 * e),
        "static_and_time_marched_equilibria_agree",
    );
    assert_eq!(sum.nonconverged_steps, 0);
    assert!(e < 1e-2);
}

/// Where no equilibrium is found (the shipped hale-flutter case at 24 m/s: a fixed 4° in level
/// flight, gravity perpendicular to the freestream; its sweep finds them up to 23 m/s) the fixed
/// point settles at a residual of about 1e-2 with the tip some 24 m up. It must give up once 30
/// iterations bring no lower residual, well before the 100 allowed, and say so; at 18 m/s the
/// same settings converge.
#[test]
fn equilibrium_past_the_structural_limit_stalls_and_gives_up_early() {
    let mut model = common::hale_graded(16, 8, 4, 1);
    let a = 4f64.to_radians();
    model.beam.gravity = nalgebra::Vector3::new(a.sin(), 0.0, -a.cos()) * common::G;
    let s = StaticAeroSettings::default();
    let at = |v: f64| Freestream::from_alpha(v, 4f64.to_radians()).unwrap();
    let ok = solve_static_aeroelastic(&model, &at(18.0), &s, None).unwrap();
    assert!(ok.iterations < 30, "{} iterations at 18 m/s", ok.iterations);
    let err = solve_static_aeroelastic(&model, &at(24.0), &s, None).unwrap_err();
    println!("24 m/s: {err}");
    match err {
        nansi_aeroelastic::AeroelasticError::NoConvergence {
            analysis,
            iterations,
            residual,
        } => {
            assert!(analysis.contains("stalled"), "{analysis}");
            assert!(iterations < s.max_iterations, "{iterations} iterations");
            assert!(residual > 1e-3, "residual {residual}");
        }
        e => panic!("expected no convergence, got {e}"),
    }
}
