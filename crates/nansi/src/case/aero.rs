//! `[aero]`, `[flow]`, `[gust]`, `[wake]`, `[stall]` and `[motion]`: the lifting surface and
//! the air it flies in (paper §III–IV, §VI).

use nansi_uvlm::{CoreModel, Spacing, WakeModel};
use serde::{Deserialize, Serialize};

/// `[aero]`: the lifting surface. A trapezoidal wing from span, chords, sweep, dihedral and
/// twist, or explicit `stations`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AeroSpec {
    /// Tip-to-tip span [m] (the whole wing, also with `symmetry`).
    pub span_m: Option<f64>,
    /// Root chord [m].
    pub chord_m: Option<f64>,
    /// Tip chord [m]; default: the root chord.
    pub tip_chord_m: Option<f64>,
    /// Leading-edge sweep [deg].
    #[serde(default)]
    pub sweep_deg: f64,
    /// Dihedral [deg].
    #[serde(default)]
    pub dihedral_deg: f64,
    /// Root twist (incidence) [deg], nose up, about the leading edge.
    #[serde(default)]
    pub twist_root_deg: f64,
    /// Tip twist [deg].
    #[serde(default)]
    pub twist_tip_deg: f64,
    /// Explicit stations of the right half (or whole wing without symmetry), by increasing y.
    pub stations: Option<Vec<StationSpec>>,
    /// Panels along the chord.
    pub chordwise_panels: usize,
    /// Panels along the modelled span (the half with `symmetry`); rigid wings only (on a beam
    /// the stations follow the beam nodes, see `panels_per_element`).
    pub spanwise_panels: Option<usize>,
    /// On a beam: position of the beam reference axis as a fraction of the chord from the
    /// leading edge (0.25 for the HALE wing, 0.33 for Goland).
    pub reference_axis_chord_fraction: Option<f64>,
    /// On a beam: spanwise panels per beam element (default 1: stations at the beam nodes).
    pub panels_per_element: Option<usize>,
    /// On a beam: arc length [m] from the root covered by the lifting surface (default: all).
    pub aero_length_m: Option<f64>,
    /// On a beam: incidence [deg] of the wing on the beam (a rigid pitch), default 0.
    #[serde(default)]
    pub incidence_deg: f64,
    /// On a beam: `"normal"` (default: chords normal to the beam axis) or `"streamwise"`
    /// (chords along x, as a swept wing with `symmetry` needs). A rigid wing's chords are
    /// always streamwise.
    pub chord_direction: Option<nansi_aeroelastic::ChordDirection>,
    /// `"uniform"`, `"cosine"` or `"cosine-outer"`.
    #[serde(default)]
    pub chordwise_spacing: Spacing,
    /// `"uniform"`, `"cosine"` or `"cosine-outer"` (clustered at the +y tip: for half wings with
    /// `symmetry`; refused on a whole wing).
    #[serde(default)]
    pub spanwise_spacing: Spacing,
    /// `"flat"` or a NACA 4-digit designation such as `"NACA2412"` (camber line only).
    #[serde(default = "flat")]
    pub camber: String,
    /// Model the right half and its mirror image about y = 0 (paper §V.B).
    #[serde(default)]
    pub symmetry: bool,
    /// Reference area [m²] of the coefficients; default: the planform area (both halves with
    /// `symmetry`) of the wing picked by `cl_reference`.
    pub reference_area_m2: Option<f64>,
    /// Which planform is the reference area when `reference_area_m2` is not given:
    /// `"undeformed"` (default) or `"deformed"`.
    #[serde(default)]
    pub cl_reference: ClReference,
    /// Reference chord [m]; default: the root chord.
    pub reference_chord_m: Option<f64>,
    /// Moment reference point [m]; default: the root quarter chord.
    pub moment_point_m: Option<[f64; 3]>,
}

/// The planform that the coefficients (CL, CDi, CM) are referred to when `aero.reference_area_m2`
/// is not given. The area is the lattice's projection on the x-y plane. A rigid wing does not
/// deform, so for it both are the same.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ClReference {
    /// The undeformed wing's planform: one fixed area for every state and time step, so CL is
    /// proportional to the lift (the usual convention of aeroelastic codes).
    #[default]
    Undeformed,
    /// The deformed wing's projected planform at each state: it shrinks as the wing bends up,
    /// so CL grows faster than the lift.
    Deformed,
}

/// One explicit station.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StationSpec {
    /// Leading-edge point [m].
    pub leading_edge_m: [f64; 3],
    /// Chord [m].
    pub chord_m: f64,
    /// Twist [deg].
    #[serde(default)]
    pub twist_deg: f64,
}

fn flat() -> String {
    "flat".into()
}

/// `[flow]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FlowSpec {
    /// Flight speed [m/s].
    pub speed_m_s: f64,
    /// Angle of attack [deg].
    #[serde(default)]
    pub alpha_deg: f64,
    /// Air density [kg/m³]; default 1.225 (ISA sea level).
    #[serde(default = "rho")]
    pub density_kg_m3: f64,
    /// Coupled cases: level flight, the freestream horizontal and the wing pitched up by α, so
    /// gravity is perpendicular to the freestream (|g| (sin α, 0, −cos α) in the wing frame).
    /// Default false: gravity along −z of the wing frame (a wing at α in a wind tunnel).
    #[serde(default)]
    pub level_flight: bool,
}

fn rho() -> f64 {
    1.225
}

/// `[gust]`: a vertical gust traveling with the flow (Eqs. 11–12).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GustSpec {
    /// `"one-minus-cosine"`, `"sharp-edged"` or `"tabulated"`.
    pub profile: GustShape,
    /// Gust velocity V_G [m/s] (or `amplitude_ratio`).
    pub amplitude_m_s: Option<f64>,
    /// V_G / V.
    pub amplitude_ratio: Option<f64>,
    /// Gust length L_G [m] (one-minus-cosine; or `length_chords`).
    pub length_m: Option<f64>,
    /// Gust length in reference chords.
    pub length_chords: Option<f64>,
    /// Where the gust front is at t = 0 [m] (x coordinate); the front reaches x at t = (x − x0)/V.
    #[serde(default)]
    pub x0_m: f64,
    /// CSV file (two columns: abscissa, gust velocity [m/s]) for `"tabulated"`, relative to the case.
    pub file: Option<String>,
    /// `"time"` [s] or `"distance"` [m] for the first column of `file`.
    pub abscissa: Option<nansi_uvlm::Abscissa>,
}

/// The shape of a discrete gust (paper Eqs. 11–12).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GustShape {
    /// `V_G/2 (1 − cos 2π x/L_G)` over one gust length.
    OneMinusCosine,
    /// A step of `V_G` behind the front.
    SharpEdged,
    /// Velocity from a CSV file (`file`, `abscissa`).
    Tabulated,
}

/// `[wake]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WakeSpec {
    /// `"free"` (roll-up, the paper's) or `"prescribed"` (convected with the freestream).
    #[serde(default)]
    pub model: WakeModel,
    /// Rows of wake rings kept (truncation).
    #[serde(default = "rows")]
    pub max_rows: usize,
    /// Rows of a free wake, from the trailing edge, that roll up; the rows behind move with
    /// the freestream and gusts alone (still inducing velocity). Default: every row.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_rows: Option<usize>,
    /// `"mook-cutoff"`, `"lamb-oseen"` or `"vatistas2"`.
    #[serde(default)]
    pub core: CoreModel,
    /// Core radius as a fraction of the shortest panel edge.
    #[serde(default = "core_fraction")]
    pub core_radius_panel_fraction: f64,
    /// `"auto"` (default: the tree code once the wake rows behind the first have 8000 segments), `"direct"` (direct
    /// summation) or `"tree"` (Barnes–Hut tree code) for the wake's induced velocities.
    #[serde(default)]
    pub induction: nansi_uvlm::Induction,
    /// Relative RMS error the tree code may make in the induced velocities at control and
    /// load points. Default 1e-7.
    #[serde(default = "induction_tolerance")]
    pub induction_tolerance: f64,
    /// Relative RMS error the tree code may make in the induced velocities that move the free
    /// wake's nodes. Default 1e-5.
    #[serde(default = "induction_advance_tolerance")]
    pub induction_advance_tolerance: f64,
    /// A whole wing that is its own mirror image about y = 0 (symmetric flow, no
    /// `aero.symmetry`) evaluates induced velocities on one half and mirrors them. Default
    /// true; false lets round-off seed asymmetric wake instabilities.
    #[serde(default = "super::controls::yes")]
    pub mirror_evaluation: bool,
}

fn induction_tolerance() -> f64 {
    nansi_uvlm::InductionParams::default().tolerance
}

fn induction_advance_tolerance() -> f64 {
    nansi_uvlm::InductionParams::default().advance_tolerance
}

impl Default for WakeSpec {
    fn default() -> Self {
        Self {
            model: WakeModel::Free,
            max_rows: rows(),
            free_rows: None,
            core: CoreModel::default(),
            core_radius_panel_fraction: core_fraction(),
            induction: Default::default(),
            induction_tolerance: induction_tolerance(),
            induction_advance_tolerance: induction_advance_tolerance(),
            mirror_evaluation: true,
        }
    }
}

fn rows() -> usize {
    200
}
fn core_fraction() -> f64 {
    0.01
}

/// `[stall]`: the equivalent-strip stall correction from 2-D section data (paper §VI).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StallSpec {
    /// A shipped polar (`"naca0012-sheldahl"`: Sheldahl & Klimas 1981, 11 Reynolds numbers,
    /// 0–180°; `"naca0012-ladson"`: Ladson 1988, Re 6e6, −4 to 19°) or a CSV file relative to
    /// the case (`alpha_deg,cl[,cd,cm]` or `alpha_deg,cl_Re<N>,cd_Re<N>,...`).
    pub polar: String,
    /// Reynolds number at which to interpolate a multi-Re table; default V c / ν with
    /// ν = 1.46e-5 m²/s (air at sea level) and c the reference chord.
    pub reynolds: Option<f64>,
    /// Extend a table that starts at 0° to negative angles by symmetry (symmetric sections).
    #[serde(default)]
    pub symmetric: bool,
    /// Angle range [deg] of the least-squares linear part (c_lα, α₀) used by Eq. 17.
    #[serde(default = "linear_range")]
    pub linear_range_deg: [f64; 2],
    /// `"sine"` (default) or `"linear"` (Eq. 17 as printed).
    #[serde(default)]
    pub effective_angle: nansi_uvlm::EffectiveAngle,
    /// `"loads"` (the paper's, default) or `"circulation"` (the shed wake carries the stall).
    #[serde(default)]
    pub mode: nansi_uvlm::StallMode,
    /// Add the polar's profile drag.
    #[serde(default)]
    pub profile_drag: bool,
    /// Add the polar's quarter-chord moment (for polars with measured c_m).
    #[serde(default)]
    pub profile_moment: bool,
}

fn linear_range() -> [f64; 2] {
    [-6.0, 6.0]
}

/// `[motion]`: harmonic plunge and pitch of the rigid wing.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// Plunge amplitude [m] (positive up).
    #[serde(default)]
    pub plunge_amplitude_m: f64,
    /// Pitch amplitude [deg] (nose up).
    #[serde(default)]
    pub pitch_amplitude_deg: f64,
    /// Frequency [Hz] (or `reduced_frequency`).
    pub frequency_hz: Option<f64>,
    /// Reduced frequency k = ω c / (2 V), c the reference chord.
    pub reduced_frequency: Option<f64>,
    /// Phase of the pitch relative to the plunge [deg].
    #[serde(default)]
    pub pitch_phase_deg: f64,
    /// A point on the pitch axis (parallel to y) [m]; default: the root quarter chord.
    pub pitch_axis_m: Option<[f64; 3]>,
}

impl AeroSpec {
    /// The reference chord [m].
    pub fn reference_chord(&self) -> f64 {
        self.reference_chord_m
            .or(self.chord_m)
            .or_else(|| {
                self.stations
                    .as_ref()
                    .and_then(|s| s.first().map(|s| s.chord_m))
            })
            .unwrap_or(f64::NAN)
    }
}
