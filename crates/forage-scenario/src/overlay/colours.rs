//! MissionLab names colours as X11 does; forage's kinds take a palette
//! colour by name (red, green, ...) or an explicit `#rrggbb`. These are
//! the X11 colours (from X11's rgb.txt) an overlay's objects are likely to
//! use that forage's palette lacks.

const X11: &[(&str, &str)] = &[
    ("white", "#ffffff"),
    ("black", "#000000"),
    ("yellow", "#ffff00"),
    ("magenta", "#ff00ff"),
    ("gray", "#bebebe"),
    ("lightgray", "#d3d3d3"),
    ("lightgrey", "#d3d3d3"),
    ("darkgray", "#a9a9a9"),
    ("darkgrey", "#a9a9a9"),
    ("lightblue", "#add8e6"),
    ("skyblue", "#87ceeb"),
    ("darkblue", "#00008b"),
    ("navy", "#000080"),
    ("lightgreen", "#90ee90"),
    ("darkgreen", "#006400"),
    ("forestgreen", "#228b22"),
    ("seagreen", "#2e8b57"),
    ("darkseagreen", "#8fbc8f"),
    ("yellowgreen", "#9acd32"),
    ("darkred", "#8b0000"),
    ("maroon", "#b03060"),
    ("darkorange", "#ff8c00"),
    ("gold", "#ffd700"),
    ("violet", "#ee82ee"),
    ("orchid", "#da70d6"),
    ("tan", "#d2b48c"),
    ("salmon", "#fa8072"),
    ("coral", "#ff7f50"),
    ("khaki", "#f0e68c"),
    ("beige", "#f5f5dc"),
    ("wheat", "#f5deb3"),
    ("turquoise", "#40e0d0"),
    ("lightyellow", "#ffffe0"),
];

/// The `#rrggbb` of an X11 colour name forage's palette does not have.
pub fn hex(name: &str) -> Option<&'static str> {
    if in_palette(name) {
        return None;
    }
    X11.iter().find(|(n, _)| *n == name).map(|(_, h)| *h)
}

/// Whether forage's palette colours a kind of this name.
pub fn in_palette(name: &str) -> bool {
    forage_core::scenario::defaults::PALETTE
        .iter()
        .any(|(n, _)| *n == name)
}
