//! The ring-lattice kernel written for AVX-512, vectorised over targets instead of edges.
//!
//! [`add_grid_block`] takes [`BLOCK`] targets at once, one per lane of two 8-lane registers.
//! It walks each lattice's nodes row by row and keeps the current and the previous row's
//! distances in registers and in a row buffer of `cols + 1` entries (L1-resident). Each
//! edge's data is then a broadcast scalar, and no lanes are reduced. The portable kernel
//! instead vectorises over edges and keeps one target's distances to all nodes in scratch
//! memory, which it reads back twice per node (and which leaves the L2 cache for lattices
//! of more than about 60 000 nodes). With exact square roots this layout alone ran 1.5–1.7 times
//! the portable kernel's rate on the bench lattice; the refined reciprocal square root below
//! added about 15 % (crates/nansi-uvlm/BENCHMARKS.md).
//!
//! [`add_leaf`] is the tree code's near field on the same edge formula: a leaf's nodes are
//! not a structured lattice, so their distances go to a scratch array first.
//!
//! The node distance `|r|` comes from `vrsqrt14pd` (relative error below 2⁻¹⁴) refined by one
//! step of fourth order ([`rsqrt_correction`]), whose truncation is below 6e-17: a few units
//! in the last place, like the two Newton steps it replaced with two operations fewer (the
//! kernels' tests fail with the step cut to second order). This takes the square roots off the
//! divide/square-root unit, which the per-edge division already keeps busy. The edge formula
//! is [`super::pair_factor`]'s, its choices made with masks (and a degenerate edge masked
//! too, though a [`RingGrid`] gives it zero circulation). It is checked against the
//! scalar reference to 1e-12 relative, on and next to segments too.
//!
//! Each target is its own lane and sums its edges in the lattice's order, so its result does
//! not depend on the block it shares or on the thread count. It does differ from the portable
//! kernel's by round-off (a different order, and the refined square root).

use super::{CoreModel, RingGrid};
use std::arch::x86_64::*;

/// Targets per call: two registers of eight.
pub(super) const BLOCK: usize = 8 * H;
const H: usize = 2;

/// Distance from the block's targets to one node, per register.
#[derive(Clone, Copy)]
struct Reach {
    x: __m512d,
    y: __m512d,
    z: __m512d,
    n: __m512d,
}

/// Whether this CPU runs [`add_grid_block`].
pub(super) fn available() -> bool {
    is_x86_feature_detected!("avx512f")
}

#[target_feature(enable = "avx512f")]
#[inline]
fn reach<const MODEL: u8>(t: &[[__m512d; 3]; H], x: f64, y: f64, z: f64, rc2: f64) -> [Reach; H] {
    let p = [_mm512_set1_pd(x), _mm512_set1_pd(y), _mm512_set1_pd(z)];
    let mut r = [Reach {
        x: p[0],
        y: p[0],
        z: p[0],
        n: p[0],
    }; H];
    for (rh, th) in r.iter_mut().zip(t) {
        *rh = reach_one::<MODEL>(th, &p, rc2);
    }
    r
}

/// The block's distances to node `p`. For Mook's cut-off (`MODEL` 0) a distance within the
/// core radius (`|r|² <= rc2`) is given as zero, which [`edge`] reads as a target in the
/// node's end ball.
#[target_feature(enable = "avx512f")]
#[inline]
fn reach_one<const MODEL: u8>(t: &[__m512d; 3], p: &[__m512d; 3], rc2: f64) -> Reach {
    let rx = _mm512_sub_pd(t[0], p[0]);
    let ry = _mm512_sub_pd(t[1], p[1]);
    let rz = _mm512_sub_pd(t[2], p[2]);
    let s = _mm512_fmadd_pd(rx, rx, _mm512_fmadd_pd(ry, ry, _mm512_mul_pd(rz, rz)));
    let u = _mm512_rsqrt14_pd(s);
    let su = _mm512_mul_pd(s, u);
    // s = 0 (the target on the node): the estimate is infinite and s u is NaN; the distance
    // is exactly zero. A NaN s stays NaN.
    let positive = if MODEL == 0 {
        _mm512_cmp_pd_mask::<_CMP_NLE_UQ>(s, _mm512_set1_pd(rc2))
    } else {
        _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(s, _mm512_setzero_pd())
    };
    Reach {
        x: rx,
        y: ry,
        z: rz,
        n: _mm512_maskz_fmadd_pd(positive, su, rsqrt_correction(su, u), su),
    }
}

/// `1/sqrt(s)` from the `vrsqrt14pd` estimate `u`, as `u (1 + c)` ([`rsqrt_correction`]).
#[target_feature(enable = "avx512f")]
#[inline]
fn inverse_sqrt(s: __m512d) -> __m512d {
    let u = _mm512_rsqrt14_pd(s);
    _mm512_fmadd_pd(u, rsqrt_correction(_mm512_mul_pd(s, u), u), u)
}

/// For an estimate `u` of `1/sqrt(s)` (and `su = s u`), the `c` with `1/sqrt(s) = u (1 + c)`:
/// with `e = 1 − s u²`, `(1 − e)^(−1/2) − 1 = e/2 + 3e²/8 + 5e³/16 + 35e⁴/128 + …`, summed to
/// the cube. `vrsqrt14pd` is within 2⁻¹⁴ of the root, so `|e| ≤ 2⁻¹³` and the terms left out
/// are below 35/128 · 2⁻⁵² = 6e-17: one step of fourth order, in place of two Newton steps
/// (second order each), and two operations fewer.
#[target_feature(enable = "avx512f")]
#[inline]
fn rsqrt_correction(su: __m512d, u: __m512d) -> __m512d {
    let e = _mm512_fnmadd_pd(su, u, _mm512_set1_pd(1.0));
    let p = _mm512_fmadd_pd(e, _mm512_set1_pd(5.0 / 16.0), _mm512_set1_pd(3.0 / 8.0));
    let p = _mm512_fmadd_pd(e, p, _mm512_set1_pd(0.5));
    _mm512_mul_pd(e, p)
}

/// Adds edge `a → b` of circulation `g` and squared length `l2` to `acc` (without 1/4π).
#[target_feature(enable = "avx512f")]
#[inline]
fn edge<const MODEL: u8>(a: &Reach, b: &Reach, g: f64, l2: f64, rc2: f64, acc: &mut [__m512d; 3]) {
    let cx = _mm512_fmsub_pd(a.y, b.z, _mm512_mul_pd(a.z, b.y));
    let cy = _mm512_fmsub_pd(a.z, b.x, _mm512_mul_pd(a.x, b.z));
    let cz = _mm512_fmsub_pd(a.x, b.y, _mm512_mul_pd(a.y, b.x));
    let cross2 = _mm512_fmadd_pd(cx, cx, _mm512_fmadd_pd(cy, cy, _mm512_mul_pd(cz, cz)));
    let d12 = _mm512_fmadd_pd(a.x, b.x, _mm512_fmadd_pd(a.y, b.y, _mm512_mul_pd(a.z, b.z)));
    let n12 = _mm512_mul_pd(a.n, b.n);
    let sum = _mm512_add_pd(a.n, b.n);
    let abreast = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(d12, _mm512_setzero_pd());
    let ahead = _mm512_add_pd(n12, d12);
    let (num, den, outside) = if MODEL == 0 {
        // Mook cut-off: zero within rc of the segment (abreast of it and within rc of its
        // line, or in an end ball, where reach_one gave a zero distance; NaN stays NaN), and
        // for a degenerate edge, whose fused cross product leaves a rounding residue, not zero.
        let outside = if l2 == 0.0 {
            0
        } else {
            let on_line =
                _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(abreast, cross2, _mm512_set1_pd(rc2 * l2));
            let clear = _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(n12, _mm512_setzero_pd());
            clear & !on_line
        };
        let num = _mm512_mask_mul_pd(sum, abreast, sum, _mm512_sub_pd(n12, d12));
        let den = _mm512_mul_pd(n12, _mm512_mask_blend_pd(abreast, ahead, cross2));
        (num, den, outside)
    } else {
        // Vatistas n = 2: K = cross2 / sqrt(rc^4 l2^2 + cross2^2), the square root's
        // reciprocal refined like the node distances (its argument is at least rc^4 l2^2 > 0).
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
    let w = _mm512_mul_pd(_mm512_maskz_div_pd(outside, num, den), _mm512_set1_pd(g));
    acc[0] = _mm512_fmadd_pd(w, cx, acc[0]);
    acc[1] = _mm512_fmadd_pd(w, cy, acc[1]);
    acc[2] = _mm512_fmadd_pd(w, cz, acc[2]);
}

#[target_feature(enable = "avx512f")]
#[inline]
fn edges<const MODEL: u8>(
    a: &[Reach; H],
    b: &[Reach; H],
    g: f64,
    l2: f64,
    rc2: f64,
    acc: &mut [[__m512d; 3]; H],
) {
    for h in 0..H {
        edge::<MODEL>(&a[h], &b[h], g, l2, rc2, &mut acc[h]);
    }
}

#[target_feature(enable = "avx512f")]
#[inline]
fn add_grid<const MODEL: u8>(
    grid: &RingGrid,
    t: &[[__m512d; 3]; H],
    rc2: f64,
    row: &mut Vec<[Reach; H]>,
    acc: &mut [[__m512d; 3]; H],
) {
    if grid.x.is_empty() {
        return;
    }
    let (c, c1) = (grid.cols, grid.cols + 1);
    // Each row's first node, then its other nodes, each with the spanwise edge that ends on it
    // (from its left neighbour) and, below row 0, the chordwise one (from the node above, in
    // the row buffer).
    row.clear();
    for i in 0..=grid.rows {
        let nodes = i * c1..(i + 1) * c1;
        let (x, y, z) = (
            &grid.x[nodes.clone()],
            &grid.y[nodes.clone()],
            &grid.z[nodes],
        );
        let (gs, ls) = (
            &grid.g_span[i * c..(i + 1) * c],
            &grid.l2_span[i * c..(i + 1) * c],
        );
        let mut left = reach::<MODEL>(t, x[0], y[0], z[0], rc2);
        let rest = x[1..]
            .iter()
            .zip(&y[1..])
            .zip(&z[1..])
            .zip(gs.iter().zip(ls));
        if i == 0 {
            row.push(left);
            for (((x, y), z), (g, l2)) in rest {
                let here = reach::<MODEL>(t, *x, *y, *z, rc2);
                edges::<MODEL>(&left, &here, *g, *l2, rc2, acc);
                row.push(here);
                left = here;
            }
            continue;
        }
        let above = (i - 1) * c1..i * c1;
        let (gc, lc) = (&grid.g_chord[above.clone()], &grid.l2_chord[above]);
        edges::<MODEL>(&row[0], &left, gc[0], lc[0], rc2, acc);
        row[0] = left;
        let chords = gc[1..].iter().zip(&lc[1..]).zip(row[1..].iter_mut());
        for ((((x, y), z), (g, l2)), ((gc, lc), up)) in rest.zip(chords) {
            let here = reach::<MODEL>(t, *x, *y, *z, rc2);
            edges::<MODEL>(&left, &here, *g, *l2, rc2, acc);
            edges::<MODEL>(up, &here, *gc, *lc, rc2, acc);
            *up = here;
            left = here;
        }
    }
}

/// Adds to `out[k]` the velocity \[m/s\] induced at `targets[k]` by the lattices `grids`, for
/// at most [`BLOCK`] targets, Mook cut-off (`MODEL` 0) or Vatistas core (2) of squared radius
/// `rc2`.
///
/// Callers check [`available`] first.
#[target_feature(enable = "avx512f")]
pub(super) fn add_grid_block<const MODEL: u8>(
    grids: &[&RingGrid],
    rc2: f64,
    targets: &[[f64; 3]],
    out: &mut [[f64; 3]],
) {
    let n = targets.len().min(out.len()).min(BLOCK);
    if n == 0 {
        return;
    }
    // Unused lanes repeat the last target; their sums are dropped.
    let mut lanes = [[[0.0; 8]; 3]; H];
    for k in 0..BLOCK {
        for d in 0..3 {
            lanes[k / 8][d][k % 8] = targets[k.min(n - 1)][d];
        }
    }
    let mut t = [[_mm512_setzero_pd(); 3]; H];
    for (th, lh) in t.iter_mut().zip(&lanes) {
        for (td, ld) in th.iter_mut().zip(lh) {
            *td = load(ld);
        }
    }
    let mut acc = [[_mm512_setzero_pd(); 3]; H];
    let mut row = Vec::new();
    for grid in grids {
        add_grid::<MODEL>(grid, &t, rc2, &mut row, &mut acc);
    }
    let mut sums = [[[0.0; 8]; 3]; H];
    for (s, a) in sums.iter_mut().zip(&acc) {
        for (sd, ad) in s.iter_mut().zip(a) {
            store(sd, *ad);
        }
    }
    for (k, o) in out[..n].iter_mut().enumerate() {
        for (d, od) in o.iter_mut().enumerate() {
            *od += sums[k / 8][d][k % 8] * super::FOUR_PI_INV;
        }
    }
}

/// [`add_grid_block`] for `model`, if it has an AVX-512 version (not Lamb–Oseen).
pub(super) fn grid_block(model: CoreModel) -> Option<GridBlock> {
    match model {
        CoreModel::MookCutoff => Some(add_grid_block::<0>),
        CoreModel::Vatistas2 => Some(add_grid_block::<2>),
        CoreModel::LambOseen => None,
    }
}

/// [`add_leaf`] for `model`, if it has an AVX-512 version (not Lamb–Oseen).
pub(crate) fn leaf(model: CoreModel) -> Option<LeafKernel> {
    match model {
        CoreModel::MookCutoff => Some(add_leaf::<0>),
        CoreModel::Vatistas2 => Some(add_leaf::<2>),
        CoreModel::LambOseen => None,
    }
}

/// Signature of [`add_grid_block`]; unsafe to call where [`available`] is false.
pub(super) type GridBlock = unsafe fn(&[&RingGrid], f64, &[[f64; 3]], &mut [[f64; 3]]);

/// Signature of [`add_leaf`]; unsafe to call where [`available`] is false.
pub(crate) type LeafKernel = unsafe fn([&Lanes; 3], &Leaf, f64, [&mut [Lanes]; 4], &mut [Lanes; 3]);

/// Targets of a tree code's target block ([`add_leaf`]).
pub(crate) const LEAF_TARGETS: usize = 32;
type Lanes = [f64; LEAF_TARGETS];

/// One leaf of the tree code's near field: its distinct end nodes, and its edges as pairs of
/// indices into them with circulations and squared lengths.
pub(crate) struct Leaf<'a> {
    pub nodes: [&'a [f64]; 3],
    pub a: &'a [u32],
    pub b: &'a [u32],
    pub g: &'a [f64],
    pub l2: &'a [f64],
}

#[target_feature(enable = "avx512f")]
#[inline]
fn load(v: &[f64; 8]) -> __m512d {
    // SAFETY: `v` holds the eight lanes the load reads.
    unsafe { _mm512_loadu_pd(v.as_ptr()) }
}

#[target_feature(enable = "avx512f")]
#[inline]
fn store(v: &mut [f64; 8], x: __m512d) {
    // SAFETY: `v` holds the eight lanes the store writes.
    unsafe { _mm512_storeu_pd(v.as_mut_ptr(), x) }
}

/// Lanes `8 h .. 8 h + 8` of `v`.
fn part(v: &Lanes, h: usize) -> &[f64; 8] {
    v[8 * h..8 * h + 8].try_into().expect("8 h + 8 <= 32")
}

fn part_mut(v: &mut Lanes, h: usize) -> &mut [f64; 8] {
    (&mut v[8 * h..8 * h + 8])
        .try_into()
        .expect("8 h + 8 <= 32")
}

/// The tree code's near field on AVX-512: adds to `acc` (without 1/4π) the velocity that the
/// edges of `leaf` induce at the [`LEAF_TARGETS`] targets `t` (x, y, z lanes), Mook (`MODEL`
/// 0) or Vatistas (2) core. The distance to each node is taken once, as in
/// [`add_grid_block`], into the scratch `s` (x, y, z and distance lanes per node, at least as
/// many as the leaf has nodes); each edge then reads its two nodes' lanes from it.
///
/// Callers check [`available`] first.
#[target_feature(enable = "avx512f")]
pub(crate) fn add_leaf<const MODEL: u8>(
    t: [&Lanes; 3],
    leaf: &Leaf,
    rc2: f64,
    s: [&mut [Lanes]; 4],
    acc: &mut [Lanes; 3],
) {
    let [sx, sy, sz, sn] = s;
    let mut tv = [[_mm512_setzero_pd(); 3]; LEAF_TARGETS / 8];
    for (h, th) in tv.iter_mut().enumerate() {
        *th = [
            load(part(t[0], h)),
            load(part(t[1], h)),
            load(part(t[2], h)),
        ];
    }
    let [x, y, z] = leaf.nodes;
    for (k, ((x, y), z)) in x.iter().zip(y).zip(z).enumerate() {
        let p = [_mm512_set1_pd(*x), _mm512_set1_pd(*y), _mm512_set1_pd(*z)];
        for (h, th) in tv.iter().enumerate() {
            let r = reach_one::<MODEL>(th, &p, rc2);
            store(part_mut(&mut sx[k], h), r.x);
            store(part_mut(&mut sy[k], h), r.y);
            store(part_mut(&mut sz[k], h), r.z);
            store(part_mut(&mut sn[k], h), r.n);
        }
    }
    let reach_at = |k: usize, h: usize| Reach {
        x: load(part(&sx[k], h)),
        y: load(part(&sy[k], h)),
        z: load(part(&sz[k], h)),
        n: load(part(&sn[k], h)),
    };
    for h in 0..LEAF_TARGETS / 8 {
        let mut sum = [_mm512_setzero_pd(); 3];
        for (((a, b), g), l2) in leaf.a.iter().zip(leaf.b).zip(leaf.g).zip(leaf.l2) {
            let (a, b) = (*a as usize, *b as usize);
            edge::<MODEL>(&reach_at(a, h), &reach_at(b, h), *g, *l2, rc2, &mut sum);
        }
        for (ad, sd) in acc.iter_mut().zip(sum) {
            let v = part_mut(ad, h);
            store(v, _mm512_add_pd(load(v), sd));
        }
    }
}
