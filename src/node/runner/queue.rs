//! The simulation thread's command queue: the commands, their bounded queue from the node's
//! tasks, and the refusal of a command the queue has no room for.

use super::*;

/// Where a service's answer goes: `Ok(message)` or `Err(reason)`.
pub type Reply = tokio::sync::oneshot::Sender<Result<String, String>>;

/// The sending end of a recording: every output in order, never dropped (a full queue makes
/// the simulation wait: a recording loses nothing).
pub type RecordSink = std::sync::mpsc::SyncSender<Output>;

/// A change for the simulation thread, applied at the next step.
#[derive(Debug)]
pub enum Command {
    /// Ramp the disc to `target` (rad/s) over `ramp_time` (s).
    DiscSpeed {
        /// Target speed (rad/s).
        target: f64,
        /// Ramp time (s).
        ramp_time: f64,
    },
    /// Replace the excitation.
    Excitation(Excitation),
    /// A new, validated parameter set (the live parameters take effect).
    Parameters(Box<Configuration>),
    /// Stop stepping (publication of already computed samples goes on).
    Pause(Reply),
    /// Go on stepping, paced as before.
    Resume(Reply),
    /// While paused: advance `count` integration steps as fast as possible, then stay paused.
    Step {
        /// Number of integration steps, 1 to [`MAX_STEPS_PER_REQUEST`].
        count: u64,
        /// Answered when the steps are done.
        reply: Reply,
    },
    /// Back to t = 0 with the current parameters (paused or playing as before).
    Reset(Reply),
    /// Start handing every output to a recording.
    StartRecording {
        /// Where outputs go.
        sink: RecordSink,
        /// Record every integration step on `state_batch` (else every `batch.sample_rate` sample).
        every_step: bool,
        /// Answered once the recording has its history.
        reply: Reply,
    },
    /// Stop recording: the partial batch is handed over and the sink dropped.
    StopRecording(Reply),
    /// Stop the thread.
    Stop,
}

/// Most integration steps one step request may ask for (200 s of simulated time at the
/// default step; about a second of wall time).
pub const MAX_STEPS_PER_REQUEST: u64 = 10_000_000;

/// Steps a step request advances between two looks at the command queue (a millisecond or
/// two of wall time), so that a pause or reset interrupts it and parameter sets go on being
/// taken.
pub const STEPS_PER_CHUNK: u64 = 10_000;

/// A step request in progress: one at a time.
pub(super) struct PendingStep {
    /// Steps asked for.
    pub(super) count: u64,
    /// Steps still to take.
    pub(super) remaining: u64,
    pub(super) reply: Reply,
}

/// Commands queued for the simulation thread; more are refused ([`QueueError::Full`]) until
/// it has taken some (it takes every queued command at each step).
pub const COMMAND_QUEUE_DEPTH: usize = 1024;

/// Why a command was not queued.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum QueueError {
    /// [`COMMAND_QUEUE_DEPTH`] commands are waiting already.
    #[error(
        "the simulation's command queue is full ({COMMAND_QUEUE_DEPTH} commands waiting): try again"
    )]
    Full,
    /// The simulation thread has ended.
    #[error("the simulation thread has ended")]
    Ended,
}

/// The sending end of the command queue (cheap to clone, usable from any thread).
#[derive(Debug, Clone)]
pub struct CommandSender {
    pub(super) tx: SyncSender<Command>,
    pub(super) pending: Arc<AtomicBool>,
    pub(super) paused: Arc<AtomicBool>,
    pub(super) undelivered: Arc<AtomicU64>,
    pub(super) diverged: Arc<Mutex<Option<Divergence>>>,
}

impl CommandSender {
    /// Queues `c` for the next step, unless the queue is full or the thread has ended.
    pub fn send(&self, c: Command) -> Result<(), QueueError> {
        let r = self.tx.try_send(c).map_err(|e| match e {
            StdTrySendError::Full(_) => QueueError::Full,
            StdTrySendError::Disconnected(_) => QueueError::Ended,
        });
        self.pending.store(true, Ordering::Release);
        r
    }

    /// Queues `c`, waiting while the queue is full (for what must not be refused: the stop
    /// at shutdown, an offline recording); false if the thread has ended.
    pub fn send_waiting(&self, c: Command) -> bool {
        // Flagged first, so that a full queue is drained while this waits.
        self.pending.store(true, Ordering::Release);
        let ok = self.tx.send(c).is_ok();
        self.pending.store(true, Ordering::Release);
        ok
    }

    /// Whether the simulation is paused (as of its last command).
    pub fn paused(&self) -> bool {
        self.paused.load(Ordering::Acquire)
    }

    /// Why the simulation paused by itself, if it did: its state became non-finite (until a
    /// reset).
    pub fn diverged(&self) -> Option<Divergence> {
        *self.diverged.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The publisher could not deliver `n` more outputs (samples, batches): they count in
    /// `stats.dropped_samples` as the ones the thread dropped itself.
    pub fn count_undelivered(&self, n: u64) {
        self.undelivered.fetch_add(n, Ordering::Relaxed);
    }
}

/// The receiving end, read by the simulation thread. A flag says whether anything is queued,
/// so that a step costs one relaxed load rather than a channel poll.
#[derive(Debug)]
pub struct CommandQueue {
    pub(super) rx: Receiver<Command>,
    pub(super) pending: Arc<AtomicBool>,
    pub(super) paused: Arc<AtomicBool>,
    pub(super) undelivered: Arc<AtomicU64>,
    pub(super) diverged: Arc<Mutex<Option<Divergence>>>,
}

/// A command queue.
pub fn command_queue() -> (CommandSender, CommandQueue) {
    let (tx, rx) = std::sync::mpsc::sync_channel(COMMAND_QUEUE_DEPTH);
    let pending = Arc::new(AtomicBool::new(false));
    let paused = Arc::new(AtomicBool::new(false));
    let undelivered = Arc::new(AtomicU64::new(0));
    let diverged = Arc::new(Mutex::new(None));
    (
        CommandSender {
            tx,
            pending: Arc::clone(&pending),
            paused: Arc::clone(&paused),
            undelivered: Arc::clone(&undelivered),
            diverged: Arc::clone(&diverged),
        },
        CommandQueue {
            rx,
            pending,
            paused,
            undelivered,
            diverged,
        },
    )
}
