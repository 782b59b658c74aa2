//! Tree-code induction against direct summation: random, clustered and rolled-up wakes at three
//! tolerances; determinism across thread counts; the evaluator chosen by `Induction`.

mod common;

use common::Lcg;
use nansi_uvlm::biot_savart::{add_grid_velocities, RingGrid};
use nansi_uvlm::*;

/// A wake-like lattice and the points where the solver needs its velocity.
struct Case {
    name: &'static str,
    grid: RingGrid,
    targets: Vec<[f64; 3]>,
    rc: f64,
}

fn grid_nodes(grid: &RingGrid) -> Vec<[f64; 3]> {
    let mut nodes = Vec::new();
    grid.for_each_edge(|a, _, _| nodes.push(a));
    nodes.sort_by(|p, q| p.partial_cmp(q).unwrap());
    nodes.dedup();
    nodes
}

/// 120 x 40 rings, nodes jittered by up to half a panel, random circulations.
fn random_case() -> Case {
    let mut rng = Lcg(7);
    let (rows, cols) = (120, 40);
    let jitter: Vec<[f64; 3]> = (0..(rows + 1) * (cols + 1))
        .map(|_| [0.05 * rng.next(), 0.05 * rng.next(), 0.05 * rng.next()])
        .collect();
    let g: Vec<f64> = (0..rows * cols).map(|_| rng.next()).collect();
    let grid = RingGrid::new(
        rows,
        cols,
        |i, j| {
            let d = jitter[i * (cols + 1) + j];
            [0.1 * i as f64 + d[0], 0.1 * j as f64 + d[1], d[2]]
        },
        |i, j| g[i * cols + j],
        false,
    );
    let targets = grid_nodes(&grid);
    Case {
        name: "random",
        grid,
        targets,
        rc: 1e-3,
    }
}

/// 200 x 32 rings whose rows bunch into eight tight clusters along x (spacing 1e-3 inside a
/// cluster, 2 between clusters), with a smooth spanwise loading.
fn clustered_case() -> Case {
    let (rows, cols) = (200, 32);
    let x = |i: usize| 2.0 * (i / 25) as f64 + 1e-3 * (i % 25) as f64;
    let grid = RingGrid::new(
        rows,
        cols,
        |i, j| [x(i), 0.25 * j as f64, 0.05 * (0.3 * i as f64).sin()],
        |i, j| (1.0 - ((j as f64 + 0.5) / 16.0 - 1.0).powi(2)).sqrt() * (1.0 + 0.1 * i as f64),
        false,
    );
    let targets = grid_nodes(&grid);
    Case {
        name: "clustered",
        grid,
        targets,
        rc: 1e-4,
    }
}

/// The rolled-up wake of a free-wake sudden start (AR 8, 4 x 16 panels, alpha 8 deg, 160 steps):
/// bound and wake as the solver sees them at its last step; targets its wake nodes and control
/// points.
fn rolled_up_case() -> Case {
    let wing = WingGeometry::rectangular(8.0, 1.0, 4, 16);
    let lattice = Lattice::from_geometry(&wing).unwrap();
    let fs = Freestream::from_alpha(1.0, 8f64.to_radians()).unwrap();
    let params = UvlmParams {
        max_wake_rows: 1000,
        induction: InductionParams {
            method: Induction::Direct,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut uvlm = Uvlm::new(lattice, params).unwrap();
    for k in 0..160 {
        uvlm.step(k as f64 * 0.25, 0.25, &fs).unwrap();
    }
    let w = uvlm.wake();
    let grid = RingGrid::new(
        w.rows(),
        w.spanwise_rings(),
        |i, j| w.node(i, j),
        |i, j| w.ring_gamma(i, j),
        false,
    );
    let mut targets = w.nodes().to_vec();
    targets.extend_from_slice(&uvlm.panels().control_points);
    Case {
        name: "rolled-up",
        grid,
        targets,
        rc: uvlm.core_radius_m(),
    }
}

/// (relative RMS error, maximum error relative to the RMS velocity) of the tree code with the
/// core `model`.
fn tree_error(case: &Case, tolerance: f64, model: CoreModel) -> (f64, f64) {
    let mut direct = vec![[0.0; 3]; case.targets.len()];
    add_grid_velocities(&[&case.grid], model, case.rc, &case.targets, &mut direct);
    let params = InductionParams {
        method: Induction::Tree,
        tolerance,
        ..Default::default()
    };
    let mut tree = vec![[0.0; 3]; case.targets.len()];
    params.evaluator(1, model, Purpose::Surface).add_velocities(
        &[&case.grid],
        model,
        case.rc,
        &case.targets,
        &mut tree,
    );
    let n2 = |v: [f64; 3]| v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let (mut e2, mut v2, mut emax) = (0.0, 0.0, 0.0f64);
    for (t, d) in tree.iter().zip(&direct) {
        let e = n2([t[0] - d[0], t[1] - d[1], t[2] - d[2]]);
        e2 += e;
        v2 += n2(*d);
        emax = emax.max(e.sqrt());
    }
    let rms = (v2 / direct.len() as f64).sqrt();
    ((e2 / v2).sqrt(), emax / rms)
}

/// The tree code meets its tolerance (relative RMS error against direct summation) on three
/// kinds of wake, at three tolerances; the maximum error is printed with it.
#[test]
fn tree_code_meets_requested_tolerance() {
    for case in [random_case(), clustered_case(), rolled_up_case()] {
        for tol in [1e-3, 1e-5, 1e-7] {
            let (rms, max) = tree_error(&case, tol, CoreModel::MookCutoff);
            println!(
                "{:10} {} segments {} targets: tolerance {tol:.0e}: RMS error {rms:.2e}, max {max:.2e}",
                case.name,
                case.grid.segment_count(),
                case.targets.len()
            );
            assert!(rms < tol, "{}: tolerance {tol}: RMS error {rms}", case.name);
        }
    }
}

/// Regression: with Mook's cut-off at half a panel the tree missed its tolerance 6-9 times at
/// 1e-7, because the direct kernel's cut-off zeroed far segments whose infinite line passed
/// within `rc` of a target, which no multipole reproduces. The cut-off now acts on the
/// distance to the segment (as the paper says), and the tree meets the tolerance with it.
#[test]
fn tree_meets_its_tolerance_with_a_cut_off_of_half_a_panel() {
    let case = Case {
        rc: 50.0 * rolled_up_case().rc,
        ..rolled_up_case()
    };
    for tol in [1e-5, 1e-7] {
        let (rms, max) = tree_error(&case, tol, CoreModel::MookCutoff);
        println!(
            "Mook cut-off {:.3} m: tolerance {tol:.0e}: RMS error {rms:.2e}, max {max:.2e}",
            case.rc
        );
        assert!(rms < tol, "tolerance {tol}: RMS error {rms}");
    }
}

/// The smooth cores too: the tree's near field evaluates them with the direct kernel's
/// formula. On the rolled-up wake with a core of a tenth of a panel (10 times the default, so
/// that the core changes the velocities: checked against the Mook cut-off) the tree meets its
/// tolerance with either. (At half a panel it does not: the direct kernel's core acts on
/// the distance from each segment's infinite line, which damps far segments lined up with a
/// target, and the multipole cannot; see `InductionParams::tolerance`.)
#[test]
fn tree_code_meets_requested_tolerance_with_smooth_cores() {
    let case = Case {
        rc: 10.0 * rolled_up_case().rc,
        ..rolled_up_case()
    };
    let direct = |model| {
        let mut v = vec![[0.0; 3]; case.targets.len()];
        add_grid_velocities(&[&case.grid], model, case.rc, &case.targets, &mut v);
        v
    };
    let mook = direct(CoreModel::MookCutoff);
    let scale = mook.iter().flatten().map(|x| x.abs()).fold(0.0, f64::max);
    for model in [CoreModel::LambOseen, CoreModel::Vatistas2] {
        let change = mook
            .iter()
            .zip(&direct(model))
            .map(|(a, b)| (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max)
            / scale;
        assert!(
            change > 1e-3,
            "{model:?}: the core changes the velocities by only {change:.1e}"
        );
        for tol in [1e-5, 1e-7] {
            let (rms, max) = tree_error(&case, tol, model);
            println!(
                "{model:?} (core {:.3} m, velocities {change:.1e} from the cut-off's): tolerance {tol:.0e}: RMS error {rms:.2e}, max {max:.2e}",
                case.rc
            );
            assert!(rms < tol, "{model:?}: tolerance {tol}: RMS error {rms}");
        }
    }
}
