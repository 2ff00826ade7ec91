//! Idle viewers cost the server a bounded amount whatever the recording's
//! size: it keeps the recording once, as shared pieces, and each viewer only
//! its place in it and the message being sent (at most
//! `PIECE_BYTES`). Before, each viewer that never read held its own copy
//! of the whole recording, and about 160 of them aborted the server.
//!
//! The server runs in this process, so its memory is this process's
//! resident set (`VmRSS` in /proc/self/status, Linux only). This file holds
//! one test so that nothing else runs beside it.

mod common;
use common::*;
use forage_view::live::{MAX_VIEWERS, PIECE_BYTES};
use std::time::{Duration, Instant};

fn rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[test]
fn idle_viewers_that_never_read_cost_a_bounded_amount() {
    let Some(_) = rss_bytes() else {
        println!("skipped: no /proc/self/status here");
        return;
    };
    // A recording of at least 8 MB: a thousand robots recorded every step.
    let mut s = session("scale-1000");
    let t = Instant::now();
    while s.bytes().len() < 8 << 20 && s.sim().ended().is_none() {
        s.step();
    }
    let recording = s.bytes().len() as u64;
    println!(
        "recording {recording} B after {} steps ({:.1} s)",
        s.sim().steps(),
        t.elapsed().as_secs_f64()
    );
    assert!(recording >= 8 << 20);
    let server = start(s, Duration::from_secs(60));
    // One viewer that reads everything, so the server's own copy of the
    // recording exists before the baseline.
    let mut ws = viewer(&server);
    until_text(&mut ws, |v| v["type"] == "status");
    std::thread::sleep(Duration::from_millis(300));
    let before = rss_bytes().unwrap();

    // Every slot but the reader's taken by a client that never reads, and
    // as many again refused.
    let idle: Vec<_> = (0..MAX_VIEWERS - 1).map(|_| idle_viewer(&server)).collect();
    let refused: Vec<_> = (0..MAX_VIEWERS).map(|_| idle_viewer(&server)).collect();
    // Time for the server to push what the sockets take and then block.
    std::thread::sleep(Duration::from_secs(2));
    let after = rss_bytes().unwrap();
    let grew = after.saturating_sub(before);
    // The documented bound: about 1 MiB per viewer (one piece being sent,
    // the socket's buffers), plus a little for the connections.
    let bound = MAX_VIEWERS as u64 * (1 << 20) + (8 << 20);
    println!(
        "{} idle viewers + {} refused: resident set {before} -> {after} B (+{grew} B; bound {bound} B; one copy of the recording each would be +{} B)",
        idle.len(),
        refused.len(),
        idle.len() as u64 * recording
    );
    assert!(
        grew < bound,
        "idle viewers grew the server by {grew} B, more than {bound} B (piece size {PIECE_BYTES} B, recording {recording} B)"
    );
    // The reader is still served.
    send(&mut ws, r#"{"cmd":"resume"}"#);
    until_text(&mut ws, |v| v["type"] == "status" && v["paused"] == false);
    drop((idle, refused));
}
