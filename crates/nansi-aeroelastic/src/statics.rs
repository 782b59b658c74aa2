//! Static aeroelastic equilibrium and trim to 1 g (paper §V.B: the trim solution from which the
//! gust analyses start).
//!
//! The equilibrium is the fixed point `f = A(S(f))` of the nodal aerodynamic loads `f`: `S` is
//! the static beam solution under gravity, point masses and the dead loads `f`
//! ([`nansi_beam::solve_static_from`], warm-started), `A` the steady UVLM on the lattice of that
//! state with a flat wake along the freestream ([`nansi_uvlm::Uvlm::solve_steady`]) and the load
//! transfer of [`crate::map`]. It is iterated with Aitken's dynamic relaxation or IQN-ILS
//! ([`crate::relaxation`]). Treating the
//! aerodynamic loads as dead within each structural solve and updating them at the fixed point
//! makes them follow the deformation exactly at convergence.

use crate::error::{AeroelasticError, Result};
use crate::model::AeroelasticModel;
use crate::relaxation::{relative, Acceleration, Accelerator};
use nalgebra::{Vector3, Vector6};
use nansi_beam::{solve_static, solve_static_from, BeamState, StaticSettings};
use nansi_uvlm::{FlowField, Loads};

/// Controls of the static aeroelastic fixed point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticAeroSettings {
    /// Structural solver controls (load stepping, Newton). Default: the beam crate's default
    /// with a Newton tolerance of 1e-12 instead of 1e-10: Newton stops without a step when the
    /// residual is already below its tolerance, so a structural solve ignores load changes
    /// below it, and that dead band must stay well under [`Self::tolerance`] or Aitken's
    /// sequence cycles at the dead band's level.
    pub beam: StaticSettings,
    /// Convergence when the change of the nodal aerodynamic loads over an iteration, relative to
    /// the loads, is below this \[-\]. Default 1e-9: the lift is then good to about ten digits,
    /// enough for a trim to 1e-8 on top of it.
    pub tolerance: f64,
    /// Iterations before giving up. Default 100 (Aitken usually needs 5–20). The iteration
    /// also gives up earlier, after [`STALL_ITERATIONS`] without a new lowest residual: where
    /// no equilibrium is found (a wing past its structural limit) it stalls, and a speed sweep
    /// should not spend the whole budget on every such speed.
    pub max_iterations: usize,
    /// Update of the load iterate. Default IQN-ILS (measured on the HALE wing at 7°: 10
    /// iterations against Aitken's 16).
    pub acceleration: Acceleration,
    /// Relaxation factor ω₀ of the first update, in (0, 1]. Default 0.5: safe for the very
    /// flexible wings this is for; the accelerator takes over from the second iteration on.
    pub relaxation: f64,
    /// Length \[m\] of the steady flat wake; `None`: 50 × the span of the lattice, where the
    /// closing vortex induces well below 0.1 % of the downwash.
    pub wake_length_m: Option<f64>,
}

impl Default for StaticAeroSettings {
    fn default() -> Self {
        let beam = StaticSettings::default();
        Self {
            beam: StaticSettings {
                newton: nansi_beam::NewtonSettings {
                    tolerance: 1e-12,
                    ..beam.newton
                },
                ..beam
            },
            tolerance: 1e-9,
            max_iterations: 100,
            acceleration: Acceleration::IqnIls { reuse_steps: 0 },
            relaxation: 0.5,
            wake_length_m: None,
        }
    }
}

impl StaticAeroSettings {
    pub(crate) fn validate(&self) -> Result<()> {
        crate::error::positive("statics.tolerance", self.tolerance)?;
        if self.max_iterations == 0 {
            return Err(AeroelasticError::invalid(
                "statics.max_iterations",
                "must be ≥ 1, got 0",
            ));
        }
        if !(self.relaxation > 0.0 && self.relaxation <= 1.0) {
            return Err(AeroelasticError::invalid(
                "statics.relaxation",
                format!("must be in (0, 1], got {}", self.relaxation),
            ));
        }
        if let Some(l) = self.wake_length_m {
            crate::error::positive("statics.wake_length_m", l)?;
        }
        Ok(())
    }
}

/// Fixed-point iterations without a new lowest residual after which the equilibrium is given
/// up ([`StaticAeroSettings::max_iterations`]). IQN-ILS and Aitken reach a new lowest residual
/// every few iterations while they converge; on the HALE wing past its limit (24 m/s at 4° in
/// level flight, the tip 24 m up) the residual settles at 1e-2 with no new lowest after the
/// 26th iteration.
pub const STALL_ITERATIONS: usize = 30;

/// A static aeroelastic equilibrium.
#[derive(Clone, Debug)]
pub struct StaticAeroResult {
    /// Beam state (at rest).
    pub state: BeamState,
    /// Steady aerodynamic loads on the deformed lattice.
    pub loads: Loads,
    /// Those loads on the beam nodes \[N, N m\] (global; see [`crate::map::AeroMap::beam_loads`]).
    pub beam_loads: Vec<Vector6<f64>>,
    /// Fixed-point iterations (structural solves).
    pub iterations: usize,
    /// Newton iterations of the structural solves, all together.
    pub beam_iterations: usize,
    /// Final relative change of the nodal loads \[-\].
    pub residual: f64,
    /// Change of the tip displacement over the last iteration \[m\].
    pub tip_change_m: f64,
    /// Relative load change of every iteration \[-\].
    pub residual_history: Vec<f64>,
}

impl StaticAeroResult {
    /// Total aerodynamic force \[N\] (mirror image included with symmetry), global.
    pub fn force_n(&self) -> [f64; 3] {
        self.loads.total_force_n()
    }
    /// Total lift: the z component of [`Self::force_n`] \[N\].
    pub fn lift_n(&self) -> f64 {
        self.force_n()[2]
    }
}

pub(crate) fn wake_length(
    model: &AeroelasticModel,
    s: &StaticAeroSettings,
    state: &BeamState,
) -> f64 {
    s.wake_length_m.unwrap_or_else(|| {
        let (x, _) = model.map.surface(&model.beam, state);
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[1]), hi.max(p[1]))
            });
        let span = if model.uvlm.symmetry {
            2.0 * hi
        } else {
            hi - lo
        };
        50.0 * span.max(model.map.mean_chord_m())
    })
}

/// Steady UVLM loads on the lattice of `state` (flat wake of `wake_length_m` \[m\]) at time `t`.
pub(crate) fn steady_loads(
    model: &AeroelasticModel,
    state: &BeamState,
    flow: &dyn FlowField,
    wake_length_m: f64,
) -> Result<Loads> {
    let mut uvlm = model.uvlm_for(state)?;
    Ok(uvlm.solve_steady(0.0, flow, wake_length_m)?.clone())
}

/// Loads of the rigid (undeformed) wing: the steady UVLM on the undeformed lattice.
pub fn solve_rigid(
    model: &AeroelasticModel,
    flow: &dyn FlowField,
    settings: &StaticAeroSettings,
) -> Result<Loads> {
    settings.validate()?;
    let state = BeamState::undeformed(&model.beam);
    steady_loads(model, &state, flow, wake_length(model, settings, &state))
}

fn beam_solve(
    model: &AeroelasticModel,
    start: Option<&BeamState>,
    settings: &StaticSettings,
    f: &[Vector6<f64>],
) -> Result<(BeamState, usize)> {
    if let Some(s) = start {
        if let Ok((st, r)) = solve_static_from(&model.beam, s, 1.0, settings, Some(f)) {
            return Ok((st, r.iterations));
        }
    }
    // No start, or the warm start failed: ramp the whole load from the undeformed beam.
    let (st, r) = solve_static(&model.beam, settings, Some(f))?;
    Ok((st, r.iterations))
}

/// Static aeroelastic equilibrium in `flow` (a steady flow: evaluated at t = 0), with gravity
/// and point masses as in the beam model. `start`, if given, must be a static equilibrium of
/// the beam under some loads (a previous solution, e.g. at a nearby angle of attack); without
/// it the iteration starts from the rigid wing's loads on the undeformed beam.
pub fn solve_static_aeroelastic(
    model: &AeroelasticModel,
    flow: &dyn FlowField,
    settings: &StaticAeroSettings,
    start: Option<&BeamState>,
) -> Result<StaticAeroResult> {
    settings.validate()?;
    let undeformed = BeamState::undeformed(&model.beam);
    let mut state = start.cloned();
    let s0 = state.as_ref().unwrap_or(&undeformed);
    let wl = wake_length(model, settings, s0);
    let chord = model.map.mean_chord_m();
    let loads0 = steady_loads(model, s0, flow, wl)?;
    let mut f = model.map.beam_loads(&model.beam, s0, &loads0)?;
    // The loads are a function of the state alone: a structural solve that leaves the state as
    // it was (no load on a symmetric wing, or a warm start already in equilibrium) needs no new
    // vortex-lattice solution.
    let mut known = (s0.clone(), loads0);
    let mut tip = model.tip_displacement(s0);
    let mut acc = Accelerator::new(settings.acceleration, settings.relaxation, chord);
    let mut history = Vec::new();
    let mut beam_iterations = 0;
    // The lowest residual so far and its iteration.
    let mut lowest = (f64::INFINITY, 0);
    for it in 1..=settings.max_iterations {
        let (st, n) = beam_solve(model, state.as_ref(), &settings.beam, &f)?;
        beam_iterations += n;
        let loads = if st == known.0 {
            known.1.clone()
        } else {
            steady_loads(model, &st, flow, wl)?
        };
        let ft = model.map.beam_loads(&model.beam, &st, &loads)?;
        let r: Vec<Vector6<f64>> = ft.iter().zip(&f).map(|(a, b)| a - b).collect();
        let res = relative(&r, &ft, chord);
        let new_tip: Vector3<f64> = model.tip_displacement(&st);
        let tip_change_m = (new_tip - tip).norm();
        tip = new_tip;
        history.push(res);
        if !res.is_finite() {
            return Err(AeroelasticError::NoConvergence {
                analysis: "static aeroelastic equilibrium",
                iterations: it,
                residual: res,
            });
        }
        if res < settings.tolerance {
            return Ok(StaticAeroResult {
                state: st,
                loads,
                beam_loads: ft,
                iterations: it,
                beam_iterations,
                residual: res,
                tip_change_m,
                residual_history: history,
            });
        }
        if res < lowest.0 {
            lowest = (res, it);
        } else if it - lowest.1 >= STALL_ITERATIONS {
            return Err(AeroelasticError::NoConvergence {
                analysis: "static aeroelastic equilibrium (stalled)",
                iterations: it,
                residual: res,
            });
        }
        f = acc.update(&f, &ft);
        known = (st.clone(), loads);
        state = Some(st);
    }
    Err(AeroelasticError::NoConvergence {
        analysis: "static aeroelastic equilibrium",
        iterations: settings.max_iterations,
        residual: *history.last().unwrap_or(&f64::NAN),
    })
}
