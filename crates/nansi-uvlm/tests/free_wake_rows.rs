//! A free near wake with a frozen far wake (`UvlmParams::free_wake_rows`): the rows behind the
//! free ones move with the freestream alone, the free ones roll up, and a limit at or beyond
//! the rows kept is the whole free wake, bit for bit.

use nansi_uvlm::*;

/// Wake nodes after `steps` steps of an AR 8 wing started impulsively at 5 deg, and the nodes
/// one step before (so each node's last displacement is known).
fn wake_after(free: Option<usize>, steps: usize) -> (Vec<[f64; 3]>, Vec<[f64; 3]>, usize) {
    let wing = WingGeometry::rectangular(8.0, 1.0, 4, 12);
    let lattice = Lattice::from_geometry(&wing).unwrap();
    let fs = Freestream::from_alpha(10.0, 5f64.to_radians()).unwrap();
    let params = UvlmParams {
        max_wake_rows: 40,
        free_wake_rows: free,
        ..Default::default()
    };
    let mut s = Uvlm::new(lattice, params).unwrap();
    let dt = 0.025;
    let mut before = Vec::new();
    for n in 1..=steps {
        before = s.wake().nodes().to_vec();
        s.step(n as f64 * dt, dt, &fs).unwrap();
    }
    (
        before,
        s.wake().nodes().to_vec(),
        s.wake().spanwise_rings() + 1,
    )
}

#[test]
fn rows_behind_the_free_ones_move_with_the_freestream() {
    let (steps, free, dt) = (30, 6, 0.025);
    let u = Freestream::from_alpha(10.0, 5f64.to_radians())
        .unwrap()
        .velocity_m_s;
    let (before, after, per_row) = wake_after(Some(free), steps);
    let rows = after.len() / per_row - 1;
    assert_eq!(rows, steps);
    // The step sheds a row at the front, so node row i after it was node row i - 1 before;
    // node rows 0..=free (those bounding the free ring rows) took the induced velocity.
    for i in 1..=rows {
        for j in 0..per_row {
            let (a, b) = (before[(i - 1) * per_row + j], after[i * per_row + j]);
            let flown = [a[0] + u[0] * dt, a[1] + u[1] * dt, a[2] + u[2] * dt];
            let off = (0..3).map(|k| (b[k] - flown[k]).abs()).fold(0.0, f64::max);
            if i - 1 > free {
                // They move as one frame (the wake's drifting frame): x + u dt to rounding.
                assert!(off < 1e-13, "frozen node ({i}, {j}) off by {off:e} m");
            } else if j == per_row / 2 {
                // Mid-span the free sheet sinks with its downwash, of order 1 % of U here.
                assert!(
                    off > 1e-4 * u[0] * dt,
                    "free node ({i}, {j}) moved as the flow"
                );
            }
        }
    }
}

#[test]
fn free_rows_beyond_the_kept_rows_are_the_whole_free_wake() {
    let (_, all, _) = wake_after(None, 45);
    let (_, limit, _) = wake_after(Some(40), 45);
    let (_, far, _) = wake_after(Some(1000), 45);
    assert!(all == limit && all == far);
    // 30 free rows freeze the rows behind, which the 40 kept rows still hold.
    let (_, fewer, _) = wake_after(Some(30), 45);
    assert!(all != fewer);
}
