//! The imported world as scenario TOML, each table or position on its own
//! line with the overlay line it came from, so that a problem the validator
//! finds in the scenario can be reported at the overlay's line.

use super::world::{Shape, World};
use super::ImportOptions;

/// Where each piece of the scenario came from: (scenario line, overlay
/// line, what it is in the overlay, e.g. "`WALL` (obstacles[3])").
pub type Origins = Vec<(usize, usize, String)>;

/// The scenario text of `w`, with its header comment (`header`, one
/// comment line each) and the origins of its lines.
pub fn scenario(w: &World, source: &str, opts: &ImportOptions, header: &[String]) -> (String, Origins) {
    let mut out = Out::default();
    out.line(&format!(
        "# {}: imported by `forage import` from the MissionLab overlay {}.",
        opts.name, source
    ));
    out.line(&format!(
        "# Walls are {} m thick rectangles (a slanted wall a staircase of them).",
        num(super::walls::THICKNESS)
    ));
    for h in header {
        out.line(&format!("# {h}"));
    }
    out.line("");
    out.line(&format!("name = {}", quote(&opts.name)));
    let mut description = format!("imported from the MissionLab overlay {source}");
    if let Some(s) = &w.scenario {
        description = format!("{s}; {description}");
    }
    if let Some(s) = &w.site {
        description = format!("{description}; site: {s}");
    }
    out.line(&format!("description = {}", quote(&description)));
    out.line("");
    out.line("[arena]");
    out.from(w.area_line, "`MISSION-AREA`");
    out.line(&format!("width = {}", num(w.width)));
    out.line(&format!("height = {}", num(w.height)));
    if let Some((x, y, line)) = w.start {
        out.from(line, "the start (`PP`)");
        out.line(&format!("start = [{}, {}]", num(x), num(y)));
    }
    for k in &w.kinds {
        out.line("");
        out.line("[[kinds]]");
        out.line(&format!("name = {}", quote(&k.name)));
        if let Some(c) = k.colour {
            out.line(&format!("colour = \"{c}\""));
        }
    }
    // A container takes its own colour; colours with no container of their
    // own go to the first one (a made-up home takes every kind).
    let homeless: Vec<usize> = (0..w.kinds.len())
        .filter(|k| !w.homes.iter().any(|h| h.kind == *k))
        .collect();
    for (i, h) in w.homes.iter().enumerate() {
        out.line("");
        out.from(
            h.line,
            &if w.made_up_home {
                format!("the home made at the start (homes[{i}])")
            } else {
                format!("`{}` (homes[{i}])", h.from)
            },
        );
        out.line("[[homes]]");
        out.line(&format!("name = \"home-{}-{i}\"", w.kinds[h.kind].name));
        out.line(&format!("position = [{}, {}]", num(h.x), num(h.y)));
        out.line(&format!("radius = {}", num(h.r)));
        if w.made_up_home {
            out.line("accepts = \"all\"");
        } else {
            let mut accepts = vec![quote(&w.kinds[h.kind].name)];
            if i == 0 {
                accepts.extend(homeless.iter().map(|k| quote(&w.kinds[*k].name)));
            }
            out.line(&format!("accepts = [{}]", accepts.join(", ")));
        }
    }
    for (i, o) in w.obstacles.iter().enumerate() {
        out.line("");
        out.from(o.line, &format!("`{}` (obstacles[{i}])", o.from));
        out.line("[[obstacles]]");
        out.line(&match o.shape {
            Shape::Circle { x, y, r } => format!(
                "circle = {{ centre = [{}, {}], radius = {} }}",
                num(x),
                num(y),
                num(r)
            ),
            Shape::Rect { x0, y0, x1, y1 } => format!(
                "rect = {{ min = [{}, {}], max = [{}, {}] }}",
                num(x0),
                num(y0),
                num(x1),
                num(y1)
            ),
        });
    }
    // One fixed-position group per kind and radius, in the overlay's order.
    let mut groups: Vec<(usize, f64, Vec<usize>)> = Vec::new();
    for (i, p) in w.pucks.iter().enumerate() {
        match groups.iter_mut().find(|g| g.0 == p.kind && g.1 == p.r) {
            Some(g) => g.2.push(i),
            None => groups.push((p.kind, p.r, vec![i])),
        }
    }
    for (gi, (k, r, members)) in groups.iter().enumerate() {
        out.line("");
        out.line("[[pucks]]");
        out.line(&format!("kind = {}", quote(&w.kinds[*k].name)));
        out.line(&format!("radius = {}", num(*r)));
        out.line("positions = [");
        for (j, &i) in members.iter().enumerate() {
            let p = &w.pucks[i];
            out.from(p.line, &format!("`{}` (pucks[{gi}].positions[{j}])", p.from));
            out.line(&format!("  [{}, {}],", num(p.x), num(p.y)));
        }
        out.line("]");
    }
    if groups.is_empty() {
        out.line("");
        out.line("# The overlay has no movable object: no pucks.");
        out.line("[[pucks]]");
        out.line(&format!("kind = {}", quote(&w.kinds[0].name)));
        out.line("positions = []");
    }
    out.line("");
    out.line("# The overlay does not describe the team (MissionLab's .cdl does).");
    out.line("[robots]");
    out.line(&format!("count = {}", opts.robots));
    if let Some(r) = opts.robot_radius {
        out.line(&format!("radius = {}", num(r)));
    }
    (out.text, out.origins)
}

#[derive(Default)]
struct Out {
    text: String,
    lines: usize,
    origins: Origins,
    /// A comment for the next line: where it came from.
    note: Option<String>,
}

impl Out {
    fn line(&mut self, s: &str) {
        self.text.push_str(s);
        if let Some(n) = self.note.take() {
            self.text.push_str("  # ");
            self.text.push_str(&n);
        }
        self.text.push('\n');
        self.lines += 1;
    }

    /// The next line comes from overlay line `line` (0: from nowhere); it
    /// says so in a comment.
    fn from(&mut self, line: usize, what: &str) {
        if line > 0 {
            self.origins.push((self.lines + 1, line, what.to_string()));
            let short = what.split(" (").next().unwrap_or(what).replace('`', "");
            self.note = Some(format!("{short}, line {line}"));
        }
    }
}

/// A TOML string.
fn quote(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// A number as TOML, with a decimal point, to the nanometre: MissionLab
/// reads its numbers as 32-bit floats (about seven digits), so the last
/// digits of a sum such as ORIGIN 0.1 plus 35.9 are noise either way.
pub fn num(v: f64) -> String {
    let v = if v.abs() < 1e9 { (v * 1e9).round() / 1e9 } else { v };
    let v = if v == 0.0 { 0.0 } else { v };
    let s = format!("{v:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_have_a_point_and_no_float_noise() {
        assert_eq!(num(3.0), "3.0");
        assert_eq!(num(0.1 + 35.9), "36.0");
        assert_eq!(num(0.1 + 3.5), "3.6");
        assert_eq!(num(-0.0), "0.0");
        assert_eq!(num(-2.25), "-2.25");
        assert_eq!(num(1.0e12), "1000000000000.0");
    }
}
