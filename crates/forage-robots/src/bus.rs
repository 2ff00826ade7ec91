//! The Zenoh side: one session per process holding one ROS 2 node, its
//! publishers and subscriptions declared the way rmw_zenoh declares them
//! (topic key expressions, a liveliness token per entity, the attachment on
//! every sample). The only module that touches the `zenoh` crate.

use crate::link::Arrival;
use crate::msg::Message;
use crate::names::{self, Attachment, Node, Role};
use std::sync::mpsc::Sender;
use std::time::{Instant, SystemTime, UNIX_EPOCH};
use zenoh::Wait;

/// How the session meets the others.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Network {
    /// Connect to these endpoints (`tcp/HOST:PORT`): a Zenoh router such
    /// as `rmw_zenohd` or `forage fleet --listen` (as ROS 2 nodes on
    /// rmw_zenoh do: peer mode, router at `tcp/localhost:7447` by default).
    Connect(Vec<String>),
    /// Be the router other sessions connect to, listening on these endpoints.
    Listen(Vec<String>),
    /// Find peers on the local network by UDP multicast scouting (off in
    /// rmw_zenoh's default configuration: its nodes need a router).
    Scout,
}

/// Nanoseconds since the Unix epoch on this machine's wall clock.
pub fn unix_ns() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as i64)
}

/// Checks an endpoint before Zenoh sees it, so the message can say what a
/// good one looks like.
pub fn check_endpoint(e: &str) -> Result<(), String> {
    let Some(addr) = e.strip_prefix("tcp/") else {
        return Err(format!(
            "endpoint `{e}`: forage speaks Zenoh over TCP only; write tcp/HOST:PORT, e.g. tcp/127.0.0.1:7447"
        ));
    };
    let port = addr.rsplit_once(':').map(|(_, p)| p);
    if addr.is_empty() || port.is_none_or(|p| p.parse::<u16>().is_err()) {
        return Err(format!(
            "endpoint `{e}`: write tcp/HOST:PORT, e.g. tcp/127.0.0.1:7447"
        ));
    }
    Ok(())
}

/// One sample that arrived on a subscription, with when.
#[derive(Clone, Debug)]
pub struct Inbound {
    /// Which of the subscriber's topics (the `tag` it was declared with).
    pub tag: usize,
    pub payload: Vec<u8>,
    pub attachment: Option<Vec<u8>>,
    /// The last chunk of the key it came on: the sender's type hash.
    pub type_hash: String,
    pub arrival: Arrival,
}

/// A session holding one ROS 2 node.
pub struct Bus {
    session: zenoh::Session,
    node: Node,
    next_eid: u32,
    epoch: Instant,
    /// Kept alive as long as the bus: dropping a token tells the graph the
    /// entity is gone.
    tokens: Vec<zenoh::liveliness::LivelinessToken>,
    subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
}

/// Options of [`Bus::open`].
#[derive(Clone, Debug)]
pub struct BusOptions {
    pub network: Network,
    /// ROS 2 domain (`ROS_DOMAIN_ID`).
    pub domain: u32,
    /// The ROS 2 node's name (`forage_drive`, `forage_fleet`).
    pub node: String,
}

fn zerr(what: &str) -> impl Fn(zenoh::Error) -> String + '_ {
    move |e| format!("{what}: {e}")
}

impl Bus {
    /// Opens the session. With [`Network::Connect`], fails when no endpoint
    /// answers (naming them); with [`Network::Listen`], when the endpoint
    /// cannot be bound.
    pub fn open(opts: &BusOptions, epoch: Instant) -> Result<Bus, String> {
        let mut c = zenoh::Config::default();
        let set = |c: &mut zenoh::Config, k: &str, v: &str| {
            c.insert_json5(k, v)
                .map_err(|e| format!("Zenoh configuration {k} = {v}: {e}"))
        };
        let json_list = |v: &[String]| {
            format!(
                "[{}]",
                v.iter().map(|e| format!("\"{e}\"")).collect::<Vec<_>>().join(",")
            )
        };
        match &opts.network {
            Network::Connect(eps) => {
                for e in eps {
                    check_endpoint(e)?;
                }
                set(&mut c, "mode", "\"peer\"")?;
                set(&mut c, "connect/endpoints", &json_list(eps))?;
                // Fail at once if no router answers, rather than waiting silently.
                set(&mut c, "connect/timeout_ms", "{ peer: 3000 }")?;
                set(&mut c, "connect/exit_on_failure", "{ peer: true }")?;
                set(&mut c, "listen/endpoints", "[\"tcp/127.0.0.1:0\"]")?;
                set(&mut c, "scouting/multicast/enabled", "false")?;
            }
            Network::Listen(eps) => {
                for e in eps {
                    check_endpoint(e)?;
                }
                set(&mut c, "mode", "\"router\"")?;
                set(&mut c, "listen/endpoints", &json_list(eps))?;
                set(&mut c, "scouting/multicast/enabled", "false")?;
            }
            Network::Scout => {
                set(&mut c, "mode", "\"peer\"")?;
                set(&mut c, "scouting/multicast/enabled", "true")?;
            }
        }
        // As rmw_zenoh's default session and router configurations.
        set(&mut c, "scouting/gossip/enabled", "true")?;
        let session = zenoh::open(c).wait().map_err(|e| match &opts.network {
            Network::Connect(eps) => format!(
                "cannot connect to {}: {e} (is a Zenoh router -- `forage fleet --listen`, `ros2 run rmw_zenoh_cpp rmw_zenohd` -- running there?)",
                eps.join(", ")
            ),
            Network::Listen(eps) => format!("cannot listen on {}: {e}", eps.join(", ")),
            Network::Scout => format!("cannot open a Zenoh session: {e}"),
        })?;
        let node = Node {
            domain: opts.domain,
            zid: session.zid().to_string(),
            nid: 0,
            namespace: "/".into(),
            name: opts.node.clone(),
        };
        let token = session
            .liveliness()
            .declare_token(node.token())
            .wait()
            .map_err(zerr("cannot declare the node's liveliness token"))?;
        Ok(Bus {
            session,
            node,
            next_eid: 1,
            epoch,
            tokens: vec![token],
            subscribers: Vec::new(),
        })
    }

    pub fn node(&self) -> &Node {
        &self.node
    }

    /// Whether any other Zenoh node (router or peer) is connected.
    pub fn connected(&self) -> bool {
        let info = self.session.info();
        info.routers_zid().wait().next().is_some() || info.peers_zid().wait().next().is_some()
    }

    fn entity<M: Message>(&mut self, role: Role, topic: &str) -> Result<[u8; names::GID_SIZE], String> {
        let eid = self.next_eid;
        self.next_eid += 1;
        let token = self.node.entity_token::<M>(eid, role, topic);
        let t = self
            .session
            .liveliness()
            .declare_token(token.clone())
            .wait()
            .map_err(zerr("cannot declare a liveliness token"))?;
        self.tokens.push(t);
        Ok(names::gid(&token))
    }

    /// A publisher of `M` on topic `topic` (a fully qualified ROS name).
    pub fn publisher<M: Message>(&mut self, topic: &str) -> Result<Publisher<M>, String> {
        let gid = self.entity::<M>(Role::Publisher, topic)?;
        let key = names::topic_key::<M>(self.node.domain, topic);
        let p = self
            .session
            .declare_publisher(key.clone())
            // A command is small and late is useless: no batching.
            .express(true)
            .wait()
            .map_err(zerr("cannot declare a publisher"))?;
        Ok(Publisher {
            inner: p,
            gid,
            sequence: 0,
            key,
            _m: std::marker::PhantomData,
        })
    }

    /// Subscribes to topic `topic` of `M` (any type hash); each sample is
    /// sent to `tx` tagged `tag`, with its arrival times.
    pub fn subscribe<M: Message>(
        &mut self,
        topic: &str,
        tag: usize,
        tx: Sender<Inbound>,
    ) -> Result<(), String> {
        self.entity::<M>(Role::Subscription, topic)?;
        let key = names::topic_key_any_hash::<M>(self.node.domain, topic);
        let epoch = self.epoch;
        let s = self
            .session
            .declare_subscriber(key)
            .callback(move |sample| {
                let arrival = Arrival {
                    mono_s: epoch.elapsed().as_secs_f64(),
                    unix_ns: unix_ns(),
                };
                let type_hash = sample
                    .key_expr()
                    .as_str()
                    .rsplit('/')
                    .next()
                    .unwrap_or("")
                    .to_string();
                // The receiver is gone only while the process stops.
                let _ = tx.send(Inbound {
                    tag,
                    payload: sample.payload().to_bytes().into_owned(),
                    attachment: sample.attachment().map(|a| a.to_bytes().into_owned()),
                    type_hash,
                    arrival,
                });
            })
            .wait()
            .map_err(zerr("cannot declare a subscriber"))?;
        self.subscribers.push(s);
        Ok(())
    }

    /// Undeclares everything and closes the session (what dropping does,
    /// but waiting for it, so the graph sees the node leave).
    pub fn close(self) {
        let Bus {
            session,
            tokens,
            subscribers,
            ..
        } = self;
        for s in subscribers {
            let _ = s.undeclare().wait();
        }
        for t in tokens {
            let _ = t.undeclare().wait();
        }
        let _ = session.close().wait();
    }
}

/// A publisher of one message type on one topic.
pub struct Publisher<M> {
    inner: zenoh::pubsub::Publisher<'static>,
    gid: [u8; names::GID_SIZE],
    sequence: i64,
    key: String,
    _m: std::marker::PhantomData<M>,
}

impl<M: Message> Publisher<M> {
    /// Sends `msg` with rmw_zenoh's attachment (the next sequence number,
    /// from 1, and now as the source timestamp).
    pub fn put(&mut self, msg: &M) -> Result<(), String> {
        self.put_stamped(msg, unix_ns())
    }

    /// [`Publisher::put`] with the source timestamp given (the fleet
    /// double sends a measurement late, stamped when it was taken).
    pub fn put_stamped(&mut self, msg: &M, source_timestamp_ns: i64) -> Result<(), String> {
        self.sequence += 1;
        let att = Attachment {
            sequence: self.sequence,
            source_timestamp_ns,
            gid: self.gid,
        };
        self.inner
            .put(msg.encode())
            .attachment(att.encode().to_vec())
            .wait()
            .map_err(|e| format!("cannot publish on {}: {e}", self.key))
    }

    pub fn key(&self) -> &str {
        &self.key
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_are_checked_with_a_helpful_message() {
        assert!(check_endpoint("tcp/127.0.0.1:7447").is_ok());
        assert!(check_endpoint("tcp/[::1]:7447").is_ok());
        assert!(check_endpoint("tcp/robot.local:7447").is_ok());
        let e = check_endpoint("udp/127.0.0.1:7447").unwrap_err();
        assert!(e.contains("over TCP only"), "{e}");
        for bad in ["tcp/", "tcp/127.0.0.1", "tcp/host:99999", "tcp/host:x"] {
            let e = check_endpoint(bad).unwrap_err();
            assert!(e.contains("write tcp/HOST:PORT"), "{bad}: {e}");
        }
    }
}
