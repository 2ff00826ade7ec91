//! `[[kinds]]`: the kinds (colours) of puck, their names and colours.

use super::checker::Checker;
use crate::file::KindFile;
use forage_core::scenario::{defaults, HomeSpec, KindSpec};

/// The most kinds a scenario may define: every kind has its own counters
/// in each robot's perception, its own columns in the time series and the
/// tables, and its own colour; far more than any foraging study uses.
pub const MAX_KINDS: usize = 1000;

pub(super) fn check(c: &mut Checker, kinds_file: &[KindFile]) -> Vec<KindSpec> {
    if kinds_file.is_empty() {
        c.err(
            "kinds",
            "at least one [[kinds]] table is needed, e.g. [[kinds]] name = \"red\"",
        );
    }
    if kinds_file.len() > MAX_KINDS {
        c.err(
            format!("kinds[{MAX_KINDS}]"),
            format!(
                "{} kinds, above the limit of {}; only the first {MAX_KINDS} are checked",
                crate::limits::num(kinds_file.len() as f64),
                crate::limits::num(MAX_KINDS as f64)
            ),
        );
    }
    let kinds_file = &kinds_file[..kinds_file.len().min(MAX_KINDS)];
    let mut kinds = Vec::new();
    for (i, k) in kinds_file.iter().enumerate() {
        let p = format!("kinds[{i}]");
        let name = k.name.clone().unwrap_or_default();
        if k.name.is_none() {
            c.err(&p, "missing `name`, e.g. name = \"red\"");
        } else if name.is_empty() {
            c.err(format!("{p}.name"), "must not be empty");
        } else if !name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_')
        {
            c.err(
                format!("{p}.name"),
                format!("`{name}` may contain only letters, digits, `-` and `_`"),
            );
        } else if name == "all" {
            c.err(
                format!("{p}.name"),
                "`all` is reserved (accepts = \"all\"); choose another name",
            );
        } else if kinds_file[..i]
            .iter()
            .any(|o| o.name.as_deref() == Some(name.as_str()))
        {
            c.err(
                format!("{p}.name"),
                format!("kind `{name}` is defined twice; kind names must be unique"),
            );
        }
        let colour = match &k.colour {
            Some(col) => {
                let ok = col.len() == 7
                    && col.starts_with('#')
                    && col[1..].chars().all(|ch| ch.is_ascii_hexdigit());
                if !ok {
                    c.err(
                        format!("{p}.colour"),
                        format!("must be `#rrggbb` (six hex digits), got `{col}`"),
                    );
                }
                col.to_ascii_lowercase()
            }
            None => defaults::kind_colour(&name, i).to_string(),
        };
        kinds.push(KindSpec { name, colour });
    }
    kinds
}

/// Every kind is accepted by some home (checked once the homes are known).
pub(super) fn check_accepted(c: &mut Checker, kinds: &[KindSpec], homes: &[HomeSpec]) {
    if !homes.is_empty() {
        // One pass over the homes, not one per kind.
        let mut accepted = vec![false; kinds.len()];
        for h in homes {
            match &h.accepts {
                None => accepted.iter_mut().for_each(|a| *a = true),
                Some(ks) => ks.iter().for_each(|k| {
                    if let Some(a) = accepted.get_mut(k.index()) {
                        *a = true;
                    }
                }),
            }
            if accepted.iter().all(|a| *a) {
                break;
            }
        }
        for (k, kind) in kinds.iter().enumerate() {
            if !kind.name.is_empty() && !accepted[k] {
                c.err(
                    format!("kinds[{k}].name"),
                    format!(
                        "no home accepts kind `{}`; add it to some home's `accepts` or use accepts = \"all\"",
                        kind.name
                    ),
                );
            }
        }
    }
}
