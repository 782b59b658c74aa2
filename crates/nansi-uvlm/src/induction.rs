//! Evaluation of the velocity induced by vortex lattices at many points: direct summation or a
//! Barnes–Hut tree code, behind one seam ([`Evaluator`], chosen by [`Induction`]).
//!
//! The tree code (Barnes & Hut 1986, with the vector-valued multipoles of vortex-particle
//! methods, e.g. Winckelmans & Leonard 1993; Lindsay & Krasny 2001 for the vortex-sheet
//! setting) treats each straight segment `a → b` of circulation Γ as its vorticity moments
//! about a cluster centre `c`: with `α = Γ (b − a)` at the midpoint `m`, `d = m − c`,
//! `t = (b − a)` and the exact moments of a uniform segment `d + u t`, `u ∈ [−1/2, 1/2]`
//! (`<u²> = 1/12`, `<u⁴> = 1/80`),
//!
//! * `M0 = Σ α`, `M1 = Σ α ⊗ d`, `M2 = Σ α ⊗ (d ⊗ d + t ⊗ t / 12)`,
//!   `M3 = Σ α ⊗ (d ⊗ d ⊗ d + (d ⊗ t ⊗ t + t ⊗ d ⊗ t + t ⊗ t ⊗ d) / 12)`,
//!   `M4 = Σ α ⊗ (d⊗d⊗d⊗d + (6 placements of t ⊗ t among d ⊗ d) / 12 + t⊗t⊗t⊗t / 80)`,
//!
//! and the far field `v(p) = −(1/4π) Σ α × ∇G(p − m)`, `G = 1/|r|`, is its Taylor series in `d`
//! up to the fifth derivatives of `G` (hexadecapole order). Clusters of vortex rings are
//! dipole-dominated (a closed ring has `M0 = 0`), so the first term left out (fifth moments)
//! falls as `θ⁴` against a cluster's own field. Over a whole wake each accepted cluster adds a
//! small part of a target's velocity, and the RMS error measured falls as `θ⁶`
//! ([`InductionParams::opening_ratio`]). A parent's moments are its children's, translated
//! exactly to its centre. A cluster of radius `s` (every segment inside the sphere) is accepted
//! for a block of targets whose sphere of radius `s_t` lies at centre distance `D` when
//! `s ≤ θ (D − s_t)`, so every target sees the cluster under the opening ratio `θ` or less;
//! otherwise its children are opened, and leaves are summed directly with the segment formula
//! and core model of [`crate::biot_savart`], vectorised over the block's targets, each leaf's
//! nodes shared by its edges as in the ring-lattice kernel. Vortex cores matter only in the
//! near field, which is always direct. (The smooth cores act on the distance to a segment's
//! infinite line, so they also damp a far segment whose line passes within the core radius of
//! a target; the multipole keeps its small velocity, and on long straight wakes this
//! difference, not the truncation, can dominate the error against direct summation. Mook's
//! cut-off acts on the distance to the segment itself and has no such far effect.)
//!
//! Sources and targets are both sorted into k-d trees (median split of the longest side,
//! deterministic). Blocks of targets run in parallel on rayon, each with its own fixed traversal
//! order, so results are identical for any thread count.

use crate::biot_savart::wide::{self, LeafKernel};
use crate::biot_savart::{
    add_grid_velocities, mul_add, node_distance, pair_factor, CoreModel, RingGrid, CLEAR_SLACK,
    LANES,
};
use crate::error::{positive, Result};
use crate::vec3::{add, dot, sub, V3};
use multiversion::{
    multiversion,
    target::{match_target, target_cfg_f},
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::ops::Range;

const FOUR_PI_INV: f64 = 1.0 / (4.0 * std::f64::consts::PI);

/// Segments per source leaf.
const SOURCE_LEAF: usize = 48;
/// Targets per target block.
const TARGET_LEAF: usize = 32;

/// How induced velocities are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Induction {
    /// Direct summation over all segments (the ring-lattice kernel): exact, O(N M).
    Direct,
    /// Barnes–Hut tree code with the relative tolerance of [`InductionParams::tolerance`].
    Tree,
    /// Direct while the wake rows behind the first have fewer than
    /// [`InductionParams::auto_min_segments`] segments, tree from there. Default.
    #[default]
    Auto,
}

/// Choice and accuracy of the induced-velocity evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(default)]
pub struct InductionParams {
    /// Evaluator. Default [`Induction::Auto`].
    pub method: Induction,
    /// Requested relative RMS error of the tree code's induced velocities against direct
    /// summation at control and load points ([`Purpose::Surface`]) \[-\], > 0. Default 1e-7:
    /// with it (and [`Self::advance_tolerance`]'s default) the lift histories of the rigid
    /// free-wake tests (rect-ar8, a HALE-like half wing) move by less than 1e-7 relative
    /// (9.8e-9, 4.8e-8).
    /// With Mook's cut-off, which acts on the distance to each segment, it is met for cores up
    /// to at least half a panel (on a rolled-up wake with the cut-off at half a panel: 0.49x the
    /// tolerance at 1e-5, 0.31x at 1e-7). The smooth cores act on the distance to each segment's infinite
    /// line and so also damp far segments lined up with a target, which the multipoles cannot:
    /// met for those cores up to about a tenth of a panel; at half a panel the error is
    /// 1.5-2.6x the tolerance at 1e-5 and 6-9x at 1e-7 (`tests/tree_induction.rs`).
    pub tolerance: f64,
    /// [`Self::tolerance`] for the velocities at the free wake's own nodes
    /// ([`Purpose::WakeAdvance`]) \[-\], > 0. Default 1e-5. These only move the wake, by
    /// `v dt` a step: an error in them shifts the wake's nodes, which the surface sees at a
    /// distance, where one in the velocities at control points changes the circulations at
    /// once: on an AR 8 wing, 1e-3 here moves the lift by 6.4e-8 relative, 1e-3 at the surface
    /// by 4.9e-5 (`tests/tree_runs.rs`). Measured against direct summation, with the surface at
    /// 1e-7 (advance at 1e-7, then 1e-5): rect-ar8 lift 9.1e-9, then 9.8e-9; the HALE-like
    /// half wing 4.7e-8, then 4.8e-8; the coupled HALE's first 10 s, lift 7.1e-7 both (the
    /// floor of the coupling's own convergence), tip deflection 1.2e-7, then 5.9e-8. The
    /// wake's advance is the largest evaluation of a free-wake run (`crates/nansi-uvlm/BENCHMARKS.md`).
    pub advance_tolerance: f64,
    /// Segments (images included) of the wake rows behind the first from which
    /// [`Induction::Auto`] uses the tree code \[-\], >= 1. Default 8000. Those rows do not move
    /// within a time step, so their tree is built once per step and serves the right-hand sides
    /// and loads of every coupling sub-iteration and the free wake's advance
    /// ([`crate::Uvlm`]); the crossover was measured on whole runs (`crates/nansi-uvlm/BENCHMARKS.md`).
    /// The bound rings and wake row 0, which move with the surface, are counted on their own:
    /// at control and load points they are summed directly below this count.
    pub auto_min_segments: usize,
}

impl Default for InductionParams {
    fn default() -> Self {
        Self {
            method: Induction::Auto,
            tolerance: 1e-7,
            advance_tolerance: 1e-5,
            auto_min_segments: 8000,
        }
    }
}

impl InductionParams {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        positive("wake.induction_tolerance", self.tolerance)?;
        positive("wake.induction_advance_tolerance", self.advance_tolerance)?;
        crate::error::count("wake.induction_auto_min_segments", self.auto_min_segments)?;
        Ok(())
    }

    /// The requested error of the velocities for `purpose` \[-\].
    pub fn tolerance_for(&self, purpose: Purpose) -> f64 {
        match purpose {
            Purpose::Surface => self.tolerance,
            Purpose::WakeAdvance => self.advance_tolerance,
        }
    }

    /// Barnes–Hut opening ratio for the tolerance of `purpose` and the core `model`,
    /// `θ = (tolerance / C)^(1/6)`, at most 0.7. On the tests' wakes (random, clustered,
    /// rolled-up, at tolerances 1e-3 to 1e-7) the RMS error of the hexadecapole expansion with
    /// Mook's cut-off is `C θ⁶` with `C` from 0.0006 to 0.012 (0.0033 on the benchmark's wake
    /// sheet), so `C = 0.02` for it. The smooth cores keep `C = 0.1`: they damp far segments
    /// whose infinite line passes within `rc` of a target, however far away, an error the
    /// expansion cannot see (on the benchmark's sheet, with the cut-off then also acting on
    /// the line, `C = 0.04` gave 1.14e-7 at a tolerance of 1e-7).
    pub fn opening_ratio(&self, purpose: Purpose, model: CoreModel) -> f64 {
        let c = match model {
            CoreModel::MookCutoff => 0.02,
            CoreModel::LambOseen | CoreModel::Vatistas2 => 0.1,
        };
        (self.tolerance_for(purpose) / c).powf(1.0 / 6.0).min(0.7)
    }

    /// The evaluator of the velocities for `purpose` in a step whose wake rows behind the
    /// first have `fixed_segments` segments, with vortex core `model`.
    pub fn evaluator(
        &self,
        fixed_segments: usize,
        model: CoreModel,
        purpose: Purpose,
    ) -> Evaluator {
        let tree = Evaluator::Tree {
            theta: self.opening_ratio(purpose, model),
        };
        match self.method {
            Induction::Direct => Evaluator::Direct,
            Induction::Tree => tree,
            Induction::Auto if fixed_segments >= self.auto_min_segments => tree,
            Induction::Auto => Evaluator::Direct,
        }
    }
}

/// What induced velocities are for, which sets the tolerance they are evaluated to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    /// At control and load points: they set the circulations and the loads
    /// ([`InductionParams::tolerance`]).
    Surface,
    /// At the free wake's nodes, which they move ([`InductionParams::advance_tolerance`]).
    WakeAdvance,
}

/// The seam between induced-velocity evaluators: each adds to `out[i]` the velocity \[m/s\]
/// induced at `targets[i]` \[m\] by the ring lattices `grids` (core `model` of radius `rc`
/// \[m\]), deterministically for any thread count. A further evaluator (e.g. on a GPU) is one
/// more variant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Evaluator {
    /// Direct summation with [`add_grid_velocities`].
    Direct,
    /// Tree code with opening ratio `theta` \[-\] (see the module docs).
    Tree {
        /// Opening ratio θ, cluster radius over distance, in (0, 1).
        theta: f64,
    },
}

impl Evaluator {
    /// Adds the induced velocities (see [`Evaluator`]).
    pub fn add_velocities(
        &self,
        grids: &[&RingGrid],
        model: CoreModel,
        rc: f64,
        targets: &[V3],
        out: &mut [V3],
    ) {
        match *self {
            Evaluator::Direct => add_grid_velocities(grids, model, rc, targets, out),
            Evaluator::Tree { theta } => {
                SourceTree::new(grids).add_velocities(theta, model, rc, targets, out)
            }
        }
    }
}

/// A source tree kept while the data its lattices are built from stay bit for bit the same.
/// Within a time step the wake rows behind the first do not move, so one tree of them serves
/// every coupling sub-iteration and the wake's advance. A tree is a function of its lattices
/// alone (deterministic build), so keeping it changes no result.
#[derive(Debug, Default)]
pub(crate) struct TreeCache {
    /// The bits of the nodes and circulations the kept tree's lattices were built from.
    key: Vec<u64>,
    tree: Option<SourceTree>,
}

impl TreeCache {
    /// The tree of the lattices `grids()`, which are a function of `key` (nodes \[m\] and
    /// circulations \[m²/s\]) alone: the tree of the last call when its key was this one,
    /// without building the lattices (a wake of 1e4 rings copied and compared at every
    /// sub-iteration's evaluations took 4 % of a HALE run).
    pub(crate) fn tree(
        &mut self,
        key: (&[V3], &[f64]),
        grids: impl FnOnce() -> Vec<RingGrid>,
    ) -> &SourceTree {
        let bits = key.0.iter().flatten().chain(key.1).map(|x| x.to_bits());
        let same = self.tree.is_some() && self.key.iter().copied().eq(bits.clone());
        if !same {
            let grids = grids();
            let refs: Vec<&RingGrid> = grids.iter().collect();
            self.tree = Some(SourceTree::new(&refs));
            self.key.clear();
            self.key.extend(bits);
        }
        self.tree.as_ref().expect("built above")
    }

    /// The kept tree, if any.
    pub(crate) fn kept(&self) -> Option<&SourceTree> {
        self.tree.as_ref()
    }
}

/// Segment with its vortex-particle data and its end nodes' numbers (unique over the tree's
/// lattices).
#[derive(Debug, Clone, Copy)]
struct Segment {
    a: V3,
    b: V3,
    g: f64,
    ka: usize,
    kb: usize,
}

impl Segment {
    fn mid(&self) -> V3 {
        [
            0.5 * (self.a[0] + self.b[0]),
            0.5 * (self.a[1] + self.b[1]),
            0.5 * (self.a[2] + self.b[2]),
        ]
    }
}

/// What the tree build sorts a segment by, with the segment's number: its midpoint and
/// half-length. Every level of the build reads and moves these: 40 bytes, where a segment
/// with its number is 80.
#[derive(Debug, Clone, Copy)]
struct Key {
    mid: V3,
    half_length: f64,
    index: usize,
}

impl Key {
    fn of(index: usize, s: &Segment) -> Self {
        let t = sub(s.b, s.a);
        Self {
            mid: s.mid(),
            half_length: 0.5 * dot(t, t).sqrt(),
            index,
        }
    }
}

/// Index pairs of the 6 components of a symmetric 2-tensor: (xx, yy, zz, xy, xz, yz).
const SYM2_COMPONENTS: [[usize; 2]; 6] = [[0, 0], [1, 1], [2, 2], [0, 1], [0, 2], [1, 2]];

/// Representative index triples of the 10 components of a symmetric 3-tensor.
const SYM3_COMPONENTS: [[usize; 3]; 10] = [
    [0, 0, 0],
    [1, 1, 1],
    [2, 2, 2],
    [0, 0, 1],
    [0, 0, 2],
    [0, 1, 1],
    [1, 1, 2],
    [0, 2, 2],
    [1, 2, 2],
    [0, 1, 2],
];

/// Number of index triples that [`SYM3_COMPONENTS`]`[k]` stands for in a full contraction.
const SYM3_MULTIPLICITY: [f64; 10] = [1.0, 1.0, 1.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 6.0];

/// Representative index quadruples of the 15 components of a symmetric 4-tensor.
const SYM4_COMPONENTS: [[usize; 4]; 15] = [
    [0, 0, 0, 0],
    [1, 1, 1, 1],
    [2, 2, 2, 2],
    [0, 0, 0, 1],
    [0, 0, 0, 2],
    [0, 1, 1, 1],
    [1, 1, 1, 2],
    [0, 2, 2, 2],
    [1, 2, 2, 2],
    [0, 0, 1, 1],
    [0, 0, 2, 2],
    [1, 1, 2, 2],
    [0, 0, 1, 2],
    [0, 1, 1, 2],
    [0, 1, 2, 2],
];

/// Number of index quadruples that [`SYM4_COMPONENTS`]`[k]` stands for in a full contraction.
const SYM4_MULTIPLICITY: [f64; 15] = [
    1.0, 1.0, 1.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 6.0, 6.0, 6.0, 12.0, 12.0, 12.0,
];

/// How often each of the indices 0, 1, 2 occurs in `idx`.
const fn index_counts(idx: &[usize]) -> [usize; 3] {
    let mut n = [0; 3];
    let mut k = 0;
    while k < idx.len() {
        n[idx[k]] += 1;
        k += 1;
    }
    n
}

/// Position in `table` of the symmetric-tensor component that the index tuple `idx` is an
/// entry of: the representative with the same index counts.
const fn component<const K: usize>(table: &[[usize; K]], idx: [usize; K]) -> usize {
    let want = index_counts(&idx);
    let mut c = 0;
    while c < table.len() {
        let have = index_counts(&table[c]);
        if have[0] == want[0] && have[1] == want[1] && have[2] == want[2] {
            return c;
        }
        c += 1;
    }
    panic!("the table lists every component")
}

/// Component of every symmetric 2-, 3- and 4-tensor entry, looked up, not searched: the tree
/// build takes them in its inner loops.
const SYM2_OF: [[usize; 3]; 3] = {
    let mut t = [[0; 3]; 3];
    let mut k = 0;
    while k < 9 {
        let (j, l) = (k / 3, k % 3);
        t[j][l] = component(&SYM2_COMPONENTS, [j, l]);
        k += 1;
    }
    t
};
const SYM3_OF: [[[usize; 3]; 3]; 3] = {
    let mut t = [[[0; 3]; 3]; 3];
    let mut k = 0;
    while k < 27 {
        let (j, l, q) = (k / 9, k / 3 % 3, k % 3);
        t[j][l][q] = component(&SYM3_COMPONENTS, [j, l, q]);
        k += 1;
    }
    t
};
const SYM4_OF: [[[[usize; 3]; 3]; 3]; 3] = {
    let mut t = [[[[0; 3]; 3]; 3]; 3];
    let mut k = 0;
    while k < 81 {
        let (i, j, l, q) = (k / 27, k / 9 % 3, k / 3 % 3, k % 3);
        t[i][j][l][q] = component(&SYM4_COMPONENTS, [i, j, l, q]);
        k += 1;
    }
    t
};

/// Component of the symmetric 2-tensor entry `(j, l)` in [`SYM2_COMPONENTS`].
fn sym2(j: usize, l: usize) -> usize {
    SYM2_OF[j][l]
}

/// Component of the symmetric 3-tensor entry `(j, l, q)` in [`SYM3_COMPONENTS`].
fn sym3(j: usize, l: usize, q: usize) -> usize {
    SYM3_OF[j][l][q]
}

/// Component of the symmetric 4-tensor entry `(i, j, k, l)` in [`SYM4_COMPONENTS`].
fn sym4(i: usize, j: usize, k: usize, l: usize) -> usize {
    SYM4_OF[i][j][k][l]
}

/// The terms `(a, m, sign)` of the Levi-Civita contraction `Σ ε_{iam} W[a][m]` for each `i`.
const LEVI_CIVITA: [[(usize, usize, f64); 2]; 3] = [
    [(1, 2, 1.0), (2, 1, -1.0)],
    [(2, 0, 1.0), (0, 2, -1.0)],
    [(0, 1, 1.0), (1, 0, -1.0)],
];

/// Multipole moments of a cluster about its centre (see the module docs). `m2[a]` holds the
/// symmetric `M2^{a··}` in the order of [`SYM2_COMPONENTS`], `m3[a]` the symmetric
/// `M3^{a···} = Σ α_a (d ⊗ d ⊗ d + sym(d ⊗ t ⊗ t) / 4)` in the order of [`SYM3_COMPONENTS`],
/// `m4[a]` the symmetric `M4^{a····}` in the order of [`SYM4_COMPONENTS`].
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    m0: V3,
    m1: [V3; 3],
    m2: [[f64; 6]; 3],
    m3: [[f64; 10]; 3],
    m4: [[f64; 15]; 3],
}

impl Moments {
    /// Compiled for wider vectors where the CPU has them (no fused operations: the same bits).
    #[allow(clippy::needless_range_loop)] // tensor indices
    #[multiversion(targets("x86_64+avx2+avx", "aarch64+neon"))]
    fn of(segments: &[Segment], c: V3) -> Moments {
        let mut m = Moments::default();
        for s in segments {
            let t = sub(s.b, s.a);
            let d = sub(s.mid(), c);
            // The moments of the uniform segment d + u t, u in [-1/2, 1/2], with <u²> = 1/12 and
            // <u⁴> = 1/80, in terms of w = t / √12, so that t t / 12 = w w and
            // t t t t / 80 = 1.8 w w w w (no divisions in this loop).
            let w = t.map(|x| x * (1.0f64 / 12.0).sqrt());
            // Loops, not `[T; N]::map`: its closures stay calls in the tree build's hot path.
            let mut q = [0.0; 6];
            for (qk, &[j, l]) in q.iter_mut().zip(&SYM2_COMPONENTS) {
                *qk = d[j] * d[l] + w[j] * w[l];
            }
            let mut o = [0.0; 10];
            for (ok, &[j, l, q]) in o.iter_mut().zip(&SYM3_COMPONENTS) {
                *ok = d[j] * d[l] * d[q]
                    + (d[j] * w[l] * w[q] + w[j] * d[l] * w[q] + w[j] * w[l] * d[q]);
            }
            let mut h = [0.0; 15];
            for (hk, &[i, j, k, l]) in h.iter_mut().zip(&SYM4_COMPONENTS) {
                *hk = d[i] * d[j] * d[k] * d[l]
                    + (w[i] * w[j] * d[k] * d[l]
                        + w[i] * w[k] * d[j] * d[l]
                        + w[i] * w[l] * d[j] * d[k]
                        + w[j] * w[k] * d[i] * d[l]
                        + w[j] * w[l] * d[i] * d[k]
                        + w[k] * w[l] * d[i] * d[j])
                    + 1.8 * (w[i] * w[j] * w[k] * w[l]);
            }
            for a in 0..3 {
                let alpha = s.g * t[a];
                m.m0[a] += alpha;
                for (k, hk) in h.iter().enumerate() {
                    m.m4[a][k] += alpha * hk;
                }
                for (k, ok) in o.iter().enumerate() {
                    m.m3[a][k] += alpha * ok;
                }
                for j in 0..3 {
                    m.m1[a][j] += alpha * d[j];
                }
                for (k, qk) in q.iter().enumerate() {
                    m.m2[a][k] += alpha * qk;
                }
            }
        }
        m
    }

    /// The moments about a centre `e` \[m\] below this one (each offset `d` becomes `d + e`):
    /// the exact translation of the moments of a child cluster to its parent's centre, so a
    /// parent never reads its segments again.
    #[allow(clippy::needless_range_loop)] // tensor indices
    fn shifted(&self, e: V3) -> Self {
        let mut m = *self;
        for a in 0..3 {
            let (m0, m1, m2, m3) = (self.m0[a], self.m1[a], self.m2[a], self.m3[a]);
            for j in 0..3 {
                m.m1[a][j] += m0 * e[j];
            }
            for (k, &[j, l]) in SYM2_COMPONENTS.iter().enumerate() {
                m.m2[a][k] += m1[j] * e[l] + m1[l] * e[j] + m0 * e[j] * e[l];
            }
            for (k, &[j, l, q]) in SYM3_COMPONENTS.iter().enumerate() {
                m.m3[a][k] += e[q] * m2[sym2(j, l)]
                    + e[l] * m2[sym2(j, q)]
                    + e[j] * m2[sym2(l, q)]
                    + m1[j] * e[l] * e[q]
                    + m1[l] * e[j] * e[q]
                    + m1[q] * e[j] * e[l]
                    + m0 * e[j] * e[l] * e[q];
            }
            for (k, &[i, j, l, q]) in SYM4_COMPONENTS.iter().enumerate() {
                m.m4[a][k] += e[i] * m3[sym3(j, l, q)]
                    + e[j] * m3[sym3(i, l, q)]
                    + e[l] * m3[sym3(i, j, q)]
                    + e[q] * m3[sym3(i, j, l)]
                    + e[i] * e[j] * m2[sym2(l, q)]
                    + e[i] * e[l] * m2[sym2(j, q)]
                    + e[i] * e[q] * m2[sym2(j, l)]
                    + e[j] * e[l] * m2[sym2(i, q)]
                    + e[j] * e[q] * m2[sym2(i, l)]
                    + e[l] * e[q] * m2[sym2(i, j)]
                    + e[j] * e[l] * e[q] * m1[i]
                    + e[i] * e[l] * e[q] * m1[j]
                    + e[i] * e[j] * e[q] * m1[l]
                    + e[i] * e[j] * e[l] * m1[q]
                    + m0 * e[i] * e[j] * e[l] * e[q];
            }
        }
        m
    }

    fn plus(mut self, o: &Self) -> Self {
        for a in 0..3 {
            self.m0[a] += o.m0[a];
            for j in 0..3 {
                self.m1[a][j] += o.m1[a][j];
            }
            for k in 0..6 {
                self.m2[a][k] += o.m2[a][k];
            }
            for k in 0..10 {
                self.m3[a][k] += o.m3[a][k];
            }
            for k in 0..15 {
                self.m4[a][k] += o.m4[a][k];
            }
        }
        self
    }
}

/// The far field of a cluster as the coefficients of one evaluation, so that a target costs
/// 210 multiply-adds. With `r = p − c`, the expansion of the module docs,
/// `W[a][m] = Σ_n (−1)ⁿ/n! Mn · ∂ⁿ ∂_m G(r)` for `n ≤ 4` (moments of component `a`), with
/// `∂⁴G = 105 rrrr/r⁹ − 15 (δ rr, 6 terms)/r⁷ + 3 (δδ, 3 terms)/r⁵` and
/// `∂⁵G = −945 rrrrr/r¹¹ + 105 (δ rrr, 10 terms)/r⁹ − 15 (δδ r, 15 terms)/r⁷`, is
/// `W[a][m] = R_a r_m + X[a][m]` with
///
/// * `R_a = −M0 /r³ − 3 M1·r /r⁵ + 1.5 T2 /r⁵ − 7.5 r·M2·r /r⁷ + 7.5 T3·r /r⁷ − 1.875 T4 /r⁷
///   − 17.5 M3·rrr /r⁹ + 26.25 r·T4·r /r⁹ − 39.375 M4·rrrr /r¹¹`,
/// * `X[a][m] = M1_m /r³ + 3 (M2 r)_m /r⁵ − 1.5 (T3)_m /r⁵ + 7.5 (M3 rr)_m /r⁷
///   − 7.5 (T4 r)_m /r⁷ + 17.5 (M4 rrr)_m /r⁹`
///
/// (`T2`, `T3`, `T4` the traces of `M2`, `M3`, `M4` over one pair of indices, `T4` without
/// indices its double trace), and the velocity
/// `v_i = −(1/4π) ε_{iam} W[a][m] = −(1/4π) ((R × r)_i + ε_{iam} X[a][m])`. The constant
/// factors, the traces and the Levi-Civita contraction of `X` are folded in here.
///
/// Both `R_a` and `Y_i = ε_{iam} X[a][m]` are sums of coefficients times the 46 functions
/// `r^k / r^n` above; `Y` needs 24 of them (all but `1/r⁷`, `rr/r⁹` and `rrrr/r¹¹`). A
/// target therefore takes each function once, as it is formed, into six accumulators (one
/// fused multiply-add each where the CPU has them), which keeps few values live at a time.
#[derive(Debug, Clone, Copy)]
struct FarField {
    /// Coefficients of `R_0, R_1, R_2, Y_0, Y_1, Y_2` for each function of [`Basis`] used by
    /// both: `1/r³`, `r/r⁵` (3), `1/r⁵`, `rr/r⁷` (6, as [`SYM2_COMPONENTS`], off-diagonals
    /// doubled), `r/r⁷` (3), `rrr/r⁹` (10, as [`SYM3_COMPONENTS`], with their multiplicities).
    shared: [[f64; 6]; SHARED_BASIS],
    /// Coefficients of `R_0, R_1, R_2` for the functions of `R` alone: `1/r⁷`, `rr/r⁹` (6),
    /// `rrrr/r¹¹` (15, as [`SYM4_COMPONENTS`]).
    radial: [[f64; 3]; RADIAL_BASIS],
}

/// Functions of the far field's evaluation that `R` and `Y` share, and that only `R` has.
const SHARED_BASIS: usize = 24;
const RADIAL_BASIS: usize = 22;

/// Positions of the groups of functions in [`FarField::shared`] and [`FarField::radial`].
struct Basis;

impl Basis {
    const IR3: usize = 0;
    const R5: usize = 1;
    const IR5: usize = 4;
    const RR7: usize = 5;
    const R7: usize = 11;
    const RRR9: usize = 14;
    const IR7: usize = 0;
    const RR9: usize = 1;
    const RRRR11: usize = 7;
}

impl Default for FarField {
    fn default() -> Self {
        Self {
            shared: [[0.0; 6]; SHARED_BASIS],
            radial: [[0.0; 3]; RADIAL_BASIS],
        }
    }
}

/// Off-diagonal components of a symmetric 2-tensor count twice in a full contraction.
fn sym2_multiplicity(k: usize) -> f64 {
    if k < 3 {
        1.0
    } else {
        2.0
    }
}

/// The symmetric 2-tensor monomials of `r` times `w`, in the order of [`SYM2_COMPONENTS`].
#[inline(always)]
fn sym2_monomials([x, y, z]: V3, w: f64) -> [f64; 6] {
    let (xw, yw, zw) = (x * w, y * w, z * w);
    [xw * x, yw * y, zw * z, xw * y, xw * z, yw * z]
}

impl FarField {
    #[allow(clippy::needless_range_loop)] // tensor indices
    fn new(m: &Moments) -> Self {
        let s = -FOUR_PI_INV;
        let mut f = FarField::default();
        let (sh, ra) = (&mut f.shared, &mut f.radial);
        // Traces per a: T3_m = Σ_l M3(l l m), T4_jl = Σ_i M4(i i j l), TT4 = Σ_j T4_jj.
        let mut t3 = [[0.0; 3]; 3];
        let mut t4 = [[0.0; 6]; 3];
        for a in 0..3 {
            for mm in 0..3 {
                t3[a][mm] = (0..3).map(|l| m.m3[a][sym3(l, l, mm)]).sum();
            }
            for (k, &[j, l]) in SYM2_COMPONENTS.iter().enumerate() {
                t4[a][k] = (0..3).map(|i| m.m4[a][sym4(i, i, j, l)]).sum();
            }
            let tt4 = t4[a][0] + t4[a][1] + t4[a][2];
            sh[Basis::IR3][a] = -s * m.m0[a];
            for j in 0..3 {
                sh[Basis::R5 + j][a] = -3.0 * s * m.m1[a][j];
                sh[Basis::R7 + j][a] = 7.5 * s * t3[a][j];
            }
            sh[Basis::IR5][a] = 1.5 * s * (m.m2[a][0] + m.m2[a][1] + m.m2[a][2]);
            for k in 0..6 {
                sh[Basis::RR7 + k][a] = -7.5 * s * sym2_multiplicity(k) * m.m2[a][k];
                ra[Basis::RR9 + k][a] = 26.25 * s * sym2_multiplicity(k) * t4[a][k];
            }
            ra[Basis::IR7][a] = -1.875 * s * tt4;
            for k in 0..10 {
                sh[Basis::RRR9 + k][a] = -17.5 * s * SYM3_MULTIPLICITY[k] * m.m3[a][k];
            }
            for k in 0..15 {
                ra[Basis::RRRR11 + k][a] = -39.375 * s * SYM4_MULTIPLICITY[k] * m.m4[a][k];
            }
        }
        for (i, terms) in LEVI_CIVITA.iter().enumerate() {
            let y = 3 + i;
            for &(a, mm, sign) in terms {
                let g = sign * s;
                sh[Basis::IR3][y] += g * m.m1[a][mm];
                for j in 0..3 {
                    sh[Basis::R5 + j][y] += 3.0 * g * m.m2[a][sym2(mm, j)];
                    sh[Basis::R7 + j][y] += -7.5 * g * t4[a][sym2(mm, j)];
                }
                sh[Basis::IR5][y] += -1.5 * g * t3[a][mm];
                for (k, &[j, l]) in SYM2_COMPONENTS.iter().enumerate() {
                    sh[Basis::RR7 + k][y] +=
                        7.5 * g * sym2_multiplicity(k) * m.m3[a][sym3(mm, j, l)];
                }
                for (k, &[j, l, q]) in SYM3_COMPONENTS.iter().enumerate() {
                    sh[Basis::RRR9 + k][y] +=
                        17.5 * g * SYM3_MULTIPLICITY[k] * m.m4[a][sym4(mm, j, l, q)];
                }
            }
        }
        f
    }

    /// Velocity \[m/s\] at offset `r = p − c` from the centre; `FUSED`: see [`mul_add`].
    /// Each function is formed where it is taken, so that few values are live at once: a
    /// block of targets then stays in registers.
    #[inline(always)]
    fn velocity<const FUSED: bool>(&self, r: V3) -> V3 {
        let [x, y, z] = r;
        let ir2 = 1.0 / (x * x + y * y + z * z);
        let ir3 = ir2 * ir2.sqrt();
        let ir5 = ir3 * ir2;
        let ir7 = ir5 * ir2;
        let ir9 = ir7 * ir2;
        let ir11 = ir9 * ir2;
        // R_0..2 then Y_0..2.
        let mut acc = [0.0; 6];
        let (sh, ra) = (&self.shared, &self.radial);
        take::<FUSED, 6>(&mut acc, &sh[Basis::IR3], ir3);
        take::<FUSED, 6>(&mut acc, &sh[Basis::IR5], ir5);
        take::<FUSED, 3>(&mut acc, &ra[Basis::IR7], ir7);
        for (j, rj) in r.into_iter().enumerate() {
            take::<FUSED, 6>(&mut acc, &sh[Basis::R5 + j], rj * ir5);
            take::<FUSED, 6>(&mut acc, &sh[Basis::R7 + j], rj * ir7);
        }
        // rr/r⁷ and rr/r⁹ in the order of SYM2_COMPONENTS, and from the latter rrr/r⁹ in the
        // order of SYM3_COMPONENTS.
        let (rr7, rr9) = (sym2_monomials(r, ir7), sym2_monomials(r, ir9));
        for (k, (p7, p9)) in rr7.into_iter().zip(rr9).enumerate() {
            take::<FUSED, 6>(&mut acc, &sh[Basis::RR7 + k], p7);
            take::<FUSED, 3>(&mut acc, &ra[Basis::RR9 + k], p9);
        }
        // The products below are written out, not looped over SYM3_COMPONENTS and
        // SYM4_COMPONENTS: indexed at run time, the monomial arrays go to the stack, and the
        // tree evaluation ran 3x slower (measured).
        let rrr = |k: usize, phi: f64, acc: &mut [f64; 6]| {
            take::<FUSED, 6>(acc, &sh[Basis::RRR9 + k], phi);
        };
        let [xx, yy, zz, xy] = [rr9[0], rr9[1], rr9[2], rr9[3]];
        rrr(0, xx * x, &mut acc);
        rrr(3, xx * y, &mut acc);
        rrr(4, xx * z, &mut acc);
        rrr(1, yy * y, &mut acc);
        rrr(5, yy * x, &mut acc);
        rrr(6, yy * z, &mut acc);
        rrr(2, zz * z, &mut acc);
        rrr(7, zz * x, &mut acc);
        rrr(8, zz * y, &mut acc);
        rrr(9, xy * z, &mut acc);
        // rrrr/r¹¹ in the order of SYM4_COMPONENTS, as products of the diagonal of rr/r¹¹ and
        // rr.
        let rr = [x * x, y * y, z * z, x * y, x * z, y * z];
        let rrrr = |k: usize, phi: f64, acc: &mut [f64; 6]| {
            take::<FUSED, 3>(acc, &ra[Basis::RRRR11 + k], phi);
        };
        let h = rr[0] * ir11;
        rrrr(0, h * rr[0], &mut acc);
        rrrr(3, h * rr[3], &mut acc);
        rrrr(4, h * rr[4], &mut acc);
        rrrr(9, h * rr[1], &mut acc);
        rrrr(10, h * rr[2], &mut acc);
        rrrr(12, h * rr[5], &mut acc);
        let h = rr[1] * ir11;
        rrrr(1, h * rr[1], &mut acc);
        rrrr(5, h * rr[3], &mut acc);
        rrrr(6, h * rr[5], &mut acc);
        rrrr(11, h * rr[2], &mut acc);
        rrrr(13, h * rr[4], &mut acc);
        let h = rr[2] * ir11;
        rrrr(2, h * rr[2], &mut acc);
        rrrr(7, h * rr[4], &mut acc);
        rrrr(8, h * rr[5], &mut acc);
        rrrr(14, h * rr[3], &mut acc);
        let [r0, r1, r2, y0, y1, y2] = acc;
        [
            mul_add::<FUSED>(r1, z, mul_add::<FUSED>(-r2, y, y0)),
            mul_add::<FUSED>(r2, x, mul_add::<FUSED>(-r0, z, y1)),
            mul_add::<FUSED>(r0, y, mul_add::<FUSED>(-r1, x, y2)),
        ]
    }
}

/// Adds `phi` times the coefficients `w` to the first `N` accumulators.
#[inline(always)]
fn take<const FUSED: bool, const N: usize>(acc: &mut [f64; 6], w: &[f64; N], phi: f64) {
    for (c, w) in acc.iter_mut().zip(w) {
        *c = mul_add::<FUSED>(*w, phi, *c);
    }
}

/// Node of the source tree: bounding sphere (`centre`, also that of the far field, and
/// `radius`), children (`None` for a leaf), its segments `segs` in the tree-ordered list and,
/// for a leaf, its end nodes and edges in [`NearField`]. Its far field is kept apart, in
/// [`SourceTree::far`]: the traversal reads every node it passes but the far field only of
/// those it accepts, and the nodes alone stay in cache (a far field is 1.7 kB).
#[derive(Debug, Default)]
struct Node {
    centre: V3,
    radius: f64,
    children: Option<[usize; 2]>,
    segs: Range<usize>,
    near_nodes: Range<usize>,
    near_edges: Range<usize>,
}

/// The leaves' segments for direct summation, leaf after leaf, as the lattice stores them: each
/// leaf's distinct end nodes once, and its edges as pairs of those nodes. Neighbouring edges
/// of a lattice share nodes, so a target's distance to each node (the square root) is computed
/// once per leaf, not twice per segment, as in the ring-lattice kernel.
#[derive(Debug, Default)]
struct NearField {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    /// End nodes of each edge, numbered within its leaf.
    a: Vec<u32>,
    b: Vec<u32>,
    g: Vec<f64>,
    /// Squared edge lengths.
    l2: Vec<f64>,
    /// Most end nodes of a leaf.
    max_nodes: usize,
}

impl NearField {
    /// Appends the leaf of `segs` (`local`: scratch over the segments' node numbers); returns
    /// its node and edge ranges.
    fn push_leaf<'a>(
        &mut self,
        segs: impl Iterator<Item = &'a Segment>,
        local: &mut [u32],
    ) -> (Range<usize>, Range<usize>) {
        let (n0, e0) = (self.x.len(), self.g.len());
        let mut number = |k: usize, p: V3, near: &mut Self| -> u32 {
            // `local[k]`: where node k was stored last; below `n0` it belongs to an earlier leaf.
            let n = local[k] as usize;
            if (n0..near.x.len()).contains(&n) {
                return (n - n0) as u32;
            }
            local[k] = near.x.len() as u32;
            near.x.push(p[0]);
            near.y.push(p[1]);
            near.z.push(p[2]);
            (near.x.len() - 1 - n0) as u32
        };
        for sg in segs {
            let ia = number(sg.ka, sg.a, self);
            let ib = number(sg.kb, sg.b, self);
            self.a.push(ia);
            self.b.push(ib);
            self.g.push(sg.g);
            self.l2.push(dot(sub(sg.b, sg.a), sub(sg.b, sg.a)));
        }
        self.max_nodes = self.max_nodes.max(self.x.len() - n0);
        (n0..self.x.len(), e0..self.g.len())
    }
}

/// k-d tree over the segments of ring lattices, nodes in pre-order, with its leaves' segments
/// for the near field.
#[derive(Debug)]
pub(crate) struct SourceTree {
    nodes: Vec<Node>,
    /// Far field of each node.
    far: Vec<FarField>,
    near: NearField,
}

/// Lower and upper corners of the bounding box of `points`.
fn bounds(points: impl Iterator<Item = V3>) -> (V3, V3) {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// Centre of the bounding box of `points`.
fn box_centre(points: impl Iterator<Item = V3>) -> V3 {
    let (lo, hi) = bounds(points);
    [
        0.5 * (lo[0] + hi[0]),
        0.5 * (lo[1] + hi[1]),
        0.5 * (lo[2] + hi[2]),
    ]
}

/// Partitions `items` so that the first `at` are those lowest along the longest side of
/// their bounding box `(lo, hi)`, by the point of `key(item)`; ties are broken by its number
/// (the original index), so the split is deterministic.
fn split_longest<T>(
    items: &mut [T],
    at: usize,
    (lo, hi): (V3, V3),
    key: impl Fn(&T) -> (V3, usize),
) {
    let axis = (0..3)
        .max_by(|&i, &j| (hi[i] - lo[i]).total_cmp(&(hi[j] - lo[j])))
        .expect("three axes");
    items.select_nth_unstable_by(at, |x, y| {
        let ((px, ix), (py, iy)) = (key(x), key(y));
        px[axis].total_cmp(&py[axis]).then(ix.cmp(&iy))
    });
}

/// Segments from which the two halves of a subtree are built on two rayon tasks: below it the
/// task overhead outweighs the work.
const PARALLEL_BUILD: usize = 4096;

/// Nodes of the source subtree over `n` segments.
fn node_count(n: usize) -> usize {
    if n <= SOURCE_LEAF {
        1
    } else {
        1 + node_count(n / 2) + node_count(n - n / 2)
    }
}

impl SourceTree {
    pub(crate) fn new(grids: &[&RingGrid]) -> Self {
        let mut segs: Vec<Segment> = Vec::new();
        let mut node_total = 0;
        for grid in grids {
            grid.for_each_indexed_edge(|ka, kb, a, b, g| {
                if g != 0.0 {
                    let (ka, kb) = (node_total + ka, node_total + kb);
                    segs.push(Segment { a, b, g, ka, kb });
                }
            });
            node_total += grid.node_count();
        }
        let mut near = NearField::default();
        if segs.is_empty() {
            return SourceTree {
                nodes: Vec::new(),
                far: Vec::new(),
                near,
            };
        }
        let count = node_count(segs.len());
        let mut nodes: Vec<Node> = (0..count).map(|_| Node::default()).collect();
        let mut far = vec![FarField::default(); count];
        let mut keys: Vec<Key> = segs
            .iter()
            .enumerate()
            .map(|(i, s)| Key::of(i, s))
            .collect();
        Self::build((&mut nodes, &mut far), 0, 0, (&mut keys, &segs));
        // In tree order, so that the leaves below read their segments in sequence.
        let sorted: Vec<Segment> = keys.iter().map(|k| segs[k.index]).collect();
        let mut local = vec![u32::MAX; node_total];
        for node in nodes.iter_mut().filter(|n| n.children.is_none()) {
            let leaf = sorted[node.segs.clone()].iter();
            (node.near_nodes, node.near_edges) = near.push_leaf(leaf, &mut local);
        }
        SourceTree { nodes, far, near }
    }

    /// Fills `nodes` and their far fields `far`, the pre-order subtree of the segments `keys`
    /// (of `segs`) whose root has index `base` in the tree and whose first segment is `first`
    /// in the sorted list, and returns the moments of its root. The halves of a large subtree
    /// are built in parallel into disjoint node ranges, so the tree does not depend on the
    /// thread count.
    fn build(
        (nodes, far): (&mut [Node], &mut [FarField]),
        base: usize,
        first: usize,
        (keys, segs): (&mut [Key], &[Segment]),
    ) -> Moments {
        let (lo, hi) = bounds(keys.iter().map(|k| k.mid));
        let centre = [
            0.5 * (lo[0] + hi[0]),
            0.5 * (lo[1] + hi[1]),
            0.5 * (lo[2] + hi[2]),
        ];
        let radius = keys
            .iter()
            .map(|k| dot(sub(k.mid, centre), sub(k.mid, centre)).sqrt() + k.half_length)
            .fold(0.0, f64::max);
        let n = keys.len();
        let (node, rest) = nodes.split_first_mut().expect("a node per subtree");
        let (node_far, rest_far) = far.split_first_mut().expect("a far field per node");
        node.segs = first..first + n;
        let moments = if n <= SOURCE_LEAF {
            // Gathered first: the loads are then independent and overlap their cache misses,
            // which the moments' long arithmetic per segment would otherwise wait on in turn.
            let leaf: Vec<Segment> = keys.iter().map(|k| segs[k.index]).collect();
            Moments::of(&leaf, centre)
        } else {
            let half = n / 2;
            split_longest(keys, half, (lo, hi), |k| (k.mid, k.index));
            let (left, right) = keys.split_at_mut(half);
            let (ln, rn) = rest.split_at_mut(node_count(half));
            let (lf, rf) = rest_far.split_at_mut(ln.len());
            let (l, r) = (base + 1, base + 1 + ln.len());
            let (ml, mr) = if n >= PARALLEL_BUILD {
                rayon::join(
                    || Self::build((ln, lf), l, first, (left, segs)),
                    || Self::build((rn, rf), r, first + half, (right, segs)),
                )
            } else {
                (
                    Self::build((ln, lf), l, first, (left, segs)),
                    Self::build((rn, rf), r, first + half, (right, segs)),
                )
            };
            node.children = Some([l, r]);
            let shift = |child: &Node| sub(child.centre, centre);
            ml.shifted(shift(&ln[0])).plus(&mr.shifted(shift(&rn[0])))
        };
        node.centre = centre;
        node.radius = radius;
        *node_far = FarField::new(&moments);
        moments
    }

    fn add_velocities(
        &self,
        theta: f64,
        model: CoreModel,
        rc: f64,
        targets: &[V3],
        out: &mut [V3],
    ) {
        add_forest_velocities(&[(self, [0.0; 3])], theta, model, rc, targets, out);
    }
}

/// Adds to `out[i]` the velocity \[m/s\] induced at `targets[i]` \[m\] by the lattices of several
/// trees, each built in a frame whose origin is at the offset \[m\] paired with it (a wake's
/// [`crate::wake::DriftFrame`], or the origin), to the opening ratio `theta`; one traversal
/// order whatever the thread count.
pub(crate) fn add_forest_velocities(
    trees: &[(&SourceTree, V3)],
    theta: f64,
    model: CoreModel,
    rc: f64,
    targets: &[V3],
    out: &mut [V3],
) {
    let wide = wide::leaf_kernels(model).first().copied();
    forest_velocities_on(trees, theta, (model, wide), rc, targets, out);
}

/// [`add_forest_velocities`] with the near field on a kernel vectorised over targets
/// (`wide`, one of [`wide::leaf_kernels`]) or on the portable one.
fn forest_velocities_on(
    trees: &[(&SourceTree, V3)],
    theta: f64,
    (model, wide): (CoreModel, Option<LeafKernel>),
    rc: f64,
    targets: &[V3],
    out: &mut [V3],
) {
    if targets.is_empty() || trees.iter().all(|(t, _)| t.nodes.is_empty()) {
        return;
    }
    let blocks = TargetBlocks::new(targets);
    let parts = split_roots(trees, blocks.lanes.len());
    let count = parts.len();
    let max_nodes = trees
        .iter()
        .map(|(t, _)| t.near.max_nodes)
        .max()
        .unwrap_or(0);
    // Block b's velocities from the subtree parts[r] at task b * count + r.
    let mut local = vec![[0.0; 3]; blocks.lanes.len() * count * TARGET_LEAF];
    local
        .par_chunks_mut(TARGET_LEAF)
        .enumerate()
        .for_each(|(task, o)| {
            let ((t, root), lanes) = (parts[task % count], &blocks.lanes[task / count]);
            let (tree, offset) = trees[t];
            let shifted = lanes.shifted(offset);
            SCRATCH.with_borrow_mut(|scratch| {
                scratch.fit(max_nodes);
                add_block((tree, root), theta, (model, wide), rc, &shifted, scratch, o)
            })
        });
    for (k, &i) in blocks.order.iter().enumerate() {
        let (b, lane) = (k / TARGET_LEAF, k % TARGET_LEAF);
        let mut v = [0.0; 3];
        for part in local[b * count * TARGET_LEAF..]
            .chunks(TARGET_LEAF)
            .take(count)
        {
            v = add(v, part[lane]);
        }
        out[i] = add(out[i], v);
    }
}

/// The subtrees (tree, root node), in order and each in pre-order, over which each target
/// block's traversal is split so that `blocks` target blocks give at least [`SPLIT_TASKS`]
/// tasks: a few hundred control or load points are a handful of blocks, which two cores would
/// otherwise share unevenly. A function of the block count and the trees alone, so the sums do
/// not depend on the thread count.
fn split_roots(trees: &[(&SourceTree, V3)], blocks: usize) -> Vec<(usize, usize)> {
    let mut roots: Vec<(usize, usize)> = (0..trees.len())
        .filter(|&t| !trees[t].0.nodes.is_empty())
        .map(|t| (t, 0))
        .collect();
    while blocks * roots.len() < SPLIT_TASKS {
        let next: Vec<(usize, usize)> = roots
            .iter()
            .flat_map(|&(t, k)| match trees[t].0.nodes[k].children {
                Some([l, r]) => vec![(t, l), (t, r)],
                None => vec![(t, k)],
            })
            .collect();
        if next.len() == roots.len() {
            break;
        }
        roots = next;
    }
    roots
}

/// Tasks of one evaluation below which its target blocks' traversals are split over subtrees
/// ([`split_roots`]).
const SPLIT_TASKS: usize = 16;

/// One block of targets as lanes (structure of arrays, padded with copies of its last
/// target) with its bounding sphere.
#[derive(Debug, Clone, Copy)]
struct BlockLanes {
    x: [f64; TARGET_LEAF],
    y: [f64; TARGET_LEAF],
    z: [f64; TARGET_LEAF],
    centre: V3,
    radius: f64,
}

impl BlockLanes {
    fn new(pts: &[V3]) -> Self {
        let last = *pts.last().expect("blocks are not empty");
        let lane = |i: usize| pts.get(i).copied().unwrap_or(last);
        let centre = box_centre(pts.iter().copied());
        let radius = pts
            .iter()
            .map(|p| dot(sub(*p, centre), sub(*p, centre)).sqrt())
            .fold(0.0, f64::max);
        Self {
            x: std::array::from_fn(|i| lane(i)[0]),
            y: std::array::from_fn(|i| lane(i)[1]),
            z: std::array::from_fn(|i| lane(i)[2]),
            centre,
            radius,
        }
    }

    /// The block in a frame whose origin is at `offset` \[m\].
    fn shifted(&self, offset: V3) -> Self {
        if offset == [0.0; 3] {
            return *self;
        }
        let [ox, oy, oz] = offset;
        Self {
            x: self.x.map(|x| x - ox),
            y: self.y.map(|y| y - oy),
            z: self.z.map(|z| z - oz),
            centre: sub(self.centre, offset),
            radius: self.radius,
        }
    }
}

/// Adds the velocity at the targets of one block (`lanes`) from the subtree of node `root` to
/// `out`: accepted
/// clusters by their far field, other leaves directly, both lane by lane over the block's
/// targets so that the loops vectorise; a fixed traversal order.
#[allow(clippy::needless_range_loop)] // the lane index over parallel arrays vectorises
#[multiversion(targets(
    "x86_64+avx512f+avx512vl+avx512dq+avx2+fma+avx",
    "x86_64+avx2+fma+avx",
    "aarch64+neon"
))]
fn add_block(
    (tree, root): (&SourceTree, usize),
    theta: f64,
    (model, wide): (CoreModel, Option<LeafKernel>),
    rc: f64,
    lanes: &BlockLanes,
    scratch: &mut BlockScratch,
    out: &mut [V3],
) {
    const FUSED: bool = target_cfg_f!(any(target_feature = "fma", target_arch = "aarch64"));
    // Targets of one far-field pass: one vector register of them.
    const CHUNK: usize = match_target! {
        "x86_64+avx512f" => 8,
        "x86_64+avx" => 4,
        _ => 2,
    };
    let mut far = [[0.0; TARGET_LEAF]; 3];
    let mut near = [[0.0; TARGET_LEAF]; 3];
    let rc2 = rc * rc;
    // Taken out of the scratch while the leaves use the rest of it; its capacity is kept.
    let mut stack = std::mem::take(&mut scratch.stack);
    stack.push(root);
    while let Some(k) = stack.pop() {
        let node = &tree.nodes[k];
        let d = sub(node.centre, lanes.centre);
        let dist = dot(d, d).sqrt();
        if node.radius <= theta * (dist - lanes.radius) {
            let c = node.centre;
            for chunk in (0..TARGET_LEAF).step_by(CHUNK) {
                // An opaque reference per pass: otherwise the compiler hoists the broadcasts of
                // the 210 coefficients out of this loop and spills them all to the stack
                // (a store and a reload each), instead of reading each from the far field
                // where the FMA takes it (measured: the tree evaluation 1.13x faster).
                let far_field = std::hint::black_box(&tree.far[k]);
                for i in chunk..chunk + CHUNK {
                    let r = [lanes.x[i] - c[0], lanes.y[i] - c[1], lanes.z[i] - c[2]];
                    let v = far_field.velocity::<FUSED>(r);
                    far[0][i] += v[0];
                    far[1][i] += v[1];
                    far[2][i] += v[2];
                }
            }
        } else if let Some([l, r]) = node.children {
            // Right pushed first so the left child is visited first: a fixed order.
            stack.push(r);
            stack.push(l);
        } else {
            let clear = model == CoreModel::MookCutoff && leaf_is_clear(tree, node, lanes, rc2);
            let args = (tree, node, lanes, rc2);
            match (model, wide) {
                (_, Some(kernel)) => wide_leaf(
                    kernel,
                    (tree, node, lanes),
                    (rc2, clear),
                    scratch,
                    &mut near,
                ),
                (CoreModel::MookCutoff, _) if clear => {
                    leaf_velocity::<0, FUSED, true>(args, scratch, &mut near)
                }
                (CoreModel::MookCutoff, _) => {
                    leaf_velocity::<0, FUSED, false>(args, scratch, &mut near)
                }
                (CoreModel::LambOseen, _) => {
                    leaf_velocity::<1, FUSED, false>(args, scratch, &mut near)
                }
                (CoreModel::Vatistas2, _) => {
                    leaf_velocity::<2, FUSED, false>(args, scratch, &mut near)
                }
            }
        }
    }
    scratch.stack = stack;
    for (i, o) in out.iter_mut().enumerate() {
        for c in 0..3 {
            o[c] += near[c][i] * FOUR_PI_INV + far[c][i];
        }
    }
}

/// [`leaf_velocity`] on `kernel` (one of [`wide::leaf_kernels`]), on the short path where
/// `clear`.
fn wide_leaf(
    kernel: LeafKernel,
    (tree, leaf, t): (&SourceTree, &Node, &BlockLanes),
    (rc2, clear): (f64, bool),
    s: &mut BlockScratch,
    acc: &mut [[f64; TARGET_LEAF]; 3],
) {
    const { assert!(TARGET_LEAF == wide::LEAF_TARGETS) };
    let (f, n, e) = (&tree.near, leaf.near_nodes.clone(), leaf.near_edges.clone());
    let edges = wide::Leaf {
        nodes: [&f.x[n.clone()], &f.y[n.clone()], &f.z[n]],
        a: &f.a[e.clone()],
        b: &f.b[e.clone()],
        g: &f.g[e.clone()],
        l2: &f.l2[e],
    };
    let scratch = [&mut s.rx[..], &mut s.ry[..], &mut s.rz[..], &mut s.n[..]];
    // SAFETY: `wide::leaf_kernels` found the kernel's CPU features.
    unsafe { kernel([&t.x, &t.y, &t.z], &edges, rc2, clear, scratch, acc) };
}

/// Scratch of one block's evaluation: the traversal stack, and for the near field `p − X` and
/// its [`node_distance`] for a leaf's nodes and every target lane (each leaf overwrites what it
/// uses).
struct BlockScratch {
    stack: Vec<usize>,
    rx: Vec<[f64; TARGET_LEAF]>,
    ry: Vec<[f64; TARGET_LEAF]>,
    rz: Vec<[f64; TARGET_LEAF]>,
    n: Vec<[f64; TARGET_LEAF]>,
}

impl BlockScratch {
    fn new(nodes: usize) -> Self {
        let v = || vec![[0.0; TARGET_LEAF]; nodes];
        Self {
            stack: Vec::new(),
            rx: v(),
            ry: v(),
            rz: v(),
            n: v(),
        }
    }

    /// Makes room for leaves of up to `nodes` end nodes.
    fn fit(&mut self, nodes: usize) {
        if self.n.len() < nodes {
            *self = Self::new(nodes);
        }
    }
}

thread_local! {
    /// Each thread's block scratch (about 40 kB), kept across evaluations: one made and zeroed
    /// per rayon task took 1.2 % of a HALE run.
    static SCRATCH: std::cell::RefCell<BlockScratch> =
        std::cell::RefCell::new(BlockScratch::new(0));
}

/// Whether every target of the block `t` is farther from every segment of `leaf` than the
/// leaf's longest segment and than the core radius `sqrt(rc2)` (the gap between their
/// spheres, less its rounding), so that [`pair_factor`]'s `CLEAR` path applies.
fn leaf_is_clear(tree: &SourceTree, leaf: &Node, t: &BlockLanes, rc2: f64) -> bool {
    let d = sub(leaf.centre, t.centre);
    let (dist, radii) = (dot(d, d).sqrt(), leaf.radius + t.radius);
    let gap = dist - radii - 1e-12 * (dist + radii);
    let l2 = &tree.near.l2[leaf.near_edges.clone()];
    let reach2 = l2.iter().fold(rc2, |m, l| m.max(*l)) * CLEAR_SLACK;
    gap > 0.0 && gap * gap > reach2
}

/// Adds to `acc` (without the factor 1/4π) the velocity that the segments of `leaf` induce at
/// the block's targets: the distance to each node once, then [`pair_factor`] for every edge,
/// [`LANES`] targets at a time. `FUSED` and `CLEAR` as for [`pair_factor`] (a fused cross
/// product needs no degenerate edge: the tree keeps no edge of zero circulation, and a
/// [`RingGrid`] gives its degenerate edges zero).
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn leaf_velocity<const MODEL: u8, const FUSED: bool, const CLEAR: bool>(
    (tree, leaf, t, rc2): (&SourceTree, &Node, &BlockLanes, f64),
    s: &mut BlockScratch,
    acc: &mut [[f64; TARGET_LEAF]; 3],
) {
    let f = &tree.near;
    for (k, q) in leaf.near_nodes.clone().enumerate() {
        let (x, y, z) = (f.x[q], f.y[q], f.z[q]);
        for i in 0..TARGET_LEAF {
            let (dx, dy, dz) = (t.x[i] - x, t.y[i] - y, t.z[i] - z);
            s.rx[k][i] = dx;
            s.ry[k][i] = dy;
            s.rz[k][i] = dz;
            let s2 = mul_add::<FUSED>(dx, dx, mul_add::<FUSED>(dy, dy, dz * dz));
            s.n[k][i] = node_distance::<MODEL>(s2, rc2);
        }
    }
    let e = leaf.near_edges.clone();
    let (ea, eb, eg, el2) = (&f.a[e.clone()], &f.b[e.clone()], &f.g[e.clone()], &f.l2[e]);
    for c in (0..TARGET_LEAF).step_by(LANES) {
        let mut sum = [[0.0; LANES]; 3];
        for (((&a, &b), &g), &l2) in ea.iter().zip(eb).zip(eg).zip(el2) {
            let (a, b) = (a as usize, b as usize);
            for l in 0..LANES {
                let i = c + l;
                let (w, cr) = pair_factor::<MODEL, FUSED, CLEAR>(
                    [s.rx[a][i], s.ry[a][i], s.rz[a][i]],
                    [s.rx[b][i], s.ry[b][i], s.rz[b][i]],
                    s.n[a][i],
                    s.n[b][i],
                    l2,
                    rc2,
                );
                let gw = g * w;
                for d in 0..3 {
                    sum[d][l] = mul_add::<FUSED>(gw, cr[d], sum[d][l]);
                }
            }
        }
        for l in 0..LANES {
            for d in 0..3 {
                acc[d][c + l] += sum[d][l];
            }
        }
    }
}

/// Targets sorted into spatially compact blocks of [`TARGET_LEAF`]: target `k` of the sorted
/// order is `targets[order[k]]`, `lanes[b]` block `b`.
struct TargetBlocks {
    order: Vec<usize>,
    lanes: Vec<BlockLanes>,
}

impl TargetBlocks {
    fn new(targets: &[V3]) -> Self {
        let mut items: Vec<(usize, V3)> = targets.iter().copied().enumerate().collect();
        Self::sort(&mut items);
        let points: Vec<V3> = items.iter().map(|(_, p)| *p).collect();
        let lanes = points
            .par_chunks(TARGET_LEAF)
            .map(BlockLanes::new)
            .collect();
        Self {
            order: items.iter().map(|(i, _)| *i).collect(),
            lanes,
        }
    }

    /// k-d order whose leaves are whole blocks: splits at a multiple of the block size.
    fn sort(items: &mut [(usize, V3)]) {
        if items.len() <= TARGET_LEAF {
            return;
        }
        let at = (items.len().div_ceil(TARGET_LEAF) / 2) * TARGET_LEAF;
        let bounds = bounds(items.iter().map(|(_, p)| *p));
        split_longest(items, at, bounds, |&(i, p)| (p, i));
        let (l, r) = items.split_at_mut(at);
        if l.len() + r.len() >= PARALLEL_BUILD {
            rayon::join(|| Self::sort(l), || Self::sort(r));
        } else {
            Self::sort(l);
            Self::sort(r);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sheet(rows: usize, cols: usize, g0: f64) -> RingGrid {
        RingGrid::new(
            rows,
            cols,
            |i, j| {
                [
                    0.3 * i as f64,
                    0.25 * j as f64,
                    0.02 * ((i * j) as f64).sin(),
                ]
            },
            |i, j| g0 + 0.1 * (i as f64) - 0.05 * (j as f64),
            false,
        )
    }

    fn fresh(grid: &RingGrid, targets: &[V3]) -> Vec<V3> {
        let mut v = vec![[0.0; 3]; targets.len()];
        SourceTree::new(&[grid]).add_velocities(0.3, CoreModel::MookCutoff, 1e-3, targets, &mut v);
        v
    }

    /// With no cluster accepted (θ = 0) the tree is its near field alone: on either kernel
    /// it equals the scalar reference summed over the lattice's edges to 1e-12 of the summed
    /// magnitudes, for the cores the AVX-512 kernel takes, with targets on nodes, on an edge
    /// and just outside the core.
    #[test]
    fn near_field_equals_the_scalar_reference_on_both_kernels() {
        let grid = sheet(9, 7, 1.0);
        let mut targets: Vec<V3> = (0..45)
            .map(|k| [0.061 * k as f64, 0.04 * k as f64, 0.3 - 0.013 * k as f64])
            .collect();
        let (a, b) = (
            [0.3, 0.25, 0.02 * 1f64.sin()],
            [0.3, 0.5, 0.02 * 2f64.sin()],
        );
        targets.extend([a, [a[0], 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])]]);
        targets.push([a[0] + 1.001e-3, 0.4, a[2]]);
        let tree = SourceTree::new(&[&grid]);
        let segments = grid.to_segments();
        for model in [CoreModel::MookCutoff, CoreModel::Vatistas2] {
            for wide in [None]
                .into_iter()
                .chain(wide::leaf_kernels(model).into_iter().map(Some))
            {
                let mut v = vec![[0.0; 3]; targets.len()];
                forest_velocities_on(
                    &[(&tree, [0.0; 3])],
                    0.0,
                    (model, wide),
                    1e-3,
                    &targets,
                    &mut v,
                );
                for (p, vk) in targets.iter().zip(&v) {
                    let (mut r, mut scale) = ([0.0; 3], 0.0);
                    for k in 0..segments.len() {
                        let (a, b, g) = segments.get(k).unwrap();
                        let e = crate::biot_savart::segment_velocity(*p, a, b, g, model, 1e-3);
                        (0..3).for_each(|c| r[c] += e[c]);
                        scale += dot(e, e).sqrt();
                    }
                    let err = (0..3).map(|c| (vk[c] - r[c]).abs()).fold(0.0, f64::max);
                    assert!(
                        err <= 1e-12 * scale,
                        "{model:?} wide {} at {p:?}: {vk:?}, {r:?}",
                        wide.is_some()
                    );
                }
            }
        }
    }

    /// The near field takes the cut-off's short (`CLEAR`) path for a leaf that every target of
    /// the block is clear of (`leaf_is_clear`). Where it is taken it must give the general
    /// path's bits, with and without fused multiply-adds: every leaf of a lattice's tree
    /// against compact blocks of targets at random places and distances (from inside the leaf
    /// to four of its edges away) and core radii below and above the edge lengths. A test
    /// that called too much clear fails here; some blocks must be accepted and some refused.
    #[test]
    fn near_field_clear_path_gives_the_general_paths_bits() {
        let grid = sheet(6, 5, 1.0);
        let tree = SourceTree::new(&[&grid]);
        let mut unit = crate::unit_numbers(777);
        fn both<const F: bool>(
            args: (&SourceTree, &Node, &BlockLanes, f64),
            s: &mut BlockScratch,
        ) -> [[[u64; TARGET_LEAF]; 3]; 2] {
            let (mut short, mut general) = ([[0.0; TARGET_LEAF]; 3], [[0.0; TARGET_LEAF]; 3]);
            leaf_velocity::<0, F, true>(args, s, &mut short);
            leaf_velocity::<0, F, false>(args, s, &mut general);
            [short, general].map(|a| a.map(|c| c.map(f64::to_bits)))
        }
        let (mut accepted, mut refused) = (0, 0);
        for leaf in tree.nodes.iter().filter(|n| n.children.is_none()) {
            let mut s = BlockScratch::new(leaf.near_nodes.len());
            for rc in [1e-3, 0.4, 0.7] {
                for _ in 0..80 {
                    // Mostly in the sheet's plane, where its nodes are, and gaps from -0.5 to
                    // 1.2 (edges 0.3 and 0.25 long).
                    let dir = [unit() - 0.5, unit() - 0.5, 0.2 * (unit() - 0.5)];
                    let dir = dir.map(|c| c / dot(dir, dir).sqrt());
                    let d = leaf.radius + 0.05 + 1.7 * unit() - 0.5;
                    let targets: Vec<V3> = (0..TARGET_LEAF)
                        .map(|_| {
                            [0, 1, 2].map(|c| leaf.centre[c] + d * dir[c] + 0.05 * (unit() - 0.5))
                        })
                        .collect();
                    let lanes = BlockLanes::new(&targets);
                    if !leaf_is_clear(&tree, leaf, &lanes, rc * rc) {
                        refused += 1;
                        continue;
                    }
                    accepted += 1;
                    let args = (&tree, leaf, &lanes, rc * rc);
                    for [short, general] in
                        [both::<false>(args, &mut s), both::<true>(args, &mut s)]
                    {
                        assert_eq!(short, general, "rc {rc}, block at {:?}", lanes.centre);
                    }
                }
            }
        }
        assert!(
            accepted > 20 && refused > 20,
            "{accepted} accepted, {refused} refused"
        );
    }

    /// A cluster's far field, with and without fused multiply-adds, equals the exact velocity
    /// of its segments (no core) to within the truncation of the expansion, and the two agree
    /// to round-off. The first term left out (fifth moments) falls as `θ⁴` against the
    /// cluster's leading dipole field, so the error must fall 16-fold from 10 to 20 cluster
    /// radii: a wrong coefficient of the first to the fourth moments leaves an error of lower
    /// order, which falls 8-fold or less (asserted: more than 12-fold). (The lattice's rings
    /// are closed, so its zeroth moment vanishes and this test cannot see its coefficient.)
    #[test]
    fn far_field_equals_direct_summation_to_its_truncation_order() {
        // Not flat, so that every component of every moment is in play.
        let grid = RingGrid::new(
            4,
            3,
            |i, j| {
                let (x, y) = (0.3 * i as f64, 0.25 * j as f64);
                [x + 0.1 * y, y, 0.4 * (x - 0.6) * (y - 0.3) + 0.1 * x * x]
            },
            |i, j| 1.0 + 0.3 * (i as f64) - 0.2 * (j as f64),
            false,
        );
        // Its 31 edges are one leaf: the tree is a single cluster.
        let tree = SourceTree::new(&[&grid]);
        assert_eq!(tree.nodes.len(), 1);
        let (centre, radius, far) = (tree.nodes[0].centre, tree.nodes[0].radius, &tree.far[0]);
        let segments = grid.to_segments();
        for (k, dir) in [[1.0, 0.3, 0.2], [-0.2, 1.0, 0.5], [0.1, -0.4, -1.0]]
            .into_iter()
            .enumerate()
        {
            let error_at = |ratio: f64| {
                let n = dot(dir, dir).sqrt();
                let r = dir.map(|d| d / n * ratio * radius);
                let p = [centre[0] + r[0], centre[1] + r[1], centre[2] + r[2]];
                let mut exact = [0.0; 3];
                for e in 0..segments.len() {
                    let (a, b, g) = segments.get(e).unwrap();
                    let v = crate::biot_savart::segment_velocity(
                        p,
                        a,
                        b,
                        g,
                        CoreModel::MookCutoff,
                        0.0,
                    );
                    (0..3).for_each(|c| exact[c] += v[c]);
                }
                let (fused, plain) = (far.velocity::<true>(r), far.velocity::<false>(r));
                let size = dot(exact, exact).sqrt();
                assert!(
                    dot(sub(fused, plain), sub(fused, plain)).sqrt() < 1e-13 * size,
                    "direction {k}: fused {fused:?} plain {plain:?}"
                );
                dot(sub(fused, exact), sub(fused, exact)).sqrt() / size
            };
            let (near, far_away) = (error_at(10.0), error_at(20.0));
            assert!(near < 1e-4, "direction {k}, 10 radii: {near:e}");
            assert!(
                near > 12.0 * far_away,
                "direction {k}: {near:e}, {far_away:e}"
            );
        }
    }

    /// Trees evaluated together give the sum of their velocities, and a tree built in a frame
    /// moved by an offset (a drifting wake's) gives at the targets what one built in place
    /// gives, to the tree's tolerance: a frame's offset must be taken off the targets, not added (the
    /// sign test), and each tree's velocities counted once. With few targets (3 blocks) the
    /// traversals are split over subtrees, with many (40 blocks) not.
    #[test]
    fn a_tree_in_a_moved_frame_gives_the_velocities_in_place() {
        let params = InductionParams::default();
        let (tol, theta) = (
            params.tolerance,
            params.opening_ratio(Purpose::Surface, CoreModel::MookCutoff),
        );
        let offset = [37.25, -0.5, 3.125];
        // A second sheet behind the first, given in place and in the moved frame.
        let far_sheet = |shift: V3| {
            RingGrid::new(
                20,
                12,
                |i, j| {
                    let p = [
                        9.0 + 0.3 * i as f64,
                        0.25 * j as f64,
                        0.1 * (i as f64).cos(),
                    ];
                    sub(p, shift)
                },
                |i, j| 2.0 - 0.07 * (i as f64) + 0.02 * (j as f64),
                false,
            )
        };
        let (near, far, far_moved) = (sheet(30, 12, 1.0), far_sheet([0.0; 3]), far_sheet(offset));
        for n in [70, 1280] {
            let targets: Vec<V3> = (0..n)
                .map(|k| {
                    let s = k as f64 / n as f64;
                    [3.0 * s, 1.1 + 0.4 * s, 0.3 + 0.2 * (7.0 * s).sin()]
                })
                .collect();
            let mut want = vec![[0.0; 3]; n];
            add_grid_velocities(
                &[&near, &far],
                CoreModel::MookCutoff,
                1e-3,
                &targets,
                &mut want,
            );
            let t_near = SourceTree::new(&[&near]);
            let with_near = |far: &SourceTree, offset: V3| {
                let mut v = vec![[0.0; 3]; n];
                let trees = [(&t_near, [0.0; 3]), (far, offset)];
                add_forest_velocities(&trees, theta, CoreModel::MookCutoff, 1e-3, &targets, &mut v);
                v
            };
            let got = with_near(&SourceTree::new(&[&far_moved]), offset);
            let in_place = with_near(&SourceTree::new(&[&far]), [0.0; 3]);
            let rms = |a: &[V3], b: &[V3]| {
                let e2: f64 = a
                    .iter()
                    .zip(b)
                    .map(|(p, q)| dot(sub(*p, *q), sub(*p, *q)))
                    .sum();
                (e2 / want.iter().map(|v| dot(*v, *v)).sum::<f64>()).sqrt()
            };
            // Measured: 4.6e-17 and 2.4e-7 (70 targets), 2.7e-17 and 4.3e-7 (1280). The latter
            // is the trees' own error on this pair of sheets, above the tolerance model's 1e-7
            // (one tree over both: 7.7e-8 and 1.4e-7); a tree left out or counted twice, or an
            // offset added instead of taken off, is an error of order one.
            let (frame, tree) = (rms(&got, &in_place), rms(&in_place, &want));
            assert!(
                frame < 1e-14,
                "{n} targets: moved frame against in place {frame:e}"
            );
            assert!(
                tree < 10.0 * tol,
                "{n} targets: tree against direct {tree:e}"
            );
        }
    }

    /// The kept tree gives what a tree built anew gives, bit for bit, and is rebuilt when the
    /// circulations of its lattice change (a stale tree would keep the old values).
    #[test]
    fn kept_tree_equals_a_new_one_and_follows_its_lattice() {
        let targets: Vec<V3> = (0..100)
            .map(|k| [0.07 * k as f64, 1.1 + 0.01 * k as f64, 0.4])
            .collect();
        let mut cache = TreeCache::default();
        for g0 in [1.0, 1.0, 1.5] {
            let grid = sheet(30, 12, g0);
            let want = fresh(&grid, &targets);
            let mut got = vec![[0.0; 3]; targets.len()];
            let tree = cache.tree((&[], &[g0]), || vec![grid]);
            tree.add_velocities(0.3, CoreModel::MookCutoff, 1e-3, &targets, &mut got);
            let bits = |v: &[V3]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "circulation offset {g0}");
        }
    }
}
