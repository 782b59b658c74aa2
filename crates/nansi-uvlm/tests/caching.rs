//! Reuse of the factored influence matrix across coupling sub-iterations is exact: cached and
//! uncached runs give bitwise-identical histories, and so do 1 and 2 threads, with direct and
//! tree-code induction, with every wake row free and with a far wake drifting in its frame.

use nansi_uvlm::*;

/// A coupled-like run: an AR 8 wing bending in time, three sub-iterations per step as a
/// partitioned coupling does (two trial shapes, the last equal to the second: converged), then
/// the wake advance. Returns the bits of CL, the force and every bound circulation at each
/// sub-iteration, and the number of influence-matrix builds.
fn history(
    reuse: bool,
    (induction, free_rows): (Induction, Option<usize>),
    threads: usize,
) -> (Vec<u64>, usize) {
    let wing = WingGeometry::rectangular(8.0, 1.0, 4, 16);
    let lattice = Lattice::from_geometry(&wing).unwrap();
    let fs = Freestream::from_alpha(10.0, 5f64.to_radians()).unwrap();
    let reference = Reference::new(fs.velocity_m_s, 8.0, 1.0, [0.25, 0.0, 0.0]).unwrap();
    let params = UvlmParams {
        reuse_influence: reuse,
        free_wake_rows: free_rows,
        induction: InductionParams {
            method: induction,
            ..Default::default()
        },
        ..Default::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut uvlm = Uvlm::new(lattice.clone(), params).unwrap();
        let base = lattice.nodes().to_vec();
        let dt = 0.025;
        let mut bits = Vec::new();
        for n in 1..=60 {
            let t = n as f64 * dt;
            for amplitude in [1.02, 1.0, 1.0] {
                let w = 0.2 * amplitude * (3.0 * t).sin();
                let wd = 0.6 * amplitude * (3.0 * t).cos();
                let x: Vec<[f64; 3]> = base
                    .iter()
                    .map(|p| [p[0], p[1], p[2] + w * (p[1] / 4.0).powi(2)])
                    .collect();
                let v: Vec<[f64; 3]> = base
                    .iter()
                    .map(|p| [0.0, 0.0, wd * (p[1] / 4.0).powi(2)])
                    .collect();
                uvlm.set_surface(&x, &v, GeometryChange::Deformed).unwrap();
                let loads = uvlm.solve(t, dt, &fs).unwrap();
                bits.push(loads.coefficients(&reference).cl.to_bits());
                bits.extend(loads.total_force_n().iter().map(|f| f.to_bits()));
                bits.extend(uvlm.gamma().iter().map(|g| g.to_bits()));
            }
            uvlm.advance_wake(t, dt, &fs).unwrap();
        }
        (bits, uvlm.aic_builds())
    })
}

#[test]
fn cached_and_uncached_runs_are_bitwise_identical() {
    // 20 free rows: the 40 behind drift in the wake's frame, and the tree code keeps their
    // trees across steps.
    let settings = [Induction::Direct, Induction::Tree]
        .into_iter()
        .flat_map(|m| [(m, None), (m, Some(20))]);
    for induction in settings {
        let (uncached, builds_uncached) = history(false, induction, 1);
        let (cached, builds_cached) = history(true, induction, 1);
        let (cached2, _) = history(true, induction, 2);
        println!(
            "{induction:?}: influence matrix built {builds_uncached} times uncached, \
             {builds_cached} cached"
        );
        assert_eq!(builds_uncached, 180);
        assert_eq!(builds_cached, 120, "the third sub-iteration reuses the LU");
        assert!(cached == uncached, "{induction:?}: cached history differs");
        assert!(cached2 == cached, "{induction:?}: 2 threads differ from 1");
    }
}
