//! `forage view`: check a replay file, summarise it, or turn it into a
//! self-contained HTML page.

use crate::Failure;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A replay written by `forage run SCENARIO --record FILE`
    replay: PathBuf,
    /// Write a self-contained HTML replay (opens in any browser, no server)
    #[arg(long, value_name = "FILE")]
    html: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let r = forage_view::replay::Replay::read(&a.replay).map_err(|e| Failure::input(e.to_string()))?;
    let h = &r.header;
    let e = &r.end;
    // Files first: a reader that closes stdout early must not stop them.
    let mut wrote = None;
    if let Some(path) = &a.html {
        let title = format!("{} (seed {})", h.scenario, h.seed);
        let page = forage_view::html::replay_page(r.bytes(), &title);
        forage_view::write_atomic(path, page.as_bytes()).map_err(Failure::runtime)?;
        wrote = Some((path, page.len()));
    }
    outln!(
        "{}: {} (seed {}), {} frames every {} step(s), {} bytes",
        a.replay.display(),
        h.scenario,
        h.seed,
        r.frames.len(),
        h.record_every,
        r.bytes().len()
    )?;
    outln!(
        "ended at t = {:.1} s ({}): {} robots, {}/{} pucks delivered",
        e.time,
        e.end_reason.replace('_', " "),
        e.robots,
        e.delivered,
        e.pucks
    )?;
    if let Some((path, bytes)) = wrote {
        outln!("wrote {} ({bytes} bytes)", path.display())?;
    }
    Ok(())
}
