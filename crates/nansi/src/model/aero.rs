//! The aerodynamic model of a case: lattice, vortex-lattice parameters, freestream and gust,
//! references, prescribed motion and the stall model, every value checked with the field path
//! in the error.

use crate::case::turbulence::{case_error, RunExtent};
use crate::case::{finite, invalid, Case, CaseError, FlowSpec, GustShape, GustSpec, StallSpec};
use nansi_uvlm::TurbulenceField;
use nansi_uvlm::{
    Atmosphere, Camber, CoreRadius, Freestream, GustProfile, Lattice, Reference, RigidMotion,
    Signal, Station, TravelingGust, UvlmParams, VortexCore, WingGeometry,
};
use std::sync::Arc;

/// Kinematic viscosity of sea-level air [m²/s], for the default Reynolds number.
const NU_AIR: f64 = 1.46e-5;

/// The shipped polars.
const POLARS: &[(&str, &str, &str)] = &[
    (
        "naca0012-sheldahl",
        "data/naca0012_sheldahl_klimas_1981_cl_cd.csv",
        include_str!("../../../../data/naca0012_sheldahl_klimas_1981_cl_cd.csv"),
    ),
    (
        "naca0012-ladson",
        "data/naca0012_ladson1988_Re6e6_120grit.csv",
        include_str!("../../../../data/naca0012_ladson1988_Re6e6_120grit.csv"),
    ),
];

/// The shipped polar named `name`: (name, source, CSV text); `None` names a file.
pub(crate) fn shipped_polar(
    name: &str,
) -> Option<&'static (&'static str, &'static str, &'static str)> {
    POLARS.iter().find(|p| p.0 == name)
}

/// The stall model of `[stall]` at the flight's Reynolds number.
pub(crate) fn stall_model(
    spec: &StallSpec,
    case: &Case,
    speed: f64,
    chord: f64,
) -> Result<nansi_uvlm::StallModel, CaseError> {
    let (source, text) = match shipped_polar(&spec.polar) {
        Some(p) => (p.1.to_string(), p.2.to_string()),
        None => {
            let path = case.base_dir.join(&spec.polar);
            let text = std::fs::read_to_string(&path)
                .map_err(|e| invalid("stall.polar", format!("{}: {e}", path.display())))?;
            (path.display().to_string(), text)
        }
    };
    let err = |e: nansi_uvlm::UvlmError| invalid("stall.polar", e.to_string());
    let set = nansi_uvlm::PolarSet::from_csv(&text, &source).map_err(err)?;
    let re = spec.reynolds.unwrap_or(speed * chord / NU_AIR);
    finite("stall.reynolds", &[re])?;
    let mut polar = set.at_reynolds(re, &source).map_err(err)?;
    if spec.symmetric {
        let first = polar.range().0;
        if first < 0.0 {
            // Mirrored, the negative half would overlap the table's own (regression: the
            // error blamed the data file's order).
            return Err(invalid(
                "stall.symmetric",
                format!(
                    "{source} already covers negative angles (from {:.2}°); symmetric = true mirrors a table that starts at 0°, so leave it out for this polar",
                    first.to_degrees()
                ),
            ));
        }
        polar = polar.mirrored(&source).map_err(err)?;
    }
    finite("stall.linear_range_deg", &spec.linear_range_deg)?;
    let linear = polar
        .linear_part(
            spec.linear_range_deg[0].to_radians(),
            spec.linear_range_deg[1].to_radians(),
        )
        .map_err(|e| {
            // The table at this Reynolds number may be the cause, not the range (found by
            // fuzzing: a Reynolds number below the tables' gave a negative slope).
            let from = if spec.reynolds.is_some() {
                "stall.reynolds"
            } else {
                "V c / ν"
            };
            invalid(
                "stall.linear_range_deg",
                format!("{e} (the polar interpolated at Reynolds number {re:.3e}, from {from})"),
            )
        })?;
    Ok(nansi_uvlm::StallModel {
        polar,
        linear,
        effective_angle: spec.effective_angle,
        mode: spec.mode,
        profile_drag: spec.profile_drag,
        profile_moment: spec.profile_moment,
    })
}

/// Everything a rigid-wing run needs, checked.
#[derive(Clone)]
pub struct AeroSetup {
    /// The lattice at rest.
    pub lattice: Lattice,
    /// Solver parameters.
    pub params: UvlmParams,
    /// Freestream.
    pub freestream: Freestream,
    /// Freestream and gust.
    pub atmosphere: Atmosphere,
    /// Coefficient references.
    pub reference: Reference,
    /// Prescribed motion.
    pub motion: RigidMotion,
    /// Stall correction.
    pub stall: Option<nansi_uvlm::StallModel>,
}

fn uvlm_err(e: nansi_uvlm::UvlmError) -> CaseError {
    invalid("aero", e.to_string())
}

/// The camber line named in `[aero].camber`.
pub(crate) fn camber_of(text: &str) -> Result<Camber, CaseError> {
    let t = text.trim().to_ascii_lowercase();
    if t == "flat" {
        return Ok(Camber::Flat);
    }
    let digits = t.strip_prefix("naca").unwrap_or(&t);
    let d: Vec<u32> = digits.chars().filter_map(|c| c.to_digit(10)).collect();
    if d.len() != 4 || digits.len() != 4 {
        return Err(invalid(
            "aero.camber",
            format!("must be \"flat\" or a NACA 4-digit name like \"NACA2412\", got \"{text}\""),
        ));
    }
    if d[0] == 0 {
        return Ok(Camber::Flat);
    }
    if d[1] == 0 {
        return Err(invalid(
            "aero.camber",
            "the position of maximum camber (second digit) must be > 0",
        ));
    }
    Ok(Camber::Naca4 {
        max_camber: d[0] as f64 / 100.0,
        max_camber_position: d[1] as f64 / 10.0,
    })
}

/// Builds the aerodynamic model of a case.
pub fn aero_setup(case: &Case) -> Result<AeroSetup, CaseError> {
    let a = case
        .aero
        .as_ref()
        .ok_or_else(|| invalid("aero", "this analysis needs an [aero] table"))?;
    let f = flow_of(case)?;
    if a.chordwise_panels == 0 {
        return Err(invalid("aero.chordwise_panels", "must be ≥ 1, got 0"));
    }
    let spanwise_panels = a.spanwise_panels.ok_or_else(|| {
        invalid(
            "aero.spanwise_panels",
            "missing (required for a rigid wing)",
        )
    })?;
    if spanwise_panels == 0 {
        return Err(invalid("aero.spanwise_panels", "must be ≥ 1, got 0"));
    }
    if a.chord_direction == Some(nansi_aeroelastic::ChordDirection::Normal) {
        return Err(invalid(
            "aero.chord_direction",
            "a rigid wing's chords are streamwise (\"normal\" is for a wing on a beam)",
        ));
    }
    // Keys that place a wing on a beam would be read by nothing here (regression: an
    // incidence of 10° on a rigid wing was dropped without a word).
    let on_beam = [
        ("aero.incidence_deg", a.incidence_deg != 0.0),
        (
            "aero.reference_axis_chord_fraction",
            a.reference_axis_chord_fraction.is_some(),
        ),
        ("aero.panels_per_element", a.panels_per_element.is_some()),
        ("aero.aero_length_m", a.aero_length_m.is_some()),
    ];
    if let Some((key, _)) = on_beam.iter().find(|(_, given)| *given) {
        return Err(invalid(
            *key,
            "only for a wing on a beam ([beam] given); a rigid wing takes its twist from aero.twist_root_deg / twist_tip_deg or aero.stations",
        ));
    }
    let stations = match (&a.stations, a.span_m, a.chord_m) {
        (Some(st), None, None) => {
            // The trapezoid's own keys would be read by nothing (found by fuzzing: a sweep,
            // tip chord and twist beside stations changed no result).
            let trapezoid = [
                ("aero.tip_chord_m", a.tip_chord_m.is_some()),
                ("aero.sweep_deg", a.sweep_deg != 0.0),
                ("aero.dihedral_deg", a.dihedral_deg != 0.0),
                ("aero.twist_root_deg", a.twist_root_deg != 0.0),
                ("aero.twist_tip_deg", a.twist_tip_deg != 0.0),
            ];
            if let Some((key, _)) = trapezoid.iter().find(|(_, given)| *given) {
                return Err(invalid(
                    *key,
                    "not with aero.stations: each station gives its leading edge, chord and twist",
                ));
            }
            let mut out = Vec::new();
            for (i, s) in st.iter().enumerate() {
                let p = format!("aero.stations[{i}]");
                finite(
                    &p,
                    &[
                        s.leading_edge_m[0],
                        s.leading_edge_m[1],
                        s.leading_edge_m[2],
                        s.chord_m,
                        s.twist_deg,
                    ],
                )?;
                if s.chord_m <= 0.0 {
                    return Err(invalid(
                        format!("{p}.chord_m"),
                        format!("must be > 0, got {}", s.chord_m),
                    ));
                }
                out.push(Station {
                    leading_edge_m: s.leading_edge_m,
                    chord_m: s.chord_m,
                    twist_rad: s.twist_deg.to_radians(),
                });
            }
            out
        }
        (Some(_), _, _) => {
            return Err(invalid(
                "aero.stations",
                "give stations or span_m/chord_m, not both",
            ))
        }
        (None, Some(b), Some(c)) => {
            let ct = a.tip_chord_m.unwrap_or(c);
            finite("aero.span_m", &[b])?;
            finite(
                "aero.chord_m",
                &[
                    c,
                    ct,
                    a.sweep_deg,
                    a.dihedral_deg,
                    a.twist_root_deg,
                    a.twist_tip_deg,
                ],
            )?;
            if b <= 0.0 {
                return Err(invalid("aero.span_m", format!("must be > 0, got {b}")));
            }
            if c <= 0.0 {
                return Err(invalid("aero.chord_m", format!("must be > 0, got {c}")));
            }
            if ct <= 0.0 {
                return Err(invalid(
                    "aero.tip_chord_m",
                    format!("must be > 0, got {ct}"),
                ));
            }
            let (ts, td) = (
                a.sweep_deg.to_radians().tan(),
                a.dihedral_deg.to_radians().tan(),
            );
            let st = |y: f64| {
                let e = y.abs() / (0.5 * b);
                Station {
                    leading_edge_m: [y.abs() * ts, y, y.abs() * td],
                    chord_m: c + (ct - c) * e,
                    twist_rad: (a.twist_root_deg + (a.twist_tip_deg - a.twist_root_deg) * e)
                        .to_radians(),
                }
            };
            // The root of a whole wing is a station (a lattice line) only where the planform
            // or the twist has a kink there: an odd strip count on a straight wing keeps its
            // symmetric lattice.
            let kinked = ts != 0.0 || td != 0.0 || ct != c || a.twist_tip_deg != a.twist_root_deg;
            if a.symmetry {
                vec![st(0.0), st(0.5 * b)]
            } else if kinked {
                // Odd counts would move one edge onto the root: a lattice that is not
                // symmetric, a rolling moment at zero sideslip, and no mirrored evaluation.
                if spanwise_panels % 2 == 1 {
                    return Err(invalid(
                        "aero.spanwise_panels",
                        format!(
                            "must be even on a whole wing (symmetry = false) with sweep, \
                             dihedral, taper or twist, so that the root, where the planform \
                             kinks, is a lattice line of a symmetric lattice; got \
                             {spanwise_panels} (or model the half wing with symmetry = true)"
                        ),
                    ));
                }
                vec![st(-0.5 * b), st(0.0), st(0.5 * b)]
            } else {
                vec![st(-0.5 * b), st(0.5 * b)]
            }
        }
        _ => {
            return Err(invalid(
                "aero.span_m",
                "missing: give span_m and chord_m, or stations",
            ))
        }
    };
    // The solver refuses such a half wing only when it is built, naming its own parameter
    // (found by fuzzing: `check` passed and `static` said "uvlm.symmetry").
    if a.symmetry {
        if let Some(k) = stations.iter().position(|s| s.leading_edge_m[1] < 0.0) {
            return Err(invalid(
                format!("aero.stations[{k}].leading_edge_m"),
                format!(
                    "y = {} m: with aero.symmetry the half wing must lie in y >= 0 (its mirror \
                     image is the other half)",
                    stations[k].leading_edge_m[1]
                ),
            ));
        }
    }
    // Found by fuzzing: on a whole wing the strips clustered at the +y tip alone, CL converged
    // at first order and the symmetric wing rolled (-3 % of L b/2 at 8 strips).
    let spans_both_sides = stations.first().is_some_and(|s| s.leading_edge_m[1] < 0.0)
        && stations.last().is_some_and(|s| s.leading_edge_m[1] > 0.0);
    if a.spanwise_spacing == nansi_uvlm::Spacing::CosineOuter && !a.symmetry && spans_both_sides {
        return Err(invalid(
            "aero.spanwise_spacing",
            "\"cosine-outer\" clusters the strips toward the +y end only, and this wing spans \
             both sides of y = 0 (symmetry = false): use \"cosine\", which clusters them at both \
             tips, or model the half wing with symmetry = true",
        ));
    }
    let wing = WingGeometry {
        stations,
        chordwise_panels: a.chordwise_panels,
        spanwise_panels,
        chordwise_spacing: a.chordwise_spacing,
        spanwise_spacing: a.spanwise_spacing,
        camber: camber_of(&a.camber)?,
    };
    // The geometry's fields are the case's `aero.` keys (the library names them `wing.`).
    let lattice = Lattice::from_geometry(&wing).map_err(|e| match e {
        nansi_uvlm::UvlmError::Invalid { field, reason } if field.starts_with("wing.") => {
            invalid(field.replacen("wing.", "aero.", 1), reason)
        }
        other => uvlm_err(other),
    })?;
    let params = uvlm_params(case, f.density_kg_m3, a.symmetry)?;
    let freestream =
        Freestream::from_alpha(f.speed_m_s, f.alpha_deg.to_radians()).map_err(uvlm_err)?;
    let chord = a.reference_chord();
    finite("aero.reference_chord_m", &[chord])?;
    let area = match a.reference_area_m2 {
        Some(s) => s,
        None => lattice.planform_area_m2() * if a.symmetry { 2.0 } else { 1.0 },
    };
    // A wing twisted (or banked) edge-on to the x-y plane has no planform to refer its
    // coefficients to (found by fuzzing: twist ±90° gave an area of 5e-16 m² and CL 7.6e16).
    let span = lattice.span_m() * if a.symmetry { 2.0 } else { 1.0 };
    if a.reference_area_m2.is_none()
        && area.partial_cmp(&(1e-6 * span * chord)) != Some(std::cmp::Ordering::Greater)
    {
        return Err(invalid(
            "aero.reference_area_m2",
            format!(
                "the planform projected on the x-y plane has almost no area ({area:.3e} m²: a \
                 twist near 90°?); give the reference area"
            ),
        ));
    }
    let root_quarter = {
        let le = wing
            .stations
            .iter()
            .min_by(|p, q| {
                p.leading_edge_m[1]
                    .abs()
                    .total_cmp(&q.leading_edge_m[1].abs())
            })
            .map(|s| s.leading_edge_m)
            .unwrap_or([0.0; 3]);
        [le[0] + 0.25 * chord, 0.0, le[2]]
    };
    let reference = Reference::new(
        freestream.velocity_m_s,
        area,
        chord,
        a.moment_point_m.unwrap_or(root_quarter),
    )
    .map_err(uvlm_err)?;
    let atmosphere = atmosphere_of(case, freestream, chord)?;
    let motion = match &case.motion {
        None => RigidMotion::default(),
        Some(m) => {
            finite(
                "motion",
                &[
                    m.plunge_amplitude_m,
                    m.pitch_amplitude_deg,
                    m.pitch_phase_deg,
                ],
            )?;
            let omega = match (m.frequency_hz, m.reduced_frequency) {
                (Some(fz), None) => 2.0 * std::f64::consts::PI * fz,
                (None, Some(k)) => 2.0 * k * f.speed_m_s / chord,
                _ => {
                    return Err(invalid(
                        "motion.frequency_hz",
                        "give frequency_hz or reduced_frequency",
                    ))
                }
            };
            finite("motion.frequency_hz", &[omega])?;
            let signal = |amp: f64, phase: f64| {
                if amp == 0.0 {
                    Signal::Zero
                } else {
                    Signal::Harmonic {
                        amplitude: amp,
                        omega_rad_s: omega,
                        phase_rad: phase,
                    }
                }
            };
            RigidMotion {
                plunge_m: signal(m.plunge_amplitude_m, 0.0),
                pitch_rad: signal(
                    m.pitch_amplitude_deg.to_radians(),
                    m.pitch_phase_deg.to_radians(),
                ),
                pitch_axis_m: m.pitch_axis_m.unwrap_or(root_quarter),
            }
        }
    };
    motion.validate().map_err(uvlm_err)?;
    let stall = match &case.stall {
        Some(spec) => Some(stall_model(spec, case, f.speed_m_s, chord)?),
        None => None,
    };
    Ok(AeroSetup {
        lattice,
        params,
        freestream,
        atmosphere,
        reference,
        motion,
        stall,
    })
}

/// Vortex-lattice parameters from `[wake]`, the density and the symmetry flag.
pub(crate) fn uvlm_params(
    case: &Case,
    density: f64,
    symmetry: bool,
) -> Result<UvlmParams, CaseError> {
    let w = &case.wake;
    if w.max_rows == 0 {
        return Err(invalid("wake.max_rows", "must be ≥ 1, got 0"));
    }
    match (w.free_rows, w.model) {
        (Some(0), _) => return Err(invalid("wake.free_rows", "must be ≥ 1, got 0")),
        (Some(_), nansi_uvlm::WakeModel::Prescribed) => {
            return Err(invalid(
                "wake.free_rows",
                "only a free wake (model = \"free\") has free rows",
            ))
        }
        _ => {}
    }
    finite(
        "wake.core_radius_panel_fraction",
        &[w.core_radius_panel_fraction],
    )?;
    if w.core_radius_panel_fraction < 0.0 {
        return Err(invalid("wake.core_radius_panel_fraction", "must be ≥ 0"));
    }
    if w.core_radius_panel_fraction == 0.0 && w.core != nansi_uvlm::CoreModel::MookCutoff {
        // Only the cut-off has a limit at zero radius; the smooth cores divide by it (the
        // solver's own check named a field the case format does not have).
        return Err(invalid(
            "wake.core_radius_panel_fraction",
            format!(
                "must be > 0 for core = {} (0 is allowed only with core = \"mook-cutoff\")",
                serde_json::to_string(&w.core).unwrap_or_default()
            ),
        ));
    }
    let params = UvlmParams {
        density_kg_m3: density,
        core: VortexCore {
            model: w.core,
            radius: CoreRadius::PanelFraction(w.core_radius_panel_fraction),
        },
        wake_model: w.model,
        max_wake_rows: w.max_rows,
        free_wake_rows: w.free_rows,
        symmetry,
        induction: nansi_uvlm::InductionParams {
            method: w.induction,
            tolerance: w.induction_tolerance,
            advance_tolerance: w.induction_advance_tolerance,
            ..Default::default()
        },
        mirror_evaluation: w.mirror_evaluation,
        ..Default::default()
    };
    params.validate().map_err(uvlm_err)?;
    Ok(params)
}

/// The freestream with the case's gust, if any.
pub(crate) fn atmosphere_of(
    case: &Case,
    freestream: Freestream,
    chord: f64,
) -> Result<Atmosphere, CaseError> {
    Ok(match &case.gust {
        Some(g) => Atmosphere::with_gust(freestream, gust(g, freestream.speed_m_s(), chord, case)?),
        None => Atmosphere::calm(freestream),
    })
}

/// The turbulence of a run: the case's `[turbulence]` field, generated for what the run
/// samples (`extent`), with the wall time of its generation \[s\]; `None` without the table.
pub(crate) fn turbulence_field(
    case: &Case,
    extent: &RunExtent<'_>,
) -> Result<Option<(Arc<TurbulenceField>, f64)>, CaseError> {
    let Some(spec) = &case.turbulence else {
        return Ok(None);
    };
    let t0 = std::time::Instant::now();
    let field = spec
        .field(
            extent.speed_m_s,
            extent.dt_s,
            extent.sampled_length_m(),
            extent.y_range_m(),
        )
        .map_err(case_error)?;
    Ok(Some((Arc::new(field), t0.elapsed().as_secs_f64())))
}

/// Checks `[flow]` and returns it.
pub(crate) fn flow_of(case: &Case) -> Result<&FlowSpec, CaseError> {
    let f = case
        .flow
        .as_ref()
        .ok_or_else(|| invalid("flow", "an [aero] case needs a [flow] table"))?;
    finite("flow.speed_m_s", &[f.speed_m_s])?;
    finite("flow.alpha_deg", &[f.alpha_deg])?;
    finite("flow.density_kg_m3", &[f.density_kg_m3])?;
    if f.speed_m_s <= 0.0 {
        return Err(invalid(
            "flow.speed_m_s",
            format!("must be > 0, got {}", f.speed_m_s),
        ));
    }
    if f.density_kg_m3 <= 0.0 {
        return Err(invalid(
            "flow.density_kg_m3",
            format!("must be > 0, got {}", f.density_kg_m3),
        ));
    }
    Ok(f)
}

fn gust(g: &GustSpec, speed: f64, chord: f64, case: &Case) -> Result<TravelingGust, CaseError> {
    // A tabulated gust's velocities are its file's: an amplitude beside it reads as a scale
    // and would be read by nothing (found by fuzzing). A length on a sharp-edged gust, or a
    // file on the other two, stays allowed, so that a sweep can switch between one-minus-cosine
    // and sharp-edged alone.
    if g.profile == GustShape::Tabulated {
        let key = if g.amplitude_ratio.is_some() {
            Some("gust.amplitude_ratio")
        } else {
            g.amplitude_m_s.map(|_| "gust.amplitude_m_s")
        };
        if let Some(key) = key {
            return Err(invalid(
                key,
                "a tabulated gust takes its velocities from its file as they are, unscaled: \
                 remove the amplitude (or scale the file's second column)",
            ));
        }
    }
    let amplitude = match (g.amplitude_m_s, g.amplitude_ratio) {
        (Some(v), None) => v,
        (None, Some(r)) => r * speed,
        (None, None) if g.profile == GustShape::Tabulated => 0.0,
        _ => {
            return Err(invalid(
                "gust.amplitude_m_s",
                "give amplitude_m_s or amplitude_ratio",
            ))
        }
    };
    let amplitude_key = if g.amplitude_ratio.is_some() {
        "gust.amplitude_ratio"
    } else {
        "gust.amplitude_m_s"
    };
    finite(amplitude_key, &[amplitude])?;
    finite("gust.x0_m", &[g.x0_m])?;
    let profile = match g.profile {
        GustShape::OneMinusCosine => {
            let length = match (g.length_m, g.length_chords) {
                (Some(l), None) => l,
                (None, Some(n)) => n * chord,
                _ => return Err(invalid("gust.length_m", "give length_m or length_chords")),
            };
            let key = if g.length_chords.is_some() {
                "gust.length_chords"
            } else {
                "gust.length_m"
            };
            finite(key, &[length])?;
            if length <= 0.0 {
                return Err(invalid(key, format!("must be > 0, got {length}")));
            }
            GustProfile::OneMinusCosine {
                amplitude_m_s: amplitude,
                length_m: length,
            }
        }
        GustShape::SharpEdged => GustProfile::SharpEdged {
            amplitude_m_s: amplitude,
        },
        GustShape::Tabulated => {
            let file = g
                .file
                .as_ref()
                .ok_or_else(|| invalid("gust.file", "a tabulated gust needs a CSV file"))?;
            let path = case.base_dir.join(file);
            let text = std::fs::read_to_string(&path)
                .map_err(|e| invalid("gust.file", format!("{}: {e}", path.display())))?;
            GustProfile::from_csv(&text, g.abscissa.unwrap_or(nansi_uvlm::Abscissa::Time))
                .map_err(|e| invalid("gust.file", e.to_string()))?
        }
    };
    TravelingGust::vertical(profile, g.x0_m, speed).map_err(|e| invalid("gust", e.to_string()))
}
