//! What the explorer shows, in display units, as the worker hands it over: everything needed
//! to draw the panes, without any solver state.

use std::time::Duration;

use vibrocontact::dynamics::LevelForces;
use vibrocontact::pipeline::DampingReport;
use vibrocontact::records::LevelFieldSpectra;
use vibrocontact::signature::{FarField, LevelSignature};

/// How the results are looked at, beyond the scenario itself: where the Fig. 5 window sits
/// and at which load the contact map is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ViewSettings {
    /// Start of the acceleration window in s (None: three quarters into the sweep).
    pub window_start_s: Option<f64>,
    /// Load of the contact map in N (None: the static load).
    pub map_load_n: Option<f64>,
}

/// Which grid a result was computed on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Resolution {
    /// The fast first pass on a coarse grid.
    Preview {
        /// Grid spacing in mm.
        spacing_mm: f64,
    },
    /// The scenario's own grid.
    Full {
        /// Grid spacing in mm.
        spacing_mm: f64,
    },
}

impl Resolution {
    /// Short label for the status line.
    pub fn label(&self) -> String {
        match self {
            Resolution::Preview { spacing_mm } => format!("preview {spacing_mm} mm"),
            Resolution::Full { spacing_mm } => format!("full {spacing_mm} mm"),
        }
    }

    /// Whether this is the final resolution.
    pub fn is_full(&self) -> bool {
        matches!(self, Resolution::Full { .. })
    }
}

/// Transfer spectrum and resonance of one drive level.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelSpectrum {
    /// Drive level in %.
    pub level_pct: f64,
    /// (frequency Hz, log10 |H| with H in m/N).
    pub log_amplitude: Vec<(f64, f64)>,
    /// (frequency Hz, phase in degrees).
    pub phase_deg: Vec<(f64, f64)>,
    /// Resonance frequency in Hz, if a peak was found in the pick band.
    pub resonance_hz: Option<f64>,
    /// Peak amplitude in m/N.
    pub peak_amplitude_m_per_n: Option<f64>,
    /// Harmonic distortion (energy at 2f, 3f, … over the fundamental).
    pub harmonic_distortion: f64,
    /// Lift-off summary, e.g. "decoupled 0.8 s, min force −12 kN", or empty.
    pub decoupling: String,
    /// Time without any contact in s, if the plate lost all contact in this run.
    pub decoupled_time_s: Option<f64>,
}

/// Base-plate acceleration over drive level in a short window (Fig. 5).
#[derive(Debug, Clone, PartialEq)]
pub struct LevelWindow {
    /// Drive level in %.
    pub level_pct: f64,
    /// (time s, acceleration / drive level in m/s² per 100 %).
    pub points: Vec<(f64, f64)>,
}

/// The surface and the pressure under the plate at one load.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactMap {
    /// Grid rows.
    pub rows: usize,
    /// Grid columns.
    pub cols: usize,
    /// Heights in mm, row-major.
    pub heights_mm: Vec<f64>,
    /// Pressure in MPa, row-major.
    pub pressure_mpa: Vec<f64>,
    /// The load the pressure carries, in kN.
    pub load_kn: f64,
    /// Share of the plate in contact.
    pub contact_fraction: f64,
}

/// The forces of one drive level against frequency, and the report of their differences.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelForceSpectra {
    /// Drive level in %.
    pub level_pct: f64,
    /// (frequency Hz, |F(f)| in kN/Hz) of each force in the order of
    /// `vibrocontact::figures::forces::FORCES`, dynamic parts only.
    pub spectra: [Vec<(f64, f64)>; 4],
    /// RMS and peak of the differences over the run, the reaction-mass stroke.
    pub report: LevelForces,
}

/// The signature at depth of the run's levels (docs/model.md#the-signature-at-depth).
#[derive(Debug, Clone, PartialEq)]
pub struct Signatures {
    /// The far-field response at the receiver the geophone stands for (its depth and Q, V_p,
    /// the travel time z/V_p, t*).
    pub far_field: FarField,
    /// One signature per level of the pass that made them.
    pub levels: Vec<LevelSignature>,
}

/// Fig. 8 of one drive level (docs/model.md#field-records): the spectra as the run's record
/// would show them, and the same thinned for the chart.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelFieldView {
    /// |A_rm|, |A_bp| and |F_ws| per Hz over the level, every bin of the swept band.
    pub spectra: LevelFieldSpectra,
    /// (frequency Hz, amplitude) of each channel in the order of
    /// [`FIELD_CHANNELS`]: (m/s²)/Hz, (m/s²)/Hz and kN/Hz, zeros left out.
    pub points: [Vec<(f64, f64)>; 3],
}

/// The channels of Fig. 8, in the order of [`LevelFieldView::points`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldChannel {
    /// The reaction-mass acceleration a_rm (Fig. 8a).
    ReactionMass,
    /// The base-plate acceleration a_bp (Fig. 8b).
    BasePlate,
    /// The weighted-sum ground force F_ws = −(M_rm a_rm + M_bp a_bp) (Fig. 8c).
    WeightedSum,
}

/// Fig. 8's channels in panel order.
pub const FIELD_CHANNELS: [FieldChannel; 3] = [
    FieldChannel::ReactionMass,
    FieldChannel::BasePlate,
    FieldChannel::WeightedSum,
];

impl FieldChannel {
    /// Its index in [`FIELD_CHANNELS`].
    pub fn index(self) -> usize {
        match self {
            FieldChannel::ReactionMass => 0,
            FieldChannel::BasePlate => 1,
            FieldChannel::WeightedSum => 2,
        }
    }

    /// The next channel, after the last the first.
    pub fn next(self) -> Self {
        FIELD_CHANNELS[(self.index() + 1) % FIELD_CHANNELS.len()]
    }
}

/// A preset variant's results, drawn as comparison curves.
#[derive(Debug, Clone, PartialEq)]
pub struct VariantResults {
    /// The variant's label.
    pub label: String,
    /// Its force–displacement curve, (mm, kN).
    pub curve: Vec<(f64, f64)>,
    /// Its spectra per drive level.
    pub spectra: Vec<LevelSpectrum>,
}

/// One complete set of pane contents for a request.
#[derive(Debug, Clone, PartialEq)]
pub struct Results {
    /// The request this answers.
    pub generation: u64,
    /// The grid of the contact curve on screen.
    pub curve_resolution: Resolution,
    /// The grid of the curve the dynamics stood on (None until computed).
    pub dynamics_resolution: Option<Resolution>,
    /// Force–displacement curve, (mm, kN).
    pub curve: Vec<(f64, f64)>,
    /// Flat-plate reference line, (mm, kN).
    pub flat: Vec<(f64, f64)>,
    /// Winkler model's static curve, (mm, kN), if that model is active.
    pub fit: Option<Vec<(f64, f64)>>,
    /// Static load in kN.
    pub static_force_kn: f64,
    /// Maximum driving force in kN.
    pub max_drive_force_kn: f64,
    /// Drive levels in %.
    pub levels_pct: Vec<f64>,
    /// Spectra per level (same order as `levels_pct`).
    pub spectra: Vec<LevelSpectrum>,
    /// Fig. 5 windows per level.
    pub windows: Vec<LevelWindow>,
    /// Start of the time window in s.
    pub window_start_s: f64,
    /// Contact map at the static load.
    pub contact_map: Option<ContactMap>,
    /// The preset's variants, computed after the scenario itself.
    pub variants: Vec<VariantResults>,
    /// Model summary for the status line (units, damping used…).
    pub model_summary: String,
    /// The forces per level (same order as `levels_pct`).
    pub forces: Vec<LevelForceSpectra>,
    /// The full vibrator (reaction mass, hold-down) rather than the plate alone.
    pub full_vibrator: bool,
    /// The signature at depth per level, at full resolution (None until computed).
    pub signatures: Option<Signatures>,
    /// Fig. 8 per level, at full resolution (empty until computed).
    pub field_spectra: Vec<LevelFieldView>,
    /// The damping the model ran with and what it implies (None until computed).
    pub damping: Option<DampingReport>,
    /// Wall time per stage.
    pub timings: Vec<(String, Duration)>,
}
