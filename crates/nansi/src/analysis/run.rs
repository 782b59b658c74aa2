//! `nansi run`: time marching of a structure, a rigid wing (impulsive start, with the case's
//! gust and prescribed motion) or a coupled wing (from an impulsive start, the static
//! equilibrium or the trim).
//!
//! Each step's history row and a view of the solver state go to a [`RunObserver`] as soon as
//! the step is computed, so a writer saves it at once and a long run loses nothing written when
//! it stops. The returned [`RunResult`] holds the whole history, the reason the run stopped
//! and the final beam state.

use super::loads::{load_values, LoadColumns};
use super::statics::{beam_settings, tip_twist};
use super::statistics::{RunTurbulence, TurbulenceStatistics};
use super::{max_of, min_of};
use crate::case::memory::{check_memory, Analysis};
use crate::case::turbulence::RunExtent;
use crate::case::{invalid, Case, Family, Scheme, StartFrom};
use crate::checkpoint::{Checkpoint, RunCounters, SolverCheckpoint};
use crate::error::{Error, Result};
use crate::model::{
    aero_setup, atmosphere_of, beam_model, coupled_model, flow_of, freestream, level_gravity,
    static_settings,
};
use crate::warning::{PolarRangeCheck, Warning};
use nalgebra::Vector3;
use nansi_aeroelastic::{
    solve_static_aeroelastic, CoupledSimulation, CouplingScheme, DynamicSettings, Start, StopReason,
};
use nansi_beam::{solve_static, BeamModel, BeamState, Dynamics, TimeSettings};
use nansi_uvlm::{run_rigid_from, Reference, RigidRun, Uvlm};
use serde::Serialize;

/// Where a run is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// Step just completed (0: the initial state).
    pub step: usize,
    /// Steps in the run.
    pub steps: usize,
    /// Simulated time [s].
    pub time_s: f64,
    /// Newton iterations (structure) or structural solves (coupled) of the step.
    pub iterations: usize,
}

/// The solver state after a step, for writers of snapshots.
pub enum Frame<'a> {
    /// A structure.
    Structure {
        /// The model.
        model: &'a BeamModel,
        /// Its state.
        state: &'a BeamState,
    },
    /// A rigid wing: the lattice, its circulations, loads and wake.
    RigidWing {
        /// The solver.
        uvlm: &'a Uvlm,
        /// Coefficient references.
        reference: &'a Reference,
    },
    /// A coupled wing.
    Coupled {
        /// The simulation (model, beam state, lattice and wake).
        sim: &'a CoupledSimulation<'a>,
    },
}

/// Receives a run as it is computed.
pub trait RunObserver {
    /// Called once before the first row, with the history's column names.
    fn start(&mut self, columns: &[String]) -> Result<()>;
    /// Called after each step (and, for a structure, once for the initial state) with the
    /// history row. An error stops the run and is returned by it.
    fn record(&mut self, info: &StepInfo, row: &[f64], frame: &Frame<'_>) -> Result<()>;
    /// A warning, when it arises.
    fn warning(&mut self, _warning: &Warning) {}
    /// Asked after each step: `true` ends the run cleanly as [`StopKind::Interrupted`].
    fn stop_requested(&self) -> bool {
        false
    }
    /// Asked after each step: `true` has a [`Checkpoint`] built and handed to
    /// [`RunObserver::save_checkpoint`]. One is also built when a stop is requested.
    fn checkpoint_due(&mut self, _info: &StepInfo) -> bool {
        false
    }
    /// Saves a checkpoint (the observer may set [`Checkpoint::observer`] first). It is taken at
    /// a step boundary and changes nothing in the run.
    fn save_checkpoint(&mut self, _checkpoint: &mut Checkpoint) -> Result<()> {
        Ok(())
    }
}

/// An observer that keeps nothing (the result still holds the history).
pub struct Silent;

impl RunObserver for Silent {
    fn start(&mut self, _columns: &[String]) -> Result<()> {
        Ok(())
    }
    fn record(&mut self, _info: &StepInfo, _row: &[f64], _frame: &Frame<'_>) -> Result<()> {
        Ok(())
    }
}

/// A time history: named columns, one row per recorded instant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct History {
    /// Column names with units (`t_s`, `tip_uz_m`, `CL`, `root_shear_N`, ...), as in
    /// history.csv.
    pub columns: Vec<String>,
    /// Rows, in time order.
    pub rows: Vec<Vec<f64>>,
}

impl History {
    /// One column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| *c == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }
}

/// Why a run ended, in one word (the `stop_reason` of every summary).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopKind {
    /// Every requested step was taken.
    Completed,
    /// Stopped by the user (Ctrl-C, SIGTERM, a callback).
    Interrupted,
    /// The motion ran away or became non-finite.
    Diverged,
    /// A coupled step did not converge and `stop_on_nonconvergence` is set.
    NotConverged,
    /// A solver failed (a singular Jacobian, a Newton that did not converge).
    SolverFailed,
}

/// Why a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunStop {
    /// All requested steps were taken.
    pub completed: bool,
    /// In one word.
    pub kind: StopKind,
    /// In words.
    pub reason: String,
}

impl RunStop {
    fn new(kind: StopKind, reason: impl Into<String>) -> Self {
        Self {
            completed: kind == StopKind::Completed,
            kind,
            reason: reason.into(),
        }
    }
}

/// The summary of a structure's time march.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BeamRunSummary {
    /// `"dynamics"`.
    pub analysis: &'static str,
    /// Case name.
    pub case: String,
    /// Steps taken.
    pub steps_completed: usize,
    /// Steps asked for.
    pub steps_requested: usize,
    /// Time reached [s].
    pub final_time_s: f64,
    /// Why the run ended, in one word.
    pub stop_reason: StopKind,
    /// Why the run ended, in words.
    pub stop_detail: String,
    /// Time step [s].
    pub dt_s: f64,
    /// α of the time integrator.
    pub alpha: f64,
    /// Largest tip u_z [m].
    pub tip_uz_max_m: f64,
    /// Smallest tip u_z [m].
    pub tip_uz_min_m: f64,
    /// Wall time of the march [s].
    pub wall_time_s: f64,
}

/// The summary of a rigid wing's run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WingRunSummary {
    /// `"unsteady aerodynamics (rigid wing)"`.
    pub analysis: &'static str,
    /// Case name.
    pub case: String,
    /// Steps taken.
    pub steps_completed: usize,
    /// Steps asked for.
    pub steps_requested: usize,
    /// Time step [s].
    pub dt_s: f64,
    /// Why the run ended, in one word.
    pub stop_reason: StopKind,
    /// Why the run ended, in words.
    pub stop_detail: String,
    /// Last lift coefficient.
    #[serde(rename = "CL")]
    pub cl: f64,
    /// Last induced drag coefficient.
    #[serde(rename = "CDi")]
    pub cdi: f64,
    /// Last pitching moment coefficient.
    #[serde(rename = "CM")]
    pub cm: f64,
    /// Largest lift coefficient.
    #[serde(rename = "CL_max")]
    pub cl_max: f64,
    /// Smallest lift coefficient.
    #[serde(rename = "CL_min")]
    pub cl_min: f64,
    /// Vortex rings on the surface.
    pub panels: usize,
    /// `"Free"` or `"Prescribed"`.
    pub wake_model: String,
    /// Wall time [s], the turbulence field's generation included.
    pub wall_time_s: f64,
}

/// The summary of a coupled run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoupledRunSummary {
    /// `"coupled beam + UVLM time marching"`.
    pub analysis: &'static str,
    /// Case name.
    pub case: String,
    /// Angle of attack flown [deg] (the trim angle when starting from the trim).
    pub alpha_deg: f64,
    /// How the run started.
    pub start: StartFrom,
    /// Coupling scheme.
    pub scheme: Scheme,
    /// Time step [s].
    pub dt_s: f64,
    /// Steps asked for.
    pub steps_requested: usize,
    /// Steps taken.
    pub steps_completed: usize,
    /// Time reached [s].
    pub final_time_s: f64,
    /// Why the run ended, in one word.
    pub stop_reason: StopKind,
    /// Why the run ended, in words.
    pub stop_detail: String,
    /// Steps whose sub-iterations did not converge.
    pub nonconverged_steps: usize,
    /// Mean structural solves per step.
    pub mean_subiterations: f64,
    /// Vortex rings on the surface.
    pub panels: usize,
    /// Wake rows kept.
    pub wake_rows_max: usize,
    /// Wake rows that roll up (`[wake] free_rows`; the rows behind move with the flow field);
    /// `None` (null): every row.
    pub wake_free_rows: Option<usize>,
    /// Share of the wall time in structural solves.
    pub time_fraction_structure: f64,
    /// Share in lattice updates, aerodynamic solves and load transfer.
    pub time_fraction_aero_solve: f64,
    /// Share in the wake update.
    pub time_fraction_wake: f64,
    /// Largest tip u_z [m].
    pub tip_uz_max_m: f64,
    /// Smallest tip u_z [m].
    pub tip_uz_min_m: f64,
    /// Largest |tip u_x| (in plane) [m].
    pub tip_ux_max_abs_m: f64,
    /// Largest |tip twist| [deg].
    pub tip_twist_max_abs_deg: f64,
    /// 5 % of the beam length [m]: the paper's failure criterion is a "significant" in-plane
    /// tip deflection.
    pub in_plane_threshold_m: f64,
    /// When |tip u_x| first exceeded the threshold [s].
    pub time_in_plane_exceeds_threshold_s: Option<f64>,
    /// Wall time [s], the turbulence field's generation included.
    pub wall_time_s: f64,
}

/// The summary of any run.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum RunSummary {
    /// A structure.
    Structure(BeamRunSummary),
    /// A rigid wing.
    RigidWing(WingRunSummary),
    /// A coupled wing.
    Coupled(CoupledRunSummary),
}

impl RunSummary {
    /// Steps taken (before a resume included).
    pub fn steps_completed(&self) -> usize {
        match self {
            RunSummary::Structure(s) => s.steps_completed,
            RunSummary::RigidWing(s) => s.steps_completed,
            RunSummary::Coupled(s) => s.steps_completed,
        }
    }

    fn set_stop(&mut self, stop: &RunStop) {
        let (kind, detail) = match self {
            RunSummary::Structure(s) => (&mut s.stop_reason, &mut s.stop_detail),
            RunSummary::RigidWing(s) => (&mut s.stop_reason, &mut s.stop_detail),
            RunSummary::Coupled(s) => (&mut s.stop_reason, &mut s.stop_detail),
        };
        *kind = stop.kind;
        *detail = stop.reason.clone();
    }
}

/// A run that took every step but whose results are not finite did not succeed.
fn finite_or_diverged(mut summary: RunSummary, stop: RunStop) -> (RunSummary, RunStop) {
    if !stop.completed {
        return (summary, stop);
    }
    match super::ensure_finite(&summary) {
        Err(Error::NotFinite { field, value }) => {
            let stop = RunStop::new(
                StopKind::Diverged,
                format!("the result {field} is not finite ({value})"),
            );
            summary.set_stop(&stop);
            (summary, stop)
        }
        _ => (summary, stop),
    }
}

/// A finished (or stopped) run.
pub struct RunResult {
    /// What `--json` prints and summary.json holds.
    pub summary: RunSummary,
    /// Every row of history.csv.
    pub history: History,
    /// Why it ended.
    pub stop: RunStop,
    /// Warnings, in the order they arose.
    pub warnings: Vec<Warning>,
    /// The beam model and its state at the end (structure and coupled runs).
    pub final_beam: Option<(BeamModel, BeamState)>,
    /// The loads at the root at the end, inertia included (structure and coupled runs).
    pub final_root_load: Option<nansi_beam::SectionLoad>,
    /// Statistics of the loads and the input of a run in `[turbulence]`.
    pub turbulence: Option<TurbulenceStatistics>,
}

/// Collects the history and warnings, forwards them to the observer, and builds checkpoints.
struct Recorder<'o> {
    history: History,
    warnings: Vec<Warning>,
    range: PolarRangeCheck,
    warned_nonconverged: bool,
    observer: &'o mut dyn RunObserver,
    /// The case as canonical TOML, for checkpoints.
    case: String,
    /// Wall time before the checkpoint resumed from [s], and the clock since.
    wall_before_s: f64,
    clock: std::time::Instant,
}

impl<'o> Recorder<'o> {
    fn new(
        case: &Case,
        columns: Vec<String>,
        observer: &'o mut dyn RunObserver,
        from: Option<&Checkpoint>,
    ) -> Result<Self> {
        observer.start(&columns)?;
        let mut rec = Self {
            history: History {
                columns,
                rows: Vec::new(),
            },
            warnings: Vec::new(),
            range: PolarRangeCheck::default(),
            warned_nonconverged: false,
            observer,
            case: case.identity()?,
            wall_before_s: 0.0,
            clock: std::time::Instant::now(),
        };
        if let Some(c) = from {
            rec.history.rows.clone_from(&c.run.rows);
            rec.warnings = c.warnings()?;
            rec.range.warned = c.run.polar_warned;
            rec.warned_nonconverged = c.run.nonconverged_warned;
            rec.wall_before_s = c.run.wall_time_s;
        }
        Ok(rec)
    }

    /// The time a run's turbulence field took to generate, counted in its wall time (found
    /// by fuzzing: 8 minutes of generation were recorded nowhere), and, on a `fresh` start
    /// (not a resume, whose warnings are the checkpoint's), its warnings.
    fn start_turbulence(&mut self, turbulence: &Option<RunTurbulence>, fresh: bool) {
        if let Some(t) = turbulence {
            self.wall_before_s += t.generation_s();
        }
        if fresh {
            for w in RunTurbulence::warnings(turbulence) {
                self.warn(Some(w));
            }
        }
    }

    /// Wall time of the run, before a resume included [s].
    fn wall_time_s(&self) -> f64 {
        self.wall_before_s + self.clock.elapsed().as_secs_f64()
    }

    /// At the end of a step: a checkpoint if the observer wants one or a stop was requested.
    fn step_done(
        &mut self,
        info: &StepInfo,
        solver: impl FnOnce() -> SolverCheckpoint,
    ) -> Result<()> {
        if !(self.observer.checkpoint_due(info) || self.observer.stop_requested()) {
            return Ok(());
        }
        let warnings_json = serde_json::to_string(&self.warnings)
            .map_err(|e| Error::Checkpoint(format!("warnings: {e}")))?;
        let run = RunCounters {
            rows: self.history.rows.clone(),
            warnings_json,
            polar_warned: self.range.warned,
            nonconverged_warned: self.warned_nonconverged,
            wall_time_s: self.wall_time_s(),
        };
        let mut c = Checkpoint::new(self.case.clone(), info.step, info.time_s, run, solver());
        self.observer.save_checkpoint(&mut c)
    }

    fn record(&mut self, info: StepInfo, row: Vec<f64>, frame: &Frame<'_>) -> Result<()> {
        self.observer.record(&info, &row, frame)?;
        self.history.rows.push(row);
        Ok(())
    }

    fn warn(&mut self, w: Option<Warning>) {
        if let Some(w) = w {
            self.observer.warning(&w);
            self.warnings.push(w);
        }
    }

    fn column(&self, name: &str) -> Vec<f64> {
        self.history.column(name).unwrap_or_default()
    }
}

/// The history's column names: the fixed ones, then the load columns.
fn names(fixed: &[&str], loads: Vec<String>) -> Vec<String> {
    fixed.iter().map(|c| c.to_string()).chain(loads).collect()
}

/// The reference of a coupled run's CL at `state`: the area of
/// [`crate::model::reference_area_m2`] (the undeformed planform unless the case says
/// otherwise, mirror image included with symmetry, as the lift is), the mean chord, the
/// freestream's lift direction.
fn cl_reference(
    case: &Case,
    m: &nansi_aeroelastic::AeroelasticModel,
    fs: &nansi_uvlm::Freestream,
    state: &BeamState,
) -> Result<Reference> {
    Ok(Reference::new(
        fs.velocity_m_s,
        crate::model::reference_area_m2(case, m, state)?,
        m.map.mean_chord_m(),
        [0.0; 3],
    )?)
}

/// Runs the case's `[dynamics]`, handing each step to `observer`.
pub fn run(case: &Case, observer: &mut dyn RunObserver) -> Result<RunResult> {
    run_from(case, None, observer)
}

/// Goes on with a run of `case` from `checkpoint` (a run of the same case, refused
/// otherwise): the history and the final state are bitwise those of the run had it not
/// stopped. The result's history holds the rows before the checkpoint too; the observer is
/// handed only the steps after it.
pub fn resume(
    case: &Case,
    checkpoint: &Checkpoint,
    observer: &mut dyn RunObserver,
) -> Result<RunResult> {
    checkpoint.check_case(case)?;
    run_from(case, Some(checkpoint), observer)
}

fn run_from(
    case: &Case,
    from: Option<&Checkpoint>,
    observer: &mut dyn RunObserver,
) -> Result<RunResult> {
    case.validate_controls()?;
    check_memory(case, Analysis::Run)?;
    match case.family()? {
        Family::Structure => run_structure(case, from, observer),
        Family::RigidWing => run_wing(case, from, observer),
        Family::Coupled => run_coupled(case, from, observer),
    }
}

/// A time in a summary as the step count gives it: the sum of steps carries rounding
/// (0.1 + 0.2 = 0.30000000000000004), 12 significant digits do not.
fn step_time(t: f64) -> f64 {
    format!("{t:.11e}").parse().unwrap_or(t)
}

fn wrong_family() -> Error {
    Error::Checkpoint("it is of another kind of run than the case's".into())
}

/// The model with every load at its value at t = 0 and no history, for a static start.
fn loads_at_t0(model: &BeamModel) -> BeamModel {
    let mut at_t0 = model.clone();
    for l in &mut at_t0.point_loads {
        let f = l.history.at(0.0);
        l.force *= f;
        l.moment *= f;
        l.history = Default::default();
    }
    for l in &mut at_t0.distributed_loads {
        let f = l.history.at(0.0);
        l.force *= f;
        l.moment *= f;
        l.history = Default::default();
    }
    at_t0
}

fn run_structure(
    case: &Case,
    from: Option<&Checkpoint>,
    observer: &mut dyn RunObserver,
) -> Result<RunResult> {
    let model = beam_model(case)?;
    let spec = case
        .dynamics
        .as_ref()
        .ok_or_else(|| invalid("dynamics", "missing [dynamics] table (dt_s, t_end_s)"))?;
    let (dt, steps) = case.time_steps()?;
    let settings = TimeSettings {
        alpha: spec.alpha,
        iterate: spec.iterate,
        ..Default::default()
    };
    let mut dynamics = match from.map(|c| &c.solver) {
        Some(SolverCheckpoint::Structure(d)) => Dynamics::resume(&model, settings, d)?,
        Some(_) => return Err(wrong_family()),
        None => {
            let start = if spec.start_from_static {
                solve_static(&loads_at_t0(&model), &beam_settings(case), None)?.0
            } else {
                BeamState::undeformed(&model)
            };
            Dynamics::new(&model, start, 0.0, settings, None)?
        }
    };
    let columns = [
        "t_s",
        "tip_ux_m",
        "tip_uy_m",
        "tip_uz_m",
        "tip_twist_deg",
        "newton_iterations",
        "scaled_residual",
        "kinetic_J",
        "strain_J",
    ];
    let loads = LoadColumns::new(case);
    let mut rec = Recorder::new(case, names(&columns, loads.names()), observer, from)?;
    let row = |d: &Dynamics, it: usize, res: f64| -> Result<Vec<f64>> {
        let tip = *d.state.u.last().unwrap_or(&Vector3::zeros());
        let twist = tip_twist(&model, &d.state).to_degrees();
        let (k, s) = d.state.energy(&model);
        let mut row = vec![d.time, tip.x, tip.y, tip.z, twist, it as f64, res, k, s];
        row.extend(load_values(&d.section_loads(None, loads.stations_m())?));
        Ok(row)
    };
    let info = |step: usize, time_s: f64, iterations: usize| StepInfo {
        step,
        steps,
        time_s,
        iterations,
    };
    let mut completed = from.map_or(0, |c| c.step);
    if from.is_none() {
        rec.record(
            info(0, dynamics.time, 0),
            row(&dynamics, 0, 0.0)?,
            &Frame::Structure {
                model: &model,
                state: &dynamics.state,
            },
        )?;
    }
    let mut stop = RunStop::new(StopKind::Completed, "reached t_end_s");
    for step in completed + 1..=steps {
        match dynamics.step(dt, None) {
            Ok(rep) => {
                let i = info(step, dynamics.time, rep.iterations);
                rec.record(
                    i,
                    row(&dynamics, rep.iterations, rep.residual)?,
                    &Frame::Structure {
                        model: &model,
                        state: &dynamics.state,
                    },
                )?;
                rec.step_done(&i, || SolverCheckpoint::Structure(dynamics.checkpoint()))?;
                completed = step;
                if rec.observer.stop_requested() && step < steps {
                    stop = RunStop::new(
                        StopKind::Interrupted,
                        format!("interrupted at t = {:.6} s", dynamics.time),
                    );
                    break;
                }
            }
            Err(e) => {
                stop = RunStop::new(
                    StopKind::SolverFailed,
                    format!("stopped at t = {:.6} s: {e}", dynamics.time),
                );
                break;
            }
        }
    }
    let uz = rec.column("tip_uz_m");
    let summary = RunSummary::Structure(BeamRunSummary {
        analysis: "dynamics",
        case: case.case.name.clone(),
        steps_completed: completed,
        steps_requested: steps,
        final_time_s: step_time(dynamics.time),
        stop_reason: stop.kind,
        stop_detail: stop.reason.clone(),
        dt_s: step_time(dt),
        alpha: spec.alpha,
        tip_uz_max_m: max_of(uz.iter().copied()),
        tip_uz_min_m: min_of(uz.iter().copied()),
        wall_time_s: rec.wall_time_s(),
    });
    let state = dynamics.state.clone();
    let root = dynamics.section_loads(None, &[0.0])?.pop();
    let (summary, stop) = finite_or_diverged(summary, stop);
    Ok(RunResult {
        summary,
        history: rec.history,
        stop,
        warnings: rec.warnings,
        final_beam: Some((model, state)),
        final_root_load: root,
        turbulence: None,
    })
}

fn run_wing(
    case: &Case,
    from: Option<&Checkpoint>,
    observer: &mut dyn RunObserver,
) -> Result<RunResult> {
    let s = aero_setup(case)?;
    let (dt, steps) = case.time_steps()?;
    let extent = RunExtent {
        nodes: s.lattice.nodes(),
        chord_m: s.reference.chord_m,
        speed_m_s: s.freestream.speed_m_s(),
        dt_s: dt,
        steps,
        wake_rows: s.params.max_wake_rows,
    };
    let turbulence = RunTurbulence::of(case, &extent)?;
    let atmosphere = RunTurbulence::add_to(&turbulence, s.atmosphere.clone());
    let columns = [
        "t_s",
        "CL",
        "CDi",
        "CM",
        "lift_N",
        "drag_N",
        "Fx_N",
        "Fy_N",
        "Fz_N",
        "gust_at_origin_m_s",
    ];
    let resume_at = match from {
        Some(c) => match &c.solver {
            SolverCheckpoint::RigidWing(u) => Some((c.step, &**u)),
            _ => return Err(wrong_family()),
        },
        None => None,
    };
    let mut rec = Recorder::new(case, names(&columns, Vec::new()), observer, from)?;
    rec.start_turbulence(&turbulence, from.is_none());
    let run = RigidRun {
        lattice: s.lattice.clone(),
        params: s.params,
        motion: s.motion.clone(),
        dt_s: dt,
        steps,
        reference: s.reference,
        stall: s.stall.clone(),
    };
    let mut failure: Option<Error> = None;
    let result = run_rigid_from(&run, &atmosphere, resume_at, |r, u| {
        let c = r.coefficients;
        let gust_w = nansi_uvlm::FlowField::velocity(&atmosphere, [0.0; 3], r.t_s)[2]
            - s.freestream.velocity_m_s[2];
        let f = r.force_n;
        let row = vec![
            r.t_s, c.cl, c.cdi, c.cm, c.lift_n, c.drag_n, f[0], f[1], f[2], gust_w,
        ];
        let info = StepInfo {
            step: r.step,
            steps,
            time_s: r.t_s,
            iterations: 0,
        };
        let frame = Frame::RigidWing {
            uvlm: u,
            reference: &s.reference,
        };
        if let Err(e) = rec.record(info, row, &frame) {
            failure = Some(e);
            return false;
        }
        let w = rec.range.check(u.stall_strips(), s.stall.as_ref());
        rec.warn(w);
        if let Err(e) = rec.step_done(&info, || {
            SolverCheckpoint::RigidWing(Box::new(u.checkpoint()))
        }) {
            failure = Some(e);
            return false;
        }
        !rec.observer.stop_requested()
    });
    if let Some(e) = failure {
        return Err(e);
    }
    let done = rec.history.rows.len();
    let stop = match &result {
        Ok(_) if done == steps => RunStop::new(StopKind::Completed, "reached the last step"),
        Ok(_) => RunStop::new(
            StopKind::Interrupted,
            format!("interrupted after {done} steps"),
        ),
        Err(e) => RunStop::new(
            StopKind::SolverFailed,
            format!("stopped at step {}: {e}", done + 1),
        ),
    };
    let cl = rec.column("CL");
    let last = |name: &str| rec.column(name).last().copied().unwrap_or(f64::NAN);
    let summary = RunSummary::RigidWing(WingRunSummary {
        analysis: "unsteady aerodynamics (rigid wing)",
        case: case.case.name.clone(),
        steps_completed: done,
        steps_requested: steps,
        dt_s: step_time(dt),
        stop_reason: stop.kind,
        stop_detail: stop.reason.clone(),
        cl: last("CL"),
        cdi: last("CDi"),
        cm: last("CM"),
        cl_max: max_of(cl.iter().copied()),
        cl_min: min_of(cl.iter().copied()),
        panels: s.lattice.panel_count(),
        wake_model: format!("{:?}", s.params.wake_model),
        wall_time_s: rec.wall_time_s(),
    });
    let (summary, stop) = finite_or_diverged(summary, stop);
    Ok(RunResult {
        summary,
        turbulence: turbulence.and_then(|t| t.statistics(&rec.history, dt)),
        history: rec.history,
        stop,
        warnings: rec.warnings,
        final_beam: None,
        final_root_load: None,
    })
}

fn run_coupled(
    case: &Case,
    from: Option<&Checkpoint>,
    observer: &mut dyn RunObserver,
) -> Result<RunResult> {
    let mut m = coupled_model(case)?;
    let f = flow_of(case)?;
    let (dt, steps) = case.time_steps()?;
    let c = &case.coupling;
    let scheme = match c.scheme {
        Scheme::SubIterations => CouplingScheme::SubIterations,
        Scheme::OnePass => CouplingScheme::OnePass,
    };
    let resume_at = match from.map(|c| &c.solver) {
        Some(SolverCheckpoint::Coupled {
            sim,
            alpha_deg,
            gravity_m_s2,
        }) => Some((sim, *alpha_deg, *gravity_m_s2)),
        Some(_) => return Err(wrong_family()),
        None => None,
    };
    let (start, alpha_deg) = match (c.start, resume_at) {
        (_, Some((_, alpha_deg, g))) => {
            m.beam.gravity = Vector3::from(g);
            (None, alpha_deg)
        }
        (StartFrom::Impulsive, None) => {
            level_gravity(&mut m, case, f.alpha_deg)?;
            (
                Some(Start::Impulsive(BeamState::undeformed(&m.beam))),
                f.alpha_deg,
            )
        }
        (StartFrom::Static, None) => {
            level_gravity(&mut m, case, f.alpha_deg)?;
            let fs = freestream(case, f.alpha_deg)?;
            let r = solve_static_aeroelastic(&m, &fs, &static_settings(case), None)?;
            (Some(Start::Steady(r.state)), f.alpha_deg)
        }
        (StartFrom::Trim, None) => {
            let t = super::trim::trim_state(case)?;
            m.beam.gravity = Vector3::from(t.result.gravity_m_s2);
            let eq = t.result.equilibrium.ok_or_else(|| {
                invalid(
                    "trim.flexible",
                    "a run from the trim needs the flexible trim",
                )
            })?;
            (Some(Start::Steady(eq.state)), t.result.alpha_trim_deg)
        }
    };
    let fs = freestream(case, alpha_deg)?;
    let nodes = m.map.surface(&m.beam, &BeamState::undeformed(&m.beam)).0;
    let turbulence = RunTurbulence::of(
        case,
        &RunExtent {
            nodes: &nodes,
            chord_m: m.map.mean_chord_m(),
            speed_m_s: fs.speed_m_s(),
            dt_s: dt,
            steps,
            wake_rows: m.uvlm.max_wake_rows,
        },
    )?;
    let atmosphere =
        RunTurbulence::add_to(&turbulence, atmosphere_of(case, fs, m.map.mean_chord_m())?);
    let mut settings = DynamicSettings {
        dt_s: dt,
        scheme,
        tolerance: c.tolerance,
        max_subiterations: c.max_subiterations,
        relaxation: c.relaxation,
        stop_on_nonconvergence: c.stop_on_nonconvergence,
        runaway_lengths: c.runaway_lengths,
        ..DynamicSettings::default()
    };
    if let Some(d) = &case.dynamics {
        settings.beam.alpha = d.alpha;
        settings.beam.iterate = d.iterate;
    }
    let gravity_m_s2 = [m.beam.gravity.x, m.beam.gravity.y, m.beam.gravity.z];
    let flow = Box::new(atmosphere);
    let mut sim = match (start, resume_at) {
        (_, Some((cp, ..))) => CoupledSimulation::resume(&m, flow, settings, cp)?,
        (Some(start), None) => CoupledSimulation::new(&m, flow, start, 0.0, settings)?,
        (None, None) => return Err(invalid("coupling.start", "no start state").into()),
    };
    let columns = [
        "t_s",
        "tip_ux_m",
        "tip_uy_m",
        "tip_uz_m",
        "tip_twist_deg",
        "lift_N",
        "CL",
        "Fx_N",
        "Fz_N",
        "subiterations",
        "coupling_residual",
        "converged",
        "newton_iterations",
    ];
    let loads = LoadColumns::new(case);
    let mut rec = Recorder::new(case, names(&columns, loads.names()), observer, from)?;
    rec.start_turbulence(&turbulence, from.is_none());
    let follows_deformation = crate::model::reference_follows_deformation(case);
    let mut reference = cl_reference(case, &m, &fs, sim.state())?;
    let mut failure: Option<Error> = None;
    let t_end = steps as f64 * dt;
    let run = sim.run(t_end, |r, s| {
        let tip = r.tip_displacement_m;
        let loads_and_reference = s
            .section_loads(loads.stations_m())
            .map_err(Error::from)
            .and_then(|l| {
                if follows_deformation {
                    reference = cl_reference(case, &m, &fs, s.state())?;
                }
                Ok(l)
            });
        let section = match loads_and_reference {
            Ok(v) => v,
            Err(e) => {
                failure = Some(e);
                return false;
            }
        };
        let mut row = vec![
            r.time_s,
            tip[0],
            tip[1],
            tip[2],
            r.tip_twist_rad.to_degrees(),
            crate::model::lift_n(r.force_n, alpha_deg),
            s.loads().coefficients(&reference).cl,
            r.force_n[0],
            r.force_n[2],
            r.subiterations as f64,
            r.residual,
            if r.converged { 1.0 } else { 0.0 },
            r.newton_iterations as f64,
        ];
        row.extend(load_values(&section));
        let info = StepInfo {
            step: r.step,
            steps,
            time_s: r.time_s,
            iterations: r.subiterations,
        };
        if let Err(e) = rec.record(info, row, &Frame::Coupled { sim: s }) {
            failure = Some(e);
            return false;
        }
        if !r.converged && !rec.warned_nonconverged {
            rec.warned_nonconverged = true;
            rec.warn(Some(Warning::StepNotConverged {
                step: r.step,
                time_s: r.time_s,
                residual: r.residual,
            }));
        }
        let w = rec
            .range
            .check(s.uvlm().stall_strips(), s.model().stall.as_ref());
        rec.warn(w);
        let checkpoint = || SolverCheckpoint::Coupled {
            sim: Box::new(s.checkpoint()),
            alpha_deg,
            gravity_m_s2,
        };
        if let Err(e) = rec.step_done(&info, checkpoint) {
            failure = Some(e);
            return false;
        }
        !rec.observer.stop_requested()
    });
    if let Some(e) = failure {
        return Err(e);
    }
    let (fs_, fa, fw) = run.timing.fractions();
    let stop = match &run.stop {
        StopReason::Completed => RunStop::new(StopKind::Completed, "reached t_end"),
        StopReason::Cancelled => RunStop::new(
            StopKind::Interrupted,
            format!("interrupted at t = {:.4} s", sim.time_s()),
        ),
        StopReason::NotConverged { step, residual } => RunStop::new(
            StopKind::NotConverged,
            format!("step {step} did not converge (residual {residual:.2e})"),
        ),
        StopReason::Diverged { time_s, reason } => RunStop::new(
            StopKind::Diverged,
            format!("diverged at t = {time_s:.4} s: {reason}"),
        ),
    };
    let in_plane_threshold = 0.05 * m.beam.mesh.length();
    let (t, ux, uz, twist) = (
        rec.column("t_s"),
        rec.column("tip_ux_m"),
        rec.column("tip_uz_m"),
        rec.column("tip_twist_deg"),
    );
    let abs_max = |v: &[f64]| v.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let summary = RunSummary::Coupled(CoupledRunSummary {
        analysis: "coupled beam + UVLM time marching",
        case: case.case.name.clone(),
        alpha_deg,
        start: c.start,
        scheme: c.scheme,
        dt_s: step_time(dt),
        steps_requested: steps,
        steps_completed: run.steps,
        final_time_s: step_time(sim.time_s()),
        stop_reason: stop.kind,
        stop_detail: stop.reason.clone(),
        nonconverged_steps: run.nonconverged_steps,
        mean_subiterations: run.mean_subiterations,
        panels: m.map.chordwise_panels() * m.map.spanwise_panels(),
        wake_rows_max: m.uvlm.max_wake_rows,
        wake_free_rows: m.uvlm.free_wake_rows,
        time_fraction_structure: fs_,
        time_fraction_aero_solve: fa,
        time_fraction_wake: fw,
        tip_uz_max_m: max_of(uz.iter().copied()),
        tip_uz_min_m: min_of(uz.iter().copied()),
        tip_ux_max_abs_m: abs_max(&ux),
        tip_twist_max_abs_deg: abs_max(&twist),
        in_plane_threshold_m: in_plane_threshold,
        time_in_plane_exceeds_threshold_s: t
            .iter()
            .zip(&ux)
            .find(|(_, u)| u.abs() > in_plane_threshold)
            .map(|(t, _)| step_time(*t)),
        wall_time_s: rec.wall_time_s(),
    });
    let state = sim.state().clone();
    let root = sim.section_loads(&[0.0])?.pop();
    drop(sim);
    let beam = m.beam.clone();
    let (summary, stop) = finite_or_diverged(summary, stop);
    Ok(RunResult {
        summary,
        turbulence: turbulence.and_then(|t| t.statistics(&rec.history, dt)),
        history: rec.history,
        stop,
        warnings: rec.warnings,
        final_beam: Some((beam, state)),
        final_root_load: root,
    })
}
