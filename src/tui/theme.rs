//! Colours and markers: the 16-colour ANSI palette by default (readable on projectors and over
//! SSH), no colour at all when `NO_COLOR` is set, and plain-character markers with `--ascii`.

use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use vibrocontact::figures::chart::SeriesRole;

/// How the explorer draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Theme {
    /// Colours on (false when `NO_COLOR` is set).
    pub colour: bool,
    /// Plain characters instead of Braille dots.
    pub ascii: bool,
}

/// Series colours for drive levels, low to high (cool to warm), all readable on black.
const SERIES: [Color; 9] = [
    Color::LightBlue,
    Color::Cyan,
    Color::LightCyan,
    Color::LightGreen,
    Color::Green,
    Color::Yellow,
    Color::LightYellow,
    Color::LightRed,
    Color::LightMagenta,
];

/// Colour ramp of the contact map, low to high.
const RAMP: [Color; 8] = [
    Color::Black,
    Color::Blue,
    Color::LightBlue,
    Color::Cyan,
    Color::Green,
    Color::Yellow,
    Color::LightRed,
    Color::White,
];

/// Shades of the contact map without colour, low to high.
const SHADES: [char; 5] = [' ', '░', '▒', '▓', '█'];

impl Theme {
    /// From the environment (`NO_COLOR`) and the `--ascii` flag.
    pub fn from_env(ascii: bool) -> Self {
        Theme {
            colour: std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty()),
            ascii,
        }
    }

    fn fg(&self, colour: Color) -> Style {
        if self.colour {
            Style::default().fg(colour)
        } else {
            Style::default()
        }
    }

    /// Line marker for charts.
    pub fn marker(&self) -> Marker {
        if self.ascii {
            Marker::Dot
        } else {
            Marker::Braille
        }
    }

    /// The line sample before a name in a one-line legend.
    pub fn legend_mark(&self) -> &'static str {
        if self.ascii { "-" } else { "━" }
    }

    /// The open circle at a decoupled level's pick (a filled pick is a dot).
    pub fn hollow_marker(&self) -> &'static str {
        if self.ascii { "o" } else { "○" }
    }

    /// Style of series `k` of `n` (drive levels), highlighted if selected.
    pub fn series(&self, k: usize, selected: bool) -> Style {
        let style = self.fg(SERIES[k % SERIES.len()]);
        if selected {
            style.add_modifier(Modifier::BOLD)
        } else {
            style
        }
    }

    /// Style of a preset's variant `k` (comparison curves with their own legend).
    pub fn variant(&self, k: usize) -> Style {
        const VARIANTS: [Color; 6] = [
            Color::LightRed,
            Color::LightBlue,
            Color::White,
            Color::LightMagenta,
            Color::LightGreen,
            Color::Red,
        ];
        self.fg(VARIANTS[k % VARIANTS.len()])
    }

    /// Faded style for pinned comparison runs.
    pub fn pinned(&self) -> Style {
        if self.colour {
            Style::default().fg(Color::DarkGray)
        } else {
            Style::default().add_modifier(Modifier::DIM)
        }
    }

    /// The current result's main curve.
    pub fn primary(&self) -> Style {
        self.fg(Color::Yellow).add_modifier(Modifier::BOLD)
    }

    /// The flat-plate reference.
    pub fn reference(&self) -> Style {
        self.fg(Color::Cyan)
    }

    /// The Winkler model's static fit.
    pub fn fit(&self) -> Style {
        self.fg(Color::Magenta)
    }

    /// The load band the sweep visits.
    pub fn band(&self) -> Style {
        self.fg(Color::Green)
    }

    /// Style of a chart series by its role.
    pub fn role(&self, role: SeriesRole) -> Style {
        match role {
            SeriesRole::Scenario | SeriesRole::Markers | SeriesRole::DecoupledMarkers => {
                self.primary()
            }
            SeriesRole::Level {
                index, selected, ..
            } => self.series(index, selected),
            SeriesRole::Pin => self.pinned(),
            SeriesRole::Variant(k) => self.variant(k),
            SeriesRole::Reference => self.reference(),
            SeriesRole::Fit => self.fit(),
            SeriesRole::Band => self.band(),
            SeriesRole::Quantity(k) => self.quantity(k),
        }
    }

    /// Style of quantity `k` of a chart that shows different quantities (the forces view):
    /// four colours apart on the 16-colour palette, the first bold.
    pub fn quantity(&self, k: usize) -> Style {
        const QUANTITIES: [Color; 4] = [
            Color::Yellow,
            Color::LightGreen,
            Color::LightMagenta,
            Color::Cyan,
        ];
        let style = self.fg(QUANTITIES[k % QUANTITIES.len()]);
        if k == 0 {
            style.add_modifier(Modifier::BOLD)
        } else {
            style
        }
    }

    /// Titles and headings.
    pub fn heading(&self) -> Style {
        self.fg(Color::Cyan).add_modifier(Modifier::BOLD)
    }

    /// The selected row / focused item.
    pub fn selected(&self) -> Style {
        if self.colour {
            Style::default().fg(Color::Black).bg(Color::Cyan)
        } else {
            Style::default().add_modifier(Modifier::REVERSED)
        }
    }

    /// Secondary text (ranges, units, inapplicable parameters).
    pub fn dim(&self) -> Style {
        if self.colour {
            Style::default().fg(Color::DarkGray)
        } else {
            Style::default().add_modifier(Modifier::DIM)
        }
    }

    /// Values changed from the preset.
    pub fn changed(&self) -> Style {
        self.fg(Color::Yellow)
    }

    /// Errors.
    pub fn error(&self) -> Style {
        self.fg(Color::LightRed).add_modifier(Modifier::BOLD)
    }

    /// Map cell of level `t` in [0, 1]: a colour, or a shade character without colour.
    pub fn map_level(&self, t: f64) -> (Color, char) {
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        if self.colour {
            let k = ((t * (RAMP.len() - 1) as f64).round() as usize).min(RAMP.len() - 1);
            (RAMP[k], '▀')
        } else {
            let k = ((t * (SHADES.len() - 1) as f64).round() as usize).min(SHADES.len() - 1);
            (Color::Reset, SHADES[k])
        }
    }

    /// The colours of the map legend, low to high.
    pub fn map_legend(&self) -> Vec<(Color, char)> {
        let n = if self.colour {
            RAMP.len()
        } else {
            SHADES.len()
        };
        (0..n)
            .map(|k| self.map_level(k as f64 / (n - 1) as f64))
            .collect()
    }
}
