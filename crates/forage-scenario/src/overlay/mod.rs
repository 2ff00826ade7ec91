//! MissionLab overlay files (`.ovl`, its Overlay Description Language), the
//! way MissionLab 7.0 reads them, turned into forage scenarios. The grammar
//! and what maps to what are in docs/scenario-format.md ("Importing
//! MissionLab overlays"); in short:
//!
//! - [`lex`]: MissionLab's tokens (case-insensitive keywords, `--`
//!   comments, words, quoted strings, numbers);
//! - [`parse`]: its statements (header, `CONTROL MEASURES:`, control
//!   measures and objects; ORIGIN applied, UTM points converted by [`utm`]);
//! - [`world`]: what forage models (arena, start, kinds, homes, pucks,
//!   obstacles, walls by [`walls`]); everything else is a warning naming
//!   its line;
//! - [`write`]: the scenario TOML, which [`import`] validates and builds
//!   before returning it, so what it returns always loads.

mod colours;
pub mod lex;
pub mod parse;
pub mod utm;
pub mod walls;
pub mod world;
pub mod write;

use forage_core::text::escape;

/// What BOUNDARY lines become.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Boundaries {
    /// Walls, like WALL lines, with DOOR and GAP openings cut out of them.
    Walls,
    /// Nothing (each is a warning): MissionLab only draws boundaries; its
    /// robots do not sense them.
    Drawn,
}

/// What the overlay does not say.
#[derive(Clone, Debug)]
pub struct ImportOptions {
    /// The scenario's name.
    pub name: String,
    /// Robots in the team.
    pub robots: usize,
    /// The passage point (PP or SP) the robots start at.
    pub start: String,
    pub boundaries: Boundaries,
    /// `robots.radius` (written only when given); forage's default if not.
    pub robot_radius: Option<f64>,
}

impl ImportOptions {
    /// `robots` robots starting at `PP StartPlace`, boundaries as walls.
    pub fn new(name: impl Into<String>, robots: usize) -> ImportOptions {
        ImportOptions {
            name: name.into(),
            robots,
            start: "StartPlace".into(),
            boundaries: Boundaries::Walls,
            robot_radius: None,
        }
    }
}

/// A scenario imported from an overlay.
#[derive(Clone, Debug)]
pub struct Imported {
    /// The scenario, valid and buildable.
    pub toml: String,
    /// One line per kind of warning, `FILE:LINE:COLUMN: TEXT`, naming the
    /// other lines with the same warning (all of them are listed in the
    /// scenario's header comment).
    pub warnings: Vec<String>,
    /// How many constructs each warning covers, in the same order.
    pub counts: Vec<usize>,
}

/// Lines listed on a warning before "and N more".
const LISTED: usize = 12;

/// The scenario `text` (read from `origin`) describes, or every problem,
/// each one line `FILE:LINE:COLUMN: MESSAGE` (a problem the validator finds
/// in the imported scenario is reported at the overlay line it came from).
pub fn import(text: &str, origin: &str, opts: &ImportOptions) -> Result<Imported, Vec<String>> {
    import_with(text, origin, opts, &crate::limits::Limits::current())
}

/// [`import`] against the given size limits (the scenario is validated
/// against them, and slanted walls are drawn coarsely enough to fit).
pub fn import_with(
    text: &str,
    origin: &str,
    opts: &ImportOptions,
    limits: &crate::limits::Limits,
) -> Result<Imported, Vec<String>> {
    let at = |p: lex::Pos, m: &str| escape(&format!("{origin}:{}:{}: {m}", p.line, p.column)).into_owned();
    let (tokens, skipped) = lex::tokens(text).map_err(|(p, m)| vec![at(p, &m)])?;
    let end = end_of(text);
    let statements = parse::statements(&tokens, end).map_err(|es| {
        es.iter()
            .map(|(p, m)| at(*p, &format!("{m}{}", hint(text, *p))))
            .collect::<Vec<_>>()
    })?;
    let mut w = world::build(&statements, opts, limits)
        .map_err(|es| es.iter().map(|(p, m)| at(*p, m)).collect::<Vec<_>>())?;
    for s in skipped {
        w.warnings.push(world::Warning {
            at: s.at,
            text: format!(
                "`{}` is not part of the overlay language: skipped, as MissionLab skips it",
                s.ch.escape_default()
            ),
        });
    }
    // Group equal warnings, in the order of their first line.
    w.warnings.sort_by_key(|w| w.at);
    let mut groups: Vec<(lex::Pos, &str, Vec<usize>)> = Vec::new();
    for wn in &w.warnings {
        match groups.iter_mut().find(|g| g.1 == wn.text) {
            Some(g) => g.2.push(wn.at.line),
            None => groups.push((wn.at, &wn.text, vec![wn.at.line])),
        }
    }
    let mut warnings = Vec::new();
    let mut header = Vec::new();
    let mut counts = Vec::new();
    for (p, textw, lines) in &groups {
        let mut others: Vec<usize> = lines[1..].to_vec();
        others.dedup();
        others.retain(|l| *l != p.line);
        let mut also = String::new();
        if !others.is_empty() {
            let shown: Vec<String> = others.iter().take(LISTED).map(|l| l.to_string()).collect();
            also = format!(
                " (also line{} {}",
                if others.len() > 1 { "s" } else { "" },
                shown.join(", ")
            );
            if others.len() > LISTED {
                also += &format!(
                    " and {} more, listed in the scenario's header",
                    others.len() - LISTED
                );
            }
            also += ")";
        }
        warnings.push(at(*p, &format!("{textw}{also}")));
        counts.push(lines.len());
        let all: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        let s = if all.len() > 1 { "s" } else { "" };
        header.push(escape(&format!("line{s} {}: {textw}", all.join(", "))).into_owned());
    }
    let toml_origin = format!("{origin} (imported)");
    let (toml, origins) = write::scenario(&w, origin, opts, &header);
    let checked = crate::parse_str_with(&toml, &toml_origin, limits)
        .and_then(|sc| crate::build_simulation(sc, &toml, &toml_origin).map(|_| ()));
    match checked {
        Ok(()) => Ok(Imported {
            toml,
            warnings,
            counts,
        }),
        Err(ds) => Err(ds.0.iter().map(|d| blame(d, origin, &origins, &w)).collect()),
    }
}

/// A word for a line written in another comment style.
fn hint(text: &str, p: lex::Pos) -> &'static str {
    let line = text.lines().nth(p.line - 1).unwrap_or("").trim_start();
    if line.starts_with("//") || line.starts_with('#') {
        " (a comment in an overlay starts with `--`)"
    } else {
        ""
    }
}

/// Just after the text's last character that is not white space (where
/// "got the end of the file" errors point).
fn end_of(text: &str) -> lex::Pos {
    let body = text.trim_end();
    let line = body.matches('\n').count() + 1;
    let column = body.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    lex::Pos { line, column }
}

/// A problem the validator found in the imported scenario, at the overlay
/// line its field came from.
fn blame(d: &crate::Diagnostic, origin: &str, origins: &write::Origins, w: &world::World) -> String {
    // The robots and the start are blamed on the start's line; anything
    // else on the last piece written at or before the diagnostic's line.
    let start = w.start.map(|s| (s.2, "the start (`PP`)".to_string()));
    let piece = origins
        .iter()
        .rev()
        .find(|(toml_line, _, _)| *toml_line <= d.line)
        .map(|(_, l, what)| (*l, what.clone()));
    let whole = (w.area_line.max(1), "the imported scenario".to_string());
    let (line, what) = if d.field.starts_with("robots") || d.field == "arena.start" {
        start.unwrap_or(whole)
    } else if d.field.is_empty() {
        whole
    } else {
        piece.unwrap_or(whole)
    };
    // Name the overlay lines of the obstacles the message mentions.
    let mut notes = Vec::new();
    for (i, _) in d.message.match_indices("obstacles[") {
        let rest = &d.message[i + 10..];
        if let Some(n) = rest.split(']').next().and_then(|n| n.parse::<usize>().ok()) {
            if let Some(o) = w.obstacles.get(n) {
                notes.push(format!("obstacles[{n}] is the `{}` on line {}", o.from, o.line));
            }
        }
    }
    notes.dedup();
    let notes = if notes.is_empty() {
        String::new()
    } else {
        format!(" ({})", notes.join("; "))
    };
    let field = if d.field.is_empty() {
        String::new()
    } else {
        format!("{}: ", d.field)
    };
    escape(&format!("{origin}:{line}: {what}: {field}{}{notes}", d.message)).into_owned()
}
