//! The analyses, one module each, each returning a typed result with its warnings and writing
//! nothing: [`check`], [`modes`], [`statics`] (`nansi static`), [`trim`], [`sweep`] and
//! [`run`] (time marching, which hands every step to a [`RunObserver`] as it is computed, so a
//! writer can save it at once), with [`statistics`] of a run in turbulence. The output folders
//! are written by [`crate::report`].

pub mod check;
pub mod flutter;
mod loads;
pub mod modes;
pub mod run;
pub mod statics;
pub mod statistics;
pub mod sweep;
pub mod sweep_grid;
pub mod trim;

pub use run::{Frame, History, RunObserver, RunResult, RunStop, StepInfo, StopKind};

use crate::case::{invalid, Case};
use crate::error::{Error, Result};

/// Refuses `stall.mode = "circulation"` in a steady analysis (`analysis` names it). That mode
/// scales the bound circulation so that the wake shed in time carries the stall; a steady
/// solution's wake is the uncorrected trailing-edge circulation, so the mode would silently
/// give the loads-mode answer.
pub(crate) fn steady_stall_mode(case: &Case, analysis: &str) -> Result<()> {
    if case
        .stall
        .as_ref()
        .is_some_and(|s| s.mode == nansi_uvlm::StallMode::Circulation)
    {
        return Err(invalid(
            "stall.mode",
            format!("\"circulation\" acts through the wake shed in time and has no steady form: {analysis} needs \"loads\" (nansi run marches to the steady state with it)"),
        )
        .into());
    }
    Ok(())
}

/// Most threads a pool of [`with_threads`] takes. Each is an OS thread with its own stack:
/// 1e5 of them took minutes to start before any work (regression found by fuzzing).
pub const MAX_THREADS: usize = 1024;

/// Runs `f` on a thread pool of `threads` threads, 1 to [`MAX_THREADS`] (`None`: rayon's
/// global pool, one thread per core). The vortex-lattice kernels parallelise with rayon, so
/// this bounds them; a sweep that runs several points at once gives each a share of the cores
/// this way.
pub fn with_threads<R: Send>(threads: Option<usize>, f: impl FnOnce() -> R + Send) -> Result<R> {
    match threads {
        None => Ok(f()),
        Some(n) if n == 0 || n > MAX_THREADS => Err(Error::Threads(format!(
            "threads: 1 to {MAX_THREADS}, got {n}"
        ))),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| Error::Threads(e.to_string()))?;
            Ok(pool.install(f))
        }
    }
}

/// Fails naming the first non-finite number of a result (its key as in `--json`).
pub(crate) fn ensure_finite<T: serde::Serialize>(result: &T) -> Result<()> {
    fn walk(path: &str, v: &toml::Value) -> Option<(String, f64)> {
        match v {
            toml::Value::Float(x) if !x.is_finite() => Some((path.to_string(), *x)),
            toml::Value::Array(a) => a
                .iter()
                .enumerate()
                .find_map(|(i, x)| walk(&format!("{path}[{i}]"), x)),
            toml::Value::Table(t) => t.iter().find_map(|(k, x)| {
                walk(
                    &if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    },
                    x,
                )
            }),
            _ => None,
        }
    }
    // A serialiser that cannot represent the result (none of ours) is no finiteness failure.
    let Ok(v) = toml::Value::try_from(result) else {
        return Ok(());
    };
    match walk("", &v) {
        Some((field, value)) => Err(Error::NotFinite { field, value }),
        None => Ok(()),
    }
}

/// Largest of the values (−∞ for none).
pub(crate) fn max_of(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(f64::NEG_INFINITY, f64::max)
}

/// Smallest of the values (+∞ for none).
pub(crate) fn min_of(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(f64::INFINITY, f64::min)
}
