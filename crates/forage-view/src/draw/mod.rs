//! Drawing one frame: a display list of shapes in arena metres, turned into
//! SVG text or a PNG/GIF raster. The browser page (`assets/viewer.js`)
//! follows the same rules and colours; keep the two in step (the constants
//! here are mirrored in its `STYLE` object).
//!
//! Rooms: [`scene`](mod@scene) (a frame as shapes in metres), [`legend`] (what the
//! robots' colours and rings mean), [`caption`] (time, deliveries, scale
//! bar), [`svg`], [`raster`] (PNG) and [`gif`] (an animation); this module
//! holds the colours and rules they share.

use crate::replay::Header;

pub mod caption;
pub mod gif;
pub mod legend;
pub mod raster;
pub mod scene;
pub mod svg;

pub use self::gif::to_gif;
pub use caption::scale_bar;
pub use legend::Legend;
pub use raster::{rgba, to_pixmap, to_png};
pub use scene::{caption, scene, Prim, Scene};
pub use svg::to_svg;

/// An sRGB colour with alpha in 0..=1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgba(pub u8, pub u8, pub u8, pub f32);

impl Rgba {
    pub fn hex(s: &str) -> Rgba {
        let s = s.trim_start_matches('#');
        let p = |i: usize| {
            s.get(i..i + 2)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .unwrap_or(128)
        };
        Rgba(p(0), p(2), p(4), 1.0)
    }
    pub fn alpha(self, a: f32) -> Rgba {
        Rgba(self.0, self.1, self.2, a)
    }
    pub(super) fn css(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// The drawing rules shared with the page.
pub mod style {
    pub const BACKGROUND: &str = "#20242b";
    pub const FLOOR: &str = "#f4f1e8";
    pub const GRID: &str = "#e2ddcf";
    pub const WALL: &str = "#2b2f36";
    pub const OBSTACLE: &str = "#5d6572";
    pub const OBSTACLE_EDGE: &str = "#394049";
    /// Robots that take any kind.
    pub const ROBOT_ANY: &str = "#37474f";
    pub const ROBOT_FAILED: &str = "#b0b0b0";
    pub const HOME_ALL: &str = "#6d6d6d";
    pub const BASE: &str = "#8a8a8a";
    /// The ring of each behaviour (the robot's FSA state), in `Behaviour`
    /// order: its colour and whether it is dashed. The body shows the
    /// robot's speciality in its kind's colour (kinds default to the tab10
    /// palette), so the ring has a palette of its own with none of those
    /// hues: black = after a puck, white = carrying one home, yellow =
    /// picking up or putting in, light grey = not foraging; dashed =
    /// wandering (searching), solid = heading for what it has found.
    pub const BEHAVIOURS: [(&str, &str, bool); 8] = [
        ("Start", "#d0d0d0", true),
        ("WanderForObject", "#111111", true),
        ("MoveToObject", "#111111", false),
        ("PickUp", "#ffd600", false),
        ("WanderForHome", "#ffffff", true),
        ("MoveToHome", "#ffffff", false),
        ("PutIn", "#ffd600", true),
        ("Stop", "#d0d0d0", false),
    ];
    /// The thin outline around every robot, so white and grey rings show
    /// on the light floor.
    pub const ROBOT_EDGE: &str = "#263238";
    /// The body of the legend's ring swatches: a mid grey on which black,
    /// white and yellow rings all show.
    pub const LEGEND_RING_FILL: &str = "#8f969e";
    /// Dash and gap of a dashed ring, as fractions of the robot radius.
    pub const RING_DASH: (f64, f64) = (0.7, 0.45);
    /// Grid spacing, metres, in arenas up to `GRID_STEP * MAX_GRID_LINES`
    /// across; larger ones space the lines 10, 100, ... times wider
    /// ([`super::grid_step`]).
    pub const GRID_STEP: f64 = 5.0;
    /// The most grid lines drawn across an arena, each way.
    pub const MAX_GRID_LINES: f64 = 100.0;
    /// Trail length, simulated seconds.
    pub const TRAIL_SECONDS: f64 = 15.0;
    /// Width of the behaviour ring, as a fraction of the robot radius.
    pub const RING: f64 = 0.28;
}

/// The grid spacing for an arena `extent` metres across (its longer side):
/// [`style::GRID_STEP`] times the smallest power of ten that keeps it within
/// [`style::MAX_GRID_LINES`] lines, so a huge arena costs no more to draw
/// than a small one; no lines at all for an unbounded extent. viewer.js
/// has the same rule (`gridStep`).
pub fn grid_step(extent: f64) -> f64 {
    if !extent.is_finite() {
        return f64::INFINITY;
    }
    let lines = extent / style::GRID_STEP;
    if lines <= style::MAX_GRID_LINES {
        return style::GRID_STEP;
    }
    let mut step = style::GRID_STEP * 10f64.powi((lines / style::MAX_GRID_LINES).log10().ceil() as i32);
    // Rounding in log10 may leave it one power short.
    while extent / step > style::MAX_GRID_LINES {
        step *= 10.0;
    }
    step
}

pub fn behaviour_colour(name: &str) -> Rgba {
    behaviour_ring(name).0
}

/// The ring of a behaviour: its colour and whether it is dashed.
pub fn behaviour_ring(name: &str) -> (Rgba, bool) {
    style::BEHAVIOURS
        .iter()
        .find(|(b, _, _)| *b == name)
        .map_or((Rgba::hex("#d0d0d0"), true), |(_, c, d)| (Rgba::hex(c), *d))
}

/// A robot's body colour: its speciality's kind colour, or the colour of
/// robots that take any kind.
pub fn robot_colour(h: &Header, speciality: Option<u32>) -> Rgba {
    match speciality.and_then(|k| h.kinds.get(k as usize)) {
        Some(k) => Rgba::hex(&k.colour),
        None => Rgba::hex(style::ROBOT_ANY),
    }
}

/// The most an image may be taller than it is wide: a tall, narrow arena
/// is drawn narrower than `width` rather than as an unbounded image.
pub const MAX_ASPECT: f64 = 4.0;

/// The strips under the arena, top to bottom: the caption's height and the
/// legend's (0 for one not drawn), for text `char_w` pixels a character.
pub(super) fn strips(
    s: &Scene,
    legend: Option<&Legend>,
    width: u32,
    arena_height: u32,
    char_w: f64,
) -> (f64, f64) {
    let caption = if s.caption.is_some() {
        caption::CAPTION_ROW
    } else {
        0.0
    };
    let legend = legend.map_or(0.0, |lg| {
        legend::legend_layout(lg, width, arena_height as f64 + caption, char_w).1
    });
    (caption, legend)
}

/// Pixels per metre for an image `width` pixels wide (with a margin), the
/// margin and the arena's height in the image.
pub(super) fn scale_for(s: &Scene, width: u32) -> (f64, f64, u32) {
    let margin = 8.0;
    let w = s.max.0 - s.min.0;
    let h = s.max.1 - s.min.1;
    let max_height = width as f64 * MAX_ASPECT;
    let k = ((width as f64 - 2.0 * margin) / w).min((max_height - 2.0 * margin) / h);
    let height = (h * k + 2.0 * margin).round().clamp(1.0, max_height) as u32;
    (k, margin, height)
}

#[cfg(test)]
mod grid_tests {
    use super::{grid_step, style};

    #[test]
    fn grid_lines_stay_few_whatever_the_arena() {
        assert_eq!(grid_step(31.0), 5.0);
        assert_eq!(grid_step(500.0), 5.0);
        assert_eq!(grid_step(501.0), 50.0);
        assert_eq!(grid_step(3999.0), 50.0);
        assert_eq!(grid_step(1e7), 500_000.0);
        for extent in [1.0, 77.7, 5e4, 1.23e9, 1e308, f64::MAX] {
            let step = grid_step(extent);
            assert!(extent / step <= style::MAX_GRID_LINES, "{extent}: {step}");
            assert!(
                step == 5.0 || extent / step > style::MAX_GRID_LINES / 10.0,
                "{extent}: {step}"
            );
        }
        assert_eq!(grid_step(f64::INFINITY), f64::INFINITY);
    }
}
