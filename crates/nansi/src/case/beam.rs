//! `[beam]`: the structure (paper §II), its sections, segments, point masses and loads.

use serde::{Deserialize, Serialize};

fn standard_gravity() -> f64 {
    super::STANDARD_GRAVITY
}

/// `[beam]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BeamSpec {
    /// Clamped root position [m]. Default the origin.
    #[serde(default)]
    pub root_m: [f64; 3],
    /// Gravity along −z (of the wing frame; see `flow.level_flight`). Default off.
    #[serde(default)]
    pub gravity: bool,
    /// Magnitude of gravity [m/s²] when `gravity` is on. Default 9.80665 (standard gravity).
    #[serde(default = "standard_gravity")]
    pub g_m_s2: f64,
    /// Cross-sections, referred to by name from the segments.
    pub sections: Vec<SectionSpec>,
    /// Reference-line segments, root to tip.
    pub segments: Vec<SegmentSpec>,
    /// Point masses.
    #[serde(default)]
    pub point_masses: Vec<PointMassSpec>,
    /// Point loads.
    #[serde(default)]
    pub point_loads: Vec<PointLoadSpec>,
    /// Distributed loads.
    #[serde(default)]
    pub distributed_loads: Vec<DistributedLoadSpec>,
}

/// `[[beam.sections]]`: the diagonal stiffnesses or a full `flexibility`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SectionSpec {
    /// Name that segments refer to.
    pub name: String,
    /// Axial stiffness EA [N]; omitted: inextensible.
    pub ea_n: Option<f64>,
    /// Shear stiffness along b2 [N]; omitted: shear rigid.
    pub ga2_n: Option<f64>,
    /// Shear stiffness along b3 [N]; omitted: shear rigid.
    pub ga3_n: Option<f64>,
    /// Torsional stiffness GJ [N m²].
    pub gj_n_m2: Option<f64>,
    /// Flatwise bending stiffness (about b2) [N m²].
    pub ei2_n_m2: Option<f64>,
    /// Chordwise bending stiffness (about b3) [N m²].
    pub ei3_n_m2: Option<f64>,
    /// Full 6×6 flexibility (R S; Sᵀ T of paper Eq. 2) instead of the stiffnesses, SI units.
    pub flexibility: Option<[[f64; 6]; 6]>,
    /// Mass per length [kg/m], > 0.
    pub mu_kg_m: f64,
    /// Mass-centre offset (x2 forward, x3 up) from the reference line [m]. Default 0.
    #[serde(default)]
    pub mass_offset_m: [f64; 2],
    /// Mass moment of inertia per length about the mass centre (torsion, about b2, about b3)
    /// [kg m]. Default 0.
    #[serde(default)]
    pub inertia_kg_m: [f64; 3],
}

/// `[[beam.segments]]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// Arc length [m], > 0.
    pub length_m: f64,
    /// Number of elements, ≥ 1.
    pub elements: usize,
    /// Section name.
    pub section: String,
    /// Sweep angle [deg] (tip downstream positive); with `dihedral_deg` sets the direction.
    pub sweep_deg: Option<f64>,
    /// Dihedral angle [deg] (tip up positive).
    pub dihedral_deg: Option<f64>,
    /// Direction vector (global) instead of the angles.
    pub direction: Option<[f64; 3]>,
    /// Initial twist rate and curvatures k1, k2, k3 [1/m] (paper Eq. 1). Default 0.
    #[serde(default)]
    pub curvature_1_m: [f64; 3],
    /// Spacing of the elements along the segment, and of the lattice strips that ride on them:
    /// "uniform" (default), "cosine" (clustered at both ends) or "cosine-outer" (clustered at
    /// the outer end, for a wing tip). On a graded segment the control points sit at the
    /// spacing's mid-angles ([`nansi_uvlm::Spacing::control_fraction`]).
    #[serde(default)]
    pub spacing: nansi_uvlm::Spacing,
}

/// A named place on the beam, for `at = "..."`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BeamEnd {
    /// The root node (arc length 0).
    Root,
    /// The last node.
    Tip,
}

/// `[[beam.point_masses]]`, placed at `s_m` (arc length from the root, on a node) or `at`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PointMassSpec {
    /// Arc length from the root [m].
    pub s_m: Option<f64>,
    /// `"tip"` or `"root"` instead of `s_m`.
    pub at: Option<BeamEnd>,
    /// Mass [kg], ≥ 0.
    pub mass_kg: f64,
    /// Offset of its mass centre (global, undeformed) [m]. Default 0.
    #[serde(default)]
    pub offset_m: [f64; 3],
    /// Principal inertia about its mass centre along global x, y, z [kg m²]. Default 0.
    #[serde(default)]
    pub inertia_kg_m2: [f64; 3],
}

/// `[[beam.point_loads]]`, placed like a point mass.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PointLoadSpec {
    /// Arc length from the root [m].
    pub s_m: Option<f64>,
    /// `"tip"` or `"root"` instead of `s_m`.
    pub at: Option<BeamEnd>,
    /// Force [N] (global; undeformed frame when follower). Default 0.
    #[serde(default)]
    pub force_n: [f64; 3],
    /// Moment [N m]. Default 0.
    #[serde(default)]
    pub moment_n_m: [f64; 3],
    /// Turns with the cross-section. Default false (dead load).
    #[serde(default)]
    pub follower: bool,
    /// Time history `[[t_s, factor], ...]` for dynamics (linear between points, held outside).
    #[serde(default)]
    pub history: Vec<[f64; 2]>,
}

/// `[[beam.distributed_loads]]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DistributedLoadSpec {
    /// Segment index (0 = root segment).
    pub segment: usize,
    /// Force per length [N/m]. Default 0.
    #[serde(default)]
    pub force_n_m: [f64; 3],
    /// Moment per length [N m/m]. Default 0.
    #[serde(default)]
    pub moment_n: [f64; 3],
    /// Turns with the cross-section. Default false.
    #[serde(default)]
    pub follower: bool,
    /// Time history for dynamics, as for point loads.
    #[serde(default)]
    pub history: Vec<[f64; 2]>,
}
