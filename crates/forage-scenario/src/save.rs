//! Writing a scenario file: a live session saved as a file that reproduces
//! it (`forage serve`'s "save"). The user's own text is kept as written --
//! comments, layout, field order -- with its seed set and every change made
//! while the mission ran added as an `[[events]]` entry at the simulated
//! time it was made.

use forage_core::geom::{Obstacle, Region, Vec2};
use forage_core::scenario::{Change, Placement, Scenario};

/// The largest seed a file can hold: a scenario file's seed is a TOML
/// integer, and TOML integers stop at `i64::MAX`.
pub const MAX_SEED: u64 = i64::MAX as u64;

/// Why `seed` cannot be saved in a scenario file, if it cannot.
pub fn check_seed(seed: u64) -> Result<(), String> {
    if seed > MAX_SEED {
        return Err(format!(
            "seed {seed} is too large to save in a scenario file; use a seed from 0 to {MAX_SEED}"
        ));
    }
    Ok(())
}

/// `text` (the scenario file `sc` was read from, named `origin` in
/// messages) with its seed set to `sc.seed` and `changes` -- (time,
/// change), in the order they were made -- as `[[events]]`, placed before
/// the file's own: an event at the same time as one of the file's fires in file order,
/// and a live change was made before the file's events due at that time
/// fired. Read back, it gives `sc` with those events (a test checks this).
pub fn session_toml(
    text: &str,
    origin: &str,
    sc: &Scenario,
    changes: &[(f64, Change)],
) -> Result<String, String> {
    let mut doc: toml_edit::DocumentMut = text
        .parse()
        .map_err(|e| format!("{origin}: cannot edit the scenario: {e}"))?;
    check_seed(sc.seed)?;
    doc["seed"] = toml_edit::value(sc.seed as i64); // at most MAX_SEED: checked
    let mut added = Vec::new();
    for (at, change) in changes {
        let action = event_toml(sc, change)?;
        let snippet: toml_edit::DocumentMut =
            format!("at = {}\n{action}\n", num(forage_core::time::round(*at, sc.dt)))
                .parse()
                .map_err(|e| format!("cannot write an event: {e}"))?;
        added.push(snippet.as_table().clone());
    }
    if !added.is_empty() {
        match doc.get_mut("events") {
            None => {
                let mut a = toml_edit::ArrayOfTables::new();
                for t in added {
                    a.push(t);
                }
                doc["events"] = toml_edit::Item::ArrayOfTables(a);
            }
            Some(toml_edit::Item::ArrayOfTables(a)) => {
                let old: Vec<toml_edit::Table> = a.iter().cloned().collect();
                a.clear();
                for mut t in added.into_iter().chain(old) {
                    t.set_position(None);
                    a.push(t);
                }
            }
            Some(item) => match item.as_array_mut() {
                Some(a) => {
                    for (i, t) in added.into_iter().enumerate() {
                        a.insert_formatted(i, toml_edit::Value::InlineTable(t.into_inline_table()));
                    }
                }
                None => return Err(format!("{origin}: `events` is not a list")),
            },
        }
    }
    let mut out = format!(
        "# Saved by `forage serve` from {origin}: the live session's changes are the\n# [[events]] at the end, at the simulated times they were made.\n"
    );
    out += &doc.to_string();
    Ok(out)
}

/// The action of an `[[events]]` entry that makes `change` (the fields
/// after `at`), as TOML.
fn event_toml(sc: &Scenario, change: &Change) -> Result<String, String> {
    let point = |p: Vec2| format!("[{}, {}]", num(p.x), num(p.y));
    Ok(match change {
        Change::AddPucks(g) => {
            let kind = sc
                .kinds
                .get(g.kind.index())
                .ok_or_else(|| format!("cannot write an event: there is no kind {}", g.kind))?;
            let placement = match &g.placement {
                Placement::At(ps) => format!(
                    "positions = [{}]",
                    ps.iter().map(|&p| point(p)).collect::<Vec<_>>().join(", ")
                ),
                Placement::Random { count, region } => {
                    let region = match *region {
                        Region::Rect { rect } => format!("{{ min = {}, max = {} }}", point(rect.min), point(rect.max)),
                        Region::Disc { centre, radius } => {
                            format!("{{ centre = {}, radius = {} }}", point(centre), num(radius))
                        }
                    };
                    format!("count = {count}, region = {region}")
                }
                Placement::Drawn { .. } => {
                    return Err(
                        "cannot write an event: pucks already drawn from a region have no form in a scenario file"
                            .to_string(),
                    )
                }
            };
            format!(
                "add_pucks = {{ kind = \"{}\", shape = \"{}\", size = {}, radius = {}, {placement} }}",
                kind.name,
                g.shape.name(),
                num(g.size),
                num(g.radius),
            )
        }
        Change::AddObstacle(Obstacle::Circle { centre, radius }) => format!(
            "add_obstacle = {{ circle = {{ centre = {}, radius = {} }} }}",
            point(*centre),
            num(*radius)
        ),
        Change::AddObstacle(Obstacle::Rect { rect }) => format!(
            "add_obstacle = {{ rect = {{ min = {}, max = {} }} }}",
            point(rect.min),
            point(rect.max)
        ),
        Change::AddRobots { count, near } => {
            format!("add_robots = {{ count = {count}, near = {} }}", point(*near))
        }
        Change::FailRobot { robot } => format!("fail_robot = {robot}"),
        Change::SetKindFractions { fractions, redraw } => {
            let mut shares = Vec::new();
            for (k, f) in fractions.iter().enumerate() {
                let kind = sc
                    .kinds
                    .get(k)
                    .ok_or_else(|| format!("cannot write an event: there is no kind {k}"))?;
                shares.push(format!("{} = {}", kind.name, num(*f)));
            }
            format!(
                "kind_fractions = {{ {} }}\nredraw_free = {redraw}",
                shares.join(", ")
            )
        }
    })
}

/// A number as TOML: always with a decimal point, shortest round-trip digits.
fn num(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}
