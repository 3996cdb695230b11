//! Recording throughput: the node's outputs of one simulated second converted to messages,
//! serialised and written to a rosbag2 MCAP bag on disk (what the recorder thread does), in
//! samples per second. Two streams: the default (state at 100 Hz and every 10 kHz sample in
//! `state_batch`) and `record.every_step` (all 50 000 steps in `state_batch`).
//!
//! ```text
//! cargo bench --features bench --bench record
//! ```
//!
//! The cost of recording to the node's real-time margin is in `node_pacing`.

use blade_dynamics::bag::{BagWriter, OutputWriter, node_topics, root_namespace};
use blade_dynamics::config::Parameters;
use blade_dynamics::integrator::Simulation;
use blade_dynamics::session::Batch;
use blade_dynamics::topics::{Output, Published};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

/// One simulated second of outputs: state every `publish_every` steps, batches of `len`
/// samples taken every `every` steps; and the number of batch samples.
fn outputs(every: usize, len: usize, publish_every: usize) -> (Vec<Output>, u64) {
    let p = Parameters::default();
    let mut sim = Simulation::new(p.model(), p.drive(), p.integration()).with_baseline(true);
    let mut out = Vec::new();
    let mut batch = Vec::with_capacity(len);
    let mut samples = 0;
    for i in 1..=50_000usize {
        let s = sim.step();
        if i % every == 0 {
            batch.push(s);
            samples += 1;
            if batch.len() == len {
                out.push(Output::Batch(Batch {
                    start_time: batch[0].time,
                    sample_period: every as f64 * 2e-5,
                    samples: std::mem::take(&mut batch),
                }));
            }
        }
        if i % publish_every == 0 {
            out.push(Output::State {
                sample: s,
                clock: true,
            });
        }
    }
    (out, samples)
}

fn bench(c: &mut Criterion) {
    let topics = node_topics(Published::BLADE, root_namespace);
    let mut g = c.benchmark_group("record");
    g.sample_size(20);
    for (name, every, len) in [("batch_10kHz", 5, 100), ("every_step", 1, 500)] {
        let (outs, samples) = outputs(every, len, 500);
        g.throughput(Throughput::Elements(samples));
        g.bench_function(name, |b| {
            b.iter_with_large_drop(|| {
                let dir = tempfile::tempdir().expect("temp dir");
                let w = BagWriter::create(&dir.path().join("bag"), topics.clone()).expect("bag");
                let mut sink = OutputWriter::new(w, Published::BLADE);
                for o in &outs {
                    sink.write(o).expect("write");
                }
                sink.finish().expect("finish");
                dir
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
