//! Tree code against direct summation: time of one evaluation (velocity at every wake node of a
//! rolled-up-like wake sheet from all its rings) and its error, for 1e3 to 3e5 rings, at the
//! default tolerance and two looser ones, on the default rayon pool (all cores).
//! Direct summation costs the same for every target, so for large wakes it is timed on a sample
//! of targets and scaled to all of them; the errors are measured on the same sample. Each time
//! is the best of a few runs (direct 3, tree 2), the one least disturbed by other load; the
//! speed-up is given in wall time and in CPU time of all threads, which other programs on the
//! machine disturb far less.
//! `cargo bench -p nansi-uvlm --bench tree_induction [-- RINGS [TOLERANCE]]`: all sizes and
//! tolerances, or only the given ones (for profiling).

use nansi_uvlm::biot_savart::{add_grid_velocities, RingGrid};
use nansi_uvlm::{CoreModel, Induction, InductionParams, Purpose};
use std::time::Instant;

/// A wake sheet of `rows x cols` rings, 0.5 m panels, with a tip roll-up (nodes wound about
/// the tip vortex cores) and an elliptic-like spanwise loading.
fn wake(rows: usize, cols: usize) -> RingGrid {
    let span = 0.5 * cols as f64;
    RingGrid::new(
        rows,
        cols,
        |i, j| {
            let x = 0.5 * i as f64;
            let y = 0.5 * j as f64;
            let eta = 2.0 * y / span - 1.0;
            let wind = (1.0 - eta.abs()).max(1e-3);
            let turns = (0.02 * x).min(3.0) / wind.sqrt();
            let r = 0.3 * span * (1.0 - eta.abs());
            let yc = if eta > 0.0 {
                span - 0.1 * span
            } else {
                0.1 * span
            };
            let roll = (-(x / 200.0)).exp_m1().abs() * (1.0 - wind).powi(4);
            [
                x,
                y + roll * ((yc - y) + r * turns.cos() - r),
                -0.01 * x + roll * r * turns.sin(),
            ]
        },
        |i, j| {
            let eta = (j as f64 + 0.5) / cols as f64 * 2.0 - 1.0;
            (1.0 - eta * eta).sqrt() * (1.0 + 0.2 * (0.05 * i as f64).sin())
        },
        false,
    )
}

fn main() {
    let model = CoreModel::MookCutoff;
    let rc = 5e-3;
    let cols = 50;
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let sizes: Vec<usize> = match args.first() {
        Some(&n) => vec![n as usize],
        None => vec![1_000, 10_000, 100_000, 300_000],
    };
    let tolerances: Vec<f64> = match args.get(1) {
        Some(&t) => vec![t],
        None => vec![1e-3, 1e-5, InductionParams::default().tolerance],
    };
    println!("| rings | segments | targets | direct [s] | tolerance | tree [s] | speed-up | speed-up, CPU time | RMS error | max error | RMS error, no core | tree s per ring | tree CPU s per ring | of it the build [s] |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for &rings in &sizes {
        let grid = wake(rings / cols, cols);
        let mut targets = Vec::new();
        grid.for_each_edge(|a, _, _| targets.push(a));
        targets.sort_by(|p, q| p.partial_cmp(q).unwrap());
        targets.dedup();
        let stride = (targets.len() / 1024).max(1);
        let sample: Vec<[f64; 3]> = targets.iter().step_by(stride).copied().collect();
        let direct_at = |rc: f64| {
            let mut v = vec![[0.0; 3]; sample.len()];
            add_grid_velocities(&[&grid], model, rc, &sample, &mut v);
            v
        };
        let direct = direct_at(rc);
        let scale = targets.len() as f64 / sample.len() as f64;
        let (t_direct, c_direct) = best_of(3, || {
            direct_at(rc);
        });
        let (t_direct, c_direct) = (t_direct * scale, c_direct * scale);
        // Without a core the direct kernel zeroes nothing: the error left is the tree code's
        // own truncation. (Mook's cut-off acts on the distance to each segment, so it only
        // acts on near pairs, which the tree sums directly too; the two errors are close.)
        let direct_no_core = direct_at(0.0);
        for &tolerance in &tolerances {
            let p = InductionParams {
                method: Induction::Tree,
                tolerance,
                ..Default::default()
            };
            let ev = p.evaluator(1, model, Purpose::Surface);
            let (t_tree, c_tree) = best_of(2, || {
                let mut all = vec![[0.0; 3]; targets.len()];
                ev.add_velocities(&[&grid], model, rc, &targets, &mut all);
            });
            // With no targets the evaluation is the tree's build alone.
            let (t_build, _) = best_of(3, || ev.add_velocities(&[&grid], model, rc, &[], &mut []));
            let tree_at = |rc: f64| {
                let mut v = vec![[0.0; 3]; sample.len()];
                ev.add_velocities(&[&grid], model, rc, &sample, &mut v);
                v
            };
            let (rms, max) = errors(&tree_at(rc), &direct);
            let (rms_no_core, _) = errors(&tree_at(0.0), &direct_no_core);
            println!(
                "| {rings} | {} | {} | {t_direct:.3e} | {tolerance:.0e} | {t_tree:.3e} | {:.1} | {:.1} | {rms:.2e} | {max:.2e} | {rms_no_core:.2e} | {:.2e} | {:.2e} | {t_build:.3e} |",
                grid.segment_count(),
                targets.len(),
                t_direct / t_tree,
                c_direct / c_tree,
                t_tree / rings as f64,
                c_tree / rings as f64
            );
        }
    }
}

/// Shortest wall time and shortest CPU time of the process (all its threads) \[s\] of `runs`
/// runs of `f`: the least disturbed by other load.
fn best_of(runs: usize, mut f: impl FnMut()) -> (f64, f64) {
    (0..runs)
        .map(|_| {
            let (t0, c0) = (Instant::now(), cpu_time());
            f();
            (t0.elapsed().as_secs_f64(), cpu_time() - c0)
        })
        .fold((f64::INFINITY, f64::INFINITY), |(w, c), (wi, ci)| {
            (w.min(wi), c.min(ci))
        })
}

/// CPU time \[s\] of all threads of this process so far (Linux `schedstat`, nanoseconds; NaN
/// elsewhere). Unlike wall time it does not count the time other programs hold the cores.
fn cpu_time() -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return f64::NAN;
    };
    tasks
        .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .sum::<f64>()
        * 1e-9
}

/// Relative RMS error of `tree` against `direct` and its maximum error relative to the RMS
/// velocity.
fn errors(tree: &[[f64; 3]], direct: &[[f64; 3]]) -> (f64, f64) {
    let n2 = |v: [f64; 3]| v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let (mut e2, mut v2, mut emax) = (0.0, 0.0, 0.0f64);
    for (t, d) in tree.iter().zip(direct) {
        let e = n2([t[0] - d[0], t[1] - d[1], t[2] - d[2]]);
        e2 += e;
        v2 += n2(*d);
        emax = emax.max(e.sqrt());
    }
    let rms_v = (v2 / direct.len() as f64).sqrt();
    ((e2 / v2).sqrt(), emax / rms_v)
}
