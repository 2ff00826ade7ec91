//! Trajectories out of a replay: one point per robot per recorded frame,
//! in metres, radians and state names, for `forage view FILE --csv`.

use crate::replay::Replay;

/// One robot at one recorded frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub t_s: f64,
    pub robot: u32,
    /// Position in metres (to the replay's quantum, 1 cm).
    pub x_m: f64,
    pub y_m: f64,
    /// Heading in radians, 0 ..< 2 pi from +x (to 1/256 of a turn).
    pub heading_rad: f64,
    /// Its FSA state's name.
    pub state: String,
    /// The puck it carries.
    pub carrying: Option<u32>,
    /// False once it has failed.
    pub alive: bool,
}

/// Every robot at every frame, frames in time order, robots in id order.
/// A frame naming a state the header does not list is an error.
pub fn points(r: &Replay) -> Result<Vec<Point>, String> {
    let h = &r.header;
    let turn = std::f64::consts::TAU / f64::from(h.heading_steps.max(1));
    let mut out = Vec::new();
    let mut frames = r.states();
    let mut i = 0;
    while let Some(f) = frames.next_state() {
        let t = f.step as f64 * h.dt;
        for (id, rb) in f.robots.iter().enumerate() {
            let state = h.states.get(rb.state as usize).ok_or_else(|| {
                format!(
                    "{}: frame {i} (t = {t:.1} s): robot {id} is in state {} but the machine has {} states; the file is damaged",
                    r.file,
                    rb.state,
                    h.states.len()
                )
            })?;
            out.push(Point {
                t_s: t,
                robot: id as u32,
                x_m: rb.x as f64 * h.quantum,
                y_m: rb.y as f64 * h.quantum,
                heading_rad: f64::from(rb.heading) * turn,
                state: state.clone(),
                carrying: rb.carrying,
                alive: rb.alive,
            });
        }
        i += 1;
    }
    Ok(out)
}
