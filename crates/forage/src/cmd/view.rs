//! `forage view`: check a replay file, summarise it, turn it into a
//! self-contained HTML page, or export its trajectories as a table.

use crate::Failure;
use forage_lab::engine::table::{Column, Columns};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A replay written by `forage run SCENARIO --record FILE`
    replay: PathBuf,
    /// Write a self-contained HTML replay (opens in any browser, no server);
    /// `-` writes it to stdout (the summary then goes to stderr)
    #[arg(long, value_name = "FILE")]
    html: Option<PathBuf>,
    /// Write the trajectories as CSV: t_s, robot, x_m, y_m, heading_rad,
    /// state, carrying, alive; one row per robot per recorded frame; `-`
    /// writes them to stdout (the summary then goes to stderr)
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Write the same trajectories as Parquet (a build with the `parquet` feature)
    #[arg(long, value_name = "FILE")]
    parquet: Option<PathBuf>,
}

/// The trajectories as typed columns.
fn trajectories(r: &forage_view::replay::Replay) -> Result<Columns, Failure> {
    let pts = forage_view::trajectory::points(r).map_err(Failure::input)?;
    let mut c = Columns::default();
    c.push("t_s", Column::Float(pts.iter().map(|p| p.t_s).collect()));
    c.push(
        "robot",
        Column::Int(pts.iter().map(|p| i64::from(p.robot)).collect()),
    );
    c.push("x_m", Column::Float(pts.iter().map(|p| p.x_m).collect()));
    c.push("y_m", Column::Float(pts.iter().map(|p| p.y_m).collect()));
    c.push(
        "heading_rad",
        Column::Float(pts.iter().map(|p| p.heading_rad).collect()),
    );
    c.push(
        "state",
        Column::Str(pts.iter().map(|p| p.state.clone()).collect()),
    );
    c.push(
        "carrying",
        Column::OptInt(pts.iter().map(|p| p.carrying.map(i64::from)).collect()),
    );
    c.push("alive", Column::Bool(pts.iter().map(|p| p.alive).collect()));
    Ok(c)
}

pub fn run(a: Args) -> Result<(), Failure> {
    crate::out::distinct(&[
        ("--html", a.html.as_deref(), true),
        ("--csv", a.csv.as_deref(), true),
        ("--parquet", a.parquet.as_deref(), false),
    ])?;
    super::sweep::check_parquet(a.parquet.is_some(), "--parquet")?;
    let r = forage_view::replay::Replay::read(&a.replay).map_err(|e| Failure::input(e.to_string()))?;
    let h = &r.header;
    let e = &r.end;
    let dash = |p: &Option<PathBuf>| p.as_deref().is_some_and(|p| p.as_os_str() == "-");
    // A product on stdout leaves the summary for stderr.
    let product_on_stdout = dash(&a.html) || dash(&a.csv);
    // Files first: a reader that closes stdout early must not stop them.
    let mut wrote = Vec::new();
    if let Some(path) = &a.html {
        let title = format!("{} (seed {})", h.scenario, h.seed);
        let page = forage_view::html::replay_page(r.bytes(), &title);
        crate::out::write_file_or_stdout(path, page.as_bytes())?;
        wrote.push((path, format!("{} bytes", page.len())));
    }
    if a.csv.is_some() || a.parquet.is_some() {
        let t = trajectories(&r)?;
        if let Some(path) = &a.csv {
            crate::out::write_file_or_stdout(path, t.to_csv().as_bytes())?;
            wrote.push((path, format!("{} rows", t.rows())));
        }
        if let Some(path) = &a.parquet {
            t.write_parquet(path)
                .map_err(|e| Failure::runtime(e.to_string()))?;
            wrote.push((path, format!("{} rows", t.rows())));
        }
    }
    let line = |text: String| -> Result<(), Failure> {
        if product_on_stdout {
            note!("{text}");
            Ok(())
        } else {
            outln!("{text}")
        }
    };
    line(format!(
        "{}: {} (seed {}), {} frames every {} step(s), {} bytes",
        a.replay.display(),
        h.scenario,
        h.seed,
        r.frames.len(),
        h.record_every,
        r.bytes().len()
    ))?;
    line(format!(
        "ended at t = {:.1} s ({}): {}, {}/{} pucks delivered",
        e.time,
        e.end_reason.replace('_', " "),
        crate::table::count(e.robots, "robot"),
        e.delivered,
        e.pucks
    ))?;
    for (path, what) in wrote {
        if path.as_os_str() != "-" {
            line(format!("wrote {} ({what})", path.display()))?;
        }
    }
    Ok(())
}
