//! [`Wide`] on AVX-512: the ring-lattice kernel and the tree code's near field vectorised
//! over targets ([`super::wide`]), 16 targets (two 8-lane registers) per lattice call. With
//! exact square roots that layout alone ran 1.5–1.7 times the portable kernel's rate on the
//! bench lattice; the refined reciprocal square root below added about 15 %
//! (crates/nansi-uvlm/BENCHMARKS.md).
//!
//! The node distance `|r|` comes from `vrsqrt14pd` (relative error below 2⁻¹⁴) refined by one
//! step of fourth order ([`rsqrt_correction`]), whose truncation is below 6e-17: a few units
//! in the last place, like the two Newton steps it replaced with two operations fewer (the
//! kernels' tests fail with the step cut to second order). This takes the square roots off the
//! divide/square-root unit, which the per-edge division already keeps busy. The edge formula
//! is [`super::pair_factor`]'s, its choices made with masks (and a degenerate edge masked
//! too, though a [`RingGrid`] gives it zero circulation). It is checked against the
//! scalar reference to 1e-12 relative, on and next to segments too.

use super::wide::{self, GridBlock, GridKernel, Lanes, Leaf, LeafKernel, Reach, Wide};
use super::{CoreModel, RingGrid};
use std::arch::x86_64::*;

/// One AVX-512 register of eight `f64`.
#[derive(Clone, Copy)]
pub(super) struct Avx512(__m512d);

/// Whether this CPU runs the kernels of this file.
pub(super) fn available() -> bool {
    is_x86_feature_detected!("avx512f")
}

impl Wide for Avx512 {
    const LANES: usize = 8;

    #[inline(always)]
    unsafe fn splat(x: f64) -> Self {
        Self(_mm512_set1_pd(x))
    }

    #[inline(always)]
    unsafe fn load(v: &[f64]) -> Self {
        debug_assert!(v.len() >= 8);
        Self(_mm512_loadu_pd(v.as_ptr()))
    }

    #[inline(always)]
    unsafe fn store(self, v: &mut [f64]) {
        debug_assert!(v.len() >= 8);
        _mm512_storeu_pd(v.as_mut_ptr(), self.0)
    }

    #[inline(always)]
    unsafe fn add(self, other: Self) -> Self {
        Self(_mm512_add_pd(self.0, other.0))
    }

    #[inline(always)]
    unsafe fn mul(self, other: Self) -> Self {
        Self(_mm512_mul_pd(self.0, other.0))
    }

    #[inline(always)]
    unsafe fn mul_add(self, m: Self, a: Self) -> Self {
        Self(_mm512_fmadd_pd(self.0, m.0, a.0))
    }

    #[inline(always)]
    unsafe fn neg_mul_add(self, m: Self, a: Self) -> Self {
        Self(_mm512_fnmadd_pd(self.0, m.0, a.0))
    }

    /// The node distance from `vrsqrt14pd`, refined ([`rsqrt_correction`]). For Mook's
    /// cut-off a distance within the core radius (`|r|² <= rc2`) is given as zero.
    #[inline(always)]
    unsafe fn reach<const MODEL: u8>(t: &[Self; 3], p: &[Self; 3], rc2: f64) -> Reach<Self> {
        let rx = _mm512_sub_pd(t[0].0, p[0].0);
        let ry = _mm512_sub_pd(t[1].0, p[1].0);
        let rz = _mm512_sub_pd(t[2].0, p[2].0);
        let s = _mm512_fmadd_pd(rx, rx, _mm512_fmadd_pd(ry, ry, _mm512_mul_pd(rz, rz)));
        let u = _mm512_rsqrt14_pd(s);
        let su = _mm512_mul_pd(s, u);
        // s = 0 (the target on the node): the estimate is infinite and s u is NaN; the
        // distance is exactly zero. A NaN s stays NaN.
        let positive = if MODEL == 0 {
            _mm512_cmp_pd_mask::<_CMP_NLE_UQ>(s, _mm512_set1_pd(rc2))
        } else {
            _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(s, _mm512_setzero_pd())
        };
        Reach {
            x: Self(rx),
            y: Self(ry),
            z: Self(rz),
            n: Self(_mm512_maskz_fmadd_pd(
                positive,
                su,
                rsqrt_correction(su, u),
                su,
            )),
        }
    }

    #[inline(always)]
    unsafe fn edge<const MODEL: u8, const CLEAR: bool>(
        a: &Reach<Self>,
        b: &Reach<Self>,
        l2: f64,
        rc2: f64,
    ) -> (Self, [Self; 3]) {
        let (ax, ay, az, an) = (a.x.0, a.y.0, a.z.0, a.n.0);
        let (bx, by, bz, bn) = (b.x.0, b.y.0, b.z.0, b.n.0);
        let cx = _mm512_fmsub_pd(ay, bz, _mm512_mul_pd(az, by));
        let cy = _mm512_fmsub_pd(az, bx, _mm512_mul_pd(ax, bz));
        let cz = _mm512_fmsub_pd(ax, by, _mm512_mul_pd(ay, bx));
        let d12 = _mm512_fmadd_pd(ax, bx, _mm512_fmadd_pd(ay, by, _mm512_mul_pd(az, bz)));
        let n12 = _mm512_mul_pd(an, bn);
        let sum = _mm512_add_pd(an, bn);
        let ahead = _mm512_add_pd(n12, d12);
        let w = if MODEL == 0 && CLEAR {
            // Every lane outside the core and not abreast: the general path's common side.
            _mm512_div_pd(sum, _mm512_mul_pd(n12, ahead))
        } else {
            let cross2 = _mm512_fmadd_pd(cx, cx, _mm512_fmadd_pd(cy, cy, _mm512_mul_pd(cz, cz)));
            let abreast = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(d12, _mm512_setzero_pd());
            let (num, den, outside) = if MODEL == 0 {
                // Mook cut-off: zero within rc of the segment (abreast of it and within rc of
                // its line, or in an end ball, where `reach` gave a zero distance; NaN stays
                // NaN), and for a degenerate edge, whose fused cross product leaves a rounding
                // residue, not zero.
                let outside = if l2 == 0.0 {
                    0
                } else {
                    let on_line = _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(
                        abreast,
                        cross2,
                        _mm512_set1_pd(rc2 * l2),
                    );
                    let clear = _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(n12, _mm512_setzero_pd());
                    clear & !on_line
                };
                let num = _mm512_mask_mul_pd(sum, abreast, sum, _mm512_sub_pd(n12, d12));
                let den = _mm512_mul_pd(n12, _mm512_mask_blend_pd(abreast, ahead, cross2));
                (num, den, outside)
            } else {
                // Vatistas n = 2: K = cross2 / sqrt(rc^4 l2^2 + cross2^2), the square root's
                // reciprocal refined like the node distances (its argument is at least
                // rc^4 l2^2 > 0).
                let rl = rc2 * l2;
                let uq = inverse_sqrt(_mm512_fmadd_pd(cross2, cross2, _mm512_set1_pd(rl * rl)));
                let num = _mm512_mul_pd(
                    _mm512_mul_pd(sum, uq),
                    _mm512_mask_blend_pd(abreast, cross2, _mm512_sub_pd(n12, d12)),
                );
                let den = _mm512_mul_pd(
                    n12,
                    _mm512_mask_blend_pd(abreast, ahead, _mm512_set1_pd(1.0)),
                );
                let outside = if l2 == 0.0 {
                    0
                } else {
                    _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(n12, _mm512_setzero_pd())
                };
                (num, den, outside)
            };
            _mm512_maskz_div_pd(outside, num, den)
        };
        (Self(w), [Self(cx), Self(cy), Self(cz)])
    }
}

/// `1/sqrt(s)` from the `vrsqrt14pd` estimate `u`, as `u (1 + c)` ([`rsqrt_correction`]).
#[inline(always)]
unsafe fn inverse_sqrt(s: __m512d) -> __m512d {
    let u = _mm512_rsqrt14_pd(s);
    _mm512_fmadd_pd(u, rsqrt_correction(_mm512_mul_pd(s, u), u), u)
}

/// For an estimate `u` of `1/sqrt(s)` (and `su = s u`), the `c` with `1/sqrt(s) = u (1 + c)`:
/// with `e = 1 − s u²`, `(1 − e)^(−1/2) − 1 = e/2 + 3e²/8 + 5e³/16 + 35e⁴/128 + …`, summed to
/// the cube. `vrsqrt14pd` is within 2⁻¹⁴ of the root, so `|e| ≤ 2⁻¹³` and the terms left out
/// are below 35/128 · 2⁻⁵² = 6e-17: one step of fourth order, in place of two Newton steps
/// (second order each), and two operations fewer.
#[inline(always)]
unsafe fn rsqrt_correction(su: __m512d, u: __m512d) -> __m512d {
    let e = _mm512_fnmadd_pd(su, u, _mm512_set1_pd(1.0));
    let p = _mm512_fmadd_pd(e, _mm512_set1_pd(5.0 / 16.0), _mm512_set1_pd(3.0 / 8.0));
    let p = _mm512_fmadd_pd(e, p, _mm512_set1_pd(0.5));
    _mm512_mul_pd(e, p)
}

wide::entry_points!(Avx512, "avx512f", 2, "AVX-512");
