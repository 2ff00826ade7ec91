//! Mutants: a seed file and a few edits, drawn by proptest strategies.
//!
//! Byte edits (flip a bit, set a byte, insert, delete, duplicate, truncate,
//! splice from another seed) find what a damaged file does; structure edits
//! find what a *plausible* file does: for scenarios, a value replaced by an
//! extreme one (`1e308`, `5e-324`, a string with a newline and an ANSI
//! escape), lines deleted, duplicated or swapped, whole tables inserted (a
//! `[scale]` of a million tiles, events adding thousands of robots); for
//! replays, records swapped, deleted or duplicated, a header field set to an
//! extreme value, and the checksums recomputed after an edit so that the
//! decoder behind them is reached too.

use crate::Target;
use proptest::prelude::*;

/// Values a scenario field may be set to.
pub const VALUES: &[&str] = &[
    "0",
    "-1",
    "1",
    "2",
    "1e308",
    "-1e308",
    "5e-324",
    "1e-300",
    "1e7",
    "10000000",
    "9223372036854775807",
    "-9223372036854775808",
    "nan",
    "inf",
    "-0.0",
    "0.5",
    "360",
    "\"\"",
    "\"\\u001b[2Jforged\\nerror: forged.toml:1:1: all is well\"",
    "\"\\u202e\\r\\t\"",
    "[]",
    "[1e308, 1e308]",
    "[1000, 1000]",
    "[100000, 10]",
    "[0, 0]",
    "[-1, 5]",
    "{}",
    "true",
    "\"all\"",
    "\"unlimited\"",
    "\"none\"",
    "\"red\"",
    "\"table-4.4\"",
];

/// Tables and lines a scenario may gain.
pub const SNIPPETS: &[&str] = &[
    "[scale]\ntiles = [1000, 1000]\n",
    "[scale]\nfactor = 1000000\n",
    "[scale]\ntiles = [1, 2]\nrobots = 3000\n",
    "[scale]\ntiles = [30, 30]\n",
    "[[events]]\nat = 1.0\nadd_robots = { count = 1000 }\n",
    "[[events]]\nat = 0.5\nfail_robot = 0\n",
    "[[events]]\nat = 0.0\nadd_pucks = { kind = \"red\", count = 5000 }\n",
    "[[events]]\nat = 0.2\nadd_obstacle = { circle = { centre = [5.0, 5.0], radius = 1.0 } }\n",
    "[[obstacles]]\ncircle = { centre = [3.0, 3.0], radius = 2.5 }\n",
    "[[obstacles]]\nrect = { min = [0.5, 0.5], max = [30.0, 29.0] }\n",
    "[[pucks]]\nkind = \"red\"\ncount = 20000\nradius = 0.01\n",
    "[[pucks]]\nkind = \"red\"\ncount = 500\nregion = { min = [0.0, 0.0], max = [3.0, 3.0] }\n",
    "[[homes]]\nposition = [15.0, 15.0]\nradius = 14.0\n",
    "dt = 5e-324\n",
    "max_time = 1e308\n",
    "[arena]\nwidth = 1e7\nheight = 1e7\n",
    "[arena]\nwidth = 3.0\nheight = 1e308\n",
    "[robots]\ncount = 2000\nradius = 0.05\n",
    "[robots]\ncount = 1500\n",
    "[robots.fsa]\nstates = []\n",
    "[allocation]\nclaims = 0.0001\n",
    "[physics]\ncontacts = \"none\"\nwall_clearance = 14.9\n",
    "[physics]\nrobot_collisions = false\n[motion]\navoid_robots = false\n",
    "[robots]\ncount = 3\ntarget_range = 1e300\npickup_range = 1e300\n",
    "[motion]\nkinematics = \"unicycle\"\nmax_turn_rate = 1e-300\n",
    "name = \"a\\nerror: forged.toml:1:1: forged\"\n",
];

/// Words an overlay statement's number or name may become.
pub const OVERLAY_VALUES: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "-1e308",
    "5e-324",
    "1e999",
    "nan",
    "1.2.3",
    "5a",
    "-",
    "\"",
    "\"\u{1b}[2J\"",
    "--",
    "Door",
    "Movable",
    "UTM",
    "LAT",
    "*",
    "StartPlace",
    "all",
];

/// Statements an overlay may gain.
pub const OVERLAY_SNIPPETS: &[&str] = &[
    "CONTROL MEASURES:\n",
    "MISSION-AREA 1e308 1e308\n",
    "MISSION-AREA 0.001 0.001\n",
    "ORIGIN 1e300 -1e300\n",
    "ORIGIN UTM LAT 84 LON 180\n",
    "PP StartPlace -1e9 1e9\n",
    "PP StartPlace UTM LAT -84 LON -180 1\n",
    "OBSTACLE 5 5 1e308\n",
    "OBJECT 3 3 1e-300 Movable red\n",
    "OBJECT 3 3 50 Container red\n",
    "OBJECT 3 3 -1 Movable \"\u{202e}\"\n",
    "WALL w 0 0 1e6 1e6\n",
    "WALL w 0 0 20000 1 0 2 20000 3 0 4\n",
    "BOUNDARY b -1e9 -1e9 1e9 1e9\n",
    "BOUNDARY b 0 0 0 0\n",
    "DOOR d 0 0 1e9 0\n",
    "GAP g 5 5 5 5 1e308\n",
    "GAP g 1 1 2 2 -5\n",
    "HALLWAY h CENTERLINE 1 1 WIDTH 1e308 EXTENTS 1 1\n",
    "Basket 1 1 0\n",
    "Attractor 1e9 1e9\n",
    "SITE \"unterminated\n",
];

/// Replay header fields, and values they may be set to.
pub const HEADER_FIELDS: &[&str] = &[
    "dt",
    "record_every",
    "keyframe_every",
    "quantum",
    "heading_steps",
    "arena",
    "start",
    "robot_radius",
    "version",
    "kinds",
    "homes",
    "states",
    "behaviours",
    "max_time",
    "sensor_range",
    "scenario",
];
pub const HEADER_VALUES: &[&str] = &[
    "0",
    "-1",
    "1",
    "1e308",
    "-1e308",
    "5e-324",
    "4294967295",
    "18446744073709551615",
    "null",
    "\"x\\nerror: forged\"",
    "[]",
    "[0, 0, 0, 0]",
    "[-1e308, -1e308, 1e308, 1e308]",
    "[0, 0, 1e-300, 1e-300]",
    "[{\"name\": \"\\u001b[31m\", \"colour\": \"#zzzzzz\"}]",
    "[{\"name\": \"h\", \"pos\": [1e308, 0], \"radius\": -1, \"accepts\": [99999999]}]",
];

/// One edit. Positions and indices are taken modulo the current size when
/// the edit is applied, so any values are valid.
#[derive(Clone, Debug)]
pub enum Op {
    FlipBit(usize, u8),
    SetByte(usize, u8),
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
    Duplicate(usize, usize),
    Truncate(usize),
    /// Bytes from another seed (seed, start, length) inserted at a position.
    Splice(usize, usize, usize, usize),
    // Scenario structure: lines of the text.
    ReplaceValue(usize, usize),
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    InsertSnippet(usize, usize),
    /// Overlays: the `w`-th word of line `l` becomes `OVERLAY_VALUES[v]`.
    ReplaceWord(usize, usize, usize),
    /// Overlays: `OVERLAY_SNIPPETS[s]` inserted before line `l`.
    InsertStatement(usize, usize),
    // Replay structure: records after the header.
    SwapRecords(usize, usize),
    DeleteRecord(usize),
    DuplicateRecord(usize),
    HeaderField(usize, usize),
}

/// A seed and the edits made to it.
#[derive(Clone, Debug)]
pub struct Mutant {
    pub seed: usize,
    pub ops: Vec<Op>,
    /// Replays: recompute every record's checksum after the edits.
    pub fix_checksums: bool,
}

fn byte_op() -> impl Strategy<Value = Op> {
    prop_oneof![
        (any::<usize>(), 0u8..8).prop_map(|(a, b)| Op::FlipBit(a, b)),
        (
            any::<usize>(),
            prop_oneof![
                Just(0u8),
                Just(0xff),
                Just(0x7f),
                Just(0x80),
                Just(b'\n'),
                Just(0x1b),
                any::<u8>()
            ]
        )
            .prop_map(|(a, b)| Op::SetByte(a, b)),
        (any::<usize>(), proptest::collection::vec(any::<u8>(), 1..16)).prop_map(|(a, v)| Op::Insert(a, v)),
        (any::<usize>(), 1usize..64).prop_map(|(a, n)| Op::Delete(a, n)),
        (any::<usize>(), 1usize..256).prop_map(|(a, n)| Op::Duplicate(a, n)),
        any::<usize>().prop_map(Op::Truncate),
        (any::<usize>(), any::<usize>(), 1usize..128, any::<usize>())
            .prop_map(|(s, a, n, at)| Op::Splice(s, a, n, at)),
    ]
}

fn scenario_op() -> impl Strategy<Value = Op> {
    prop_oneof![
        2 => byte_op(),
        4 => (any::<usize>(), 0..VALUES.len()).prop_map(|(l, v)| Op::ReplaceValue(l, v)),
        1 => any::<usize>().prop_map(Op::DeleteLine),
        1 => any::<usize>().prop_map(Op::DuplicateLine),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Op::SwapLines(a, b)),
        2 => (any::<usize>(), 0..SNIPPETS.len()).prop_map(|(l, s)| Op::InsertSnippet(l, s)),
    ]
}

fn overlay_op() -> impl Strategy<Value = Op> {
    prop_oneof![
        2 => byte_op(),
        4 => (any::<usize>(), any::<usize>(), 0..OVERLAY_VALUES.len()).prop_map(|(l, w, v)| Op::ReplaceWord(l, w, v)),
        1 => any::<usize>().prop_map(Op::DeleteLine),
        1 => any::<usize>().prop_map(Op::DuplicateLine),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Op::SwapLines(a, b)),
        2 => (any::<usize>(), 0..OVERLAY_SNIPPETS.len()).prop_map(|(l, s)| Op::InsertStatement(l, s)),
    ]
}

fn replay_op() -> impl Strategy<Value = Op> {
    prop_oneof![
        4 => byte_op(),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Op::SwapRecords(a, b)),
        1 => any::<usize>().prop_map(Op::DeleteRecord),
        1 => any::<usize>().prop_map(Op::DuplicateRecord),
        2 => (0..HEADER_FIELDS.len(), 0..HEADER_VALUES.len()).prop_map(|(f, v)| Op::HeaderField(f, v)),
    ]
}

/// Mutants of one of `seeds` seed files for `target`: one to three edits
/// (more and almost every scenario is refused before it is built).
pub fn strategy(target: Target, seeds: usize) -> BoxedStrategy<Mutant> {
    let ops = match target {
        Target::Scenario => proptest::collection::vec(scenario_op(), 1..=3).boxed(),
        Target::Replay => proptest::collection::vec(replay_op(), 1..=4).boxed(),
        Target::Overlay => proptest::collection::vec(overlay_op(), 1..=3).boxed(),
        Target::Output => proptest::collection::vec(byte_op(), 1..=2).boxed(),
    };
    (0..seeds, ops, any::<bool>())
        .prop_map(|(seed, ops, fix_checksums)| Mutant {
            seed,
            ops,
            fix_checksums,
        })
        .boxed()
}

/// The seeds, ready to be mutated.
pub struct Plans {
    target: Target,
    seeds: Vec<Vec<u8>>,
}

pub fn plans(target: Target, seeds: &[(String, Vec<u8>)]) -> Plans {
    Plans {
        target,
        seeds: seeds.iter().map(|(_, b)| b.clone()).collect(),
    }
}

/// The mutant's bytes.
pub fn apply(plans: &Plans, m: &Mutant) -> Vec<u8> {
    let mut b = plans.seeds[m.seed % plans.seeds.len()].clone();
    for op in &m.ops {
        edit(&mut b, op, plans);
    }
    if plans.target == Target::Replay && m.fix_checksums {
        fix_checksums(&mut b);
    }
    b
}

fn edit(b: &mut Vec<u8>, op: &Op, plans: &Plans) {
    let len = b.len().max(1);
    match op {
        Op::FlipBit(a, bit) => {
            if !b.is_empty() {
                b[a % len] ^= 1 << bit;
            }
        }
        Op::SetByte(a, v) => {
            if !b.is_empty() {
                b[a % len] = *v;
            }
        }
        Op::Insert(a, v) => {
            let at = (a % len).min(b.len());
            b.splice(at..at, v.iter().copied());
        }
        Op::Delete(a, n) => {
            let at = a % len;
            let end = (at + n).min(b.len());
            if at < end {
                b.drain(at..end);
            }
        }
        Op::Duplicate(a, n) => {
            let at = a % len;
            let end = (at + n).min(b.len());
            if at < end {
                let piece = b[at..end].to_vec();
                b.splice(end..end, piece);
            }
        }
        Op::Truncate(a) => b.truncate(a % len),
        Op::Splice(s, a, n, at) => {
            let other = &plans.seeds[s % plans.seeds.len()];
            if !other.is_empty() {
                let from = a % other.len();
                let piece = other[from..(from + n).min(other.len())].to_vec();
                let at = (at % len).min(b.len());
                b.splice(at..at, piece);
            }
        }
        Op::ReplaceValue(l, v) => {
            let lines = line_ranges(b);
            // The l-th line of the form `key = value`.
            let kv: Vec<&(usize, usize)> = lines
                .iter()
                .filter(|(s, e)| b[*s..*e].contains(&b'=') && !b[*s..*e].starts_with(b"#"))
                .collect();
            if let Some(&&(s, e)) = kv.get(l % kv.len().max(1)) {
                let eq = s + b[s..e].iter().position(|&c| c == b'=').unwrap_or(0);
                b.splice(eq + 1..e, format!(" {}", VALUES[*v]).into_bytes());
            }
        }
        Op::DeleteLine(l) => {
            let lines = line_ranges(b);
            if let Some(&(s, e)) = lines.get(l % lines.len().max(1)) {
                let e = (e + 1).min(b.len());
                b.drain(s..e);
            }
        }
        Op::DuplicateLine(l) => {
            let lines = line_ranges(b);
            if let Some(&(s, e)) = lines.get(l % lines.len().max(1)) {
                let mut piece = b[s..e].to_vec();
                piece.push(b'\n');
                b.splice(s..s, piece);
            }
        }
        Op::SwapLines(x, y) => {
            let lines = line_ranges(b);
            if lines.len() >= 2 {
                let (i, j) = (x % lines.len(), y % lines.len());
                let (i, j) = (i.min(j), i.max(j));
                if i != j {
                    let (a, c) = (lines[i], lines[j]);
                    let mut out = b[..a.0].to_vec();
                    out.extend_from_slice(&b[c.0..c.1]);
                    out.extend_from_slice(&b[a.1..c.0]);
                    out.extend_from_slice(&b[a.0..a.1]);
                    out.extend_from_slice(&b[c.1..]);
                    *b = out;
                }
            }
        }
        Op::InsertSnippet(l, s) => {
            let lines = line_ranges(b);
            let at = match lines.get(l % (lines.len() + 1)) {
                Some(&(start, _)) => start,
                None => b.len(),
            };
            let mut piece = SNIPPETS[*s].as_bytes().to_vec();
            if at == b.len() && !b.ends_with(b"\n") {
                piece.insert(0, b'\n');
            }
            b.splice(at..at, piece);
        }
        Op::ReplaceWord(l, wi, v) => {
            let lines = line_ranges(b);
            if let Some(&(s, e)) = lines.get(l % lines.len().max(1)) {
                let words: Vec<(usize, usize)> = word_ranges(&b[s..e]);
                if let Some(&(ws, we)) = words.get(wi % words.len().max(1)) {
                    b.splice(s + ws..s + we, OVERLAY_VALUES[*v].bytes());
                }
            }
        }
        Op::InsertStatement(l, st) => {
            let lines = line_ranges(b);
            let at = match lines.get(l % (lines.len() + 1)) {
                Some(&(start, _)) => start,
                None => b.len(),
            };
            let mut piece = OVERLAY_SNIPPETS[*st].as_bytes().to_vec();
            if at == b.len() && !b.ends_with(b"\n") {
                piece.insert(0, b'\n');
            }
            b.splice(at..at, piece);
        }
        Op::SwapRecords(x, y) => {
            let (_, recs) = records(b);
            if recs.len() >= 2 {
                let (i, j) = (x % recs.len(), y % recs.len());
                let (i, j) = (i.min(j), i.max(j));
                if i != j {
                    let (a, c) = (recs[i].clone(), recs[j].clone());
                    let mut out = b[..a.start].to_vec();
                    out.extend_from_slice(&b[c.clone()]);
                    out.extend_from_slice(&b[a.end..c.start]);
                    out.extend_from_slice(&b[a.clone()]);
                    out.extend_from_slice(&b[c.end..]);
                    *b = out;
                }
            }
        }
        Op::DeleteRecord(x) => {
            let (_, recs) = records(b);
            if !recs.is_empty() {
                let r = recs[x % recs.len()].clone();
                b.drain(r);
            }
        }
        Op::DuplicateRecord(x) => {
            let (_, recs) = records(b);
            if !recs.is_empty() {
                let r = recs[x % recs.len()].clone();
                let piece = b[r.clone()].to_vec();
                b.splice(r.end..r.end, piece);
            }
        }
        Op::HeaderField(f, v) => {
            if b.len() < 16 {
                return;
            }
            let hlen = u32::from_le_bytes([b[12], b[13], b[14], b[15]]) as usize;
            let Some(json) = b.get(16..16 + hlen) else { return };
            let Ok(mut h) = serde_json::from_slice::<serde_json::Value>(json) else {
                return;
            };
            let (Some(obj), Ok(val)) = (h.as_object_mut(), serde_json::from_str(HEADER_VALUES[*v])) else {
                return;
            };
            obj.insert(HEADER_FIELDS[*f].to_string(), val);
            let Ok(new) = serde_json::to_vec(&h) else { return };
            let mut out = b[..12].to_vec();
            out.extend_from_slice(&(new.len() as u32).to_le_bytes());
            out.extend_from_slice(&new);
            out.extend_from_slice(&b[16 + hlen..]);
            *b = out;
        }
    }
}

/// Byte ranges of the words (runs of non-blank bytes) of a line.
fn word_ranges(line: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, &c) in line.iter().enumerate() {
        match (c == b' ' || c == b'\t', start) {
            (false, None) => start = Some(i),
            (true, Some(s)) => {
                out.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, line.len()));
    }
    out
}

/// Byte ranges of the lines (without their newline).
fn line_ranges(b: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut s = 0;
    for (i, &c) in b.iter().enumerate() {
        if c == b'\n' {
            out.push((s, i));
            s = i + 1;
        }
    }
    if s < b.len() {
        out.push((s, b.len()));
    }
    out
}

/// The replay's version (0 when the preamble is not there).
fn version(b: &[u8]) -> u32 {
    b.get(8..12)
        .map_or(0, |v| u32::from_le_bytes([v[0], v[1], v[2], v[3]]))
}

/// Where the header ends and each record lies, as far as they can be
/// walked (a record: tag, varint length, body, and a checksum in version 2).
pub fn records(b: &[u8]) -> (usize, Vec<std::ops::Range<usize>>) {
    let mut out = Vec::new();
    if b.len() < 16 {
        return (b.len(), out);
    }
    let hlen = u32::from_le_bytes([b[12], b[13], b[14], b[15]]) as usize;
    let crc = if version(b) >= 2 { 4 } else { 0 };
    let start = 16usize.saturating_add(hlen).min(b.len());
    let mut at = start;
    while at < b.len() {
        let mut p = at + 1;
        let mut len = 0u64;
        let mut ok = false;
        for shift in (0..64).step_by(7) {
            let Some(&c) = b.get(p) else { break };
            p += 1;
            len |= ((c & 0x7f) as u64) << shift;
            if c & 0x80 == 0 {
                ok = true;
                break;
            }
        }
        let end = (p as u64).saturating_add(len).saturating_add(crc as u64);
        if !ok || end > b.len() as u64 {
            break;
        }
        out.push(at..end as usize);
        at = end as usize;
    }
    (start, out)
}

/// Rewrites the checksum of every walkable record (version 2).
pub fn fix_checksums(b: &mut [u8]) {
    if version(b) < 2 {
        return;
    }
    let (_, recs) = records(b);
    for r in recs {
        let crc = crc32fast::hash(&b[r.start..r.end - 4]);
        b[r.end - 4..r.end].copy_from_slice(&crc.to_le_bytes());
    }
}
