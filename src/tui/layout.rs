//! What one frame put where: the parameter rows and the charts drawn, with their rectangles.
//! The view returns it, the event loop keeps it for mouse hits, and the app reads the list's
//! scroll position from it, so neither the app nor the view depends on the other for it.

use ratatui::layout::Rect;
use vibrocontact::figures::chart::Chart;

/// The charts the explorer shows; each is exported under its own file stem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChartPane {
    /// Force–displacement.
    Curve,
    /// Transfer amplitude or phase.
    Transfer,
    /// Resonance against drive level.
    Resonance,
    /// Fig. 5 acceleration window.
    TimeWindow,
    /// The forces of the selected level against frequency.
    Forces,
    /// The weighted-sum wavelet of the selected level against the lowest (Fig. 11a).
    SignatureWeightedSum,
    /// The geophone wavelet of the selected level against the lowest (Fig. 11b).
    SignatureGeophone,
    /// One Fig. 8 channel, the selected level against the others.
    FieldSpectra,
}

impl ChartPane {
    /// The exported files' stem.
    pub fn stem(self) -> &'static str {
        match self {
            ChartPane::Curve => "force-displacement",
            ChartPane::Transfer => "transfer",
            ChartPane::Resonance => "resonance-vs-drive-level",
            ChartPane::TimeWindow => "time-window",
            ChartPane::Forces => "forces",
            ChartPane::SignatureWeightedSum => "signature-weighted-sum",
            ChartPane::SignatureGeophone => "signature-geophone",
            ChartPane::FieldSpectra => "field-spectra",
        }
    }
}

/// A chart as drawn: which pane, where, and the data.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawnChart {
    /// The pane.
    pub pane: ChartPane,
    /// Its rectangle on screen.
    pub area: Rect,
    /// What was drawn.
    pub chart: Chart,
}

/// What one frame put where: kept by the event loop for mouse hits, and fed back to the app
/// (the parameter list's scroll position).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScreenLayout {
    /// The parameter pane.
    pub params: Rect,
    /// Screen rows of the visible parameter rows: (screen y, row index).
    pub param_rows: Vec<(u16, usize)>,
    /// First line of the parameter list shown.
    pub param_first_line: usize,
    /// The charts drawn.
    pub charts: Vec<DrawnChart>,
}

impl ScreenLayout {
    /// Note a chart drawn in `area`.
    pub(crate) fn record(&mut self, pane: ChartPane, area: Rect, chart: Chart) {
        self.charts.push(DrawnChart { pane, area, chart });
    }

    /// The parameter row under a screen cell, if any.
    pub fn param_row_at(&self, column: u16, row: u16) -> Option<usize> {
        if column < self.params.x || column >= self.params.right() {
            return None;
        }
        self.param_rows
            .iter()
            .find(|(y, _)| *y == row)
            .map(|(_, k)| *k)
    }
}
