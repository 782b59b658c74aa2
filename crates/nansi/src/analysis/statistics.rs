//! Statistics of a run in turbulence: for every load channel of the history its mean, RMS and
//! peak about the mean and its Welch PSD, and the PSD of the turbulence the wing flew through,
//! sampled from the field at a reference point, beside the spectrum it was generated from.
//!
//! Every history column is a channel except the time and the solver's diagnostics
//! ([`NOT_CHANNELS`]), so columns added to a history (root loads, CL) are picked up as they
//! come. The statistics cover the whole record, the onset of the turbulence at t = 0 included.
//! The PSD is Welch's estimate (`nansi_output::spectrum::welch`: Hann window, half overlap, mean
//! removed per segment) with segments of a quarter of the record (seven segments), so its
//! lowest frequency is `4 / T`; density in unit²/Hz, one-sided, `Σ P Δf` = the variance.

use super::History;
use crate::Warning;
use nansi_output::spectrum::{peak, rms, welch};
use nansi_uvlm::{Component, TurbulenceField};
use serde::Serialize;

/// History columns that are not load channels: time and the solver's diagnostics, and the
/// rigid wing's gust at the origin (the input, not a response).
pub const NOT_CHANNELS: &[&str] = &[
    "t_s",
    "subiterations",
    "coupling_residual",
    "converged",
    "newton_iterations",
    "gust_at_origin_m_s",
];

/// Fewest samples a record needs for its spectra (four segments of at least four samples).
const MIN_SAMPLES: usize = 16;

/// One load channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelStatistics {
    /// The history column, with its unit (`tip_uz_m`, `lift_N`, `root_bending_oop_N_m`).
    pub name: String,
    /// Mean over the record \[unit\].
    pub mean: f64,
    /// RMS of the deviation from the mean (the standard deviation) \[unit\].
    pub rms: f64,
    /// Largest deviation from the mean, with its sign \[unit\].
    pub peak: f64,
    /// When the peak occurs \[s\].
    pub peak_time_s: f64,
    /// Largest value \[unit\].
    pub max: f64,
    /// Smallest value \[unit\].
    pub min: f64,
    /// Welch PSD \[unit²/Hz\] at [`TurbulenceStatistics::frequency_hz`].
    #[serde(skip)]
    pub psd: Vec<f64>,
}

/// The turbulence seen at the reference point, one component.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InputStatistics {
    /// Component.
    pub component: Component,
    /// σ the field was generated with \[m/s\].
    pub sigma_m_s: f64,
    /// RMS of the velocity the reference point saw over the record \[m/s\] (a record of a few
    /// scales L scatters about σ).
    pub rms_m_s: f64,
    /// Welch PSD \[(m/s)²/Hz\] of that velocity at [`TurbulenceStatistics::frequency_hz`].
    #[serde(skip)]
    pub psd: Vec<f64>,
    /// The generating spectrum as the wing sees it in time, `(2π/U) Φ(2π f/U)` \[(m/s)²/Hz\].
    #[serde(skip)]
    pub theory: Vec<f64>,
}

/// The statistics of a turbulence run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TurbulenceStatistics {
    /// Samples in the record.
    pub samples: usize,
    /// Sample interval \[s\].
    pub dt_s: f64,
    /// Welch segment length \[samples\].
    pub segment_len: usize,
    /// Point \[m\] where the input turbulence is sampled: the centroid of the wing's lattice at
    /// the start.
    pub reference_point_m: [f64; 3],
    /// Samples of the field along the flow.
    pub field_nx: usize,
    /// Stations across the span.
    pub field_ny: usize,
    /// Sample spacing along the flow \[m\].
    pub field_dx_m: f64,
    /// Span range of the stations \[m\].
    pub field_y_range_m: [f64; 2],
    /// Wall time of the field's generation \[s\].
    pub field_generation_s: f64,
    /// Frequencies \[Hz\] of every PSD (the zero frequency left out).
    #[serde(skip)]
    pub frequency_hz: Vec<f64>,
    /// The load channels, in history order.
    pub channels: Vec<ChannelStatistics>,
    /// The components of the input with σ > 0.
    pub input: Vec<InputStatistics>,
}

/// The statistics of `history`, recorded every `dt_s` \[s\], of a run through `field` (generated
/// in `field_generation_s` \[s\]), the input sampled at `reference_point_m` \[m\]. `None` for a
/// record too short for a spectrum (under 16 samples).
pub fn turbulence_statistics(
    history: &History,
    dt_s: f64,
    field: &TurbulenceField,
    reference_point_m: [f64; 3],
    field_generation_s: f64,
) -> Option<TurbulenceStatistics> {
    let n = history.rows.len();
    if n < MIN_SAMPLES || !(dt_s > 0.0 && dt_s.is_finite()) {
        return None;
    }
    let segment_len = n / 4;
    let spectrum = |x: &[f64]| -> Option<(Vec<f64>, Vec<f64>)> {
        let p = welch(x, dt_s, segment_len).ok()?;
        Some((p.frequency_hz[1..].to_vec(), p.density[1..].to_vec()))
    };
    let time = history.column("t_s")?;
    let mut frequency_hz = Vec::new();
    let mut channels = Vec::new();
    for name in history
        .columns
        .iter()
        .filter(|c| !NOT_CHANNELS.contains(&c.as_str()))
    {
        let x = history.column(name)?;
        let mean = x.iter().sum::<f64>() / n as f64;
        let dev: Vec<f64> = x.iter().map(|v| v - mean).collect();
        let p = peak(&dev).ok()?;
        let (f, psd) = spectrum(&x)?;
        frequency_hz = f;
        channels.push(ChannelStatistics {
            name: name.to_string(),
            mean,
            rms: rms(&dev),
            peak: p.value,
            peak_time_s: time[p.index],
            max: super::max_of(x.iter().copied()),
            min: super::min_of(x.iter().copied()),
            psd,
        });
    }
    let params = field.params();
    let grid = field.grid();
    let mut input = Vec::new();
    for (c, comp) in Component::ALL.into_iter().enumerate() {
        if params.sigma_m_s[c] == 0.0 {
            continue;
        }
        let w: Vec<f64> = time
            .iter()
            .map(|t| field.velocity(reference_point_m, *t)[c])
            .collect();
        let (f, psd) = spectrum(&w)?;
        let theory = f
            .iter()
            .map(|f| params.temporal_psd(comp, *f, grid.speed_m_s))
            .collect();
        frequency_hz = f;
        input.push(InputStatistics {
            component: comp,
            sigma_m_s: params.sigma_m_s[c],
            rms_m_s: rms(&w),
            psd,
            theory,
        });
    }
    Some(TurbulenceStatistics {
        samples: n,
        dt_s,
        segment_len,
        reference_point_m,
        field_nx: grid.nx,
        field_ny: grid.ny,
        field_dx_m: grid.dx_m,
        field_y_range_m: grid.y_range_m,
        field_generation_s,
        frequency_hz,
        channels,
        input,
    })
}

/// The centroid \[m\] of `nodes`: the reference point of the input turbulence.
pub(crate) fn centroid(nodes: &[[f64; 3]]) -> [f64; 3] {
    let n = nodes.len().max(1) as f64;
    let s = nodes
        .iter()
        .fold([0.0; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]]);
    [s[0] / n, s[1] / n, s[2] / n]
}

/// The turbulence of a run: its field, the time its generation took and where its input is
/// sampled for the statistics.
pub(crate) struct RunTurbulence {
    field: std::sync::Arc<TurbulenceField>,
    generation_s: f64,
    reference_point_m: [f64; 3],
}

impl RunTurbulence {
    /// The case's turbulence for a run sampling `extent`; `None` without `[turbulence]`.
    pub(crate) fn of(
        case: &crate::Case,
        extent: &crate::case::turbulence::RunExtent<'_>,
    ) -> Result<Option<Self>, crate::CaseError> {
        Ok(
            crate::model::turbulence_field(case, extent)?.map(|(field, generation_s)| Self {
                field,
                generation_s,
                reference_point_m: centroid(extent.nodes),
            }),
        )
    }

    /// A warning for each component with an intensity whose scale L is below the spacing of
    /// the field's samples (found by fuzzing: L = 1 mm on 0.61 m samples kept 0.2 % of the
    /// variance asked for, silently).
    pub(crate) fn warnings(turbulence: &Option<Self>) -> Vec<Warning> {
        let Some(t) = turbulence else {
            return Vec::new();
        };
        let (p, dx) = (t.field.params(), t.field.grid().dx_m);
        ["u", "v", "w"]
            .iter()
            .zip(p.sigma_m_s.iter().zip(&p.length_m))
            .filter(|(_, (sigma, l))| **sigma > 0.0 && **l < dx)
            .map(|(c, (_, l))| Warning::TurbulenceUnresolved {
                component: c.to_string(),
                length_m: *l,
                dx_m: dx,
            })
            .collect()
    }

    /// How long the field took to generate \[s\].
    pub(crate) fn generation_s(&self) -> f64 {
        self.generation_s
    }

    /// `atmosphere` with `turbulence` added (unchanged without).
    pub(crate) fn add_to(
        turbulence: &Option<Self>,
        atmosphere: nansi_uvlm::Atmosphere,
    ) -> nansi_uvlm::Atmosphere {
        match turbulence {
            Some(t) => atmosphere.with_turbulence(t.field.clone()),
            None => atmosphere,
        }
    }

    /// The statistics of the run's `history`, recorded every `dt_s` \[s\].
    pub(crate) fn statistics(&self, history: &History, dt_s: f64) -> Option<TurbulenceStatistics> {
        turbulence_statistics(
            history,
            dt_s,
            &self.field,
            self.reference_point_m,
            self.generation_s,
        )
    }
}
