//! Wake of vortex rings shed from the trailing edge (paper §III.C).
//!
//! Layout: node row 0 is glued to the trailing segment of the last bound ring (a quarter panel
//! behind the trailing edge) at every solve, so bound lattice and wake share that row of nodes,
//! as in Katz & Plotkin. Ring row 0 is the newest: it was shed at the previous step with the
//! trailing-edge circulation of that step (Kutta condition), so during a solve the shared
//! segment carries `G_TE(t_n) − G_TE(t_{n−1})`, the vorticity shed in the current step.
//! Older rows follow downstream; beyond `max_rows` the oldest row is dropped (truncation).

use serde::{Deserialize, Serialize};

/// How the wake moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum WakeModel {
    /// Free wake: every node moves with the local fluid velocity, flow field (freestream and
    /// gusts) plus the velocity induced by bound and wake vortices: roll-up (paper §III.C).
    /// Default: what the paper does.
    #[default]
    Free,
    /// Prescribed wake: nodes move with the flow field only (freestream and gusts, no induced
    /// velocity). Linear, cheap (O(N) per step), and the setting of the classical 2-D theories.
    Prescribed,
}

/// Wake lattice: `(rows + 1) x (ns + 1)` nodes \[m\], `rows x ns` ring circulations \[m²/s\].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Wake {
    ns: usize,
    rows: usize,
    nodes: Vec<[f64; 3]>,
    gamma: Vec<f64>,
    /// Ring rows shed since the start: ring row `i` is the `shed - 1 - i`-th.
    #[serde(default)]
    shed: u64,
    #[serde(default)]
    frame: Option<Box<DriftFrame>>,
}

/// The node rows that move with one uniform velocity (the flow field's alone, the same at
/// each of them), kept in a frame that moves with it: node `k` of them is at `offset +
/// local[k]`, and `local` does not change while they drift. A source tree built on `local`
/// then serves every step a group of rings stays in the frame, where one on the nodes
/// themselves would be built again each step (`crate::Uvlm`'s tree code).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct DriftFrame {
    /// Where the frame's origin is \[m\].
    pub(crate) offset: [f64; 3],
    /// First node row in the frame.
    pub(crate) from: usize,
    /// Node coordinates in the frame \[m\], node rows `from..=rows` row-major.
    pub(crate) local: Vec<[f64; 3]>,
}

impl Wake {
    /// Empty wake whose first node row is `te` (the `ns + 1` trailing ring nodes \[m\]).
    pub(crate) fn new(te: &[[f64; 3]]) -> Self {
        Self {
            ns: te.len() - 1,
            rows: 0,
            nodes: te.to_vec(),
            gamma: Vec::new(),
            shed: 0,
            frame: None,
        }
    }
    /// Number of ring rows.
    pub fn rows(&self) -> usize {
        self.rows
    }
    /// Rings along the span.
    pub fn spanwise_rings(&self) -> usize {
        self.ns
    }
    /// Node coordinates \[m\], `(rows + 1) x (ns + 1)` row-major, row 0 at the trailing edge.
    pub fn nodes(&self) -> &[[f64; 3]] {
        &self.nodes
    }
    /// Ring circulations \[m²/s\], `rows x ns` row-major, row 0 the newest.
    pub fn gamma(&self) -> &[f64] {
        &self.gamma
    }
    /// Node `(i, j)` \[m\].
    pub fn node(&self, i: usize, j: usize) -> [f64; 3] {
        self.nodes[i * (self.ns + 1) + j]
    }
    /// Ring circulation `(i, j)` \[m²/s\].
    pub fn ring_gamma(&self, i: usize, j: usize) -> f64 {
        self.gamma[i * self.ns + j]
    }
    /// The ring rows shed since the start.
    pub(crate) fn shed_count(&self) -> u64 {
        self.shed
    }
    /// The frame of the node rows drifting with a uniform velocity, if any.
    pub(crate) fn frame(&self) -> Option<&DriftFrame> {
        self.frame.as_deref()
    }
    /// Moves every node with its velocity \[m/s\] over `dt` \[s\] (explicit Euler, as the
    /// paper's wake convection, §III.C): the free wake passes the local fluid velocity, the
    /// prescribed wake the flow field's alone. `drift`: the node rows from `from` on all move
    /// with the one velocity `v`; they then move as the frame of [`DriftFrame`], rows joining
    /// it entering at their present place (within a rounding).
    pub(crate) fn convect(
        &mut self,
        velocities: &[[f64; 3]],
        dt: f64,
        drift: Option<(usize, [f64; 3])>,
    ) {
        let step = |x: &mut [f64; 3], v: &[f64; 3]| {
            for k in 0..3 {
                x[k] += v[k] * dt;
            }
        };
        let Some((from, v)) = drift.filter(|&(from, _)| from <= self.rows) else {
            self.frame = None;
            self.nodes
                .iter_mut()
                .zip(velocities)
                .for_each(|(x, v)| step(x, v));
            return;
        };
        let width = self.ns + 1;
        let n0 = from * width;
        let frame = self.frame.get_or_insert_with(|| {
            Box::new(DriftFrame {
                offset: [0.0; 3],
                from: self.rows + 1,
                local: Vec::new(),
            })
        });
        if frame.from < from {
            frame.local.drain(..(from - frame.from) * width);
        } else if frame.from > from {
            let o = frame.offset;
            let entering = self.nodes[n0..frame.from * width]
                .iter()
                .map(|p| [p[0] - o[0], p[1] - o[1], p[2] - o[2]]);
            frame.local.splice(0..0, entering);
        }
        frame.from = from;
        step(&mut frame.offset, &v);
        let o = frame.offset;
        for (x, q) in self.nodes[n0..].iter_mut().zip(&frame.local) {
            *x = [q[0] + o[0], q[1] + o[1], q[2] + o[2]];
        }
        self.nodes[..n0]
            .iter_mut()
            .zip(velocities)
            .for_each(|(x, v)| step(x, v));
    }
    /// Whether the node and circulation counts agree with `rows` and `ns` (a wake read back
    /// from a file).
    pub(crate) fn is_consistent(&self, ns: usize) -> bool {
        let width = ns + 1;
        self.ns == ns
            && self.nodes.len() == (self.rows + 1) * width
            && self.gamma.len() == self.rows * ns
            && self.frame.as_ref().is_none_or(|f| {
                (1..=self.rows + 1).contains(&f.from)
                    && f.local.len() == (self.rows + 1 - f.from) * width
            })
    }
    /// Glues node row 0 to the trailing-edge ring nodes.
    pub(crate) fn attach(&mut self, te: &[[f64; 3]]) {
        self.nodes[..=self.ns].copy_from_slice(te);
    }
    /// Sheds a new ring row of circulation `g_te` between `te` (new node row 0) and the current
    /// (already convected) row 0, then drops rows beyond `max_rows`.
    pub(crate) fn shed(&mut self, te: &[[f64; 3]], g_te: &[f64], max_rows: usize) {
        self.nodes.splice(0..0, te.iter().copied());
        self.gamma.splice(0..0, g_te.iter().copied());
        self.rows += 1;
        self.shed += 1;
        if let Some(f) = &mut self.frame {
            f.from += 1;
        }
        if self.rows > max_rows {
            self.rows = max_rows;
            self.nodes.truncate((max_rows + 1) * (self.ns + 1));
            self.gamma.truncate(max_rows * self.ns);
            if let Some(f) = &mut self.frame {
                f.local
                    .truncate((max_rows + 1).saturating_sub(f.from) * (self.ns + 1));
            }
            if self.frame.as_ref().is_some_and(|f| f.local.is_empty()) {
                self.frame = None;
            }
        }
    }
    /// Replaces the wake by one row of rings from `te` to `far` with circulations `g` (steady
    /// wake aligned with the flow).
    pub(crate) fn set_single_row(&mut self, te: &[[f64; 3]], far: &[[f64; 3]], g: &[f64]) {
        self.nodes.clear();
        self.nodes.extend_from_slice(te);
        self.nodes.extend_from_slice(far);
        self.gamma = g.to_vec();
        self.rows = 1;
        self.frame = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The drifting frame through its transitions: formed, rows joining it, the free rows
    /// growing past part of it, ended by a non-uniform step, formed again, cut by `max_rows`.
    /// At every step the frame's nodes are `local + offset` to the bit, the counts agree, and
    /// every node is where plain Euler steps put it, to rounding.
    #[test]
    fn the_drifting_frame_is_euler_to_rounding_through_its_transitions() {
        let te: Vec<[f64; 3]> = (0..4).map(|j| [1.0, 0.5 * j as f64, 0.1]).collect();
        let (mut framed, mut plain) = (Wake::new(&te), Wake::new(&te));
        let u = [10.0, 0.0, 0.9];
        let dt = 0.03;
        // (node row the flow's own velocity starts at, whether it is uniform there)
        let schedule = [
            (2, true),
            (2, true),
            (3, true),
            (1, true),
            (2, false),
            (2, true),
        ];
        for (n, &(from, uniform)) in schedule.iter().cycle().take(40).enumerate() {
            let vel: Vec<[f64; 3]> = framed
                .nodes()
                .iter()
                .enumerate()
                .map(|(k, p)| {
                    let own = k >= from * 4 && uniform;
                    let w = if own { 0.0 } else { 0.3 * (p[0] + p[1]).sin() };
                    [u[0], u[1] + w, u[2] - w]
                })
                .collect();
            let drift = (uniform && from <= framed.rows()).then_some((from, u));
            framed.convect(&vel, dt, drift);
            plain.convect(&vel, dt, None);
            let g: Vec<f64> = (0..3).map(|j| 1.0 + (n + j) as f64).collect();
            framed.shed(&te, &g, 25);
            plain.shed(&te, &g, 25);
            assert!(framed.is_consistent(3), "step {n}");
            if let Some(f) = framed.frame() {
                for (p, q) in framed.nodes()[f.from * 4..].iter().zip(&f.local) {
                    let at = [q[0] + f.offset[0], q[1] + f.offset[1], q[2] + f.offset[2]];
                    assert_eq!(*p, at, "step {n}");
                }
            }
            assert_eq!(framed.frame().is_some(), drift.is_some(), "step {n}");
            let off = framed
                .nodes()
                .iter()
                .zip(plain.nodes())
                .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
                .fold(0.0, f64::max);
            assert!(off < 1e-12, "step {n}: {off:e} m from plain Euler");
        }
        assert_eq!((framed.rows(), framed.shed_count()), (25, 40));
    }
}
