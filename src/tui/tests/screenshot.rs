//! The README's screenshot, rendered from the test backend into a PNG (an ignored entry point).

use super::*;

/// xterm's default RGB for a terminal colour.
fn rgb(colour: ratatui::style::Color, default: (u8, u8, u8)) -> (u8, u8, u8) {
    use ratatui::style::Color::*;
    const ANSI: [(u8, u8, u8); 16] = [
        (0, 0, 0),
        (205, 0, 0),
        (0, 205, 0),
        (205, 205, 0),
        (0, 0, 238),
        (205, 0, 205),
        (0, 205, 205),
        (229, 229, 229),
        (127, 127, 127),
        (255, 0, 0),
        (0, 255, 0),
        (255, 255, 0),
        (92, 92, 255),
        (255, 0, 255),
        (0, 255, 255),
        (255, 255, 255),
    ];
    match colour {
        Reset => default,
        Black => ANSI[0],
        Red => ANSI[1],
        Green => ANSI[2],
        Yellow => ANSI[3],
        Blue => ANSI[4],
        Magenta => ANSI[5],
        Cyan => ANSI[6],
        Gray => ANSI[7],
        DarkGray => ANSI[8],
        LightRed => ANSI[9],
        LightGreen => ANSI[10],
        LightYellow => ANSI[11],
        LightBlue => ANSI[12],
        LightMagenta => ANSI[13],
        LightCyan => ANSI[14],
        White => ANSI[15],
        Indexed(k) if (k as usize) < 16 => ANSI[k as usize],
        Rgb(r, g, b) => (r, g, b),
        _ => default,
    }
}

/// Paint a rendered terminal buffer into a PNG, cell by cell, with DejaVu Sans Mono.
fn buffer_to_png(buffer: &ratatui::buffer::Buffer, path: &std::path::Path) {
    use plotters::prelude::*;
    let font: &'static [u8] = include_bytes!("../../../assets/fonts/DejaVuSansMono.ttf");
    plotters::style::register_font("monospace", FontStyle::Normal, font).ok();
    let (cw, ch) = (10i32, 20i32);
    let area = buffer.area;
    let size = (
        area.width as u32 * cw as u32,
        area.height as u32 * ch as u32,
    );
    let root = BitMapBackend::new(path, size).into_drawing_area();
    let background = (18, 18, 24);
    for y in 0..area.height {
        for x in 0..area.width {
            let cell = &buffer[(x, y)];
            let reversed = cell.modifier.contains(ratatui::style::Modifier::REVERSED);
            let (mut fg, mut bg) = (rgb(cell.fg, (220, 220, 220)), rgb(cell.bg, background));
            if reversed {
                std::mem::swap(&mut fg, &mut bg);
            }
            let (px, py) = (x as i32 * cw, y as i32 * ch);
            root.draw(&Rectangle::new(
                [(px, py), (px + cw, py + ch)],
                RGBColor(bg.0, bg.1, bg.2).filled(),
            ))
            .unwrap();
            let symbol = cell.symbol();
            if symbol == "▀" {
                root.draw(&Rectangle::new(
                    [(px, py), (px + cw, py + ch / 2)],
                    RGBColor(fg.0, fg.1, fg.2).filled(),
                ))
                .unwrap();
            } else if symbol == "█" {
                root.draw(&Rectangle::new(
                    [(px, py), (px + cw, py + ch)],
                    RGBColor(fg.0, fg.1, fg.2).filled(),
                ))
                .unwrap();
            } else if let Some(bits) = symbol
                .chars()
                .next()
                .map(|c| c as u32)
                .filter(|c| (0x2800..0x2900).contains(c))
            {
                // Braille: dots 1-3 and 7 down the left column, 4-6 and 8 down the right.
                const DOTS: [(i32, i32); 8] = [
                    (0, 0),
                    (0, 1),
                    (0, 2),
                    (1, 0),
                    (1, 1),
                    (1, 2),
                    (0, 3),
                    (1, 3),
                ];
                for (k, (dx, dy)) in DOTS.iter().enumerate() {
                    if (bits - 0x2800) & (1 << k) != 0 {
                        let (x0, y0) = (px + 2 + dx * 4, py + 2 + dy * 4);
                        root.draw(&Rectangle::new(
                            [(x0, y0), (x0 + 3, y0 + 3)],
                            RGBColor(fg.0, fg.1, fg.2).filled(),
                        ))
                        .unwrap();
                    }
                }
            } else if symbol.trim() != "" {
                let style = ("monospace", 17)
                    .into_font()
                    .color(&RGBColor(fg.0, fg.1, fg.2));
                root.draw(&Text::new(symbol.to_string(), (px, py + 1), style))
                    .unwrap();
            }
        }
    }
    root.present().unwrap();
}

/// The explorer's results for `scenario`, computed as the worker computes them.
fn computed(scenario: &Scenario) -> Option<Results> {
    use std::sync::Mutex;
    let last = Mutex::new(None);
    let mut cache = crate::tui::compute::Cache::default();
    crate::tui::compute::compute(
        scenario,
        &ViewSettings::default(),
        1,
        &vibrocontact::monitor::Monitor::none(),
        &mut cache,
        &|| false,
        &|r| *last.lock().unwrap() = Some(r),
    )
    .unwrap();
    last.into_inner().unwrap()
}

/// Draw `app` at 120 x 36 in colour into `assets/<file>`.
fn shoot(app: &App, file: &str) {
    let theme = Theme {
        colour: true,
        ascii: false,
    };
    let mut terminal = Terminal::new(TestBackend::new(120, 36)).unwrap();
    terminal
        .draw(|f| {
            view::draw(f, app, &theme);
        })
        .unwrap();
    buffer_to_png(
        terminal.backend().buffer(),
        &std::path::Path::new("assets").join(file),
    );
}

/// Not a check: renders the explorer on the real paper-reference results into
/// `assets/screenshot.png` and `assets/screenshot-contact-map.png`, and its Forces view on
/// `full-vibrator-reference` into `assets/screenshot-forces.png` and its Signature view on
/// `fig11-signature` into `assets/screenshot-signature.png`, for the README
/// (`cargo test --release -- --ignored screenshot`).
#[test]
#[ignore]
fn screenshot_for_the_readme() {
    let scenario = Scenario::paper_reference();
    let results = computed(&scenario);
    let mut app = App::new(scenario, None);
    app.results = results;
    app.status.last_elapsed = Some(Duration::from_millis(2100));
    app.selected_level = 4;
    shoot(&app, "screenshot.png");
    app.tab = Tab::ContactMap;
    shoot(&app, "screenshot-contact-map.png");
    let full = vibrocontact::presets::shipped("full-vibrator-reference").expect("shipped");
    let results = computed(&full);
    let mut app = App::new(full, None);
    app.results = results;
    app.status.last_elapsed = Some(Duration::from_millis(2400));
    app.tab = Tab::Forces;
    shoot(&app, "screenshot-forces.png");
    let fig11 = vibrocontact::presets::shipped("fig11-signature").expect("shipped");
    let results = computed(&fig11);
    let mut app = App::new(fig11, None);
    app.results = results;
    app.status.last_elapsed = Some(Duration::from_millis(2500));
    app.tab = Tab::Signature;
    shoot(&app, "screenshot-signature.png");
}
