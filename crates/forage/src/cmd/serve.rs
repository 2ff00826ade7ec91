//! `forage serve`: the viewer page on 127.0.0.1 (behind a per-run token) with the mission running
//! live; add pucks and obstacles, fail robots, restart with another seed,
//! save the session as a scenario.

use crate::Failure;

#[derive(clap::Args)]
pub struct Args {
    /// A scenario file, or the name of a built-in (see `forage list`)
    #[arg(default_value = forage_scenario::DEFAULT_SCENARIO)]
    scenario: String,
    /// Port to listen on (0 picks a free one)
    #[arg(long, default_value_t = 8080)]
    port: u16,
    /// Address to listen on. The default, 127.0.0.1, is reachable from this
    /// machine only; another address lets other machines drive the mission
    /// (with the printed URL's token, over unencrypted HTTP)
    #[arg(long, value_name = "ADDRESS", default_value = "127.0.0.1")]
    host: std::net::IpAddr,
    /// Override the scenario's seed
    #[arg(long)]
    seed: Option<u64>,
    /// Simulated seconds per second at the start
    #[arg(long, default_value_t = 5.0)]
    speed: f64,
    /// Start paused
    #[arg(long)]
    paused: bool,
    /// Stream a frame every K steps
    #[arg(long, value_name = "K", default_value_t = 1)]
    record_every: u32,
}

pub fn run(a: Args) -> Result<(), Failure> {
    let (mut sc, text) = forage_scenario::load(&a.scenario).map_err(|d| Failure::input(d.to_string()))?;
    if let Some(s) = a.seed {
        forage_view::session::check_seed(s).map_err(|e| Failure::input(format!("--seed: {e}")))?;
        sc.seed = s;
    }
    if !forage_view::live::speed_allowed(a.speed) {
        return Err(Failure::input(format!(
            "--speed needs a value in (0, {}] simulated seconds per second (the page's limits), got {}",
            forage_view::live::MAX_SPEED,
            forage_scenario::limits::num(a.speed)
        )));
    }
    if a.record_every == 0 {
        return Err(Failure::input("--record-every must be at least 1"));
    }
    let session = forage_view::session::Session::new(
        sc,
        text,
        &a.scenario,
        forage_view::replay::RecordOptions {
            every: a.record_every,
        },
    )
    .map_err(Failure::input)?;
    let opts = forage_view::live::ServeOptions {
        host: a.host,
        port: a.port,
        speed: a.speed,
        paused: a.paused,
        ..Default::default()
    };
    if !a.host.is_loopback() {
        // Shown even with -q: it is about who can drive the mission.
        crate::out::err_line(&format!(
            "warning: listening on {}: anyone who can reach this address and has the URL's token can drive the mission; the connection is not encrypted",
            a.host
        ));
    }
    forage_view::live::serve(session, opts, |end| {
        // The URL is the product (scripts read it); a closed stdout must
        // not stop the server.
        let _ = crate::out::print(&format!("forage serve: {} (Ctrl-C to stop)\n", end.url()));
    })
    .map_err(|m| Failure { message: m, code: 1 })
}
