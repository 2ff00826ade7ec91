//! The replay format: what is written reads back as the simulation's states,
//! and damaged files are refused with a message naming the file and the fault.

use forage_core::id::{HomeId, RobotId};
use forage_core::world::PuckState;
use forage_core::Simulation;
use forage_view::replay::{self, quantise, quantise_heading, RecordOptions, Recorder, Replay};

fn sim(name: &str) -> Simulation {
    let (sc, _) = forage_scenario::load(name).expect("built-in scenario");
    Simulation::new(sc).expect("builds")
}

/// Compares a decoded frame with the live world, within the quantisation.
fn assert_matches(f: &replay::FrameState, s: &Simulation, ctx: &str) {
    let w = s.world();
    assert_eq!(f.step, s.steps(), "{ctx}: step");
    assert_eq!(f.robots.len(), w.robots.len(), "{ctx}: robots");
    for (a, r) in f.robots.iter().zip(&w.robots) {
        assert_eq!(
            (a.x, a.y),
            (quantise(r.pos.x), quantise(r.pos.y)),
            "{ctx}: robot {} position",
            r.id
        );
        assert_eq!(
            a.heading,
            quantise_heading(r.heading()),
            "{ctx}: robot {} heading",
            r.id
        );
        assert_eq!(a.state as usize, r.state, "{ctx}: robot {} FSA state", r.id);
        assert_eq!(a.alive, r.alive, "{ctx}: robot {} alive", r.id);
        assert_eq!(a.target, r.target.map(|t| t.0), "{ctx}: robot {} target", r.id);
        assert_eq!(
            a.carrying,
            r.carrying.map(|t| t.0),
            "{ctx}: robot {} carrying",
            r.id
        );
        assert_eq!(
            a.speciality,
            r.speciality.map(|t| t.0),
            "{ctx}: robot {} speciality",
            r.id
        );
    }
    assert_eq!(f.pucks.len(), w.pucks.len(), "{ctx}: pucks");
    for (a, p) in f.pucks.iter().zip(&w.pucks) {
        assert_eq!(a.state, p.state, "{ctx}: puck {} state", p.id);
        assert_eq!(a.kind, p.kind.0, "{ctx}: puck {} kind", p.id);
        assert_eq!(a.shape, p.shape, "{ctx}: puck {} shape", p.id);
        assert_eq!(a.radius, p.radius as f32, "{ctx}: puck {} radius", p.id);
        if !matches!(p.state, PuckState::Carried(_)) {
            assert_eq!(
                (a.x, a.y),
                (quantise(p.pos.x), quantise(p.pos.y)),
                "{ctx}: puck {} position",
                p.id
            );
        }
    }
    assert_eq!(f.obstacles.len(), w.obstacles.len(), "{ctx}: obstacles");
}

/// Records `s` every `every` steps, keeping the world at each recorded step
/// beside it, and checks every frame read back.
fn round_trip(mut s: Simulation, every: u32) -> (Replay, usize) {
    let mut rec = Recorder::new(&s, RecordOptions { every });
    let mut expected = vec![replay::frame_of(&s)];
    let mut worlds = vec![(s.steps(), s.world().clone())];
    while s.ended().is_none() {
        s.step();
        if rec.observe(&s).is_some() {
            worlds.push((s.steps(), s.world().clone()));
            expected.push(replay::frame_of(&s));
        }
    }
    let bytes = rec.finish(&s);
    let r = Replay::from_bytes(bytes, "test.frg").expect("reads back");
    assert_eq!(r.frames.len(), worlds.len());
    assert_eq!(r.end.steps, s.steps());
    assert_eq!(r.end.end_reason, s.ended().unwrap().name());
    let report = s.report();
    assert_eq!(r.end.delivered, report.mission.delivered);
    let mut it = r.states();
    let mut n = 0;
    let mut delivered_events = 0;
    while let Some(f) = it.next_state() {
        let e = &expected[n];
        assert_eq!(f.step, worlds[n].0);
        assert_eq!(f.robots, e.robots, "frame {n}: robots");
        for (a, b) in f.pucks.iter().zip(&e.pucks) {
            assert_eq!(a.state, b.state, "frame {n}: puck state");
            if !matches!(a.state, PuckState::Carried(_)) {
                assert_eq!((a.x, a.y), (b.x, b.y), "frame {n}: puck position");
            }
        }
        assert_eq!(f.obstacles.len(), e.obstacles.len());
        delivered_events += f
            .events
            .iter()
            .filter(|e| matches!(e, replay::Event::Delivered { .. }))
            .count();
        n += 1;
    }
    assert_eq!(n, expected.len());
    assert_eq!(
        delivered_events, report.mission.delivered,
        "one delivery event per delivery"
    );
    (r, n)
}

#[test]
fn default_mission_round_trips_every_step() {
    let s = sim("e4-homogeneous");
    let (r, n) = round_trip(s, 1);
    assert!(n > 1000);
    assert_eq!(r.end.delivered, 54);
    assert!(r.frames.iter().filter(|f| f.key).count() >= n / replay::KEYFRAME_EVERY as usize);
}

#[test]
fn frames_match_the_simulation_as_it_runs() {
    // Compare against the live simulation at every recorded step (not just
    // against the recorder's own view of it), with decimation.
    let mut s = sim("example-events");
    let mut rec = Recorder::new(&s, RecordOptions { every: 7 });
    // Stop part-way (as an interrupted live session would).
    while s.ended().is_none() && s.steps() < 700 {
        s.step();
        rec.observe(&s);
    }
    let bytes = rec.finish(&s);
    let r = Replay::from_bytes(bytes, "events.frg").unwrap();
    // The last frame is the simulation's state now.
    let mut it = r.states();
    let mut last = None;
    while let Some(f) = it.next_state() {
        last = Some(f.clone());
    }
    assert_matches(&last.unwrap(), &s, "last frame");
    assert_eq!(r.end.end_reason, "interrupted");
    // Events of example-events show up: a robot joins, an obstacle appears, a robot fails, pucks arrive.
    let mut kinds = std::collections::BTreeSet::new();
    let mut it = r.states();
    while let Some(f) = it.next_state() {
        for e in &f.events {
            kinds.insert(format!("{e:?}").split([' ', '{']).next().unwrap().to_string());
        }
    }
    for k in ["RobotsAdded", "ObstacleAdded", "Failed", "PucksAdded"] {
        assert!(kinds.contains(k), "missing {k} in {kinds:?}");
    }
}

#[test]
fn every_recorded_frame_equals_the_world_then() {
    let mut s = sim("e3-heterogeneous");
    let mut rec = Recorder::new(&s, RecordOptions { every: 3 });
    let mut worlds = vec![s.world().clone()];
    let mut steps = vec![0];
    while s.ended().is_none() && s.steps() < 3000 {
        s.step();
        if rec.observe(&s).is_some() {
            worlds.push(s.world().clone());
            steps.push(s.steps());
        }
    }
    let bytes = rec.finish(&s);
    let r = Replay::from_bytes(bytes, "e3.frg").unwrap();
    let mut it = r.states();
    let mut i = 0;
    // Re-run a second simulation to each recorded step and compare with it.
    let mut again = sim("e3-heterogeneous");
    while let Some(f) = it.next_state() {
        while again.steps() < steps[i] {
            again.step();
        }
        assert_matches(f, &again, &format!("frame {i}"));
        i += 1;
    }
    assert_eq!(i, worlds.len());
}

fn recording() -> Vec<u8> {
    let mut s = sim("e1-homogeneous");
    replay::record_run(&mut s, RecordOptions { every: 5 })
}

fn error_of(bytes: Vec<u8>) -> String {
    match Replay::from_bytes(bytes, "mission.frg") {
        Ok(_) => panic!("a damaged replay was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn truncated_files_are_refused_clearly() {
    let full = recording();
    assert!(Replay::from_bytes(full.clone(), "ok.frg").is_ok());
    // Cut anywhere: in the preamble, the header, a frame, the end record.
    let header_len = 16 + u32::from_le_bytes(full[12..16].try_into().unwrap()) as usize;
    for cut in [
        0,
        5,
        12,
        20,
        header_len - 1,
        header_len + 3,
        full.len() / 2,
        full.len() - 3,
        full.len() - 1,
    ] {
        let e = error_of(full[..cut].to_vec());
        assert!(e.starts_with("mission.frg: "), "{e}");
        assert!(
            e.contains("truncated") || e.contains("not a forage replay"),
            "cut at {cut}: {e}"
        );
    }
    // Cut exactly after a frame: no end record.
    let e = error_of(full[..full.len() - 2].to_vec());
    assert!(e.contains("truncated"), "{e}");
    let mut s = sim("e1-homogeneous");
    let rec = Recorder::new(&s, RecordOptions::default());
    s.step();
    let e = error_of(rec.bytes().to_vec());
    assert!(e.contains("no end record") && e.contains("cut short"), "{e}");
}

#[test]
fn other_versions_and_other_files_are_refused_clearly() {
    let mut b = recording();
    b[8..12].copy_from_slice(&7u32.to_le_bytes());
    let e = error_of(b);
    assert!(
        e.contains("version 7") && e.contains(&format!("reads versions 1 to {}", replay::VERSION)),
        "{e}"
    );
    let e = error_of(b"name = \"not a replay\"\n".to_vec());
    assert!(e.contains("not a forage replay"), "{e}");
    let mut b = recording();
    let n = b.len();
    b[n - 10] = b'K';
    b.insert(n - 5, 0xff);
    let e = error_of(b);
    assert!(e.starts_with("mission.frg: "), "{e}");
}

#[test]
fn damaged_bytes_never_panic() {
    let full = recording();
    // Flip bytes all through the file: every result is Ok or a clear error.
    for i in (0..full.len()).step_by(97) {
        for v in [0u8, 0x7f, 0x80, 0xff] {
            let mut b = full.clone();
            b[i] = v;
            if let Err(e) = Replay::from_bytes(b, "x.frg") {
                assert!(e.to_string().starts_with("x.frg: "));
            }
        }
    }
}

#[test]
fn decimation_keeps_files_small() {
    let mut a = sim("e4-homogeneous");
    let every1 = replay::record_run(&mut a, RecordOptions { every: 1 });
    let mut b = sim("e4-homogeneous");
    let every10 = replay::record_run(&mut b, RecordOptions { every: 10 });
    let r = Replay::from_bytes(every10.clone(), "x").unwrap();
    assert_eq!(r.header.record_every, 10);
    assert!(
        every10.len() * 3 < every1.len(),
        "{} vs {}",
        every10.len(),
        every1.len()
    );
    // Small enough to embed in a page: about 35 bytes per frame for 6 robots.
    assert!(every1.len() < 400_000, "{}", every1.len());
}

/// The file cut into its preamble + header, its frame records and its end record.
fn records(bytes: &[u8]) -> (Vec<u8>, Vec<Vec<u8>>, Vec<u8>) {
    let r = Replay::from_bytes(bytes.to_vec(), "ok.frg").expect("reads");
    let head = bytes[..r.frames[0].offset].to_vec();
    let frames: Vec<Vec<u8>> = r
        .frames
        .iter()
        .map(|f| bytes[f.offset..f.offset + f.len].to_vec())
        .collect();
    let last = r.frames.last().unwrap();
    let end = bytes[last.offset + last.len..].to_vec();
    (head, frames, end)
}

fn joined(head: &[u8], frames: &[Vec<u8>], end: &[u8]) -> Vec<u8> {
    let mut out = head.to_vec();
    for f in frames {
        out.extend_from_slice(f);
    }
    out.extend_from_slice(end);
    out
}

#[test]
fn swapped_duplicated_and_deleted_frames_are_refused() {
    let full = recording();
    let (head, frames, end) = records(&full);
    assert!(frames.len() > 10);
    assert_eq!(joined(&head, &frames, &end), full);
    // Swap two delta frames: every record is intact, the order is not.
    let mut f = frames.clone();
    f.swap(3, 4);
    let e = error_of(joined(&head, &f, &end));
    assert!(
        e.contains("frame 3") && e.contains("numbered 4") && e.contains("reordered"),
        "{e}"
    );
    // Duplicate one.
    let mut f = frames.clone();
    f.insert(5, frames[5].clone());
    let e = error_of(joined(&head, &f, &end));
    assert!(e.contains("frame 6") && e.contains("numbered 5"), "{e}");
    // Delete one in the middle, and the last.
    let mut f = frames.clone();
    f.remove(7);
    let e = error_of(joined(&head, &f, &end));
    assert!(
        e.contains("frame 7") && e.contains("numbered 8") && e.contains("deleted"),
        "{e}"
    );
    let mut f = frames.clone();
    f.pop();
    let e = error_of(joined(&head, &f, &end));
    assert!(
        e.contains(&format!(
            "counts {} frames, the file holds {}",
            frames.len(),
            frames.len() - 1
        )),
        "{e}"
    );
}

#[test]
fn a_changed_byte_fails_its_records_checksum() {
    let full = recording();
    let r = Replay::from_bytes(full.clone(), "ok.frg").unwrap();
    for k in [0, 1, r.frames.len() / 2, r.frames.len() - 1] {
        let f = r.frames[k];
        // A byte of the frame's state: the robots' positions, say.
        let mut b = full.clone();
        b[f.state_at + f.state_len / 2] ^= 0x10;
        let e = error_of(b);
        assert!(
            e.contains(&format!("frame {k} (byte {})", f.offset)) && e.contains("fails its checksum"),
            "{e}"
        );
    }
    let mut b = full.clone();
    let n = b.len();
    b[n - 8] ^= 1;
    let e = error_of(b);
    assert!(e.contains("the end record fails its checksum"), "{e}");
}

/// The file with its header JSON edited by `edit`, its end record's
/// `header_crc` made to match (the damage a checksum cannot see: a header
/// written wrong, not changed after).
fn with_header(bytes: &[u8], edit: impl Fn(&mut serde_json::Value)) -> Vec<u8> {
    with_header_and_end(bytes, edit, |_| {})
}

/// The file with its header JSON and its end record edited, both resealed.
fn with_header_and_end(
    bytes: &[u8],
    edit: impl Fn(&mut serde_json::Value),
    edit_end: impl Fn(&mut replay::EndInfo),
) -> Vec<u8> {
    let r = Replay::from_bytes(bytes.to_vec(), "ok.frg").expect("reads");
    let last = r.frames.last().unwrap();
    let end_at = last.offset + last.len;
    let hlen = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let mut h: serde_json::Value = serde_json::from_slice(&bytes[16..16 + hlen]).unwrap();
    edit(&mut h);
    let json = serde_json::to_vec(&h).unwrap();
    let mut out = bytes[..12].to_vec();
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&json);
    let mut end = r.end.clone();
    end.header_crc = replay::header_crc(&out);
    edit_end(&mut end);
    out.extend_from_slice(&bytes[16 + hlen..end_at]);
    out.extend_from_slice(&replay::end_record(&end));
    out
}

#[test]
fn a_damaged_header_is_refused_by_its_checksum() {
    let full = recording();
    let r = Replay::from_bytes(full.clone(), "ok.frg").unwrap();
    // A digit of dt changed: the JSON still parses, the numbers still pass.
    let hlen = u32::from_le_bytes(full[12..16].try_into().unwrap()) as usize;
    let text = std::str::from_utf8(&full[16..16 + hlen]).unwrap();
    let at = 16 + text.find("\"seed\":").unwrap() + "\"seed\":".len();
    let mut b = full.clone();
    b[at] = if b[at] == b'1' { b'2' } else { b'1' };
    let e = error_of(b);
    assert!(e.contains("the header fails its checksum"), "{e}");
    // And a header_crc left out of a version 3 end record.
    let e = error_of(with_header_and_end(&full, |_| {}, |end| end.header_crc = None));
    assert!(e.contains("the header fails its checksum"), "{e}");
    assert_eq!(r.end.header_crc, replay::header_crc(&full));
}

#[test]
fn header_values_a_scenario_could_not_have_are_refused() {
    use serde_json::json;
    let full = recording();
    for (field, value, says) in [
        ("dt", json!(1e308), "dt (1e308) exceeds its max_time"),
        ("max_time", json!(-5.0), "max_time is -5.0, not a positive number"),
        ("max_time", json!(1e300), "max_time / dt is 1.000e301 steps"),
        (
            "sensor_range",
            json!(-1.0),
            "sensor_range is -1.0, not a positive number",
        ),
        ("format", json!("x"), "format is `x`, not `forage-replay`"),
        ("states", json!([]), "names 0 FSA states and"),
        (
            "arena",
            json!([0.0, 0.0, 1e12, 10.0]),
            "larger than any scenario's",
        ),
    ] {
        let e = error_of(with_header(&full, |h| h[field] = value.clone()));
        assert!(
            e.starts_with("mission.frg: ") && e.contains(says) && e.contains("damaged"),
            "{field}: {e}"
        );
    }
    // States named, but fewer than the robots are in.
    let e = error_of(with_header(&full, |h| {
        h["states"] = json!(["Start"]);
        h["behaviours"] = json!(["Start"]);
    }));
    assert!(e.contains("but the header names 1 state"), "{e}");
    // A smaller max_time than the frames run to.
    let e = error_of(with_header(&full, |h| h["max_time"] = json!(1.0)));
    assert!(e.contains("past max_time (1 s"), "{e}");
}

#[test]
fn an_end_record_that_contradicts_the_frames_is_refused() {
    let full = recording();
    let r = Replay::from_bytes(full.clone(), "ok.frg").unwrap();
    assert!(r.end.delivered > 0);
    let e = error_of(with_header_and_end(&full, |_| {}, |end| end.pucks = 0));
    assert!(
        e.contains(&format!("counts {} delivered of 0 pucks", r.end.delivered)),
        "{e}"
    );
    let e = error_of(with_header_and_end(&full, |_| {}, |end| end.pucks += 1));
    assert!(e.contains("pucks, its last frame (the same step"), "{e}");
    let e = error_of(with_header_and_end(&full, |_| {}, |end| end.delivered -= 1));
    assert!(e.contains("delivered, its last frame"), "{e}");
    let e = error_of(with_header_and_end(
        &full,
        |_| {},
        |end| end.end_reason = "all_d%livered".into(),
    ));
    assert!(e.contains("end_reason is `all_d%livered`, not one of"), "{e}");
    let e = error_of(with_header_and_end(&full, |_| {}, |end| end.time = f64::MAX));
    assert!(
        e.contains("is not its") && e.contains("1.7976931348623157e308 s"),
        "{e}"
    );
    let dt = r.header.dt;
    let e = error_of(with_header_and_end(
        &full,
        |_| {},
        |end| {
            end.steps -= 1;
            end.time = end.steps as f64 * dt;
        },
    ));
    assert!(e.contains("before the last frame's step"), "{e}");
}

#[test]
fn zero_intervals_in_the_header_are_refused() {
    let full = recording();
    assert!(Replay::from_bytes(with_header(&full, |_| {}), "ok.frg").is_ok());
    for (field, value, says) in [
        ("dt", serde_json::json!(0.0), "dt is 0.0"),
        ("dt", serde_json::json!(-0.1), "dt is -0.1"),
        ("record_every", serde_json::json!(0), "record_every is 0"),
        ("keyframe_every", serde_json::json!(0), "keyframe_every is 0"),
        ("quantum", serde_json::json!(0.0), "quantum is 0.0"),
    ] {
        let e = error_of(with_header(&full, |h| h[field] = value.clone()));
        assert!(
            e.starts_with("mission.frg: ") && e.contains(says) && e.contains("damaged"),
            "{field}: {e}"
        );
    }
    // A keyframe interval that does not match the frames.
    let e = error_of(with_header(&full, |h| h["keyframe_every"] = serde_json::json!(3)));
    assert!(
        e.contains("frame 3 ") && e.contains("keyframe_every = 3 says it is"),
        "{e}"
    );
}

#[test]
fn version_1_recordings_still_read() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/e4-homogeneous.frg");
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 1);
    let r = Replay::read(&path).expect("a version 1 file reads");
    assert_eq!(r.header.version, 1);
    assert!(r.frames.len() > 10);
    let (mut states, mut n) = (r.states(), 0);
    while states.next_state().is_some() {
        n += 1;
    }
    assert_eq!(n, r.frames.len());
    // And what this crate writes now is version 3.
    assert_eq!(
        Replay::from_bytes(recording(), "new.frg").unwrap().header.version,
        3
    );
}

#[test]
fn version_2_recordings_still_read() {
    // Written by forage's version 2 writer (`forage run e1-homogeneous
    // --record-every 25 --record FILE`, before version 3).
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/e1-homogeneous-v2.frg");
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 2);
    let r = Replay::read(&path).expect("a version 2 file reads");
    assert_eq!(r.header.version, 2);
    assert_eq!(r.end.header_crc, None);
    assert_eq!(r.end.frames, Some(r.frames.len() as u32));
    let (mut states, mut n) = (r.states(), 0);
    while states.next_state().is_some() {
        n += 1;
    }
    assert_eq!(n, r.frames.len());
    // Its records are still checked: a changed byte of a frame is found.
    let f = r.frames[1];
    let mut b = bytes.clone();
    b[f.state_at] ^= 0x10;
    assert!(error_of(b).contains("frame 1 (byte"));
}

#[test]
fn a_delivery_names_the_robot_that_carried_the_puck() {
    // Recorded every step: in the frame before a delivery the puck was
    // carried by the robot the delivery names, and the home is the one the
    // puck lies in after it.
    for name in ["e4-heterogeneous", "example-events"] {
        let mut s = sim(name);
        let bytes = replay::record_run(&mut s, RecordOptions { every: 1 });
        let r = Replay::from_bytes(bytes, "d.frg").unwrap();
        let mut it = r.states();
        let mut prev = it.next_state().unwrap().clone();
        let mut n = 0;
        while let Some(f) = it.next_state() {
            for e in &f.events {
                if let replay::Event::Delivered { puck, robot, home } = *e {
                    let robot = robot.expect("the recorder knows who delivered");
                    assert_eq!(
                        prev.pucks[puck as usize].state,
                        PuckState::Carried(RobotId(robot)),
                        "{name} step {}: puck {puck}",
                        f.step
                    );
                    assert_eq!(f.pucks[puck as usize].state, PuckState::Delivered(HomeId(home)));
                    n += 1;
                }
            }
            prev = f.clone();
        }
        let report = s.report();
        assert_eq!(n, report.mission.delivered, "{name}");
    }
}
