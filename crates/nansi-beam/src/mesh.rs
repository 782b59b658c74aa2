//! Reference line: segments from root to tip, discretised into elements with exact
//! constant-curvature (helix) geometry, and exact kinks where a segment starts with a new frame.

use crate::error::{check_finite, BeamError};
use crate::rotation::{chord_operator, exp_map, frame_from_direction};
use nalgebra::{Matrix3, Vector3};

/// How a segment's starting cross-section frame is set.
#[derive(Clone, Debug, PartialEq)]
pub enum SegmentStart {
    /// Continue smoothly from the previous segment's end frame (the root frame for the first
    /// segment is then b1 = +y, b3 = +z).
    Continue,
    /// A new tangent direction (global, need not be unit): a kink when it differs from the
    /// previous end tangent. b3 is taken as close to +z as possible.
    Direction(Vector3<f64>),
    /// A full start frame (columns b1, b2, b3, global components; orthonormal).
    Frame(Matrix3<f64>),
}

/// One segment of the reference line.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    /// Arc length [m].
    pub length: f64,
    /// Start frame.
    pub start: SegmentStart,
    /// Number of elements (≥ 1).
    pub elements: usize,
    /// Initial twist and curvature `k = (k1, k2, k3)` [1/m] in the b-frame (paper Eq. 1):
    /// k1 twist rate, k2 and k3 bending curvatures. Constant over the segment.
    pub k: Vector3<f64>,
    /// Index of the cross-section of this segment in [`crate::BeamModel::sections`].
    pub section: usize,
    /// Element ends as fractions of the segment's arc length: `elements + 1` strictly
    /// increasing values from 0 to 1. `None`: equal elements.
    pub edges: Option<Vec<f64>>,
}

impl Segment {
    /// A straight segment along `direction`.
    pub fn straight(length: f64, direction: Vector3<f64>, elements: usize, section: usize) -> Self {
        Self {
            length,
            start: SegmentStart::Direction(direction),
            elements,
            k: Vector3::zeros(),
            section,
            edges: None,
        }
    }

    /// Arc length [m] of element `e` of the segment.
    fn element_length(&self, e: usize) -> f64 {
        match &self.edges {
            None => self.length / self.elements as f64,
            Some(f) => self.length * (f[e + 1] - f[e]),
        }
    }
}

/// Sweep Λ (positive: tip downstream, +x) and dihedral Γ (positive: tip up), both in rad,
/// to the tangent of a right-wing segment: (cos Γ sin Λ, cos Γ cos Λ, sin Γ).
pub fn direction_from_angles(sweep: f64, dihedral: f64) -> Vector3<f64> {
    Vector3::new(
        dihedral.cos() * sweep.sin(),
        dihedral.cos() * sweep.cos(),
        dihedral.sin(),
    )
}

/// One finite element between nodes `e` and `e + 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    /// Undeformed length [m].
    pub length: f64,
    /// Undeformed frame at the inboard end (columns b1, b2, b3).
    pub frame_a: Matrix3<f64>,
    /// Undeformed frame at the outboard end.
    pub frame_b: Matrix3<f64>,
    /// Undeformed frame at mid-element.
    pub frame_mid: Matrix3<f64>,
    /// Initial curvature [1/m], element frame.
    pub k: Vector3<f64>,
    /// Section index.
    pub section: usize,
    /// Segment index.
    pub segment: usize,
    /// Arc-length coordinate of mid-element from the root [m].
    pub s_mid: f64,
}

/// The discretised reference line: `N + 1` nodes (node 0 is the clamped root) and `N` elements.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Root position [m] (global).
    pub root: Vector3<f64>,
    /// Undeformed node positions [m] (global), root first.
    pub nodes: Vec<Vector3<f64>>,
    /// Arc-length coordinate of each node [m].
    pub s_nodes: Vec<f64>,
    /// Elements, root to tip.
    pub elements: Vec<Element>,
    /// Index of the first node of each segment (the kink nodes and the root).
    pub segment_start_nodes: Vec<usize>,
}

impl Mesh {
    /// Discretises the segments, starting at `root` [m].
    pub fn new(
        root: Vector3<f64>,
        segments: &[Segment],
        n_sections: usize,
    ) -> Result<Self, BeamError> {
        if segments.is_empty() {
            return Err(BeamError::invalid(
                "segments",
                "at least one segment is required".into(),
            ));
        }
        for v in root.iter() {
            check_finite("root_m", *v)?;
        }
        let mut nodes = vec![root];
        let mut s_nodes = vec![0.0];
        let mut elements = Vec::new();
        let mut starts = Vec::new();
        let mut frame = frame_from_direction(&Vector3::y());
        let mut pos = root;
        let mut s = 0.0;
        for (j, seg) in segments.iter().enumerate() {
            let field = |f: &str| format!("segments[{j}].{f}");
            check_finite(&field("length_m"), seg.length)?;
            if seg.length <= 0.0 {
                return Err(BeamError::invalid(
                    &field("length_m"),
                    format!("must be > 0, got {}", seg.length),
                ));
            }
            if seg.elements == 0 {
                return Err(BeamError::invalid(
                    &field("elements"),
                    "must be ≥ 1, got 0".into(),
                ));
            }
            if seg.section >= n_sections {
                return Err(BeamError::invalid(
                    &field("section"),
                    format!("no section {}", seg.section),
                ));
            }
            for v in seg.k.iter() {
                check_finite(&field("k"), *v)?;
            }
            if let Some(f) = &seg.edges {
                let ok = f.len() == seg.elements + 1
                    && f[0] == 0.0
                    && f[seg.elements] == 1.0
                    && f.windows(2).all(|w| w[1] > w[0]);
                if !ok {
                    return Err(BeamError::invalid(
                        &field("edges"),
                        format!(
                            "must be {} strictly increasing fractions from 0 to 1",
                            seg.elements + 1
                        ),
                    ));
                }
            }
            match &seg.start {
                SegmentStart::Continue => {}
                SegmentStart::Direction(d) => {
                    if d.iter().any(|v| !v.is_finite()) || d.norm() < 1e-12 {
                        return Err(BeamError::invalid(
                            &field("direction"),
                            "must be a finite non-zero vector".into(),
                        ));
                    }
                    frame = frame_from_direction(d);
                }
                SegmentStart::Frame(f) => {
                    if f.iter().any(|v| !v.is_finite())
                        || (f.transpose() * f - Matrix3::identity()).abs().max() > 1e-9
                        || f.determinant() < 0.0
                    {
                        return Err(BeamError::invalid(
                            &field("frame"),
                            "must be a proper orthonormal matrix".into(),
                        ));
                    }
                    frame = *f;
                }
            }
            starts.push(nodes.len() - 1);
            for e in 0..seg.elements {
                let dl = seg.element_length(e);
                let half = exp_map(&(seg.k * (0.5 * dl)));
                let chord = chord_operator(&seg.k, dl) * Vector3::x();
                let frame_mid = frame * half;
                let frame_b = frame_mid * half;
                pos += frame_mid * chord;
                elements.push(Element {
                    length: dl,
                    frame_a: frame,
                    frame_b,
                    frame_mid,
                    k: seg.k,
                    section: seg.section,
                    segment: j,
                    s_mid: s + 0.5 * dl,
                });
                s += dl;
                frame = frame_b;
                nodes.push(pos);
                s_nodes.push(s);
            }
        }
        Ok(Self {
            root,
            nodes,
            s_nodes,
            elements,
            segment_start_nodes: starts,
        })
    }

    /// Number of elements `N`.
    pub fn n_elements(&self) -> usize {
        self.elements.len()
    }

    /// Total arc length [m].
    pub fn length(&self) -> f64 {
        *self.s_nodes.last().unwrap_or(&0.0)
    }

    /// The node nearest to arc length `s` [m] and its distance from it [m].
    pub fn nearest_node(&self, s: f64) -> (usize, f64) {
        let mut best = (0, f64::INFINITY);
        for (i, si) in self.s_nodes.iter().enumerate() {
            let d = (si - s).abs();
            if d < best.1 {
                best = (i, d);
            }
        }
        best
    }

    /// Undeformed cross-section frame at node `i`: the frame of the element inboard of it, or
    /// of element 0 at the root. At a kink the outboard element's frame differs.
    pub fn node_frame(&self, i: usize) -> Matrix3<f64> {
        if i == 0 {
            self.elements[0].frame_a
        } else {
            self.elements[i - 1].frame_b
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn curved_segment_nodes_lie_on_the_arc() {
        // 45° arc of radius 100 in the x-y plane, centre at (0, 100, 0).
        let r = 100.0;
        let seg = Segment {
            length: r * std::f64::consts::FRAC_PI_4,
            start: SegmentStart::Direction(Vector3::x()),
            elements: 8,
            k: Vector3::new(0.0, 0.0, 1.0 / r),
            section: 0,
            edges: None,
        };
        let mesh = Mesh::new(Vector3::zeros(), &[seg], 1).unwrap();
        for p in &mesh.nodes {
            assert_relative_eq!((p - Vector3::new(0.0, r, 0.0)).norm(), r, epsilon = 1e-10);
        }
        let tip = mesh.nodes.last().unwrap();
        assert_relative_eq!(tip.x, r / 2f64.sqrt(), epsilon = 1e-10);
        assert_relative_eq!(tip.y, r - r / 2f64.sqrt(), epsilon = 1e-10);
    }

    #[test]
    fn graded_segment_puts_the_nodes_at_its_edges() {
        let mut seg = Segment::straight(2.0, Vector3::y(), 4, 0);
        seg.edges = Some(vec![0.0, 0.1, 0.5, 0.8, 1.0]);
        let mesh = Mesh::new(Vector3::zeros(), &[seg.clone()], 1).unwrap();
        for (s, f) in mesh.s_nodes.iter().zip([0.0, 0.1, 0.5, 0.8, 1.0]) {
            assert_relative_eq!(*s, 2.0 * f, epsilon = 1e-14);
        }
        assert_relative_eq!(mesh.nodes[2].y, 1.0, epsilon = 1e-14);
        seg.edges = Some(vec![0.0, 0.5, 0.4, 0.8, 1.0]);
        let e = Mesh::new(Vector3::zeros(), &[seg], 1).unwrap_err();
        assert!(e.to_string().contains("segments[0].edges"), "{e}");
    }

    #[test]
    fn kink_turns_the_frame_exactly() {
        let segs = [
            Segment::straight(2.0, Vector3::y(), 2, 0),
            Segment::straight(1.0, direction_from_angles(0.0, 10f64.to_radians()), 3, 0),
        ];
        let mesh = Mesh::new(Vector3::zeros(), &segs, 1).unwrap();
        assert_eq!(mesh.segment_start_nodes, vec![0, 2]);
        let e = &mesh.elements[2];
        assert_relative_eq!(
            e.frame_a.column(0).into_owned(),
            direction_from_angles(0.0, 10f64.to_radians()),
            epsilon = 1e-14
        );
        assert_relative_eq!(mesh.nodes[5].z, 10f64.to_radians().sin(), epsilon = 1e-14);
    }
}
