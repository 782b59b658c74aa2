//! [`Wide`] on AVX2 with FMA: the ring-lattice kernel and the tree code's near field
//! vectorised over targets ([`super::wide`]), [`H`] four-lane registers of targets per lattice
//! call, for the x86 CPUs without AVX-512 (AMD before Zen 4, Intel client cores).
//!
//! Node distances are exact square roots. AVX2's reciprocal square root is a single-precision
//! estimate of 12 bits: refining it to a few units in the last place takes a fifth-order step
//! (ten operations on the multiply-add ports that the edge formula already fills), and a
//! distance outside the single-precision range (below 1e-19 m, above 1e19 m) needs a guard;
//! on Zen 3 the square root on the divide unit costs about as much as that would.
//!
//! The edge formula is [`super::pair_factor`]'s, its choices made with blends and masks.
//! Against the AVX-512 version of [`super::avx512`]: no mask registers, so the cut-off's
//! zeros are an `and` with the comparison's lanes. A degenerate edge (zero length) has zero
//! circulation in a [`RingGrid`], which the cut-off's finite factor turns into an exact zero;
//! Vatistas' factor is 0/0 there, so that core masks the edge out.

use super::wide::{self, GridBlock, GridKernel, Lanes, Leaf, LeafKernel, Reach, Wide};
use super::{CoreModel, RingGrid};
use std::arch::x86_64::*;

/// Registers of targets per lattice call.
const H: usize = 1;

/// One AVX register of four `f64`.
#[derive(Clone, Copy)]
pub(super) struct Avx2(__m256d);

/// Whether this CPU runs the kernels of this file.
pub(super) fn available() -> bool {
    is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")
}

impl Wide for Avx2 {
    const LANES: usize = 4;

    #[inline(always)]
    unsafe fn splat(x: f64) -> Self {
        Self(_mm256_set1_pd(x))
    }

    #[inline(always)]
    unsafe fn load(v: &[f64]) -> Self {
        debug_assert!(v.len() >= 4);
        Self(_mm256_loadu_pd(v.as_ptr()))
    }

    #[inline(always)]
    unsafe fn store(self, v: &mut [f64]) {
        debug_assert!(v.len() >= 4);
        _mm256_storeu_pd(v.as_mut_ptr(), self.0)
    }

    #[inline(always)]
    unsafe fn add(self, other: Self) -> Self {
        Self(_mm256_add_pd(self.0, other.0))
    }

    #[inline(always)]
    unsafe fn mul(self, other: Self) -> Self {
        Self(_mm256_mul_pd(self.0, other.0))
    }

    #[inline(always)]
    unsafe fn mul_add(self, m: Self, a: Self) -> Self {
        Self(_mm256_fmadd_pd(self.0, m.0, a.0))
    }

    #[inline(always)]
    unsafe fn neg_mul_add(self, m: Self, a: Self) -> Self {
        Self(_mm256_fnmadd_pd(self.0, m.0, a.0))
    }

    /// For Mook's cut-off a distance within the core radius (`|r|² <= rc2`) is given as zero
    /// ([`super::node_distance`]); a NaN stays NaN.
    #[inline(always)]
    unsafe fn reach<const MODEL: u8>(t: &[Self; 3], p: &[Self; 3], rc2: f64) -> Reach<Self> {
        let rx = _mm256_sub_pd(t[0].0, p[0].0);
        let ry = _mm256_sub_pd(t[1].0, p[1].0);
        let rz = _mm256_sub_pd(t[2].0, p[2].0);
        let s = _mm256_fmadd_pd(rx, rx, _mm256_fmadd_pd(ry, ry, _mm256_mul_pd(rz, rz)));
        let n = _mm256_sqrt_pd(s);
        let n = if MODEL == 0 {
            _mm256_and_pd(_mm256_cmp_pd::<_CMP_NLE_UQ>(s, _mm256_set1_pd(rc2)), n)
        } else {
            n
        };
        Reach {
            x: Self(rx),
            y: Self(ry),
            z: Self(rz),
            n: Self(n),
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
        let cx = _mm256_fmsub_pd(ay, bz, _mm256_mul_pd(az, by));
        let cy = _mm256_fmsub_pd(az, bx, _mm256_mul_pd(ax, bz));
        let cz = _mm256_fmsub_pd(ax, by, _mm256_mul_pd(ay, bx));
        let d12 = _mm256_fmadd_pd(ax, bx, _mm256_fmadd_pd(ay, by, _mm256_mul_pd(az, bz)));
        let n12 = _mm256_mul_pd(an, bn);
        let sum = _mm256_add_pd(an, bn);
        let ahead = _mm256_add_pd(n12, d12);
        let w = if MODEL == 0 && CLEAR {
            // Every lane outside the core and not abreast: the general path's common side.
            _mm256_div_pd(sum, _mm256_mul_pd(n12, ahead))
        } else {
            let zero = _mm256_setzero_pd();
            let cross2 = _mm256_fmadd_pd(cx, cx, _mm256_fmadd_pd(cy, cy, _mm256_mul_pd(cz, cz)));
            let abreast = _mm256_cmp_pd::<_CMP_LT_OQ>(d12, zero);
            let behind = _mm256_sub_pd(n12, d12);
            // n12 = 0 is a target in an end ball (Mook) or on a node; NaN stays NaN.
            let outside = _mm256_cmp_pd::<_CMP_NEQ_UQ>(n12, zero);
            let (num, den, outside) = if MODEL == 0 {
                // Mook cut-off: also zero abreast of the segment within rc of its line.
                let near = _mm256_cmp_pd::<_CMP_LE_OQ>(cross2, _mm256_set1_pd(rc2 * l2));
                let on_line = _mm256_and_pd(abreast, near);
                let num = _mm256_blendv_pd(sum, _mm256_mul_pd(sum, behind), abreast);
                let den = _mm256_mul_pd(n12, _mm256_blendv_pd(ahead, cross2, abreast));
                (num, den, _mm256_andnot_pd(on_line, outside))
            } else {
                // Vatistas n = 2: K = cross2 / sqrt(rc^4 l2^2 + cross2^2) (at least
                // rc^4 l2^2 > 0), folded into the one division.
                let rl = rc2 * l2;
                let q = _mm256_sqrt_pd(_mm256_fmadd_pd(cross2, cross2, _mm256_set1_pd(rl * rl)));
                let num = _mm256_mul_pd(sum, _mm256_blendv_pd(cross2, behind, abreast));
                let one = _mm256_set1_pd(1.0);
                let den =
                    _mm256_mul_pd(_mm256_mul_pd(n12, _mm256_blendv_pd(ahead, one, abreast)), q);
                // A degenerate edge (zero circulation in a [`RingGrid`]) is 0/0 here.
                (num, den, if l2 == 0.0 { zero } else { outside })
            };
            _mm256_and_pd(outside, _mm256_div_pd(num, den))
        };
        (Self(w), [Self(cx), Self(cy), Self(cz)])
    }
}

wide::entry_points!(Avx2, "avx2,fma", H, "AVX2");
