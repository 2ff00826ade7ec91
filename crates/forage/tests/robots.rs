//! `forage fleet` as a user meets it. Needs the `robots` feature
//! (`cargo test -p forage --features robots --test robots`).

use std::io::{BufRead, BufReader};
use std::net::TcpListener;
use std::process::{Child, Command, Stdio};

/// A child process killed when dropped, so a failing test leaves none behind.
struct Kid(Option<Child>);

impl Drop for Kid {
    fn drop(&mut self) {
        if let Some(c) = self.0.as_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn forage(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_forage"))
        .args(args)
        .output()
        .unwrap()
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn the_fleet_says_when_it_is_ready_and_stops_on_sigterm() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let child = Command::new(env!("CARGO_BIN_EXE_forage"))
        .args([
            "fleet",
            "e1-homogeneous",
            "--listen",
            &endpoint,
            "--latency",
            "100",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut kid = Kid(Some(child));
    let c = kid.0.as_mut().unwrap();
    let mut line = String::new();
    BufReader::new(c.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    assert_eq!(
        line,
        format!("forage fleet: 2 robots on {endpoint} (Ctrl-C to stop)\n")
    );
    let _ = Command::new("kill").arg("-TERM").arg(c.id().to_string()).status();
    let out = kid.0.take().unwrap().wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("forage fleet: stopped; commands taken per robot: [0, 0]"),
        "{err}"
    );
}

#[test]
fn bad_fleet_options_are_refused_with_what_would_be_valid() {
    for (args, want) in [
        (
            vec!["--kill", "9@3"],
            "--kill: there is no robot 9 (the fleet has robots 0 to 1)",
        ),
        (vec!["--kill", "1:3"], "--kill 1:3: write ID@SECONDS"),
        (vec!["--loss", "1.5"], "--loss must be at least 0 and below 1"),
        (
            vec!["--listen", "udp/127.0.0.1:7447"],
            "forage speaks Zenoh over TCP only",
        ),
        (vec!["--namespace", "9_{id}"], "starts with a digit"),
    ] {
        let mut a = vec!["fleet", "e1-homogeneous"];
        a.extend(args.iter());
        let o = forage(&a);
        assert_eq!(o.status.code(), Some(2), "{a:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(want), "{a:?}: {err}");
    }
}

#[test]
fn a_port_in_use_is_a_run_time_error_naming_it() {
    let held = TcpListener::bind("127.0.0.1:0").unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", held.local_addr().unwrap().port());
    let o = forage(&["fleet", "e1-homogeneous", "--listen", &endpoint]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&format!("cannot listen on {endpoint}")), "{err}");
}
