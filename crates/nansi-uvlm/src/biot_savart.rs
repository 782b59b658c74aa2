//! Biot–Savart law for straight vortex segments (paper §III.A) with a vortex core.
//!
//! The velocity induced at `p` by a segment from `a` to `b` of circulation Γ is
//! `v = Γ/(4π) (r1 × r2)/|r1 × r2|² r0·(r1/|r1| − r2/|r2|)`, `r1 = p − a`, `r2 = p − b`,
//! `r0 = b − a`, multiplied by a core factor `K`: of the distance `h` from the segment's line
//! for the smooth cores, and zero within the cut-off radius of the segment itself for Mook's
//! ([`CoreModel::MookCutoff`]). Every core model gives a finite value on the segment, and zero
//! there and on its extension.
//!
//! Implementations: [`segment_velocity`], a plain scalar reference written in the textbook form
//! (distance, angles); the general kernel [`add_induced_velocities`] over a [`SegmentSet`]
//! (structure-of-arrays chunks of [`LANES`] segments); and the ring-lattice kernel
//! [`add_grid_velocities`] over [`RingGrid`]s, used by the solver for bound and wake vortices,
//! which stores each shared ring edge once with its net circulation (paper Eq. 9) and shares
//! the node computations between edges. Both kernels work on fixed-size chunks so the compiler
//! vectorises the inner loop, dispatch at run time to AVX-512/AVX2 (`multiversion`) and run
//! targets in parallel with rayon. Each target's sum runs in a fixed order and lanes are reduced
//! in a fixed order, so results are identical whatever the thread count. The single-segment
//! formula of both kernels, and of the tree code's near field, is one inlined function
//! (`pair_factor`); the tests check the kernels against the reference to 1e-12 relative.
//!
//! Most target–edge pairs of a wake are far from the cut-off's cases. The lattice kernel keeps
//! for each node row the bounds of its nodes and its longest edge (`Band`); a target farther
//! from them than that edge and the core radius takes those edges on a short path without the
//! cut-off's selects (ten of about thirty operations), which gives the same bits. The tree
//! code's near field does the same per leaf. On CPUs with FMA the lattice kernel and the near
//! field fuse their multiply-adds (`mul_add`), the general kernel does not (the influence
//! matrices need its exact antisymmetry).
//!
//! On x86 CPUs with AVX-512F, or else AVX2 and FMA, the ring-lattice kernel and the tree
//! code's near field run instead as explicit vector code vectorised over targets (`wide`:
//! one walk over the lattice, with the edge formula written with masks for each instruction
//! set in `avx512` and `avx2`; Mook and Vatistas cores). AVX-512 takes its node distances
//! from a refined reciprocal square root. The results are the same to round-off (another
//! summation order) and still independent of the thread count; [`LatticeKernel`] runs each
//! for comparison.

use crate::error::{finite, positive, Result};
use crate::vec3::{cross, dot, norm, V3};
use multiversion::{multiversion, target::target_cfg_f};
use rayon::prelude::*;

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;
pub(crate) mod wide;

/// Number of segments processed together by the kernel (one AVX-512 register of f64).
pub const LANES: usize = 8;

/// Lamb–Oseen constant: the tangential velocity peaks at `h = rc` when `K = 1 − exp(−β h²/rc²)`.
pub(crate) const LAMB_OSEEN_BETA: f64 = 1.256_431_208_626_17;
const FOUR_PI_INV: f64 = 1.0 / (4.0 * std::f64::consts::PI);

/// Vortex core model (factor `K(h)` applied to the singular Biot–Savart velocity).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CoreModel {
    /// Mook's cut-off, the paper's choice: zero induced velocity within the cut-off radius of
    /// the vortex segment (`K = 0` there, 1 outside). Default because it is what the paper
    /// uses. "Within `rc` of the segment" is taken as the balls of radius `rc` about its two
    /// ends and, between them, the points within `rc` of its line that see the segment under
    /// an obtuse angle (`r1·r2 < 0`): the whole capsule but for a sliver of width
    /// `rc³/|b − a|²` next to the end balls, where the velocity is bounded. A cut-off on the
    /// distance to the infinite line instead would also zero far segments whose extension
    /// passes near a target, however small their (exact) velocity there; that is noise in a
    /// nearly flat wake, and a tree code's multipoles cannot reproduce it.
    #[default]
    MookCutoff,
    /// Lamb–Oseen viscous core: `K = 1 − exp(−1.25643 h²/rc²)` (peak velocity at `h = rc`).
    /// Smooth, but `exp` is not vectorised, so this model runs about 3x slower.
    LambOseen,
    /// Vatistas core with n = 2: `K = h² / sqrt(rc⁴ + h⁴)`. Smooth and vectorised.
    Vatistas2,
}

/// How the core radius is given.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CoreRadius {
    /// Radius in metres.
    Absolute(f64),
    /// Fraction of the reference panel length: the shortest non-zero edge of the bound panels
    /// of the initial lattice ([`crate::Lattice::min_panel_edge_m`]).
    PanelFraction(f64),
}

/// Vortex core: model and radius.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct VortexCore {
    /// Core model.
    pub model: CoreModel,
    /// Core radius.
    pub radius: CoreRadius,
}

impl Default for VortexCore {
    /// Mook cut-off at 1 % of the shortest panel edge: removes the singularity where wake nodes
    /// pass close to segments without touching the influence between control points and rings.
    fn default() -> Self {
        Self {
            model: CoreModel::MookCutoff,
            radius: CoreRadius::PanelFraction(0.01),
        }
    }
}

impl VortexCore {
    /// Radius in metres for a reference panel length `panel_length_m` \[m\]; validates the input
    /// (the cut-off may be zero, the smooth cores need a positive radius).
    pub fn radius_m(&self, panel_length_m: f64) -> Result<f64> {
        let (field, r) = match self.radius {
            CoreRadius::Absolute(r) => ("core.radius_m", r),
            CoreRadius::PanelFraction(f) => ("core.radius_panel_fraction", f * panel_length_m),
        };
        finite(field, r)?;
        match self.model {
            CoreModel::MookCutoff if r >= 0.0 => Ok(r),
            _ => positive(field, r),
        }
    }
}

/// Core factor `K` at distance `h` from the segment's line, for a target at `r1 = p − a`,
/// `r2 = p − b` (which only Mook's cut-off needs, see [`CoreModel::MookCutoff`]).
#[inline(always)]
fn core_factor(model: CoreModel, h: f64, rc: f64, r1: V3, r2: V3) -> f64 {
    match model {
        CoreModel::MookCutoff => {
            let cut =
                (h <= rc && dot(r1, r2) < 0.0) || dot(r1, r1) <= rc * rc || dot(r2, r2) <= rc * rc;
            if cut {
                0.0
            } else {
                1.0
            }
        }
        CoreModel::LambOseen => -(-LAMB_OSEEN_BETA * h * h / (rc * rc)).exp_m1(),
        CoreModel::Vatistas2 => h * h / (rc.powi(4) + h.powi(4)).sqrt(),
    }
}

/// Scalar reference: velocity \[m/s\] induced at `p` \[m\] by the segment `a`→`b` \[m\] of
/// circulation `gamma` \[m²/s\], core `model` of radius `rc` \[m\]. Written in the textbook form
/// `v = Γ K(h)/(4π h) (cosθ1 − cosθ2) ê`, independent of the vectorised kernel it checks
/// (with `cosθ1 − cosθ2` rationalised beyond the segment's ends, where it cancels).
pub fn segment_velocity(
    p: [f64; 3],
    a: [f64; 3],
    b: [f64; 3],
    gamma: f64,
    model: CoreModel,
    rc: f64,
) -> [f64; 3] {
    match model {
        CoreModel::MookCutoff => segment_velocity_of::<0>(p, a, b, gamma, rc),
        CoreModel::LambOseen => segment_velocity_of::<1>(p, a, b, gamma, rc),
        CoreModel::Vatistas2 => segment_velocity_of::<2>(p, a, b, gamma, rc),
    }
}

const fn model_of<const MODEL: u8>() -> CoreModel {
    match MODEL {
        0 => CoreModel::MookCutoff,
        1 => CoreModel::LambOseen,
        _ => CoreModel::Vatistas2,
    }
}

/// [`segment_velocity`] for one core model.
#[inline(always)]
fn segment_velocity_of<const MODEL: u8>(p: V3, a: V3, b: V3, gamma: f64, rc: f64) -> V3 {
    let r0 = crate::vec3::sub(b, a);
    let r1 = crate::vec3::sub(p, a);
    let r2 = crate::vec3::sub(p, b);
    let l0 = norm(r0);
    let c = cross(r1, r2);
    let cn = norm(c);
    let h = cn / l0;
    let k = core_factor(model_of::<MODEL>(), h, rc, r1, r2);
    let (n1, n2, t1, t2) = (norm(r1), norm(r2), dot(r0, r1), dot(r0, r2));
    // cosθ1 − cosθ2 = (t1 n2 − t2 n1) / (l0 n1 n2). Beyond an end (t1, t2 of one sign) the
    // terms cancel to nothing on the line's extension; there it is computed as the equal
    // |r1 × r2|² (t1 + t2) / (l0 n1 n2 (t1 n2 + t2 n1)), from
    // (t1 n2)² − (t2 n1)² = |r1 × r2|² (n1² − n2²) and n1² − n2² = t1 + t2.
    let cos_diff = if t1 * t2 > 0.0 {
        cn * cn * (t1 + t2) / (l0 * (n1 * n2) * (t1 * n2 + t2 * n1))
    } else {
        (t1 * n2 - t2 * n1) / (l0 * (n1 * n2))
    };
    let mag = gamma * k * FOUR_PI_INV / h * cos_diff;
    let v = crate::vec3::scale(c, mag / cn);
    // On the segment's line (or a degenerate segment): zero by symmetry; inside a cut-off core:
    // zero.
    if l0 == 0.0 || cn == 0.0 || k == 0.0 {
        [0.0; 3]
    } else {
        v
    }
}

/// The velocity \[m/s\] at `p` of every segment of `s`, one per entry of `out` (`s.len()` of
/// them), in [`pair_factor`]'s form (one division and two square roots per segment; the
/// textbook form of [`segment_velocity`] takes six and four). Exactly antisymmetric: reversing
/// a segment swaps `r1` and `r2`, which negates `r1 × r2` and leaves the factor's bits alone.
#[multiversion(targets(
    "x86_64+avx512f+avx512vl+avx512dq+avx2+fma+avx",
    "x86_64+avx2+fma+avx",
    "aarch64+neon"
))]
fn segment_velocities(p: V3, s: &SegmentSet, model: CoreModel, rc: f64, out: &mut [V3]) {
    let rc2 = rc * rc;
    match model {
        CoreModel::MookCutoff => segment_velocities_of::<0>(p, s, rc2, out),
        CoreModel::LambOseen => segment_velocities_of::<1>(p, s, rc2, out),
        CoreModel::Vatistas2 => segment_velocities_of::<2>(p, s, rc2, out),
    }
}

/// A plain lane loop into one array per component: `std::array::from_fn` here was not
/// inlined into the multiversioned caller, so the lanes ran in a baseline (SSE2, partly
/// scalar) function.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn segment_velocities_of<const MODEL: u8>(p: V3, s: &SegmentSet, rc2: f64, out: &mut [V3]) {
    for (c, o) in s.chunks.iter().zip(out.chunks_mut(LANES)) {
        let mut v = [[0.0; LANES]; 3];
        for l in 0..LANES {
            let (f, cr) = lane_factor::<MODEL>(c, l, p, rc2);
            let w = c.g[l] * f * FOUR_PI_INV;
            (v[0][l], v[1][l], v[2][l]) = (w * cr[0], w * cr[1], w * cr[2]);
        }
        for (l, ol) in o.iter_mut().enumerate() {
            *ol = [v[0][l], v[1][l], v[2][l]];
        }
    }
}

/// The edges of a structured `rows × cols` lattice of vortex rings (nodes `node(i, j)`,
/// `i ≤ rows`, `j ≤ cols`), each edge once, shared by the two rings on its sides: half the
/// segment evaluations of ring by ring, for influence matrices; with `mirror`, each edge with its
/// image in `y = 0` of opposite circulation. Reversing a segment negates its velocity exactly
/// ([`segment_velocities`]), so summing a ring's edges in its own order ([`RingEdges::fold`])
/// gives the ring-by-ring sums bit for bit.
pub(crate) struct RingLattice {
    cols: usize,
    /// Edges `(i, j) → (i, j+1)` row by row, then `(i, j) → (i+1, j)`.
    edges: usize,
    /// Edges `(i, j) → (i, j+1)` of all rows.
    across: usize,
    mirror: bool,
    /// The edges, then their images.
    segments: SegmentSet,
}

impl RingLattice {
    pub(crate) fn new(
        rows: usize,
        cols: usize,
        node: impl Fn(usize, usize) -> V3,
        mirror: bool,
    ) -> Self {
        let mut segments = SegmentSet::new();
        let across = (0..=rows).flat_map(|i| (0..cols).map(move |j| (i, j, i, j + 1)));
        let along = (0..rows).flat_map(|i| (0..=cols).map(move |j| (i, j, i + 1, j)));
        for (i0, j0, i1, j1) in across.chain(along) {
            segments.push(node(i0, j0), node(i1, j1), 1.0);
        }
        let edges = segments.len();
        if mirror {
            segments.push_mirror_images();
        }
        Self {
            cols,
            edges,
            across: (rows + 1) * cols,
            mirror,
            segments,
        }
    }

    /// The unit-circulation velocities \[m/s\] of every edge at `x`, core `model` of radius
    /// `rc` \[m\].
    pub(crate) fn at(&self, x: V3, model: CoreModel, rc: f64) -> RingEdges<'_> {
        let mut v = vec![[0.0; 3]; self.segments.len()];
        segment_velocities(x, &self.segments, model, rc, &mut v);
        RingEdges { lattice: self, v }
    }
}

/// The edge velocities of a [`RingLattice`] at one point.
pub(crate) struct RingEdges<'a> {
    lattice: &'a RingLattice,
    v: Vec<V3>,
}

impl RingEdges<'_> {
    /// Folds `f` over the unit-circulation velocities of ring `(i, j)`'s edges in its order
    /// `(i, j) → (i, j+1) → (i+1, j+1) → (i+1, j)`, each edge's own velocity, then its image's.
    pub(crate) fn fold<T>(&self, i: usize, j: usize, init: T, f: impl Fn(T, V3) -> T) -> T {
        let l = self.lattice;
        let c = l.cols;
        let along = |i: usize, j: usize| l.across + i * (c + 1) + j;
        let edges = [
            (i * c + j, 1.0),
            (along(i, j + 1), 1.0),
            ((i + 1) * c + j, -1.0),
            (along(i, j), -1.0),
        ];
        edges.iter().fold(init, |acc, &(e, sign)| {
            let scaled = |v: V3| v.map(|x| sign * x);
            let acc = f(acc, scaled(self.v[e]));
            if l.mirror {
                f(acc, scaled(self.v[l.edges + e]))
            } else {
                acc
            }
        })
    }
}

/// [`segment_velocity`] with its exact derivatives with respect to the end points: the velocity
/// \[m/s\] and the Jacobians `∂v/∂a`, `∂v/∂b` \[1/s\] (row: velocity component, column: end
/// point coordinate). Zero with zero derivatives for a degenerate segment, on the segment
/// itself and inside the cut-off core; on the line's extension beyond an end the velocity is
/// zero but its derivatives are not. The frequency-domain linearisation needs these for every
/// wake node seen from every control point; written out they cost about a sixth of dual numbers
/// seeded one coordinate at a time.
///
/// With `r1 = p − a`, `r2 = p − b`, `r0 = r1 − r2`, `c = r1 × r2`, `q = c·c`,
/// `s = r0·(r1/|r1| − r2/|r2|)` and `tᵢ = r0·rᵢ`, the velocity is `v = Γ/(4π) K(h) G c` with
/// `G = s / q`, `h = √q/|r0|`. Beyond an end (`t1 t2 > 0`) it is written as the equal
/// `G = (t1 + t2) / (|r1| |r2| (t1 |r2| + t2 |r1|))`, which stays finite on the line's
/// extension, where the velocity vanishes but its derivatives do not.
pub fn segment_velocity_gradient(
    p: V3,
    a: V3,
    b: V3,
    gamma: f64,
    model: CoreModel,
    rc: f64,
) -> (V3, [[f64; 3]; 3], [[f64; 3]; 3]) {
    use crate::vec3::{add, scale, sub};
    let zero = ([0.0; 3], [[0.0; 3]; 3], [[0.0; 3]; 3]);
    let r1 = sub(p, a);
    let r2 = sub(p, b);
    let r0 = sub(r1, r2);
    let l0 = norm(r0);
    let c = cross(r1, r2);
    let q = dot(c, c);
    let (t1, t2) = (dot(r0, r1), dot(r0, r2));
    let beyond = t1 * t2 > 0.0;
    if l0 == 0.0 || (q == 0.0 && !beyond) {
        return zero;
    }
    let cn = q.sqrt();
    let h = cn / l0;
    let (k, dk) = core_factor_slope(model, h, rc, r1, r2);
    if k == 0.0 && dk == 0.0 {
        return zero;
    }
    let (n1, n2) = (norm(r1), norm(r2));
    let u1 = scale(r1, 1.0 / n1);
    let u2 = scale(r2, 1.0 / n2);
    let dq1 = scale(cross(r2, c), 2.0);
    let dq2 = scale(cross(c, r1), 2.0);
    // G and its gradients with respect to r1 and r2 (r0 moves with both).
    let (g, dg1, dg2) = if beyond {
        let e = t1 * n2 + t2 * n1;
        let d = n1 * n2 * e;
        let g = (t1 + t2) / d;
        let de1 = add(add(scale(add(r1, r0), n2), scale(r2, n1)), scale(u1, t2));
        let de2 = add(add(scale(r1, -n2), scale(u2, t1)), scale(sub(r0, r2), n1));
        let dd1 = add(scale(u1, n2 * e), scale(de1, n1 * n2));
        let dd2 = add(scale(u2, n1 * e), scale(de2, n1 * n2));
        // t1 + t2 = |r1|² − |r2|².
        let dg1: V3 = std::array::from_fn(|i| (2.0 * r1[i] - g * dd1[i]) / d);
        let dg2: V3 = std::array::from_fn(|i| (-2.0 * r2[i] - g * dd2[i]) / d);
        (g, dg1, dg2)
    } else {
        let du = sub(u1, u2);
        let s = dot(r0, du);
        let ds1: V3 = std::array::from_fn(|i| du[i] + (r0[i] - u1[i] * dot(u1, r0)) / n1);
        let ds2: V3 = std::array::from_fn(|i| -du[i] - (r0[i] - u2[i] * dot(u2, r0)) / n2);
        let grad =
            |ds: V3, dq: V3| -> V3 { std::array::from_fn(|i| ds[i] / q - s * dq[i] / (q * q)) };
        (s / q, grad(ds1, dq1), grad(ds2, dq2))
    };
    let w = gamma * FOUR_PI_INV;
    let v = scale(c, w * k * g);
    // dK/dh ∇h, where the core has a slope (never on the line itself, where dK/dh = 0).
    let slope = |dq: V3, sign: f64| -> V3 {
        if dk == 0.0 {
            return [0.0; 3];
        }
        std::array::from_fn(|i| dk * (dq[i] / (2.0 * cn * l0) - sign * h * r0[i] / (l0 * l0)))
    };
    // ∂v/∂r = Γ/(4π) [c (G K' ∇h + K ∇G)ᵀ + K G ∂c/∂r], ∂c/∂r1 = −[r2]×, ∂c/∂r2 = [r1]×.
    let jac = |dg: V3, kh: V3, dc: [[f64; 3]; 3]| -> [[f64; 3]; 3] {
        let t: V3 = std::array::from_fn(|j| g * kh[j] + k * dg[j]);
        std::array::from_fn(|i| std::array::from_fn(|j| w * (c[i] * t[j] + k * g * dc[i][j])))
    };
    let skew = |v: V3, sign: f64| -> [[f64; 3]; 3] {
        [
            [0.0, -sign * v[2], sign * v[1]],
            [sign * v[2], 0.0, -sign * v[0]],
            [-sign * v[1], sign * v[0], 0.0],
        ]
    };
    let j1 = jac(dg1, slope(dq1, 1.0), skew(r2, -1.0));
    let j2 = jac(dg2, slope(dq2, -1.0), skew(r1, 1.0));
    // r1 = p − a and r2 = p − b: the end points move the other way.
    let neg = |m: [[f64; 3]; 3]| m.map(|row| row.map(|x| -x));
    (v, neg(j1), neg(j2))
}

/// [`core_factor`] and its slope `dK/dh` \[1/m\] (zero on both sides of the cut-off).
fn core_factor_slope(model: CoreModel, h: f64, rc: f64, r1: V3, r2: V3) -> (f64, f64) {
    let k = core_factor(model, h, rc, r1, r2);
    let dk = match model {
        CoreModel::MookCutoff => 0.0,
        CoreModel::LambOseen => {
            let b = LAMB_OSEEN_BETA / (rc * rc);
            2.0 * b * h * (-b * h * h).exp()
        }
        CoreModel::Vatistas2 => {
            let w = rc.powi(4) + h.powi(4);
            2.0 * h * rc.powi(4) / (w * w.sqrt())
        }
    };
    (k, dk)
}

/// One chunk of [`LANES`] segments, structure-of-arrays. Unused lanes are degenerate
/// (zero-length, zero circulation) segments that contribute exactly zero.
#[derive(Debug, Clone, Copy, Default)]
struct Chunk {
    xa: [f64; LANES],
    ya: [f64; LANES],
    za: [f64; LANES],
    xb: [f64; LANES],
    yb: [f64; LANES],
    zb: [f64; LANES],
    g: [f64; LANES],
}

/// A list of straight vortex segments with their net circulation, stored for the kernel.
#[derive(Debug, Clone, Default)]
pub struct SegmentSet {
    chunks: Vec<Chunk>,
    len: usize,
}

impl SegmentSet {
    /// Empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of segments.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when there are no segments.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Removes all segments, keeping the storage.
    pub fn clear(&mut self) {
        self.chunks.clear();
        self.len = 0;
    }

    /// Adds the segment `a`→`b` \[m\] of circulation `gamma` \[m²/s\] (positive by the right-hand
    /// rule about `b − a`).
    pub fn push(&mut self, a: [f64; 3], b: [f64; 3], gamma: f64) {
        let lane = self.len % LANES;
        if lane == 0 {
            self.chunks.push(Chunk::default());
        }
        let c = self.chunks.last_mut().expect("chunk pushed above");
        c.xa[lane] = a[0];
        c.ya[lane] = a[1];
        c.za[lane] = a[2];
        c.xb[lane] = b[0];
        c.yb[lane] = b[1];
        c.zb[lane] = b[2];
        c.g[lane] = gamma;
        self.len += 1;
    }

    /// Segment `k` as (a, b, Γ).
    pub fn get(&self, k: usize) -> Option<([f64; 3], [f64; 3], f64)> {
        if k >= self.len {
            return None;
        }
        let (c, l) = (&self.chunks[k / LANES], k % LANES);
        Some((
            [c.xa[l], c.ya[l], c.za[l]],
            [c.xb[l], c.yb[l], c.zb[l]],
            c.g[l],
        ))
    }

    /// Appends the mirror image about the plane y = 0 of every segment now in the set.
    /// A mirror image reverses the sense of rotation, so the image of `a`→`b` with Γ is
    /// `a'`→`b'` with −Γ (paper §V.B, symmetric half wing).
    pub fn push_mirror_images(&mut self) {
        let n = self.len;
        for k in 0..n {
            let (a, b, g) = self.get(k).expect("k < len");
            self.push(crate::vec3::mirror_y(a), crate::vec3::mirror_y(b), -g);
        }
    }
}

/// Biot–Savart factor `f` of one segment for a target at `r1 = p − a`, `r2 = p − b` with
/// `n1`, `n2` their lengths as [`node_distance`] gives them, `r0sq = |b − a|²`: the velocity is
/// `Γ/(4π) f (r1 × r2)`; also returns `r1 × r2`. `MODEL` selects the core (0 Mook, 1
/// Lamb–Oseen, 2 Vatistas); `FUSED`, fused multiply-adds (see [`mul_add`]). Fused, the cross
/// product is no longer exactly antisymmetric in `r1`, `r2` (callers that need that pass
/// `false`), and that of a degenerate segment leaves a rounding residue instead of zero
/// (callers that fuse give such segments zero circulation, as [`RingGrid`] does).
///
/// Uses `f = (n1 + n2) / (n1 n2 (n1 n2 + r1·r2))`: no division besides one (the textbook form
/// needs three). Where `r1·r2 < 0` (target abreast of the segment) `n1 n2 + r1·r2` loses
/// digits, so it is replaced there by the exact identity
/// `n1 n2 + r1·r2 = |r1 × r2|² / (n1 n2 − r1·r2)`. The smooth cores multiply by `K(h)` with
/// `h² = |r1 × r2|² / r0sq`, folded into the same division, which also makes the value finite
/// on the segment. Mook's cut-off is zero abreast within `rc` of the line and in the end
/// balls, where a node distance is zero. Branch-free (selects), so loops over it vectorise:
/// the masks are combined with `&` and `|`, as short-circuit `&&` and `||` here kept LLVM
/// from vectorising the lattice kernel's lane loop fully on AVX2 (a quarter slower).
///
/// `CLEAR` (Mook only): the caller knows that the target is farther from the segment than
/// its length and than `rc` (see [`Band`]). Then it is not abreast (`r1·r2 > 0`: the segment
/// subtends less than `2 atan(1/2)`) nor within `rc`, every select above takes its common
/// side, and leaving them out gives the same bits.
#[inline(always)]
pub(crate) fn pair_factor<const MODEL: u8, const FUSED: bool, const CLEAR: bool>(
    r1: V3,
    r2: V3,
    n1: f64,
    n2: f64,
    r0sq: f64,
    rc2: f64,
) -> (f64, V3) {
    let cx = mul_add::<FUSED>(r1[1], r2[2], -(r1[2] * r2[1]));
    let cy = mul_add::<FUSED>(r1[2], r2[0], -(r1[0] * r2[2]));
    let cz = mul_add::<FUSED>(r1[0], r2[1], -(r1[1] * r2[0]));
    let d12 = mul_add::<FUSED>(r1[0], r2[0], mul_add::<FUSED>(r1[1], r2[1], r1[2] * r2[2]));
    let n12 = n1 * n2;
    let sum = n1 + n2;
    if MODEL == 0 && CLEAR {
        return (sum / (n12 * (n12 + d12)), [cx, cy, cz]);
    }
    let cross2 = mul_add::<FUSED>(cx, cx, mul_add::<FUSED>(cy, cy, cz * cz));
    let abreast = d12 < 0.0;
    // Smooth cores: K = cross2 Q' / D' (Lamb–Oseen: Q' = beta q(x), q = (1 - e^-x)/x,
    // D' = rc^2 r0sq; Vatistas: Q' = 1, D' = sqrt(rc^4 r0sq^2 + cross2^2)); abreast, the
    // cross2 of K cancels the one of the denominator.
    let (qn, qd) = match MODEL {
        0 => (1.0, 1.0),
        1 => {
            let x = LAMB_OSEEN_BETA * cross2 / (rc2 * r0sq);
            let q = if x > 1e-8 {
                -(-x).exp_m1() / x
            } else {
                1.0 - 0.5 * x
            };
            (LAMB_OSEEN_BETA * q, rc2 * r0sq)
        }
        _ => (1.0, (rc2 * rc2 * r0sq * r0sq + cross2 * cross2).sqrt()),
    };
    let (num, den) = match (MODEL, abreast) {
        (0, true) => (sum * (n12 - d12), n12 * cross2),
        (0, false) => (sum, n12 * (n12 + d12)),
        (_, true) => (sum * (n12 - d12) * qn, n12 * qd),
        (_, false) => (sum * cross2 * qn, n12 * (n12 + d12) * qd),
    };
    let inside = match MODEL {
        0 => (abreast & (cross2 <= rc2 * r0sq)) | (n12 == 0.0),
        _ => (r0sq == 0.0) | (n12 == 0.0),
    };
    (if inside { 0.0 } else { num / den }, [cx, cy, cz])
}

/// Distance \[m\] from a target to a segment end, from its square `s2` \[m²\], as
/// [`pair_factor`] takes it: for Mook's cut-off (`MODEL` 0) zero within the core radius
/// (`s2 <= rc2`), which puts the target in that end's ball.
#[inline(always)]
pub(crate) fn node_distance<const MODEL: u8>(s2: f64, rc2: f64) -> f64 {
    if MODEL == 0 && s2 <= rc2 {
        0.0
    } else {
        s2.sqrt()
    }
}

/// `a b + c`, fused where `FUSED` (a CPU with FMA), else rounded twice.
#[inline(always)]
pub(crate) fn mul_add<const FUSED: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FUSED {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// Contribution of one chunk to the velocity at `p`, lane by lane. The explicit lane index
/// over parallel arrays is the pattern LLVM vectorises.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn chunk_velocity<const MODEL: u8>(c: &Chunk, p: V3, rc2: f64, acc: &mut [[f64; LANES]; 3]) {
    for l in 0..LANES {
        let (f, cr) = lane_factor::<MODEL>(c, l, p, rc2);
        add_lane::<false>(acc, l, c.g[l] * f, cr);
    }
}

/// [`pair_factor`] of lane `l` of chunk `c` for the target `p`.
#[inline(always)]
fn lane_factor<const MODEL: u8>(c: &Chunk, l: usize, p: V3, rc2: f64) -> (f64, V3) {
    let r1 = [p[0] - c.xa[l], p[1] - c.ya[l], p[2] - c.za[l]];
    let r2 = [p[0] - c.xb[l], p[1] - c.yb[l], p[2] - c.zb[l]];
    let r0 = [c.xb[l] - c.xa[l], c.yb[l] - c.ya[l], c.zb[l] - c.za[l]];
    // Unfused: the influence matrices need the exact antisymmetry.
    pair_factor::<MODEL, false, false>(
        r1,
        r2,
        node_distance::<MODEL>(dot(r1, r1), rc2),
        node_distance::<MODEL>(dot(r2, r2), rc2),
        dot(r0, r0),
        rc2,
    )
}

#[inline(always)]
fn reduce(acc: &[[f64; LANES]; 3]) -> V3 {
    let mut v = [0.0; 3];
    for (vi, a) in v.iter_mut().zip(acc.iter()) {
        // Fixed-order reduction keeps results bitwise reproducible.
        *vi = a.iter().sum::<f64>() * FOUR_PI_INV;
    }
    v
}

#[inline(always)]
fn point_velocity<const MODEL: u8>(chunks: &[Chunk], p: V3, rc2: f64) -> V3 {
    let mut acc = [[0.0; LANES]; 3];
    for c in chunks {
        chunk_velocity::<MODEL>(c, p, rc2, &mut acc);
    }
    reduce(&acc)
}

#[multiversion(targets(
    "x86_64+avx512f+avx512vl+avx512dq+avx2+fma+avx",
    "x86_64+avx2+fma+avx",
    "aarch64+neon"
))]
fn add_block(chunks: &[Chunk], model: CoreModel, rc2: f64, targets: &[V3], out: &mut [V3]) {
    for (p, o) in targets.iter().zip(out.iter_mut()) {
        let v = match model {
            CoreModel::MookCutoff => point_velocity::<0>(chunks, *p, rc2),
            CoreModel::LambOseen => point_velocity::<1>(chunks, *p, rc2),
            CoreModel::Vatistas2 => point_velocity::<2>(chunks, *p, rc2),
        };
        o[0] += v[0];
        o[1] += v[1];
        o[2] += v[2];
    }
}

/// Targets per rayon task: large enough to amortise scheduling, small enough to balance.
const TARGET_BLOCK: usize = 16;

/// Allocation-free kernel: adds to `out[i]` the velocity \[m/s\] induced at `targets[i]` \[m\] by
/// all `segments`, with core `model` of radius `rc` \[m\]. Parallel over targets (rayon, uses the
/// current pool), deterministic for any thread count. `out.len()` must equal `targets.len()`
/// (extra entries of the longer slice are ignored).
pub fn add_induced_velocities(
    segments: &SegmentSet,
    model: CoreModel,
    rc: f64,
    targets: &[[f64; 3]],
    out: &mut [[f64; 3]],
) {
    let rc2 = rc * rc;
    let n = targets.len().min(out.len());
    out[..n]
        .par_chunks_mut(TARGET_BLOCK)
        .zip(targets[..n].par_chunks(TARGET_BLOCK))
        .for_each(|(o, t)| add_block(&segments.chunks, model, rc2, t, o));
}

/// Allocating convenience: velocities \[m/s\] induced at `targets` \[m\] by `segments`.
pub fn induced_velocities(
    segments: &SegmentSet,
    model: CoreModel,
    rc: f64,
    targets: &[[f64; 3]],
) -> Vec<[f64; 3]> {
    let mut out = vec![[0.0; 3]; targets.len()];
    add_induced_velocities(segments, model, rc, targets, &mut out);
    out
}

/// A structured lattice of vortex rings stored for the fast kernel: `rows x cols` rings on
/// `(rows + 1) x (cols + 1)` nodes. Each shared edge is stored once with the net circulation
/// of its two rings (paper Eq. 9, `Γ_ij = G_k − G_i`). Because neighbouring edges share
/// nodes, the kernel computes `p − X` and `|p − X|` once per node and target (one square root
/// per node instead of two per segment) and reads the edges' end points as contiguous,
/// shifted slices, without gathers.
///
/// Ring `(i, j)` circulates `n(i,j) → n(i,j+1) → n(i+1,j+1) → n(i+1,j)`: "spanwise" edges
/// `n(i,j) → n(i,j+1)` carry `G(i,j) − G(i−1,j)`, "chordwise" edges `n(i,j) → n(i+1,j)` carry
/// `G(i,j−1) − G(i,j)` (zero outside the lattice).
#[derive(Debug, Clone, Default)]
pub struct RingGrid {
    rows: usize,
    cols: usize,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    g_span: Vec<f64>,
    g_chord: Vec<f64>,
    l2_span: Vec<f64>,
    l2_chord: Vec<f64>,
    /// The spanwise and chordwise edges again, as the vectorised kernels read them: one
    /// record per edge, where the portable kernel, vectorised over edges, reads each field's
    /// slice above.
    wide_span: Vec<WideEdge>,
    wide_chord: Vec<WideEdge>,
    /// Per node row `i`: the bounds of the nodes of rows `i − 1` and `i`, which hold the
    /// spanwise edges of row `i` and the chordwise ones that end on it.
    bands: Vec<Band>,
}

/// One edge `a → b` of a [`RingGrid`] as the vectorised kernels read it, in one stream:
/// circulation Γ \[m²/s\], squared length \[m²\] and `Γ (b − a)` \[m³/s\].
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct WideEdge {
    pub g: f64,
    pub l2: f64,
    pub ge: V3,
}

/// Axis-aligned bounds \[m\] of a band of lattice nodes and the squared length \[m²\] of the
/// longest edge in it. A target farther from the bounds than that length and than the core
/// radius is farther than both from every edge of the band, so [`pair_factor`]'s `CLEAR`
/// applies to them all.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Band {
    lo: V3,
    hi: V3,
    l2_max: f64,
}

/// Margin on the squared reach of [`Band::is_clear`] (and the tree's leaves), far above the
/// rounding of the distances it compares with the kernels' own, so that a target called clear
/// is clear for the cut-off's tests too.
pub(crate) const CLEAR_SLACK: f64 = 1.0 + 1e-9;

impl Band {
    /// Whether `p` is clear of every edge of the band for the core radius `sqrt(rc2)`.
    #[inline(always)]
    fn is_clear(&self, p: V3, rc2: f64) -> bool {
        self.is_clear_of(p, p, rc2)
    }

    /// Whether every point of the box `lo..hi` is clear of every edge of the band for the core
    /// radius `sqrt(rc2)`.
    #[inline(always)]
    fn is_clear_of(&self, lo: V3, hi: V3, rc2: f64) -> bool {
        let mut d2 = 0.0;
        for d in 0..3 {
            let gap = (self.lo[d] - hi[d]).max(lo[d] - self.hi[d]).max(0.0);
            d2 += gap * gap;
        }
        // (`max` drops a NaN coordinate, so a NaN target may be called clear; it gives NaN on
        // either path.)
        d2 > self.l2_max.max(rc2) * CLEAR_SLACK
    }
}

/// Axis-aligned bounds (lower, upper) of `points` \[m\].
fn bounds(points: impl IntoIterator<Item = V3>) -> (V3, V3) {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in points {
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}

impl RingGrid {
    /// Grid of `rows x cols` rings with nodes `node(i, j)` \[m\] and ring circulations
    /// `g(i, j)` \[m²/s\]. With `plane_edges_cancel`, chordwise edges lying in y = 0 get zero
    /// circulation (a half wing's root edge, cancelled exactly by its mirror image).
    pub fn new(
        rows: usize,
        cols: usize,
        node: impl Fn(usize, usize) -> [f64; 3],
        g: impl Fn(usize, usize) -> f64,
        plane_edges_cancel: bool,
    ) -> Self {
        let nn = (rows + 1) * (cols + 1);
        let (mut x, mut y, mut z) = (
            Vec::with_capacity(nn),
            Vec::with_capacity(nn),
            Vec::with_capacity(nn),
        );
        for i in 0..=rows {
            for j in 0..=cols {
                let p = node(i, j);
                x.push(p[0]);
                y.push(p[1]);
                z.push(p[2]);
            }
        }
        let gg = |i: usize, j: usize, di: bool, dj: bool| {
            // Ring (i - di, j - dj) if it exists.
            if (di && i == 0) || (dj && j == 0) {
                return 0.0;
            }
            let (ii, jj) = (i - di as usize, j - dj as usize);
            if ii >= rows || jj >= cols {
                0.0
            } else {
                g(ii, jj)
            }
        };
        let mut s = Self {
            rows,
            cols,
            x,
            y,
            z,
            ..Default::default()
        };
        let at = |s: &Self, k: usize| [s.x[k], s.y[k], s.z[k]];
        for i in 0..=rows {
            for j in 0..cols {
                let (a, b) = (at(&s, i * (cols + 1) + j), at(&s, i * (cols + 1) + j + 1));
                s.g_span
                    .push(gg(i, j, false, false) - gg(i, j, true, false));
                s.l2_span
                    .push(dot(crate::vec3::sub(b, a), crate::vec3::sub(b, a)));
            }
        }
        for i in 0..rows {
            for j in 0..=cols {
                let (a, b) = (at(&s, i * (cols + 1) + j), at(&s, (i + 1) * (cols + 1) + j));
                let on_plane = plane_edges_cancel && a[1] == 0.0 && b[1] == 0.0;
                s.g_chord.push(if on_plane {
                    0.0
                } else {
                    gg(i, j, false, true) - gg(i, j, false, false)
                });
                s.l2_chord
                    .push(dot(crate::vec3::sub(b, a), crate::vec3::sub(b, a)));
            }
        }
        // A degenerate edge (a collapsed tip) induces nothing; with zero circulation the
        // kernels need no test for it (a fused cross product leaves a residue there).
        for (g, l2) in s
            .g_span
            .iter_mut()
            .zip(&s.l2_span)
            .chain(s.g_chord.iter_mut().zip(&s.l2_chord))
        {
            if *l2 == 0.0 {
                *g = 0.0;
            }
        }
        s.finished()
    }

    /// This grid with what is derived from its nodes and circulations: its [`Band`]s and
    /// edge vectors.
    fn finished(mut self) -> Self {
        self.bands = (0..=self.rows).map(|i| self.band(i)).collect();
        let mut ge = Vec::with_capacity(self.segment_count());
        self.for_each_edge(|a, b, g| ge.push(crate::vec3::sub(b, a).map(|x| g * x)));
        let g = self.g_span.iter().chain(&self.g_chord);
        let l2 = self.l2_span.iter().chain(&self.l2_chord);
        let mut edges: Vec<WideEdge> = (g.zip(l2).zip(ge))
            .map(|((&g, &l2), ge)| WideEdge { g, l2, ge })
            .collect();
        self.wide_chord = edges.split_off(self.g_span.len());
        self.wide_span = edges;
        self
    }

    /// [`Band`] of node row `i` (with row `i − 1` if any).
    fn band(&self, i: usize) -> Band {
        let c1 = self.cols + 1;
        let nodes = i.saturating_sub(1) * c1..(i + 1) * c1;
        let (lo, hi) = bounds(nodes.map(|k| [self.x[k], self.y[k], self.z[k]]));
        let span = &self.l2_span[i * self.cols..(i + 1) * self.cols];
        let chord = match i {
            0 => &[][..],
            _ => &self.l2_chord[(i - 1) * c1..i * c1],
        };
        let l2_max = span.iter().chain(chord).fold(0.0, |m: f64, l| m.max(*l));
        Band { lo, hi, l2_max }
    }

    /// Mirror image about y = 0 (nodes mirrored, circulations reversed; see
    /// [`SegmentSet::push_mirror_images`]).
    pub fn mirrored(&self) -> Self {
        let neg = |v: &[f64]| v.iter().map(|g| -g).collect();
        Self {
            y: neg(&self.y),
            g_span: neg(&self.g_span),
            g_chord: neg(&self.g_chord),
            ..self.clone()
        }
        .finished()
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.x.len()
    }

    /// Number of unique edges (segments).
    pub fn segment_count(&self) -> usize {
        self.g_span.len() + self.g_chord.len()
    }

    /// Number of unique edges of a grid of `rows x cols` rings: `rows + 1` rows of `cols`
    /// spanwise edges and `rows` rows of `cols + 1` chordwise ones.
    pub(crate) const fn edge_count(rows: usize, cols: usize) -> usize {
        (rows + 1) * cols + rows * (cols + 1)
    }

    /// The unique edges as a general segment list (for checks against the scalar reference).
    pub fn to_segments(&self) -> SegmentSet {
        let mut out = SegmentSet::new();
        self.for_each_edge(|a, b, g| out.push(a, b, g));
        out
    }

    /// Calls `f(a, b, Γ)` for every unique edge `a → b` \[m\] with net circulation Γ
    /// \[m²/s\]: spanwise edges row by row, then chordwise edges.
    pub fn for_each_edge(&self, mut f: impl FnMut([f64; 3], [f64; 3], f64)) {
        self.for_each_indexed_edge(|_, _, a, b, g| f(a, b, g));
    }

    /// [`RingGrid::for_each_edge`] with the node indices: `f(ka, kb, a, b, Γ)`, node `ka` at
    /// `a`.
    pub(crate) fn for_each_indexed_edge(
        &self,
        mut f: impl FnMut(usize, usize, [f64; 3], [f64; 3], f64),
    ) {
        let c1 = self.cols + 1;
        let at = |k: usize| [self.x[k], self.y[k], self.z[k]];
        let mut edge = |ka: usize, kb: usize, g: f64| f(ka, kb, at(ka), at(kb), g);
        for i in 0..=self.rows {
            for j in 0..self.cols {
                edge(i * c1 + j, i * c1 + j + 1, self.g_span[i * self.cols + j]);
            }
        }
        for i in 0..self.rows {
            for j in 0..c1 {
                edge(i * c1 + j, (i + 1) * c1 + j, self.g_chord[i * c1 + j]);
            }
        }
    }
}

/// Per-target scratch of the grid kernel: `p − X` and its [`node_distance`] for every node.
#[derive(Default)]
struct NodeScratch {
    rx: Vec<f64>,
    ry: Vec<f64>,
    rz: Vec<f64>,
    n: Vec<f64>,
}

impl NodeScratch {
    /// `p − X` and the [`node_distance`] for every node `X` of `grid`.
    #[inline(always)]
    fn reach<const MODEL: u8, const FUSED: bool>(&mut self, grid: &RingGrid, p: V3, rc2: f64) {
        let nn = grid.node_count();
        self.rx.resize(nn, 0.0);
        self.ry.resize(nn, 0.0);
        self.rz.resize(nn, 0.0);
        self.n.resize(nn, 0.0);
        let nodes = grid.x.iter().zip(&grid.y).zip(&grid.z);
        let scratch = self
            .rx
            .iter_mut()
            .zip(self.ry.iter_mut())
            .zip(self.rz.iter_mut())
            .zip(self.n.iter_mut());
        for ((((rx, ry), rz), n), ((x, y), z)) in scratch.zip(nodes) {
            let (dx, dy, dz) = (p[0] - x, p[1] - y, p[2] - z);
            (*rx, *ry, *rz) = (dx, dy, dz);
            let s2 = mul_add::<FUSED>(dx, dx, mul_add::<FUSED>(dy, dy, dz * dz));
            *n = node_distance::<MODEL>(s2, rc2);
        }
    }
}

/// Adds the velocity of the edges `a[k] → b[k]` (node indices `a0 + k`, `b0 + k`, k < len)
/// with circulations `g` and squared lengths `l2` to the lane accumulators; `FUSED` and
/// `CLEAR` as for [`pair_factor`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn edge_run<const MODEL: u8, const FUSED: bool, const CLEAR: bool>(
    s: &NodeScratch,
    a0: usize,
    b0: usize,
    g: &[f64],
    l2: &[f64],
    rc2: f64,
    acc: &mut [[f64; LANES]; 3],
) {
    let len = g.len();
    let (ax, ay, az, an) = (
        &s.rx[a0..a0 + len],
        &s.ry[a0..a0 + len],
        &s.rz[a0..a0 + len],
        &s.n[a0..a0 + len],
    );
    let (bx, by, bz, bn) = (
        &s.rx[b0..b0 + len],
        &s.ry[b0..b0 + len],
        &s.rz[b0..b0 + len],
        &s.n[b0..b0 + len],
    );
    let l2 = &l2[..len];
    // Fixed-size views of each chunk: no bounds checks inside, so the lane loop vectorises.
    let lanes = |v: &[f64], k: usize| -> [f64; LANES] {
        v[k..k + LANES].try_into().expect("k + LANES <= len")
    };
    let mut k = 0;
    while k + LANES <= len {
        let (xa, ya, za, na) = (lanes(ax, k), lanes(ay, k), lanes(az, k), lanes(an, k));
        let (xb, yb, zb, nb) = (lanes(bx, k), lanes(by, k), lanes(bz, k), lanes(bn, k));
        let (gk, lk) = (lanes(g, k), lanes(l2, k));
        for l in 0..LANES {
            let (f, c) = pair_factor::<MODEL, FUSED, CLEAR>(
                [xa[l], ya[l], za[l]],
                [xb[l], yb[l], zb[l]],
                na[l],
                nb[l],
                lk[l],
                rc2,
            );
            add_lane::<FUSED>(acc, l, gk[l] * f, c);
        }
        k += LANES;
    }
    for (l, q) in (k..len).enumerate() {
        let (f, c) = pair_factor::<MODEL, FUSED, CLEAR>(
            [ax[q], ay[q], az[q]],
            [bx[q], by[q], bz[q]],
            an[q],
            bn[q],
            l2[q],
            rc2,
        );
        add_lane::<FUSED>(acc, l, g[q] * f, c);
    }
}

/// `acc[·][l] += w c`: one lane of the accumulator, in the fixed order that keeps the sum
/// reproducible.
#[inline(always)]
fn add_lane<const FUSED: bool>(acc: &mut [[f64; LANES]; 3], l: usize, w: f64, c: V3) {
    for d in 0..3 {
        acc[d][l] = mul_add::<FUSED>(w, c[d], acc[d][l]);
    }
}

/// The velocity \[m/s\] at `p` of the lattices `grids` (lanes summed by [`reduce`]). Row by
/// row: the spanwise edges of node row `i` and the chordwise ones that end on it, on
/// [`pair_factor`]'s `CLEAR` path where `p` is clear of the row's [`Band`] (Mook's cut-off).
#[inline(always)]
fn grid_point_velocity<const MODEL: u8, const FUSED: bool>(
    grids: &[&RingGrid],
    p: V3,
    rc2: f64,
    s: &mut NodeScratch,
) -> V3 {
    let mut acc = [[0.0; LANES]; 3];
    for grid in grids {
        if grid.node_count() == 0 {
            continue;
        }
        s.reach::<MODEL, FUSED>(grid, p, rc2);
        if MODEL != 0 {
            grid_rows::<MODEL, FUSED, false>(grid, 0..grid.rows + 1, s, rc2, &mut acc);
            continue;
        }
        // Row by row for the cut-off, each row on the clear path if it can (runs of rows
        // instead, to join their chordwise edges into one slice, measured slower).
        for (i, band) in grid.bands.iter().enumerate() {
            if band.is_clear(p, rc2) {
                grid_rows::<MODEL, FUSED, true>(grid, i..i + 1, s, rc2, &mut acc);
            } else {
                grid_rows::<MODEL, FUSED, false>(grid, i..i + 1, s, rc2, &mut acc);
            }
        }
    }
    reduce(&acc)
}

/// The spanwise edges of the node rows `rows` of `grid` and the chordwise edges that end on
/// them, from the target's node distances `s`.
#[inline(always)]
fn grid_rows<const MODEL: u8, const FUSED: bool, const CLEAR: bool>(
    grid: &RingGrid,
    rows: std::ops::Range<usize>,
    s: &NodeScratch,
    rc2: f64,
    acc: &mut [[f64; LANES]; 3],
) {
    let (c, c1) = (grid.cols, grid.cols + 1);
    for i in rows.clone() {
        let span = i * c..(i + 1) * c;
        let (g, l2) = (&grid.g_span[span.clone()], &grid.l2_span[span]);
        edge_run::<MODEL, FUSED, CLEAR>(s, i * c1, i * c1 + 1, g, l2, rc2, acc);
    }
    // Chordwise edge k joins node k to node k + c1.
    let chord = rows.start.saturating_sub(1) * c1..rows.end.saturating_sub(1) * c1;
    let (g, l2) = (&grid.g_chord[chord.clone()], &grid.l2_chord[chord.clone()]);
    edge_run::<MODEL, FUSED, CLEAR>(s, chord.start, chord.start + c1, g, l2, rc2, acc);
}

#[multiversion(targets(
    "x86_64+avx512f+avx512vl+avx512dq+avx2+fma+avx",
    "x86_64+avx2+fma+avx",
    "aarch64+neon"
))]
fn add_grid_block(grids: &[&RingGrid], model: CoreModel, rc2: f64, targets: &[V3], out: &mut [V3]) {
    const FUSED: bool = target_cfg_f!(any(target_feature = "fma", target_arch = "aarch64"));
    let mut s = NodeScratch::default();
    for (p, o) in targets.iter().zip(out.iter_mut()) {
        let v = match model {
            CoreModel::MookCutoff => grid_point_velocity::<0, FUSED>(grids, *p, rc2, &mut s),
            CoreModel::LambOseen => grid_point_velocity::<1, FUSED>(grids, *p, rc2, &mut s),
            CoreModel::Vatistas2 => grid_point_velocity::<2, FUSED>(grids, *p, rc2, &mut s),
        };
        o[0] += v[0];
        o[1] += v[1];
        o[2] += v[2];
    }
}

/// Adds to `out[i]` the velocity \[m/s\] induced at `targets[i]` \[m\] by the ring lattices
/// `grids`, core `model` of radius `rc` \[m\]. Same contract as [`add_induced_velocities`]:
/// parallel over targets, deterministic for any thread count.
pub fn add_grid_velocities(
    grids: &[&RingGrid],
    model: CoreModel,
    rc: f64,
    targets: &[[f64; 3]],
    out: &mut [[f64; 3]],
) {
    grid_velocities(grids, model, rc, targets, out, wide_kernel(model));
}

/// The lattice kernel vectorised over targets that [`add_grid_velocities`] runs for `model`
/// on this CPU, if any (the widest; none for Lamb–Oseen, whose `exp` has no vector
/// instruction).
fn wide_kernel(model: CoreModel) -> Option<wide::GridKernel> {
    wide::grid_kernels(model).first().copied()
}

/// One of the ring-lattice kernels behind [`add_grid_velocities`] for one core model, for
/// benchmarks and checks that compare them: the portable one (auto-vectorised over edges) and
/// those vectorised over targets that this CPU runs. They agree to round-off.
#[derive(Clone, Copy)]
pub struct LatticeKernel {
    model: CoreModel,
    wide: Option<wide::GridKernel>,
}

impl LatticeKernel {
    /// The kernels this CPU runs for `model`, the one [`add_grid_velocities`] takes first and
    /// the portable one last.
    pub fn available(model: CoreModel) -> Vec<Self> {
        let wide = wide::grid_kernels(model).into_iter().map(Some);
        wide.chain([None])
            .map(|wide| Self { model, wide })
            .collect()
    }

    /// Its instruction set: "AVX-512", "AVX2" or "portable".
    pub fn name(&self) -> &'static str {
        self.wide.map_or("portable", |k| k.name)
    }

    /// [`add_grid_velocities`] on this kernel, with its core model.
    pub fn add_velocities(
        &self,
        grids: &[&RingGrid],
        rc: f64,
        targets: &[[f64; 3]],
        out: &mut [[f64; 3]],
    ) {
        grid_velocities(grids, self.model, rc, targets, out, self.wide);
    }
}

/// [`add_grid_velocities`] on a kernel vectorised over targets (`wide`, one of
/// [`wide::grid_kernels`]) or on the portable one.
fn grid_velocities(
    grids: &[&RingGrid],
    model: CoreModel,
    rc: f64,
    targets: &[[f64; 3]],
    out: &mut [[f64; 3]],
    wide: Option<wide::GridKernel>,
) {
    let rc2 = rc * rc;
    let n = targets.len().min(out.len());
    if let Some(k) = wide {
        out[..n]
            .par_chunks_mut(k.block)
            .zip(targets[..n].par_chunks(k.block))
            // SAFETY: `wide::grid_kernels` found the kernel's CPU features.
            .for_each(|(o, t)| unsafe { (k.run)(grids, rc2, t, o) });
        return;
    }
    out[..n]
        .par_chunks_mut(TARGET_BLOCK)
        .zip(targets[..n].par_chunks(TARGET_BLOCK))
        .for_each(|(o, t)| add_grid_block(grids, model, rc2, t, o));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The portable lattice kernel chooses, row by row, the cut-off's short (`CLEAR`) path for
    /// the rows a target is clear of. The choice must change no bit: the kernel against every
    /// row on the general path, with and without fused multiply-adds, for targets all around a
    /// warped lattice with a collapsed edge (random within an edge or two of it, in the end
    /// balls, abreast within the core, just past the nodes of each row), with core radii below
    /// and above the edge lengths (1.2 chordwise, more than twice the spanwise 0.5). A test of
    /// the bounds that called too much clear (leaving out the core radius, the chordwise edges
    /// or the row before) fails here. The same for each kernel vectorised over targets, which
    /// chooses per block of targets.
    #[test]
    fn choosing_the_clear_path_changes_no_bits() {
        let (rows, cols) = (12, 6);
        let node = |i: usize, j: usize| {
            let j = if i == rows && j == cols { cols - 1 } else { j };
            let (x, y) = (1.2 * i as f64, 0.5 * j as f64);
            [x, y + 0.005 * x * x, 0.1 * (0.7 * x + 0.3 * y).sin()]
        };
        let grid = RingGrid::new(rows, cols, node, |i, j| 1.0 + 0.1 * (i * j) as f64, false);
        let mut unit = crate::unit_numbers(12345);
        let mut targets: Vec<V3> = (0..400)
            .map(|_| [16.4 * unit() - 1.0, 5.0 * unit() - 1.0, 2.0 * unit() - 1.0])
            .collect();
        for i in 0..=rows {
            for j in 0..=cols {
                let [x, y, z] = node(i, j);
                targets.push([x + 0.005, y - 0.003, z + 0.004]);
                targets.push([x - 0.25, y + 0.1, z - 0.2]);
                let [u, v, w] = node(i, (j + 1).min(cols));
                targets.push([0.5 * (x + u), 0.5 * (y + v), 0.5 * (z + w) + 0.006]);
            }
        }
        fn both<const F: bool>(grid: &RingGrid, p: V3, rc2: f64) -> (V3, V3, usize) {
            let mut s = NodeScratch::default();
            let chosen = grid_point_velocity::<0, F>(&[grid], p, rc2, &mut s);
            let mut acc = [[0.0; LANES]; 3];
            s.reach::<0, F>(grid, p, rc2);
            for i in 0..=grid.rows {
                grid_rows::<0, F, false>(grid, i..i + 1, &s, rc2, &mut acc);
            }
            let clear = grid.bands.iter().filter(|b| b.is_clear(p, rc2)).count();
            (chosen, reduce(&acc), clear)
        }
        for rc in [0.01, 0.4, 1.5] {
            let (mut clear, mut near) = (0, 0);
            for p in &targets {
                for (chosen, general, c) in [
                    both::<false>(&grid, *p, rc * rc),
                    both::<true>(&grid, *p, rc * rc),
                ] {
                    let bits = |v: V3| v.map(f64::to_bits);
                    assert_eq!(bits(chosen), bits(general), "rc {rc}, target {p:?}");
                    clear += c;
                    near += rows + 1 - c;
                }
            }
            assert!(clear > 0 && near > 0, "rc {rc}: {clear} clear, {near} not");
        }
        // The kernels vectorised over targets choose per block of targets: blocks of nearby
        // targets about each of the targets above, against the same kernel on the general
        // path everywhere.
        for k in wide::grid_kernels(CoreModel::MookCutoff) {
            let blocks: Vec<V3> = targets
                .iter()
                .flat_map(|p| {
                    let jitter: Vec<V3> = (0..k.block)
                        .map(|_| p.map(|c| c + 0.04 * (unit() - 0.5)))
                        .collect();
                    jitter
                })
                .collect();
            for rc in [0.01, 0.4, 1.5] {
                let (mut chosen, mut general) =
                    (vec![[0.0; 3]; blocks.len()], vec![[0.0; 3]; blocks.len()]);
                let mut clear = 0;
                for ((t, c), g) in blocks
                    .chunks(k.block)
                    .zip(chosen.chunks_mut(k.block))
                    .zip(general.chunks_mut(k.block))
                {
                    // SAFETY: `grid_kernels` found the kernel's CPU features.
                    unsafe {
                        (k.run)(&[&grid], rc * rc, t, c);
                        (k.general)(&[&grid], rc * rc, t, g);
                    }
                    let (lo, hi) = bounds(t.iter().copied());
                    clear += grid
                        .bands
                        .iter()
                        .filter(|b| b.is_clear_of(lo, hi, rc * rc))
                        .count();
                }
                let bits = |v: &[V3]| v.iter().map(|x| x.map(f64::to_bits)).collect::<Vec<_>>();
                assert!(bits(&chosen) == bits(&general), "{}, rc {rc}", k.name);
                let rows = (blocks.len() / k.block) * (rows + 1);
                assert!(
                    clear > 0 && clear < rows,
                    "{}, rc {rc}: {clear} of {rows}",
                    k.name
                );
            }
        }
    }

    /// Both ring-lattice kernels against the scalar reference, at targets where the formula
    /// is delicate: on nodes, on edges and their extensions, inside and just outside the core,
    /// and a few chords away.
    /// The lattice's first edge is collapsed to a point (a degenerate tip), and there are 37
    /// targets, so that the AVX-512 kernel's last block is partly empty. A NaN target gives NaN.
    #[test]
    fn both_ring_grid_kernels_equal_the_scalar_reference_at_delicate_targets() {
        let (rows, cols) = (5, 4);
        let node = |i: usize, j: usize| {
            let j = if i == 0 && j == 0 { 1 } else { j };
            let (x, y) = (0.25 * i as f64, 0.5 * j as f64);
            [x + 0.02 * y * y, y, 0.05 * (x * y).sin()]
        };
        let grid = RingGrid::new(
            rows,
            cols,
            node,
            |i, j| 1.0 + 0.3 * i as f64 - 0.2 * j as f64,
            false,
        );
        let (a, b) = (node(2, 1), node(2, 2));
        let along = |u: f64| {
            [
                a[0] + u * (b[0] - a[0]),
                a[1] + u * (b[1] - a[1]),
                a[2] + u * (b[2] - a[2]),
            ]
        };
        let mut targets = vec![
            node(0, 0),
            node(3, 2),
            node(5, 4),
            along(0.5),
            along(0.1),
            along(1.7),
            along(-0.4),
        ];
        let rc = 0.01;
        for h in [0.5 * rc, 0.999 * rc, 1.001 * rc, 3.0 * rc, 0.3, 3.0] {
            let m = along(0.37);
            targets.push([m[0] + h, m[1], m[2]]);
            targets.push([m[0], m[1], m[2] + h]);
        }
        let s = grid.to_segments();
        for k in 0..37 - targets.len() {
            targets.push([0.1 * k as f64, 0.07 * k as f64 - 0.3, 0.2 - 0.01 * k as f64]);
        }
        for model in [
            CoreModel::MookCutoff,
            CoreModel::Vatistas2,
            CoreModel::LambOseen,
        ] {
            for wide in [None]
                .into_iter()
                .chain(wide::grid_kernels(model).into_iter().map(Some))
            {
                let name = wide.map_or("portable", |k| k.name);
                let mut v = vec![[0.0; 3]; targets.len()];
                grid_velocities(&[&grid], model, rc, &targets, &mut v, wide);
                let mut worst: f64 = 0.0;
                for (p, vk) in targets.iter().zip(&v) {
                    let (mut r, mut scale) = ([0.0; 3], 0.0);
                    for k in 0..s.len() {
                        let (a, b, g) = s.get(k).unwrap();
                        let e = segment_velocity(*p, a, b, g, model, rc);
                        (0..3).for_each(|c| r[c] += e[c]);
                        scale += norm(e);
                    }
                    let err = (0..3).map(|c| (vk[c] - r[c]).abs()).fold(0.0, f64::max);
                    worst = worst.max(err / scale);
                    assert!(
                        err <= 1e-12 * scale,
                        "{model:?}, {name}, target {p:?}: {vk:?} against {r:?}"
                    );
                }
                println!(
                    "{model:?}, {name}: worst difference {worst:.1e} of the summed magnitudes"
                );
                let mut v = [[0.0; 3]];
                grid_velocities(&[&grid], model, rc, &[[f64::NAN, 0.3, 0.1]], &mut v, wide);
                assert!(v[0].iter().all(|x| x.is_nan()), "{model:?}, {name}: {v:?}");
            }
        }
    }
}
