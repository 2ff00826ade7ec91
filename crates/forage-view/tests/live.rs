//! `forage serve` answers only its own page: the token of the printed URL,
//! a `Host` naming the server and, for WebSockets, the page's own origin;
//! restart seeds a scenario file cannot hold are refused; viewers are capped.

mod common;
use common::*;
use forage_view::live::MAX_VIEWERS;
use std::time::Duration;

#[test]
fn requests_without_the_token_or_for_another_host_or_origin_are_refused() {
    let s = start(session("e1-homogeneous"), Duration::from_secs(30));
    let tok = s.end.token.clone();
    let here = s.end.addr.to_string();
    let port = s.end.addr.port();
    assert!(
        s.end.url().ends_with(&format!("/?token={tok}")),
        "{}",
        s.end.url()
    );
    assert!(tok.len() >= 32, "128 bits at least: {tok}");

    // With the token and this server's name: the page and the scenario.
    let (code, page) = http(&s, &format!("/?token={tok}"), &[]);
    assert_eq!(code, 200);
    assert!(page.contains("<canvas"), "the page");
    for host in [
        here.clone(),
        format!("localhost:{port}"),
        format!("LOCALHOST:{port}"),
    ] {
        let (code, toml) = http(&s, &format!("/scenario.toml?token={tok}"), &[("Host", &host)]);
        assert_eq!(code, 200, "Host {host}");
        assert!(toml.contains("seed = 1"), "{toml}");
    }

    // DNS rebinding: another name for this address.
    for host in [
        "evil",
        "evil.example:80",
        &format!("evil.example:{port}"),
        "127.0.0.1:1",
        "",
    ] {
        let (code, body) = http(&s, &format!("/scenario.toml?token={tok}"), &[("Host", host)]);
        assert_eq!(code, 403, "Host {host:?} answered {body}");
        assert!(body.contains("does not name this server"), "{body}");
    }

    // No token, a wrong one, one that only starts right.
    for q in [
        "",
        "?token=",
        "?token=0",
        &format!("?token={tok}0"),
        &format!("?x={tok}"),
        &format!("?token={}", &tok[1..]),
    ] {
        for path in ["/", "/scenario.toml", "/ws"] {
            let (code, body) = http(&s, &format!("{path}{q}"), &[]);
            assert_eq!(code, 403, "{path}{q} answered {body}");
            assert!(body.contains("token"), "{body}");
        }
    }

    // A WebSocket from another origin, with the token: refused before upgrade.
    for origin in [
        "http://evil.example",
        "null",
        &format!("http://evil.example:{port}"),
        &format!("https://{here}"),
    ] {
        let h = upgrade_headers(origin);
        let h: Vec<(&str, &str)> = h.iter().map(|(k, v)| (*k, v.as_str())).collect();
        let (code, body) = http(&s, &format!("/ws?token={tok}"), &h);
        assert_eq!(code, 403, "origin {origin}: {body}");
        assert!(body.contains("only this server's own page"), "{body}");
    }

    // The page's own origin is accepted and its commands work; a page
    // elsewhere never got this far.
    let mut ws = viewer(&s);
    send(&mut ws, r#"{"cmd":"resume"}"#);
    until_text(&mut ws, |v| v["type"] == "status" && v["paused"] == false);
    send(&mut ws, r#"{"cmd":"pause"}"#);
    until_text(&mut ws, |v| v["type"] == "status" && v["paused"] == true);
    let _ = ws.close(None);
}

#[test]
fn restart_seeds_a_scenario_file_cannot_hold_get_an_error_and_change_nothing() {
    let s = start(session("e1-homogeneous"), Duration::from_secs(30));
    let mut ws = viewer(&s);
    for bad in [
        "18446744073709551615",
        "9223372036854775808",
        "-1",
        "1e30",
        "2.5",
        "\"x\"",
        "null",
    ] {
        send(&mut ws, &format!(r#"{{"cmd":"restart","seed":{bad}}}"#));
        let e = until_text(&mut ws, |v| v["type"] == "error" || v["type"] == "ok");
        assert_eq!(e["type"], "error", "seed {bad}: {e}");
        let m = e["message"].as_str().unwrap();
        assert!(m.contains("seed") && m.contains("9223372036854775807"), "{m}");
    }
    let (code, toml) = http(&s, &format!("/scenario.toml?token={}", s.end.token), &[]);
    assert_eq!(code, 200);
    assert!(toml.contains("\nseed = 1\n"), "the seed is unchanged:\n{toml}");
    forage_scenario::parse_str(&toml, "session.toml").expect("the saved session validates");

    send(&mut ws, r#"{"cmd":"restart","seed":9223372036854775807}"#);
    let r = until_text(&mut ws, |v| v["type"] == "error" || v["type"] == "ok");
    assert_eq!(r["type"], "ok", "{r}");
    let (_, toml) = http(&s, &format!("/scenario.toml?token={}", s.end.token), &[]);
    let sc = forage_scenario::parse_str(&toml, "session.toml").expect("the saved session validates");
    assert_eq!(sc.seed, i64::MAX as u64);
    let _ = ws.close(None);
}

#[test]
fn viewers_beyond_the_cap_are_told_why_and_idle_ones_give_their_slot_back() {
    let timeout = Duration::from_secs(2);
    let s = start(session("e1-homogeneous"), timeout);
    let idle: Vec<_> = (0..MAX_VIEWERS).map(|_| idle_viewer(&s)).collect();
    let mut extra = viewer(&s);
    let reason = loop {
        match extra.read() {
            Ok(tungstenite::Message::Close(Some(f))) => break f,
            Ok(_) => continue,
            Err(e) => panic!("no close frame: {e}"),
        }
    };
    assert_eq!(u16::from(reason.code), 1013);
    assert!(
        reason.reason.contains(&format!("{MAX_VIEWERS} viewers")),
        "{}",
        reason.reason
    );
    // The idle clients never answer the pings: after the timeout their
    // slots are free again, and a viewer that reads is served.
    std::thread::sleep(timeout * 2);
    let mut ws = viewer(&s);
    send(&mut ws, r#"{"cmd":"resume"}"#);
    until_text(&mut ws, |v| v["type"] == "status" && v["paused"] == false);
    drop(idle);
}

#[test]
fn add_puck_takes_a_kind_by_index_or_name_and_names_the_valid_ones() {
    let s = start(session("e4-homogeneous"), Duration::from_secs(30));
    let mut ws = viewer(&s);
    let reply = |ws: &mut _, cmd: &str| {
        send(ws, cmd);
        until_text(ws, |v| v["type"] == "error" || v["type"] == "ok")
    };
    // E4 has three kinds: 0 to 2.
    let e = reply(&mut ws, r#"{"cmd":"add_puck","kind":3,"x":10.0,"y":10.0}"#);
    assert_eq!(e["type"], "error", "{e}");
    assert_eq!(e["message"], "there is no kind 3; kinds are 0 to 2");
    let e = reply(&mut ws, r#"{"cmd":"add_puck","kind":"mauve","x":10.0,"y":10.0}"#);
    assert_eq!(
        e["message"],
        "there is no kind `mauve`; kinds are red, green, blue"
    );
    let e = reply(&mut ws, r#"{"cmd":"add_puck","kind":[1],"x":10.0,"y":10.0}"#);
    assert_eq!(
        e["message"],
        "add_puck: kind is a kind index (0, 1, ...) or a kind's name"
    );
    let r = reply(&mut ws, r#"{"cmd":"add_puck","kind":"green","x":10.0,"y":10.0}"#);
    assert_eq!(r["type"], "ok", "{r}");
    assert!(
        r["message"]
            .as_str()
            .unwrap()
            .contains("added a green puck at (10.0, 10.0)"),
        "{r}"
    );
    let _ = ws.close(None);
}
