//! DDS Security (SROS2): a node started with `ROS_SECURITY_ENABLE=true` and an enclave of a
//! keystore laid out by `launch_scripts/keystore.sh` (as `ros2 security` lays one out) serves
//! the peers of its keystore and nobody else. The secured peers are ros2-client participants
//! of this test process (rustdds with its builtin security plugins): rclpy cannot be one here,
//! because the Kilted Fast DDS wheels are built without security, and neither can the
//! cyclonedds wheel (no security plugins in it). rclpy is here as the peer without a keystore.
//! Runs in a private network namespace (see node_wire.rs).

use blade_dynamics::node::msg::{
    BladeState, DdsTypeName, Float64, RosService, Trigger, TriggerRequest, TriggerResponse,
};
use blade_dynamics::node::security;
use futures::StreamExt;
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile,
};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output};
use std::time::Duration;

mod common;
use common::{ROOT, exclusive, inside_netns, text};

/// `launch_scripts/keystore.sh ARGS`, which must succeed.
fn keystore(args: &[&str]) {
    let out = Command::new(Path::new(ROOT).join("launch_scripts/keystore.sh"))
        .args(args)
        .output()
        .expect("keystore.sh runs");
    assert!(
        out.status.success(),
        "keystore.sh {args:?}: {}",
        text(&out.stderr)
    );
}

/// A keystore in `dir` with the given enclaves.
fn keystore_with(dir: &Path, enclaves: &[&str]) -> PathBuf {
    let ks = dir.to_str().unwrap();
    keystore(&["create_keystore", ks]);
    for e in enclaves {
        keystore(&["create_enclave", ks, e]);
    }
    dir.to_path_buf()
}

/// A keystore in `dir/keystore` with the node's enclave and `/lab/peer`, and the path of the
/// node's log.
fn node_keystore(dir: &Path) -> (PathBuf, PathBuf) {
    let ks = keystore_with(
        &dir.join("keystore"),
        &["/blade_dynamics/blade_node", "/lab/peer"],
    );
    (ks, dir.join("node.log"))
}

/// A ros2-client node of this process: secured with the enclave in `enclave` (a directory of
/// a keystore), or not secured at all.
fn peer_node(domain: u16, enclave: Option<&Path>, name: &str) -> Node {
    let context = match enclave {
        Some(dir) => security::secured_context(domain, dir, std::sync::Arc::new(|_: &str| None))
            .expect("a secured participant"),
        None => Context::with_options(ContextOptions::new().domain_id(domain)).unwrap(),
    };
    // No rosout and no parameter services: a subscribe-only enclave may not write rt/rosout or
    // rr/* (launch_scripts/keystore.sh).
    context
        .new_node(
            NodeName::new("/", name).unwrap(),
            NodeOptions::new()
                .enable_rosout(false)
                .start_parameter_services(false),
        )
        .unwrap()
}

/// A writer of `/rosout` (which would let it log as any node), or why the peer's own DDS
/// refused it one.
fn rosout_writer(node: &mut Node) -> Result<(), String> {
    let topic = node
        .create_topic(
            &Name::new("/", "rosout").unwrap(),
            MessageTypeName::new("rcl_interfaces", "Log"),
            &qos(),
        )
        .unwrap();
    node.create_publisher::<ros2_client::log::Log>(&topic, None)
        .map(|_| ())
        .map_err(|e| format!("{e:?}"))
}

/// A writer of the replies of the node's `/pause` (which would let it answer as the node), or
/// why the peer's own DDS refused it one: a server of `/pause` writes `rr/pauseReply`.
fn pause_server(node: &mut Node) -> Result<(), String> {
    node.create_server::<TriggerRequest, TriggerResponse>(
        ros2_client::ServiceMapping::Enhanced,
        &Name::new("/", "pause").unwrap(),
        &Trigger::type_name(),
        qos(),
        qos(),
    )
    .map(|_| ())
    .map_err(|e| format!("{e:?}"))
}

fn qos() -> QosProfile {
    QosProfile::publisher_default().history(ros2_client::qos::History::KeepLast { depth: 10 })
}

/// A subscription of the node's `state`.
fn state_subscription(node: &mut Node) -> ros2_client::Subscription<BladeState> {
    let topic = node
        .create_topic(
            &Name::new("/", "state").unwrap(),
            BladeState::type_name(),
            &qos(),
        )
        .unwrap();
    node.create_subscription::<BladeState>(&topic, None)
        .unwrap()
}

/// A writer of `disc_speed_cmd`, or why the peer's own DDS refused it one.
fn speed_writer(node: &mut Node) -> Result<ros2_client::Publisher<Float64>, String> {
    let topic = node
        .create_topic(
            &Name::new("/", "disc_speed_cmd").unwrap(),
            Float64::type_name(),
            &qos(),
        )
        .unwrap();
    node.create_publisher::<Float64>(&topic, None)
        .map_err(|e| format!("{e:?}"))
}

/// A client of the node's `/pause`, or why the peer's own DDS refused it one.
fn pause_client(
    node: &mut Node,
) -> Result<ros2_client::Client<TriggerRequest, TriggerResponse>, String> {
    node.create_client::<TriggerRequest, TriggerResponse>(
        ros2_client::ServiceMapping::Enhanced,
        &Name::new("/", "pause").unwrap(),
        &Trigger::type_name(),
        qos(),
        qos(),
    )
    .map_err(|e| format!("{e:?}"))
}

/// A child process (the node, a peer), killed if the test panics before it ends.
struct NodeProcess(Option<Child>);

impl Drop for NodeProcess {
    fn drop(&mut self) {
        if let Some(mut child) = self.0.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// `blade_node` with `env`, its stderr into `log`.
fn start_node(args: &[&str], env: &[(&str, &Path)], domain: u16, log: &Path) -> NodeProcess {
    start_node_limited(None, args, env, domain, log)
}

/// [`start_node`] under an address-space limit of `limit_kb` (`ulimit -v`), if given.
fn start_node_limited(
    limit_kb: Option<u64>,
    args: &[&str],
    env: &[(&str, &Path)],
    domain: u16,
    log: &Path,
) -> NodeProcess {
    let node = env!("CARGO_BIN_EXE_blade_node");
    let mut command = match limit_kb {
        None => Command::new(node),
        Some(kb) => {
            let mut c = Command::new("bash");
            c.args(["-c", &format!("ulimit -v {kb}; exec \"$0\" \"$@\""), node]);
            c
        }
    };
    let child = command
        .args(args)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .envs(env.iter().map(|(k, v)| (*k, v.as_os_str())))
        .stdout(std::process::Stdio::null())
        .stderr(std::fs::File::create(log).unwrap())
        .spawn()
        .expect("blade_node starts");
    NodeProcess(Some(child))
}

/// The node on enclave `/blade_dynamics/blade_node` of keystore `ks`, under Enforce, with the
/// ROS arguments `args`.
fn secured_node(ks: &Path, args: &[&str], domain: u16, log: &Path) -> NodeProcess {
    secured_node_limited(None, ks, args, domain, log)
}

/// [`secured_node`] under an address-space limit of `limit_kb`, if given.
fn secured_node_limited(
    limit_kb: Option<u64>,
    ks: &Path,
    args: &[&str],
    domain: u16,
    log: &Path,
) -> NodeProcess {
    let mut all = vec!["--ros-args", "--enclave", "/blade_dynamics/blade_node"];
    all.extend_from_slice(args);
    start_node_limited(
        limit_kb,
        &all,
        &[
            ("ROS_SECURITY_ENABLE", Path::new("true")),
            ("ROS_SECURITY_STRATEGY", Path::new("Enforce")),
            ("ROS_SECURITY_KEYSTORE", ks),
        ],
        domain,
        log,
    )
}

/// Stops the node with SIGINT; asserts that it exits 0 within 20 s (else kills it).
fn stop(mut node: NodeProcess, log: &Path) {
    let mut child = node.0.take().expect("running");
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let deadline = std::time::Instant::now() + Duration::from_secs(20);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break Some(status);
        }
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let node_log = std::fs::read_to_string(log).unwrap_or_default();
    assert!(
        status.is_some_and(|s| s.success()),
        "the node did not exit 0 within 20 s of SIGINT: {status:?}\n{node_log}"
    );
}

/// What a peer other than the trusted one got.
#[derive(Debug)]
struct Outcome {
    /// `state` samples received.
    received: usize,
    /// Its `disc_speed_cmd` writer, or why its own DDS refused it one.
    writer: Result<(), String>,
    /// Its `pause` client, or why its own DDS refused it one.
    client: Result<(), String>,
    /// Its `/rosout` writer, or why its own DDS refused it one.
    rosout: Result<(), String>,
    /// Its server of `/pause` (a writer of the node's replies), or why its own DDS refused it
    /// one.
    server: Result<(), String>,
}

/// Every 20 ms, commands `speed` on `disc_speed_cmd` and calls `pause` (where its own DDS
/// lets it), and counts the `state` samples it receives, until `done` fires.
async fn outsider(
    mut node: Node,
    speed: f64,
    mut done: tokio::sync::oneshot::Receiver<()>,
) -> Outcome {
    let state = state_subscription(&mut node);
    let (command, pause) = (speed_writer(&mut node), pause_client(&mut node));
    let (writer, client) = (
        command.as_ref().map(|_| ()).map_err(String::clone),
        pause.as_ref().map(|_| ()).map_err(String::clone),
    );
    let (rosout, server) = (rosout_writer(&mut node), pause_server(&mut node));
    tokio::spawn(node.spinner().unwrap().spin());
    let mut stream = Box::pin(state.async_stream());
    let mut tick = tokio::time::interval(Duration::from_millis(20));
    let mut received = 0;
    loop {
        tokio::select! {
            _ = &mut done => return Outcome { received, writer, client, rosout, server },
            Some(_) = stream.next() => received += 1,
            _ = tick.tick() => {
                if let Ok(c) = &command {
                    let _ = c.publish(Float64 { data: speed });
                }
                if let Ok(p) = &pause {
                    let _ = p.send_request(TriggerRequest::default());
                }
            }
        }
    }
}

/// The node on an enclave of keystore A. A peer of keystore A reads `state`, its
/// `disc_speed_cmd` moves the disc and its `pause` is answered. All the while, two others
/// command other speeds and call `pause` every 20 ms, and listen: a peer with no security
/// receives no sample; a subscribe-only peer of keystore A (`keystore.sh create_enclave …
/// --subscribe-only`) receives the samples, but its own DDS refuses it the command writer and
/// the service client. And rclpy on Fast DDS, with no keystore, does the same and hears
/// nothing: no sample, no `/rosout` line, no service reply, not even the node in its graph.
/// Nothing any of them commands takes effect: the disc holds its speed until the trusted
/// peer's command and then that one, the excitation stays, and the stream never pauses.
/// (A peer of another CA is in the next test: joining together with these, it made rustdds
/// leave one of the legitimate peers without data in 3 of 11 runs; see docs/node.md.)
#[test]
fn a_secured_node_serves_its_keystores_peers_and_nobody_else() {
    if !inside_netns("a_secured_node_serves_its_keystores_peers_and_nobody_else") {
        return;
    }
    let _dds = exclusive();
    const DOMAIN: u16 = 90;
    let dir = tempfile::tempdir().unwrap();
    let (ks, log) = node_keystore(dir.path());
    keystore(&[
        "create_enclave",
        ks.to_str().unwrap(),
        "/lab/monitor",
        "--subscribe-only",
    ]);
    let child = secured_node(
        &ks,
        &["-p", "disc.profile:=constant", "-p", "disc.ramp_time:=0.5"],
        DOMAIN,
        &log,
    );
    // rclpy on Fast DDS with no keystore (the user's peer), commanding and calling `pause`
    // through the whole run below.
    common::require_python("rclpy, rmw_fastrtps_cpp, blade_dynamics.msg");
    let stop_file = dir.path().join("rclpy.stop");
    let mut rclpy = Command::new("python3")
        .arg(Path::new(ROOT).join("tests/rclpy/peer.py"))
        .args(["outsider", "60"])
        .env("BLADE_STOP_FILE", &stop_file)
        .env("ROS_DOMAIN_ID", DOMAIN.to_string())
        .env("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("python3 runs");
    let mut peer_err = std::io::BufReader::new(rclpy.stderr.take().unwrap());
    let mut line = String::new();
    while !line.contains("publishing") {
        line.clear();
        if std::io::BufRead::read_line(&mut peer_err, &mut line).unwrap() == 0 {
            panic!("the rclpy peer ended before publishing");
        }
    }
    // The rest of its stderr, read so that it never blocks on a full pipe.
    let peer_err = std::thread::spawn(move || {
        let mut rest = String::new();
        let _ = std::io::Read::read_to_string(&mut peer_err, &mut rest);
        rest
    });
    let mut rclpy = NodeProcess(Some(rclpy));
    let rt = tokio::runtime::Runtime::new().unwrap();
    let result = rt.block_on(async {
        let (stop_stranger, stranger_done) = tokio::sync::oneshot::channel();
        let (stop_monitor, monitor_done) = tokio::sync::oneshot::channel();
        let monitor = tokio::spawn(outsider(
            peer_node(DOMAIN, Some(&ks.join("enclaves/lab/monitor")), "monitor"),
            150.0,
            monitor_done,
        ));
        let stranger = tokio::spawn(outsider(
            peer_node(DOMAIN, None, "stranger"),
            50.0,
            stranger_done,
        ));
        let mut node = peer_node(DOMAIN, Some(&ks.join("enclaves/lab/peer")), "peer");
        let state = state_subscription(&mut node);
        let command = speed_writer(&mut node).expect("the peer may command");
        let pause = pause_client(&mut node).expect("the peer may call pause");
        tokio::spawn(node.spinner().unwrap().spin());
        let mut stream = Box::pin(state.async_stream());
        let mut next = async || -> BladeState {
            tokio::time::timeout(Duration::from_secs(30), stream.next())
                .await
                .expect("a state sample within 30 s")
                .expect("the stream is open")
                .expect("a state sample")
                .0
        };
        // 2 s of the constant disc speed, with the outsiders commanding all the while.
        let phases = async {
            let first = next().await;
            let mut before = vec![first.disc_speed];
            let mut force = vec![first.excitation_force];
            loop {
                let s = next().await;
                before.push(s.disc_speed);
                force.push(s.excitation_force);
                if s.header.stamp.seconds() >= first.header.stamp.seconds() + 2.0 {
                    break;
                }
            }
            // The peer's command, repeated until the disc follows it (until its writer is matched).
            let mut after = Vec::new();
            loop {
                command.publish(Float64 { data: 300.0 }).unwrap();
                let s = next().await;
                force.push(s.excitation_force);
                if s.disc_speed != first.disc_speed {
                    after.push(s.disc_speed);
                    break;
                }
                before.push(s.disc_speed);
            }
            while after.last() != Some(&300.0) {
                let s = next().await;
                after.push(s.disc_speed);
                force.push(s.excitation_force);
            }
            // 1 s more at the commanded speed.
            for _ in 0..100 {
                let s = next().await;
                after.push(s.disc_speed);
                force.push(s.excitation_force);
            }
            (first.disc_speed, before, after, force)
        };
        let (speed, before, after, force) = tokio::time::timeout(Duration::from_secs(90), phases)
            .await
            .expect("the trusted peer's phases within 90 s");
        // The outsiders stop only now: they commanded through every phase.
        std::fs::write(&stop_file, "").unwrap();
        // The trusted peer's own call is answered.
        tokio::time::timeout(Duration::from_secs(20), pause.wait_for_service(&node))
            .await
            .expect("the trusted peer finds /pause within 20 s");
        let paused = tokio::time::timeout(
            Duration::from_secs(20),
            pause.async_call_service(TriggerRequest::default()),
        )
        .await
        .expect("the trusted peer's pause answered within 20 s")
        .expect("a pause reply");
        let _ = stop_stranger.send(());
        let _ = stop_monitor.send(());
        (
            speed,
            before,
            after,
            force,
            paused,
            stranger.await.unwrap(),
            monitor.await.unwrap(),
        )
    });
    let rclpy = rclpy.0.take().unwrap().wait_with_output().unwrap();
    let rclpy_err = peer_err.join().unwrap();
    stop(child, &log);
    let node_log = std::fs::read_to_string(&log).unwrap();
    assert!(
        rclpy.status.success(),
        "rclpy peer: {}\n{rclpy_err}",
        rclpy.status
    );
    let heard: serde_json::Value = serde_json::from_slice(&rclpy.stdout).unwrap();
    assert!(heard["sent"].as_u64().unwrap() > 100, "{heard}");
    assert_eq!(
        heard["stopped_by_file"], true,
        "rclpy stopped commanding before the trusted peer was done: {heard}"
    );
    assert_eq!(
        (&heard["state"], &heard["rosout"], &heard["pause_replies"]),
        (&0.into(), &0.into(), &0.into()),
        "what rclpy with no keystore heard of the node: {heard}"
    );
    assert!(
        !heard["nodes"].to_string().contains("blade_node"),
        "rclpy with no keystore sees the node: {heard}"
    );
    let (speed, before, after, force, paused, stranger, monitor) = result;
    assert_eq!(
        speed, 600.0,
        "the configured disc speed (disc.speed) at the first sample"
    );
    assert!(paused.success, "the trusted peer's pause: {paused:?}");
    // F0 = 400 N throughout: the excitation of 0 N that rclpy commanded never took effect.
    let peaks = force
        .chunks_exact(50)
        .map(|c| c.iter().fold(0.0f64, |m, f| m.max(f.abs())));
    assert!(
        peaks.clone().all(|p| p > 300.0),
        "the excitation force fell: 0.5 s peaks {:?}",
        peaks.collect::<Vec<_>>()
    );
    assert!(
        node_log.contains("DDS Security on: enclave /blade_dynamics/blade_node"),
        "{node_log}"
    );
    assert!(before.len() > 150, "{} samples before", before.len());
    assert!(
        before.iter().all(|s| *s == speed),
        "the disc speed moved before the peer's command: {before:?}"
    );
    assert!(
        after
            .windows(2)
            .all(|w| (w[1] - w[0]) * (300.0 - speed) >= 0.0)
            && after.ends_with(&[300.0; 100]),
        "the disc did not follow the peer's command alone: {after:?}"
    );
    assert_eq!(stranger.received, 0, "an unsecured peer: {stranger:?}");
    assert!(
        stranger.writer.is_ok() && stranger.client.is_ok(),
        "an unsecured peer could not even try: {stranger:?}"
    );
    assert!(monitor.received > 100, "a subscribe-only peer: {monitor:?}");
    // Nor may it speak for the node: no /rosout line, no reply (issue 19.7: 133 forged lines
    // as blade_node reached a trusted subscriber).
    for refused in [
        &monitor.writer,
        &monitor.client,
        &monitor.rosout,
        &monitor.server,
    ] {
        assert!(
            refused
                .as_ref()
                .is_err_and(|e| e.to_lowercase().contains("not allowed by security")),
            "a subscribe-only peer's writers, client and server: {monitor:?}"
        );
    }
}

/// A peer whose certificate and permissions come from another keystore's CA, under the same
/// enclave name as a real peer, commands 100 rad/s on `disc_speed_cmd` and calls `pause` every
/// 20 ms for 4 s, and receives no sample. The node accepts none of it: it logs no accepted
/// command, and a peer of its keystore that joins once the other has left finds the disc at
/// its 600 rad/s and the simulation running (a paused node publishes nothing, and its clock
/// would stand near the start).
#[test]
fn a_peer_of_another_ca_neither_reads_nor_commands() {
    if !inside_netns("a_peer_of_another_ca_neither_reads_nor_commands") {
        return;
    }
    let _dds = exclusive();
    const DOMAIN: u16 = 92;
    let dir = tempfile::tempdir().unwrap();
    let (ks, log) = node_keystore(dir.path());
    let other = keystore_with(&dir.path().join("other"), &["/lab/peer"]);
    let child = secured_node(&ks, &["-p", "disc.profile:=constant"], DOMAIN, &log);
    // The other CA's peer, in a runtime of its own: dropped, it leaves the domain.
    let impostor = tokio::runtime::Runtime::new().unwrap().block_on(async {
        let (stop, done) = tokio::sync::oneshot::channel();
        let impostor = tokio::spawn(outsider(
            peer_node(DOMAIN, Some(&other.join("enclaves/lab/peer")), "impostor"),
            100.0,
            done,
        ));
        tokio::time::sleep(Duration::from_secs(4)).await;
        let _ = stop.send(());
        impostor.await.unwrap()
    });
    let sample = tokio::runtime::Runtime::new().unwrap().block_on(async {
        let mut node = peer_node(DOMAIN, Some(&ks.join("enclaves/lab/peer")), "peer");
        let state = state_subscription(&mut node);
        tokio::spawn(node.spinner().unwrap().spin());
        let mut stream = Box::pin(state.async_stream());
        tokio::time::timeout(Duration::from_secs(30), stream.next())
            .await
            .expect("the node's peer gets a state sample within 30 s: it is not paused")
            .expect("the stream is open")
            .expect("a state sample")
            .0
    });
    stop(child, &log);
    let node_log = std::fs::read_to_string(&log).unwrap();
    assert!(
        node_log.contains("DDS Security on: enclave /blade_dynamics/blade_node"),
        "{node_log}"
    );
    assert_eq!(impostor.received, 0, "another CA's peer: {impostor:?}");
    assert!(
        impostor.writer.is_ok() && impostor.client.is_ok(),
        "another CA's peer could not even try: {impostor:?}"
    );
    assert!(
        !node_log.contains("accepted"),
        "the node took a command of another CA's peer:\n{node_log}"
    );
    assert_eq!(sample.disc_speed, 600.0, "{sample:?}");
    assert!(
        sample.header.stamp.seconds() > 3.5,
        "the simulation stood still: {sample:?}"
    );
}

/// Under `ROS_SECURITY_STRATEGY=Enforce` a node whose enclave is missing, incomplete, has a
/// certificate that does not parse, or permissions that do not allow the node its own topics
/// does not start (exit status 2, saying which enclave and what is wrong); a bad
/// enclave name is refused with what is allowed; and under Permissive a missing enclave starts
/// the node unsecured, with a warning that says so.
#[test]
fn a_node_without_a_usable_enclave_refuses_to_start_or_warns_that_it_is_unsecured() {
    if !inside_netns(
        "a_node_without_a_usable_enclave_refuses_to_start_or_warns_that_it_is_unsecured",
    ) {
        return;
    }
    let _dds = exclusive();
    const DOMAIN: u16 = 91;
    let dir = tempfile::tempdir().unwrap();
    let ks = keystore_with(&dir.path().join("keystore"), &["/broken", "/half"]);
    std::fs::write(ks.join("enclaves/broken/cert.pem"), "not a certificate\n").unwrap();
    std::fs::remove_file(ks.join("enclaves/half/permissions.p7s")).unwrap();
    keystore(&[
        "create_enclave",
        ks.to_str().unwrap(),
        "/denied",
        "--subscribe-only",
    ]);
    // A node that starts after all is killed after 20 s (and fails the exit status check).
    let run = |enclave: &str, strategy: &str| -> Output {
        let child = Command::new("timeout")
            .args(["-s", "KILL", "20"])
            .arg(env!("CARGO_BIN_EXE_blade_node"))
            .args(["--ros-args", "--enclave", enclave])
            .env("ROS_DOMAIN_ID", DOMAIN.to_string())
            .env("ROS_SECURITY_ENABLE", "true")
            .env("ROS_SECURITY_STRATEGY", strategy)
            .env("ROS_SECURITY_KEYSTORE", &ks)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("blade_node runs");
        child.wait_with_output().unwrap()
    };
    for (enclave, says) in [
        ("/nowhere", "there is no enclave /nowhere in keystore"),
        ("/half", "lacks permissions.p7s"),
        ("/broken", "enclave /broken in"),
        (
            "/denied",
            "the enclave's permissions do not allow this node's topics",
        ),
        (
            "/../etc",
            "not an enclave name; allowed: an absolute ROS name",
        ),
    ] {
        let out = run(enclave, "Enforce");
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{enclave}: {err}");
        assert!(
            err.starts_with("blade_node: DDS Security: ") && err.contains(says),
            "{enclave}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        eprintln!("{enclave}: {err}");
    }
    // Permissive: starts unsecured and says why.
    let log = dir.path().join("permissive.log");
    let child = start_node(
        &["--ros-args", "--enclave", "/nowhere"],
        &[
            ("ROS_SECURITY_ENABLE", Path::new("true")),
            ("ROS_SECURITY_KEYSTORE", &ks),
        ],
        DOMAIN,
        &log,
    );
    let deadline = std::time::Instant::now() + Duration::from_secs(20);
    let warning = "[WARN] DDS Security is NOT on (ROS_SECURITY_STRATEGY is Permissive): there is no enclave /nowhere";
    while !std::fs::read_to_string(&log).unwrap().contains(warning)
        && std::time::Instant::now() < deadline
    {
        std::thread::sleep(Duration::from_millis(50));
    }
    stop(child, &log);
    let node_log = std::fs::read_to_string(&log).unwrap();
    assert!(node_log.contains(warning), "{node_log}");
}

/// One DATA_FRAG declaring a 4 GiB sample, sent to the SPDP reader of a node under DDS
/// Security in Enforce mode, from a GUID prefix that never authenticated: the SPDP reader takes
/// datagrams before any handshake, so this killed the secured node as it killed an open one
/// (issue 19.1). The node, under a 4 GiB address-space limit, lives on, its RSS within a few MB,
/// and a peer of its keystore that joins afterwards receives its `state`.
#[test]
fn a_secured_node_survives_a_4_gib_fragment_before_any_handshake() {
    if !inside_netns("a_secured_node_survives_a_4_gib_fragment_before_any_handshake") {
        return;
    }
    let _dds = exclusive();
    const DOMAIN: u16 = 93;
    let dir = tempfile::tempdir().unwrap();
    let (ks, log) = node_keystore(dir.path());
    let node = secured_node_limited(Some(4 << 20), &ks, &[], DOMAIN, &log);
    let pid = node.0.as_ref().expect("running").id();
    common::require_python("cyclonedds");
    let attack = Command::new("python3")
        .arg(Path::new(ROOT).join("tests/wire/rtps_attack.py"))
        .args(["datafrag_spdp", "2"])
        .env("ROS_DOMAIN_ID", DOMAIN.to_string())
        .env("RTPS_ATTACK_OBSERVE", "process")
        .env("NODE_PID", pid.to_string())
        .output()
        .expect("python3 runs");
    let out: serde_json::Value = serde_json::from_slice(&attack.stdout).unwrap_or_else(|e| {
        panic!(
            "the attacker's JSON: {e}\n{}\n{}",
            text(&attack.stdout),
            text(&attack.stderr)
        )
    });
    let sample = tokio::runtime::Runtime::new().unwrap().block_on(async {
        let mut node = peer_node(DOMAIN, Some(&ks.join("enclaves/lab/peer")), "peer");
        let state = state_subscription(&mut node);
        tokio::spawn(node.spinner().unwrap().spin());
        let mut stream = Box::pin(state.async_stream());
        tokio::time::timeout(Duration::from_secs(30), stream.next())
            .await
            .ok()
            .flatten()
            .and_then(Result::ok)
    });
    stop(node, &log);
    let node_log = std::fs::read_to_string(&log).unwrap();
    assert_eq!(out["sent"].as_u64(), Some(2), "{out}");
    assert_eq!(
        out["alive"],
        serde_json::Value::Bool(true),
        "{out}\n{node_log}"
    );
    let growth =
        out["rss_max_kb"].as_i64().unwrap_or(i64::MAX) - out["rss_before_kb"].as_i64().unwrap_or(0);
    assert!(growth <= 8 * 1024, "RSS grew by {growth} kB: {out}");
    assert!(
        sample.is_some(),
        "no state sample for the keystore's peer after the attack\n{node_log}"
    );
    assert!(
        node_log.contains("oversized_sample"),
        "the refusal is not in the node's log:\n{node_log}"
    );
}
