//! Bad input gives an error naming the field, never a panic.

use nansi_uvlm::*;
use proptest::prelude::*;

fn msg<T: std::fmt::Debug>(r: Result<T>) -> String {
    r.expect_err("expected an error").to_string()
}

fn wing() -> WingGeometry {
    WingGeometry::rectangular(8.0, 1.0, 4, 8)
}

#[test]
fn zero_panels_is_an_error_naming_the_field() {
    let mut w = wing();
    w.chordwise_panels = 0;
    assert_eq!(
        msg(Lattice::from_geometry(&w)),
        "wing.chordwise_panels must be >= 1, got 0"
    );
    let mut w = wing();
    w.spanwise_panels = 0;
    assert_eq!(
        msg(Lattice::from_geometry(&w)),
        "wing.spanwise_panels must be >= 1, got 0"
    );
    assert!(msg(Lattice::from_nodes(0, 1, vec![[0.0; 3]; 2])).contains("lattice.chordwise_panels"));
}

#[test]
fn zero_or_negative_chord_is_an_error_naming_the_field() {
    let mut w = wing();
    w.stations[1].chord_m = 0.0;
    assert_eq!(
        msg(Lattice::from_geometry(&w)),
        "wing.stations[1].chord_m must be > 0, got 0"
    );
    w.stations[1].chord_m = -2.0;
    assert_eq!(
        msg(Lattice::from_geometry(&w)),
        "wing.stations[1].chord_m must be > 0, got -2"
    );
    assert!(msg(Reference::new([1.0, 0.0, 0.0], 1.0, 0.0, [0.0; 3]))
        .contains("reference.chord_m must be > 0"));
}

#[test]
fn non_positive_time_step_is_an_error_naming_the_field() {
    let fs = Freestream::from_alpha(10.0, 0.05).unwrap();
    let mut s = Uvlm::new(
        Lattice::from_geometry(&wing()).unwrap(),
        UvlmParams::default(),
    )
    .unwrap();
    assert_eq!(msg(s.step(0.1, 0.0, &fs)), "time.dt_s must be > 0, got 0");
    assert_eq!(msg(s.step(0.1, -1.0, &fs)), "time.dt_s must be > 0, got -1");
    assert!(msg(s.step(0.1, f64::NAN, &fs)).contains("time.dt_s must be finite"));
    let r = Reference::new(fs.velocity_m_s, 8.0, 1.0, [0.0; 3]).unwrap();
    let run = RigidRun {
        lattice: Lattice::from_geometry(&wing()).unwrap(),
        params: UvlmParams::default(),
        motion: RigidMotion::default(),
        dt_s: 0.0,
        steps: 10,
        reference: r,
        stall: None,
    };
    assert_eq!(
        msg(simulate_rigid(&run, &fs)),
        "time.dt_s must be > 0, got 0"
    );
}

#[test]
fn zero_wake_rows_is_an_error_naming_the_field() {
    let p = UvlmParams {
        max_wake_rows: 0,
        ..Default::default()
    };
    assert_eq!(
        msg(Uvlm::new(Lattice::from_geometry(&wing()).unwrap(), p)),
        "uvlm.max_wake_rows must be >= 1, got 0"
    );
}

#[test]
fn nan_and_infinite_inputs_are_errors_naming_the_field() {
    let mut w = wing();
    w.stations[0].leading_edge_m[2] = f64::NAN;
    assert!(msg(Lattice::from_geometry(&w))
        .starts_with("wing.stations[0].leading_edge_m[2] must be finite"));
    let mut w = wing();
    w.stations[0].twist_rad = f64::INFINITY;
    assert!(
        msg(Lattice::from_geometry(&w)).starts_with("wing.stations[0].twist_rad must be finite")
    );
    let mut w = wing();
    w.stations[0].chord_m = f64::NAN;
    assert!(msg(Lattice::from_geometry(&w)).starts_with("wing.stations[0].chord_m must be finite"));
    let mut nodes = Lattice::from_geometry(&wing()).unwrap().nodes().to_vec();
    nodes[3][1] = f64::NAN;
    assert!(msg(Lattice::from_nodes(4, 8, nodes.clone()))
        .starts_with("lattice.nodes[3][1] must be finite"));
    let mut s = Uvlm::new(
        Lattice::from_geometry(&wing()).unwrap(),
        UvlmParams::default(),
    )
    .unwrap();
    let v = vec![[0.0; 3]; nodes.len()];
    assert!(
        msg(s.set_surface(&nodes, &v, GeometryChange::Deformed)).starts_with("lattice.nodes[3][1]")
    );
    assert!(msg(Freestream::from_alpha(f64::NAN, 0.0)).starts_with("flow.speed_m_s must be finite"));
    assert!(msg(Freestream::from_alpha(10.0, f64::INFINITY))
        .starts_with("flow.alpha_rad must be finite"));
    let p = UvlmParams {
        density_kg_m3: f64::NAN,
        ..Default::default()
    };
    assert!(msg(Uvlm::new(Lattice::from_geometry(&wing()).unwrap(), p))
        .starts_with("uvlm.density_kg_m3 must be finite"));
    // A NaN produced by a user flow field is caught at the solve, not propagated.
    let bad = |_: [f64; 3], _: f64| [f64::NAN, 0.0, 0.0];
    assert!(
        msg(s.step(0.1, 0.1, &bad)).starts_with("flow.velocity at control point 0 must be finite")
    );
}

#[test]
fn non_positive_gust_length_is_an_error_naming_the_field() {
    for l in [0.0, -4.0] {
        let p = GustProfile::OneMinusCosine {
            amplitude_m_s: 0.1,
            length_m: l,
        };
        assert_eq!(
            msg(TravelingGust::vertical(p, 0.0, 100.0)),
            format!("gust.length_m must be > 0, got {l}")
        );
    }
    let p = GustProfile::OneMinusCosine {
        amplitude_m_s: f64::NAN,
        length_m: 1.0,
    };
    assert!(msg(TravelingGust::vertical(p, 0.0, 100.0))
        .starts_with("gust.amplitude_m_s must be finite"));
    assert!(msg(GustProfile::from_csv("t,v\n0,0\n0,1\n", Abscissa::Time)).contains("strictly"));
    assert!(msg(GustProfile::from_csv("t,v\n0,0\nx,1\n", Abscissa::Time)).contains("line 3"));
    // Regressions (found by fuzzing): other separators were all taken for header lines and
    // reported as too few rows; velocities of 1e300 reached the loads as NaN.
    assert!(msg(GustProfile::from_csv(
        "t;v\n0;0\n1;2\n2;0\n",
        Abscissa::Time
    ))
    .contains("line 2: expected two numbers separated by a comma, got \"0;0\""));
    assert!(
        msg(GustProfile::from_csv("0,0\n0.05,1e300\n", Abscissa::Time))
            .starts_with("gust.profile[1]: (5e-2, 1e300): the velocity must lie within ±1000 m/s")
    );
}

#[test]
fn other_invalid_inputs_are_errors() {
    let core = VortexCore {
        model: CoreModel::LambOseen,
        radius: CoreRadius::Absolute(0.0),
    };
    let p = UvlmParams {
        core,
        ..Default::default()
    };
    assert_eq!(
        msg(Uvlm::new(Lattice::from_geometry(&wing()).unwrap(), p)),
        "core.radius_m must be > 0, got 0"
    );
    let p = UvlmParams {
        symmetry: true,
        ..Default::default()
    };
    assert!(
        msg(Uvlm::new(Lattice::from_geometry(&wing()).unwrap(), p)).starts_with("uvlm.symmetry")
    );
    // A half wing that deforms across y = 0 is named with the node that crossed and the
    // cause, not only the rule (the wing was valid when the solver was built).
    let mut half = wing();
    for st in &mut half.stations {
        st.leading_edge_m[1] += 4.0;
    }
    let lattice = Lattice::from_geometry(&half).unwrap();
    let mut nodes = lattice.nodes().to_vec();
    let mut s = Uvlm::new(lattice, p).unwrap();
    nodes[2][1] = -0.01;
    let v = vec![[0.0; 3]; nodes.len()];
    let m = msg(s.set_surface(&nodes, &v, GeometryChange::Deformed));
    assert!(
        m.starts_with("uvlm.symmetry") && m.contains("node 2") && m.contains("as it deformed"),
        "{m}"
    );
    let mut w = wing();
    w.stations[1].leading_edge_m[1] = -4.0;
    assert!(msg(Lattice::from_geometry(&w)).contains("strictly increasing y"));
    let mut w = wing();
    w.camber = Camber::Naca4 {
        max_camber: 0.02,
        max_camber_position: 1.5,
    };
    assert!(msg(Lattice::from_geometry(&w)).starts_with("wing.camber.max_camber_position"));
    let mut s = Uvlm::new(
        Lattice::from_geometry(&wing()).unwrap(),
        UvlmParams::default(),
    )
    .unwrap();
    let fs = Freestream::from_alpha(10.0, 0.05).unwrap();
    assert!(msg(s.advance_wake(0.0, 0.1, &fs)).contains("call solve"));
    assert!(
        msg(s.set_surface(&[[0.0; 3]; 3], &[[0.0; 3]; 3], GeometryChange::Deformed))
            .contains("expected 45 nodes")
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]
    /// Random (also absurd) geometry and flow parameters never panic: they give a result or
    /// an error.
    #[test]
    fn random_geometry_parameters_never_panic(
        span in prop_oneof![Just(0.0), Just(f64::NAN), -10.0..100.0f64],
        chord in prop_oneof![Just(0.0), Just(f64::INFINITY), -1.0..5.0f64],
        tip_chord in -1.0..5.0f64,
        twist in -3.0..3.0f64,
        sweep in -5.0..5.0f64,
        nc in 0usize..4,
        ns in 0usize..6,
        camber in 0.0..0.3f64,
        pos in -0.5..1.5f64,
        cosine in any::<bool>(),
        alpha in -1.0..1.0f64,
        dt in prop_oneof![Just(0.0), -0.1..0.2f64],
        sym in any::<bool>(),
        rows in 0usize..3,
    ) {
        let mut w = WingGeometry::rectangular(span, chord, nc, ns);
        w.stations[1].chord_m = tip_chord;
        w.stations[1].twist_rad = twist;
        w.stations[1].leading_edge_m[0] = sweep;
        w.camber = Camber::Naca4 { max_camber: camber, max_camber_position: pos };
        if cosine {
            w.chordwise_spacing = Spacing::Cosine;
            w.spanwise_spacing = Spacing::CosineOuter;
        }
        if let Ok(l) = Lattice::from_geometry(&w) {
            let params = UvlmParams { symmetry: sym, max_wake_rows: rows, ..Default::default() };
            if let (Ok(fs), Ok(mut s)) = (Freestream::from_alpha(10.0, alpha), Uvlm::new(l.clone(), params)) {
                for n in 1..=3 {
                    if s.step(n as f64 * dt, dt, &fs).is_err() {
                        break;
                    }
                }
                if let Ok(r) = Reference::new(fs.velocity_m_s, l.planform_area_m2(), 1.0, [0.0; 3]) {
                    let _ = solve_steady(&l, &params, &fs, &r, 50.0);
                }
            }
        }
    }
}
