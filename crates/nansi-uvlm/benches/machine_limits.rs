//! Machine limits without memory traffic, per core (1 thread): f64 FMA throughput and the
//! throughput of f64 division and square root, in lane-operations per second, for the widest
//! vector unit this CPU has: 512-bit intrinsics on AVX-512, else `multiversion` loops (AVX2 or
//! the baseline). The Biot–Savart kernel is reported against these in `biot_savart_throughput`.
//! `cargo bench -p nansi-uvlm --bench machine_limits`

use multiversion::multiversion;
use std::hint::black_box;
use std::time::Instant;

const W: usize = 8;
/// Independent chains: enough to cover the latency of the slowest unit (a vector divide or
/// square root has a latency of about twice its reciprocal throughput).
const CHAINS: usize = 12;

type Regs = [[f64; W]; CHAINS];

/// Independent FMA chains, one register each: two FMA units of latency 4 need eight, and
/// ten leave room for the two constants within AVX2's sixteen registers (twelve registers of
/// eight lanes, as for the divisions, are 24 AVX2 registers: they spill, and the loop then
/// measures the stores, half the FMA rate).
const FMA_CHAINS: usize = 10;

/// The operations measured.
#[derive(Clone, Copy)]
enum Op {
    /// `x ← x a + b`
    Fma,
    /// `x ← a / x` (converges to a 2-cycle)
    Div,
    /// `x ← sqrt(x) a`
    Sqrt,
}

/// Lane-operations per second of `op` in 512-bit registers, written with intrinsics: the
/// compiler's own AVX-512 code for the plain loops below uses 256-bit registers (LLVM prefers
/// them by default), which measured a fifth of the 512-bit division rate on AMD Zen 5.
#[cfg(target_arch = "x86_64")]
fn zmm_rate(op: Op) -> Option<f64> {
    use std::arch::x86_64::*;
    #[target_feature(enable = "avx512f")]
    fn chains<const OP: u8>(iters: usize) -> f64 {
        let (a, b) = (
            _mm512_set1_pd(black_box(if OP == 1 { 2.0 } else { 0.999_999 })),
            _mm512_set1_pd(black_box(1e-7)),
        );
        let mut r: [__m512d; CHAINS] =
            std::array::from_fn(|c| _mm512_set1_pd(black_box(1.0 + 0.01 * c as f64)));
        for _ in 0..iters {
            for x in r.iter_mut() {
                *x = match OP {
                    0 => _mm512_fmadd_pd(*x, a, b),
                    1 => _mm512_div_pd(a, *x),
                    _ => _mm512_mul_pd(_mm512_sqrt_pd(*x), a),
                };
            }
        }
        r.iter().map(|x| _mm512_reduce_add_pd(*x)).sum()
    }
    if !is_x86_feature_detected!("avx512f") {
        return None;
    }
    // SAFETY: the CPU has AVX-512F.
    Some(match op {
        Op::Fma => lane_rate(8 * CHAINS, |n| unsafe { chains::<0>(n) }),
        Op::Div => lane_rate(8 * CHAINS, |n| unsafe { chains::<1>(n) }),
        Op::Sqrt => lane_rate(8 * CHAINS, |n| unsafe { chains::<2>(n) }),
    })
}

/// FMA lane-operations per second on AVX2 (or the baseline), written with intrinsics on x86
/// (the compiler leaves a plain loop of ten chains scalar).
fn fma_rate() -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        #[target_feature(enable = "avx2,fma")]
        fn narrow(iters: usize) -> f64 {
            let (a, b) = (
                _mm256_set1_pd(black_box(0.999_999)),
                _mm256_set1_pd(black_box(1e-7)),
            );
            let mut r = [_mm256_set1_pd(black_box(1.0)); FMA_CHAINS];
            for _ in 0..iters {
                for x in r.iter_mut() {
                    *x = _mm256_fmadd_pd(*x, a, b);
                }
            }
            let mut lanes = [0.0; 4];
            let sum = r
                .iter()
                .fold(_mm256_setzero_pd(), |s, x| _mm256_add_pd(s, *x));
            // SAFETY: `lanes` holds the four lanes the store writes.
            unsafe { _mm256_storeu_pd(lanes.as_mut_ptr(), sum) };
            lanes.iter().sum()
        }
        if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
            // SAFETY: the CPU has AVX2 and FMA.
            return lane_rate(4 * FMA_CHAINS, |n| unsafe { narrow(n) });
        }
    }
    lane_rate(FMA_CHAINS, |n| {
        let (mut r, a, b) = black_box(([1.0f64; FMA_CHAINS], 0.999_999, 1e-7));
        for _ in 0..n {
            for x in r.iter_mut() {
                *x = x.mul_add(a, b);
            }
        }
        r.iter().sum::<f64>()
    })
}

#[multiversion(targets("x86_64+avx2+fma+avx", "aarch64+neon"))]
fn div_loop(mut r: Regs, a: f64, iters: usize) -> Regs {
    // x <- a / x converges to a 2-cycle; one divide per lane and step, no other work.
    for _ in 0..iters {
        for c in r.iter_mut() {
            for x in c.iter_mut() {
                *x = a / *x;
            }
        }
    }
    r
}

#[multiversion(targets("x86_64+avx2+fma+avx", "aarch64+neon"))]
fn sqrt_loop(mut r: Regs, a: f64, iters: usize) -> Regs {
    // x <- sqrt(x) * a: one square root (and one multiply) per lane and step.
    for _ in 0..iters {
        for c in r.iter_mut() {
            for x in c.iter_mut() {
                *x = x.sqrt() * a;
            }
        }
    }
    r
}

fn rate(f: impl Fn(usize) -> Regs) -> f64 {
    lane_rate(CHAINS * W, f)
}

/// Best of five rates of `lanes` lane-operations per step of `f(steps)`.
fn lane_rate<T>(lanes: usize, f: impl Fn(usize) -> T) -> f64 {
    let iters = 2_000_000;
    black_box(f(iters / 10));
    let mut best = 0.0f64;
    for _ in 0..5 {
        let t0 = Instant::now();
        black_box(f(iters));
        best = best.max((iters * lanes) as f64 / t0.elapsed().as_secs_f64());
    }
    best
}

fn main() {
    let init: Regs =
        std::array::from_fn(|c| std::array::from_fn(|l| 1.0 + 0.01 * (c * W + l) as f64));
    #[cfg(target_arch = "x86_64")]
    let zmm = zmm_rate;
    #[cfg(not(target_arch = "x86_64"))]
    let zmm = |_: Op| None;
    let fma = zmm(Op::Fma).unwrap_or_else(fma_rate);
    let div = zmm(Op::Div).unwrap_or_else(|| rate(|n| div_loop(init, 2.0, n)));
    let sqrt = zmm(Op::Sqrt).unwrap_or_else(|| rate(|n| sqrt_loop(init, 1.000_001, n)));
    println!("machine limits, 1 thread, f64 lane-operations per second:");
    println!("| operation | lane-ops/s |");
    println!("|---|---|");
    println!("| FMA (a x + b) | {fma:.3e} |");
    println!("| division | {div:.3e} |");
    println!("| square root (+ multiply) | {sqrt:.3e} |");
}
