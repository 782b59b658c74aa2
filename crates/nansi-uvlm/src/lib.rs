//! # nansi-uvlm
//!
//! Unsteady vortex-lattice method (UVLM) with free wake, roll-up and traveling gusts, after
//! §III–IV of the NANSI paper (Eqs. 9–13). SI units; wind frame with x downstream (leading to
//! trailing edge), y spanwise to the right tip, z up. The wing is at rest in this frame (apart
//! from prescribed motion or deformation) and the air flows past it.
//!
//! * [`lattice`]: wing geometry ([`WingGeometry`]: stations with leading edge, chord, twist;
//!   flat or NACA 4-digit camber; uniform or cosine spacing) or given nodes → [`Lattice`];
//!   vortex rings a quarter panel downstream, control points at 3/4 panel, normals from the
//!   diagonals (Eq. 10);
//! * [`biot_savart`]: straight-segment Biot–Savart with Mook cut-off, Lamb–Oseen or Vatistas
//!   cores; a scalar reference and vectorised, multiversioned, rayon-parallel kernels for
//!   general segments ([`SegmentSet`]) and for ring lattices with shared edges (Eq. 9,
//!   [`biot_savart::RingGrid`]);
//! * [`wake`]: Kutta shedding at the trailing edge, free or prescribed wake, truncation;
//! * [`solver`]: [`Uvlm`], the influence matrix (rebuilt only when the surface deforms), the
//!   boundary condition (Eq. 13), time stepping, the steady solve and symmetry about y = 0;
//! * [`loads`]: unsteady Kutta–Joukowski panel forces, CL / CDi / CM, spanwise lift, ΔCp,
//!   Trefftz-plane drag;
//! * [`flow`]: freestream and traveling gusts (Eqs. 11–12: one-minus-cosine, sharp-edged,
//!   tabulated CSV, arbitrary) behind the [`FlowField`] trait;
//! * [`turbulence`]: continuous turbulence (von Kármán, Dryden; MIL-F-8785C defaults) as a
//!   seeded frozen field across the span ([`TurbulenceField`]), added to an [`Atmosphere`];
//! * [`frequency`]: the solver linearised about a steady state, wake exact in the frequency
//!   domain ([`FrequencyUvlm`]: panel-force amplitudes for harmonic surface motion, for flutter);
//! * [`kinematics`]: prescribed plunge and pitch ([`RigidMotion`]);
//! * [`simulate`]: whole rigid-wing runs ([`run_rigid`], [`simulate_rigid`]) and steady
//!   solutions ([`solve_steady`]), the API behind `nansi run` and `nansi static`.
//!
//! A coupled (aeroelastic) solver drives [`Uvlm`] directly: each step it calls
//! [`Uvlm::set_surface`] with the deformed nodes and their velocities
//! ([`GeometryChange::Deformed`]), [`Uvlm::solve`] (repeatable within a step for
//! sub-iterations), transfers [`Loads::panel_force_n`] applied at
//! [`Loads::application_point_m`] to the structure, and finally [`Uvlm::advance_wake`].
//!
//! Time step: the shedding scheme is consistent when `U dt` equals the chordwise panel length;
//! smaller steps with the same panels overshoot the Wagner function early on (see the tests).
//!
//! ```
//! use nansi_uvlm::*;
//! let wing = WingGeometry::rectangular(8.0, 1.0, 4, 16);
//! let lattice = Lattice::from_geometry(&wing).unwrap();
//! let fs = Freestream::from_alpha(10.0, 5f64.to_radians()).unwrap();
//! let r = Reference::new(fs.velocity_m_s, 8.0, 1.0, [0.25, 0.0, 0.0]).unwrap();
//! let s = solve_steady(&lattice, &UvlmParams::default(), &fs, &r, 50.0).unwrap();
//! assert!((s.coefficients.cl - 0.40).abs() < 0.02);
//! ```
pub mod biot_savart;
pub mod error;
pub mod flow;
pub mod frequency;
pub mod induction;
pub mod kinematics;
pub mod lattice;
pub mod lifting_line;
pub mod loads;
pub mod polar;
pub mod simulate;
pub mod solver;
pub mod stall;
pub mod turbulence;
mod vec3;
pub mod wake;

/// Deterministic numbers in [0, 1) for the unit tests, from `seed` (the LCG of the integration
/// tests' `common::Lcg`, which the unit tests cannot reach).
#[cfg(test)]
pub(crate) fn unit_numbers(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

pub use biot_savart::{CoreModel, CoreRadius, RingGrid, SegmentSet, VortexCore};
pub use error::{Result, UvlmError};
pub use flow::{Abscissa, Atmosphere, FlowField, Freestream, GustProfile, TravelingGust};
pub use frequency::{FrequencyUvlm, SurfaceMotion};
pub use induction::{Evaluator, Induction, InductionParams, Purpose};
pub use kinematics::{RigidMotion, Signal};
pub use lattice::{Camber, Lattice, PanelGeometry, Spacing, Station, WingGeometry};
pub use loads::{Coefficients, Loads, Reference, Spanwise};
pub use polar::{LinearLift, Pchip, Polar, PolarSet};
pub use simulate::{
    run_rigid, run_rigid_from, simulate_rigid, solve_steady, solve_steady_with_stall, RigidHistory,
    RigidRun, SteadyResult, StepRecord,
};
pub use solver::{GeometryChange, Uvlm, UvlmCheckpoint, UvlmParams};
pub use stall::{EffectiveAngle, StallMode, StallModel, StripCorrection};
pub use turbulence::{
    Component, FieldGrid, Severity, SpectrumModel, TurbulenceField, TurbulenceParams,
    TurbulenceSpec,
};
pub use wake::{Wake, WakeModel};
