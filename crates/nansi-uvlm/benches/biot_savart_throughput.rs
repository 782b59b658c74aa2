//! Biot–Savart kernel throughput [interactions/s] for each core model, 1 and 2 threads. On a shared machine the 1-thread figure is
//! also given per second of the thread's own CPU time (Linux `schedstat`), which other load
//! does not dilute. `cargo bench -p nansi-uvlm --bench biot_savart_throughput`

use nansi_uvlm::biot_savart::{add_induced_velocities, LatticeKernel, RingGrid};
use nansi_uvlm::{CoreModel, SegmentSet};
use std::time::Instant;

/// CPU time of the calling thread \[s\] (Linux), if available.
fn thread_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(s.split_whitespace().next()?.parse::<f64>().ok()? * 1e-9)
}

/// Best of 3 (wall rate, CPU-time rate) of `interactions` per call of `f` on `threads` threads.
fn measure(threads: usize, interactions: usize, mut f: impl FnMut() + Send) -> (f64, f64) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        f();
        let (mut wall, mut cpu) = (0.0f64, 0.0f64);
        for _ in 0..3 {
            let reps = 4;
            let (t0, c0) = (Instant::now(), thread_cpu_s());
            for _ in 0..reps {
                f();
            }
            let work = (reps * interactions) as f64;
            wall = wall.max(work / t0.elapsed().as_secs_f64());
            if let (Some(c0), Some(c1)) = (c0, thread_cpu_s()) {
                cpu = cpu.max(work / (c1 - c0));
            }
        }
        (wall, if threads == 1 { cpu } else { f64::NAN })
    })
}

const THREADS: [usize; 2] = [1, 2];
const MODELS: [CoreModel; 3] = [
    CoreModel::MookCutoff,
    CoreModel::Vatistas2,
    CoreModel::LambOseen,
];

fn main() {
    let n = 4096;
    let mut set = SegmentSet::new();
    let mut targets = Vec::with_capacity(n);
    for k in 0..n {
        let x = k as f64 * 0.001;
        set.push(
            [x, 0.1 * (k % 7) as f64, 0.0],
            [x + 0.05, 0.1 * (k % 7) as f64 + 0.1, 0.01],
            1.0,
        );
        targets.push([0.5 - x, 0.3 + 0.01 * (k % 11) as f64, 0.05]);
    }
    // Ring lattice (wake-like): 64 x 32 rings, 4192 unique edges, shared nodes.
    let (rows, cols) = (64, 32);
    let grid = RingGrid::new(
        rows,
        cols,
        |i, j| [0.1 * i as f64, 0.2 * j as f64, 0.01 * (i as f64).sin()],
        |i, j| 1.0 + 0.01 * (i + j) as f64,
        false,
    );
    println!(
        "SegmentSet: {n} segments x {n} targets; RingGrid {rows} x {cols}: {} edges x {n} targets",
        grid.segment_count()
    );
    println!("| kernel | core | threads | interactions/s (wall) | per CPU-second |");
    println!("|---|---|---|---|---|");
    let mut out = vec![[0.0; 3]; n];
    for model in MODELS {
        for threads in THREADS {
            let (wall, cpu) = measure(threads, n * n, || {
                add_induced_velocities(&set, model, 1e-3, &targets, &mut out)
            });
            println!("| SegmentSet | {model:?} | {threads} | {wall:.3e} | {cpu:.3e} |");
        }
    }
    for model in MODELS {
        for kernel in LatticeKernel::available(model) {
            for threads in THREADS {
                let (wall, cpu) = measure(threads, grid.segment_count() * n, || {
                    kernel.add_velocities(&[&grid], 1e-3, &targets, &mut out)
                });
                let name = kernel.name();
                println!("| RingGrid ({name}) | {model:?} | {threads} | {wall:.3e} | {cpu:.3e} |");
            }
        }
    }
    std::hint::black_box(&out);
}
