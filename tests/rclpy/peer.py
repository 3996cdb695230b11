"""A real ROS 2 peer of blade_node: rclpy (ROS 2 Kilted) on rmw_fastrtps_cpp, with our messages
as colcon builds them (launch_scripts/setup_ros.sh). Nothing here comes from the Rust side.

    python3 tests/rclpy/peer.py MODE SECONDS

Modes (each prints one JSON object on stdout):
  graph     the node, every topic with its types, every service, who publishes /clock and the
            type hashes every endpoint announces
  stream    joint_states, contact_wrench, /clock, state and state_batch as received
  sim_time  a use_sim_time node's clock against the /clock it receives
  commands  every command type, valid and refused, with the /rosout lines the node answers
  services  Trigger and simulation_interfaces calls
  params    list / get / set / describe through rclpy's parameter client
  stall     two subscribers at the node's rate: one in this process, one in a child process
            that is frozen (SIGSTOP) for part of the run; counts for both
  once      --once publishers and fresh service clients, one after another (issue: pub --once)
  outsider  for SECONDS, or until the file $BLADE_STOP_FILE exists: commands 75 rad/s on
            disc_speed_cmd, excitation 0 N and a pause every 20 ms, and counts what it hears of
            the node (against a node under DDS Security, with no keystore of its own); prints
            "publishing" on stderr when it starts
  diverged  against a node whose step does not resolve its damping: the state, unpause and step
            answers while it is paused by itself, then a parameter set, a reset and what follows
  late_rosout  /rosout joined SECONDS after the node is seen: the lines it logged before

Run it in the same private network namespace and ROS_DOMAIN_ID as the node.
"""
import json
import os
import signal
import subprocess
import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy, DurabilityPolicy

from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import Log
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from blade_dynamics.msg import (BladedDiscState, BladedDiscStateBatch, BladeState, BladeStateBatch,
                                DiscSpeedCommand, ExcitationCommand, SimulationEvent)
from simulation_interfaces.msg import SimulationState
from simulation_interfaces.srv import (GetSimulationState, GetSimulatorFeatures, ResetSimulation,
                                       SetSimulationState,
                                       StepSimulation)

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "wire"))
from jsonout import clean, excitation_amplitude, throttled_count  # noqa: E402  (the Cyclone peers' JSON cleaning: NaN -> null)

NS = os.environ.get("BLADE_NS", "")  # e.g. "disc/blade_00/"
NODE = os.environ.get("BLADE_NODE_NAME", "blade_node")


def qos(depth):
    return QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                      depth=depth, durability=DurabilityPolicy.VOLATILE)


def secs(t):
    return t.sec + t.nanosec * 1e-9


def spin_for(node, seconds, until=None):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.01)
        if until is not None and until():
            return True
    return until() if until is not None else True


def wait_for_node(node, seconds=20.0):
    fq = f"/{NS}{NODE}".replace("//", "/").rstrip("/")
    ok = spin_for(node, seconds, lambda: any(
        (ns.rstrip("/") + "/" + n) == fq for n, ns in node.get_node_names_and_namespaces()))
    if not ok:
        raise SystemExit(f"node {fq} not seen in {seconds} s")


def topic(name):
    return f"/{NS}{name}"


class Rosout:
    """Every /rosout line of the blade node."""

    def __init__(self, node):
        self.lines = []
        node.create_subscription(Log, "/rosout", self._on, QoSProfile(
            depth=1000, reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL))

    def _on(self, m):
        self.lines.append({"level": m.level, "name": m.name, "msg": m.msg})

    def matching(self, text):
        return [l for l in self.lines if text in l["msg"]]


def rosidl_hash(type_name):
    """The RIHS01 hash rosidl generated for `pkg/msg/Name` or `pkg/srv/Name_Request` (and
    `_Response`): `type_hashes` of `<prefix>/share/<pkg>/<msg|srv>/<Name>.json` under
    AMENT_PREFIX_PATH, or None if there is none. A DDS type name (`pkg::srv::dds_::Name_`, as
    rmw gives the types of topics asked for by their DDS names) is read as its ROS name."""
    if "::dds_::" in type_name:
        type_name = type_name.replace("::dds_::", "/").replace("::", "/").removesuffix("_")
    if type_name.count("/") != 2:
        return None
    package, kind, name = type_name.split("/")
    base = name
    if kind == "srv":
        for suffix in ("_Request", "_Response", "_Event"):
            if name.endswith(suffix):
                base = name[: -len(suffix)]
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(":"):
        path = os.path.join(prefix, "share", package, kind, base + ".json")
        if prefix and os.path.isfile(path):
            with open(path) as f:
                for h in json.load(f)["type_hashes"]:
                    if h["type_name"] == type_name:
                        return h["hash_string"]
    return None


def graph(node, seconds):
    wait_for_node(node)
    spin_for(node, 2.0)  # let every endpoint be discovered
    topics = {n: t for n, t in node.get_topic_names_and_types()}
    services = {n: t for n, t in node.get_service_names_and_types_by_node(NODE, "/" + NS.rstrip("/"))}
    ours = node.get_publisher_names_and_types_by_node(NODE, "/" + NS.rstrip("/"))
    subs = node.get_subscriber_names_and_types_by_node(NODE, "/" + NS.rstrip("/"))
    hashes = {}
    for name in topics:
        for kind, infos in (("pub", node.get_publishers_info_by_topic(name)),
                            ("sub", node.get_subscriptions_info_by_topic(name))):
            for i in infos:
                if i.node_name == NODE:
                    hashes.setdefault(name, []).append({
                        "kind": kind, "type": i.topic_type, "hash": str(i.topic_type_hash),
                        "node": i.node_name, "namespace": i.node_namespace})
    # The DDS topics of the services (rq/<service>Request, rr/<service>Reply) and the graph's
    # own (ros_discovery_info: no node's, so the node's participant is told by the GID prefix
    # of its other endpoints), by their DDS names: what `ros2 topic info -v` does not list.
    node_prefixes = set()
    for name in topics:
        for i in node.get_publishers_info_by_topic(name):
            if i.node_name == NODE:
                node_prefixes.add(bytes(i.endpoint_gid[:12]))
    for name in list(services) + ["ros_discovery_info"]:
        dds = ([f"rq{name}Request", f"rr{name}Reply"] if name.startswith("/")
               else [name])
        for d in dds:
            for kind, infos in (("pub", node.get_publishers_info_by_topic(d, no_mangle=True)),
                                ("sub", node.get_subscriptions_info_by_topic(d, no_mangle=True))):
                for i in infos:
                    if i.node_name == NODE or bytes(i.endpoint_gid[:12]) in node_prefixes:
                        hashes.setdefault(d, []).append({
                            "kind": kind, "type": i.topic_type, "hash": str(i.topic_type_hash),
                            "node": i.node_name, "namespace": i.node_namespace})
    for entries in hashes.values():
        for e in entries:
            e["rosidl"] = rosidl_hash(e["type"])
    clock = [{"node": i.node_name, "namespace": i.node_namespace, "type": i.topic_type}
             for i in node.get_publishers_info_by_topic("/clock")]
    # What a tool does with a hash it does not know: ask the node for the type.
    from type_description_interfaces.srv import GetTypeDescription
    described = {}
    state_hash = next((e["hash"] for e in hashes.get(topic("state"), [])), "")
    for type_name, type_hash in (("blade_dynamics/msg/BladeState", state_hash),
                                 ("std_srvs/srv/Trigger", ""),
                                 ("blade_dynamics/msg/BladeState", "RIHS01_" + "0" * 64),
                                 ("nav_msgs/msg/Odometry", "")):
        r = call(node, node.create_client(GetTypeDescription, f"/{NS}{NODE}/get_type_description"),
                 GetTypeDescription.Request(type_name=type_name, type_hash=type_hash,
                                            include_type_sources=True))
        described.setdefault(type_name, []).append(None if r is None else {
            "successful": r.successful, "failure_reason": r.failure_reason,
            "type_name": r.type_description.type_description.type_name,
            "fields": [f.name for f in r.type_description.type_description.fields],
            "referenced": [t.type_name for t in r.type_description.referenced_type_descriptions],
            "sources": [[t.type_name, t.encoding] for t in r.type_sources]})
    return {"nodes": [[n, ns] for n, ns in node.get_node_names_and_namespaces()],
            "topics": topics, "services": services,
            "node_publishes": {n: t for n, t in ours}, "node_subscribes": {n: t for n, t in subs},
            "clock_publishers": clock, "endpoints": hashes, "described": described}


def stream(node, seconds):
    out = {"joint_states": [], "contact_wrench": [], "clock": [], "state": [], "state_batch": []}
    depth = int(os.environ.get("PEER_DEPTH", "1000"))
    node.create_subscription(JointState, topic("joint_states"), lambda m: out["joint_states"].append(
        [secs(m.header.stamp), list(m.name), list(m.position), list(m.velocity), list(m.effort)]), qos(depth))
    node.create_subscription(WrenchStamped, topic("contact_wrench"), lambda m: out["contact_wrench"].append(
        [secs(m.header.stamp), m.wrench.force.y, m.wrench.force.z]), qos(depth))
    node.create_subscription(Clock, "/clock", lambda m: out["clock"].append(secs(m.clock)), qos(depth))
    node.create_subscription(BladeState, topic("state"), lambda m: out["state"].append(
        [secs(m.header.stamp), m.blade_displacement, m.blade_velocity, m.damper_displacement,
         m.damper_velocity, m.normal_load, m.friction_force, m.contact_state, m.disc_speed,
         m.disc_acceleration, m.excitation_force, m.undamped_blade_displacement,
         m.relative_displacement]), qos(depth))
    node.create_subscription(BladeStateBatch, topic("state_batch"), lambda m: out["state_batch"].append(
        [secs(m.header.stamp), m.sample_period, list(m.blade_displacement), list(m.friction_force)]), qos(depth))
    wait_for_node(node)
    spin_for(node, seconds)
    return out


def sim_time(node, seconds):
    received = []
    node.create_subscription(Clock, "/clock", lambda m: received.append(secs(m.clock)), qos(100))
    wait_for_node(node)
    samples = []
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.01)
        if received:
            samples.append([node.get_clock().now().nanoseconds * 1e-9, received[-1]])
    return {"use_sim_time": node.get_parameter("use_sim_time").value, "samples": samples,
            "clock_type": str(node.get_clock().clock_type)}


def publish_matched(node, pub, msg, seconds=10.0):
    """Publish once the node's subscription is matched, as `ros2 topic pub` does."""
    spin_for(node, seconds, lambda: pub.get_subscription_count() > 0)
    pub.publish(msg)


def commands(node, seconds):
    log = Rosout(node)
    wait_for_node(node)
    speed = node.create_publisher(Float64, topic("disc_speed_cmd"), qos(10))
    speed_cmd = node.create_publisher(DiscSpeedCommand, topic("disc_speed_command"), qos(10))
    exc = node.create_publisher(ExcitationCommand, topic("excitation_cmd"), qos(10))
    amp = node.create_publisher(Float64, topic("excitation_amplitude_cmd"), qos(10))
    states = []
    node.create_subscription(BladeState, topic("state"), lambda m: states.append(
        [secs(m.header.stamp), m.disc_speed, m.excitation_force]), qos(1000))
    sent = []
    plan = [
        ("disc_speed_cmd", speed, Float64(data=300.0)),
        ("disc_speed_cmd", speed, Float64(data=-5.0)),
        ("disc_speed_command", speed_cmd, DiscSpeedCommand(target_speed=400.0, ramp_time=0.5)),
        ("disc_speed_command", speed_cmd, DiscSpeedCommand(target_speed=400.0, ramp_time=-1.0)),
        ("excitation_cmd", exc, ExcitationCommand(amplitude=120.0, engine_order=4.0, phase_form="integrated")),
        ("excitation_cmd", exc, ExcitationCommand(amplitude=120.0, engine_order=4.0, phase_form="sideways")),
        ("excitation_amplitude_cmd", amp, Float64(data=77.0)),
        ("excitation_amplitude_cmd", amp, Float64(data=float("nan"))),
    ]
    for name, pub, msg in plan:
        publish_matched(node, pub, msg)
        sent.append([name, states[-1][0] if states else None])
        spin_for(node, 0.3)
    spin_for(node, 1.0)
    return {"sent": sent, "rosout": log.lines, "states": states[-5:]}


def disc(node, seconds):
    """A disc node (disc.blades >= 2): its state, batches and joints for `seconds`, then a speed
    command and two excitation commands (one with a fractional engine order, which the disc
    refuses), and `seconds` more."""
    log = Rosout(node)
    out = {"disc_state": [], "disc_state_batch": [], "joint_states": [], "sent": []}
    node.create_subscription(BladedDiscState, topic("disc_state"), lambda m: out["disc_state"].append(
        [secs(m.header.stamp), m.disc_speed, m.disc_acceleration, list(m.blade_displacement),
         list(m.blade_velocity), list(m.damper_displacement), list(m.damper_velocity),
         list(m.normal_load), list(m.friction_force_a), list(m.friction_force_b),
         list(m.contact_state_a), list(m.contact_state_b), list(m.excitation_force),
         list(m.undamped_blade_displacement), list(m.undamped_blade_velocity)]), qos(1000))
    node.create_subscription(BladedDiscStateBatch, topic("disc_state_batch"),
                             lambda m: out["disc_state_batch"].append(
        [secs(m.header.stamp), m.sample_period, m.blades, list(m.disc_speed),
         list(m.blade_displacement), list(m.contact_state_a)]), qos(1000))
    node.create_subscription(JointState, topic("joint_states"), lambda m: out["joint_states"].append(
        [secs(m.header.stamp), list(m.name), list(m.position), list(m.velocity), list(m.effort)]),
        qos(1000))
    wait_for_node(node)
    spin_for(node, seconds)
    speed_cmd = node.create_publisher(DiscSpeedCommand, topic("disc_speed_command"), qos(10))
    exc = node.create_publisher(ExcitationCommand, topic("excitation_cmd"), qos(10))
    for name, pub, msg in [
        ("disc_speed_command", speed_cmd, DiscSpeedCommand(target_speed=300.0, ramp_time=0.5)),
        ("excitation_cmd", exc, ExcitationCommand(amplitude=200.0, engine_order=2.5, phase_form="")),
        ("excitation_cmd", exc, ExcitationCommand(amplitude=200.0, engine_order=2.0, phase_form="")),
    ]:
        publish_matched(node, pub, msg)
        out["sent"].append([name, out["disc_state"][-1][0] if out["disc_state"] else None])
        spin_for(node, 0.3)
    spin_for(node, seconds)
    # The control services: paused, nothing is published; 5000 steps on request; running again.
    c = lambda t, n: node.create_client(t, topic(n))
    r = call(node, c(Trigger, "pause"), Trigger.Request())
    out["pause"] = [r.success, r.message]
    spin_for(node, 0.3)
    n_paused = len(out["disc_state"])
    spin_for(node, 0.5)
    out["received_while_paused"] = len(out["disc_state"]) - n_paused
    t_before = out["disc_state"][-1][0]
    r = call(node, c(StepSimulation, "step_simulation"), StepSimulation.Request(steps=5000))
    out["step"] = [r.result.result, r.result.error_message]
    spin_for(node, 0.5)
    out["stepped_to"] = [t_before, out["disc_state"][-1][0]]
    r = call(node, c(Trigger, "unpause"), Trigger.Request())
    out["unpause"] = [r.success, r.message]
    spin_for(node, 0.5)
    out["rosout"] = log.lines
    out["topics"] = sorted(n for n, _ in node.get_topic_names_and_types())
    return out


def call(node, client, request, seconds=10.0):
    if not client.wait_for_service(timeout_sec=seconds):
        return None
    future = client.call_async(request)
    rclpy.spin_until_future_complete(node, future, timeout_sec=seconds)
    return future.result()


def services(node, seconds):
    wait_for_node(node)
    states = []
    node.create_subscription(BladeState, topic("state"), lambda m: states.append(secs(m.header.stamp)),
                             qos(1000))
    c = lambda t, n: node.create_client(t, topic(n))
    out = {}
    out["features"] = list(call(node, c(GetSimulatorFeatures, "get_simulator_features"),
                                GetSimulatorFeatures.Request()).features.features)
    r = call(node, c(Trigger, "pause"), Trigger.Request())
    out["pause"] = [r.success, r.message]
    spin_for(node, 0.5)
    n_paused = len(states)
    spin_for(node, 0.5)
    out["received_while_paused"] = len(states) - n_paused
    out["state_paused"] = call(node, c(GetSimulationState, "get_simulation_state"),
                               GetSimulationState.Request()).state.state
    t_before = states[-1] if states else None
    r = call(node, c(StepSimulation, "step_simulation"), StepSimulation.Request(steps=5000))
    out["step"] = [r.result.result, r.result.error_message]
    spin_for(node, 0.5)
    out["stepped_to"] = [t_before, states[-1] if states else None]
    r = call(node, c(Trigger, "unpause"), Trigger.Request())
    out["unpause"] = [r.success, r.message]
    r = call(node, c(SetSimulationState, "set_simulation_state"),
             SetSimulationState.Request(state=SimulationState(state=SimulationState.STATE_PLAYING)))
    out["set_playing_again"] = [r.result.result, r.result.error_message]
    r = call(node, c(StepSimulation, "step_simulation"), StepSimulation.Request(steps=10))
    out["step_while_running"] = [r.result.result, r.result.error_message]
    n = len(states)
    spin_for(node, 0.5)
    out["received_after_unpause"] = len(states) - n
    return out


def params(node, seconds):
    from rclpy.parameter_client import AsyncParameterClient
    wait_for_node(node)
    client = AsyncParameterClient(node, f"/{NS}{NODE}")
    if not client.wait_for_services(timeout_sec=10.0):
        return {"error": "parameter services not found"}

    def done(f):
        rclpy.spin_until_future_complete(node, f, timeout_sec=10.0)
        return f.result()

    out = {}
    listed = done(client.list_parameters())
    out["names"] = list(listed.result.names)
    got = done(client.get_parameters(["excitation.amplitude", "blade.mass", "no.such"]))
    out["get"] = [[v.type, v.double_value] for v in got.values]
    types = done(client.get_parameter_types(["excitation.amplitude", "publish_clock", "no.such"]))
    out["types"] = list(types.types)
    described = done(client.describe_parameters(["damper.mass", "excitation.amplitude", "publish_rate",
                                                 "use_sim_time", "integration.step", "no.such"]))
    out["describe"] = [{"name": d.name, "type": d.type, "description": d.description,
                        "additional_constraints": d.additional_constraints, "read_only": d.read_only,
                        "floating_point_range": [[r.from_value, r.to_value] for r in d.floating_point_range],
                        "integer_range": [[r.from_value, r.to_value] for r in d.integer_range]}
                       for d in described.descriptors]
    set_ok = done(client.set_parameters([Parameter("excitation.amplitude", value=250.0)]))
    set_bad = done(client.set_parameters([Parameter("blade.mass", value=-1.0),
                                          Parameter("damper.mass", value=0.02)]))
    out["set"] = [[r.successful, r.reason] for r in set_ok.results + set_bad.results]
    atomic = done(client.set_parameters_atomically([Parameter("excitation.amplitude", value=260.0),
                                                    Parameter("excitation.amplitude", value=-3.0)]))
    out["set_atomically_bad"] = [atomic.result.successful, atomic.result.reason]
    # An integer for a double parameter: refused, as rclcpp and rclpy nodes refuse it.
    as_int = done(client.set_parameters([Parameter("excitation.amplitude", value=300)]))
    out["set_integer_for_double"] = [as_int.results[0].successful, as_int.results[0].reason]
    after = done(client.get_parameters(["excitation.amplitude"]))
    out["amplitude_after"] = after.values[0].double_value
    return out


def stall_child(seconds):
    """The subscriber that will be frozen: counts what it gets, prints it at the end."""
    count = [0]
    node = Node("frozen_listener")
    node.create_subscription(BladeState, topic("state"), lambda m: count.__setitem__(0, count[0] + 1),
                             qos(10))
    print("ready", flush=True)
    spin_for(node, seconds)
    print(json.dumps({"frozen_received": count[0]}), flush=True)


def stall(node, seconds):
    depth = int(os.environ.get("PEER_DEPTH", "1000"))
    stamps = []
    sub = node.create_subscription(BladeState, topic("state"),
                                   lambda m: stamps.append(secs(m.header.stamp)), qos(depth))
    wait_for_node(node)
    child = subprocess.Popen([sys.executable, __file__, "stall_child", str(seconds + 2)],
                             stdout=subprocess.PIPE, text=True)
    child.stdout.readline()
    spin_for(node, 2.0)

    def subscribers():
        return {i.node_name: bytes(i.endpoint_gid[:16]).hex()
                for i in node.get_subscriptions_info_by_topic(topic("state"))}
    # Both subscriptions in this peer's graph (discovery of the child's can take longer).
    spin_for(node, 10.0, lambda: {"frozen_listener", "rclpy_peer"} <= subscribers().keys())
    gids = subscribers()
    os.kill(child.pid, signal.SIGSTOP)
    frozen_at = stamps[-1] if stamps else None
    spin_for(node, seconds)
    os.kill(child.pid, signal.SIGCONT)
    thawed_at = stamps[-1] if stamps else None
    # Keep taking until the thawed child has finished, then leave the topic at once: a
    # subscriber that stops taking while it is still matched is, rightly, named as a slow one.
    spin_for(node, seconds + 10, lambda: child.poll() is not None)
    node.destroy_subscription(sub)
    rest = child.communicate(timeout=10)[0]
    frozen = json.loads(rest.strip().splitlines()[-1]) if rest.strip() else {}
    return {"stamps": stamps, "frozen_at": frozen_at, "thawed_at": thawed_at, "gids": gids, **frozen}


def once(node, seconds):
    """`ros2 topic pub --once` and `ros2 service call`, N times each: a fresh publisher (or
    client) that waits for the match, sends one message (or request) and is destroyed."""
    n = int(os.environ.get("ONCE_COUNT", "100"))
    log = Rosout(node)
    # What took effect: the node's events (latched), one EXCITATION event per accepted command.
    events = []
    node.create_subscription(SimulationEvent, topic("events"), events.append, QoSProfile(
        depth=1000, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    wait_for_node(node)
    sent_valid, sent_bad, answered = 0, 0, 0
    for i in range(n):
        pub = node.create_publisher(Float64, topic("excitation_amplitude_cmd"), qos(10))
        publish_matched(node, pub, Float64(data=100.0 + i))
        node.destroy_publisher(pub)
        sent_valid += 1
    for i in range(n):
        pub = node.create_publisher(Float64, topic("excitation_amplitude_cmd"), qos(10))
        publish_matched(node, pub, Float64(data=-1.0 - i))
        node.destroy_publisher(pub)
        sent_bad += 1
    for i in range(n):
        cl = node.create_client(Trigger, topic("pause" if i % 2 == 0 else "unpause"))
        r = call(node, cl, Trigger.Request(), seconds=10.0)
        node.destroy_client(cl)
        answered += r is not None
    spin_for(node, 3.0)
    accepted = [excitation_amplitude(e.parameters) for e in events if e.kind == 3]
    refused = throttled_count([l["msg"] for l in log.lines], "rejected excitation_amplitude_cmd",
                              "rejected excitation_amplitude_cmd")
    return {"sent_valid": sent_valid, "sent_bad": sent_bad, "accepted": accepted,
            "refused": refused, "service_answers": answered, "service_calls": n}


def outsider(node, seconds):
    heard = {"state": 0, "rosout": 0, "pause_replies": 0}
    node.create_subscription(BladeState, topic("state"),
                             lambda m: heard.__setitem__("state", heard["state"] + 1), qos(1000))
    node.create_subscription(Log, "/rosout", lambda m: heard.__setitem__(
        "rosout", heard["rosout"] + (m.name.endswith(NODE))), qos(1000))
    speed = node.create_publisher(Float64, topic("disc_speed_cmd"), qos(10))
    amp = node.create_publisher(Float64, topic("excitation_amplitude_cmd"), qos(10))
    pause = node.create_client(Trigger, topic("pause"))
    replies = []
    print("publishing", file=sys.stderr, flush=True)
    stop_file = os.environ.get("BLADE_STOP_FILE")
    end = time.monotonic() + seconds
    heard["stopped_by_file"] = False
    while time.monotonic() < end:
        if stop_file and os.path.exists(stop_file):
            heard["stopped_by_file"] = True
            break
        speed.publish(Float64(data=75.0))
        amp.publish(Float64(data=0.0))
        replies.append(pause.call_async(Trigger.Request()))
        spin_for(node, 0.02)
    heard["pause_replies"] = sum(f.done() for f in replies)
    heard["nodes"] = [[n, ns] for n, ns in node.get_node_names_and_namespaces()]
    heard["sent"] = len(replies)
    return heard


def diverged(node, seconds):
    """A node whose step does not resolve its damping: it pauses by itself, says why on
    /rosout and in get_simulation_state, refuses to go on, and runs again once the parameter
    is mended and the simulation reset."""
    from rclpy.parameter_client import AsyncParameterClient
    log = Rosout(node)
    wait_for_node(node)
    states = []
    node.create_subscription(BladeState, topic("state"), lambda m: states.append(
        [secs(m.header.stamp), m.blade_displacement, m.normal_load]), qos(1000))
    c = lambda t, n: node.create_client(t, topic(n))
    spin_for(node, 10.0, until=lambda: log.matching("diverged"))
    out = {}
    r = call(node, c(GetSimulationState, "get_simulation_state"), GetSimulationState.Request())
    out["state"] = [r.state.state, r.result.error_message]
    r = call(node, c(Trigger, "unpause"), Trigger.Request())
    out["unpause"] = [r.success, r.message]
    r = call(node, c(StepSimulation, "step_simulation"), StepSimulation.Request(steps=10))
    out["step"] = [r.result.result, r.result.error_message]
    out["states_while_diverged"] = list(states)
    client = AsyncParameterClient(node, f"/{NS}{NODE}")
    client.wait_for_services(timeout_sec=10.0)
    f = client.set_parameters([Parameter("blade.damping", value=1.0)])
    rclpy.spin_until_future_complete(node, f, timeout_sec=10.0)
    out["set"] = [[x.successful, x.reason] for x in f.result().results]
    r = call(node, c(ResetSimulation, "reset_simulation"), ResetSimulation.Request())
    out["reset"] = [r.result.result, r.result.error_message]
    r = call(node, c(Trigger, "unpause"), Trigger.Request())
    out["unpause_after_reset"] = [r.success, r.message]
    n = len(states)
    spin_for(node, seconds)
    out["states_after_reset"] = states[n:]
    r = call(node, c(GetSimulationState, "get_simulation_state"), GetSimulationState.Request())
    out["state_after_reset"] = [r.state.state, r.result.error_message]
    out["rosout"] = log.lines
    return out


def late_rosout(node, seconds):
    """Joins /rosout SECONDS after the node started (as `ros2 topic echo /rosout` or rqt_console
    started later would), transient local with depth 1000 as rcl's rosout: every line the node
    logged before, within /rosout's lifespan of 10 s."""
    wait_for_node(node)
    time.sleep(seconds)
    log = Rosout(node)
    spin_for(node, 5.0, until=lambda: log.matching("started") and log.matching("diverged"))
    return {"rosout": log.lines}


def main():
    mode, seconds = sys.argv[1], float(sys.argv[2])
    rclpy.init()
    if mode == "stall_child":
        stall_child(seconds)
        return
    overrides = [Parameter("use_sim_time", value=True)] if mode == "sim_time" else []
    node = Node("rclpy_peer", parameter_overrides=overrides)
    out = globals()[mode](node, seconds)
    print(json.dumps(clean(out)))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
