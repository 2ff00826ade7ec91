//! Tokens of MissionLab's Overlay Description Language, read the way
//! MissionLab's scanner reads them: case-insensitive keywords, the longest
//! match wins and a tie goes to the earlier rule (so `Obj` is the objective
//! keyword `OBJ`, `Objects` a word, `5a` a file name), `--` starts a
//! comment, and a character no rule takes is skipped with a warning.

/// Where a token starts: 1-based line and column (in characters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Pos {
    pub line: usize,
    pub column: usize,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Tok {
    /// A keyword, as MissionLab spells it (upper case).
    Key(Key),
    /// A word: a letter, then letters, digits, `_` or `-`, maybe a final `*`.
    Word(String),
    /// A `"quoted string"` (without its quotes).
    Quoted(String),
    Number(f64),
    /// Anything else made of letters, digits, `_`, `-` and `.` (`a.map`,
    /// `1.2.3`): MissionLab's FILENAME token.
    FileName(String),
}

/// MissionLab's keywords, in its scanner's order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Key {
    Scenario,
    Site,
    Origin,
    GlobalRefPoint,
    Heading,
    MissionArea,
    LoadMap,
    Set,
    ZoomFactor,
    Scale,
    ControlMeasures,
    Aa,
    Atk,
    Axis,
    Boundary,
    Attractor,
    Object,
    Basket,
    Bp,
    Gap,
    Heightmap,
    Ldlc,
    Obj,
    Obstacle,
    Pl,
    Pp,
    Sp,
    Lat,
    Lon,
    Utm,
    Wall,
    Room,
    Door,
    Hallway,
    Centerline,
    Width,
    Extents,
    WaypointFile,
    Movable,
    Fixed,
    Container,
}

/// Every keyword with its spelling; `CONTROL MEASURES:` and `LD/LC` are
/// matched apart (they hold a space or a slash).
const KEYWORDS: &[(&str, Key)] = &[
    ("SCENARIO", Key::Scenario),
    ("SITE", Key::Site),
    ("ORIGIN", Key::Origin),
    ("GLOBAL_REF_POINT", Key::GlobalRefPoint),
    ("HEADING", Key::Heading),
    ("MISSION-AREA", Key::MissionArea),
    ("LOAD-MAP", Key::LoadMap),
    ("SET", Key::Set),
    ("ZOOM-FACTOR", Key::ZoomFactor),
    ("SCALE", Key::Scale),
    ("AA", Key::Aa),
    ("ATK", Key::Atk),
    ("AXIS", Key::Axis),
    ("BOUNDARY", Key::Boundary),
    ("ATTRACTOR", Key::Attractor),
    ("OBJECT", Key::Object),
    ("BASKET", Key::Basket),
    ("BP", Key::Bp),
    ("GAP", Key::Gap),
    ("HEIGHTMAP", Key::Heightmap),
    ("LDLC", Key::Ldlc),
    ("OBJ", Key::Obj),
    ("OBSTACLE", Key::Obstacle),
    ("PL", Key::Pl),
    ("PP", Key::Pp),
    ("SP", Key::Sp),
    ("LAT", Key::Lat),
    ("LON", Key::Lon),
    ("UTM", Key::Utm),
    ("WALL", Key::Wall),
    ("ROOM", Key::Room),
    ("DOOR", Key::Door),
    ("HALLWAY", Key::Hallway),
    ("CENTERLINE", Key::Centerline),
    ("WIDTH", Key::Width),
    ("EXTENTS", Key::Extents),
    ("WAYPOINT-FILE", Key::WaypointFile),
    ("MOVABLE", Key::Movable),
    ("FIXED", Key::Fixed),
    ("CONTAINER", Key::Container),
];

impl Key {
    /// The keyword as MissionLab's manual writes it.
    pub fn spelling(self) -> &'static str {
        match self {
            Key::ControlMeasures => "CONTROL MEASURES:",
            Key::Ldlc => "LD/LC",
            k => KEYWORDS.iter().find(|(_, kk)| *kk == k).map_or("?", |(s, _)| s),
        }
    }
}

/// A character the scanner skipped (MissionLab prints "invalid character
/// ignored" for it).
#[derive(Clone, Debug, PartialEq)]
pub struct Skipped {
    pub at: Pos,
    pub ch: char,
}

/// Tokens with their positions, and the characters skipped.
pub type Tokens = (Vec<(Pos, Tok)>, Vec<Skipped>);

/// The tokens of `text` with their positions, and the characters skipped.
/// An unterminated string is an error at its opening quote.
pub fn tokens(text: &str) -> Result<Tokens, (Pos, String)> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut skipped = Vec::new();
    let (mut i, mut line, mut line_start) = (0usize, 1usize, 0usize);
    while i < chars.len() {
        let at = Pos {
            line,
            column: i - line_start + 1,
        };
        let c = chars[i];
        if c == '\n' {
            line += 1;
            i += 1;
            line_start = i;
            continue;
        }
        // A carriage return before a newline is part of the line end.
        if c == ' ' || c == '\t' || (c == '\r' && chars.get(i + 1) == Some(&'\n')) {
            i += 1;
            continue;
        }
        if c == '"' {
            let end = chars[i + 1..].iter().position(|&d| d == '"' || d == '\n');
            match end.map(|e| i + 1 + e) {
                Some(e) if chars[e] == '"' => {
                    out.push((at, Tok::Quoted(chars[i + 1..e].iter().collect())));
                    i = e + 1;
                }
                _ => return Err((at, "a string opened with `\"` is not closed on its line".into())),
            }
            continue;
        }
        // Candidate lengths of each rule at `i`; the longest wins, a tie
        // goes to the rule listed first (keywords, strings, words, numbers,
        // file names, comments).
        let word = word_len(&chars[i..]);
        let number = number_len(&chars[i..]);
        let file = chars[i..].iter().take_while(|&&d| is_file_char(d)).count();
        let comment = if chars[i..].starts_with(&['-', '-']) {
            chars[i..].iter().take_while(|&&d| d != '\n').count()
        } else {
            0
        };
        let (key, key_len) = keyword_at(&chars[i..]);
        let best = key_len.max(word).max(number).max(file).max(comment);
        if best == 0 {
            if c != '\r' || chars.get(i + 1) != Some(&'\n') {
                skipped.push(Skipped { at, ch: c });
            }
            i += 1;
            continue;
        }
        let lexeme: String = chars[i..i + best].iter().collect();
        let tok = if key_len == best {
            key.map(Tok::Key)
        } else if word == best {
            Some(Tok::Word(lexeme))
        } else if number == best {
            // Rust reads every number the pattern takes; were one left
            // over it would be refused as a file name, never dropped.
            Some(lexeme.parse::<f64>().map_or(Tok::FileName(lexeme), Tok::Number))
        } else if file == best && !lexeme.starts_with("--") {
            Some(Tok::FileName(lexeme))
        } else {
            // A comment (or a file-name-shaped run starting `--`, which
            // MissionLab's scanner also drops).
            None
        };
        if let Some(t) = tok {
            out.push((at, t));
        }
        i += best;
    }
    Ok((out, skipped))
}

fn is_file_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.'
}

/// `[a-zA-Z][a-zA-Z0-9_-]*\*?`
fn word_len(s: &[char]) -> usize {
    if !s.first().is_some_and(|c| c.is_ascii_alphabetic()) {
        return 0;
    }
    let n = 1 + s[1..]
        .iter()
        .take_while(|&&c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        .count();
    if s.get(n) == Some(&'*') {
        n + 1
    } else {
        n
    }
}

/// `[+-]?(D+|D*\.D+|D+\.D*)([eE][-+]?D+)?`
fn number_len(s: &[char]) -> usize {
    let digits = |from: usize| {
        s[from.min(s.len())..]
            .iter()
            .take_while(|c| c.is_ascii_digit())
            .count()
    };
    let mut i = usize::from(matches!(s.first(), Some('+') | Some('-')));
    let whole = digits(i);
    i += whole;
    let mut frac = 0;
    if s.get(i) == Some(&'.') {
        frac = digits(i + 1);
        if whole > 0 || frac > 0 {
            i += 1 + frac;
        }
    }
    if whole == 0 && frac == 0 {
        return 0;
    }
    if matches!(s.get(i), Some('e') | Some('E')) {
        let mut j = i + 1;
        if matches!(s.get(j), Some('+') | Some('-')) {
            j += 1;
        }
        let e = digits(j);
        if e > 0 {
            i = j + e;
        }
    }
    i
}

/// The longest keyword at the start of `s` (case-insensitive), if any.
fn keyword_at(s: &[char]) -> (Option<Key>, usize) {
    let mut best = (None, 0);
    let starts = |w: &str| w.len() <= s.len() && w.chars().zip(s).all(|(a, b)| a.eq_ignore_ascii_case(b));
    for (w, k) in KEYWORDS {
        if w.len() > best.1 && starts(w) {
            best = (Some(*k), w.len());
        }
    }
    if starts("LD/LC") && best.1 < 5 {
        best = (Some(Key::Ldlc), 5);
    }
    // CONTROL[ \t]+MEASURES:
    if starts("CONTROL") {
        let gap = s[7..].iter().take_while(|&&c| c == ' ' || c == '\t').count();
        let rest = &s[7 + gap..];
        let tail = "MEASURES:";
        if gap > 0
            && tail.len() <= rest.len()
            && tail.chars().zip(rest).all(|(a, b)| a.eq_ignore_ascii_case(b))
        {
            best = (Some(Key::ControlMeasures), 7 + gap + tail.len());
        }
    }
    best
}

/// How a message shows a token.
pub fn describe(t: &Tok) -> String {
    match t {
        Tok::Key(k) => format!("the keyword `{}`", k.spelling()),
        Tok::Word(w) => format!("the word `{w}`"),
        Tok::Quoted(q) => format!("the string \"{q}\""),
        Tok::Number(n) => format!("the number {n}"),
        Tok::FileName(f) => format!("`{f}`"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn toks(s: &str) -> Vec<Tok> {
        tokens(s).unwrap().0.into_iter().map(|(_, t)| t).collect()
    }

    #[test]
    fn longest_match_then_rule_order() {
        assert_eq!(toks("Obj"), [Tok::Key(Key::Obj)]);
        assert_eq!(
            toks("object OBJECTS"),
            [Tok::Key(Key::Object), Tok::Word("OBJECTS".into())]
        );
        assert_eq!(toks("StartPlace*"), [Tok::Word("StartPlace*".into())]);
        assert_eq!(
            toks("-5 .5 233. 1e3"),
            [
                Tok::Number(-5.0),
                Tok::Number(0.5),
                Tok::Number(233.0),
                Tok::Number(1000.0)
            ]
        );
        assert_eq!(
            toks("5a 1.2.3 island-3d.hm"),
            [
                Tok::FileName("5a".into()),
                Tok::FileName("1.2.3".into()),
                Tok::FileName("island-3d.hm".into())
            ]
        );
        assert_eq!(
            toks("LD/LC control \t Measures: x"),
            [
                Tok::Key(Key::Ldlc),
                Tok::Key(Key::ControlMeasures),
                Tok::Word("x".into())
            ]
        );
        assert_eq!(
            toks("WALL -- a comment\n--x\n1--2"),
            [Tok::Key(Key::Wall), Tok::FileName("1--2".into())]
        );
    }

    #[test]
    fn positions_and_skipped_characters() {
        let (t, s) = tokens("a\n  b, c\r\n\"q r\"").unwrap();
        let at: Vec<(usize, usize)> = t.iter().map(|(p, _)| (p.line, p.column)).collect();
        assert_eq!(at, [(1, 1), (2, 3), (2, 6), (3, 1)]);
        assert_eq!(
            s,
            [Skipped {
                at: Pos { line: 2, column: 4 },
                ch: ','
            }]
        );
        assert_eq!(tokens("x \"open\ny").unwrap_err().0, Pos { line: 1, column: 3 });
    }
}
