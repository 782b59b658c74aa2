//! The accepted range of every number in a case file, in one table.
//!
//! A value outside its range is an error naming its key before any model is built: NaN, ±inf,
//! 1e300 or 5e-324 in a length would otherwise reach the solvers and come back as a silent
//! wrong answer (a weight lost in round-off, zero Newton iterations) or an allocation the
//! machine cannot make. The bounds are physical (a wing is not 10 km long), generous, and
//! listed in docs/case-format.md; counts are further bounded by the memory they need
//! ([`super::memory`]).

use super::{invalid, Case, CaseError};

/// One row: the key (`[]` for any list index), the smallest and largest accepted value, and
/// whether zero is allowed when the smallest is positive (a quantity that may be absent).
pub struct Range {
    /// Key path with `[]` for list indices, e.g. `beam.sections[].ei2_n_m2`.
    pub key: &'static str,
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
}

const fn r(key: &'static str, min: f64, max: f64) -> Range {
    Range { key, min, max }
}

/// Lengths and positions [m].
const POS: f64 = 1e5;
/// Stiffness [N, N m²].
const STIFF: f64 = 1e15;
/// Forces [N] and moments [N m].
const LOAD: f64 = 1e12;

/// Every numeric key of the case format. Vector keys (`root_m = [x, y, z]`) check each entry.
pub const RANGES: &[Range] = &[
    r("beam.root_m", -POS, POS),
    // From a small asteroid's to beyond Jupiter's.
    r("beam.g_m_s2", 1e-3, 1e3),
    r("beam.sections[].ea_n", 1e-6, STIFF),
    r("beam.sections[].ga2_n", 1e-6, STIFF),
    r("beam.sections[].ga3_n", 1e-6, STIFF),
    r("beam.sections[].gj_n_m2", 1e-6, STIFF),
    r("beam.sections[].ei2_n_m2", 1e-6, STIFF),
    r("beam.sections[].ei3_n_m2", 1e-6, STIFF),
    r("beam.sections[].flexibility", -1e6, 1e6),
    r("beam.sections[].mu_kg_m", 1e-9, 1e7),
    r("beam.sections[].mass_offset_m", -1e3, 1e3),
    r("beam.sections[].inertia_kg_m", 0.0, 1e7),
    r("beam.segments[].length_m", 1e-6, 1e4),
    r("beam.segments[].elements", 1.0, 1e6),
    r("beam.segments[].sweep_deg", -180.0, 180.0),
    r("beam.segments[].dihedral_deg", -180.0, 180.0),
    r("beam.segments[].direction", -1e6, 1e6),
    r("beam.segments[].curvature_1_m", -1e4, 1e4),
    r("beam.point_masses[].s_m", 0.0, 1e4),
    r("beam.point_masses[].mass_kg", 0.0, 1e9),
    r("beam.point_masses[].offset_m", -1e4, 1e4),
    r("beam.point_masses[].inertia_kg_m2", 0.0, 1e12),
    r("beam.point_loads[].s_m", 0.0, 1e4),
    r("beam.point_loads[].force_n", -LOAD, LOAD),
    r("beam.point_loads[].moment_n_m", -LOAD, LOAD),
    r("beam.point_loads[].history", -1e9, 1e9),
    r("beam.distributed_loads[].segment", 0.0, 1e6),
    r("beam.distributed_loads[].force_n_m", -LOAD, LOAD),
    r("beam.distributed_loads[].moment_n", -LOAD, LOAD),
    r("beam.distributed_loads[].history", -1e9, 1e9),
    r("aero.span_m", 1e-3, 1e4),
    r("aero.chord_m", 1e-4, 1e3),
    r("aero.tip_chord_m", 1e-4, 1e3),
    r("aero.sweep_deg", -85.0, 85.0),
    r("aero.dihedral_deg", -85.0, 85.0),
    r("aero.twist_root_deg", -90.0, 90.0),
    r("aero.twist_tip_deg", -90.0, 90.0),
    r("aero.stations[].leading_edge_m", -POS, POS),
    r("aero.stations[].chord_m", 1e-4, 1e3),
    r("aero.stations[].twist_deg", -90.0, 90.0),
    r("aero.chordwise_panels", 1.0, 1000.0),
    r("aero.spanwise_panels", 1.0, 1e5),
    r("aero.reference_axis_chord_fraction", -1.0, 2.0),
    r("aero.panels_per_element", 1.0, 100.0),
    r("aero.aero_length_m", 1e-6, 1e4),
    r("aero.incidence_deg", -90.0, 90.0),
    r("aero.reference_area_m2", 1e-8, 1e8),
    r("aero.reference_chord_m", 1e-4, 1e3),
    r("aero.moment_point_m", -POS, POS),
    r("flow.speed_m_s", 1e-3, 1e4),
    r("flow.alpha_deg", -90.0, 90.0),
    r("flow.density_kg_m3", 1e-6, 2e3),
    r(
        "gust.amplitude_m_s",
        -nansi_uvlm::flow::MAX_GUST_M_S,
        nansi_uvlm::flow::MAX_GUST_M_S,
    ),
    r("gust.amplitude_ratio", -10.0, 10.0),
    r("gust.length_m", 1e-6, 1e7),
    r("gust.length_chords", 1e-6, 1e6),
    r("gust.x0_m", -1e7, 1e7),
    r("turbulence.seed", 0.0, 9.2e18),
    r("turbulence.altitude_m", 3.048, 24384.0),
    r("turbulence.sigma_m_s", 0.0, 100.0),
    r("turbulence.length_m", 1e-3, 1e5),
    r("turbulence.dx_m", 1e-6, 1e4),
    r("turbulence.field_length_m", 1e-3, 1e8),
    r("turbulence.spanwise_points", 1.0, 1025.0),
    r("wake.max_rows", 1.0, 1e6),
    r("wake.free_rows", 1.0, 1e6),
    r("wake.core_radius_panel_fraction", 0.0, 10.0),
    r("wake.induction_tolerance", 1e-15, 0.1),
    r("wake.induction_advance_tolerance", 1e-15, 0.1),
    r("stall.reynolds", 1.0, 1e10),
    r("stall.linear_range_deg", -90.0, 90.0),
    r("motion.plunge_amplitude_m", -1e3, 1e3),
    r("motion.pitch_amplitude_deg", -90.0, 90.0),
    r("motion.frequency_hz", 1e-9, 1e4),
    r("motion.reduced_frequency", 1e-9, 100.0),
    r("motion.pitch_phase_deg", -3600.0, 3600.0),
    r("motion.pitch_axis_m", -POS, POS),
    r("trim.alpha_min_deg", -90.0, 90.0),
    r("trim.alpha_max_deg", -90.0, 90.0),
    r("trim.extra_weight_n", 0.0, 1e9),
    r("trim.tolerance", 1e-15, 0.1),
    r("coupling.tolerance", 1e-15, 1.0),
    r("coupling.max_subiterations", 1.0, 1e4),
    r("coupling.relaxation", 1e-6, 1.0),
    r("coupling.runaway_lengths", 1e-6, 1e6),
    r("statics.load_steps", 1.0, 1e4),
    r("statics.tolerance", 1e-15, 1.0),
    r("modes.count", 1.0, 1e4),
    r("flutter.speeds_m_s", 1e-3, 1e4),
    r("flutter.modes", 1.0, 100.0),
    r("flutter.wake_chords", 1.0, 1e3),
    r("dynamics.dt_s", 1e-9, 1e4),
    r("dynamics.dt_chords", 1e-6, 1e3),
    r("dynamics.t_end_s", 1e-9, 1e7),
    r("dynamics.steps", 1.0, 1e8),
    r("dynamics.alpha", 0.5, 1.0),
    r("dynamics.save_every", 1.0, 1e9),
    r("output.stations_m", 0.0, 1e4),
];

/// The row of a key (indices written `[]`), if it is numeric.
pub fn range_of(key: &str) -> Option<&'static Range> {
    RANGES.iter().find(|r| r.key == key)
}

/// `a.b[3].c[0]` → `a.b[].c` (a trailing index is an entry of a vector value).
fn pattern(path: &str) -> String {
    let mut out = String::new();
    let mut chars = path.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '[' {
            for d in chars.by_ref() {
                if d == ']' {
                    break;
                }
            }
            out.push_str("[]");
        } else {
            out.push(c);
        }
    }
    out
}

fn format_value(v: f64) -> String {
    if v.is_finite() && (v.abs() >= 1e6 || (v != 0.0 && v.abs() < 1e-3)) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn check_number(path: &str, v: f64) -> Result<(), CaseError> {
    // A vector entry `root_m[1]` is checked against `root_m` but named with its index.
    let mut key = pattern(path);
    let mut row = range_of(&key);
    while row.is_none() && key.ends_with("[]") {
        key.truncate(key.len() - 2);
        row = range_of(&key);
    }
    match row {
        Some(row) => row.check(path, v),
        None => Ok(()),
    }
}

impl Range {
    /// Checks `v` against this row, an error naming `name` (the key itself, or the option
    /// that gives its value, as `--speeds` does `flutter.speeds_m_s`).
    pub fn check(&self, name: &str, v: f64) -> Result<(), CaseError> {
        if !v.is_finite() {
            return Err(invalid(name, format!("must be finite, got {v}")));
        }
        if v < self.min || v > self.max {
            return Err(invalid(
                name,
                format!(
                    "must be in [{}, {}], got {}",
                    format_value(self.min),
                    format_value(self.max),
                    format_value(v)
                ),
            ));
        }
        Ok(())
    }
}

fn walk(path: &str, v: &toml::Value) -> Result<(), CaseError> {
    match v {
        toml::Value::Float(x) => check_number(path, *x),
        // Integers beyond 2^53 lose digits as f64, but every bound is far below that.
        toml::Value::Integer(i) => check_number(path, *i as f64),
        toml::Value::Array(a) => a
            .iter()
            .enumerate()
            .try_for_each(|(i, x)| walk(&format!("{path}[{i}]"), x)),
        toml::Value::Table(t) => t.iter().try_for_each(|(k, x)| {
            if path.is_empty() {
                walk(k, x)
            } else {
                walk(&format!("{path}.{k}"), x)
            }
        }),
        _ => Ok(()),
    }
}

/// Checks every number of the case against [`RANGES`].
pub fn check_ranges(case: &Case) -> Result<(), CaseError> {
    let doc =
        toml::Value::try_from(case).map_err(|e| CaseError::Parse(format!("case to TOML: {e}")))?;
    walk("", &doc)
}

/// Rejects a table written as a list (`flow = [3.0, 12.0]`), which serde would otherwise read
/// by position: wherever the case's own TOML form has a table, the file must have one too;
/// and a list longer than the value read from it.
pub fn check_shape(
    input: &toml::Value,
    canonical: &toml::Value,
    path: &str,
) -> Result<(), CaseError> {
    let child = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match (input, canonical) {
        (toml::Value::Table(a), toml::Value::Table(b)) => {
            for (k, x) in a {
                if let Some(y) = b.get(k) {
                    check_shape(x, y, &child(k))?;
                }
            }
            Ok(())
        }
        (toml::Value::Array(a), toml::Value::Array(b)) => {
            // A fixed-size value read from a longer list keeps its first entries and drops the
            // rest unseen (regression: a load history row [t, factor, extra] was accepted).
            if a.len() != b.len() {
                return Err(invalid(
                    path,
                    format!("expected {} values, got {}", b.len(), a.len()),
                ));
            }
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                check_shape(x, y, &format!("{path}[{i}]"))?;
            }
            Ok(())
        }
        (toml::Value::Array(_), toml::Value::Table(_)) => Err(invalid(
            path,
            "must be a table of named keys, got a list (values by position are not accepted)",
        )),
        _ => Ok(()),
    }
}
