//! Validation's output is bounded: at most `MAX_PER_FIELD` problems of one
//! field and `MAX_SHOWN` in all are listed, the rest summed up per field as
//! "and N more like this"; numbers and echoed values are printed short; the
//! kinds are limited. (The big cases' speed is measured in release as a
//! command: docs/scenario-format.md, "Size limits".)

use forage_scenario::validate::{MAX_PER_FIELD, MAX_SHOWN};
use forage_scenario::{parse_str, parse_with_overrides};

const WORLD: &str = "max_time = 100.0\n[arena]\nwidth = 40.0\nheight = 40.0\n[robots]\ncount = 2\n[[kinds]]\nname = \"red\"\n[[pucks]]\nkind = \"red\"\ncount = 3\n";

fn homes_at_one_spot(n: usize) -> String {
    let mut text = WORLD.to_string();
    for _ in 0..n {
        text.push_str("[[homes]]\nposition = [20.0, 20.0]\n");
    }
    text
}

#[test]
fn overlapping_homes_list_the_first_hundred_and_count_the_rest() {
    let n = 120;
    let d = parse_str(&homes_at_one_spot(n), "homes.toml").unwrap_err().0;
    let pairs = n * (n - 1) / 2;
    let (shown, summary): (Vec<_>, Vec<_>) = d.iter().partition(|d| !d.message.starts_with("and "));
    assert_eq!(shown.len(), MAX_PER_FIELD.min(MAX_SHOWN));
    assert!(
        shown.iter().all(|d| d.message.contains("overlaps home")),
        "{shown:?}"
    );
    assert_eq!(summary.len(), 1, "{summary:?}");
    let more = pairs - shown.len();
    assert_eq!(
        summary[0].message,
        format!(
            "and {} more like this (homes[].position); only the first {MAX_PER_FIELD} of a field and {MAX_SHOWN} in all are listed",
            fmt_count(more)
        )
    );
    // Placed at the first home left out, with its line.
    assert_eq!(
        summary[0].field,
        format!("homes[{}].position", first_left_out(shown.len()))
    );
    assert!(summary[0].line > 1);
}

/// The home whose overlap is the (k+1)-th found: home i overlaps the i
/// homes before it, found in order of i.
fn first_left_out(k: usize) -> usize {
    let mut found = 0;
    for i in 1.. {
        found += i;
        if found > k {
            return i;
        }
    }
    unreachable!()
}

fn fmt_count(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, ch) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(ch);
    }
    out
}

#[test]
fn the_total_is_capped_across_fields() {
    // 80 bad event times and 80 homes outside the arena: two fields, 160
    // problems, 100 listed.
    let mut text = WORLD.to_string();
    text.push_str("[[homes]]\nposition = [5.0, 5.0]\n");
    for _ in 0..80 {
        text.push_str("[[homes]]\nposition = [500.0, 5.0]\n");
    }
    for _ in 0..80 {
        text.push_str("[[events]]\nat = -1.0\nadd_robots = { count = 1 }\n");
    }
    let d = parse_str(&text, "many.toml").unwrap_err().0;
    let summaries: Vec<_> = d.iter().filter(|d| d.message.starts_with("and ")).collect();
    assert_eq!(d.len() - summaries.len(), MAX_SHOWN, "{d:?}");
    let left_out: usize = summaries
        .iter()
        .map(|d| {
            d.message["and ".len()..]
                .split(' ')
                .next()
                .unwrap()
                .parse::<usize>()
                .unwrap()
        })
        .sum();
    assert_eq!(MAX_SHOWN + left_out, 160, "{summaries:?}");
}

#[test]
fn huge_and_tiny_numbers_are_printed_short() {
    let text = format!("{WORLD}[[homes]]\nposition = [1e308, 5e-324]\nradius = 1e300\n");
    let d = parse_str(&text, "far.toml").unwrap_err().to_string();
    assert!(d.contains("1e300") && d.contains("1e308"), "{d}");
    let longest_digits = d
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(longest_digits < 20, "a number printed in full: {d}");
}

#[test]
fn a_value_of_a_hundred_thousand_digits_is_not_echoed_whole() {
    let digits = "7".repeat(100_000);
    let sets = [("robots.count".to_string(), toml::Value::String(digits))];
    let d = parse_with_overrides(
        &format!("{WORLD}[[homes]]\nposition = [5.0, 5.0]\n"),
        "w.toml",
        &sets,
    )
    .unwrap_err()
    .to_string();
    assert!(d.len() < 400, "{} bytes: {}", d.len(), &d[..200]);
    // The word clipped is the quoted value and its comma.
    assert!(d.contains("...777777\", (100,003 characters)"), "{d}");
}

#[test]
fn kinds_are_limited() {
    let mut text = "[robots]\ncount = 1\n[[homes]]\nposition = [5.0, 5.0]\n".to_string();
    for k in 0..1001 {
        text.push_str(&format!("[[kinds]]\nname = \"k{k}\"\n"));
    }
    let d = parse_str(&text, "kinds.toml").unwrap_err().to_string();
    assert!(
        d.contains("kinds[1000]: 1,001 kinds, above the limit of 1,000"),
        "{}",
        &d[..d.len().min(2000)]
    );
}

#[test]
fn too_many_robots_around_one_point_are_refused_before_placing_them() {
    let one = format!(
        "{}[[homes]]\nposition = [5.0, 5.0]\n",
        WORLD.replace("count = 2", "count = 10001")
    );
    let d = parse_str(&one, "team.toml").unwrap_err().to_string();
    assert!(
        d.contains(
            "robots.count: 10,001 robots start around one point (arena.start), above the limit of 10,000"
        ) && d.contains("--allow-large"),
        "{d}"
    );
    // The same team over two tiles starts around two points: accepted.
    let tiled = format!("{WORLD}[[homes]]\nposition = [5.0, 5.0]\n[scale]\ntiles = [2, 1]\nrobots = 10001\n");
    let sc = parse_str(&tiled, "tiled.toml").unwrap();
    assert_eq!(sc.robots.count, 10001);
    // And one event adding them all at once is refused too.
    let event = format!(
        "{}[[homes]]\nposition = [5.0, 5.0]\n[[events]]\nat = 1.0\nadd_robots = {{ count = 20000 }}\n",
        WORLD
    );
    let d = parse_str(&event, "event.toml").unwrap_err().to_string();
    assert!(d.contains("20,000 robots join at one point"), "{d}");
}
