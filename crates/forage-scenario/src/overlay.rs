//! MissionLab overlay files (`.ovl`, its Overlay Description Language): the
//! dissertation's environments were written this way. [`import`] turns one
//! into a forage scenario (TOML text), line by line:
//!
//! - `MISSION-AREA W H` -> `[arena] width, height`
//! - `PP StartPlace X Y` -> `arena.start`
//! - `Object X Y DIAMETER Movable COLOUR` -> a puck of kind COLOUR at (X, Y)
//! - `Object X Y DIAMETER Container COLOUR` -> a home for COLOUR at (X, Y)
//! - `Obstacle X Y RADIUS` -> a circle obstacle
//! - `WALL X1 Y1 X2 Y2` -> a thin rectangle obstacle (horizontal or vertical)
//!
//! Blank lines and `//` or `#` comments are skipped; any other line is an
//! error naming its file and line. Keywords are case-insensitive.

/// What the overlay does not say: the team.
pub struct ImportOptions {
    pub name: String,
    pub robots: usize,
}

/// Wall thickness in metres (a WALL line is a segment).
pub const WALL_THICKNESS: f64 = 0.2;

/// `FILE:LINE: message` for each problem found.
pub fn import(text: &str, origin: &str, opts: &ImportOptions) -> Result<String, Vec<String>> {
    let mut errs = Vec::new();
    let mut area: Option<(f64, f64)> = None;
    let mut start: Option<(f64, f64)> = None;
    let mut kinds: Vec<String> = Vec::new();
    let mut pucks: Vec<(String, f64, f64, f64)> = Vec::new();
    let mut homes: Vec<(String, f64, f64, f64)> = Vec::new();
    let mut obstacles: Vec<String> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with("//") || line.starts_with('#') {
            continue;
        }
        let at = format!("{origin}:{}", i + 1);
        let words: Vec<&str> = line.split_whitespace().collect();
        let nums = |from: usize, n: usize, what: &str| -> Result<Vec<f64>, String> {
            let got: Vec<&str> = words.iter().skip(from).take(n).copied().collect();
            if got.len() < n {
                return Err(format!("{at}: `{}` needs {what}", words[0]));
            }
            got.iter()
                .map(|w| {
                    w.parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| format!("{at}: `{w}` is not a number ({what})"))
                })
                .collect()
        };
        let mut check = |r: Result<(), String>| {
            if let Err(e) = r {
                errs.push(e);
            }
        };
        match words[0].to_ascii_uppercase().as_str() {
            "MISSION-AREA" => check(nums(1, 2, "a width and a height in metres").and_then(|v| {
                if v[0] <= 0.0 || v[1] <= 0.0 {
                    return Err(format!("{at}: the mission area must have a positive size"));
                }
                area = Some((v[0], v[1]));
                Ok(())
            })),
            "PP" => check(match words.get(1) {
                Some(n) if n.eq_ignore_ascii_case("StartPlace") => nums(2, 2, "x and y").map(|v| {
                    start = Some((v[0], v[1]));
                }),
                _ => Err(format!(
                    "{at}: only the `PP StartPlace X Y` passage point is imported (the robots' start)"
                )),
            }),
            "OBJECT" => check(nums(1, 3, "x, y and a diameter, then Movable or Container and a colour").and_then(|v| {
                let role = words.get(4).map(|w| w.to_ascii_lowercase());
                let Some(colour) = words.get(5).map(|w| w.to_ascii_lowercase()) else {
                    return Err(format!("{at}: `Object` needs X Y DIAMETER Movable|Container COLOUR"));
                };
                if !colour.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') || colour == "all" {
                    return Err(format!("{at}: `{colour}` cannot name a kind (letters, digits, `-`, `_`)"));
                }
                if v[2] <= 0.0 {
                    return Err(format!("{at}: the diameter must be greater than 0"));
                }
                if !kinds.contains(&colour) {
                    kinds.push(colour.clone());
                }
                match role.as_deref() {
                    Some("movable") => pucks.push((colour, v[0], v[1], v[2] / 2.0)),
                    Some("container") => homes.push((colour, v[0], v[1], v[2] / 2.0)),
                    _ => {
                        return Err(format!(
                            "{at}: an Object is `Movable` (a puck) or `Container` (a home), got `{}`",
                            words.get(4).unwrap_or(&"")
                        ))
                    }
                }
                Ok(())
            })),
            "OBSTACLE" => check(nums(1, 3, "x, y and a radius").and_then(|v| {
                if v[2] <= 0.0 {
                    return Err(format!("{at}: the radius must be greater than 0"));
                }
                obstacles.push(format!(
                    "circle = {{ centre = [{}, {}], radius = {} }}",
                    num(v[0]),
                    num(v[1]),
                    num(v[2])
                ));
                Ok(())
            })),
            "WALL" => check(nums(1, 4, "the end points x1 y1 x2 y2").and_then(|v| {
                let h = WALL_THICKNESS / 2.0;
                let (x0, x1) = (v[0].min(v[2]), v[0].max(v[2]));
                let (y0, y1) = (v[1].min(v[3]), v[1].max(v[3]));
                if x0 != x1 && y0 != y1 {
                    return Err(format!(
                        "{at}: only horizontal or vertical walls can be imported (forage's obstacles are axis-aligned); split the wall or use Obstacle circles"
                    ));
                }
                obstacles.push(format!(
                    "rect = {{ min = [{}, {}], max = [{}, {}] }}",
                    num(x0 - if x0 == x1 { h } else { 0.0 }),
                    num(y0 - if y0 == y1 { h } else { 0.0 }),
                    num(x1 + if x0 == x1 { h } else { 0.0 }),
                    num(y1 + if y0 == y1 { h } else { 0.0 })
                ));
                Ok(())
            })),
            other => errs.push(format!(
                "{at}: unknown line `{}`; an overlay line starts with MISSION-AREA, PP, Object, Obstacle or WALL",
                if other.len() > 40 { &words[0][..words[0].len().min(40)] } else { words[0] }
            )),
        }
    }
    if area.is_none() {
        errs.push(format!(
            "{origin}: no `MISSION-AREA W H` line: the arena's size is needed"
        ));
    }
    if homes.is_empty() {
        errs.push(format!(
            "{origin}: no `Object ... Container COLOUR` line: a home is needed"
        ));
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    let (w, h) = area.unwrap_or_default();
    let mut s = format!(
        "# {}: imported by `forage import` from the MissionLab overlay {origin}.\n\nname = \"{}\"\ndescription = \"imported from {origin}\"\n\n[arena]\nwidth = {}\nheight = {}\n",
        opts.name,
        opts.name,
        num(w),
        num(h)
    );
    if let Some((x, y)) = start {
        s += &format!("start = [{}, {}]\n", num(x), num(y));
    }
    for k in &kinds {
        s += &format!("\n[[kinds]]\nname = \"{k}\"\n");
    }
    // A home accepts its container's colour; colours with no container
    // would have no home, so the first container takes them too.
    let homeless: Vec<&String> = kinds
        .iter()
        .filter(|k| !homes.iter().any(|h| &h.0 == *k))
        .collect();
    for (i, (k, x, y, r)) in homes.iter().enumerate() {
        let mut accepts = vec![format!("\"{k}\"")];
        if i == 0 {
            accepts.extend(homeless.iter().map(|k| format!("\"{k}\"")));
        }
        s += &format!(
            "\n[[homes]]\nname = \"home-{k}-{i}\"\nposition = [{}, {}]\nradius = {}\naccepts = [{}]\n",
            num(*x),
            num(*y),
            num(*r),
            accepts.join(", ")
        );
    }
    for o in &obstacles {
        s += &format!("\n[[obstacles]]\n{o}\n");
    }
    // One fixed-position group per colour and size.
    let mut groups: Vec<PuckGroupText> = Vec::new();
    for (k, x, y, r) in &pucks {
        match groups.iter_mut().find(|g| &g.0 == k && g.1 == *r) {
            Some(g) => g.2.push((*x, *y)),
            None => groups.push((k.clone(), *r, vec![(*x, *y)])),
        }
    }
    for (k, r, ps) in &groups {
        let at: Vec<String> = ps
            .iter()
            .map(|(x, y)| format!("[{}, {}]", num(*x), num(*y)))
            .collect();
        s += &format!(
            "\n[[pucks]]\nkind = \"{k}\"\nradius = {}\npositions = [{}]\n",
            num(*r),
            at.join(", ")
        );
    }
    s += &format!(
        "\n# The overlay does not describe the team (MissionLab's .cdl does).\n[robots]\ncount = {}\n",
        opts.robots
    );
    Ok(s)
}

/// (kind, radius, positions) of a fixed-position puck group.
type PuckGroupText = (String, f64, Vec<(f64, f64)>);

/// A number as TOML: always with a decimal point.
fn num(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}
