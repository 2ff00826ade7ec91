//! `[[kinds]]`: the kinds (colours) of puck, their names and colours.

use super::checker::Checker;
use crate::file::KindFile;
use forage_core::id::KindId;
use forage_core::scenario::{defaults, HomeSpec, KindSpec};

pub(super) fn check(c: &mut Checker, kinds_file: &[KindFile]) -> Vec<KindSpec> {
    if kinds_file.is_empty() {
        c.err(
            "kinds",
            "at least one [[kinds]] table is needed, e.g. [[kinds]] name = \"red\"",
        );
    }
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
        for (k, kind) in kinds.iter().enumerate() {
            if !kind.name.is_empty() && !homes.iter().any(|h| h.accepts(KindId::new(k))) {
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
