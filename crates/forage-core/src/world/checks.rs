//! The consistency check tests run after every step: robots and pucks
//! agree on who holds and targets what.

use super::puck::PuckState;
use super::World;

impl World {
    /// Every way robots and pucks can disagree, as messages; empty when consistent.
    /// Used by tests after every step.
    pub fn consistency_errors(&self) -> Vec<String> {
        let mut errs = Vec::new();
        for p in &self.pucks {
            match p.state {
                PuckState::Carried(r) if self.robots.get(r).and_then(|r| r.carrying) != Some(p.id) => {
                    errs.push(format!(
                        "puck {} is carried by robot {r}, which does not hold it",
                        p.id
                    ));
                }
                PuckState::Claimed(r) if self.robots.get(r).and_then(|r| r.target) != Some(p.id) => {
                    errs.push(format!(
                        "puck {} is claimed by robot {r}, which does not target it",
                        p.id
                    ));
                }
                PuckState::Delivered(h) if self.homes.get(h).is_none() => {
                    errs.push(format!("puck {} delivered to missing home {h}", p.id))
                }
                _ => {}
            }
        }
        for r in &self.robots {
            if let Some(c) = r.carrying {
                if self.pucks.get(c).map(|p| p.state) != Some(PuckState::Carried(r.id)) {
                    errs.push(format!(
                        "robot {} holds puck {c}, which is not carried by it",
                        r.id
                    ));
                }
            }
        }
        errs
    }
}
