//! Scenes as an animated GIF, one legend for every frame.

use super::legend::Legend;
use super::raster::{render, rgba};
use super::scene::Scene;
use super::{scale_for, strips};

/// An animated GIF of scenes (all the same size, all with a caption or all
/// without), `delay_cs` hundredths of a second per frame, looping.
pub fn to_gif(scenes: &[Scene], width: u32, delay_cs: u16) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    let first = scenes.first().ok_or("no frames to animate")?;
    // One legend for every frame: all the specialities and states shown.
    let mut legend: Option<Legend> = None;
    for lg in scenes.iter().filter_map(|s| s.legend.as_ref()) {
        let all = legend.get_or_insert_with(|| Legend {
            bodies: Vec::new(),
            rings: Vec::new(),
        });
        for b in &lg.bodies {
            if !all.bodies.contains(b) {
                all.bodies.push(b.clone());
            }
        }
        for r in &lg.rings {
            if !all.rings.contains(r) {
                all.rings.push(r.clone());
            }
        }
    }
    let (_, _, arena_height) = scale_for(first, width);
    let (caption_h, legend_h) = strips(first, legend.as_ref(), width, arena_height, 8.0);
    let height = arena_height + (caption_h + legend_h).ceil() as u32;
    let (w16, h16) = (
        u16::try_from(width).map_err(|_| "the GIF is too wide")?,
        u16::try_from(height).map_err(|_| "the GIF is too tall")?,
    );
    {
        let mut enc = ::gif::Encoder::new(&mut out, w16, h16, &[]).map_err(|e| e.to_string())?;
        enc.set_repeat(::gif::Repeat::Infinite)
            .map_err(|e| e.to_string())?;
        for s in scenes {
            let pm = render(s, width, legend.as_ref())?;
            if (pm.width(), pm.height()) != (width, height) {
                return Err("the GIF's frames differ in size".into());
            }
            let mut px = rgba(&pm);
            let mut fr = ::gif::Frame::from_rgba_speed(w16, h16, &mut px, 20);
            fr.delay = delay_cs;
            enc.write_frame(&fr).map_err(|e| e.to_string())?;
        }
    }
    Ok(out)
}
