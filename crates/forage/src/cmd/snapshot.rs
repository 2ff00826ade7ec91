//! `forage snapshot`: the world at time T as SVG or PNG, or an animated GIF,
//! drawn with the viewer page's rules.

use crate::Failure;
use forage_view::draw;
use forage_view::replay;
use forage_view::snapshot::Frames;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A scenario file or built-in name, or a replay file (`--record`)
    scenario: String,
    /// Simulated time to draw, seconds (the end of the mission if later)
    #[arg(long, default_value_t = 0.0)]
    at: f64,
    /// Output: .svg or .png (or .gif with --gif)
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Write an animated GIF from t = 0 to --at (to the end when --at is 0)
    #[arg(long)]
    gif: bool,
    /// Image width in pixels
    #[arg(long, default_value_t = 800)]
    width: u32,
    /// Frames of the GIF (at most)
    #[arg(long, default_value_t = 80)]
    frames: usize,
    /// Override the scenario's seed
    #[arg(long)]
    seed: Option<u64>,
    /// Leave out the caption under the arena: the time, the deliveries
    /// ("t = 60.0 s · 18/54 delivered") and the scale bar
    #[arg(long)]
    no_caption: bool,
}

fn failed(m: String) -> Failure {
    Failure { message: m, code: 1 }
}

/// Frames from a replay file, or by running the scenario until `until`.
fn load(a: &Args, until: f64) -> Result<Frames, Failure> {
    let path = std::path::Path::new(&a.scenario);
    if path.is_file() {
        let bytes = std::fs::read(path)
            .map_err(|e| Failure::input(format!("{}: cannot read: {e}", path.display())))?;
        if bytes.starts_with(replay::MAGIC) {
            let r =
                replay::Replay::from_bytes(bytes, &a.scenario).map_err(|e| Failure::input(e.to_string()))?;
            return Ok(Frames::from_replay(&r));
        }
    }
    let mut sc = super::load(&a.scenario)?;
    if let Some(s) = a.seed {
        sc.seed = s;
    }
    let mut sim = super::build(&a.scenario, sc)?;
    Ok(Frames::run(&mut sim, until))
}

pub fn run(a: Args) -> Result<(), Failure> {
    if !(a.at >= 0.0 && a.at.is_finite()) {
        return Err(Failure::input("--at must be a time >= 0 in seconds"));
    }
    if !(64..=8192).contains(&a.width) {
        return Err(Failure::input("--width must be between 64 and 8192 pixels"));
    }
    let ext = a
        .out
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let bytes = if a.gif || ext == "gif" {
        if ext != "gif" {
            return Err(Failure::input(format!(
                "{}: --gif writes a .gif file",
                a.out.display()
            )));
        }
        let until = if a.at > 0.0 { a.at } else { f64::INFINITY };
        let src = load(&a, until)?;
        let last = src.index_at(until);
        let mut scenes = src.animation(last, a.frames.clamp(2, 1000));
        if a.no_caption {
            scenes.iter_mut().for_each(|s| s.caption = None);
        }
        draw::to_gif(&scenes, a.width.min(1600), 8).map_err(failed)?
    } else {
        let src = load(&a, a.at)?;
        let i = src.index_at(a.at);
        let mut scene = src.scene(i);
        if a.no_caption {
            scene.caption = None;
        }
        match ext.as_str() {
            "svg" => draw::to_svg(&scene, a.width, &src.title(i)).into_bytes(),
            "png" => draw::to_png(&scene, a.width).map_err(failed)?,
            _ => {
                return Err(Failure::input(format!(
                    "{}: the output must end in .svg, .png or .gif",
                    a.out.display()
                )))
            }
        }
    };
    crate::out::write_file(&a.out, &bytes)?;
    note!("wrote {} ({} bytes)", a.out.display(), bytes.len());
    Ok(())
}
