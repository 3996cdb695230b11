//! How many blades one core sustains at 1 kHz publishing in real time: N `blade_node`
//! processes (as `launch_scripts/fleet.sh` starts them, namespaces /disc/blade_NN, mistuned)
//! pinned together to CPU 0, each publishing `state`, `joint_states` and `contact_wrench` at
//! 1 kHz plus its 10 kHz `state_batch`; this process, on CPU 1, subscribes to every blade's
//! `state` and `stats`. A fleet is sustained when, over the measuring window, every blade's
//! achieved real-time factor is at least 0.99, no sample is dropped and no more than one
//! publication instant in a thousand is late.
//!
//! ```text
//! cargo bench --bench fleet              # N = 1, 2, 4, 8, 12, 16, 24, 32
//! cargo bench --bench fleet -- 4 8 16    # chosen fleet sizes
//! ```
//!
//! Runs itself inside a private loopback network namespace (launch_scripts/netns.sh), like the
//! DDS tests. A benchmark: it prints a table and asserts nothing.

mod common;
use blade_dynamics::node::msg::{BladeState, DdsTypeName, SimulationStats};
use ros2_client::{Context, ContextOptions, Name, NodeName, NodeOptions, QosProfile};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const DOMAIN: u16 = 41;
const WARM_UP: f64 = 4.0;
const WINDOW: f64 = 8.0;

fn node_binary() -> std::path::PathBuf {
    let target = std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| format!("{ROOT}/target"));
    Path::new(&target).join("release/blade_node")
}

fn start_fleet(n: usize) -> Vec<Child> {
    (0..n)
        .map(|i| {
            Command::new("taskset")
                .args(["-c", "0"])
                .arg(node_binary())
                .args([
                    "--ros-args",
                    "--params-file",
                    &format!("{ROOT}/config/paper.yaml"),
                ])
                .args(["-r", &format!("__ns:=/disc/blade_{i:02}")])
                .args(["-r", "disc_speed_cmd:=/disc/disc_speed_cmd"])
                .args(["-p", "publish_rate:=1000.0", "-p", "real_time_factor:=1.0"])
                .args(["-p", "mistuning.scatter:=0.02", "-p", "mistuning.seed:=1"])
                .args(["-p", &format!("mistuning.blade:={i}")])
                .args(["-p", &format!("publish_clock:={}", i == 0)])
                .env("ROS_DOMAIN_ID", DOMAIN.to_string())
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("blade_node starts (cargo build --release --bins first)")
        })
        .collect()
}

struct Blade {
    first: Option<SimulationStats>,
    last: Option<SimulationStats>,
    states: u64,
}

fn measure(n: usize) {
    let mut fleet = start_fleet(n);
    let context = Context::with_options(ContextOptions::new().domain_id(DOMAIN)).unwrap();
    let mut node = context
        .new_node(
            NodeName::new("/", "fleet_bench").unwrap(),
            NodeOptions::new().enable_rosout(false),
        )
        .unwrap();
    let qos = QosProfile::subscription_default()
        .history(ros2_client::qos::History::KeepLast { depth: 2000 });
    let mut subs = Vec::new();
    for i in 0..n {
        let ns = format!("/disc/blade_{i:02}");
        let t = node
            .create_topic(
                &Name::new(&ns, "stats").unwrap(),
                SimulationStats::type_name(),
                &qos,
            )
            .unwrap();
        let stats = node
            .create_subscription::<SimulationStats>(&t, Some(qos.clone()))
            .unwrap();
        let t = node
            .create_topic(
                &Name::new(&ns, "state").unwrap(),
                BladeState::type_name(),
                &qos,
            )
            .unwrap();
        let state = node
            .create_subscription::<BladeState>(&t, Some(qos.clone()))
            .unwrap();
        subs.push((stats, state));
    }
    let mut blades: Vec<Blade> = (0..n)
        .map(|_| Blade {
            first: None,
            last: None,
            states: 0,
        })
        .collect();
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs_f64(WARM_UP + WINDOW) {
        let measuring = start.elapsed().as_secs_f64() >= WARM_UP;
        for (b, (stats, state)) in blades.iter_mut().zip(&subs) {
            while let Ok(Some((s, _))) = stats.take() {
                if measuring {
                    if b.first.is_none() {
                        b.first = Some(s.clone());
                    }
                    b.last = Some(s);
                }
            }
            while let Ok(Some(_)) = state.take() {
                if measuring {
                    b.states += 1;
                }
            }
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    for c in &mut fleet {
        let _ = Command::new("kill")
            .args(["-TERM", &c.id().to_string()])
            .status();
    }
    for c in &mut fleet {
        let _ = c.wait();
    }
    // Per blade over the window: simulated s per wall s, late instants per publication, drops.
    let mut worst_factor = f64::INFINITY;
    let (mut late, mut published, mut dropped, mut heard) = (0u64, 0u64, 0u64, 0usize);
    let mut received = 0u64;
    for b in &blades {
        received += b.states;
        if let (Some(a), Some(z)) = (&b.first, &b.last)
            && z.wall_time > a.wall_time
        {
            heard += 1;
            worst_factor = worst_factor
                .min((z.simulated_time - a.simulated_time) / (z.wall_time - a.wall_time));
            late += z.overruns - a.overruns;
            dropped += z.dropped_samples - a.dropped_samples;
            published += ((z.simulated_time - a.simulated_time) * 1000.0).round() as u64;
        }
    }
    let late_fraction = late as f64 / published.max(1) as f64;
    let sustained = heard == n && worst_factor >= 0.99 && dropped == 0 && late_fraction <= 1e-3;
    println!(
        "{n:>3} blades on one core: worst real-time factor {:>6.4}, late instants {:>6} of {:>7} ({:.2e}), dropped {:>5}, state messages received {:>7} ({:.0} per blade per s), stats from {heard}/{n}: {}",
        if worst_factor.is_finite() {
            worst_factor
        } else {
            0.0
        },
        late,
        published,
        late_fraction,
        dropped,
        received,
        received as f64 / n as f64 / WINDOW,
        if sustained {
            "sustained"
        } else {
            "NOT sustained"
        }
    );
}

fn main() {
    if !common::run_in_netns("fleet") {
        return;
    }
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let sizes = if sizes.is_empty() {
        vec![1, 2, 4, 8, 12, 16, 24, 32]
    } else {
        sizes
    };
    // This process reads on the other core.
    let _ = Command::new("taskset")
        .args(["-p", "-c", "1", &std::process::id().to_string()])
        .stdout(Stdio::null())
        .status();
    for n in sizes {
        measure(n);
    }
}
