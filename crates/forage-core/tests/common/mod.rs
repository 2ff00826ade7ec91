//! Small scenarios built in code, so core tests do not depend on the TOML layer.
#![allow(dead_code)]

use forage_core::fsa;
use forage_core::geom::{Rect, Vec2};
use forage_core::scenario::*;

pub const COLOURS: [(&str, &str); 3] = [
    ("red", "#d62728"),
    ("green", "#2ca02c"),
    ("blue", "#1f77b4"),
];

/// The dissertation's arena with `pucks[k]` random pucks of kind k, `robots`
/// robots, and one home per kind (or one shared home).
pub fn mission(
    robots: usize,
    pucks: &[usize],
    per_kind_homes: bool,
    team: TeamKind,
    seed: u64,
) -> Scenario {
    let kinds: Vec<KindSpec> = (0..pucks.len())
        .map(|k| KindSpec {
            name: COLOURS[k].0.into(),
            colour: COLOURS[k].1.into(),
        })
        .collect();
    let corners = [
        Vec2::new(2.5, 27.0),
        Vec2::new(28.5, 27.0),
        Vec2::new(28.5, 3.0),
    ];
    let homes = if per_kind_homes {
        (0..pucks.len())
            .map(|k| HomeSpec {
                name: format!("home-{}", kinds[k].name),
                position: corners[k],
                radius: 1.5,
                accepts: Some(vec![k]),
            })
            .collect()
    } else {
        vec![HomeSpec {
            name: "home".into(),
            position: Vec2::new(15.5, 2.5),
            radius: 1.5,
            accepts: None,
        }]
    };
    let region = Rect {
        min: Vec2::new(5.0, 5.0),
        max: Vec2::new(26.0, 25.0),
    };
    Scenario {
        name: "test".into(),
        description: String::new(),
        seed,
        dt: 0.1,
        max_time: 3000.0,
        arena: Arena {
            width: 31.0,
            height: 30.0,
            start: defaults::START,
        },
        physics: defaults::physics(),
        motion: defaults::motion(),
        kinds,
        homes,
        obstacles: vec![],
        pucks: pucks
            .iter()
            .enumerate()
            .map(|(k, &n)| PuckGroup {
                kind: k,
                shape: Shape::Circle,
                size: 1.0,
                radius: 0.3,
                placement: Placement::Random { count: n, region },
            })
            .collect(),
        robots: Team {
            count: robots,
            kind: team,
            body: defaults::body(),
            switch: Switch::WhenExhausted,
            fsa: fsa::builtin(if per_kind_homes {
                "table-4.5"
            } else {
                "table-4.4"
            })
            .unwrap(),
        },
        allocation: AllocationSpec {
            strategy: Strategy::MaxPriority,
            claims: Claims::Global,
        },
        events: vec![],
    }
}
