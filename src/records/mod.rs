//! Field records (docs/model.md#field-records): a vibrator record of reaction-mass and
//! base-plate accelerations (and optionally the pilot) is read, split into its sweeps, and each
//! sweep gives the weighted-sum ground force, the driving force, the plate displacement by
//! frequency-domain double integration, the transfer force → displacement with the resonance
//! pick of the spectra, and the correlation of the ground force with the pilot (with a geophone
//! column, of the geophone too: the signature at depth from a record). A model run is
//! written as a synthetic record in the same format, so the two paths can be checked against
//! each other.
//!
//! The record format and its types are in `format.rs`; `read.rs` reads a CSV file and splits it into sweeps
//! ([`read_record`]), `segy/` reads a SEG-Y file with the traces a [`ChannelMap`]
//! (`channel_map.rs`) names ([`read_segy_record`]), `analysis.rs` derives the results of each sweep ([`analyze_record`]), and
//! `synthetic.rs` writes model runs as records ([`synthetic_record`]), `noise.rs` adds seeded
//! measurement noise to them ([`MeasurementNoise`]) and `fig8.rs` gives the paper's Fig. 8
//! spectra of a record ([`field_spectra`]). The signal helpers they
//! share (FFT, double integration, low-cut ramp, correlation) are in [`crate::spectra`].
//!
//! Sign convention (the model's, docs/model.md): both accelerations are positive downward, into
//! the soil; forces on the plate and on the ground are positive downward.

mod analysis;
mod channel_map;
mod fig8;
mod format;
mod noise;
mod read;
mod segy;
mod synthetic;

pub use crate::spectra::PilotCorrelation;
pub use analysis::{
    AnalysisOptions, RecordAnalysis, SweepAnalysis, analyze_record, weighted_sum_force_n,
};
pub use channel_map::{Channel, ChannelMap, TraceSelector};
pub use fig8::{
    FIELD_SPECTRA_HEADER, LevelFieldSpectra, field_spectra, level_field_spectra,
    model_field_spectra, write_field_spectra_csv,
};
pub use format::{
    BASE_PLATE_COLUMN, CORRELATION_WINDOW_S, DEFAULT_PILOT_COLUMN, GEOPHONE_COLUMN, LEVEL_COLUMN,
    LOW_CUT_START_FRACTION, MAX_CHANNEL_MAGNITUDE, MAX_TIME_S, MIN_SAMPLES_PER_END_PERIOD,
    PilotColumn, REACTION_MASS_COLUMN, REQUIRED_COLUMNS, Record, SWEEP_COLUMN, Segment, SplitBy,
    TIME_COLUMN, TIME_STEP_TOLERANCE,
};
pub use noise::{DEFAULT_NOISE_RMS_M_S2, MeasurementNoise, NOISE_RMS_RANGE_M_S2};
pub use read::{parse_record, read_record, record_memory_estimate_bytes};
pub use segy::{ByteOrder, SampleFormat, ibm_to_f64, parse_segy_record, read_segy_record};
pub use synthetic::{
    SyntheticRecord, SyntheticRecordSpec, SyntheticSweep, check_decimation, synthetic_record,
    synthetic_record_with_geophone,
};
