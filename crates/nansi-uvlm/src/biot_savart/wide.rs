//! The ring-lattice kernel and the tree code's near field vectorised over targets, for any
//! register width: AVX-512 ([`super::avx512`]) and AVX2 with FMA ([`super::avx2`]) each
//! implement [`Wide`] (one register of lanes and the edge formula written for it), and the
//! walk over the lattice below is shared.
//!
//! [`add_grid_block`] takes `W::LANES · H` targets at once, one per lane of `H` registers.
//! It walks each lattice's nodes row by row and keeps the current and the previous row's
//! distances in registers and in a row buffer of `cols + 1` entries (L1-resident). Each
//! edge's data is then a broadcast scalar, and no lanes are reduced. The portable kernel
//! instead vectorises over edges and keeps one target's distances to all nodes in scratch
//! memory, which it reads back twice per node (and which leaves the L2 cache for lattices
//! of more than about 60 000 nodes). Node row by node row, a block clear of the row's
//! [`super::Band`] takes the cut-off's short path (`CLEAR`), which gives the same bits.
//!
//! [`add_leaf`] is the tree code's near field on the same edge formula: a leaf's nodes are
//! not a structured lattice, so their distances go to a scratch array first.
//!
//! Each target is its own lane and sums its edges in the lattice's order, so its result does
//! not depend on the block it shares or on the thread count. It does differ from the portable
//! kernel's by round-off (another order, and on AVX-512 the refined square root).

#[cfg(target_arch = "x86_64")]
use super::{avx2, avx512};
use super::{CoreModel, RingGrid, WideEdge, FOUR_PI_INV};

// No closures in this file: a closure does not take its entry point's target features, so
// the intrinsics in it would not be inlined (measured: eight times slower).

/// Distance from a register of targets to one node: `t − p` and its length, zero for Mook's
/// cut-off (`MODEL` 0) within the core radius, which the edge formula reads as a target in
/// the node's end ball.
#[derive(Clone, Copy)]
pub(super) struct Reach<W> {
    pub x: W,
    pub y: W,
    pub z: W,
    pub n: W,
}

/// One register of `f64` lanes and the Biot–Savart edge formula on it.
///
/// The formula is split as `Γ w (r_a × r_b)`, and `r_a × r_b = e × r_b` with `e = b − a`:
/// the cross product of the node distance with a vector known before the targets are. On
/// the lattice, with Mook's cut-off, the two edges that end on each node then share one
/// cross product, `(Σ w_k Γ_k e_k) × r_b`, with `Γ_k e_k` broadcast: six operations per
/// edge instead of ten (a cross product of distances, `Γ w`, and three multiply-adds).
///
/// # Safety
/// Every method needs the CPU features of its implementation; they are called only from entry
/// points compiled with those features, into which they are inlined. `load` and `store` need
/// at least [`Self::LANES`] values.
pub(super) trait Wide: Copy {
    /// Lanes per register.
    const LANES: usize;
    unsafe fn splat(x: f64) -> Self;
    /// The first [`Self::LANES`] values of `v`.
    unsafe fn load(v: &[f64]) -> Self;
    /// Into the first [`Self::LANES`] values of `v`.
    unsafe fn store(self, v: &mut [f64]);
    unsafe fn add(self, other: Self) -> Self;
    unsafe fn mul(self, other: Self) -> Self;
    /// `self · m + a`, fused.
    unsafe fn mul_add(self, m: Self, a: Self) -> Self;
    /// `a − self · m`, fused.
    unsafe fn neg_mul_add(self, m: Self, a: Self) -> Self;
    /// The targets `t` (x, y, z) to the node `p` (broadcast), core radius `sqrt(rc2)`.
    unsafe fn reach<const MODEL: u8>(t: &[Self; 3], p: &[Self; 3], rc2: f64) -> Reach<Self>;
    /// The factor `w` of edge `a → b` of squared length `l2` and `r_a × r_b`: the edge
    /// induces `Γ w (r_a × r_b)` (without 1/4π), Mook (`MODEL` 0, `w` zero where cut off) or
    /// Vatistas (2) core; with `CLEAR` (Mook only) every lane is clear of the edge
    /// ([`super::pair_factor`]'s `CLEAR`). A caller that does not use the cross product
    /// leaves it uncomputed where `w` does not need it (the clear path): the functions are
    /// inlined and the dead operations dropped.
    unsafe fn edge<const MODEL: u8, const CLEAR: bool>(
        a: &Reach<Self>,
        b: &Reach<Self>,
        l2: f64,
        rc2: f64,
    ) -> (Self, [Self; 3]);
}

/// The entry points of one [`Wide`] type `$w`, compiled with the target features `$f`, with
/// `$h` registers of targets per lattice call: `grid_kernel` and `leaf_kernel` (Mook and
/// Vatistas cores; none for Lamb–Oseen, whose `exp` has no vector instruction).
macro_rules! entry_points {
    ($w:ty, $f:literal, $h:expr, $name:literal) => {
        #[target_feature(enable = $f)]
        unsafe fn add_grid_block<const MODEL: u8, const CHOOSE: bool>(
            grids: &[&RingGrid],
            rc2: f64,
            targets: &[[f64; 3]],
            out: &mut [[f64; 3]],
        ) {
            wide::add_grid_block::<$w, { $h }, MODEL, CHOOSE>(grids, rc2, targets, out)
        }

        /// The lattice kernel for `model`, if it has a version here.
        pub(super) fn grid_kernel(model: CoreModel) -> Option<GridKernel> {
            let (run, _general): (GridBlock, GridBlock) = match model {
                CoreModel::MookCutoff => (add_grid_block::<0, true>, add_grid_block::<0, false>),
                CoreModel::Vatistas2 => (add_grid_block::<2, true>, add_grid_block::<2, false>),
                CoreModel::LambOseen => return None,
            };
            Some(GridKernel {
                name: $name,
                block: <$w as Wide>::LANES * $h,
                run,
                #[cfg(test)]
                general: _general,
            })
        }

        #[target_feature(enable = $f)]
        unsafe fn add_leaf<const MODEL: u8>(
            t: [&Lanes; 3],
            leaf: &Leaf,
            rc2: f64,
            clear: bool,
            s: [&mut [Lanes]; 4],
            acc: &mut [Lanes; 3],
        ) {
            if MODEL == 0 && clear {
                wide::add_leaf::<$w, MODEL, true>(t, leaf, rc2, s, acc)
            } else {
                wide::add_leaf::<$w, MODEL, false>(t, leaf, rc2, s, acc)
            }
        }

        /// The near-field kernel for `model`, if it has a version here.
        pub(super) fn leaf_kernel(model: CoreModel) -> Option<LeafKernel> {
            match model {
                CoreModel::MookCutoff => Some(add_leaf::<0>),
                CoreModel::Vatistas2 => Some(add_leaf::<2>),
                CoreModel::LambOseen => None,
            }
        }
    };
}
pub(super) use entry_points;

/// Targets of one call of [`add_grid_block`] at most (two AVX-512 registers).
pub(super) const MAX_BLOCK: usize = 16;

/// One target block's kernel: `unsafe` to call where its CPU features are missing.
pub(super) type GridBlock = unsafe fn(&[&RingGrid], f64, &[[f64; 3]], &mut [[f64; 3]]);

/// A lattice kernel vectorised over targets and the number of targets it takes per call.
#[derive(Clone, Copy)]
pub(super) struct GridKernel {
    /// The instruction set, for messages.
    pub name: &'static str,
    pub block: usize,
    pub run: GridBlock,
    /// `run` with every row on the general path, which the choice of the short one must
    /// match bit for bit.
    #[cfg(test)]
    pub general: GridBlock,
}

/// The vectorised lattice kernels this CPU runs for `model`, widest first (none for
/// Lamb–Oseen, whose `exp` has no vector instruction).
pub(super) fn grid_kernels(model: CoreModel) -> Vec<GridKernel> {
    let mut out = Vec::new();
    #[cfg(target_arch = "x86_64")]
    {
        if avx512::available() {
            out.extend(avx512::grid_kernel(model));
        }
        if avx2::available() {
            out.extend(avx2::grid_kernel(model));
        }
    }
    out
}

/// The tree code's near field on one leaf: targets (x, y, z lanes), the leaf, `rc2`, whether
/// the block is clear of the leaf (Mook's short path), node scratch, accumulators. `unsafe`
/// to call where its CPU features are missing.
pub(crate) type LeafKernel =
    unsafe fn([&Lanes; 3], &Leaf, f64, bool, [&mut [Lanes]; 4], &mut [Lanes; 3]);

/// The near-field kernels this CPU runs for `model`, widest first (see [`grid_kernels`]).
pub(crate) fn leaf_kernels(model: CoreModel) -> Vec<LeafKernel> {
    let mut out = Vec::new();
    #[cfg(target_arch = "x86_64")]
    {
        if avx512::available() {
            out.extend(avx512::leaf_kernel(model));
        }
        if avx2::available() {
            out.extend(avx2::leaf_kernel(model));
        }
    }
    out
}

#[inline(always)]
unsafe fn reach_all<W: Wide, const H: usize, const MODEL: u8>(
    t: &[[W; 3]; H],
    x: f64,
    y: f64,
    z: f64,
    rc2: f64,
) -> [Reach<W>; H] {
    let p = [W::splat(x), W::splat(y), W::splat(z)];
    let mut r = [Reach {
        x: p[0],
        y: p[0],
        z: p[0],
        n: p[0],
    }; H];
    for (rh, th) in r.iter_mut().zip(t) {
        *rh = W::reach::<MODEL>(th, &p, rc2);
    }
    r
}

/// Adds to `acc` the velocity (without 1/4π) of edge `a → b` of circulation `g` and squared
/// length `l2`: `Γ w (r_a × r_b)` ([`Wide::edge`]).
#[inline(always)]
unsafe fn add_edge<W: Wide, const MODEL: u8, const CLEAR: bool>(
    a: &Reach<W>,
    b: &Reach<W>,
    g: f64,
    l2: f64,
    rc2: f64,
    acc: &mut [W; 3],
) {
    let (w, c) = W::edge::<MODEL, CLEAR>(a, b, l2, rc2);
    let gw = w.mul(W::splat(g));
    for (ad, cd) in acc.iter_mut().zip(c) {
        *ad = gw.mul_add(cd, *ad);
    }
}

/// One lattice edge that ends on a node: its first node's distances, and the edge.
type EdgeFrom<'a, W, const H: usize> = (&'a [Reach<W>; H], &'a WideEdge);

/// Adds to `acc` the velocity (without 1/4π) of the `N` edges `from` that end on the node at
/// distances `here`. For Mook's cut-off as `(Σ w_k Γ_k e_k) × r_here`, its clear path
/// taking no cross product per edge; for Vatistas' core, which needs each edge's cross
/// product anyway, edge by edge ([`add_edge`]).
#[inline(always)]
unsafe fn edges_into<
    W: Wide,
    const H: usize,
    const MODEL: u8,
    const CLEAR: bool,
    const N: usize,
>(
    here: &[Reach<W>; H],
    from: [EdgeFrom<W, H>; N],
    rc2: f64,
    acc: &mut [[W; 3]; H],
) {
    if MODEL != 0 {
        for h in 0..H {
            for (a, e) in &from {
                add_edge::<W, MODEL, CLEAR>(&a[h], &here[h], e.g, e.l2, rc2, &mut acc[h]);
            }
        }
        return;
    }
    let mut ge = [[W::splat(0.0); 3]; N];
    for (gk, (_, e)) in ge.iter_mut().zip(&from) {
        *gk = [W::splat(e.ge[0]), W::splat(e.ge[1]), W::splat(e.ge[2])];
    }
    for h in 0..H {
        let mut q = [W::splat(0.0); 3];
        for (k, ((a, e), gk)) in from.iter().zip(&ge).enumerate() {
            let (w, _) = W::edge::<MODEL, CLEAR>(&a[h], &here[h], e.l2, rc2);
            for (qd, gd) in q.iter_mut().zip(gk) {
                *qd = if k == 0 {
                    w.mul(*gd)
                } else {
                    w.mul_add(*gd, *qd)
                };
            }
        }
        cross_add(&q, &here[h], &mut acc[h]);
    }
}

/// `acc += q × r`.
#[inline(always)]
unsafe fn cross_add<W: Wide>(q: &[W; 3], r: &Reach<W>, acc: &mut [W; 3]) {
    acc[0] = q[1].mul_add(r.z, q[2].neg_mul_add(r.y, acc[0]));
    acc[1] = q[2].mul_add(r.x, q[0].neg_mul_add(r.z, acc[1]));
    acc[2] = q[0].mul_add(r.y, q[1].neg_mul_add(r.x, acc[2]));
}

/// Node row `i` of `grid`: its first node, then its other nodes, each with the spanwise edge
/// that ends on it (from its left neighbour) and, below row 0, the chordwise one (from the
/// node above, in the row buffer `row`, which row 0 fills). (Taking the next node's distances
/// before this node's edges, or all of a row's distances before its edges, measured no faster
/// on AVX2.)
#[inline(always)]
unsafe fn add_row<W: Wide, const H: usize, const MODEL: u8, const CLEAR: bool>(
    grid: &RingGrid,
    i: usize,
    t: &[[W; 3]; H],
    rc2: f64,
    row: &mut Vec<[Reach<W>; H]>,
    acc: &mut [[W; 3]; H],
) {
    let (c, c1) = (grid.cols, grid.cols + 1);
    let nodes = i * c1..(i + 1) * c1;
    let (x, y, z) = (
        &grid.x[nodes.clone()],
        &grid.y[nodes.clone()],
        &grid.z[nodes],
    );
    let span = &grid.wide_span[i * c..(i + 1) * c];
    let mut left = reach_all::<W, H, MODEL>(t, x[0], y[0], z[0], rc2);
    let rest = x[1..].iter().zip(&y[1..]).zip(&z[1..]).zip(span);
    if i == 0 {
        row.clear();
        row.push(left);
        for (((x, y), z), e) in rest {
            let here = reach_all::<W, H, MODEL>(t, *x, *y, *z, rc2);
            edges_into::<W, H, MODEL, CLEAR, 1>(&here, [(&left, e)], rc2, acc);
            row.push(here);
            left = here;
        }
        return;
    }
    let chord = &grid.wide_chord[(i - 1) * c1..i * c1];
    edges_into::<W, H, MODEL, CLEAR, 1>(&left, [(&row[0], &chord[0])], rc2, acc);
    row[0] = left;
    for ((((x, y), z), e), (ec, up)) in rest.zip(chord[1..].iter().zip(row[1..].iter_mut())) {
        let here = reach_all::<W, H, MODEL>(t, *x, *y, *z, rc2);
        edges_into::<W, H, MODEL, CLEAR, 2>(&here, [(&left, e), (&*up, ec)], rc2, acc);
        *up = here;
        left = here;
    }
}

/// Adds to `out[k]` the velocity \[m/s\] induced at `targets[k]` by the lattices `grids`, for
/// at most `W::LANES · H` targets, Mook cut-off (`MODEL` 0) or Vatistas core (2) of squared
/// radius `rc2`; with `CHOOSE`, on the short path for the rows that the block is clear of.
///
/// # Safety
/// The CPU has `W`'s features.
#[inline(always)]
pub(super) unsafe fn add_grid_block<
    W: Wide,
    const H: usize,
    const MODEL: u8,
    const CHOOSE: bool,
>(
    grids: &[&RingGrid],
    rc2: f64,
    targets: &[[f64; 3]],
    out: &mut [[f64; 3]],
) {
    let block = W::LANES * H;
    const { assert!(W::LANES * H <= MAX_BLOCK) };
    let n = targets.len().min(out.len()).min(block);
    if n == 0 {
        return;
    }
    // Unused lanes repeat the last target; their sums are dropped.
    let mut lanes = [[0.0; MAX_BLOCK]; 3];
    for k in 0..block {
        for (d, ld) in lanes.iter_mut().enumerate() {
            ld[k] = targets[k.min(n - 1)][d];
        }
    }
    let (lo, hi) = super::bounds(targets[..n].iter().copied());
    let mut t = [[W::splat(0.0); 3]; H];
    for (h, th) in t.iter_mut().enumerate() {
        for (td, ld) in th.iter_mut().zip(&lanes) {
            *td = W::load(&ld[h * W::LANES..]);
        }
    }
    let mut acc = [[W::splat(0.0); 3]; H];
    // One allocation per call: the longest row of any grid.
    let mut row = Vec::with_capacity(grids.iter().map(|g| g.cols + 1).max().unwrap_or(0));
    for grid in grids {
        if grid.x.is_empty() {
            continue;
        }
        for (i, band) in grid.bands.iter().enumerate() {
            if CHOOSE && MODEL == 0 && band.is_clear_of(lo, hi, rc2) {
                add_row::<W, H, MODEL, true>(grid, i, &t, rc2, &mut row, &mut acc);
            } else {
                add_row::<W, H, MODEL, false>(grid, i, &t, rc2, &mut row, &mut acc);
            }
        }
    }
    let mut sums = [[0.0; MAX_BLOCK]; 3];
    for (h, ah) in acc.iter().enumerate() {
        for (sd, ad) in sums.iter_mut().zip(ah) {
            ad.store(&mut sd[h * W::LANES..]);
        }
    }
    for (k, o) in out[..n].iter_mut().enumerate() {
        for (od, sd) in o.iter_mut().zip(&sums) {
            *od += sd[k] * FOUR_PI_INV;
        }
    }
}

/// Targets of a tree code's target block ([`add_leaf`]).
pub(crate) const LEAF_TARGETS: usize = 32;
pub(crate) type Lanes = [f64; LEAF_TARGETS];

/// One leaf of the tree code's near field: its distinct end nodes, and its edges as pairs of
/// indices into them with circulations and squared lengths.
pub(crate) struct Leaf<'a> {
    pub nodes: [&'a [f64]; 3],
    pub a: &'a [u32],
    pub b: &'a [u32],
    pub g: &'a [f64],
    pub l2: &'a [f64],
}

/// Register `h` of node `k`'s distances in the scratch `s` of [`add_leaf`].
#[inline(always)]
unsafe fn stored<W: Wide>(s: [&[Lanes]; 4], k: u32, h: usize) -> Reach<W> {
    let (k, at) = (k as usize, h * W::LANES..);
    Reach {
        x: W::load(&s[0][k][at.clone()]),
        y: W::load(&s[1][k][at.clone()]),
        z: W::load(&s[2][k][at.clone()]),
        n: W::load(&s[3][k][at]),
    }
}

/// The tree code's near field: adds to `acc` (without 1/4π) the velocity that the edges of
/// `leaf` induce at the [`LEAF_TARGETS`] targets `t` (x, y, z lanes), Mook (`MODEL` 0) or
/// Vatistas (2) core; `CLEAR` where every target is clear of every edge (Mook). The distance
/// to each node is taken once, as in [`add_grid_block`], into the scratch `s` (x, y, z and
/// distance lanes per node, at least as many as the leaf has nodes); each edge then reads its
/// two nodes' lanes from it.
///
/// # Safety
/// The CPU has `W`'s features.
#[inline(always)]
pub(super) unsafe fn add_leaf<W: Wide, const MODEL: u8, const CLEAR: bool>(
    t: [&Lanes; 3],
    leaf: &Leaf,
    rc2: f64,
    s: [&mut [Lanes]; 4],
    acc: &mut [Lanes; 3],
) {
    let [sx, sy, sz, sn] = s;
    const { assert!(LEAF_TARGETS.is_multiple_of(W::LANES) && W::LANES >= 4) };
    let regs = LEAF_TARGETS / W::LANES;
    let mut tv = [[W::splat(0.0); 3]; LEAF_TARGETS / 4];
    for (h, th) in tv[..regs].iter_mut().enumerate() {
        for (td, t) in th.iter_mut().zip(t) {
            *td = W::load(&t[h * W::LANES..]);
        }
    }
    let [x, y, z] = leaf.nodes;
    for (k, ((x, y), z)) in x.iter().zip(y).zip(z).enumerate() {
        let p = [W::splat(*x), W::splat(*y), W::splat(*z)];
        for (h, th) in tv[..regs].iter().enumerate() {
            let at = h * W::LANES..;
            let r = W::reach::<MODEL>(th, &p, rc2);
            r.x.store(&mut sx[k][at.clone()]);
            r.y.store(&mut sy[k][at.clone()]);
            r.z.store(&mut sz[k][at.clone()]);
            r.n.store(&mut sn[k][at]);
        }
    }
    let s = [&*sx, &*sy, &*sz, &*sn];
    for h in 0..regs {
        let mut sum = [W::splat(0.0); 3];
        for (((a, b), g), l2) in leaf.a.iter().zip(leaf.b).zip(leaf.g).zip(leaf.l2) {
            let (a, b) = (stored::<W>(s, *a, h), stored::<W>(s, *b, h));
            add_edge::<W, MODEL, CLEAR>(&a, &b, *g, *l2, rc2, &mut sum);
        }
        for (ad, sd) in acc.iter_mut().zip(sum) {
            let v = &mut ad[h * W::LANES..];
            W::load(v).add(sd).store(v);
        }
    }
}
