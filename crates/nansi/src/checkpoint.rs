//! Checkpoints of `nansi run`: the complete state of a run after a step, from which
//! [`crate::analysis::run::resume`] goes on bitwise as if the run had not stopped.
//!
//! A checkpoint holds the solver state (beam integrator with its kept Jacobian, vortex lattice
//! and wake, coupling accelerator), the history and warnings so far, the run's counters, the
//! case it belongs to (as canonical TOML, so a resume of another case is refused) and opaque
//! bytes of the output writer. The run loop builds it; the caller's [`RunObserver`] decides
//! when and where it is saved.
//!
//! File layout (little-endian): the 8 bytes `NANSICKP`, the format version (u32), the payload
//! length (u64), the payload's CRC-32 (u32, IEEE), then the payload: the [`Checkpoint`] in the
//! postcard serde format (floats as their 8 bytes, so the state is exact). [`Checkpoint::save`]
//! writes a temporary file, syncs it and renames it over the old one, so a process killed at
//! any moment leaves either the old or the new checkpoint, never a torn one.
//!
//! [`RunObserver`]: crate::analysis::run::RunObserver

use crate::error::{Error, Result};
use crate::warning::Warning;
use nansi_aeroelastic::CoupledCheckpoint;
use nansi_beam::DynamicsCheckpoint;
use nansi_uvlm::UvlmCheckpoint;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// The checkpoint format this build writes and reads (2: the wake's drifting frame and shed
/// count).
pub const FORMAT_VERSION: u32 = 2;

const MAGIC: &[u8; 8] = b"NANSICKP";
const HEADER: usize = 8 + 4 + 8 + 4;

/// The solver part of a checkpoint, by family.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) enum SolverCheckpoint {
    Structure(DynamicsCheckpoint),
    /// Taken after the step's solve, before its wake advance (as the step's record).
    RigidWing(Box<UvlmCheckpoint>),
    Coupled {
        sim: Box<CoupledCheckpoint>,
        /// The start's outcome: angle of attack flown [deg] and gravity [m/s²] (the trim's),
        /// so a resume need not solve the start again.
        alpha_deg: f64,
        gravity_m_s2: [f64; 3],
    },
}

/// The run's own state besides the solver's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct RunCounters {
    pub(crate) rows: Vec<Vec<f64>>,
    /// The warnings so far as JSON (they are internally tagged, which postcard cannot read).
    pub(crate) warnings_json: String,
    pub(crate) polar_warned: bool,
    pub(crate) nonconverged_warned: bool,
    /// Wall time of the run up to the checkpoint [s].
    pub(crate) wall_time_s: f64,
}

/// The state of a run after a step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The case, as canonical TOML with its data files ([`crate::Case::identity`]).
    case: String,
    /// Step just completed (from 1).
    pub step: usize,
    /// Simulated time [s].
    pub time_s: f64,
    pub(crate) run: RunCounters,
    pub(crate) solver: SolverCheckpoint,
    /// Opaque state of the output writer (the report's VTK frame list and plot snapshots), set
    /// by the observer before it saves; empty otherwise.
    pub observer: Vec<u8>,
}

fn bad(what: impl std::fmt::Display) -> Error {
    Error::Checkpoint(what.to_string())
}

impl Checkpoint {
    pub(crate) fn new(
        case: String,
        step: usize,
        time_s: f64,
        run: RunCounters,
        solver: SolverCheckpoint,
    ) -> Self {
        Self {
            case,
            step,
            time_s,
            run,
            solver,
            observer: Vec::new(),
        }
    }

    /// History rows up to the checkpoint (as history.csv holds them).
    pub fn history_rows(&self) -> usize {
        self.run.rows.len()
    }

    /// The warnings given before the checkpoint.
    pub(crate) fn warnings(&self) -> Result<Vec<Warning>> {
        serde_json::from_str(&self.run.warnings_json).map_err(|e| bad(format!("warnings: {e}")))
    }

    /// Refuses a checkpoint of another case.
    pub fn check_case(&self, case: &crate::Case) -> Result<()> {
        if case.identity()? == self.case {
            Ok(())
        } else {
            Err(bad(
                "it belongs to another case (the case file or a data file it reads changed since the run started); run without --resume to start again",
            ))
        }
    }

    /// The file's bytes (layout in the module docs).
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        let payload = postcard::to_stdvec(self).map_err(bad)?;
        let mut b = Vec::with_capacity(HEADER + payload.len());
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        b.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        b.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
        b.extend_from_slice(&payload);
        Ok(b)
    }

    /// Reads [`Checkpoint::to_bytes`]; a wrong magic, version, length or CRC is an error.
    pub fn from_bytes(b: &[u8]) -> Result<Self> {
        if b.len() < HEADER || &b[..8] != MAGIC {
            return Err(bad("not a nansi checkpoint"));
        }
        let word =
            |r: std::ops::Range<usize>| b[r].iter().rev().fold(0u64, |a, &x| a << 8 | x as u64);
        let version = word(8..12);
        if version != u64::from(FORMAT_VERSION) {
            return Err(bad(format!(
                "format version {version}, this nansi reads version {FORMAT_VERSION}"
            )));
        }
        let payload = &b[HEADER..];
        if word(12..20) != payload.len() as u64
            || word(20..24) != u64::from(crc32fast::hash(payload))
        {
            return Err(bad("corrupt (length or checksum mismatch)"));
        }
        postcard::from_bytes(payload).map_err(|e| bad(format!("corrupt ({e})")))
    }

    /// Writes the checkpoint to `path` atomically: a temporary file beside it, synced to disk,
    /// then renamed over `path`.
    pub fn save(&self, path: &Path) -> Result<()> {
        let bytes = self.to_bytes()?;
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        let tmp = std::path::PathBuf::from(tmp);
        // The file that failed is named: the temporary one until the rename (found by fuzzing:
        // a folder in the way of checkpoint.bin.tmp was reported as checkpoint.bin).
        let io = |e: std::io::Error| bad(format!("{}: {e}", tmp.display()));
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(&bytes).map_err(io)?;
        f.sync_all().map_err(io)?;
        drop(f);
        std::fs::rename(&tmp, path)
            .map_err(|e| bad(format!("{} to {}: {e}", tmp.display(), path.display())))?;
        // The rename itself reaches the disk with the folder's entry.
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            if let Ok(d) = std::fs::File::open(dir) {
                let _ = d.sync_all();
            }
        }
        Ok(())
    }

    /// Reads a checkpoint file.
    pub fn load(path: &Path) -> Result<Self> {
        let b = std::fs::read(path).map_err(|e| bad(format!("{}: {e}", path.display())))?;
        Self::from_bytes(&b)
    }
}
