//! Publication figures (PNG and SVG, drawn with plotters) and the CSV each is drawn from.
//!
//! A [`chart::Chart`] is a chart as data (axes, series with roles), shared with the explorer;
//! a [`Figure`] is a chart as plotters draws it (named series with colours and weights, a log y
//! axis optional); a [`MapFigure`] is a height or pressure map with a colour bar, a
//! [`MapStack`] several on one scale. Each is [`Drawable`]: one writer per file type writes them
//! all, atomically, never over an existing file unless allowed.

pub mod chart;
mod field_spectra;
pub mod forces;
mod maps;
mod palette;
mod plot;
pub mod preset;
pub mod signature;
mod writers;

pub use field_spectra::field_spectra_figures;
pub use maps::{MapFigure, MapStack};
pub use palette::sequence_rgb;
pub use plot::{
    Emphasis, Figure, FigureSeries, LABEL_PREFIX, Label, LabelPlace, Layout, LegendPosition,
    SeriesKind,
};
pub use writers::{Drawable, csv_header};
