//! The error of an analysis.

use crate::case::CaseError;

/// Why an analysis gave no result.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A bad case: the message names the field.
    #[error(transparent)]
    Case(#[from] CaseError),
    /// The structural solver failed.
    #[error(transparent)]
    Beam(#[from] nansi_beam::BeamError),
    /// The vortex-lattice solver failed.
    #[error(transparent)]
    Uvlm(#[from] nansi_uvlm::UvlmError),
    /// The coupled solver failed.
    #[error(transparent)]
    Aeroelastic(nansi_aeroelastic::AeroelasticError),
    /// Writing the output folder failed.
    #[error(transparent)]
    Output(#[from] nansi_output::Error),
    /// The observer of a run failed (it writes files, so usually an I/O error).
    #[error("{0}")]
    Observer(String),
    /// A result came out NaN or infinite: never reported as a success.
    #[error("the result {field} is not finite ({value}): the solution is not trustworthy; check the case (loads, stiffness, flight condition)")]
    NotFinite {
        /// The result's key, e.g. `tip_displacement_m[2]`.
        field: String,
        /// The value.
        value: f64,
    },
    /// The output folder holds another run's outputs and `--overwrite` was not given.
    #[error("{dir}: holds the outputs of an earlier analysis ({files}); give --overwrite to replace them, or choose another folder")]
    OutputExists {
        /// The folder.
        dir: String,
        /// Some of the files found.
        files: String,
    },
    /// A run's checkpoint could not be written or read, or is not of this case.
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    /// A flutter sweep found the modes at none of its speeds.
    #[error("flutter: every one of the {speeds} speeds failed; first at {first_speed_m_s} m/s: {reason}")]
    NoSpeed {
        /// Speeds of the sweep.
        speeds: usize,
        /// The first speed that failed [m/s].
        first_speed_m_s: f64,
        /// Why it failed.
        reason: String,
    },
    /// The thread pool could not be built.
    #[error("thread pool: {0}")]
    Threads(String),
}

/// The result of an analysis.
pub type Result<T> = std::result::Result<T, Error>;

impl From<nansi_aeroelastic::AeroelasticError> for Error {
    /// A half wing that deforms across its plane of symmetry is named by the case's key, not
    /// the vortex-lattice library's `uvlm.symmetry` (found by fuzzing: a soft wing folding
    /// past y = 0 in static, trim, flutter and run). It stays a failure of the solution, not
    /// of the input, which was valid.
    fn from(e: nansi_aeroelastic::AeroelasticError) -> Self {
        use nansi_aeroelastic::AeroelasticError::Uvlm;
        use nansi_uvlm::UvlmError::Invalid;
        Error::Aeroelastic(match e {
            Uvlm(Invalid { field, reason }) if field == "uvlm.symmetry" => Uvlm(Invalid {
                field: "aero.symmetry".into(),
                reason,
            }),
            other => other,
        })
    }
}
