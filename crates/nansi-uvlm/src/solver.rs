//! The vortex-lattice solver: influence matrix, boundary condition, time stepping and the
//! steady solve (paper Eqs. 10 and 13, §III.C), with optional symmetry about y = 0 (§V.B).
//!
//! One time step at `t_n` is [`Uvlm::solve`] then [`Uvlm::advance_wake`]:
//! 1. the caller sets the surface at `t_n` ([`Uvlm::set_surface`]; not needed for a wing at
//!    rest), saying whether its shape changed relative to itself;
//! 2. `solve` glues wake node row 0 to the trailing ring segment, rebuilds the influence matrix
//!    and its LU only if the shape changed, solves `A G = −(v_flow + v_wake − v_surface)·n`
//!    at the control points (Eq. 13 with `v_flow` = freestream + gust) and computes loads;
//!    `solve` may be repeated within a step (coupling sub-iterations);
//! 3. `advance_wake` convects the wake nodes over `dt` (free or prescribed) and sheds a new ring
//!    row with the current trailing-edge circulations (Kutta condition).

use crate::biot_savart::{RingGrid, RingLattice, VortexCore};
use crate::error::{count, finite, invalid, positive, Result, UvlmError};
use crate::flow::FlowField;
use crate::induction::{
    add_forest_velocities, Evaluator, InductionParams, Purpose, SourceTree, TreeCache,
};
use crate::lattice::{Lattice, PanelGeometry};
use crate::loads::{load_fraction, Loads};
use crate::vec3::{add, cross, dot, norm, scale, station, sub, V3};
use crate::wake::{Wake, WakeModel};
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::Mat;
use rayon::prelude::*;
use std::ops::Range;

fn finite_velocity(what: &str, k: usize, v: V3) -> Result<()> {
    match v.iter().find(|c| !c.is_finite()) {
        Some(c) => Err(UvlmError::NotFinite {
            field: format!("{what} {k}"),
            value: *c,
        }),
        None => Ok(()),
    }
}

/// Solver parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(default)]
pub struct UvlmParams {
    /// Air density ρ \[kg/m³\]. Default 1.225, ISA sea level.
    pub density_kg_m3: f64,
    /// Vortex core of every segment (bound and wake). Default: Mook cut-off (the paper's) at 1 %
    /// of the shortest panel edge.
    pub core: VortexCore,
    /// Free or prescribed wake. Default free, as in the paper.
    pub wake_model: WakeModel,
    /// Maximum number of wake ring rows kept (truncation, paper §III.C), >= 1. Default 200:
    /// with `U dt` one panel length that is 200 panel lengths, where the oldest rows induce
    /// well below 0.1 % of the bound velocities on a usual wing.
    pub max_wake_rows: usize,
    /// Rows of a free wake, counted from the trailing edge, whose nodes move with the induced
    /// velocity; the rows behind move with the flow field alone (freestream and gusts), their
    /// shape frozen, while every row still induces velocity everywhere. `None` (default): every
    /// row is free. Beyond a few semispans the far wake's roll-up barely reaches the wing,
    /// and its nodes are most of a long wake's targets (OpenFAST's OLAF has the same split of
    /// a free near and a frozen far wake). >= 1.
    pub free_wake_rows: Option<usize>,
    /// Model only the half wing `y >= 0` and add its mirror image about y = 0 (bound and wake).
    /// Default off.
    pub symmetry: bool,
    /// How induced velocities are evaluated (direct or tree code) and to what tolerance.
    /// Default: [`crate::Induction::Auto`] at relative tolerance 1e-7.
    pub induction: InductionParams,
    /// Keep the factored influence matrix when [`Uvlm::set_surface`] reports a deformation
    /// but the nodes are bitwise those of the last factorisation (a coupled sub-iteration or
    /// step that left the structure where it was): the reuse is exact, so results are bitwise
    /// those without it. Default true.
    pub reuse_influence: bool,
    /// On a whole wing (without `symmetry`) whose bound rings and wake are their own mirror
    /// image about y = 0 (to [`MIRROR_TOLERANCE`]: positions relative to the span,
    /// circulations relative to the largest), evaluate the induced velocity at the targets of
    /// one half and mirror it onto the other: half the work for a symmetric wing in symmetric
    /// flow, with results that differ from the whole evaluation at round-off. Sideslip, roll,
    /// turbulence or any other asymmetry switch it off by itself. Such a wing then stays
    /// symmetric: an asymmetric instability has no round-off to grow from (set false to let
    /// it). Default true.
    pub mirror_evaluation: bool,
}

/// Relative mismatch up to which a whole wing and its wake count as their own mirror image
/// ([`UvlmParams::mirror_evaluation`]): far above the round-off of a symmetric run (1e-16),
/// far below any physical asymmetry.
pub const MIRROR_TOLERANCE: f64 = 1e-12;

/// Mirror partner of each target laid out as row-major blocks of `rows x cols` points, column
/// `j` of a block facing column `cols - 1 - j` across y = 0.
fn mirror_pairs(blocks: &[(usize, usize)]) -> Vec<usize> {
    let mut out = Vec::with_capacity(blocks.iter().map(|(r, c)| r * c).sum());
    for &(rows, cols) in blocks {
        let base = out.len();
        for i in 0..rows {
            for j in 0..cols {
                out.push(base + i * cols + cols - 1 - j);
            }
        }
    }
    out
}

/// Whether `b` is the mirror image of `a` about y = 0 to `tol`.
fn mirrored(a: V3, b: V3, tol: f64) -> bool {
    (a[0] - b[0]).abs() <= tol && (a[1] + b[1]).abs() <= tol && (a[2] - b[2]).abs() <= tol
}

impl Default for UvlmParams {
    fn default() -> Self {
        Self {
            density_kg_m3: 1.225,
            core: VortexCore::default(),
            wake_model: WakeModel::Free,
            max_wake_rows: 200,
            free_wake_rows: None,
            symmetry: false,
            induction: InductionParams::default(),
            reuse_influence: true,
            mirror_evaluation: true,
        }
    }
}

impl UvlmParams {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        positive("uvlm.density_kg_m3", self.density_kg_m3)?;
        count("uvlm.max_wake_rows", self.max_wake_rows)?;
        if let Some(n) = self.free_wake_rows {
            count("uvlm.free_wake_rows", n)?;
        }
        self.core.radius_m(1.0)?;
        self.induction.validate()
    }
}

/// How the surface changed in [`Uvlm::set_surface`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeometryChange {
    /// Same node positions as before (only velocities may differ): the LU is reused.
    Unchanged,
    /// Rigid-body motion that keeps the shape (and, with symmetry, the plane y = 0: plunge,
    /// pitch, surge): the influence matrix is invariant, the LU is reused.
    RigidBody,
    /// The surface deformed: the influence matrix is rebuilt (paper §III.B).
    Deformed,
}

/// A [`Uvlm`] as saved to continue a run later ([`Uvlm::checkpoint`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UvlmCheckpoint {
    wake_model: WakeModel,
    nodes: Vec<V3>,
    velocities: Vec<V3>,
    wake: Wake,
    gamma: Vec<f64>,
    gamma_prev: Vec<f64>,
    lu_nodes: Option<Vec<V3>>,
    loads: Option<Loads>,
    aic_builds: usize,
    last_dt: f64,
    strips: Vec<crate::stall::StripCorrection>,
}

/// Segments (images included) of a block of drifting wake rows in one kept source tree
/// ([`Uvlm::kept_trees`]): the two blocks rebuilt a step stay small against the wake, and the
/// blocks few, since each is a far field of its own at a distant target (on `hale`, 2048
/// took 4-6 % longer and 8192 up to 7 %; at 2048 the drifting blocks made 38 % of the
/// far-field evaluations and 3 % of the near pairs).
const DRIFT_BLOCK_SEGMENTS: usize = 4096;

/// Unsteady vortex-lattice solver state: surface, wake, circulations and the factored
/// influence matrix.
pub struct Uvlm {
    params: UvlmParams,
    core_radius_m: f64,
    lattice: Lattice,
    panels: PanelGeometry,
    wake: Wake,
    gamma: Vec<f64>,
    gamma_prev: Vec<f64>,
    lu: Option<PartialPivLu<f64>>,
    /// Surface nodes of the factorisation in `lu`.
    lu_nodes: Vec<V3>,
    loads: Option<Loads>,
    /// Source tree of the wake rows behind the first (fixed within a step) that move on their
    /// own, for the tree code ([`Uvlm::kept_trees`]).
    fixed_wake: TreeCache,
    /// Source trees of the blocks of wake rows in the wake's drifting frame, by block number.
    drifting_wake: Vec<(u64, TreeCache)>,
    aic_builds: usize,
    /// Equivalent-strip stall correction (paper §VI), applied to every solve.
    stall: Option<std::sync::Arc<crate::stall::StallModel>>,
    /// Time step of the last solve [s] (for dG/dt after a circulation correction).
    last_dt: f64,
    /// What the stall correction did at the last solve.
    strips: Vec<crate::stall::StripCorrection>,
    /// Induced-velocity evaluations done on one half of the targets and mirrored.
    mirrored_evaluations: usize,
}

impl std::fmt::Debug for Uvlm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Uvlm")
            .field("panels", &self.lattice.panel_count())
            .field("wake_rows", &self.wake.rows())
            .field("params", &self.params)
            .finish()
    }
}

impl Uvlm {
    /// Solver for `lattice` (at rest, no wake: an impulsive start when stepped).
    pub fn new(lattice: Lattice, params: UvlmParams) -> Result<Self> {
        params.validate()?;
        let core_radius_m = params.core.radius_m(lattice.min_panel_edge_m())?;
        if params.symmetry {
            if let Some(k) = lattice.nodes().iter().position(|p| p[1] < 0.0) {
                return Err(invalid(
                    "uvlm.symmetry",
                    format!(
                        "a half wing must lie in y >= 0, node {k} has y = {}",
                        lattice.nodes()[k][1]
                    ),
                ));
            }
        }
        let panels = lattice.panels();
        let wake = Wake::new(Self::trailing_row(&panels));
        let m = lattice.panel_count();
        Ok(Self {
            params,
            core_radius_m,
            lattice,
            panels,
            wake,
            gamma: vec![0.0; m],
            gamma_prev: vec![0.0; m],
            lu: None,
            lu_nodes: Vec::new(),
            loads: None,
            fixed_wake: TreeCache::default(),
            drifting_wake: Vec::new(),
            aic_builds: 0,
            stall: None,
            last_dt: f64::INFINITY,
            strips: Vec::new(),
            mirrored_evaluations: 0,
        })
    }

    fn trailing_row(p: &PanelGeometry) -> &[[f64; 3]] {
        &p.ring_nodes[p.nc * (p.ns + 1)..]
    }

    /// Parameters.
    pub fn params(&self) -> &UvlmParams {
        &self.params
    }
    /// Core radius in use \[m\].
    pub fn core_radius_m(&self) -> f64 {
        self.core_radius_m
    }
    /// Current lattice (nodes and node velocities).
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }
    /// Current rings, control points, normals, areas.
    pub fn panels(&self) -> &PanelGeometry {
        &self.panels
    }
    /// Wake.
    pub fn wake(&self) -> &Wake {
        &self.wake
    }
    /// Bound ring circulations G \[m²/s\] of the last solve, row-major `i * ns + j`.
    pub fn gamma(&self) -> &[f64] {
        &self.gamma
    }
    /// Loads of the last solve.
    pub fn loads(&self) -> Option<&Loads> {
        self.loads.as_ref()
    }
    /// Switches between free and prescribed wake from the next [`Uvlm::advance_wake`] on (e.g.
    /// to let a prescribed start-up wake roll up).
    pub fn set_wake_model(&mut self, model: WakeModel) {
        self.params.wake_model = model;
    }
    /// How many induced-velocity evaluations were done on one half of the targets and mirrored
    /// onto the other ([`UvlmParams::mirror_evaluation`]); not part of a checkpoint.
    pub fn mirrored_evaluations(&self) -> usize {
        self.mirrored_evaluations
    }
    /// How many times the influence matrix has been built and factored.
    pub fn aic_builds(&self) -> usize {
        self.aic_builds
    }

    /// The state a run restarted from a file needs to go on bitwise as if it had not stopped:
    /// surface, wake, circulations (and those of the last step), the loads of the last solve,
    /// and the nodes of the factored influence matrix (which [`Uvlm::restore`] factors again:
    /// the same nodes give the same factors).
    pub fn checkpoint(&self) -> UvlmCheckpoint {
        UvlmCheckpoint {
            wake_model: self.params.wake_model,
            nodes: self.lattice.nodes().to_vec(),
            velocities: self.lattice.velocities().to_vec(),
            wake: self.wake.clone(),
            gamma: self.gamma.clone(),
            gamma_prev: self.gamma_prev.clone(),
            lu_nodes: self.lu.as_ref().map(|_| self.lu_nodes.clone()),
            loads: self.loads.clone(),
            aic_builds: self.aic_builds,
            last_dt: self.last_dt,
            strips: self.strips.clone(),
        }
    }

    /// Returns to a [`Uvlm::checkpoint`] of a solver built for the same lattice and parameters.
    pub fn restore(&mut self, c: &UvlmCheckpoint) -> Result<()> {
        let (m, ns) = (self.lattice.panel_count(), self.panels.ns);
        let fits = c.gamma.len() == m
            && c.gamma_prev.len() == m
            && c.wake.is_consistent(ns)
            && c.lu_nodes.as_ref().is_none_or(|n| n.len() == c.nodes.len());
        if !fits {
            return Err(invalid(
                "checkpoint",
                "the saved vortex-lattice state does not fit the lattice",
            ));
        }
        self.lu = None;
        self.lu_nodes.clear();
        if let Some(n) = &c.lu_nodes {
            self.lattice.set_nodes(n, &c.velocities)?;
            self.panels = self.lattice.panels();
            self.lu = Some(Self::factor(m, &self.build_aic()));
            self.lu_nodes.clone_from(n);
        }
        self.lattice.set_nodes(&c.nodes, &c.velocities)?;
        self.panels = self.lattice.panels();
        self.params.wake_model = c.wake_model;
        self.wake.clone_from(&c.wake);
        self.gamma.clone_from(&c.gamma);
        self.gamma_prev.clone_from(&c.gamma_prev);
        self.loads.clone_from(&c.loads);
        self.aic_builds = c.aic_builds;
        self.last_dt = c.last_dt;
        self.strips.clone_from(&c.strips);
        Ok(())
    }

    /// Moves the surface: new node positions \[m\] and velocities \[m/s\] (layout of
    /// [`Lattice::nodes`]). `change` says whether the influence matrix must be rebuilt.
    pub fn set_surface(
        &mut self,
        nodes: &[[f64; 3]],
        velocities: &[[f64; 3]],
        change: GeometryChange,
    ) -> Result<()> {
        self.lattice.set_nodes(nodes, velocities)?;
        if self.params.symmetry {
            if let Some((k, p)) = nodes.iter().enumerate().find(|(_, p)| p[1] < 0.0) {
                return Err(invalid(
                    "uvlm.symmetry",
                    format!(
                        "a half wing must stay in y >= 0, but as it deformed node {k} reached \
                         y = {:.6e} m: the motion or the loads carry it across the plane of \
                         symmetry; model the whole wing (no symmetry) or reduce them",
                        p[1]
                    ),
                ));
            }
        }
        self.panels = self.lattice.panels();
        let same = |a: &[V3], b: &[V3]| {
            a.len() == b.len()
                && a.iter()
                    .flatten()
                    .zip(b.iter().flatten())
                    .all(|(x, y)| x.to_bits() == y.to_bits())
        };
        let unmoved = self.params.reuse_influence && same(nodes, &self.lu_nodes);
        if change == GeometryChange::Deformed && !unmoved {
            self.lu = None;
        }
        Ok(())
    }

    /// Influence-matrix entries `A_ij` (Eq. 10): normal velocity at control point i of ring j
    /// with unit circulation.
    fn build_aic(&self) -> Vec<f64> {
        let m = self.lattice.panel_count();
        let (model, rc) = (self.params.core.model, self.core_radius_m);
        let p = &self.panels;
        let mut a = vec![0.0; m * m];
        let rings = RingLattice::new(p.nc, p.ns, |i, j| p.ring_node(i, j), self.params.symmetry);
        a.par_chunks_mut(m).enumerate().for_each(|(i, row)| {
            let (cp, n) = (p.control_points[i], p.normals[i]);
            let edges = rings.at(cp, model, rc);
            for (k, aij) in row.iter_mut().enumerate() {
                *aij = edges.fold(k / p.ns, k % p.ns, 0.0, |s, v| s + dot(v, n));
            }
        });
        a
    }

    fn factor(m: usize, a: &[f64]) -> PartialPivLu<f64> {
        Mat::<f64>::from_fn(m, m, |i, j| a[i * m + j]).partial_piv_lu()
    }

    fn solve_lu(lu: &PartialPivLu<f64>, rhs: &[f64]) -> Result<Vec<f64>> {
        let mut b = Mat::<f64>::from_fn(rhs.len(), 1, |i, _| rhs[i]);
        lu.solve_in_place(b.as_mut());
        let g: Vec<f64> = (0..rhs.len()).map(|i| b[(i, 0)]).collect();
        if g.iter().all(|v| v.is_finite()) {
            Ok(g)
        } else {
            Err(UvlmError::Singular(
                "influence matrix is singular (degenerate panels?) or the solution is not finite"
                    .into(),
            ))
        }
    }

    /// Vortex lattice of the wake rows `rows` (`with_bound`: rows from 0, the bound rings and
    /// wake as one lattice, merged at the shared trailing row, so the shared edges carry their
    /// net circulation), and its mirror image with symmetry.
    fn grids(&self, with_bound: bool, rows: Range<usize>) -> Vec<RingGrid> {
        let (nc, ns, sym) = (self.panels.nc, self.panels.ns, self.params.symmetry);
        let (p, w, g) = (&self.panels, &self.wake, &self.gamma);
        let r0 = rows.start;
        let grid = if with_bound {
            debug_assert_eq!(r0, 0, "the bound rings join wake row 0");
            RingGrid::new(
                nc + rows.len(),
                ns,
                |i, j| {
                    if i <= nc {
                        p.ring_node(i, j)
                    } else {
                        w.node(i - nc, j)
                    }
                },
                |i, j| {
                    if i < nc {
                        g[i * ns + j]
                    } else {
                        w.ring_gamma(i - nc, j)
                    }
                },
                sym,
            )
        } else {
            RingGrid::new(
                rows.len(),
                ns,
                |i, j| w.node(r0 + i, j),
                |i, j| w.ring_gamma(r0 + i, j),
                sym,
            )
        };
        self.with_image(grid)
    }

    /// `grid` and, with symmetry, its mirror image about y = 0.
    fn with_image(&self, grid: RingGrid) -> Vec<RingGrid> {
        match self.params.symmetry {
            true => vec![grid.mirrored(), grid],
            false => vec![grid],
        }
    }

    /// Lattices a wake row stands for: 2 with symmetry (its mirror image), else 1.
    fn images(&self) -> usize {
        if self.params.symmetry {
            2
        } else {
            1
        }
    }

    /// Velocity induced at `targets` by the wake (and the bound rings, `with_bound`). The
    /// targets are laid out as the row-major `(rows, cols)` blocks of `layout`, whose column `j`
    /// faces column `cols - 1 - j` across y = 0: when the vortex system and the targets are
    /// their own mirror image ([`UvlmParams::mirror_evaluation`]), only one half of the targets
    /// is evaluated.
    fn induced(
        &mut self,
        targets: &[V3],
        with_bound: bool,
        purpose: Purpose,
        layout: &[(usize, usize)],
    ) -> Vec<V3> {
        if self.params.symmetry || !self.params.mirror_evaluation {
            return self.induced_all(targets, with_bound, purpose);
        }
        let pairs = mirror_pairs(layout);
        debug_assert_eq!(targets.len(), pairs.len());
        let tol = MIRROR_TOLERANCE * self.lattice.span_m();
        let symmetric_targets = || {
            targets
                .iter()
                .zip(&pairs)
                .all(|(t, &m)| mirrored(*t, targets[m], tol))
        };
        if !(self.self_mirrored(with_bound, tol) && symmetric_targets()) {
            return self.induced_all(targets, with_bound, purpose);
        }
        self.mirrored_evaluations += 1;
        let half: Vec<usize> = (0..targets.len()).filter(|&k| pairs[k] >= k).collect();
        let points: Vec<V3> = half.iter().map(|&k| targets[k]).collect();
        let mut v = vec![[0.0; 3]; targets.len()];
        for (&k, w) in half
            .iter()
            .zip(self.induced_all(&points, with_bound, purpose))
        {
            v[k] = w;
            if pairs[k] != k {
                v[pairs[k]] = [w[0], -w[1], w[2]];
            }
        }
        v
    }

    /// Whether the wake (and the bound rings, `with_bound`) is its own mirror image about
    /// y = 0: nodes to `tol` \[m\], ring circulations to [`MIRROR_TOLERANCE`] of the largest.
    fn self_mirrored(&self, with_bound: bool, tol: f64) -> bool {
        let (nc, ns, w, p) = (self.panels.nc, self.panels.ns, &self.wake, &self.panels);
        let largest = w
            .gamma()
            .iter()
            .chain(if with_bound { &self.gamma[..] } else { &[] })
            .fold(0.0f64, |m, g| m.max(g.abs()));
        let gtol = MIRROR_TOLERANCE * largest;
        let grid_mirrored = |rows: usize, node: &dyn Fn(usize, usize) -> V3| {
            (0..=rows).all(|i| (0..=ns).all(|j| mirrored(node(i, j), node(i, ns - j), tol)))
        };
        let rings_mirrored = |rows: usize, g: &dyn Fn(usize, usize) -> f64| {
            (0..rows).all(|i| (0..ns).all(|j| (g(i, j) - g(i, ns - 1 - j)).abs() <= gtol))
        };
        grid_mirrored(w.rows(), &|i, j| w.node(i, j))
            && rings_mirrored(w.rows(), &|i, j| w.ring_gamma(i, j))
            && (!with_bound
                || (grid_mirrored(nc, &|i, j| p.ring_node(i, j))
                    && rings_mirrored(nc, &|i, j| self.gamma[i * ns + j])))
    }

    /// [`Uvlm::induced`] at every target. Direct: one lattice. Tree: the bound rings and wake
    /// row 0, which move with the surface, on their own; the rows behind, fixed within the
    /// step, from the trees of [`Uvlm::kept_trees`] (built once per step at most, not once per
    /// evaluation).
    fn induced_all(&mut self, targets: &[V3], with_bound: bool, purpose: Purpose) -> Vec<V3> {
        let mut v = vec![[0.0; 3]; targets.len()];
        let (model, rc) = (self.params.core.model, self.core_radius_m);
        let rows = self.wake.rows();
        let behind = rows.saturating_sub(1);
        let fixed_segments = RingGrid::edge_count(behind, self.panels.ns) * self.images();
        let induction = self.params.induction;
        let evaluator = induction.evaluator(fixed_segments, model, purpose);
        // Direct: every row here; tree: the rows that move with the surface here, the rest from
        // the kept tree.
        let moving = match evaluator {
            Evaluator::Direct => 0..rows,
            Evaluator::Tree { .. } => 0..rows.min(1),
        };
        let near_rows = moving.len();
        let near = self.grids(with_bound, moving);
        let near: Vec<&RingGrid> = near.iter().collect();
        // The tree code's moving rows change at every evaluation. The free wake's nodes, most
        // of them far from the surface, take them from a tree of their own, traversed with the
        // kept trees; control and load points lie beside them, where a tree would sum nearly
        // every pair directly, so they take them by direct summation (by their own count
        // under `auto`: a few hundred segments).
        let near_tree = match (evaluator, purpose) {
            (Evaluator::Tree { .. }, Purpose::WakeAdvance) => Some(SourceTree::new(&near)),
            (Evaluator::Tree { .. }, Purpose::Surface) => {
                let bound_rows = if with_bound { self.panels.nc } else { 0 };
                let moving_segments =
                    RingGrid::edge_count(bound_rows + near_rows, self.panels.ns) * self.images();
                induction
                    .evaluator(moving_segments, model, purpose)
                    .add_velocities(&near, model, rc, targets, &mut v);
                None
            }
            (Evaluator::Direct, _) => {
                evaluator.add_velocities(&near, model, rc, targets, &mut v);
                None
            }
        };
        if let Evaluator::Tree { theta } = evaluator {
            let (fixed, drifting) = match behind {
                0 => Default::default(),
                _ => self.kept_trees(),
            };
            let mut trees = Vec::with_capacity(2 + drifting.len());
            trees.extend(near_tree.as_ref().map(|t| (t, [0.0; 3])));
            trees.extend(fixed.kept().map(|t| (t, [0.0; 3])));
            let offset = self.wake.frame().map_or([0.0; 3], |f| f.offset);
            trees.extend(
                drifting
                    .iter()
                    .filter_map(|(_, c)| c.kept())
                    .map(|t| (t, offset)),
            );
            add_forest_velocities(&trees, theta, model, rc, targets, &mut v);
            self.fixed_wake = fixed;
            self.drifting_wake = drifting;
        }
        v
    }

    /// The source trees of the wake rows behind the first, brought up to date and taken out of
    /// the solver (to be put back): rows `1..split` in `fixed_wake`, built again whenever they
    /// move; rows `split..`, which drift in the wake's [`crate::wake::DriftFrame`], in blocks of
    /// rows by the order they were shed, each built in the frame and kept while its rows stay
    /// in it. A block changes as rows join or leave it (two blocks a step: the newest and the
    /// oldest), the rest are kept across steps; in a HALE run whose far wake moves with the
    /// freestream, three quarters of the tree's rows. Each tree is a function of its rows' nodes
    /// (in its frame) and circulations alone, so keeping one changes no result.
    fn kept_trees(&mut self) -> (TreeCache, Vec<(u64, TreeCache)>) {
        let (ns, rows) = (self.panels.ns, self.wake.rows());
        let width = ns + 1;
        let mut fixed = std::mem::take(&mut self.fixed_wake);
        let mut old = std::mem::take(&mut self.drifting_wake);
        let this = &*self;
        let w = &this.wake;
        let split = w.frame().map_or(rows, |f| f.from.clamp(1, rows));
        // The drifting blocks as (number, ring rows), each with its kept tree if any.
        let mut drifting: Vec<(u64, Range<usize>, TreeCache)> = Vec::new();
        if w.frame().is_some() && split < rows {
            let per_block =
                (DRIFT_BLOCK_SEGMENTS / (RingGrid::edge_count(1, ns) * this.images())).max(1);
            let block_of = |i: usize| (w.shed_count() - 1 - i as u64) / per_block as u64;
            let mut i0 = split;
            while i0 < rows {
                let id = block_of(i0);
                let i1 = (i0..rows).find(|&i| block_of(i) != id).unwrap_or(rows);
                let cache = old
                    .iter()
                    .position(|(k, _)| *k == id)
                    .map_or_else(TreeCache::default, |k| old.swap_remove(k).1);
                drifting.push((id, i0..i1, cache));
                i0 = i1;
            }
        }
        let free_rows = || {
            if split > 1 {
                // Rows 1..split are their node rows 1..=split and ring circulations 1..split,
                // and the solver's strip count and symmetry, which do not change.
                let key = (
                    &w.nodes()[width..(split + 1) * width],
                    &w.gamma()[ns..split * ns],
                );
                fixed.tree(key, || this.grids(false, 1..split));
            } else {
                fixed = TreeCache::default();
            }
        };
        let drifting_rows = || {
            let Some(f) = w.frame() else { return };
            // Each block checked and, where it changed, built on a task of its own: a block is
            // too small for the build's own split over threads.
            drifting.par_iter_mut().for_each(|(_, rows, cache)| {
                let (i0, i1) = (rows.start, rows.end);
                let local = &f.local[(i0 - f.from) * width..(i1 + 1 - f.from) * width];
                cache.tree((local, &w.gamma()[i0 * ns..i1 * ns]), || {
                    this.with_image(RingGrid::new(
                        i1 - i0,
                        ns,
                        |i, j| local[i * width + j],
                        |i, j| w.ring_gamma(i0 + i, j),
                        this.params.symmetry,
                    ))
                });
            });
        };
        rayon::join(free_rows, drifting_rows);
        let drifting = drifting.into_iter().map(|(id, _, c)| (id, c)).collect();
        (fixed, drifting)
    }

    /// Right-hand side of Eq. 13 with the current wake.
    fn rhs(&mut self, t: f64, flow: &dyn FlowField) -> Result<Vec<f64>> {
        let layout = [(self.panels.nc, self.panels.ns)];
        let vw = self.induced(
            &self.panels.control_points.clone(),
            false,
            Purpose::Surface,
            &layout,
        );
        let p = &self.panels;
        (0..p.control_points.len())
            .map(|i| {
                let vf = flow.velocity(p.control_points[i], t);
                finite_velocity("flow.velocity at control point", i, vf)?;
                let v = sub(add(vf, vw[i]), p.control_velocities[i]);
                Ok(-dot(v, p.normals[i]))
            })
            .collect()
    }

    /// Turns the equivalent-strip stall correction on (or off with `None`).
    pub fn set_stall(&mut self, model: Option<crate::stall::StallModel>) {
        self.stall = model.map(std::sync::Arc::new);
    }

    /// Per-strip effective angles and factors of the last solve (empty without stall model).
    pub fn stall_strips(&self) -> &[crate::stall::StripCorrection] {
        &self.strips
    }

    /// Applies the stall model to the loads just computed. In circulation mode the strips'
    /// bound circulations are scaled first (so the wake shed next carries them) and the loads
    /// recomputed; a final load correction then makes each strip's lift the polar's exactly.
    fn correct_for_stall(&mut self, t: f64, flow: &dyn FlowField, unsteady: bool) {
        let Some(model) = self.stall.clone() else {
            return;
        };
        let flow_at = |p: V3| flow.velocity(p, t);
        let strips = model.strips(self.loads.as_ref().expect("loads computed"), &flow_at);
        if model.mode == crate::stall::StallMode::Circulation {
            let ns = self.panels.ns;
            for (k, g) in self.gamma.iter_mut().enumerate() {
                *g *= strips[k % ns].factor;
            }
            let dgdt: Vec<f64> = self
                .gamma
                .iter()
                .zip(&self.gamma_prev)
                .map(|(g, g0)| {
                    if unsteady {
                        (g - g0) / self.last_dt
                    } else {
                        0.0
                    }
                })
                .collect();
            self.compute_loads(t, flow, &dgdt);
            let now = model.strips(self.loads.as_ref().expect("loads computed"), &flow_at);
            let fix: Vec<crate::stall::StripCorrection> = now
                .iter()
                .zip(&strips)
                .map(|(n, s)| crate::stall::StripCorrection {
                    factor: if n.cl_uvlm.abs() > 1e-9 {
                        s.cl_corrected / n.cl_uvlm
                    } else {
                        1.0
                    },
                    ..*s
                })
                .collect();
            model.apply(self.loads.as_mut().expect("loads computed"), &fix, &flow_at);
        } else {
            model.apply(
                self.loads.as_mut().expect("loads computed"),
                &strips,
                &flow_at,
            );
        }
        self.strips = strips;
    }

    /// Solves for the bound circulations at time `t` \[s\] (time step `dt` \[s\] > 0, used for
    /// dG/dt in the loads) and returns the loads. Idempotent until [`Uvlm::advance_wake`].
    pub fn solve(&mut self, t: f64, dt: f64, flow: &dyn FlowField) -> Result<&Loads> {
        finite("time.t_s", t)?;
        positive("time.dt_s", dt)?;
        let te = Self::trailing_row(&self.panels).to_vec();
        self.wake.attach(&te);
        if self.lu.is_none() {
            let a = self.build_aic();
            self.lu = Some(Self::factor(self.lattice.panel_count(), &a));
            self.lu_nodes.clear();
            self.lu_nodes.extend_from_slice(self.lattice.nodes());
            self.aic_builds += 1;
        }
        let rhs = self.rhs(t, flow)?;
        self.gamma = Self::solve_lu(self.lu.as_ref().expect("factored above"), &rhs)?;
        let dgdt: Vec<f64> = self
            .gamma
            .iter()
            .zip(&self.gamma_prev)
            .map(|(g, g0)| (g - g0) / dt)
            .collect();
        self.compute_loads(t, flow, &dgdt);
        self.last_dt = dt;
        self.correct_for_stall(t, flow, true);
        Ok(self.loads.as_ref().expect("computed above"))
    }

    /// Convects the wake from `t` to `t + dt` \[s\] and sheds the trailing-edge circulation of the
    /// last solve as a new ring row (Kutta condition), truncating to `max_wake_rows`.
    /// Free wake: nodes move with flow field + bound and wake induced velocity (those of the
    /// rows behind [`UvlmParams::free_wake_rows`] with the flow field alone); prescribed: with
    /// the flow field only. Gusts in `flow` move the wake in both cases (paper §IV).
    pub fn advance_wake(&mut self, t: f64, dt: f64, flow: &dyn FlowField) -> Result<()> {
        finite("time.t_s", t)?;
        positive("time.dt_s", dt)?;
        if self.loads.is_none() {
            return Err(invalid(
                "uvlm.advance_wake",
                "call solve before advancing the wake",
            ));
        }
        let targets = self.wake.nodes().to_vec();
        let mut vel: Vec<V3> = targets.iter().map(|p| flow.velocity(*p, t)).collect();
        for (k, v) in vel.iter().enumerate() {
            finite_velocity("flow.velocity at wake node", k, *v)?;
        }
        if self.params.wake_model == WakeModel::Free {
            // Node rows 0..=free bound the free ring rows; the rest keep the flow's velocity.
            let free = match self.params.free_wake_rows {
                Some(rows) => targets
                    .len()
                    .min(rows.saturating_add(1).saturating_mul(self.panels.ns + 1)),
                None => targets.len(),
            };
            let layout = [(free / (self.panels.ns + 1), self.panels.ns + 1)];
            let vi = self.induced(&targets[..free], true, Purpose::WakeAdvance, &layout);
            for (v, w) in vel.iter_mut().zip(vi) {
                *v = add(*v, w);
            }
        }
        let drift = self.drift(&vel);
        self.wake.convect(&vel, dt, drift);
        let (nc, ns) = (self.panels.nc, self.panels.ns);
        let te = Self::trailing_row(&self.panels).to_vec();
        let g_te = self.gamma[(nc - 1) * ns..].to_vec();
        self.wake.shed(&te, &g_te, self.params.max_wake_rows);
        self.gamma_prev.copy_from_slice(&self.gamma);
        self.loads = None;
        Ok(())
    }

    /// The node rows that move with the flow field alone, from the first of them on, with
    /// their one velocity \[m/s\], when it is the same at each of them to the bit (a uniform
    /// flow there) and, with symmetry, has no spanwise part (the mirror image then drifts
    /// with them).
    fn drift(&self, vel: &[V3]) -> Option<(usize, V3)> {
        let width = self.panels.ns + 1;
        let from = match (self.params.wake_model, self.params.free_wake_rows) {
            (WakeModel::Prescribed, _) => 0,
            (WakeModel::Free, Some(rows)) => rows.saturating_add(1),
            (WakeModel::Free, None) => return None,
        };
        let far = vel
            .get(from.saturating_mul(width)..)
            .filter(|v| !v.is_empty())?;
        let bits = |v: &V3| v.map(f64::to_bits);
        let uniform = far.iter().all(|v| bits(v) == bits(&far[0]));
        (uniform && !(self.params.symmetry && far[0][1] != 0.0)).then_some((from, far[0]))
    }

    /// One time step at `t` \[s\]: [`Uvlm::solve`] then [`Uvlm::advance_wake`]; returns the loads
    /// at `t`.
    pub fn step(&mut self, t: f64, dt: f64, flow: &dyn FlowField) -> Result<Loads> {
        let loads = self.solve(t, dt, flow)?.clone();
        self.advance_wake(t, dt, flow)?;
        Ok(loads)
    }

    /// Steady solution at time `t` \[s\] with a fixed flat wake: one ring row per strip from the
    /// trailing ring segment straight along the local flow for `wake_length_m` \[m\] (use tens
    /// of spans so the closing segment is negligible), its circulation equal to the
    /// trailing-edge ring's (Kutta). Replaces the current wake and leaves the solver in that
    /// steady state, so time stepping can continue from it (G_prev = G, dG/dt = 0).
    pub fn solve_steady(
        &mut self,
        t: f64,
        flow: &dyn FlowField,
        wake_length_m: f64,
    ) -> Result<&Loads> {
        finite("time.t_s", t)?;
        positive("steady.wake_length_m", wake_length_m)?;
        let (nc, ns, m) = (self.panels.nc, self.panels.ns, self.lattice.panel_count());
        let te = Self::trailing_row(&self.panels).to_vec();
        let far: Vec<V3> = te
            .iter()
            .map(|p| {
                let v = flow.velocity(*p, t);
                add(*p, scale(v, wake_length_m / norm(v).max(f64::MIN_POSITIVE)))
            })
            .collect();
        crate::error::finite_points("steady.wake_nodes", &far)?;
        let mut a = self.build_aic();
        let (model, rc, sym) = (
            self.params.core.model,
            self.core_radius_m,
            self.params.symmetry,
        );
        // The steady wake: one row of rings from the trailing edge to the far nodes.
        let rings = RingLattice::new(1, ns, |i, j| if i == 0 { te[j] } else { far[j] }, sym);
        for i in 0..m {
            let (cp, nrm) = (self.panels.control_points[i], self.panels.normals[i]);
            let edges = rings.at(cp, model, rc);
            for j in 0..ns {
                a[i * m + (nc - 1) * ns + j] += edges.fold(0, j, 0.0, |s, v| s + dot(v, nrm));
            }
        }
        let lu = Self::factor(m, &a);
        self.wake = Wake::new(&te);
        let rhs = self.rhs(t, flow)?;
        self.gamma = Self::solve_lu(&lu, &rhs)?;
        let g_te = self.gamma[(nc - 1) * ns..].to_vec();
        self.wake.set_single_row(&te, &far, &g_te);
        self.gamma_prev.copy_from_slice(&self.gamma);
        self.compute_loads(t, flow, &vec![0.0; m]);
        self.correct_for_stall(t, flow, false);
        Ok(self.loads.as_ref().expect("computed above"))
    }

    /// Loads from the current circulations (see [`crate::loads`] for the method).
    fn compute_loads(&mut self, t: f64, flow: &dyn FlowField, dgdt: &[f64]) {
        let (nc, ns) = (self.panels.nc, self.panels.ns);
        let rho = self.params.density_kg_m3;
        // Spanwise leading ring segments, then chordwise ring segments.
        let mut ends: Vec<(usize, usize, usize, usize)> =
            Vec::with_capacity(nc * ns + nc * (ns + 1));
        for i in 0..nc {
            for j in 0..ns {
                ends.push((i, j, i, j + 1));
            }
        }
        for i in 0..nc {
            for j in 0..=ns {
                ends.push((i, j, i + 1, j));
            }
        }
        let fractions = self.lattice.control_fractions();
        let stations: Vec<(f64, V3)> = ends
            .iter()
            .map(|&(i0, j0, i1, j1)| {
                let f = load_fraction(fractions, i0, j0, i1);
                let at = station(
                    self.panels.ring_node(i0, j0),
                    self.panels.ring_node(i1, j1),
                    f,
                );
                (f, at)
            })
            .collect();
        let at: Vec<V3> = stations.iter().map(|s| s.1).collect();
        let vind = self.induced(&at, true, Purpose::Surface, &[(nc, ns), (nc, ns + 1)]);
        let p = &self.panels;
        let g = |i: usize, j: usize| self.gamma[i * ns + j];
        let mut force = vec![[0.0; 3]; nc * ns];
        let mut point = Vec::with_capacity(nc * ns);
        for (k, &(i0, j0, i1, j1)) in ends.iter().enumerate() {
            let (a, b) = (p.ring_node(i0, j0), p.ring_node(i1, j1));
            let (f, x) = stations[k];
            let vs = station(
                p.ring_velocities[i0 * (ns + 1) + j0],
                p.ring_velocities[i1 * (ns + 1) + j1],
                f,
            );
            let v = sub(add(flow.velocity(x, t), vind[k]), vs);
            let kj = |gamma: f64| scale(cross(v, sub(b, a)), rho * gamma);
            if i0 == i1 {
                let net = g(i0, j0) - if i0 > 0 { g(i0 - 1, j0) } else { 0.0 };
                force[i0 * ns + j0] = add(force[i0 * ns + j0], kj(net));
                // A strip's circulation is uniform across it: its force acts at the middle.
                point.push(station(a, b, 0.5));
            } else {
                let (i, j) = (i0, j0);
                let on_plane = self.params.symmetry && a[1] == 0.0 && b[1] == 0.0;
                let left = if j > 0 {
                    g(i, j - 1)
                } else if on_plane {
                    g(i, 0)
                } else {
                    0.0
                };
                let right = if j < ns { g(i, j) } else { 0.0 };
                let f = kj(left - right);
                match (j > 0, j < ns) {
                    (true, true) => {
                        let h = scale(f, 0.5);
                        force[i * ns + j - 1] = add(force[i * ns + j - 1], h);
                        force[i * ns + j] = add(force[i * ns + j], h);
                    }
                    (true, false) => force[i * ns + j - 1] = add(force[i * ns + j - 1], f),
                    _ => force[i * ns + j] = add(force[i * ns + j], f),
                }
            }
        }
        for (k, f) in force.iter_mut().enumerate() {
            *f = add(*f, scale(p.normals[k], rho * p.areas[k] * dgdt[k]));
        }
        let l = &self.lattice;
        let (mut sy, mut sw, mut sc) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..ns {
            let (a, b) = (l.node(0, j), l.node(0, j + 1));
            sy.push(0.5 * (a[1] + b[1]));
            sw.push(((b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt());
            sc.push(0.5 * (norm(sub(l.node(nc, j), a)) + norm(sub(l.node(nc, j + 1), b))));
        }
        self.loads = Some(Loads {
            nc,
            ns,
            density_kg_m3: rho,
            mirrored: self.params.symmetry,
            panel_force_n: force,
            application_point_m: point,
            normal: p.normals.clone(),
            area_m2: p.areas.clone(),
            strip_y_m: sy,
            strip_width_m: sw,
            strip_chord_m: sc,
        });
    }
}
