//! The time series as a table (`forage run --series`, a sweep's
//! `series.csv`): one row per sample, one column per measure, per-kind and
//! per-state counts spread into their own columns so that
//! `pandas.read_csv(...).plot(x="t_s")` works as it is.

use super::table::{float, Columns, Table};
use forage_core::series::Series;
use forage_core::Scenario;

/// The columns for these kinds and FSA states: `t_s`, `delivered`,
/// `delivered_KIND`..., `free_KIND`..., `carrying`, `engaged_KIND`...
/// (robots engaged in each kind), `in_STATE`...,
/// `failed_robots`, `interference_s`.
pub fn columns(kinds: &[String], states: &[String]) -> Vec<String> {
    let mut c = vec!["t_s".to_string(), "delivered".into()];
    c.extend(kinds.iter().map(|k| format!("delivered_{k}")));
    c.extend(kinds.iter().map(|k| format!("free_{k}")));
    c.push("carrying".into());
    c.extend(kinds.iter().map(|k| format!("engaged_{k}")));
    c.extend(states.iter().map(|s| format!("in_{s}")));
    c.push("failed_robots".into());
    c.push("interference_s".into());
    c
}

/// The kind and FSA state names a scenario's series is indexed by.
pub fn names(sc: &Scenario) -> (Vec<String>, Vec<String>) {
    (
        sc.kinds.iter().map(|k| k.name.clone()).collect(),
        sc.robots.fsa.states.iter().map(|s| s.name.clone()).collect(),
    )
}

/// Adds the names in `more` missing from `into`, in their order.
pub fn union(into: &mut Vec<String>, more: &[String]) {
    for m in more {
        if !into.contains(m) {
            into.push(m.clone());
        }
    }
}

/// The rows of `s` under [`columns`]`(kinds, states)`. `kinds` and
/// `states` may be supersets of the series' own (a sweep over scenarios
/// with different kinds or machines): a kind or state the run does not
/// have counts 0, which is what it is.
pub fn rows(s: &Series, kinds: &[String], states: &[String]) -> Vec<Vec<String>> {
    let pick = |names: &[String], own: &[String], v: &[usize]| -> Vec<String> {
        names
            .iter()
            .map(|n| own.iter().position(|o| o == n).map_or(0, |i| v[i]).to_string())
            .collect()
    };
    s.samples
        .iter()
        .map(|x| {
            let mut r = vec![float(x.t_s), x.delivered.to_string()];
            r.extend(pick(kinds, &s.kinds, &x.delivered_by_kind));
            r.extend(pick(kinds, &s.kinds, &x.free_by_kind));
            r.push(x.carrying.to_string());
            r.extend(pick(kinds, &s.kinds, &x.engaged_by_kind));
            r.extend(pick(states, &s.states, &x.robots_in_state));
            r.push(x.failed_robots.to_string());
            r.push(float(x.interference_s));
            r
        })
        .collect()
}

/// One run's series as typed columns, to write as CSV or Parquet.
pub fn table(s: &Series) -> Columns {
    Columns::from_table(&Table {
        header: columns(&s.kinds, &s.states),
        rows: rows(s, &s.kinds, &s.states),
        ..Table::default()
    })
}
