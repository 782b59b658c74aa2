//! `nansi sweep --alpha-deg`: the steady lift curve of a rigid wing, with and without the
//! `[stall]` correction.

use super::statics::STEADY_WAKE_SPANS;
use crate::case::memory::{check_memory, Analysis};
use crate::case::{finite, invalid, Case, CaseError};
use crate::error::Result;
use crate::model::aero_setup;
use crate::warning::{PolarRangeCheck, Warning};
use nansi_uvlm::{solve_steady_with_stall, Freestream, Reference};
use serde::Serialize;

/// What `nansi sweep --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiftCurve {
    /// `"angle-of-attack sweep (rigid wing)"`.
    pub analysis: &'static str,
    /// Case name.
    pub case: String,
    /// Whether `CL` is corrected for stall (the case has `[stall]`).
    pub stall_correction: bool,
    /// Angles of attack [deg].
    pub alpha_deg: Vec<f64>,
    /// Lift coefficient at each angle.
    #[serde(rename = "CL")]
    pub cl: Vec<f64>,
    /// Induced drag coefficient.
    #[serde(rename = "CDi")]
    pub cdi: Vec<f64>,
    /// Pitching moment coefficient.
    #[serde(rename = "CM")]
    pub cm: Vec<f64>,
    /// Potential-flow lift without the stall correction (with `[stall]` only).
    #[serde(rename = "CL_uvlm")]
    pub cl_uvlm: Option<Vec<f64>>,
    /// Warnings (a polar's range left).
    #[serde(skip)]
    pub warnings: Vec<Warning>,
}

/// Steady solutions over the angles of attack [deg].
pub fn lift_curve(case: &Case, alphas_deg: &[f64]) -> Result<LiftCurve> {
    case.validate_controls()?;
    if case.family()? != crate::case::Family::RigidWing {
        // Otherwise the rigid-wing setup's first missing key was named (regression: a coupled
        // case got "aero.spanwise_panels: missing").
        return Err(invalid(
            "--alpha-deg",
            "the lift-curve sweep is for a rigid wing ([aero] without [beam]); for this case use --set flow.alpha_deg=START:STOP:STEP with an --analysis",
        )
        .into());
    }
    super::steady_stall_mode(case, "the steady lift curve")?;
    // The range and count a case's angle and the command line's range get (regression: 1e300
    // degrees gave a lift coefficient through the library and Python).
    if alphas_deg.len() > MAX_VALUES {
        return Err(invalid(
            "--alpha-deg",
            format!("more than {MAX_VALUES} values, got {}", alphas_deg.len()),
        )
        .into());
    }
    if let Some(r) = crate::case::ranges::range_of("flow.alpha_deg") {
        alphas_deg
            .iter()
            .try_for_each(|a| r.check("--alpha-deg", *a))?;
    }
    check_memory(case, Analysis::Static)?;
    let base = aero_setup(case)?;
    let bad_alpha = |e: nansi_uvlm::UvlmError| invalid("--alpha-deg", e.to_string());
    let stall = base.stall.is_some();
    let mut out = LiftCurve {
        analysis: "angle-of-attack sweep (rigid wing)",
        case: case.case.name.clone(),
        stall_correction: stall,
        alpha_deg: alphas_deg.to_vec(),
        cl: Vec::new(),
        cdi: Vec::new(),
        cm: Vec::new(),
        cl_uvlm: stall.then(Vec::new),
        warnings: Vec::new(),
    };
    let mut range = PolarRangeCheck::default();
    for &a in alphas_deg {
        let fs = Freestream::from_alpha(base.freestream.speed_m_s(), a.to_radians())
            .map_err(bad_alpha)?;
        let reference = Reference::new(
            fs.velocity_m_s,
            base.reference.area_m2,
            base.reference.chord_m,
            base.reference.moment_point_m,
        )
        .map_err(bad_alpha)?;
        let solve = |stall| {
            solve_steady_with_stall(
                &base.lattice,
                &base.params,
                stall,
                &fs,
                &reference,
                STEADY_WAKE_SPANS,
            )
        };
        let r = solve(base.stall.clone())?;
        out.warnings
            .extend(range.check(&r.stall_strips, base.stall.as_ref()));
        out.cl.push(r.coefficients.cl);
        out.cdi.push(r.coefficients.cdi);
        out.cm.push(r.coefficients.cm);
        if let Some(v) = &mut out.cl_uvlm {
            v.push(solve(None)?.coefficients.cl);
        }
    }
    super::ensure_finite(&out)?;
    Ok(out)
}

/// Most values of a range or a list of angles.
const MAX_VALUES: usize = 10_000;

/// Parses `START:STOP:STEP` into the values, both ends included; `flag` names the option in
/// errors.
pub fn parse_range(text: &str, flag: &str) -> std::result::Result<Vec<f64>, CaseError> {
    let form = || invalid(flag, format!("expected START:STOP:STEP, got \"{text}\""));
    let parts: Vec<f64> = text
        .split(':')
        .map(|p| p.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| form())?;
    let [a, b, h] = parts[..] else {
        return Err(form());
    };
    finite(flag, &[a, b, h])?;
    if h <= 0.0 || b < a {
        return Err(invalid(flag, "STEP must be > 0 and STOP ≥ START"));
    }
    let n = ((b - a) / h + 1e-9).floor();
    if n >= MAX_VALUES as f64 {
        return Err(invalid(flag, format!("more than {MAX_VALUES} values")));
    }
    Ok((0..=n as usize).map(|k| a + k as f64 * h).collect())
}
