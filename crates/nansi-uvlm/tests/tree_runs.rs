//! Whole free-wake runs with the tree code at its default tolerance against direct summation:
//! the lift histories agree to 1e-6 relative (issue 9 acceptance check, rigid cases).

use nansi_uvlm::*;

/// Largest relative CL difference over the history of `run` with the tree code (default
/// tolerance) and with direct summation, relative to the largest |CL| of the direct run.
fn cl_difference(mut run: RigidRun, fs: &Freestream) -> f64 {
    run.params.induction.method = Induction::Direct;
    let direct = simulate_rigid(&run, fs).unwrap();
    run.params.induction.method = Induction::Tree;
    let tree = simulate_rigid(&run, fs).unwrap();
    let scale = direct
        .records
        .iter()
        .map(|r| r.coefficients.cl.abs())
        .fold(0.0, f64::max);
    direct
        .records
        .iter()
        .zip(&tree.records)
        .map(|(d, t)| (d.coefficients.cl - t.coefficients.cl).abs() / scale)
        .fold(0.0, f64::max)
}

/// `cases/rect-ar8.toml`: AR 8, 8 x 32 panels (cosine spanwise), 10 m/s at 5 deg, free wake,
/// U dt one chordwise panel, 160 steps.
#[test]
fn rect_ar8_tree_equals_direct() {
    let mut wing = WingGeometry::rectangular(8.0, 1.0, 8, 32);
    wing.spanwise_spacing = Spacing::Cosine;
    let lattice = Lattice::from_geometry(&wing).unwrap();
    let fs = Freestream::from_alpha(10.0, 5f64.to_radians()).unwrap();
    let reference = Reference::new(fs.velocity_m_s, 8.0, 1.0, [0.25, 0.0, 0.0]).unwrap();
    let run = RigidRun {
        lattice,
        params: UvlmParams {
            max_wake_rows: 200,
            ..Default::default()
        },
        motion: RigidMotion::default(),
        dt_s: 0.0125,
        steps: 160,
        reference,
        stall: None,
    };
    let diff = cl_difference(run, &fs);
    println!("rect-ar8: largest relative CL difference tree vs direct {diff:.2e}");
    assert!(diff < 1e-6, "{diff}");
}

/// [`cl_difference`] on a HALE-like half wing with symmetry (mirror image of bound and wake):
/// 4 x 24 panels, chord 2.4384 m, semispan 36.6 m, 12.192 m/s at 6.5 deg, U dt one chordwise
/// panel, `steps` steps, with `params` (symmetry set).
fn half_wing_difference(params: UvlmParams, steps: usize) -> f64 {
    let wing = WingGeometry::rectangular_half(36.576, 2.4384, 4, 24);
    let lattice = Lattice::from_geometry(&wing).unwrap();
    let fs = Freestream::from_alpha(12.192, 6.5f64.to_radians()).unwrap();
    let area = 2.0 * 36.576 * 2.4384;
    let reference = Reference::new(fs.velocity_m_s, area, 2.4384, [0.6, 0.0, 0.0]).unwrap();
    let run = RigidRun {
        lattice,
        params: UvlmParams {
            symmetry: true,
            ..params
        },
        motion: RigidMotion::default(),
        dt_s: 0.05,
        steps,
        reference,
        stall: None,
    };
    cl_difference(run, &fs)
}

/// The half wing, 150 steps, its whole wake free.
#[test]
fn half_wing_with_symmetry_tree_equals_direct() {
    let params = UvlmParams {
        max_wake_rows: 1000,
        ..Default::default()
    };
    let diff = half_wing_difference(params, 150);
    println!("half wing: largest relative CL difference tree vs direct {diff:.2e}");
    assert!(diff < 1e-6, "{diff}");
}

/// Wake nodes and vertical force history of an AR 8 rectangular wing (4 x 16 panels, 10 m/s
/// at 5 deg, 60 steps) on the tree code with the tolerances `(surface, advance)`.
fn ar8_on_tree((surface, advance): (f64, f64)) -> (Vec<[f64; 3]>, Vec<f64>) {
    let wing = WingGeometry::rectangular(8.0, 1.0, 4, 16);
    let lattice = Lattice::from_geometry(&wing).unwrap();
    let fs = Freestream::from_alpha(10.0, 5f64.to_radians()).unwrap();
    let params = UvlmParams {
        max_wake_rows: 60,
        induction: InductionParams {
            method: Induction::Tree,
            tolerance: surface,
            advance_tolerance: advance,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut s = Uvlm::new(lattice, params).unwrap();
    let dt = 0.025;
    let lift = (1..=60)
        .map(|n| s.step(n as f64 * dt, dt, &fs).unwrap().total_force_n()[2])
        .collect();
    (s.wake().nodes().to_vec(), lift)
}

/// The advance tolerance is the accuracy of the wake's own velocities alone, and the lift is
/// far less sensitive to it than to the surface's: with one of the two loosened from 1e-7 to
/// 1e-3, the wake moves either way, and the lift moves over a hundred times less when it is
/// the advance's (measured: 6.4e-8 against 4.9e-5).
#[test]
fn the_advance_tolerance_acts_on_the_wake_alone() {
    let exact = ar8_on_tree((1e-7, 1e-7));
    let advance = ar8_on_tree((1e-7, 1e-3));
    let surface = ar8_on_tree((1e-3, 1e-7));
    let moved = |(w, _): &(Vec<[f64; 3]>, Vec<f64>)| {
        w.iter()
            .zip(&exact.0)
            .map(|(p, q)| (0..3).map(|k| (p[k] - q[k]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max)
    };
    let lift = |(_, l): &(Vec<[f64; 3]>, Vec<f64>)| {
        let scale = exact.1.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        l.iter()
            .zip(&exact.1)
            .map(|(a, b)| (a - b).abs() / scale)
            .fold(0.0, f64::max)
    };
    let (da, ds) = (lift(&advance), lift(&surface));
    println!(
        "loosened advance: wake {:.2e} m, lift {da:.2e}; loosened surface: wake {:.2e} m, lift {ds:.2e}",
        moved(&advance),
        moved(&surface)
    );
    assert!(moved(&advance) > 0.0 && moved(&surface) > 0.0);
    assert!(100.0 * da < ds, "advance {da:.3e}, surface {ds:.3e}");
}

/// The far wake drifting in its frame: rows behind the 20 free ones move with the freestream,
/// and their trees are kept in blocks across steps while the newest block fills, the oldest
/// loses rows to the 60-row limit and whole blocks leave (the half wing above, 120 steps:
/// 60 of them at the limit). A block kept when it should have been rebuilt, or rows counted in
/// two blocks or in none, moves the lift by far more than the tree's tolerance.
#[test]
fn kept_far_wake_blocks_equal_direct() {
    let params = UvlmParams {
        max_wake_rows: 60,
        free_wake_rows: Some(20),
        ..Default::default()
    };
    let diff = half_wing_difference(params, 120);
    println!("drifting far wake: largest relative CL difference tree vs direct {diff:.2e}");
    assert!(diff < 1e-6, "{diff}");
}
