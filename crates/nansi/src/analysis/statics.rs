//! `nansi static`: the static equilibrium of a structure under its loads, the steady solution
//! of a rigid wing, or the static aeroelastic equilibrium of a coupled case.

use crate::case::memory::{check_memory, Analysis};
use crate::case::{Case, Family};
use crate::error::Result;
use crate::model::{
    aero_setup, atmosphere_of, beam_model, coupled_model, flow_of, freestream, level_gravity,
    reference_area_m2, static_settings, AeroSetup,
};
use crate::warning::{PolarRangeCheck, Warning};
use nalgebra::{Matrix3, Vector3};
use nansi_aeroelastic::{solve_static_aeroelastic, AeroelasticModel, StaticAeroResult};
use nansi_beam::{solve_static, BeamModel, BeamState, NewtonSettings, StaticSettings};
use nansi_uvlm::{solve_steady_with_stall, SteadyResult};
use serde::Serialize;

/// Wake length of the steady rigid-wing solution, in spans: the closing vortex then changes
/// CL by less than 1e-5.
pub(crate) const STEADY_WAKE_SPANS: f64 = 50.0;

/// Newton and load-step settings of `[statics]`.
pub(crate) fn beam_settings(case: &Case) -> StaticSettings {
    StaticSettings {
        load_steps: case.statics.load_steps,
        newton: NewtonSettings {
            tolerance: case.statics.tolerance,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Twist of the tip about its own axis [rad]: the first angle of a 1-2-3 Euler decomposition of
/// the rotation from the undeformed to the deformed tip frame (paper §V.A on the choice).
pub fn tip_twist(model: &BeamModel, state: &BeamState) -> f64 {
    let i = model.mesh.nodes.len() - 1;
    let q: Matrix3<f64> = model.mesh.node_frame(i).transpose() * state.node_frame(model, i);
    (-q[(1, 2)]).atan2(q[(2, 2)])
}

/// The summary of a structure's static equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BeamStaticSummary {
    /// `"static"`.
    pub analysis: &'static str,
    /// Case name.
    pub case: String,
    /// Tip displacement (global) [m].
    pub tip_displacement_m: [f64; 3],
    /// Tip position (global): the undeformed tip node plus its displacement [m].
    pub tip_position_m: [f64; 3],
    /// Tip twist about its own axis [deg].
    pub tip_twist_deg: f64,
    /// Force the clamp exerts on the beam (global) [N].
    #[serde(rename = "root_reaction_force_N")]
    pub root_reaction_force_n: [f64; 3],
    /// Moment the clamp exerts on the beam (global, about the root) [N m].
    #[serde(rename = "root_reaction_moment_N_m")]
    pub root_reaction_moment_n_m: [f64; 3],
    /// Load increments used (more than asked when a step had to be cut).
    pub load_steps: usize,
    /// Newton iterations, all increments together.
    pub newton_iterations: usize,
    /// Final scaled residual.
    pub scaled_residual: f64,
    /// Beam elements.
    pub elements: usize,
    /// Wall time of the solve [s].
    pub wall_time_s: f64,
}

/// A structure's static equilibrium.
#[derive(Debug, Clone)]
pub struct BeamStatic {
    /// What `--json` prints.
    pub summary: BeamStaticSummary,
    /// The structural model.
    pub model: BeamModel,
    /// The equilibrium.
    pub state: BeamState,
}

/// The summary of a rigid wing's steady solution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyWingSummary {
    /// `"steady aerodynamics (rigid wing)"`.
    pub analysis: &'static str,
    /// Case name.
    pub case: String,
    /// Lift coefficient.
    #[serde(rename = "CL")]
    pub cl: f64,
    /// Induced drag coefficient (Trefftz plane; corrected panel forces with `[stall]`).
    #[serde(rename = "CDi")]
    pub cdi: f64,
    /// Pitching moment coefficient about the moment point.
    #[serde(rename = "CM")]
    pub cm: f64,
    /// Induced drag coefficient from the panel forces.
    #[serde(rename = "CDi_near_field")]
    pub cdi_near_field: f64,
    /// Lift [N].
    #[serde(rename = "lift_N")]
    pub lift_n: f64,
    /// Induced drag [N].
    #[serde(rename = "induced_drag_N")]
    pub induced_drag_n: f64,
    /// Pitching moment [N m].
    #[serde(rename = "pitching_moment_N_m")]
    pub pitching_moment_n_m: f64,
    /// Reference area [m²].
    pub reference_area_m2: f64,
    /// Reference chord [m].
    pub reference_chord_m: f64,
    /// Moment reference point [m].
    pub moment_point_m: [f64; 3],
    /// Vortex rings.
    pub panels: usize,
    /// Wall time [s].
    pub wall_time_s: f64,
}

/// A rigid wing's steady solution.
#[derive(Clone)]
pub struct SteadyWing {
    /// What `--json` prints.
    pub summary: SteadyWingSummary,
    /// The aerodynamic model.
    pub setup: AeroSetup,
    /// The solution: circulations, loads, spanwise lift, stall strips.
    pub solution: SteadyResult,
    /// Warnings (a polar's range left).
    pub warnings: Vec<Warning>,
}

/// The summary of a static aeroelastic equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AeroelasticStaticSummary {
    /// `"static aeroelastic equilibrium"`.
    pub analysis: &'static str,
    /// Case name.
    pub case: String,
    /// Angle of attack [deg].
    pub alpha_deg: f64,
    /// Tip displacement (global) [m].
    pub tip_displacement_m: [f64; 3],
    /// Tip position (global): the undeformed tip node plus its displacement [m].
    pub tip_position_m: [f64; 3],
    /// Tip twist [deg].
    pub tip_twist_deg: f64,
    /// Lift, the air force normal to the freestream [N] (mirror image included with symmetry).
    #[serde(rename = "lift_N")]
    pub lift_n: f64,
    /// Air force (global) [N].
    #[serde(rename = "force_N")]
    pub force_n: [f64; 3],
    /// Lift coefficient on `reference_area_m2`.
    #[serde(rename = "CL")]
    pub cl: f64,
    /// Reference area of `CL` [m²]: `aero.reference_area_m2`, or the undeformed (default) or
    /// deformed projected planform, both halves (`aero.cl_reference`).
    pub reference_area_m2: f64,
    /// Weight carried by the wing [N].
    #[serde(rename = "weight_N")]
    pub weight_n: f64,
    /// Fixed-point iterations (structural solves).
    pub coupling_iterations: usize,
    /// Newton iterations of the structural solves.
    pub newton_iterations: usize,
    /// Final relative change of the nodal loads.
    pub load_residual: f64,
    /// Wall time [s].
    pub wall_time_s: f64,
}

/// A static aeroelastic equilibrium.
pub struct AeroelasticStatic {
    /// What `--json` prints.
    pub summary: AeroelasticStaticSummary,
    /// The coupled model (gravity turned for level flight).
    pub model: AeroelasticModel,
    /// The equilibrium and its loads.
    pub solution: StaticAeroResult,
}

/// `nansi static` of any family.
pub enum StaticResult {
    /// A structure under its loads.
    Structure(Box<BeamStatic>),
    /// A rigid wing.
    RigidWing(Box<SteadyWing>),
    /// A wing on a beam.
    Coupled(Box<AeroelasticStatic>),
}

impl StaticResult {
    /// The summary (`--json`) as a JSON value.
    pub fn summary_json(&self) -> serde_json::Value {
        let v = match self {
            StaticResult::Structure(r) => serde_json::to_value(&r.summary),
            StaticResult::RigidWing(r) => serde_json::to_value(&r.summary),
            StaticResult::Coupled(r) => serde_json::to_value(&r.summary),
        };
        v.unwrap_or(serde_json::Value::Null)
    }

    /// Warnings of the analysis.
    pub fn warnings(&self) -> &[Warning] {
        match self {
            StaticResult::RigidWing(r) => &r.warnings,
            _ => &[],
        }
    }
}

/// The static solution of the case's family.
pub fn static_of(case: &Case) -> Result<StaticResult> {
    case.validate_controls()?;
    check_memory(case, Analysis::Static)?;
    let r = match case.family()? {
        Family::Structure => StaticResult::Structure(Box::new(beam_static(case)?)),
        Family::RigidWing => StaticResult::RigidWing(Box::new(steady_wing(case)?)),
        Family::Coupled => StaticResult::Coupled(Box::new(aeroelastic_static(case)?)),
    };
    match &r {
        StaticResult::Structure(r) => super::ensure_finite(&r.summary)?,
        StaticResult::RigidWing(r) => super::ensure_finite(&r.summary)?,
        StaticResult::Coupled(r) => super::ensure_finite(&r.summary)?,
    }
    Ok(r)
}

/// Static equilibrium of the structure under the case's loads.
pub fn beam_static(case: &Case) -> Result<BeamStatic> {
    case.validate_controls()?;
    check_memory(case, Analysis::Static)?;
    let model = beam_model(case)?;
    let t0 = std::time::Instant::now();
    let (state, report) = solve_static(&model, &beam_settings(case), None)?;
    let wall = t0.elapsed().as_secs_f64();
    let tip = *state.u.last().unwrap_or(&Vector3::zeros());
    let tip_at = model.mesh.nodes.last().copied().unwrap_or_default() + tip;
    let reaction = nansi_beam::residual::Assembler::new(&model).root_reaction(
        &state.unknowns(),
        nansi_beam::residual::RateMap::STATIC,
        &state.rot,
        &Default::default(),
    );
    Ok(BeamStatic {
        summary: BeamStaticSummary {
            analysis: "static",
            case: case.case.name.clone(),
            tip_displacement_m: [tip.x, tip.y, tip.z],
            tip_position_m: [tip_at.x, tip_at.y, tip_at.z],
            tip_twist_deg: tip_twist(&model, &state).to_degrees(),
            root_reaction_force_n: [reaction[0], reaction[1], reaction[2]],
            root_reaction_moment_n_m: [reaction[3], reaction[4], reaction[5]],
            load_steps: report.load_steps,
            newton_iterations: report.iterations,
            scaled_residual: report.residual,
            elements: model.mesh.n_elements(),
            wall_time_s: wall,
        },
        model,
        state,
    })
}

/// Steady solution of a rigid wing with a flat wake along the flow.
pub fn steady_wing(case: &Case) -> Result<SteadyWing> {
    case.validate_controls()?;
    super::steady_stall_mode(case, "nansi static")?;
    check_memory(case, Analysis::Static)?;
    let s = aero_setup(case)?;
    let t0 = std::time::Instant::now();
    let r = solve_steady_with_stall(
        &s.lattice,
        &s.params,
        s.stall.clone(),
        &s.atmosphere,
        &s.reference,
        STEADY_WAKE_SPANS,
    )?;
    let warnings = PolarRangeCheck::default()
        .check(&r.stall_strips, s.stall.as_ref())
        .into_iter()
        .collect();
    let c = r.coefficients;
    Ok(SteadyWing {
        summary: SteadyWingSummary {
            analysis: "steady aerodynamics (rigid wing)",
            case: case.case.name.clone(),
            cl: c.cl,
            cdi: c.cdi,
            cm: c.cm,
            cdi_near_field: r.cdi_near_field,
            lift_n: c.lift_n,
            induced_drag_n: c.drag_n,
            pitching_moment_n_m: c.moment_n_m,
            reference_area_m2: s.reference.area_m2,
            reference_chord_m: s.reference.chord_m,
            moment_point_m: s.reference.moment_point_m,
            panels: s.lattice.panel_count(),
            wall_time_s: t0.elapsed().as_secs_f64(),
        },
        setup: s,
        solution: r,
        warnings,
    })
}

/// Static aeroelastic equilibrium of a coupled case at its angle of attack.
pub fn aeroelastic_static(case: &Case) -> Result<AeroelasticStatic> {
    case.validate_controls()?;
    super::steady_stall_mode(case, "nansi static")?;
    check_memory(case, Analysis::Static)?;
    let mut m = coupled_model(case)?;
    let f = flow_of(case)?;
    level_gravity(&mut m, case, f.alpha_deg)?;
    let fs = freestream(case, f.alpha_deg)?;
    let atmosphere = atmosphere_of(case, fs, m.map.mean_chord_m())?;
    let t0 = std::time::Instant::now();
    let r = solve_static_aeroelastic(&m, &atmosphere, &static_settings(case), None)?;
    let tip = m.tip_displacement(&r.state);
    let tip_at = m.beam.mesh.nodes[m.tip_node()] + tip;
    let q = 0.5 * f.density_kg_m3 * f.speed_m_s * f.speed_m_s;
    let area = reference_area_m2(case, &m, &r.state)?;
    let lift_n = crate::model::lift_n(r.force_n(), f.alpha_deg);
    let summary = AeroelasticStaticSummary {
        analysis: "static aeroelastic equilibrium",
        case: case.case.name.clone(),
        alpha_deg: f.alpha_deg,
        tip_displacement_m: [tip.x, tip.y, tip.z],
        tip_position_m: [tip_at.x, tip_at.y, tip_at.z],
        tip_twist_deg: tip_twist(&m.beam, &r.state).to_degrees(),
        lift_n,
        force_n: r.force_n(),
        cl: lift_n / (q * area),
        reference_area_m2: area,
        weight_n: m.weight_n(),
        coupling_iterations: r.iterations,
        newton_iterations: r.beam_iterations,
        load_residual: r.residual,
        wall_time_s: t0.elapsed().as_secs_f64(),
    };
    Ok(AeroelasticStatic {
        summary,
        model: m,
        solution: r,
    })
}
