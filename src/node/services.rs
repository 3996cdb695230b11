//! Simulation control and recording control: the services of the node and the controller
//! behind them, shared with the `record.*` parameters.
//!
//! | service (relative to the namespace) | type |
//! |---|---|
//! | `reset_simulation` | `simulation_interfaces/srv/ResetSimulation` |
//! | `step_simulation` | `simulation_interfaces/srv/StepSimulation` (only while paused) |
//! | `get_simulation_state` | `simulation_interfaces/srv/GetSimulationState` |
//! | `set_simulation_state` | `simulation_interfaces/srv/SetSimulationState` |
//! | `get_simulator_features` | `simulation_interfaces/srv/GetSimulatorFeatures` |
//! | `pause`, `unpause`, `reset` | `std_srvs/srv/Trigger` |
//! | `start_recording`, `stop_recording` | `std_srvs/srv/Trigger` |
//!
//! The service mapping on the wire follows `RMW_IMPLEMENTATION`, as a ROS 2 client's does:
//! `rmw_cyclonedds_cpp` gets Cyclone's (a 16-byte request header in the payload), anything
//! else the DDS-RPC "enhanced" mapping of `rmw_fastrtps_cpp` (the default RMW).

use super::msg::{
    GetSimulationStateResponse, GetSimulatorFeaturesResponse, ResetSimulationRequest,
    ResetSimulationResponse, SetSimulationStateResponse, SimResult, SimulationState,
    SimulatorFeatures, StepSimulationResponse, TriggerResponse,
};
use super::owner::ParameterOwner;
use super::recorder::BagRecorder;
use super::runner::{Command, CommandSender, Reply};
use crate::bag::Topic;
use crate::settings::Configuration;
use ros2_client::ServiceMapping;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tokio::sync::oneshot;

/// The service mapping for `RMW_IMPLEMENTATION` (module docs).
pub fn service_mapping(rmw: Option<&str>) -> ServiceMapping {
    match rmw {
        Some(r) if r.contains("cyclonedds") => ServiceMapping::Cyclone,
        Some(r) if r.contains("connext") => ServiceMapping::Basic,
        _ => ServiceMapping::Enhanced,
    }
}

/// A request to the controller, from a service or a parameter set.
#[derive(Debug)]
pub enum Control {
    /// `pause`.
    Pause(oneshot::Sender<TriggerResponse>),
    /// `unpause`.
    Unpause(oneshot::Sender<TriggerResponse>),
    /// `reset`.
    Reset(oneshot::Sender<TriggerResponse>),
    /// `start_recording`, or `record.enabled` set true (no answer).
    StartRecording(Option<oneshot::Sender<TriggerResponse>>),
    /// `stop_recording`, or `record.enabled` set false (no answer).
    StopRecording(Option<oneshot::Sender<TriggerResponse>>),
    /// `reset_simulation`.
    ResetSimulation(
        ResetSimulationRequest,
        oneshot::Sender<ResetSimulationResponse>,
    ),
    /// `step_simulation`.
    StepSimulation(u64, oneshot::Sender<StepSimulationResponse>),
    /// `get_simulation_state`.
    GetSimulationState(oneshot::Sender<GetSimulationStateResponse>),
    /// `set_simulation_state`.
    SetSimulationState(u8, oneshot::Sender<SetSimulationStateResponse>),
    /// `get_simulator_features`.
    GetSimulatorFeatures(oneshot::Sender<GetSimulatorFeaturesResponse>),
}

/// What the controller asks of the node after a request.
#[derive(Debug, Default, PartialEq)]
pub struct Effects {
    /// Shut the node down (SetSimulationState QUITTING).
    pub quit: bool,
}

/// Runs the simulation-control and recording requests.
pub struct Controller {
    commands: CommandSender,
    params: Arc<ParameterOwner>,
    /// The recorded topics (the node's), and what each is.
    published: &'static [crate::topics::Published],
    topics: Vec<Topic>,
    recorder: Option<BagRecorder>,
    /// Reset and paused, with no step since (SetSimulationState STOPPED).
    stopped: bool,
    /// The node's fully qualified name.
    fqn: String,
    /// Where recordings go (`--record-dir`); `record.path` is relative to it.
    record_dir: PathBuf,
    /// Bytes on disk of the recordings finished since the node started, and how many
    /// (`record.max_total_size` bounds the first).
    recorded: (u64, u64),
    log: Box<dyn Fn(bool, String) + Send>,
}

fn trigger(r: Result<String, String>) -> TriggerResponse {
    match r {
        Ok(message) => TriggerResponse {
            success: true,
            message,
        },
        Err(message) => TriggerResponse {
            success: false,
            message,
        },
    }
}

impl Controller {
    /// A controller sending to the simulation thread through `commands`; `topics` are the
    /// recorded topics (`published`'s); `log` takes (is a warning, text).
    pub fn new(
        commands: CommandSender,
        params: Arc<ParameterOwner>,
        published: &'static [crate::topics::Published],
        topics: Vec<Topic>,
        fqn: String,
        record_dir: PathBuf,
        log: Box<dyn Fn(bool, String) + Send>,
    ) -> Self {
        Self {
            fqn,
            record_dir,
            commands,
            params,
            published,
            topics,
            recorder: None,
            recorded: (0, 0),
            stopped: false,
            log,
        }
    }

    fn params(&self) -> Configuration {
        self.params.current()
    }

    /// Sends a command that answers, and waits for its answer.
    async fn ask(&self, make: impl FnOnce(Reply) -> Command) -> Result<String, String> {
        let (tx, rx) = oneshot::channel();
        self.commands.send(make(tx)).map_err(|e| e.to_string())?;
        rx.await
            .unwrap_or_else(|_| Err("the simulation thread has ended".into()))
    }

    /// What the controller did to `record.enabled`, in the owner's parameters (the main loop
    /// mirrors it into ros2-client's store).
    fn set_record_enabled(&self, on: bool) {
        let _ = self.params.update(|p| {
            p.settings.record.enabled = on;
            Ok::<(), std::convert::Infallible>(())
        });
    }

    /// The directory of the next recording of node `fqn` (`/ns/name`) inside `record_dir`:
    /// `record.path`, or `<node>_YYYY_MM_DD-HH_MM_SS` (rosbag2's form, with the node's path in
    /// front, so that the blades of a fleet started in the same second differ).
    pub fn next_bag_dir(record_dir: &Path, p: &Configuration, fqn: &str) -> PathBuf {
        if p.settings.record.path.is_empty() {
            let stem = fqn.trim_matches('/').replace('/', "_");
            record_dir.join(format!(
                "{stem}_{}",
                chrono::Local::now().format("%Y_%m_%d-%H_%M_%S")
            ))
        } else {
            record_dir.join(&p.settings.record.path)
        }
    }

    /// Opens the bag and hands its sink to the simulation thread; the answer comes when the
    /// thread has taken it (so a recording asked for before the thread starts begins at t = 0).
    pub fn open_recording(
        &mut self,
    ) -> Result<(PathBuf, oneshot::Receiver<Result<String, String>>), String> {
        self.poll_recorder();
        if let Some(r) = &self.recorder {
            return Err(format!(
                "already recording to {}: call stop_recording first",
                r.dir().display()
            ));
        }
        let p = self.params();
        let dir = Self::next_bag_dir(&self.record_dir, &p, &self.fqn);
        let limit = Self::recording_limit(&p, self.recorded)?;
        let (recorder, sink) = crate::bag::confined(&self.record_dir, &dir)
            .and_then(|()| {
                BagRecorder::start_with_depth(
                    &dir,
                    self.published,
                    self.topics.clone(),
                    limit,
                    crate::topics::output_queue_depth(&p, super::recorder::QUEUE_DEPTH),
                )
            })
            .map_err(|e| format!("cannot record to {}: {e}", dir.display()))?;
        self.recorder = Some(recorder);
        let (reply, rx) = oneshot::channel();
        // Waits for room rather than dropping the sink (the thread takes every queued command
        // at its next step).
        if !self.commands.send_waiting(Command::StartRecording {
            sink,
            every_step: p.settings.record.every_step,
            reply,
        }) {
            return Err("the simulation thread has ended".into());
        }
        Ok((dir, rx))
    }

    /// The size limit of the next recording (bytes of its messages; `None`: no limit):
    /// `record.max_size`, and no more than what `record.max_total_size` leaves of `recorded`
    /// (bytes, bags) since the node started; refused when nothing is left.
    fn recording_limit(
        p: &Configuration,
        (bytes, bags): (u64, u64),
    ) -> Result<Option<crate::bag::ByteLimit>, String> {
        let one = crate::bag::ByteLimit::max_size(p.settings.record.max_size);
        let Some(total) = u64::try_from(p.settings.record.max_total_size)
            .ok()
            .filter(|n| *n > 0)
        else {
            return Ok(one);
        };
        let left = total.saturating_sub(bytes);
        // Less than this is not worth a bag (its metadata and index alone take a few kB).
        const SMALLEST: u64 = 64 * 1024;
        if left < SMALLEST {
            return Err(format!(
                "recording refused: this node's {bags} recordings since it started take {bytes} \
                 bytes, and record.max_total_size is {total} bytes (less than {SMALLEST} left); \
                 move or remove them and restart the node, or start it with a larger \
                 record.max_total_size (0: no limit)"
            ));
        }
        let total_left = crate::bag::ByteLimit {
            bytes: left,
            parameter: "what record.max_total_size leaves of this node's recordings",
        };
        Ok(Some(match one {
            Some(one) if one.bytes <= left => one,
            _ => total_left,
        }))
    }

    /// Counts a finished recording in `record.max_total_size`: the bytes of its files.
    fn count_recording(&mut self, dir: &Path) {
        let bytes: u64 = std::fs::read_dir(dir)
            .map(|entries| {
                entries
                    .filter_map(Result::ok)
                    .filter_map(|e| e.metadata().ok())
                    .filter(std::fs::Metadata::is_file)
                    .map(|m| m.len())
                    .sum()
            })
            .unwrap_or(0);
        self.recorded = (self.recorded.0.saturating_add(bytes), self.recorded.1 + 1);
    }

    /// Waits for [`Controller::open_recording`]'s answer and reports it.
    pub async fn complete_recording(
        &mut self,
        opened: Result<(PathBuf, oneshot::Receiver<Result<String, String>>), String>,
    ) -> Result<String, String> {
        let result = match opened {
            Ok((dir, rx)) => rx
                .await
                .unwrap_or_else(|_| Err("the simulation thread has ended".into()))
                .map(|m| format!("{m} to {}", dir.display())),
            Err(e) => Err(e),
        };
        self.set_record_enabled(result.is_ok());
        match &result {
            Ok(m) => (self.log)(false, m.clone()),
            Err(m) => (self.log)(true, m.clone()),
        }
        result
    }

    async fn start_recording(&mut self) -> Result<String, String> {
        let opened = self.open_recording();
        self.complete_recording(opened).await
    }

    async fn stop_recording(&mut self) -> Result<String, String> {
        let Some(recorder) = self.recorder.take() else {
            self.set_record_enabled(false);
            return Err("not recording".into());
        };
        let _ = self.ask(Command::StopRecording).await;
        let finished = tokio::task::spawn_blocking(move || recorder.join())
            .await
            .map_err(|e| format!("recorder: {e}"))?;
        self.count_recording(&finished.dir);
        self.set_record_enabled(false);
        let r = match finished.result {
            Ok(m) => Ok(format!(
                "bag {} closed: {} messages, {:.3} s{}",
                finished.dir.display(),
                m.message_count,
                m.duration_ns as f64 * 1e-9,
                finished
                    .ended
                    .map(|why| format!(" ({why})"))
                    .unwrap_or_default()
            )),
            Err(e) => Err(format!(
                "bag {}: recording failed: {e}",
                finished.dir.display()
            )),
        };
        match &r {
            Ok(m) => (self.log)(false, m.clone()),
            Err(m) => (self.log)(true, m.clone()),
        }
        r
    }

    /// Notices a recorder that ended by itself (a write error) and reports it.
    pub fn poll_recorder(&mut self) {
        if self.recorder.as_ref().is_some_and(BagRecorder::is_finished)
            && let Some(r) = self.recorder.take()
        {
            let f = r.join();
            self.count_recording(&f.dir);
            match f.result {
                Ok(m) => match f.ended {
                    Some(why) => (self.log)(
                        true,
                        format!(
                            "recording to {} ended: {why}; the bag is complete with {} messages; the simulation goes on",
                            f.dir.display(),
                            m.message_count
                        ),
                    ),
                    None => (self.log)(
                        false,
                        format!(
                            "bag {} closed: {} messages",
                            f.dir.display(),
                            m.message_count
                        ),
                    ),
                },
                Err(e) => (self.log)(
                    true,
                    format!(
                        "recording to {} stopped: {e}; what was flushed before is readable; the simulation goes on",
                        f.dir.display()
                    ),
                ),
            }
            self.set_record_enabled(false);
        }
    }

    /// Finishes a recording in progress (at shutdown).
    pub async fn shutdown(&mut self) {
        if self.recorder.is_some() {
            let _ = self.stop_recording().await;
        }
    }

    fn state(&self) -> u8 {
        if self.stopped {
            SimulationState::STATE_STOPPED
        } else if self.commands.paused() {
            SimulationState::STATE_PAUSED
        } else {
            SimulationState::STATE_PLAYING
        }
    }

    /// A refusal is RESULT_OPERATION_FAILED, as StepSimulation.srv asks of a step while
    /// running ("Calling with simulation not paused will return RESULT_OPERATION_FAILED").
    fn result(r: Result<String, String>) -> SimResult {
        match r {
            Ok(m) => SimResult::ok(m),
            Err(m) => SimResult::failed(SimResult::RESULT_OPERATION_FAILED, m),
        }
    }

    /// Runs one request.
    pub async fn handle(&mut self, c: Control) -> Effects {
        let mut effects = Effects::default();
        match c {
            Control::Pause(tx) => {
                let r = self.ask(Command::Pause).await;
                let _ = tx.send(trigger(r));
            }
            Control::Unpause(tx) => {
                let r = self.ask(Command::Resume).await;
                if r.is_ok() {
                    self.stopped = false;
                }
                let _ = tx.send(trigger(r));
            }
            Control::Reset(tx) => {
                let r = self.ask(Command::Reset).await;
                let _ = tx.send(trigger(r));
            }
            Control::StartRecording(tx) => {
                let r = self.start_recording().await;
                if let Some(tx) = tx {
                    let _ = tx.send(trigger(r));
                }
            }
            Control::StopRecording(tx) => {
                let r = self.stop_recording().await;
                if let Some(tx) = tx {
                    let _ = tx.send(trigger(r));
                }
            }
            Control::ResetSimulation(req, tx) => {
                use ResetSimulationRequest as R;
                let scope = req.scope;
                let whole = scope == R::SCOPE_DEFAULT
                    || scope == R::SCOPE_ALL
                    || scope & (R::SCOPE_TIME | R::SCOPE_STATE) == (R::SCOPE_TIME | R::SCOPE_STATE);
                let result = if whole {
                    Self::result(self.ask(Command::Reset).await)
                } else {
                    SimResult::failed(
                        SimResult::RESULT_FEATURE_UNSUPPORTED,
                        format!(
                            "scope {scope}: blade_node resets time and state together; allowed are SCOPE_DEFAULT (0), SCOPE_ALL (255) or SCOPE_TIME | SCOPE_STATE (3), with or without SCOPE_SPAWNED (nothing is spawned)"
                        ),
                    )
                };
                let _ = tx.send(ResetSimulationResponse { result });
            }
            Control::StepSimulation(steps, tx) => {
                // Answered by a task of its own when the steps are done: a long step must not
                // hold the controller, so that get_simulation_state, pause and reset are
                // answered meanwhile (pause and reset stop it).
                let (reply, answer) = oneshot::channel();
                match self.commands.send(Command::Step {
                    count: steps,
                    reply,
                }) {
                    Err(e) => {
                        let _ = tx.send(StepSimulationResponse {
                            result: Self::result(Err(e.to_string())),
                        });
                    }
                    Ok(()) => {
                        if (1..=super::runner::MAX_STEPS_PER_REQUEST).contains(&steps) {
                            self.stopped = false;
                        }
                        tokio::spawn(async move {
                            let r = answer
                                .await
                                .unwrap_or_else(|_| Err("the simulation thread has ended".into()));
                            let _ = tx.send(StepSimulationResponse {
                                result: Self::result(r),
                            });
                        });
                    }
                }
            }
            Control::GetSimulationState(tx) => {
                let _ = tx.send(GetSimulationStateResponse {
                    state: SimulationState {
                        state: self.state(),
                    },
                    result: SimResult::ok(
                        self.commands
                            .diverged()
                            .map(|d| format!("paused by itself: {d}; reset to go on"))
                            .unwrap_or_default(),
                    ),
                });
            }
            Control::SetSimulationState(target, tx) => {
                let result = self.set_state(target, &mut effects).await;
                let _ = tx.send(SetSimulationStateResponse { result });
            }
            Control::GetSimulatorFeatures(tx) => {
                use SimulatorFeatures as F;
                let _ = tx.send(GetSimulatorFeaturesResponse {
                    features: SimulatorFeatures {
                        features: [
                            F::SIMULATION_RESET,
                            F::SIMULATION_STATE_GETTING,
                            F::SIMULATION_STATE_SETTING,
                            F::SIMULATION_STATE_PAUSE,
                            F::STEP_SIMULATION_SINGLE,
                            F::STEP_SIMULATION_MULTIPLE,
                        ]
                        .map(u16::from)
                        .to_vec(),
                        spawn_formats: Vec::new(),
                        custom_info: format!(
                            "blade_dynamics {}: a turbine blade with an under-platform friction damper. A step is one integration step. Also std_srvs/Trigger pause, unpause, reset, start_recording, stop_recording.",
                            env!("CARGO_PKG_VERSION")
                        ),
                    },
                });
            }
        }
        effects
    }

    async fn set_state(&mut self, target: u8, effects: &mut Effects) -> SimResult {
        use SetSimulationStateResponse as R;
        use SimulationState as S;
        let current = self.state();
        if target == current {
            return SimResult::failed(
                R::ALREADY_IN_TARGET_STATE,
                format!("already in state {target}"),
            );
        }
        match target {
            S::STATE_PLAYING => {
                let r = self.ask(Command::Resume).await;
                if r.is_ok() {
                    self.stopped = false;
                }
                Self::result(r)
            }
            S::STATE_PAUSED => {
                let r = self.ask(Command::Pause).await;
                if r.is_ok() {
                    self.stopped = false;
                }
                Self::result(r)
            }
            S::STATE_STOPPED => {
                let paused = self.ask(Command::Pause).await;
                let r = match paused {
                    Ok(_) => self.ask(Command::Reset).await,
                    Err(e) => Err(e),
                };
                if r.is_ok() {
                    self.stopped = true;
                }
                Self::result(r.map(|_| "stopped: paused at t = 0".into()))
            }
            S::STATE_QUITTING => {
                effects.quit = true;
                SimResult::ok("quitting: the recording (if any) is finished first")
            }
            _ => SimResult::failed(
                R::INCORRECT_TRANSITION,
                format!(
                    "state {target}: allowed are STATE_STOPPED (0), STATE_PLAYING (1), STATE_PAUSED (2) and STATE_QUITTING (3)"
                ),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{ParameterSet, Value};

    fn params(max_size: i64, max_total_size: i64) -> Configuration {
        Configuration::default()
            .with_values([
                ("record.max_size", &Value::Integer(max_size)),
                ("record.max_total_size", &Value::Integer(max_total_size)),
            ])
            .unwrap()
    }

    /// The limit of the next recording names the parameter that sets it, so that a recording
    /// that reaches it says which to raise.
    #[test]
    fn the_recording_limit_names_the_parameter_that_sets_it() {
        let limit =
            |max, total, recorded| Controller::recording_limit(&params(max, total), recorded);
        let mb = 1 << 20;
        // record.max_size alone, or the smaller of the two.
        let l = limit(8 * mb, 0, (0, 0)).unwrap().unwrap();
        assert_eq!((l.bytes, l.parameter), (8 * mb as u64, "record.max_size"));
        let l = limit(8 * mb, 100 * mb, (10 * mb as u64, 1))
            .unwrap()
            .unwrap();
        assert_eq!(l.parameter, "record.max_size");
        // What record.max_total_size leaves, when it is less than record.max_size, or alone.
        let l = limit(8 * mb, 12 * mb, (10 * mb as u64, 2))
            .unwrap()
            .unwrap();
        assert_eq!(l.bytes, 2 * mb as u64);
        assert!(
            l.parameter.contains("record.max_total_size"),
            "{}",
            l.parameter
        );
        let l = limit(0, 12 * mb, (10 * mb as u64, 2)).unwrap().unwrap();
        assert!(
            l.parameter.contains("record.max_total_size"),
            "{}",
            l.parameter
        );
        // No limit at all, and nothing left.
        assert_eq!(limit(0, 0, (10 * mb as u64, 2)).unwrap(), None);
        let e = limit(8 * mb, 12 * mb, (12 * mb as u64, 3)).unwrap_err();
        assert!(e.contains("record.max_total_size"), "{e}");
        // The bag's error says it.
        let e = crate::bag::BagError::SizeLimit { limit: l };
        assert!(e.to_string().contains("record.max_total_size"), "{e}");
    }
}
