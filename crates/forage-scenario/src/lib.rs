//! Scenario files for forage: TOML in, a validated
//! [`forage_core::scenario::Scenario`] out, and every problem reported as
//! `file:line:column: field: message`.
//!
//! The format is documented field by field in `docs/scenario-format.md`.
//! Parsing happens in three layers:
//!
//! 1. `toml` + serde into the file structs of [`mod@file`]: TOML syntax errors,
//!    wrong types and unknown fields stop here (one diagnostic, with the
//!    span the TOML layer reports);
//! 2. validation ([`validate`]) fills defaults and checks every rule,
//!    collecting *all* problems, each with a dotted field path such as
//!    `pucks[2].positions[1]`;
//! 3. the paths are located in a `toml_edit` document of the same text to
//!    give line and column.
//!
//! It also holds [`output`], the one way every forage crate writes a file
//! (atomically, respecting links, devices and `-`).
//!
//! This crate never prints messages and never panics on user input.

use forage_core::scenario::Scenario;
use std::fmt;
use std::path::Path;

pub mod file;
pub mod limits;
mod locate;
pub mod output;
pub mod overlay;
pub mod overrides;
pub mod save;
pub mod validate;

pub use overrides::{apply_overrides, parse_with_overrides};

/// The scenario the CLI runs when none is named.
pub const DEFAULT_SCENARIO: &str = "e4-homogeneous";

/// One problem in a scenario file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// The file name (or built-in name) the text came from.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
    /// Dotted field path, e.g. `robots.radius` or `pucks[2].positions[1]`;
    /// empty when the problem is with the file as a whole.
    pub field: String,
    pub message: String,
}

/// One line `FILE:LINE:COLUMN: FIELD: MESSAGE`. The file name, the field
/// and the message may quote the file (names, values, keys): their control
/// characters are escaped, so a diagnostic is always exactly one line and a
/// file cannot forge another.
impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use forage_core::text::escape;
        let clipped = clip(&self.message);
        let (file, message) = (escape(&self.file), escape(&clipped));
        if self.field.is_empty() {
            write!(f, "{file}:{}:{}: {message}", self.line, self.column)
        } else {
            write!(
                f,
                "{file}:{}:{}: {}: {message}",
                self.line,
                self.column,
                escape(&self.field)
            )
        }
    }
}

/// The longest word (a run without spaces) a message shows whole.
pub const MAX_WORD: usize = 80;

/// `text` with every word longer than [`MAX_WORD`] characters cut to its
/// start and end and its length: a value echoed from the input (a
/// 100,000-digit `--set`, a pasted blob) costs a line, not a megabyte.
pub fn clip(text: &str) -> std::borrow::Cow<'_, str> {
    if text.len() <= MAX_WORD || !text.split(' ').any(|w| w.chars().count() > MAX_WORD) {
        return std::borrow::Cow::Borrowed(text);
    }
    let words: Vec<String> = text
        .split(' ')
        .map(|w| {
            let n = w.chars().count();
            if n <= MAX_WORD {
                return w.to_string();
            }
            let head: String = w.chars().take(24).collect();
            let tail: String = w.chars().skip(n - 8).collect();
            format!("{head}...{tail} ({} characters)", limits::num(n as f64))
        })
        .collect();
    std::borrow::Cow::Owned(words.join(" "))
}

/// Every problem found in one scenario, in file order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostics {}

impl Diagnostics {
    fn one(file: &str, field: &str, message: impl Into<String>) -> Diagnostics {
        Diagnostics(vec![Diagnostic {
            file: file.to_string(),
            line: 1,
            column: 1,
            field: field.to_string(),
            message: message.into(),
        }])
    }
}

/// Parses and validates a scenario. `origin` is the file name shown in
/// diagnostics; its stem is the scenario's name when the file gives none.
pub fn parse_str(text: &str, origin: &str) -> Result<Scenario, Diagnostics> {
    parse_str_with(text, origin, &limits::Limits::current())
}

/// [`parse_str`] against the given size limits instead of the process's
/// (see [`limits`]).
pub fn parse_str_with(text: &str, origin: &str, limits: &limits::Limits) -> Result<Scenario, Diagnostics> {
    // The span-keeping document only locates errors: parsed only when there
    // are some (it costs as much again as the parse itself, in time and memory).
    let parse_doc = || toml_edit::Document::parse(text).ok();
    let at = |offset: usize| locate::line_col(text, offset);
    let file: file::ScenarioFile = match toml::from_str(text) {
        Ok(f) => f,
        Err(e) => {
            let doc = parse_doc();
            let (line, column) = e.span().map_or((1, 1), |s| at(s.start));
            let field = match (&doc, e.span()) {
                (Some(d), Some(s)) => locate::path_at(d, s.start).unwrap_or_default(),
                _ => String::new(),
            };
            let field = if field.is_empty() && doc.is_none() {
                "toml".to_string()
            } else {
                field
            };
            let message = plain_types(e.message().trim()).replace('\n', " ");
            return Err(Diagnostics(vec![Diagnostic {
                file: origin.to_string(),
                line,
                column,
                field,
                message,
            }]));
        }
    };
    validate::build_with(file, origin, limits).map_err(|errs| {
        let doc = parse_doc();
        let mut ds: Vec<Diagnostic> = errs
            .into_iter()
            .map(|(field, message)| {
                let (line, column) = doc
                    .as_ref()
                    .and_then(|d| locate::span_of(d, &field))
                    .map_or((1, 1), |s| at(s.start));
                Diagnostic {
                    file: origin.to_string(),
                    line,
                    column,
                    field,
                    message,
                }
            })
            .collect();
        ds.sort_by_key(|d| (d.line, d.column));
        Diagnostics(ds)
    })
}

/// serde names Rust types in its messages; say what to write in TOML instead.
fn plain_types(msg: &str) -> String {
    let mut m = msg.to_string();
    for (rust, toml) in [
        ("expected i64", "expected an integer"),
        ("expected u64", "expected an integer"),
        ("expected f64", "expected a number"),
        ("expected usize", "expected an integer"),
        ("expected u32", "expected an integer"),
    ] {
        m = m.replace(rust, toml);
    }
    // serde names the Rust type of a section (`expected struct RobotsFile`);
    // to the user it is a table (`[robots]` or `robots = { ... }`).
    while let Some(i) = m.find("expected struct ") {
        let name_start = i + "expected struct ".len();
        let name_end = m[name_start..]
            .find(|c: char| !c.is_ascii_alphanumeric() && c != '_')
            .map_or(m.len(), |j| name_start + j);
        m.replace_range(i..name_end, "expected a table");
    }
    m
}

/// A world the scenario describes but that cannot be built (no free place
/// for robot 428, an FSA that does not compile) as a diagnostic at the
/// section responsible: `[robots]`, `[[pucks]]` number k, the event.
pub fn build_diagnostic(text: &str, origin: &str, e: &forage_core::BuildError) -> Diagnostic {
    let (field, message) = e.field_and_detail();
    let (line, column) = toml_edit::Document::parse(text)
        .ok()
        .and_then(|d| locate::span_of(&d, &field))
        .map_or((1, 1), |s| locate::line_col(text, s.start));
    Diagnostic {
        file: origin.to_string(),
        line,
        column,
        field,
        message,
    }
}

/// Builds the simulation of a validated scenario; a world that cannot be
/// built is reported like any other problem in the file ([`build_diagnostic`]).
pub fn build_simulation(
    sc: Scenario,
    text: &str,
    origin: &str,
) -> Result<forage_core::Simulation, Diagnostics> {
    forage_core::Simulation::new(sc).map_err(|e| Diagnostics(vec![build_diagnostic(text, origin, &e)]))
}

/// The text [`load`] would read for `name_or_path`: the file's, else the
/// built-in scenario's; `None` when neither exists or the file cannot be read.
pub fn source_text(name_or_path: &str) -> Option<String> {
    let path = Path::new(name_or_path);
    if path.exists() {
        return read_text(path, "scenario").ok();
    }
    builtin(name_or_path).map(|b| b.text.to_string())
}

/// Reads and parses a scenario file; an unreadable file is one diagnostic
/// naming the path.
pub fn load_file(path: &Path) -> Result<Scenario, Diagnostics> {
    read_and_parse(path).map(|(s, _)| s)
}

fn read_and_parse(path: &Path) -> Result<(Scenario, String), Diagnostics> {
    let text = read_text(path, "scenario")?;
    let s = parse_str(&text, &path.display().to_string())?;
    Ok((s, text))
}

/// Reads a text input file (a scenario, a sweep or plan file): an
/// unreadable file is one diagnostic naming the path, and bytes that are
/// not UTF-8 one diagnostic at the line and column of the first bad byte
/// (TOML is UTF-8; a file saved in Latin-1 would otherwise be reported at
/// 1:1). `what` names the file's role in the message ("scenario").
pub fn read_text(path: &Path, what: &str) -> Result<String, Diagnostics> {
    let origin = path.display().to_string();
    let bytes = std::fs::read(path)
        .map_err(|e| Diagnostics::one(&origin, "", format!("cannot read the {what} file: {e}")))?;
    String::from_utf8(bytes).map_err(|e| {
        let bytes = e.as_bytes();
        let good = e.utf8_error().valid_up_to();
        // The text before the bad byte is valid UTF-8 by definition.
        let before = std::str::from_utf8(&bytes[..good]).unwrap_or_default();
        let (line, column) = locate::line_col(before, good);
        Diagnostics(vec![Diagnostic {
            file: origin.clone(),
            line,
            column,
            field: String::new(),
            message: format!(
                "the {what} file is not UTF-8 text: byte 0x{:02X} (byte offset {good}) cannot start or continue a UTF-8 character; save the file as UTF-8",
                bytes.get(good).copied().unwrap_or_default()
            ),
        }])
    })
}

/// A scenario shipped with forage (`scenarios/NAME.toml`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Builtin {
    pub name: &'static str,
    pub description: &'static str,
    pub text: &'static str,
}

macro_rules! builtin {
    ($name:literal, $desc:literal) => {
        Builtin {
            name: $name,
            description: $desc,
            text: include_str!(concat!("../../../scenarios/", $name, ".toml")),
        }
    };
}

static BUILTINS: &[Builtin] = &[
    builtin!(
        "e1-homogeneous",
        "E1 (Table 4.6): 2 homogeneous robots, 12 red + 8 green pucks, one home"
    ),
    builtin!(
        "e1-heterogeneous",
        "E1 (Table 4.6): 2 specialised robots (red, green), 12 red + 8 green pucks, one home"
    ),
    builtin!(
        "e2-homogeneous",
        "E2 (Table 4.7): 3 homogeneous robots, 12/8/7 pucks of mixed sizes, one home"
    ),
    builtin!(
        "e2-heterogeneous",
        "E2 (Table 4.7): 3 specialised robots, 12/8/7 pucks of mixed sizes, one home"
    ),
    builtin!(
        "e3-homogeneous",
        "E3 (Table 4.8): 3 homogeneous robots, 12/8/7 pucks of mixed sizes, one home per colour"
    ),
    builtin!(
        "e3-heterogeneous",
        "E3 (Table 4.8): 3 specialised robots, 12/8/7 pucks of mixed sizes, one home per colour"
    ),
    builtin!(
        "e4-homogeneous",
        "E4 (Table 4.9): 6 homogeneous robots, 24/16/14 pucks, one home per colour"
    ),
    builtin!(
        "e4-heterogeneous",
        "E4 (Table 4.9): 6 specialised robots (2 per colour), 24/16/14 pucks, one home per colour"
    ),
    builtin!(
        "e5-team-3",
        "E5 (Table 4.10): 3 homogeneous robots, 54 pucks, one home per colour"
    ),
    builtin!(
        "e5-team-4",
        "E5 (Table 4.10): 4 homogeneous robots, 54 pucks, one home per colour"
    ),
    builtin!(
        "e5-team-5",
        "E5 (Table 4.10): 5 homogeneous robots, 54 pucks, one home per colour"
    ),
    builtin!(
        "e5-team-6",
        "E5 (Table 4.10): 6 homogeneous robots, 54 pucks, one home per colour"
    ),
    builtin!(
        "e5-team-7",
        "E5 (Table 4.10): 7 homogeneous robots, 54 pucks, one home per colour"
    ),
    builtin!(
        "e5-team-8",
        "E5 (Table 4.10): 8 homogeneous robots, 54 pucks, one home per colour"
    ),
    builtin!(
        "example-obstacles",
        "E4's world with circular and rectangular obstacles"
    ),
    builtin!(
        "example-events",
        "timed events: an obstacle appears, a robot joins, a robot fails, more pucks arrive"
    ),
    builtin!(
        "example-large-team",
        "40 robots, 200 pucks of 4 colours, a 62 x 60 m arena with 4 homes"
    ),
    builtin!(
        "example-missionlab",
        "E4 homogeneous under the MissionLab 7.0 compatibility profile"
    ),
    builtin!(
        "example-custom-fsa",
        "E3's world with a controller written inline in the scenario"
    ),
    builtin!(
        "scale-100",
        "E4 grown 16x: 100 robots, 864 pucks, 48 homes on 124 x 120 m"
    ),
    builtin!(
        "scale-1000",
        "E4 grown 169x: 1000 robots, 9126 pucks, 507 homes on 403 x 390 m"
    ),
    builtin!(
        "scale-10000",
        "E4 grown 1681x: 10000 robots, 90774 pucks, 5043 homes on 1271 x 1230 m"
    ),
    builtin!(
        "scale-100000",
        "E4 grown 16641x: 100000 robots, 898614 pucks, 49923 homes on 3999 x 3870 m"
    ),
    builtin!(
        "scale-dense-10000",
        "E4 grown 420x with 4x the robots: 10000 robots, 22680 pucks on 651 x 600 m"
    ),
    builtin!(
        "argos-foraging",
        "ARGoS's foraging example: 4 x 4 m, 20 robots, 15 respawning items, a nest strip (continuous)"
    ),
];

/// Every shipped scenario, in a stable order.
pub fn builtins() -> &'static [Builtin] {
    BUILTINS
}

/// A shipped scenario by name.
pub fn builtin(name: &str) -> Option<&'static Builtin> {
    BUILTINS.iter().find(|b| b.name == name)
}

/// Loads `name_or_path`: a file if such a path exists, else a built-in
/// scenario name. Returns the scenario and its source text.
pub fn load(name_or_path: &str) -> Result<(Scenario, String), Diagnostics> {
    let path = Path::new(name_or_path);
    if path.exists() {
        return read_and_parse(path);
    }
    if let Some(b) = builtin(name_or_path) {
        let s = parse_str(b.text, &format!("{}.toml", b.name))?;
        return Ok((s, b.text.to_string()));
    }
    let names: Vec<&str> = BUILTINS.iter().map(|b| b.name).collect();
    Err(Diagnostics::one(
        name_or_path,
        "",
        format!(
            "no such file, and no built-in scenario of that name; built-ins: {}",
            names.join(", ")
        ),
    ))
}
