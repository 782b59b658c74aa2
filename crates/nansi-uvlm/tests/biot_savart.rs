//! Biot–Savart kernel against the scalar reference; finite values on and along segments;
//! determinism across thread counts.

mod common;
use common::report;
use common::Lcg;
use nansi_uvlm::biot_savart::{
    add_induced_velocities, induced_velocities, segment_velocity, segment_velocity_gradient,
    RingGrid,
};
use nansi_uvlm::*;

const MODELS: [CoreModel; 3] = [
    CoreModel::MookCutoff,
    CoreModel::LambOseen,
    CoreModel::Vatistas2,
];

/// A segment as (start, end, circulation).
type Segment = ([f64; 3], [f64; 3], f64);

fn random_set(rng: &mut Lcg, n: usize) -> (SegmentSet, Vec<Segment>) {
    let mut set = SegmentSet::new();
    let mut list = Vec::new();
    for _ in 0..n {
        let (a, b, g) = (rng.point(1.0), rng.point(1.0), rng.next());
        set.push(a, b, g);
        list.push((a, b, g));
    }
    (set, list)
}

/// Reference: the textbook formula `Γ K(h)/(4π h) (cos θ1 − cos θ2)` evaluated segment by
/// segment ([`segment_velocity`]); the vectorised kernel agrees to 1e-12 relative.
#[test]
fn biot_savart_kernel_equals_scalar_reference() {
    let mut rng = Lcg(7);
    let (set, list) = random_set(&mut rng, 101); // not a multiple of the chunk size
    let targets: Vec<[f64; 3]> = (0..67).map(|_| rng.point(1.5)).collect();
    for model in MODELS {
        let rc = 0.05;
        let v = induced_velocities(&set, model, rc, &targets);
        let mut worst: f64 = 0.0;
        for (p, vk) in targets.iter().zip(&v) {
            let mut r = [0.0; 3];
            for (a, b, g) in &list {
                let s = segment_velocity(*p, *a, *b, *g, model, rc);
                (0..3).for_each(|c| r[c] += s[c]);
            }
            let n = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            let e = (0..3).map(|c| (vk[c] - r[c]).abs()).fold(0.0, f64::max) / n;
            worst = worst.max(e);
        }
        println!("{model:?}: max relative difference kernel vs reference {worst:.2e}");
        report(
            &format!("Biot–Savart kernel, {model:?} core"),
            "plain scalar reference",
            &format!("max relative difference {worst:.1e}"),
            "< 1e-12",
            "biot_savart_kernel_equals_scalar_reference",
        );
        assert!(worst < 1e-12, "{model:?}: {worst}");
    }
}

/// A target on a segment, on its extension, or at an end point gives finite values with every
/// core model (kernel and reference), and zero on the segment's line.
/// The analytic end-point Jacobians against fourth-order central differences of the scalar
/// reference, for every core, with targets inside and outside the core (the cut-off core's
/// zero inside it included). A sign or a term missing from one of the gradients is an O(1)
/// error; the differences are good to about 1e-10 here.
#[test]
fn segment_velocity_gradient_equals_central_differences() {
    let mut rng = Lcg(11);
    let rc = 0.05;
    for model in MODELS {
        for case in 0..200 {
            let (a, b) = (rng.point(1.0), rng.point(1.0));
            // Every fourth target close to the segment's line, so the core matters; every
            // fourth on or next to the line's extension beyond an end, where the velocity
            // vanishes but its derivatives do not.
            let p = if case % 4 == 0 {
                let s = rng.next().abs();
                let d = rng.point(0.04);
                std::array::from_fn(|i| a[i] + s * (b[i] - a[i]) + d[i])
            } else if case % 4 == 1 {
                let s = 1.1 + rng.next().abs();
                let s = if case % 8 == 1 { s } else { 1.0 - s };
                let d = if case % 3 == 0 {
                    [0.0; 3]
                } else {
                    rng.point(1e-3)
                };
                std::array::from_fn(|i| a[i] + s * (b[i] - a[i]) + d[i])
            } else {
                rng.point(1.5)
            };
            let g = rng.next();
            let (v, da, db) = segment_velocity_gradient(p, a, b, g, model, rc);
            let v_ref = segment_velocity(p, a, b, g, model, rc);
            let scale = v_ref.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-3);
            for i in 0..3 {
                assert!(
                    (v[i] - v_ref[i]).abs() <= 1e-13 * scale,
                    "{model:?} velocity"
                );
            }
            // Cut-off core: the derivative does not exist at the cut-off (within rc of the
            // line abreast of the segment, or of an end); skip targets near it.
            let dist = |e: [f64; 3]| (0..3).map(|i| (p[i] - e[i]).powi(2)).sum::<f64>().sqrt();
            let h = {
                let r0: [f64; 3] = std::array::from_fn(|i| b[i] - a[i]);
                let r1: [f64; 3] = std::array::from_fn(|i| p[i] - a[i]);
                let c = [
                    r0[1] * r1[2] - r0[2] * r1[1],
                    r0[2] * r1[0] - r0[0] * r1[2],
                    r0[0] * r1[1] - r0[1] * r1[0],
                ];
                (c.iter().map(|x| x * x).sum::<f64>() / r0.iter().map(|x| x * x).sum::<f64>())
                    .sqrt()
            };
            let near_edge = [h, dist(a), dist(b)].iter().any(|d| (d - rc).abs() < 1e-3);
            if model == CoreModel::MookCutoff && near_edge {
                continue;
            }
            let e = 1e-4;
            for (end, jac) in [(0, da), (1, db)] {
                for col in 0..3 {
                    let at = |t: f64| {
                        let (mut a2, mut b2) = (a, b);
                        if end == 0 {
                            a2[col] += t;
                        } else {
                            b2[col] += t;
                        }
                        segment_velocity(p, a2, b2, g, model, rc)
                    };
                    let (m2, m1, p1, p2) = (at(-2.0 * e), at(-e), at(e), at(2.0 * e));
                    for row in 0..3 {
                        let fd = (m2[row] - 8.0 * m1[row] + 8.0 * p1[row] - p2[row]) / (12.0 * e);
                        assert!(
                            (jac[row][col] - fd).abs() <= 1e-6 * (1.0 + fd.abs()),
                            "{model:?} case {case} end {end} d v{row}/d x{col}: {} vs {fd}",
                            jac[row][col]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn biot_savart_finite_on_segment_and_extension() {
    let (a, b) = ([0.0, 0.0, 0.0], [1.0, 0.5, 0.0]);
    let on_line = [[0.5, 0.25, 0.0], [2.0, 1.0, 0.0], [-3.0, -1.5, 0.0], a, b];
    let mut set = SegmentSet::new();
    set.push(a, b, 1.0);
    set.push([3.0, 3.0, 3.0], [3.0, 3.0, 3.0], 1.0); // zero-length segment
    for model in MODELS {
        for rc in [0.0, 1e-3, 0.1] {
            if rc == 0.0 && model != CoreModel::MookCutoff {
                continue; // smooth cores need a positive radius (validated by VortexCore)
            }
            let v = induced_velocities(&set, model, rc, &on_line);
            for (p, vk) in on_line.iter().zip(&v) {
                let r = segment_velocity(*p, a, b, 1.0, model, rc);
                assert!(
                    vk.iter().chain(r.iter()).all(|x| x.is_finite()),
                    "{model:?} rc {rc} at {p:?}"
                );
                assert!(
                    vk.iter().all(|x| x.abs() < 1e-12),
                    "{model:?} rc {rc} at {p:?}: {vk:?}"
                );
            }
            // Near the line: finite, and zero inside the Mook cut-off.
            let near = [[0.5, 0.25, 1e-9]];
            let v = induced_velocities(&set, model, rc, &near);
            assert!(v[0].iter().all(|x| x.is_finite()));
            if model == CoreModel::MookCutoff && rc > 0.0 {
                assert_eq!(v[0], [0.0; 3]);
            }
        }
    }
}

/// Regression: Mook's cut-off zeroed every segment whose infinite line passed within `rc` of
/// the target, however far the segment (the paper's cut-off is "within the cutoff radius of
/// the vortex segment"). Now a target lined up with a segment beyond its end gets the exact
/// Biot–Savart velocity, from every kernel; abreast of the segment within `rc`, and within
/// `rc` of an end, the velocity is zero. The exact value is `Γ/(4π h) (cosθ1 − cosθ2)` for a
/// unit segment along x and a target at distance `h` from its line.
#[test]
fn mook_cut_off_zeroes_within_rc_of_the_segment_not_of_its_line() {
    let (a, b, rc) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.01);
    let exact = |x: f64, h: f64| {
        let (c1, c2) = (x / x.hypot(h), (x - 1.0) / (x - 1.0).hypot(h));
        (c1 - c2) / (4.0 * std::f64::consts::PI * h)
    };
    let lined_up = [[3.0, 0.5 * rc], [-0.02, 0.5 * rc], [1.008, 0.9 * rc]];
    let cut = [
        [0.5, 0.5 * rc],
        [0.999, 0.9 * rc],
        [-0.004, 0.003],
        [1.0, 0.0099],
    ];
    let targets: Vec<[f64; 3]> = lined_up
        .iter()
        .chain(&cut)
        .map(|&[x, h]| [x, 0.0, h])
        .collect();
    let mut set = SegmentSet::new();
    set.push(a, b, 1.0);
    // The same segment as the first edge of a one-ring lattice (its other edges far away).
    let grid = RingGrid::new(
        1,
        1,
        |i, j| [j as f64, 40.0 * i as f64, 0.0],
        |_, _| 1.0,
        false,
    );
    let mut on_grid = vec![[0.0; 3]; targets.len()];
    nansi_uvlm::biot_savart::add_grid_velocities(
        &[&grid],
        CoreModel::MookCutoff,
        rc,
        &targets,
        &mut on_grid,
    );
    let others: Vec<[f64; 3]> = targets
        .iter()
        .map(|p| {
            let e = |a, b| segment_velocity(*p, a, b, 1.0, CoreModel::MookCutoff, rc);
            let (n0, n1) = ([0.0, 40.0, 0.0], [1.0, 40.0, 0.0]);
            let (s1, s2, s3) = (e(b, n1), e(n1, n0), e(n0, a));
            [0, 1, 2].map(|c| s1[c] + s2[c] + s3[c])
        })
        .collect();
    let v = induced_velocities(&set, CoreModel::MookCutoff, rc, &targets);
    for (k, p) in targets.iter().enumerate() {
        let r = segment_velocity(*p, a, b, 1.0, CoreModel::MookCutoff, rc);
        let g = [0, 1, 2].map(|c| on_grid[k][c] - others[k][c]);
        if k < lined_up.len() {
            let want = -exact(p[0], p[2]);
            for (name, w) in [("reference", r), ("kernel", v[k]), ("lattice kernel", g)] {
                let off = [w[0], w[1] - want, w[2]].map(f64::abs);
                assert!(
                    off.iter().all(|x| *x <= 1e-9 * want.abs()),
                    "{name} at {p:?}: {w:?}, exact (0, {want:e}, 0)"
                );
            }
        } else {
            assert_eq!(r, [0.0; 3], "reference at {p:?}");
            assert_eq!(v[k], [0.0; 3], "kernel at {p:?}");
            assert!(
                g.iter().all(|x| x.abs() < 1e-14),
                "lattice kernel at {p:?}: {g:?}"
            );
        }
    }
}

/// Reversing a segment negates the scalar reference bit for bit, as it does the kernels' form
/// by construction (the ring lattices' influence matrices sum each shared edge in either ring's
/// sense), beyond the ends too, where the reference takes its rationalised form.
#[test]
fn reversed_segment_gives_the_negated_velocity_exactly() {
    let mut rng = Lcg(5);
    for model in MODELS {
        for k in 0..2000 {
            let (a, b) = (rng.point(1.0), rng.point(1.0));
            let p = if k % 2 == 0 {
                let s = 1.0 + rng.next().abs() * (if k % 4 == 0 { 1.0 } else { -2.0 });
                let d = rng.point(0.05);
                std::array::from_fn(|i| a[i] + s * (b[i] - a[i]) + d[i])
            } else {
                rng.point(1.5)
            };
            let g = rng.next();
            let (v, w) = (
                segment_velocity(p, a, b, g, model, 0.02),
                segment_velocity(p, b, a, g, model, 0.02),
            );
            assert_eq!(v, w.map(|x| -x), "{model:?} at {p:?}, segment {a:?} {b:?}");
        }
    }
}

/// The same numbers on 1 and 2 threads (each target's sum runs in a fixed order).
#[test]
fn biot_savart_kernel_is_deterministic_across_thread_counts() {
    let mut rng = Lcg(11);
    let (set, _) = random_set(&mut rng, 500);
    let targets: Vec<[f64; 3]> = (0..300).map(|_| rng.point(1.5)).collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut out = vec![[0.0; 3]; targets.len()];
            add_induced_velocities(&set, CoreModel::Vatistas2, 0.01, &targets, &mut out);
            out
        })
    };
    assert_eq!(run(1), run(2));
    assert_eq!(run(1), run(3));
}

/// Mirror images: the image of a→b with Γ induces at the mirrored point the mirrored velocity.
#[test]
fn mirror_image_segments_induce_mirrored_velocity() {
    let mut set = SegmentSet::new();
    set.push([0.1, 0.3, 0.0], [0.2, 1.0, 0.1], 2.0);
    let mut img = set.clone();
    img.push_mirror_images();
    let p = [0.4, 0.5, 0.2];
    let pm = [0.4, -0.5, 0.2];
    let v = induced_velocities(&set, CoreModel::MookCutoff, 0.0, &[p])[0];
    let both = induced_velocities(&img, CoreModel::MookCutoff, 0.0, &[pm])[0];
    let own = induced_velocities(&set, CoreModel::MookCutoff, 0.0, &[pm])[0];
    let image_only = [both[0] - own[0], both[1] - own[1], both[2] - own[2]];
    // Velocity is a polar vector: the image field at (x, -y, z) is (vx, -vy, vz) of the
    // original field at (x, y, z), so that the sum is a symmetric flow.
    let expect = [v[0], -v[1], v[2]];
    for c in 0..3 {
        assert!((image_only[c] - expect[c]).abs() < 1e-14);
    }
}

/// The ring-lattice kernel (shared nodes, one square root per node) equals the scalar
/// reference summed over its unique edges to 1e-12 relative, for every core model, with a
/// distorted lattice whose edge count is not a multiple of the chunk size.
#[test]
fn ring_grid_kernel_equals_scalar_reference() {
    let mut rng = Lcg(3);
    let (rows, cols) = (7, 5);
    let nodes: Vec<[f64; 3]> = (0..(rows + 1) * (cols + 1))
        .map(|k| {
            let (i, j) = ((k / (cols + 1)) as f64, (k % (cols + 1)) as f64);
            [
                0.3 * i + 0.05 * rng.next(),
                0.4 * j + 0.05 * rng.next(),
                0.1 * rng.next(),
            ]
        })
        .collect();
    let g: Vec<f64> = (0..rows * cols).map(|_| rng.next()).collect();
    let grid = RingGrid::new(
        rows,
        cols,
        |i, j| nodes[i * (cols + 1) + j],
        |i, j| g[i * cols + j],
        false,
    );
    let mirror = grid.mirrored();
    let targets: Vec<[f64; 3]> = (0..40)
        .map(|_| [1.0 + rng.next(), 1.0 + rng.next(), 0.3 * rng.next()])
        .collect();
    for model in MODELS {
        let rc = 0.02;
        let mut v = vec![[0.0; 3]; targets.len()];
        nansi_uvlm::biot_savart::add_grid_velocities(
            &[&grid, &mirror],
            model,
            rc,
            &targets,
            &mut v,
        );
        let (s1, s2) = (grid.to_segments(), mirror.to_segments());
        let mut worst: f64 = 0.0;
        for (p, vk) in targets.iter().zip(&v) {
            let mut r = [0.0; 3];
            for set in [&s1, &s2] {
                for k in 0..set.len() {
                    let (a, b, gk) = set.get(k).unwrap();
                    let s = segment_velocity(*p, a, b, gk, model, rc);
                    (0..3).for_each(|c| r[c] += s[c]);
                }
            }
            let n = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            worst = worst.max((0..3).map(|c| (vk[c] - r[c]).abs()).fold(0.0, f64::max) / n);
        }
        println!("{model:?}: ring grid vs reference max relative difference {worst:.2e}");
        assert!(worst < 1e-12, "{model:?}: {worst}");
    }
}
