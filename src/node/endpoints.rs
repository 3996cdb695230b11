//! The node's endpoints: its topics (from the topic table, with their type hashes), the
//! publishers of every output and their QoS, and the subscriptions of the commands.

use super::*;

pub(super) fn qos() -> QosProfile {
    QosProfile::publisher_default()
        .history(History::KeepLast {
            depth: topics::VOLATILE_DEPTH,
        })
        .durability(Durability::Volatile)
}

/// The node's publishers: those of every topic the node's system publishes
/// ([`Published::of`]), the others `None`.
pub(super) struct Publishers {
    pub(super) state: Option<Publisher<BladeState>>,
    pub(super) joints: Option<Publisher<JointState>>,
    pub(super) wrench: Option<Publisher<WrenchStamped>>,
    pub(super) batch: Option<Publisher<BladeStateBatch>>,
    pub(super) stats: Option<Publisher<SimulationStats>>,
    pub(super) events: Option<Publisher<SimulationEvent>>,
    pub(super) clock: Option<Publisher<Clock>>,
    pub(super) disc_state: Option<Publisher<BladedDiscState>>,
    pub(super) disc_batch: Option<Publisher<BladedDiscStateBatch>>,
}

impl Publishers {
    /// A publisher for every topic the node publishes ([`Published::of`] its parameters: the
    /// blade's or the disc's), each with its name and durability ([`Published::spec`]).
    pub(super) fn create(node: &mut Node, cfg: &NodeConfig) -> Result<Self, StartError> {
        let topics = Published::of(&cfg.parameters);
        let mut make = |t: Published| topics.contains(&t).then_some(t);
        let mut p = Self {
            state: None,
            joints: None,
            wrench: None,
            batch: None,
            stats: None,
            events: None,
            clock: None,
            disc_state: None,
            disc_batch: None,
        };
        for t in Published::ALL.into_iter().filter_map(&mut make) {
            match t {
                Published::State => p.state = Some(publisher(node, cfg, t)?),
                Published::Joints => p.joints = Some(publisher(node, cfg, t)?),
                Published::Wrench => p.wrench = Some(publisher(node, cfg, t)?),
                Published::Batch => p.batch = Some(publisher(node, cfg, t)?),
                Published::Stats => p.stats = Some(publisher(node, cfg, t)?),
                Published::Events => p.events = Some(publisher(node, cfg, t)?),
                Published::Clock => p.clock = Some(publisher(node, cfg, t)?),
                Published::DiscState => p.disc_state = Some(publisher(node, cfg, t)?),
                Published::DiscBatch => p.disc_batch = Some(publisher(node, cfg, t)?),
            }
        }
        Ok(p)
    }

    /// The writer of `topic`, if the node publishes it.
    pub(super) fn guid(&self, topic: Published) -> Option<rustdds::GUID> {
        match topic {
            Published::State => self.state.as_ref().map(Publisher::guid),
            Published::Joints => self.joints.as_ref().map(Publisher::guid),
            Published::Wrench => self.wrench.as_ref().map(Publisher::guid),
            Published::Batch => self.batch.as_ref().map(Publisher::guid),
            Published::Stats => self.stats.as_ref().map(Publisher::guid),
            Published::Events => self.events.as_ref().map(Publisher::guid),
            Published::Clock => self.clock.as_ref().map(Publisher::guid),
            Published::DiscState => self.disc_state.as_ref().map(Publisher::guid),
            Published::DiscBatch => self.disc_batch.as_ref().map(Publisher::guid),
        }
    }

    /// Publishes the messages of one output. A write that would block (the writer's unsent
    /// backlog is full: the node produces faster than its sockets take) is retried for
    /// `patience`; the first error that remains is returned, with the messages published.
    pub(super) async fn publish(
        &self,
        o: &Output,
        patience: std::time::Duration,
    ) -> Result<(), String> {
        let mut messages = Vec::with_capacity(4);
        topics::messages(o, false, |m| messages.push(m));
        let mut result = Ok(());
        for m in messages {
            let r = match m {
                Message::State(m) => patiently(&self.state, m, patience).await,
                Message::Joints(m) => patiently(&self.joints, m, patience).await,
                Message::Wrench(m) => patiently(&self.wrench, m, patience).await,
                Message::Batch(m) => patiently(&self.batch, m, patience).await,
                Message::Stats(m) => patiently(&self.stats, m, patience).await,
                Message::Event(m) => patiently(&self.events, m, patience).await,
                Message::Clock(m) => patiently(&self.clock, m, patience).await,
                Message::DiscState(m) => patiently(&self.disc_state, m, patience).await,
                Message::DiscBatch(m) => patiently(&self.disc_batch, m, patience).await,
            };
            if result.is_ok() {
                result = r;
            }
        }
        result
    }
}

/// Publishes `m`, retrying while the write would block, until `patience` has passed; an error
/// naming the topic if the node has no publisher of it (a message of the other system: a
/// defect, reported, not a panic).
pub(super) async fn patiently<M: serde::Serialize + RosMessage>(
    p: &Option<Publisher<M>>,
    mut m: M,
    patience: std::time::Duration,
) -> Result<(), String> {
    let Some(p) = p else {
        return Err(format!(
            "no publisher of {} on this node (it publishes the topics of disc.blades as it started)",
            M::FULL_NAME
        ));
    };
    let deadline = tokio::time::Instant::now() + patience;
    loop {
        match p.publish(m) {
            Ok(()) => return Ok(()),
            Err(ros2_client::WriteError::WouldBlock { data })
                if tokio::time::Instant::now() < deadline =>
            {
                m = data;
                tokio::time::sleep(std::time::Duration::from_micros(500)).await;
            }
            Err(e) => return Err(e.to_string()),
        }
    }
}

/// The publisher of `topic`: volatile with [`topics::VOLATILE_DEPTH`], or, latched, with the
/// last [`LATCHED_DEPTH`] messages for late joiners (transient local).
pub(super) fn publisher<M: RosMessage>(
    node: &mut Node,
    cfg: &NodeConfig,
    topic: Published,
) -> Result<Publisher<M>, StartError> {
    let spec = topic.spec();
    if spec.type_name != M::FULL_NAME {
        return Err(StartError::Dds(format!(
            "topic {} carries {}, not {}",
            spec.name,
            spec.type_name,
            M::FULL_NAME
        )));
    }
    let dds_topic = self::topic::<M>(node, cfg, spec.name)?;
    let qos = spec.latched.then(latched_qos);
    node.create_publisher(&dds_topic, qos).map_err(dds)
}

pub(super) fn latched_qos() -> QosProfile {
    QosProfile::publisher_default()
        .history(History::KeepLast {
            depth: LATCHED_DEPTH,
        })
        .durability(Durability::TransientLocal)
}

pub(super) fn subscription<M: RosMessage>(
    node: &mut Node,
    cfg: &NodeConfig,
    name: &str,
) -> Result<Subscription<M>, StartError> {
    let topic = topic::<M>(node, cfg, name)?;
    node.create_subscription(&topic, None).map_err(dds)
}

/// The node's topic `name` (remapped and made absolute, [`NodeConfig::resolve`]) of type `M`.
/// ros2-client creates it with the type's RIHS01 hash in its USER_DATA, from the node's
/// [`EndpointTypeHashes`] (vendor/ros2-client/PATCHES.md 1), which its readers and writers inherit.
pub(super) fn topic<M: RosMessage>(
    node: &Node,
    cfg: &NodeConfig,
    name: &str,
) -> Result<rustdds::Topic, StartError> {
    let remapped = cfg.resolve(name);
    let parsed = Name::parse(&remapped).map_err(|e| StartError::Name {
        name: remapped.clone(),
        reason: format!("{e:?}"),
    })?;
    node.create_topic(&parsed, M::type_name(), &qos())
        .map_err(dds)
}

/// The RIHS01 type hash of every DDS type the node's endpoints carry, for ros2-client to put in
/// their USER_DATA (`typehash=RIHS01_...;`, as rmw does): messages (`pkg::msg::dds_::Name_`)
/// from the hashes computed at build time ([`crate::msg::type_hash`]), and the request and reply types of services
/// (`pkg::srv::dds_::Name_Request_`, `_Response_`) as [`Services::serve`] registers them before
/// it creates their endpoints. A type not known has no hash (rclpy shows `INVALID`):
/// `tests/rclpy.rs` checks every endpoint of the node.
#[derive(Clone, Default)]
pub(super) struct EndpointTypeHashes(
    Arc<std::sync::Mutex<std::collections::BTreeMap<String, String>>>,
);

impl EndpointTypeHashes {
    /// Registers the request and reply types of service `S`.
    pub(super) fn register<S: RosService>(&self) -> Result<(), StartError> {
        let hashes = S::HASHES;
        let dds = format!("{}::srv::dds_::{}", S::PACKAGE, S::NAME);
        let mut map = self.0.lock().unwrap_or_else(|e| e.into_inner());
        map.insert(format!("{dds}_Request_"), hashes.request.to_string());
        map.insert(format!("{dds}_Response_"), hashes.response.to_string());
        Ok(())
    }

    /// The hash of DDS type `dds_type`, if known.
    pub(super) fn get(&self, dds_type: &str) -> Option<String> {
        if let Some(hash) = self
            .0
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(dds_type)
        {
            return Some(hash.clone());
        }
        let (package, name) = dds_type.strip_suffix('_')?.split_once("::msg::dds_::")?;
        crate::msg::type_hash(&format!("{package}/{name}")).map(str::to_string)
    }

    /// The lookup ros2-client calls for every topic it creates.
    pub(super) fn for_ros2_client(&self) -> ros2_client::TypeHashes {
        let hashes = self.clone();
        Arc::new(move |dds_type: &str| hashes.get(dds_type))
    }
}
