//! Warnings an analysis returns with its result (the library never prints them).

use serde::{Deserialize, Serialize};

/// Something the user should know about a result that is still a result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Warning {
    /// A strip's effective angle left the polar's range; the polar's end value was used.
    PolarRange {
        /// Strip index, root first.
        strip: usize,
        /// The effective angle reached [deg].
        alpha_eff_deg: f64,
        /// The polar's range [deg].
        polar_min_deg: f64,
        /// The polar's range [deg].
        polar_max_deg: f64,
    },
    /// A coupled step stopped sub-iterating before the loads converged (first such step only).
    StepNotConverged {
        /// Step number, from 1.
        step: usize,
        /// Time at the end of the step [s].
        time_s: f64,
        /// Relative coupling residual when it stopped.
        residual: f64,
    },
    /// A turbulence component's scale L is below the field's sample spacing along the flow,
    /// which keeps only the part of its spectrum longer than two samples: the run sees a small
    /// part of the intensity asked for.
    TurbulenceUnresolved {
        /// "u", "v" or "w".
        component: String,
        /// Its scale L [m].
        length_m: f64,
        /// The spacing of the samples [m].
        dx_m: f64,
    },
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Warning::PolarRange {
                strip,
                alpha_eff_deg,
                polar_min_deg,
                polar_max_deg,
            } => write!(
                f,
                "strip {strip} reaches an effective angle of {alpha_eff_deg:.2}°, outside the polar's {polar_min_deg:.2}° to {polar_max_deg:.2}°; the polar's end value is used"
            ),
            Warning::StepNotConverged {
                step,
                time_s,
                residual,
            } => write!(
                f,
                "step {step} (t = {time_s:.4} s) did not converge: coupling residual {residual:.2e}"
            ),
            Warning::TurbulenceUnresolved {
                component,
                length_m,
                dx_m,
            } => write!(
                f,
                "turbulence {component}: its scale {length_m:.3e} m is below the sample spacing {dx_m:.3e} m (turbulence.dx_m, or the flow's travel in a time step), so the field keeps a small part of its intensity; refine dx_m or raise length_m"
            ),
        }
    }
}

/// Gives the polar-range warning once per analysis.
#[derive(Default)]
pub(crate) struct PolarRangeCheck {
    pub(crate) warned: bool,
}

impl PolarRangeCheck {
    /// The warning for the strips of the last solve, the first time one is out of range.
    pub(crate) fn check(
        &mut self,
        strips: &[nansi_uvlm::StripCorrection],
        model: Option<&nansi_uvlm::StallModel>,
    ) -> Option<Warning> {
        let m = model?;
        if self.warned {
            return None;
        }
        let (lo, hi) = m.polar.range();
        let (j, s) = strips
            .iter()
            .enumerate()
            .find(|(_, s)| s.alpha_eff_rad < lo || s.alpha_eff_rad > hi)?;
        self.warned = true;
        Some(Warning::PolarRange {
            strip: j,
            alpha_eff_deg: s.alpha_eff_rad.to_degrees(),
            polar_min_deg: lo.to_degrees(),
            polar_max_deg: hi.to_degrees(),
        })
    }
}
