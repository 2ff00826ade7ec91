//! The fleet double on a real Zenoh router on 127.0.0.1, driven by a
//! second session as `forage drive` would drive it: commands go in on
//! rmw_zenoh's keys, odometry comes back with rmw_zenoh's attachment, and
//! the body moves as commanded.

use forage_robots::bus::{Bus, BusOptions, Inbound, Network};
use forage_robots::fleet::{self, FleetOptions};
use forage_robots::msg::{Message, Odometry, Twist};
use forage_robots::names::{robot_topics, Attachment};
use std::net::TcpListener;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn the_fleet_follows_commands_and_reports_odometry_over_zenoh() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let epoch = Instant::now();
    let mut router = Bus::open(
        &BusOptions {
            network: Network::Listen(vec![endpoint.clone()]),
            domain: 0,
            node: "forage_fleet".into(),
        },
        epoch,
    )
    .unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let fleet_stop = stop.clone();
    let fleet = std::thread::spawn(move || {
        let opts = FleetOptions {
            latency_s: 0.02,
            ..FleetOptions::default()
        };
        let r = fleet::run(
            &mut router,
            2,
            "robot_{id}",
            opts,
            &fleet_stop,
            &mut |_| {},
            &mut || {
                let _ = ready_tx.send(());
            },
        );
        router.close();
        r
    });
    ready_rx.recv_timeout(Duration::from_secs(30)).unwrap();

    let mut client = Bus::open(
        &BusOptions {
            network: Network::Connect(vec![endpoint]),
            domain: 0,
            node: "test_driver".into(),
        },
        epoch,
    )
    .unwrap();
    let (tx, rx) = std::sync::mpsc::channel::<Inbound>();
    let t1 = robot_topics("robot_{id}", 1).unwrap();
    client.subscribe::<Odometry>(&t1.odom, 1, tx).unwrap();
    let mut cmd = client.publisher::<Twist>(&t1.cmd_vel).unwrap();
    assert!(client.connected());

    // Drive robot 1 forward at 0.5 m/s, turning at 0.2 rad/s, for a while.
    let mut last: Option<(Odometry, Attachment)> = None;
    let mut sequences = Vec::new();
    let until = Instant::now() + Duration::from_secs(3);
    while Instant::now() < until {
        cmd.put(&Twist::drive(0.5, 0.2)).unwrap();
        std::thread::sleep(Duration::from_millis(50));
        while let Ok(m) = rx.try_recv() {
            let a = Attachment::decode(m.attachment.as_deref().expect("an attachment")).unwrap();
            assert_eq!(m.type_hash, Odometry::TYPE_HASH);
            sequences.push(a.sequence);
            last = Some((Odometry::decode(&m.payload).unwrap(), a));
        }
    }
    stop.store(true, Ordering::Relaxed);
    let summary = fleet.join().unwrap().unwrap();
    client.close();

    let (odom, att) = last.expect("odometry came");
    // Sequence numbers count from 1 and come in order, none skipped on
    // loopback once the subscription is up: the fleet may publish its first
    // samples before the client's subscription reaches it (seen under load),
    // so the first one seen may be later than 1.
    assert!(sequences[0] >= 1, "{sequences:?}");
    assert!(sequences.windows(2).all(|w| w[1] == w[0] + 1), "{sequences:?}");
    // About 20 Hz for about 3 s.
    assert!(
        (40..=70).contains(&sequences.len()),
        "{} samples",
        sequences.len()
    );
    // Moving on a circle of radius 2.5 m: after t seconds of motion it is at
    // (r sin wt, r (1 - cos wt)); t is a little under 3 s.
    let p = odom.pose.position;
    let yaw = odom.pose.orientation.yaw().unwrap();
    let t = yaw / 0.2;
    assert!((2.0..3.0).contains(&t), "yaw {yaw}");
    assert!((p.x - 2.5 * (0.2 * t).sin()).abs() < 1e-6, "{p:?} at t = {t}");
    assert!(
        (p.y - 2.5 * (1.0 - (0.2 * t).cos())).abs() < 1e-6,
        "{p:?} at t = {t}"
    );
    assert_eq!(odom.twist.twist, Twist::drive(0.5, 0.2));
    assert_eq!(odom.header.stamp.nanos(), att.source_timestamp_ns);
    assert_eq!(odom.header.frame_id, "odom");
    // Robot 0 had no commands; robot 1 took (nearly) all of them.
    assert_eq!(summary.commands_received[0], 0);
    assert!(summary.commands_received[1] >= 40, "{summary:?}");
}
