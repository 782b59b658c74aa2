//! Katz & Plotkin sudden start of a rectangular wing, and symmetry.

mod common;
use common::report;
use nansi_uvlm::*;

/// Katz & Plotkin, Low-Speed Aerodynamics, 2nd ed., §13.12 (Fig. 13.32): flat rectangular
/// wing, AR 4, α = 5°, 4 x 13 panels, U Δt / c = 1/16, free wake. Prints the CL history (run
/// with `--nocapture`; also `cargo run --release -p nansi-uvlm --example katz_plotkin`) and
/// checks CL after 9 chords of travel against the model's own steady value.
#[test]
fn katz_plotkin_sudden_start_ar4_reaches_steady_lift_after_9_chords() {
    let history = nansi_uvlm::simulate::katz_plotkin_sudden_start().unwrap();
    let lattice = Lattice::from_geometry(&WingGeometry::rectangular(4.0, 1.0, 4, 13)).unwrap();
    let fs = Freestream::from_alpha(1.0, 5f64.to_radians()).unwrap();
    let r = Reference::new(fs.velocity_m_s, 4.0, 1.0, [0.0; 3]).unwrap();
    let steady = solve_steady(&lattice, &UvlmParams::default(), &fs, &r, 50.0)
        .unwrap()
        .coefficients
        .cl;
    println!("U t / c, CL");
    for rec in history
        .records
        .iter()
        .filter(|r| r.step % 8 == 0 || r.step <= 4)
    {
        println!("{:.4}, {:.5}", rec.t_s, rec.coefficients.cl);
    }
    let last = history.records.last().unwrap();
    let err = (last.coefficients.cl - steady) / steady;
    println!(
        "CL at U t / c = {:.2}: {:.5}; steady {steady:.5}; error {:+.2} %",
        last.t_s,
        last.coefficients.cl,
        100.0 * err
    );
    let cl_at = |c: f64| {
        history
            .records
            .iter()
            .find(|r| (r.t_s - c).abs() < 1e-9)
            .map_or(f64::NAN, |r| r.coefficients.cl)
    };
    report("Katz & Plotkin sudden start AR 4, α = 5°, 4×13, UΔt/c = 1/16: CL at Ut/c = 0.0625, 1, 2, 4, 9", &format!("steady {steady:.5} at 9 chords"), &format!("{:.4}, {:.4}, {:.4}, {:.4}, {:.5}", cl_at(0.0625), cl_at(1.0), cl_at(2.0), cl_at(4.0), last.coefficients.cl), &format!("{:+.2} % at 9 chords", 100.0 * err), "katz_plotkin_sudden_start_ar4_reaches_steady_lift_after_9_chords");
    assert!((last.t_s - 9.0).abs() < 1e-9);
    assert!(err.abs() < 0.03);
}

fn max_rel_diff(half: &Loads, full: &Loads) -> f64 {
    let (ns_h, ns_f) = (half.ns, full.ns);
    let scale = full
        .panel_force_n
        .iter()
        .map(|f| f.iter().map(|x| x.abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for i in 0..half.nc {
        for j in 0..ns_h {
            let (a, b) = (
                half.panel_force_n[i * ns_h + j],
                full.panel_force_n[i * ns_f + ns_f - ns_h + j],
            );
            for c in 0..3 {
                worst = worst.max((a[c] - b[c]).abs() / scale);
            }
        }
    }
    worst
}

/// Symmetry (paper §V.B): a half wing with its mirror image equals the full wing. Free wake
/// (roll-up), 20 steps of a sudden start at α = 5°, AR 6, 4 x 12 panels (4 x 6 on the half):
/// every panel force of the half model equals that of the full model's right half to 1e-10 of
/// the largest panel force, and CL, CDi, CM agree to 1e-10 relative.
#[test]
fn half_wing_with_symmetry_equals_full_wing_free_wake() {
    let fs = Freestream::from_alpha(10.0, 5f64.to_radians()).unwrap();
    let r = Reference::new(fs.velocity_m_s, 6.0, 1.0, [0.25, 0.0, 0.0]).unwrap();
    let run = |geom: WingGeometry, symmetry: bool| {
        let run = RigidRun {
            lattice: Lattice::from_geometry(&geom).unwrap(),
            params: UvlmParams {
                symmetry,
                ..Default::default()
            },
            motion: RigidMotion::default(),
            dt_s: 0.025,
            steps: 20,
            reference: r,
            stall: None,
        };
        simulate_rigid(&run, &fs).unwrap()
    };
    let full = run(WingGeometry::rectangular(6.0, 1.0, 4, 12), false);
    let half = run(WingGeometry::rectangular_half(3.0, 1.0, 4, 6), true);
    let d = max_rel_diff(&half.final_loads, &full.final_loads);
    let (ch, cf) = (
        half.records.last().unwrap().coefficients,
        full.records.last().unwrap().coefficients,
    );
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    println!(
        "symmetry: panel forces max diff {d:.2e}; CL {:.10} vs {:.10}, CDi {:.3e} vs {:.3e}, CM rel diff {:.2e}",
        ch.cl,
        cf.cl,
        ch.cdi,
        cf.cdi,
        rel(ch.cm, cf.cm)
    );
    report(
        "half wing with symmetry vs full wing, free wake",
        "identical loads",
        &format!("max panel-force difference {d:.1e}"),
        "< 1e-10",
        "half_wing_with_symmetry_equals_full_wing_free_wake",
    );
    assert!(d < 1e-10);
    assert!(rel(ch.cl, cf.cl) < 1e-10 && rel(ch.cdi, cf.cdi) < 1e-10 && rel(ch.cm, cf.cm) < 1e-10);
}

/// Symmetry of the steady solve: half model equals full model (CL, Trefftz CDi, CM and panel
/// forces to 1e-10).
#[test]
fn half_wing_with_symmetry_equals_full_wing_steady() {
    let fs = Freestream::from_alpha(10.0, 4f64.to_radians()).unwrap();
    let r = Reference::new(fs.velocity_m_s, 8.0, 1.0, [0.25, 0.0, 0.0]).unwrap();
    let solve = |geom: WingGeometry, symmetry: bool| {
        let params = UvlmParams {
            symmetry,
            ..Default::default()
        };
        solve_steady(
            &Lattice::from_geometry(&geom).unwrap(),
            &params,
            &fs,
            &r,
            50.0,
        )
        .unwrap()
    };
    let full = solve(WingGeometry::rectangular(8.0, 1.0, 6, 20), false);
    let half = solve(WingGeometry::rectangular_half(4.0, 1.0, 6, 10), true);
    let d = max_rel_diff(&half.loads, &full.loads);
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    let (ch, cf) = (half.coefficients, full.coefficients);
    println!(
        "steady symmetry: panel diff {d:.2e}, CL {} vs {}, CDi {} vs {}",
        ch.cl, cf.cl, ch.cdi, cf.cdi
    );
    report(
        "half wing with symmetry vs full wing, steady",
        "identical loads",
        &format!("max panel-force difference {d:.1e}"),
        "< 1e-10",
        "half_wing_with_symmetry_equals_full_wing_steady",
    );
    assert!(d < 1e-10);
    assert!(rel(ch.cl, cf.cl) < 1e-10 && rel(ch.cdi, cf.cdi) < 1e-10 && rel(ch.cm, cf.cm) < 1e-10);
}

/// Deterministic whatever the thread count (results must not depend on the thread count): a free-wake run gives bitwise
/// identical coefficients on 1 and 2 threads.
#[test]
fn free_wake_run_is_bitwise_identical_on_1_and_2_threads() {
    let fs = Freestream::from_alpha(10.0, 5f64.to_radians()).unwrap();
    let run = RigidRun {
        lattice: Lattice::from_geometry(&WingGeometry::rectangular(6.0, 1.0, 4, 12)).unwrap(),
        params: UvlmParams::default(),
        motion: RigidMotion::default(),
        dt_s: 0.025,
        steps: 30,
        reference: Reference::new(fs.velocity_m_s, 6.0, 1.0, [0.25, 0.0, 0.0]).unwrap(),
        stall: None,
    };
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| simulate_rigid(&run, &fs).unwrap().records)
    };
    assert_eq!(on(1), on(2));
}

/// Regression: Mook's cut-off acted on the distance to each segment's infinite line, so a
/// free wake's nodes, which lie close to the lines of their own row's nearly straight spanwise
/// edges, lost the (small, exact) velocity of those edges wherever they came within the cut-off
/// radius of their lines. The radius is numerical, a regularisation of the singular filament,
/// yet it moved the result: the AR 10 sudden start's lift (6 x 24 panels, α = 5°, 60 steps of
/// a sixth of a chord) changed by 3.0e-6 of its final value between a radius of 1 % and 0.1 %
/// of a panel (the shipped HALE over its first 15 s: tip deflection 1.9e-4, twist 3.8e-4 of their
/// peaks). On the distance to the segment, the lift is the same for both radii.
#[test]
fn free_wake_lift_does_not_depend_on_the_cut_off_radius() {
    let fs = Freestream::from_alpha(10.0, 5f64.to_radians()).unwrap();
    let cl = |fraction: f64| -> Vec<f64> {
        let mut params = UvlmParams::default();
        params.core.radius = CoreRadius::PanelFraction(fraction);
        let run = RigidRun {
            lattice: Lattice::from_geometry(&WingGeometry::rectangular(10.0, 1.0, 6, 24)).unwrap(),
            params,
            motion: RigidMotion::default(),
            dt_s: 1.0 / 6.0 / 10.0,
            steps: 60,
            reference: Reference::new(fs.velocity_m_s, 10.0, 1.0, [0.25, 0.0, 0.0]).unwrap(),
            stall: None,
        };
        let h = simulate_rigid(&run, &fs).unwrap();
        h.records.iter().map(|r| r.coefficients.cl).collect()
    };
    let (a, b) = (cl(0.01), cl(0.001));
    let end = a.last().unwrap().abs();
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / end;
    println!("CL history, cut-off at 1 % against 0.1 % of a panel: {worst:.1e} of the final CL");
    assert!(worst <= 1e-10, "{worst:e}");
}

/// Free-wake roll-up (paper §III.C, Fig. 3): after 3 chords of a sudden start of an AR 4 wing
/// at α = 10°, the wake behind the mid span has moved down (downwash) relative to the
/// prescribed wake (checked half-way down the wake: the oldest row is the starting vortex,
/// which curls up around itself), and the tip trailing line has moved inboard, while the
/// prescribed wake stays exactly on the freestream lines.
#[test]
fn free_wake_rolls_up_at_the_tips_and_prescribed_wake_does_not() {
    let fs = Freestream::from_alpha(1.0, 10f64.to_radians()).unwrap();
    let lattice = Lattice::from_geometry(&WingGeometry::rectangular(4.0, 1.0, 4, 16)).unwrap();
    let run = |model: WakeModel| {
        let params = UvlmParams {
            wake_model: model,
            ..Default::default()
        };
        let mut s = Uvlm::new(lattice.clone(), params).unwrap();
        for n in 1..=12 {
            s.step(n as f64 * 0.25, 0.25, &fs).unwrap();
        }
        s.wake().clone()
    };
    let (free, pres) = (run(WakeModel::Free), run(WakeModel::Prescribed));
    let oldest = free.rows();
    let (mid, tip) = (8, 16);
    let (f_mid, p_mid) = (free.node(oldest / 2, mid), pres.node(oldest / 2, mid));
    let (f_tip, p_tip) = (free.node(oldest, tip), pres.node(oldest, tip));
    println!(
        "roll-up: mid-span mid-wake node dz = {:.4} m; tip node dy = {:.4} m, dz = {:.4} m",
        f_mid[2] - p_mid[2],
        f_tip[1] - p_tip[1],
        f_tip[2] - p_tip[2]
    );
    assert!(f_mid[2] - p_mid[2] < -0.05, "downwash moves the wake down");
    assert!(f_tip[1] < p_tip[1] - 0.01, "tip vortex moves inboard");
    // Prescribed wake: node k rows old is on the freestream line through the trailing ring edge.
    let te = pres.node(0, tip);
    let expect = [
        te[0] + oldest as f64 * 0.25 * fs.velocity_m_s[0],
        te[1],
        te[2] + oldest as f64 * 0.25 * fs.velocity_m_s[2],
    ];
    assert!((0..3).all(|c| (p_tip[c] - expect[c]).abs() < 1e-12));
}
