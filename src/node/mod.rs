//! The ROS 2 node `blade_node`: a thin shell around the core. It reads the ROS 2 command line
//! and parameters files, declares every parameter, runs the integrator on its own thread
//! (`runner`), and publishes its samples; command topics and parameter sets reach the
//! simulation through a channel and take effect at the next step.
//!
//! Topics (names relative to the node's namespace, so `__ns` and remaps move them; QoS reliable,
//! keep-last 10, volatile):
//!
//! | topic | type | rate |
//! |---|---|---|
//! | `state` | `blade_dynamics/BladeState` | `publish_rate` (simulated time) |
//! | `joint_states` | `sensor_msgs/JointState` (joints `blade`, `damper`) | `publish_rate` |
//! | `contact_wrench` | `geometry_msgs/WrenchStamped` (frame `disc`: y tangential, z radial) | `publish_rate` |
//! | `state_batch` | `blade_dynamics/BladeStateBatch` | one per `batch.period` |
//! | `stats` | `blade_dynamics/SimulationStats` | `stats_rate` (wall time) |
//! | `/clock` | `rosgraph_msgs/Clock` | `publish_rate`, when `publish_clock` |
//! | `disc_speed_cmd` (sub) | `std_msgs/Float64` | target speed in rad/s |
//! | `disc_speed_command` (sub) | `blade_dynamics/DiscSpeedCommand` | target and ramp time |
//! | `excitation_cmd` (sub) | `blade_dynamics/ExcitationCommand` | amplitude, engine order, phase form |
//! | `excitation_amplitude_cmd` (sub) | `std_msgs/Float64` | amplitude in N |
//!
//! Every endpoint, `/clock` included, belongs to the node's one DDS participant and shows under
//! the node's name in the ROS graph. ros2-client's spinner is not run: it would subscribe to
//! `/clock` as `builtin_interfaces/Time` (two types on one topic) and serve parameter services
//! without descriptors; the node serves those itself (`parameter_services`).

pub(crate) mod commands;
#[cfg(test)]
mod decode_fuzz;
pub(crate) mod log;
pub mod msg;
pub(crate) mod owner;
pub(crate) mod parameter_services;
pub(crate) mod reader_lag;
pub mod recorder;
pub(crate) mod refusals;
pub(crate) mod requests;
pub(crate) mod ros_args;
pub mod runner;
pub mod security;
pub(crate) mod services;
pub(crate) mod type_description_service;

use crate::config::{ConfigError, ConfigErrors, PARAMETERS, Parameters, Value};
use crate::model::Excitation;
use crate::topics::{self, Message};
pub use crate::topics::{LATCHED_DEPTH, blade_state, blade_state_batch};
use crate::type_hash;
use futures::StreamExt;
use msg::{
    BladeState, BladeStateBatch, Clock, DdsTypeName, DiscSpeedCommand, ExcitationCommand, Float64,
    JointState, RosMessage, SimulationEvent, SimulationStats, WrenchStamped,
};
use msg::{
    GetSimulationState, GetSimulatorFeatures, ResetSimulation, RosService, SetSimulationState,
    StepSimulation, Trigger,
};
use owner::ParameterOwner;
use parameter_services::ParameterRequest;
use ros_args::RosArgs;
use ros2_client::{
    Context, ContextOptions, Name, Node, NodeName, NodeOptions, ParameterValue, Publisher,
    QosProfile, Subscription,
    qos::{Durability, History},
};
use runner::{Command, Output};
use services::Control;
use std::sync::Arc;
use thiserror::Error;

/// Default node name.
pub const NODE_NAME: &str = "blade_node";

/// Why the node could not start.
#[derive(Debug, Error)]
pub enum StartError {
    /// Bad command line.
    #[error("{0}")]
    Arguments(#[from] ros_args::RosArgsError),
    /// Bad configuration (every problem listed).
    #[error("bad configuration:\n{0}")]
    Config(#[from] ConfigErrors),
    /// `ROS_DOMAIN_ID` not a domain.
    #[error("ROS_DOMAIN_ID = {0:?}: allowed is an integer from 0 to 232")]
    Domain(String),
    /// A ROS name that ROS does not accept.
    #[error("invalid ROS name {name:?}: {reason}")]
    Name {
        /// The name.
        name: String,
        /// Why.
        reason: String,
    },
    /// DDS refused to create an entity.
    #[error("DDS: {0}")]
    Dds(String),
    /// A DDS Security (SROS2) setup that cannot be used.
    #[error("DDS Security: {0}")]
    Security(String),
}

fn dds<E: std::fmt::Debug>(e: E) -> StartError {
    let text = format!("{e:?}");
    // An enclave whose permissions do not allow the node its own topics is a configuration
    // to mend, not a DDS failure.
    if text.to_lowercase().contains("not allowed by security") {
        StartError::Security(format!(
            "the enclave's permissions do not allow this node's topics: {text}"
        ))
    } else {
        StartError::Dds(text)
    }
}

/// Everything the node needs to start, from the command line and the environment.
#[derive(Debug, Clone)]
pub struct NodeConfig {
    /// Validated parameters.
    pub parameters: Parameters,
    /// Namespace, e.g. `/` or `/disc/blade_00`.
    pub namespace: String,
    /// Node name.
    pub name: String,
    /// DDS domain.
    pub domain_id: u16,
    /// The ROS arguments (for remapping).
    pub ros_args: RosArgs,
    /// The directory recordings are confined to (`--record-dir`); empty: the working
    /// directory. `record.path` is relative to it.
    pub record_dir: std::path::PathBuf,
    /// DDS Security, as the environment decides ([`security`]).
    pub security: security::Decision,
}

impl NodeConfig {
    /// From the process arguments and the environment (`env` looks up `ROS_DOMAIN_ID` and
    /// the `ROS_SECURITY_*` variables); `read` reads a parameters file.
    pub fn from_args(
        args: Vec<String>,
        env: impl Fn(&str) -> Option<String>,
        read: impl Fn(&str) -> std::io::Result<String>,
    ) -> Result<Self, StartError> {
        let ros_args = RosArgs::parse(args)?;
        if let Some(a) = ros_args.other.first() {
            return Err(ros_args::RosArgsError::NotAnOption(crate::config::shown_name(a)).into());
        }
        let security = security::decide(&env, ros_args.enclave.as_deref())
            .map_err(|e| StartError::Security(e.to_string()))?;
        let domain_env = env("ROS_DOMAIN_ID");
        let namespace = ros_args.namespace.clone().unwrap_or_else(|| "/".into());
        let name = ros_args
            .node_name
            .clone()
            .unwrap_or_else(|| NODE_NAME.into());
        NodeName::new(&namespace, &name).map_err(|e| StartError::Name {
            name: format!("{namespace} {name}"),
            reason: format!("{e:?}"),
        })?;
        let fqn = if namespace == "/" {
            format!("/{name}")
        } else {
            format!("{namespace}/{name}")
        };
        let mut parameters = Parameters::default();
        for file in &ros_args.params_files {
            let text = read(file).map_err(|e| {
                ConfigErrors::from(ConfigError::File {
                    source_name: file.clone(),
                    message: format!("cannot read: {e}"),
                })
            })?;
            parameters = parameters.with_yaml(&text, file, &fqn)?;
        }
        let overrides: Vec<(String, Value)> = ros_args
            .parameters
            .iter()
            .map(|(n, v)| (n.clone(), Value::parse_scalar(v)))
            .collect();
        parameters = parameters.with_values(overrides.iter().map(|(n, v)| (n.as_str(), v)))?;
        parameters.validate_publishing()?;
        let domain_id = match domain_env.as_deref().map(str::trim) {
            None | Some("") => 0,
            Some(s) => s
                .parse::<u16>()
                .ok()
                .filter(|d| *d <= 232)
                .ok_or_else(|| StartError::Domain(s.to_string()))?,
        };
        Ok(Self {
            parameters,
            namespace,
            name,
            domain_id,
            ros_args,
            record_dir: std::path::PathBuf::new(),
            security,
        })
    }
}

/// A parameter value in ROS 2 form.
pub fn to_ros(v: &Value) -> ParameterValue {
    match v {
        Value::Double(x) => ParameterValue::Double(*x),
        Value::Integer(i) => ParameterValue::Integer(*i),
        Value::Bool(b) => ParameterValue::Boolean(*b),
        Value::String(s) => ParameterValue::String(s.clone()),
    }
}

/// A ROS 2 parameter value in our form, if it is of a type we have.
pub fn from_ros(v: &ParameterValue) -> Option<Value> {
    Some(match v {
        ParameterValue::Double(x) => Value::Double(*x),
        ParameterValue::Integer(i) => Value::Integer(*i),
        ParameterValue::Boolean(b) => Value::Bool(*b),
        ParameterValue::String(s) => Value::String(s.clone()),
        _ => return None,
    })
}

/// Refuses a set that would change a declared parameter's ROS type, as rclcpp and rclpy do
/// (an integer for a double: give 50.0, not 50); what the parameter services check first.
pub(crate) fn check_ros_type(
    current: &Parameters,
    name: &str,
    value: &ParameterValue,
) -> Result<(), String> {
    let Some(spec) = Parameters::spec(name) else {
        return Ok(());
    };
    let declared = to_ros(&(spec.get)(current));
    if std::mem::discriminant(value) == std::mem::discriminant(&declared) {
        return Ok(());
    }
    Err(format!(
        "parameter `{name}` is a {}: a set keeps a parameter's type, so {} is refused{}",
        spec.type_name,
        crate::config::cut(format!("{value:?}"), crate::config::SHOWN_CHARS),
        match (&declared, value) {
            (ParameterValue::Double(_), ParameterValue::Integer(i)) => {
                format!(" (write it with a decimal point: {i}.0)")
            }
            _ => String::new(),
        }
    ))
}

/// Checks a parameter set coming from a ROS 2 client against the current parameters:
/// the new parameter set, or the reason for refusing it.
pub fn check_parameter_set(
    current: &Parameters,
    name: &str,
    value: &ParameterValue,
) -> Result<Parameters, String> {
    let spec = Parameters::spec(name).ok_or_else(|| {
        ConfigError::UnknownParameter {
            name: name.into(),
            suggestion: Parameters::suggest(name),
        }
        .to_string()
    })?;
    let v = from_ros(value).ok_or_else(|| {
        format!(
            "parameter `{name}` takes a {}, not {}",
            spec.type_name,
            crate::config::cut(format!("{value:?}"), crate::config::SHOWN_CHARS)
        )
    })?;
    // Setting a value to what it is changes nothing (and is how declaration looks).
    if (spec.get)(current) == v {
        return Ok(current.clone());
    }
    if !spec.live {
        return Err(ConfigError::ReadOnly {
            name: name.into(),
            hint: if name == "disc.speed" {
                "to change the speed while running, publish the target on disc_speed_cmd (std_msgs/Float64, rad/s)"
            } else {
                "set it at start with -p name:=value or --params-file"
            },
        }
        .to_string());
    }
    let next = current
        .with_values([(name, &v)])
        .map_err(|e| e.to_string())?;
    next.validate_publishing().map_err(|e| e.to_string())?;
    Ok(next)
}

fn qos() -> QosProfile {
    QosProfile::publisher_default()
        .history(History::KeepLast {
            depth: topics::VOLATILE_DEPTH,
        })
        .durability(Durability::Volatile)
}

struct Publishers {
    state: Publisher<BladeState>,
    joints: Publisher<JointState>,
    wrench: Publisher<WrenchStamped>,
    batch: Publisher<BladeStateBatch>,
    stats: Publisher<SimulationStats>,
    events: Publisher<SimulationEvent>,
    clock: Publisher<Clock>,
}

impl Publishers {
    /// Publishes the messages of one output. A write that would block (the writer's unsent
    /// backlog is full: the node produces faster than its sockets take) is retried for
    /// `patience`; the first error that remains is returned, with the messages published.
    async fn publish(&self, o: &Output, patience: std::time::Duration) -> Result<(), String> {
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
            };
            if result.is_ok() {
                result = r;
            }
        }
        result
    }
}

/// Publishes `m`, retrying while the write would block, until `patience` has passed.
async fn patiently<M: serde::Serialize>(
    p: &Publisher<M>,
    mut m: M,
    patience: std::time::Duration,
) -> Result<(), String> {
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

fn publisher<M: RosMessage>(
    node: &mut Node,
    cfg: &NodeConfig,
    name: &str,
) -> Result<Publisher<M>, StartError> {
    let topic = topic::<M>(node, cfg, name)?;
    node.create_publisher(&topic, None).map_err(dds)
}

/// A publisher whose last [`LATCHED_DEPTH`] messages late joiners get (transient local).
fn latched_publisher<M: RosMessage>(
    node: &mut Node,
    cfg: &NodeConfig,
    name: &str,
) -> Result<Publisher<M>, StartError> {
    let topic = topic::<M>(node, cfg, name)?;
    node.create_publisher(&topic, Some(latched_qos()))
        .map_err(dds)
}

fn latched_qos() -> QosProfile {
    QosProfile::publisher_default()
        .history(History::KeepLast {
            depth: LATCHED_DEPTH,
        })
        .durability(Durability::TransientLocal)
}

fn subscription<M: RosMessage>(
    node: &mut Node,
    cfg: &NodeConfig,
    name: &str,
) -> Result<Subscription<M>, StartError> {
    let topic = topic::<M>(node, cfg, name)?;
    node.create_subscription(&topic, None).map_err(dds)
}

impl NodeConfig {
    /// The directory of the node's next recording (`record.path` inside `--record-dir`, or a
    /// stamped name).
    pub fn next_bag_dir(&self) -> std::path::PathBuf {
        services::Controller::next_bag_dir(&self.record_dir, &self.parameters, &self.fqn())
    }

    /// The node's fully qualified name, `/ns/name`.
    pub fn fqn(&self) -> String {
        if self.namespace == "/" {
            format!("/{}", self.name)
        } else {
            format!("{}/{}", self.namespace, self.name)
        }
    }

    /// The absolute name of topic or service `name` after remapping (`/ns/name`).
    pub fn resolve(&self, name: &str) -> String {
        // Resolved here to an absolute name: ros2-client 0.12 turns a relative name in the
        // root namespace into `rt//name`, which no other ROS 2 implementation would match.
        let remapped = self.ros_args.remap(name, &self.namespace);
        if remapped.starts_with('/') {
            remapped
        } else if self.namespace == "/" {
            format!("/{remapped}")
        } else {
            format!("{}/{remapped}", self.namespace)
        }
    }
}

/// The node's topic `name` (remapped and made absolute, [`NodeConfig::resolve`]) of type `M`.
/// ros2-client creates it with the type's RIHS01 hash in its USER_DATA, from the node's
/// [`EndpointTypeHashes`] (vendor/ros2-client/PATCHES.md 1), which its readers and writers inherit.
fn topic<M: RosMessage>(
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
struct EndpointTypeHashes(Arc<std::sync::Mutex<std::collections::BTreeMap<String, String>>>);

impl EndpointTypeHashes {
    /// Registers the request and reply types of service `S`.
    fn register<S: RosService>(&self) -> Result<(), StartError> {
        let hashes = type_hash::service_type_hashes::<S>().map_err(|e| {
            StartError::Dds(format!("type hash of {}/srv/{}: {e}", S::PACKAGE, S::NAME))
        })?;
        let dds = format!("{}::srv::dds_::{}", S::PACKAGE, S::NAME);
        let mut map = self.0.lock().unwrap_or_else(|e| e.into_inner());
        map.insert(format!("{dds}_Request_"), hashes.request);
        map.insert(format!("{dds}_Response_"), hashes.response);
        Ok(())
    }

    /// The hash of DDS type `dds_type`, if known.
    fn get(&self, dds_type: &str) -> Option<String> {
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
    fn for_ros2_client(&self) -> ros2_client::TypeHashes {
        let hashes = self.clone();
        Arc::new(move |dds_type: &str| hashes.get(dds_type))
    }
}

/// Runs the node until SIGINT or SIGTERM.
pub fn run(cfg: NodeConfig) -> Result<(), StartError> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| StartError::Dds(e.to_string()))?;
    rt.block_on(run_async(cfg))
}

async fn run_async(cfg: NodeConfig) -> Result<(), StartError> {
    rustdds::set_max_received_sample_size(refusals::MAX_RECEIVED_SAMPLE_SIZE);
    let shared = Arc::new(ParameterOwner::new(cfg.parameters.clone()));
    let read_only = cfg.parameters.control.read_only;
    let (cmd_tx, cmd_rx) = runner::command_queue();
    let (log_tx, mut log_rx) = log::Log::new();
    let (control_tx, mut control_rx) = tokio::sync::mpsc::channel::<Control>(CONTROL_QUEUE_DEPTH);

    // ros2-client's store mirrors the owner's parameters (`sync_parameters`): no validator or
    // set action of its own, since every set goes through the owner first (`NodeParameters`).
    let mut options = NodeOptions::new()
        .enable_rosout(true)
        .start_parameter_services(false);
    for spec in PARAMETERS {
        options = options.declare_parameter(spec.name, to_ros(&(spec.get)(&cfg.parameters)));
    }

    let type_hashes = EndpointTypeHashes::default();
    let context = match &cfg.security {
        security::Decision::Secure(enclave) => {
            security::secured_context(cfg.domain_id, &enclave.dir, type_hashes.for_ros2_client())
                .map_err(|e| {
                    StartError::Security(format!(
                        "enclave {} in {}: {e}",
                        enclave.name,
                        enclave.dir.display()
                    ))
                })?
        }
        _ => Context::with_options(
            ContextOptions::new()
                .domain_id(cfg.domain_id)
                .type_hashes(type_hashes.for_ros2_client()),
        )
        .map_err(dds)?,
    };
    let mut node = context
        .new_node(
            NodeName::new(&cfg.namespace, &cfg.name).map_err(dds)?,
            options,
        )
        .map_err(dds)?;

    let dp = context.domain_participant();
    let publishers = Publishers {
        state: publisher(&mut node, &cfg, "state")?,
        joints: publisher(&mut node, &cfg, "joint_states")?,
        wrench: publisher(&mut node, &cfg, "contact_wrench")?,
        batch: publisher(&mut node, &cfg, "state_batch")?,
        stats: publisher(&mut node, &cfg, "stats")?,
        events: latched_publisher(&mut node, &cfg, "events")?,
        clock: publisher(&mut node, &cfg, "/clock")?,
    };
    // The node's writers whose readers' lag is watched (`reader_lag`).
    let watched: Vec<(String, rustdds::GUID)> = [
        ("state", publishers.state.guid()),
        ("joint_states", publishers.joints.guid()),
        ("contact_wrench", publishers.wrench.guid()),
        ("state_batch", publishers.batch.guid()),
        ("stats", publishers.stats.guid()),
        ("events", publishers.events.guid()),
        ("/clock", publishers.clock.guid()),
    ]
    .into_iter()
    .map(|(name, guid)| (cfg.resolve(name), guid))
    .collect();
    let mapping = services::service_mapping(std::env::var("RMW_IMPLEMENTATION").ok().as_deref());
    type MakeTrigger =
        fn(msg::EmptyRequest, tokio::sync::oneshot::Sender<msg::TriggerResponse>) -> Control;
    let triggers: [(&str, MakeTrigger); 5] = [
        ("pause", |_, tx| Control::Pause(tx)),
        ("unpause", |_, tx| Control::Unpause(tx)),
        ("reset", |_, tx| Control::Reset(tx)),
        ("start_recording", |_, tx| Control::StartRecording(Some(tx))),
        ("stop_recording", |_, tx| Control::StopRecording(Some(tx))),
    ];
    let (param_tx, mut param_rx) = tokio::sync::mpsc::channel::<ParameterRequest>(64);
    let (type_tx, mut type_rx) = tokio::sync::mpsc::channel(16);
    {
        let mut sv = Services {
            node: &mut node,
            dp: &dp,
            cfg: &cfg,
            mapping,
            log: &log_tx,
            type_hashes: &type_hashes,
        };
        // A read-only node offers the services that only read.
        if !read_only {
            for (name, make) in triggers {
                sv.control::<Trigger>(name, &control_tx, make)?;
            }
            sv.control::<ResetSimulation>(
                "reset_simulation",
                &control_tx,
                Control::ResetSimulation,
            )?;
            sv.control::<StepSimulation>("step_simulation", &control_tx, |r, tx| {
                Control::StepSimulation(r.steps, tx)
            })?;
            sv.control::<SetSimulationState>("set_simulation_state", &control_tx, |r, tx| {
                Control::SetSimulationState(r.state.state, tx)
            })?;
        }
        sv.control::<GetSimulationState>("get_simulation_state", &control_tx, |_, tx| {
            Control::GetSimulationState(tx)
        })?;
        sv.control::<GetSimulatorFeatures>("get_simulator_features", &control_tx, |_, tx| {
            Control::GetSimulatorFeatures(tx)
        })?;
        sv.parameters(&param_tx)?;
        sv.serve::<type_description_service::GetTypeDescription, _>(
            &format!("{}/get_type_description", cfg.fqn()),
            &type_tx,
            |request, answer| (request, answer),
        )?;
    }
    let logger = node.logging_handle();

    // Commands: validate against the current configuration, forward or refuse with a reason.
    // An excitation command changes the owner's parameters (the main loop mirrors them).
    if read_only {
        log_tx.send(
            false,
            "read-only (control.read_only): no command topics, no control services, parameter sets refused".into(),
        );
    } else {
        subscribe_commands(&mut node, &cfg, &shared, &cmd_tx, &log_tx)?;
    }

    let control_log = log_tx.clone();
    let mut controller = services::Controller::new(
        cmd_tx.clone(),
        Arc::clone(&shared),
        crate::bag::node_topics(|n| cfg.resolve(n)),
        cfg.fqn(),
        cfg.record_dir.clone(),
        Box::new(move |warn, text| {
            control_log.send(warn, text);
        }),
    );
    // A recording asked for at start is queued before the simulation thread runs: it
    // begins at t = 0.
    let initial_recording = cfg
        .parameters
        .record
        .enabled
        .then(|| controller.open_recording());
    // The simulation thread and the publisher.
    let (out_tx, mut out_rx) = tokio::sync::mpsc::channel::<Output>(1024);
    let params = cfg.parameters.clone();
    let sim_thread = std::thread::Builder::new()
        .name("blade_sim".into())
        .spawn(move || runner::run(params, cmd_rx, out_tx))
        .map_err(|e| StartError::Dds(e.to_string()))?;
    let publish_log = log_tx.clone();
    // As fast as possible, the publisher sets the pace: a write that would block is retried
    // (for up to a second) while the simulation waits on the full queue; paced, it is not
    // retried. An output not delivered either way counts in `stats.dropped_samples`.
    let pace_params = Arc::clone(&shared);
    let undelivered = cmd_tx.clone();
    let publish_task = tokio::spawn(async move {
        let mut failures = 0u64;
        while let Some(o) = out_rx.recv().await {
            if let Output::Log(level, text) = o {
                publish_log.at(level, text);
                continue;
            }
            let as_fast_as_possible = pace_params.lock().node.real_time_factor <= 0.0;
            let patience = if as_fast_as_possible {
                std::time::Duration::from_secs(1)
            } else {
                std::time::Duration::ZERO
            };
            if let Err(e) = publishers.publish(&o, patience).await {
                failures += 1;
                undelivered.count_undelivered(1);
                publish_log.throttled(
                    true,
                    ("publish failed", "node"),
                    format!(
                        "an output not delivered ({failures} so far, counted in stats.dropped_samples): {e}"
                    ),
                );
            }
        }
    });
    let log_counts = log_tx.clone();
    let log_task = tokio::spawn(async move {
        let mut throttle = log::Throttle::default();
        let mut tick = tokio::time::interval(log::THROTTLE_PERIOD);
        let mut dropped = 0;
        let mut refused = refusals::RefusalReport::default();
        loop {
            let lines: Vec<(log::Level, String)> = tokio::select! {
                line = log_rx.recv() => match line {
                    Some(line) => throttle
                        .admit(&line, std::time::Instant::now())
                        .map(|text| (line.level, text))
                        .into_iter()
                        .collect(),
                    None => break,
                },
                _ = tick.tick() => {
                    let mut lines: Vec<(log::Level, String)> = throttle
                        .overdue(std::time::Instant::now())
                        .into_iter()
                        .map(|text| (log::Level::Warn, text))
                        .collect();
                    let now = log_counts.dropped();
                    if now > dropped {
                        lines.push((log::Level::Warn, format!(
                            "{} log lines dropped: more than {} were waiting ({now} so far)",
                            now - dropped,
                            log::LOG_QUEUE_DEPTH
                        )));
                        dropped = now;
                    }
                    lines.extend(refused.since_last().map(|text| (log::Level::Warn, text)));
                    lines
                }
            };
            for (level, text) in lines {
                let (rosout, tag) = match level {
                    log::Level::Info => (ros2_client::log::LogLevel::Info, "INFO"),
                    log::Level::Warn => (ros2_client::log::LogLevel::Warn, "WARN"),
                    log::Level::Error => (ros2_client::log::LogLevel::Error, "ERROR"),
                };
                ros2_client::rosout!(logger, rosout, "{}", text);
                eprintln!("[{tag}] {text}");
            }
        }
    });
    let p = &cfg.parameters;
    log_tx.send(
        false,
        format!(
            "started {}: disc {} to {} rad/s, F0 = {} N, real_time_factor {}, publish_rate {} Hz, domain {}",
            if cfg.namespace == "/" { format!("/{}", cfg.name) } else { format!("{}/{}", cfg.namespace, cfg.name) },
            p.disc.profile.name(),
            p.disc.speed,
            p.excitation.amplitude,
            p.node.real_time_factor,
            p.node.publish_rate,
            cfg.domain_id
        ),
    );

    match &cfg.security {
        security::Decision::Off => {}
        security::Decision::Unsecured(why) => log_tx.send(
            true,
            format!("DDS Security is NOT on (ROS_SECURITY_STRATEGY is Permissive): {why}"),
        ),
        security::Decision::Secure(e) => {
            log_tx.send(
                false,
                format!(
                    "DDS Security on: enclave {} ({}), strategy {}",
                    e.name,
                    e.dir.display(),
                    if e.enforce { "Enforce" } else { "Permissive" }
                ),
            );
            if e.has_crl {
                log_tx.send(
                    true,
                    format!(
                        "{}/crl.pem is not used: rustdds reads no certificate revocation list",
                        e.dir.display()
                    ),
                );
            }
        }
    }
    if let Some(opened) = initial_recording {
        let _ = controller.complete_recording(opened).await;
    }
    let fqn = cfg.fqn();
    let mut shutdown = Box::pin(shutdown_signal());
    let mut poll = tokio::time::interval(std::time::Duration::from_millis(200));
    let mut lag_poll = tokio::time::interval(std::time::Duration::from_secs(1));
    let mut lag_monitor = reader_lag::LagMonitor::default();
    loop {
        tokio::select! {
            _ = &mut shutdown => break,
            Some(c) = control_rx.recv() => {
                if controller.handle(c).await.quit {
                    break;
                }
            }
            Some((request, answer)) = type_rx.recv() => {
                let _ = answer.send(type_description_service::answer(&request));
            }
            Some(r) = param_rx.recv() => {
                let host = NodeParameters {
                    node: &node,
                    owner: &shared,
                    commands: &cmd_tx,
                    control: &control_tx,
                    log: &log_tx,
                    fqn: &fqn,
                    record_dir: &cfg.record_dir,
                };
                parameter_services::handle(&host, r);
            }
            _ = shared.changed() => sync_parameters(&node, &shared),
            _ = lag_poll.tick() => {
                for (topic, writer) in &watched {
                    let lags: Vec<reader_lag::Lag> = dp
                        .reader_lag(*writer)
                        .unwrap_or_default()
                        .iter()
                        .filter(|l| l.reliable)
                        .map(|l| reader_lag::Lag {
                            reader: l.reader.to_bytes(),
                            overwritten: l.overwritten_unacked,
                            acked_before: l.acked_before.into(),
                        })
                        .collect();
                    for w in lag_monitor.update(topic, &lags, std::time::Instant::now()) {
                        log_tx.send(true, w);
                    }
                }
            }
            _ = poll.tick() => {
                // A recorder that ended by itself (a write error) is reported.
                controller.poll_recorder();
            }
        }
    }
    log_tx.send(false, "shutting down".into());
    // The recording is finished before anything else, so that a bag is complete on SIGINT
    // and SIGTERM; a second signal, or a minute with a disk that does not answer, ends the
    // wait.
    tokio::select! {
        _ = controller.shutdown() => {}
        _ = shutdown_signal() => {
            log_tx.send(true, "second signal: exiting without finishing the recording".into());
        }
        _ = tokio::time::sleep(std::time::Duration::from_secs(60)) => {
            log_tx.send(true, "the recording did not finish within 60 s: exiting".into());
        }
    }
    // The stop is queued without waiting (a simulation thread that takes no commands must not
    // hold the node), and the thread is given a few seconds: one stuck inside a step, or ended
    // by a panic, cannot keep the node from exiting.
    let deadline = tokio::time::Instant::now() + SIMULATION_STOP_PATIENCE;
    while cmd_tx.send(Command::Stop) == Err(runner::QueueError::Full)
        && tokio::time::Instant::now() < deadline
    {
        tokio::time::sleep(std::time::Duration::from_millis(10)).await;
    }
    while !sim_thread.is_finished() && tokio::time::Instant::now() < deadline {
        tokio::time::sleep(std::time::Duration::from_millis(10)).await;
    }
    if !sim_thread.is_finished() {
        log_tx.send(
            true,
            format!(
                "the simulation thread did not stop within {} s: exiting without it",
                SIMULATION_STOP_PATIENCE.as_secs()
            ),
        );
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        return Ok(());
    }
    if sim_thread.join().is_err() {
        log_tx.send(true, "the simulation thread had panicked".into());
    }
    let _ = publish_task.await;
    drop(log_tx);
    tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    log_task.abort();
    Ok(())
}

/// How long the node waits at shutdown for the simulation thread to take its stop.
const SIMULATION_STOP_PATIENCE: std::time::Duration = std::time::Duration::from_secs(5);

/// The command topics: each message is validated against the current configuration and
/// forwarded to the simulation thread, or refused with a reason. An excitation command changes
/// the owner's parameters.
fn subscribe_commands(
    node: &mut Node,
    cfg: &NodeConfig,
    shared: &Arc<ParameterOwner>,
    cmd_tx: &runner::CommandSender,
    log_tx: &log::Log,
) -> Result<(), StartError> {
    let speed_sub: Subscription<Float64> = subscription(node, cfg, "disc_speed_cmd")?;
    let speed_cmd_sub: Subscription<DiscSpeedCommand> =
        subscription(node, cfg, "disc_speed_command")?;
    let excitation_sub: Subscription<ExcitationCommand> =
        subscription(node, cfg, "excitation_cmd")?;
    let amplitude_sub: Subscription<Float64> = subscription(node, cfg, "excitation_amplitude_cmd")?;

    // A flood of commands is throttled per topic and kind (`log`): 50 lines, then 20 a second.
    let report = |log_tx: log::Log, topic: &'static str| {
        move |r: Result<(), Refused>, what: String| match r {
            Ok(()) => log_tx.throttled(false, ("accepted", topic), format!("accepted {what}")),
            Err(Refused::Dropped(e)) => {
                log_tx.throttled(true, ("dropped", topic), format!("dropped {what}: {e}"))
            }
            Err(Refused::Invalid(e)) => log_tx.throttled(true, ("rejected", topic), e.to_string()),
        }
    };
    let speed = |cmd: &runner::CommandSender, (target, ramp_time)| {
        cmd.send(Command::DiscSpeed { target, ramp_time })
            .map_err(Refused::Dropped)
    };
    {
        let (params, cmd, h) = (
            Arc::clone(shared),
            cmd_tx.clone(),
            report(log_tx.clone(), "disc_speed_cmd"),
        );
        each_message(speed_sub, "disc_speed_cmd", log_tx.clone(), move |m| {
            let c = DiscSpeedCommand {
                target_speed: m.data,
                ramp_time: 0.0,
            };
            let r = commands::disc_speed(&c, &params.lock(), "disc_speed_cmd")
                .map_err(Refused::Invalid)
                .and_then(|t| speed(&cmd, t));
            h(r, format!("disc_speed_cmd {}", m.data));
        });
    }
    {
        let (params, cmd, h) = (
            Arc::clone(shared),
            cmd_tx.clone(),
            report(log_tx.clone(), "disc_speed_command"),
        );
        each_message(
            speed_cmd_sub,
            "disc_speed_command",
            log_tx.clone(),
            move |m| {
                let r = commands::disc_speed(&m, &params.lock(), "disc_speed_command")
                    .map_err(Refused::Invalid)
                    .and_then(|t| speed(&cmd, t));
                h(r, format!("disc_speed_command {m:?}"));
            },
        );
    }
    {
        let (params, cmd, h) = (
            Arc::clone(shared),
            cmd_tx.clone(),
            report(log_tx.clone(), "excitation_cmd"),
        );
        each_message(excitation_sub, "excitation_cmd", log_tx.clone(), move |m| {
            let r = update_excitation(&params, &cmd, |p| commands::excitation(&m, p));
            h(r, format!("excitation_cmd {m:?}"));
        });
    }
    {
        let (params, cmd, h) = (
            Arc::clone(shared),
            cmd_tx.clone(),
            report(log_tx.clone(), "excitation_amplitude_cmd"),
        );
        each_message(
            amplitude_sub,
            "excitation_amplitude_cmd",
            log_tx.clone(),
            move |m| {
                let r = update_excitation(&params, &cmd, |p| commands::amplitude(m.data, p));
                h(r, format!("excitation_amplitude_cmd {}", m.data));
            },
        );
    }

    Ok(())
}

/// Why a command did not reach the simulation thread.
enum Refused {
    /// Not valid against the current configuration.
    Invalid(commands::CommandError),
    /// Valid, but not queued (the queue is full, or the thread has ended).
    Dropped(runner::QueueError),
}

/// Runs `f` on every message of `sub`. A message that does not decode is reported on
/// `/rosout` and skipped: the subscription, like the simulation, goes on.
fn each_message<M: RosMessage + Send + Sync>(
    sub: Subscription<M>,
    topic: &'static str,
    log: log::Log,
    mut f: impl FnMut(M) + Send + 'static,
) {
    tokio::spawn(async move {
        let mut s = Box::pin(sub.async_stream());
        while let Some(m) = s.next().await {
            match m {
                Ok((m, _)) => f(m),
                Err(e) => log.throttled(
                    true,
                    ("undecodable", topic),
                    format!(
                        "{topic}: a message that does not decode as {} was skipped: {}",
                        M::ros_type(),
                        decode_reason(&e)
                    ),
                ),
            }
        }
    });
}

/// Why a sample did not decode, without rustdds's wrapping (topic and type are said by the
/// caller).
fn decode_reason(e: &ros2_client::ReadError) -> String {
    match e {
        ros2_client::ReadError::Deserialization { reason } => reason
            .strip_prefix("Failed to deserialize sample bytes: ")
            .and_then(|r| r.split(", , Topic = ").next())
            .unwrap_or(reason)
            .to_string(),
        other => other.to_string(),
    }
}

/// Applies a commanded excitation: hands it to the simulation thread and stores it in the
/// node's parameters (the excitation in force is theirs, so a later parameter set compares
/// against it), both under the owner's lock, so that the two cannot disagree; a command the
/// queue does not take changes nothing.
fn update_excitation(
    owner: &ParameterOwner,
    commands: &runner::CommandSender,
    f: impl FnOnce(&Parameters) -> Result<Excitation, commands::CommandError>,
) -> Result<(), Refused> {
    owner.update(|p| {
        // `p` is the owner's copy to change: a refusal below leaves the owner as it was.
        let next = f(p).map_err(Refused::Invalid)?;
        p.excitation.amplitude = next.amplitude;
        p.excitation.engine_order = next.engine_order;
        p.excitation.phase = next.phase_form;
        commands
            .send(Command::Excitation(next))
            .map_err(Refused::Dropped)
    })
}

/// Brings ros2-client's parameter store (and through it `/parameter_events`) in line with the
/// owner's parameters: the one direction in which they flow.
fn sync_parameters(node: &Node, owner: &ParameterOwner) {
    let current = owner.current();
    for spec in PARAMETERS {
        let v = to_ros(&(spec.get)(&current));
        if node.get_parameter(spec.name).as_ref() != Some(&v) {
            let _ = node.set_parameter(spec.name, v);
        }
    }
}

/// The node's parameters as the parameter services see them: ours from the owner, others
/// (`use_sim_time`) from ros2-client's store. A set of ours is checked and applied by the
/// owner (with its effects: the simulation thread's copy, a recording started or stopped),
/// then mirrored into ros2-client's store.
struct NodeParameters<'a> {
    node: &'a Node,
    owner: &'a ParameterOwner,
    commands: &'a runner::CommandSender,
    control: &'a tokio::sync::mpsc::Sender<Control>,
    log: &'a log::Log,
    fqn: &'a str,
    record_dir: &'a std::path::Path,
}

impl NodeParameters<'_> {
    /// Sets one of ours: validated against the current set, a recording to start checked
    /// for its directory, the change handed to the simulation thread, then stored.
    fn set_ours(&self, name: &str, value: &ParameterValue) -> Result<(), String> {
        self.owner.update(|current| {
            check_ros_type(current, name, value)?;
            let next = check_parameter_set(current, name, value)?;
            if next == *current {
                return Ok(());
            }
            if next.record.enabled != current.record.enabled {
                if next.record.enabled {
                    let dir = services::Controller::next_bag_dir(self.record_dir, &next, self.fqn);
                    if dir.exists() {
                        return Err(format!(
                            "record.path {} exists already: set record.path to a new directory first",
                            dir.display()
                        ));
                    }
                }
                self.control
                    .try_send(if next.record.enabled {
                        Control::StartRecording(None)
                    } else {
                        Control::StopRecording(None)
                    })
                    .map_err(|_| "the node is busy (its control queue is full): try again")?;
            }
            self.commands
                .send(Command::Parameters(Box::new(next.clone())))
                .map_err(|e| e.to_string())?;
            *current = next;
            self.log.send(false, format!("parameter {name} set to {value:?}"));
            Ok(())
        })?;
        sync_parameters(self.node, self.owner);
        Ok(())
    }
}

impl parameter_services::ParameterHost for NodeParameters<'_> {
    fn value(&self, name: &str) -> Option<ParameterValue> {
        match Parameters::spec(name) {
            Some(spec) => Some(to_ros(&(spec.get)(&self.owner.lock()))),
            None => self.node.get_parameter(name),
        }
    }
    fn names(&self) -> Vec<String> {
        self.node.list_parameters()
    }
    fn parameters(&self) -> Parameters {
        self.owner.current()
    }
    fn set(&self, name: &str, value: ParameterValue) -> Result<(), String> {
        if self.owner.lock().control.read_only {
            return Err(
                "the node is read-only (control.read_only, fixed at start): no parameter can be set"
                    .into(),
            );
        }
        if Parameters::spec(name).is_some() {
            self.set_ours(name, &value)
        } else if self.node.has_parameter(name) {
            // ros2-client's own (`use_sim_time`), which it checks itself.
            self.node.set_parameter(name, value)
        } else {
            // Undeclared: say what is wrong and what is allowed.
            check_parameter_set(&self.owner.current(), name, &value).map(|_| ())
        }
    }
}

/// Requests waiting for the main loop (the controller's), beyond which requests are refused
/// and counted (`requests`).
pub const CONTROL_QUEUE_DEPTH: usize = 256;

/// What serving a service needs: the node, its participant and configuration, the service
/// mapping, the log and the endpoints' type hashes.
struct Services<'a> {
    node: &'a mut Node,
    dp: &'a rustdds::DomainParticipant,
    cfg: &'a NodeConfig,
    mapping: ros2_client::ServiceMapping,
    log: &'a log::Log,
    type_hashes: &'a EndpointTypeHashes,
}

impl Services<'_> {
    /// The six parameter services (`parameter_services`), under the node's name.
    fn parameters(
        &mut self,
        tx: &tokio::sync::mpsc::Sender<ParameterRequest>,
    ) -> Result<(), StartError> {
        use msg::{
            DescribeParameters, GetParameterTypes, GetParameters, ListParameters, SetParameters,
            SetParametersAtomically,
        };
        let fqn = self.cfg.fqn();
        let at = |s: &str| format!("{fqn}/{s}");
        self.serve::<ListParameters, _>(&at("list_parameters"), tx, ParameterRequest::List)?;
        self.serve::<GetParameters, _>(&at("get_parameters"), tx, ParameterRequest::Get)?;
        self.serve::<GetParameterTypes, _>(
            &at("get_parameter_types"),
            tx,
            ParameterRequest::Types,
        )?;
        self.serve::<SetParameters, _>(&at("set_parameters"), tx, ParameterRequest::Set)?;
        self.serve::<SetParametersAtomically, _>(
            &at("set_parameters_atomically"),
            tx,
            ParameterRequest::SetAtomically,
        )?;
        self.serve::<DescribeParameters, _>(
            &at("describe_parameters"),
            tx,
            ParameterRequest::Describe,
        )
    }

    /// Serves control service `name` (relative, remappable) of type `S`: each request becomes
    /// a [`Control`] for the main loop, whose answer is the response.
    fn control<S: RosService>(
        &mut self,
        name: &str,
        control: &tokio::sync::mpsc::Sender<Control>,
        make: impl Fn(S::Request, tokio::sync::oneshot::Sender<S::Response>) -> Control + Send + 'static,
    ) -> Result<(), StartError> {
        let resolved = self.cfg.resolve(name);
        self.serve::<S, _>(&resolved, control, make)
    }

    /// Serves service `resolved` (an absolute name) of type `S`: each request is made into a
    /// queue item by `make` and handed to `queue` (the controller's, the parameter services' or
    /// the type descriptions'), whose answer is the response. Requests are read as they come and
    /// answered as their answers come, so a slow answer does not hold the reader back; a request
    /// the queue has no room for, and one lost before it was read, is counted and reported on
    /// `/rosout` at most once a second ([`requests::RequestCounter`]). A request that does not
    /// decode is reported and skipped.
    fn serve<S: RosService, T: Send + 'static>(
        &mut self,
        resolved: &str,
        queue: &tokio::sync::mpsc::Sender<T>,
        make: impl Fn(S::Request, tokio::sync::oneshot::Sender<S::Response>) -> T + Send + 'static,
    ) -> Result<(), StartError> {
        let (node, dp, mapping, log) = (&mut *self.node, self.dp, self.mapping, self.log);
        let resolved = resolved.to_string();
        let parsed = Name::parse(&resolved).map_err(|e| StartError::Name {
            name: resolved.clone(),
            reason: format!("{e:?}"),
        })?;
        // Services as rmw offers them (reliable, volatile), with deeper request and reply
        // queues than rmw's keep-last 10.
        let service_qos = QosProfile::publisher_default()
            .history(History::KeepLast {
                depth: requests::REQUEST_DEPTH,
            })
            .durability(Durability::Volatile);
        // Before the endpoints: ros2-client takes their type hashes from there.
        self.type_hashes.register::<S>()?;
        let server = node
            .create_server::<S::Request, S::Response>(
                mapping,
                &parsed,
                &S::type_name(),
                service_qos.clone(),
                service_qos,
            )
            .map_err(dds)?;
        let server = Arc::new(server);
        let (queue, log) = (queue.clone(), log.clone());
        let (dp, reply_topic) = (dp.clone(), format!("rr{resolved}Reply"));
        let cyclone = matches!(mapping, ros2_client::ServiceMapping::Cyclone);
        tokio::spawn(async move {
            let mut counter = requests::RequestCounter::default();
            let mut report = tokio::time::interval(std::time::Duration::from_secs(1));
            loop {
                let received = tokio::select! {
                    r = server.async_receive_request() => r,
                    _ = report.tick() => {
                        if let Some(text) = counter.report(&resolved) {
                            log.send(true, text);
                        }
                        continue;
                    }
                };
                match received {
                    Ok((id, req)) => {
                        counter.received(&id.writer_gid, id.sequence_number);
                        let (tx, rx) = tokio::sync::oneshot::channel();
                        match queue.try_send(make(req, tx)) {
                            Ok(()) => {}
                            Err(tokio::sync::mpsc::error::TrySendError::Full(_)) => {
                                counter.refused();
                                continue;
                            }
                            Err(tokio::sync::mpsc::error::TrySendError::Closed(_)) => return,
                        }
                        let (server, dp, reply_topic, resolved, log) = (
                            Arc::clone(&server),
                            dp.clone(),
                            reply_topic.clone(),
                            resolved.clone(),
                            log.clone(),
                        );
                        tokio::spawn(async move {
                            let Ok(resp) = rx.await else { return };
                            match client_reader_ready(
                                &dp,
                                &reply_topic,
                                id.writer_gid.into(),
                                cyclone,
                            )
                            .await
                            {
                                ReplyReader::Ready => {}
                                ReplyReader::Unmatched => log.throttled(
                                    true,
                                    ("unmatched reply reader", "service"),
                                    format!(
                                        "{resolved}: the client's reply reader is not matched \
                                         after {REPLY_MATCH_WAIT:?}: replying anyway (it may not \
                                         arrive)"
                                    ),
                                ),
                                ReplyReader::Unacknowledged => log.throttled(
                                    true,
                                    ("unacknowledged reply reader", "service"),
                                    format!(
                                        "{resolved}: the client's reply reader is matched but has \
                                         not answered a HEARTBEAT after {REPLY_MATCH_WAIT:?}: \
                                         replying anyway (a volatile Cyclone DDS reader drops a \
                                         reply that its first HEARTBEAT announces)"
                                    ),
                                ),
                            }
                            if let Err(e) = server.async_send_response(id, resp).await {
                                log.throttled(
                                    true,
                                    ("reply not sent", "service"),
                                    format!("{resolved}: reply not sent: {e:?}"),
                                );
                            }
                        });
                    }
                    Err(e) => {
                        log.throttled(
                            true,
                            ("request skipped", "service"),
                            format!("{resolved}: request skipped: {e}"),
                        );
                        // A reader that keeps failing must not spin a core.
                        tokio::time::sleep(std::time::Duration::from_millis(10)).await;
                    }
                }
            }
        });
        Ok(())
    }
}

/// Longest wait for a client's reply reader before a reply is sent (see
/// [`client_reader_ready`]).
const REPLY_MATCH_WAIT: std::time::Duration = std::time::Duration::from_secs(1);

/// What [`client_reader_ready`] found of the reader a reply is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ReplyReader {
    /// Matched and, if reliable, it has acknowledged at least once: a reply written now is
    /// taken.
    Ready,
    /// Matched and reliable, but no ACKNACK from it yet.
    Unacknowledged,
    /// Not matched.
    Unmatched,
}

/// Whether the node's writer on `reply_topic` has matched the reader the reply is for, and that
/// reader has answered the writer, waiting for both up to [`REPLY_MATCH_WAIT`].
///
/// Matched: replies are volatile, and one written before the node has matched a fresh client's
/// reader (discovery runs behind the request, which the patched rustdds keeps) never reaches it.
/// rmw_fastrtps_cpp's servers wait the same way.
///
/// Answered (one ACKNACK, `acked_before > 0`): a volatile Cyclone DDS reader whose proxy writer
/// is new (a fresh client, or the first after the process's previous reader of the topic was
/// deleted: Cyclone then resets `have_seen_heartbeat`) takes the first HEARTBEAT it gets from a
/// non-Cyclone writer as a GAP up to and including that HEARTBEAT's lastSN, and acknowledges
/// them. rustdds announces a sample in a HEARTBEAT from the moment it is written, before its
/// DATA is sent; a reply written just as the writer matched the reader was thus announced by
/// the match's HEARTBEAT, silently dropped and acknowledged (issue 20.3: 2 calls of 4000, each
/// one whose first HEARTBEAT carried lastSN = the reply's number ahead of its DATA). The
/// writer's HEARTBEAT to a new reader goes out as it matches it, before any ACKNACK of the reader
/// is handled, so once the reader has acknowledged, the first HEARTBEAT it sees was built before
/// this reply was written. Costs a fresh client one round trip (Fast DDS answers after 5 ms).
/// Left: Cyclone also sends an ACKNACK before it has seen any HEARTBEAT; to a reply writer that
/// has never written (`last_seq` 0) rustdds sends no HEARTBEAT in answer, so a periodic one sent
/// between this reply's write and its DATA could still be that reader's first (not seen in
/// 8000 calls of the Cyclone test).
///
/// `client` is the request id's GUID. A Fast DDS client (rmw_fastrtps_cpp) puts its reply
/// reader's GUID there: that reader, exactly, must be matched. Other clients give their request
/// writer's GUID (Cyclone's mapping only its first 8 bytes): then a reader of the same
/// participant will do (the first 12 bytes, or 8 for `cyclone`), which is exact for a client
/// alone in its participant, as `ros2 service call` is.
async fn client_reader_ready(
    dp: &rustdds::DomainParticipant,
    reply_topic: &str,
    client: rustdds::GUID,
    cyclone: bool,
) -> ReplyReader {
    let id = client.to_bytes();
    let participant = if cyclone { 8 } else { 12 };
    let is_reader = client.entity_id.kind().is_reader();
    let deadline = tokio::time::Instant::now() + REPLY_MATCH_WAIT;
    loop {
        let mut found = ReplyReader::Unmatched;
        for l in dp
            .writers_on_topic(reply_topic)
            .into_iter()
            .filter_map(|w| dp.reader_lag(w))
            .flatten()
            .filter(|l| {
                l.reader == client
                    || (!is_reader && l.reader.to_bytes()[..participant] == id[..participant])
            })
        {
            if !l.reliable || i64::from(l.acked_before) > 0 {
                found = ReplyReader::Ready;
                break;
            }
            found = ReplyReader::Unacknowledged;
        }
        if found == ReplyReader::Ready || tokio::time::Instant::now() >= deadline {
            return found;
        }
        tokio::time::sleep(std::time::Duration::from_millis(2)).await;
    }
}

async fn shutdown_signal() {
    use tokio::signal::unix::{SignalKind, signal};
    match signal(SignalKind::terminate()) {
        Ok(mut term) => {
            tokio::select! {
                _ = tokio::signal::ctrl_c() => {}
                _ = term.recv() => {}
            }
        }
        Err(_) => {
            let _ = tokio::signal::ctrl_c().await;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_excitation_command_the_queue_refuses_changes_no_parameter() {
        let owner = ParameterOwner::new(Parameters::default());
        let (tx, _queue) = runner::command_queue();
        for _ in 0..runner::COMMAND_QUEUE_DEPTH {
            tx.send(Command::Stop).unwrap();
        }
        let r = update_excitation(&owner, &tx, |p| commands::amplitude(123.0, p));
        assert!(matches!(r, Err(Refused::Dropped(runner::QueueError::Full))));
        assert_eq!(owner.current(), Parameters::default());
        // A command it takes changes the owner's excitation with it.
        let (tx, _queue) = runner::command_queue();
        assert!(update_excitation(&owner, &tx, |p| commands::amplitude(123.0, p)).is_ok());
        assert_eq!(owner.current().excitation.amplitude, 123.0);
        // An invalid one changes nothing.
        let r = update_excitation(&owner, &tx, |p| commands::amplitude(f64::NAN, p));
        assert!(matches!(r, Err(Refused::Invalid(_))));
        assert_eq!(owner.current().excitation.amplitude, 123.0);
    }

    #[test]
    fn a_set_keeps_a_parameters_ros_type() {
        let p = Parameters::default();
        let e = check_ros_type(&p, "publish_rate", &ParameterValue::Integer(50)).unwrap_err();
        assert!(
            e.contains("`publish_rate` is a double") && e.contains("decimal point: 50.0"),
            "{e}"
        );
        assert!(check_ros_type(&p, "publish_rate", &ParameterValue::Double(50.0)).is_ok());
        let e =
            check_ros_type(&p, "publish_clock", &ParameterValue::String("yes".into())).unwrap_err();
        assert!(e.contains("`publish_clock` is a bool"), "{e}");
        // Names that are not ours are for the other checks to refuse or ros2-client to take.
        assert!(check_ros_type(&p, "use_sim_time", &ParameterValue::Integer(1)).is_ok());
    }

    #[test]
    fn parameter_sets_are_validated_like_a_file() {
        let p = Parameters::default();
        let ok = check_parameter_set(&p, "excitation.amplitude", &ParameterValue::Double(500.0))
            .unwrap();
        assert_eq!(ok.excitation.amplitude, 500.0);
        // An integer for a double is the number, as in a file.
        assert!(
            check_parameter_set(&p, "excitation.amplitude", &ParameterValue::Integer(500)).is_ok()
        );
        let e = check_parameter_set(&p, "blade.mass", &ParameterValue::Double(-1.0)).unwrap_err();
        assert!(e.contains("blade.mass") && e.contains("> 0"), "{e}");
        let e = check_parameter_set(&p, "disc.speed", &ParameterValue::Double(300.0)).unwrap_err();
        assert!(e.contains("disc_speed_cmd"), "{e}");
        let e = check_parameter_set(&p, "blade.mas", &ParameterValue::Double(1.0)).unwrap_err();
        assert!(e.contains("did you mean `blade.mass`"), "{e}");
        let e = check_parameter_set(&p, "blade.mass", &ParameterValue::String("heavy".into()))
            .unwrap_err();
        assert!(e.contains("wrong type"), "{e}");
        // Setting a fixed parameter to the value it has is no change (and is how declaring looks).
        assert!(check_parameter_set(&p, "integration.step", &ParameterValue::Double(2e-5)).is_ok());
    }
}
