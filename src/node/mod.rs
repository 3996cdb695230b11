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
//!
//! On the bladed disc (`disc.blades` >= 2, `topics::Published::DISC`), `disc_state`
//! (`blade_dynamics/BladedDiscState`) and `disc_state_batch` (`BladedDiscStateBatch`) take
//! the place of `state`, `state_batch` and `contact_wrench`, and `joint_states` has 2N joints.
//!
//! | command topic | type | content |
//! |---|---|---|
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
mod config;
#[cfg(test)]
mod decode_fuzz;
mod endpoints;
pub(crate) mod log;
pub mod msg;
pub(crate) mod owner;
mod parameter_bridge;
pub(crate) mod parameter_services;
pub(crate) mod reader_lag;
pub mod recorder;
pub(crate) mod refusals;
pub(crate) mod requests;
pub(crate) mod ros_args;
pub mod runner;
pub mod security;
mod serve;
pub(crate) mod services;
mod subscriptions;
pub(crate) mod type_description_service;

use crate::config::{ConfigError, ConfigErrors, Param, ParameterSet, Parameters, Value};
use crate::model::Excitation;
use crate::settings::Configuration;
use crate::topics::{self, Message, Published};
pub use crate::topics::{LATCHED_DEPTH, blade_state, blade_state_batch};
use futures::StreamExt;
use msg::{
    BladeState, BladeStateBatch, BladedDiscState, BladedDiscStateBatch, Clock, DdsTypeName,
    DiscSpeedCommand, ExcitationCommand, Float64, JointState, RosMessage, SimulationEvent,
    SimulationStats, WrenchStamped,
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

pub use config::NodeConfig;
use endpoints::*;
use parameter_bridge::*;
pub use parameter_bridge::{check_parameter_set, from_ros, to_ros};
use serve::*;
use subscriptions::*;

/// Default node name.
pub const NODE_NAME: &str = "blade_node";

/// Outputs queued between the simulation thread and the publisher, at most (a disc's large
/// batches queue fewer: `topics::output_queue_depth`).
pub const PUBLISHER_QUEUE_DEPTH: usize = 1024;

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
    let read_only = cfg.parameters.settings.control.read_only;
    let (cmd_tx, cmd_rx) = runner::command_queue();
    let (log_tx, log_rx) = log::Log::new();
    let (control_tx, mut control_rx) = tokio::sync::mpsc::channel::<Control>(CONTROL_QUEUE_DEPTH);

    let type_hashes = EndpointTypeHashes::default();
    let context = open_context(&cfg, &type_hashes)?;
    let mut node = context
        .new_node(
            NodeName::new(&cfg.namespace, &cfg.name).map_err(dds)?,
            node_options(&cfg.parameters),
        )
        .map_err(dds)?;

    let dp = context.domain_participant();
    let publishers = Publishers::create(&mut node, &cfg)?;
    // The node's writers whose readers' lag is watched (`reader_lag`): every topic's.
    let watched: Vec<(String, rustdds::GUID)> = Published::ALL
        .into_iter()
        .filter_map(|t| Some((cfg.resolve(t.spec().name), publishers.guid(t)?)))
        .collect();
    let mapping = services::service_mapping(std::env::var("RMW_IMPLEMENTATION").ok().as_deref());
    let (param_tx, mut param_rx) = tokio::sync::mpsc::channel::<ParameterRequest>(64);
    let (type_tx, mut type_rx) = tokio::sync::mpsc::channel(16);
    Services {
        node: &mut node,
        dp: &dp,
        cfg: &cfg,
        mapping,
        log: &log_tx,
        type_hashes: &type_hashes,
    }
    .serve_all(&control_tx, &param_tx, &type_tx)?;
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
        Published::of(&cfg.parameters),
        crate::bag::node_topics(Published::of(&cfg.parameters), |n| cfg.resolve(n)),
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
        .settings
        .record
        .enabled
        .then(|| controller.open_recording());
    // The simulation thread and the publisher.
    // 1024 outputs, fewer for a disc's large batches (a bounded memory when the publisher
    // falls behind: paced, the simulation then drops and counts).
    let (out_tx, out_rx) = tokio::sync::mpsc::channel::<Output>(topics::output_queue_depth(
        &cfg.parameters,
        PUBLISHER_QUEUE_DEPTH,
    ));
    let params = cfg.parameters.clone();
    let sim_thread = std::thread::Builder::new()
        .name("blade_sim".into())
        .spawn(move || runner::run(params, cmd_rx, out_tx))
        .map_err(|e| StartError::Dds(e.to_string()))?;
    let publish_task = spawn_publisher(
        out_rx,
        publishers,
        log_tx.clone(),
        Arc::clone(&shared),
        cmd_tx.clone(),
    );
    let log_task = spawn_log_task(log_rx, log_tx.clone(), logger);
    log_start(&cfg, &log_tx);
    if let Some(opened) = initial_recording {
        let _ = controller.complete_recording(opened).await;
    }
    let fqn = cfg.fqn();
    let host = NodeParameters {
        node: &node,
        owner: &shared,
        commands: &cmd_tx,
        control: &control_tx,
        log: &log_tx,
        fqn: &fqn,
        record_dir: &cfg.record_dir,
    };
    let queues = Queues {
        control: &mut control_rx,
        types: &mut type_rx,
        params: &mut param_rx,
    };
    serve_until_shutdown(&host, &mut controller, queues, &watched, &dp).await;
    shut_down(
        controller,
        &cmd_tx,
        sim_thread,
        publish_task,
        log_tx,
        log_task,
    )
    .await;
    Ok(())
}

/// The node's shutdown, in order: the recording finished first (so that a bag is complete on
/// SIGINT and SIGTERM; a second signal, or a minute with a disk that does not answer, ends the
/// wait), the simulation thread stopped, the publisher drained, the last lines logged.
async fn shut_down(
    mut controller: services::Controller,
    cmd_tx: &runner::CommandSender,
    sim_thread: std::thread::JoinHandle<()>,
    publish_task: tokio::task::JoinHandle<()>,
    log_tx: log::Log,
    log_task: tokio::task::JoinHandle<()>,
) {
    log_tx.send(false, "shutting down".into());
    tokio::select! {
        _ = controller.shutdown() => {}
        _ = shutdown_signal() => {
            log_tx.send(true, "second signal: exiting without finishing the recording".into());
        }
        _ = tokio::time::sleep(std::time::Duration::from_secs(60)) => {
            log_tx.send(true, "the recording did not finish within 60 s: exiting".into());
        }
    }
    if !stop_simulation(cmd_tx, &sim_thread, &log_tx).await {
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        return;
    }
    if sim_thread.join().is_err() {
        log_tx.send(true, "the simulation thread had panicked".into());
    }
    let _ = publish_task.await;
    drop(log_tx);
    tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    log_task.abort();
}

/// The main loop's queues: the controller's requests, the type descriptions' and the parameter
/// services'.
struct Queues<'a> {
    control: &'a mut tokio::sync::mpsc::Receiver<Control>,
    types: &'a mut tokio::sync::mpsc::Receiver<serve::TypeDescriptionRequest>,
    params: &'a mut tokio::sync::mpsc::Receiver<ParameterRequest>,
}

/// The main loop, until SIGINT, SIGTERM or SetSimulationState QUITTING: each request of
/// `queues` as it comes (the controller's by `controller`, the parameters' through `host`), the
/// owner's parameters mirrored into ros2-client's store, the lag of the readers of `watched`
/// (topic, writer) every second, and every 200 ms a recorder that ended by itself (a write
/// error).
async fn serve_until_shutdown(
    host: &NodeParameters<'_>,
    controller: &mut services::Controller,
    queues: Queues<'_>,
    watched: &[(String, rustdds::GUID)],
    dp: &rustdds::DomainParticipant,
) {
    let mut shutdown = Box::pin(shutdown_signal());
    let mut poll = tokio::time::interval(std::time::Duration::from_millis(200));
    let mut lag_poll = tokio::time::interval(std::time::Duration::from_secs(1));
    let mut lag_monitor = reader_lag::LagMonitor::default();
    loop {
        tokio::select! {
            _ = &mut shutdown => break,
            Some(c) = queues.control.recv() => {
                if controller.handle(c).await.quit {
                    break;
                }
            }
            Some((request, answer)) = queues.types.recv() => {
                let _ = answer.send(type_description_service::answer(&request));
            }
            Some(r) = queues.params.recv() => parameter_services::handle(host, r),
            _ = host.owner.changed() => sync_parameters(host.node, host.owner),
            _ = lag_poll.tick() => {
                for (topic, writer) in watched {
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
                        host.log.send(true, w);
                    }
                }
            }
            _ = poll.tick() => {
                // A recorder that ended by itself (a write error) is reported.
                controller.poll_recorder();
            }
        }
    }
}

/// The DDS context: with DDS Security from the enclave's keystore when it is on
/// (`security::Decision::Secure`), plain otherwise; either way its endpoints announce the type
/// hashes of `type_hashes`.
fn open_context(cfg: &NodeConfig, type_hashes: &EndpointTypeHashes) -> Result<Context, StartError> {
    match &cfg.security {
        security::Decision::Secure(enclave) => {
            security::secured_context(cfg.domain_id, &enclave.dir, type_hashes.for_ros2_client())
                .map_err(|e| {
                    StartError::Security(format!(
                        "enclave {} in {}: {e}",
                        enclave.name,
                        enclave.dir.display()
                    ))
                })
        }
        _ => Context::with_options(
            ContextOptions::new()
                .domain_id(cfg.domain_id)
                .type_hashes(type_hashes.for_ros2_client()),
        )
        .map_err(dds),
    }
}

/// ros2-client's node options: `/rosout` on, its own parameter services off (the node serves
/// them, `parameter_services`), and every parameter declared with its value in `p`. Its store
/// mirrors the owner's parameters (`sync_parameters`): no validator or set action of its own,
/// since every set goes through the owner first (`NodeParameters`).
fn node_options(p: &Configuration) -> NodeOptions {
    let mut options = NodeOptions::new()
        .enable_rosout(true)
        .start_parameter_services(false);
    for spec in Configuration::params() {
        options = options.declare_parameter(spec.name, to_ros(&spec.value_in(p)));
    }
    options
}

/// The task that publishes the simulation thread's outputs (its log lines go to `publish_log`).
/// As fast as possible, the publisher sets the pace: a write that would block is retried (for
/// up to a second) while the simulation waits on the full queue; paced, it is not retried. An
/// output not delivered either way counts in `stats.dropped_samples` (through `undelivered`).
fn spawn_publisher(
    mut out_rx: tokio::sync::mpsc::Receiver<Output>,
    publishers: Publishers,
    publish_log: log::Log,
    pace_params: Arc<ParameterOwner>,
    undelivered: runner::CommandSender,
) -> tokio::task::JoinHandle<()> {
    tokio::spawn(async move {
        let mut failures = 0u64;
        while let Some(o) = out_rx.recv().await {
            if let Output::Log(level, text) = o {
                publish_log.at(level, text);
                continue;
            }
            let as_fast_as_possible = pace_params.lock().settings.node.real_time_factor <= 0.0;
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
    })
}

/// The task that writes the node's log lines to `/rosout` (through `logger`) and stderr,
/// throttled (`log::Throttle`), with what was held back, the lines dropped (counted by
/// `log_counts`) and the datagrams refused (`refusals`) every `log::THROTTLE_PERIOD`.
fn spawn_log_task(
    mut log_rx: tokio::sync::mpsc::Receiver<log::LogLine>,
    log_counts: log::Log,
    logger: ros2_client::NodeLoggingHandle,
) -> tokio::task::JoinHandle<()> {
    tokio::spawn(async move {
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
    })
}

/// The start-up lines: who, what and where, and whether DDS Security is on.
fn log_start(cfg: &NodeConfig, log: &log::Log) {
    let p = &cfg.parameters;
    log.send(
        false,
        format!(
            "started {}: {}disc {} to {} rad/s, F0 = {} N, real_time_factor {}, publish_rate {} Hz, domain {}",
            if cfg.namespace == "/" { format!("/{}", cfg.name) } else { format!("{}/{}", cfg.namespace, cfg.name) },
            if p.physics.bladed_disc_on() {
                format!(
                    "the bladed disc of {} blades (disc_state, disc_state_batch), nodal diameter {}; ",
                    p.physics.disc.blades,
                    p.physics.nodal_diameter().unwrap_or(0)
                )
            } else {
                String::new()
            },
            p.physics.disc.profile.name(),
            p.physics.disc.speed,
            p.physics.excitation.amplitude,
            p.settings.node.real_time_factor,
            p.settings.node.publish_rate,
            cfg.domain_id
        ),
    );

    match &cfg.security {
        security::Decision::Off => {}
        security::Decision::Unsecured(why) => log.send(
            true,
            format!("DDS Security is NOT on (ROS_SECURITY_STRATEGY is Permissive): {why}"),
        ),
        security::Decision::Secure(e) => {
            log.send(
                false,
                format!(
                    "DDS Security on: enclave {} ({}), strategy {}",
                    e.name,
                    e.dir.display(),
                    if e.enforce { "Enforce" } else { "Permissive" }
                ),
            );
            if e.has_crl {
                log.send(
                    true,
                    format!(
                        "{}/crl.pem is not used: rustdds reads no certificate revocation list",
                        e.dir.display()
                    ),
                );
            }
        }
    }
}

/// Stops the simulation thread: the stop is queued without waiting (a simulation thread that
/// takes no commands must not hold the node), and the thread is given
/// [`SIMULATION_STOP_PATIENCE`]: one stuck inside a step, or ended by a panic, cannot keep the
/// node from exiting. False if it did not finish, said on `log`.
async fn stop_simulation(
    cmd_tx: &runner::CommandSender,
    sim_thread: &std::thread::JoinHandle<()>,
    log: &log::Log,
) -> bool {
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
        log.send(
            true,
            format!(
                "the simulation thread did not stop within {} s: exiting without it",
                SIMULATION_STOP_PATIENCE.as_secs()
            ),
        );
        return false;
    }
    true
}

/// How long the node waits at shutdown for the simulation thread to take its stop.
const SIMULATION_STOP_PATIENCE: std::time::Duration = std::time::Duration::from_secs(5);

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
        let owner = ParameterOwner::new(Configuration::default());
        let (tx, _queue) = runner::command_queue();
        for _ in 0..runner::COMMAND_QUEUE_DEPTH {
            tx.send(Command::Stop).unwrap();
        }
        let r = update_excitation(&owner, &tx, |p| commands::amplitude(123.0, p));
        assert!(matches!(r, Err(Refused::Dropped(runner::QueueError::Full))));
        assert_eq!(owner.current(), Configuration::default());
        // A command it takes changes the owner's excitation with it.
        let (tx, _queue) = runner::command_queue();
        assert!(update_excitation(&owner, &tx, |p| commands::amplitude(123.0, p)).is_ok());
        assert_eq!(owner.current().physics.excitation.amplitude, 123.0);
        // An invalid one changes nothing.
        let r = update_excitation(&owner, &tx, |p| commands::amplitude(f64::NAN, p));
        assert!(matches!(r, Err(Refused::Invalid(_))));
        assert_eq!(owner.current().physics.excitation.amplitude, 123.0);
    }

    #[test]
    fn a_set_keeps_a_parameters_ros_type() {
        let p = Configuration::default();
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
        let p = Configuration::default();
        let ok = check_parameter_set(&p, "excitation.amplitude", &ParameterValue::Double(500.0))
            .unwrap();
        assert_eq!(ok.physics.excitation.amplitude, 500.0);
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
