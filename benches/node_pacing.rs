//! Pacing of the node's simulation thread (`blade_dynamics::node::runner`), without DDS:
//! publication period jitter against wall time at 1 kHz and 5 kHz in real time, CPU use and
//! overruns; and, as fast as possible, simulated seconds per wall second with the publisher
//! queue drained against the core stepping alone.
//!
//! With a recording attached (the default stream, and every step), the same: the cost of
//! recording to the real-time margin.
//!
//! ```text
//! cargo bench --bench node_pacing
//! cargo bench --bench node_pacing -- recording    # only the runs that record (and one without)
//! ```
//!
//! Prints a table; the README quotes it. This is a benchmark, not a test: nothing is asserted.

use blade_dynamics::config::{ParameterSet, Value};
use blade_dynamics::integrator::Simulation;
use blade_dynamics::node::recorder;
use blade_dynamics::node::runner::{self, Command, Output};
use blade_dynamics::settings::Configuration;
use std::time::{Duration, Instant};

fn params(pairs: &[(&str, Value)]) -> Configuration {
    Configuration::default()
        .with_values(pairs.iter().map(|(n, v)| (*n, v)))
        .expect("valid parameters")
}

/// CPU time (user + system, s) of this process's thread named `name`, from /proc.
fn thread_cpu_seconds(name: &str) -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return f64::NAN;
    };
    for task in tasks.flatten() {
        let stat = std::fs::read_to_string(task.path().join("stat")).unwrap_or_default();
        let comm = stat
            .split('(')
            .nth(1)
            .and_then(|r| r.split(')').next())
            .unwrap_or("");
        if comm == name {
            let fields: Vec<&str> = stat
                .rsplit(')')
                .next()
                .unwrap_or("")
                .split_whitespace()
                .collect();
            let ticks = |i: usize| {
                fields
                    .get(i)
                    .and_then(|f| f.parse::<f64>().ok())
                    .unwrap_or(0.0)
            };
            // After the command name: state is field 0, utime 11, stime 12 (100 ticks per s).
            return (ticks(11) + ticks(12)) / 100.0;
        }
    }
    f64::NAN
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// Recording for a benchmark run: none, the default stream, or every step.
#[derive(Clone, Copy, PartialEq)]
enum Rec {
    Off,
    Batches,
    EveryStep,
}

impl Rec {
    fn name(self) -> &'static str {
        match self {
            Rec::Off => "not recording",
            Rec::Batches => "recording",
            Rec::EveryStep => "recording every step",
        }
    }

    /// Starts a recording into a temporary directory (kept until the returned guard drops).
    fn start(
        self,
        cmd: &runner::CommandSender,
    ) -> Option<(
        tempfile::TempDir,
        blade_dynamics::node::recorder::BagRecorder,
    )> {
        if self == Rec::Off {
            return None;
        }
        let dir = tempfile::tempdir().expect("temp dir");
        let topics = blade_dynamics::bag::node_topics(
            blade_dynamics::topics::Published::BLADE,
            blade_dynamics::bag::root_namespace,
        );
        let (rec, sink) = recorder::BagRecorder::start(
            &dir.path().join("bag"),
            blade_dynamics::topics::Published::BLADE,
            topics,
            None,
        )
        .expect("bag");
        let (reply, _) = tokio::sync::oneshot::channel();
        cmd.send_waiting(Command::StartRecording {
            sink,
            every_step: self == Rec::EveryStep,
            reply,
        });
        Some((dir, rec))
    }
}

fn real_time(rate: f64, seconds: f64, rec: Rec) {
    let p = params(&[
        ("publish_rate", Value::Double(rate)),
        ("stats_rate", Value::Double(1.0)),
    ]);
    let (cmd_tx, cmd_rx) = runner::command_queue();
    let recording = rec.start(&cmd_tx);
    let (out_tx, mut out_rx) = tokio::sync::mpsc::channel(4096);
    let sim = std::thread::Builder::new()
        .name("blade_sim".into())
        .spawn(move || runner::run(p, cmd_rx, out_tx))
        .expect("thread");
    let start = Instant::now();
    let mut arrivals = Vec::new();
    let mut last_stats = None;
    // The consumer polls without sleeping, so that its own wake-up latency does not enter the
    // measured arrival instants (it costs a core while it runs).
    while start.elapsed() < Duration::from_secs_f64(seconds) {
        match out_rx.try_recv() {
            Ok(Output::State { .. }) => arrivals.push(Instant::now()),
            Ok(Output::Stats(s)) => last_stats = Some(s),
            Ok(_) => {}
            Err(tokio::sync::mpsc::error::TryRecvError::Empty) => std::hint::spin_loop(),
            Err(_) => break,
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let cpu = thread_cpu_seconds("blade_sim");
    let rec_cpu = thread_cpu_seconds("blade_rec");
    cmd_tx.send_waiting(Command::Stop);
    drop(out_rx);
    let _ = sim.join();
    let bag = recording.map(|(dir, r)| (r.join().result.expect("bag finished"), dir));
    let period = 1.0 / rate;
    // Skip the first second (start-up, page faults).
    let skip = rate as usize;
    let mut jitter: Vec<f64> = arrivals[skip..]
        .windows(2)
        .map(|w| ((w[1] - w[0]).as_secs_f64() - period).abs() * 1e6)
        .collect();
    jitter.sort_by(f64::total_cmp);
    let s = last_stats.unwrap_or_default();
    println!(
        "real time, {rate:>6.0} Hz, {:<20}: period jitter p50 {:>6.1} us  p99 {:>6.1} us  max {:>7.1} us  | simulation thread CPU {:>5.1} % of one core | overruns {} dropped {} | achieved factor {:.4}{}",
        rec.name(),
        percentile(&jitter, 0.5),
        percentile(&jitter, 0.99),
        jitter.last().copied().unwrap_or(0.0),
        100.0 * cpu / wall,
        s.overruns,
        s.dropped_samples,
        s.real_time_factor,
        bag.map(|(m, _)| format!(
            " | recorder thread CPU {:.1} %, {} messages",
            100.0 * rec_cpu / wall,
            m.message_count
        ))
        .unwrap_or_default(),
    );
}

fn as_fast_as_possible(simulated: f64, rate: f64, rec: Rec) {
    let p = params(&[
        ("real_time_factor", Value::Double(0.0)),
        ("publish_rate", Value::Double(rate)),
        ("simulation.duration", Value::Double(simulated)),
    ]);
    // The core alone.
    let mut sim = Simulation::new(
        p.physics.model(),
        p.physics.drive(),
        p.physics.integration(),
    );
    let t0 = Instant::now();
    for _ in 0..p.physics.steps() {
        std::hint::black_box(sim.step());
    }
    let core = simulated / t0.elapsed().as_secs_f64();
    // The runner with its queue drained as fast as it fills.
    let (cmd_tx, cmd_rx) = runner::command_queue();
    let recording = rec.start(&cmd_tx);
    let (out_tx, mut out_rx) = tokio::sync::mpsc::channel(4096);
    let t0 = Instant::now();
    let th = std::thread::spawn(move || runner::run(p, cmd_rx, out_tx));
    let mut sim_time = 0.0;
    while sim_time < simulated {
        match out_rx.blocking_recv() {
            Some(Output::State { sample, .. }) => sim_time = sample.time,
            Some(_) => {}
            None => break,
        }
    }
    let node = simulated / t0.elapsed().as_secs_f64();
    cmd_tx.send_waiting(Command::Stop);
    drop(out_rx);
    let _ = th.join();
    if let Some((_dir, r)) = recording {
        r.join().result.expect("bag finished");
    }
    println!(
        "as fast as possible, {:<20}: core alone {core:.0} simulated s per wall s; runner handing out state at {rate:.0} Hz and 10 kHz batches {node:.0} ({:.0} % of the core)",
        rec.name(),
        100.0 * node / core
    );
}

fn main() {
    // `cargo bench` passes --bench; `cargo test --all-targets` runs this binary without it,
    // and a test run has no use for 15 s of timing.
    if !std::env::args().any(|a| a == "--bench") {
        println!("node_pacing: benchmark only; run `cargo bench --bench node_pacing`");
        return;
    }
    let only_recording = std::env::args().any(|a| a == "recording");
    if !only_recording {
        for rate in [1000.0, 5000.0] {
            real_time(rate, 6.0, Rec::Off);
        }
    }
    for rec in [Rec::Batches, Rec::EveryStep] {
        real_time(1000.0, 6.0, rec);
    }
    for rate in [100.0, 1000.0] {
        for rec in [Rec::Off, Rec::Batches, Rec::EveryStep] {
            if rec == Rec::Off && only_recording && rate > 100.0 {
                continue;
            }
            as_fast_as_possible(20.0, rate, rec);
        }
    }
}
