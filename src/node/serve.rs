//! The node's services: their endpoints, the waits before a reply, and the dispatch of each
//! request to the controller or the parameter services.

use super::*;

/// A `get_type_description` request with where its answer goes.
pub(super) type TypeDescriptionRequest = (
    type_description_service::GetTypeDescriptionRequest,
    tokio::sync::oneshot::Sender<type_description_service::GetTypeDescriptionResponse>,
);

/// Requests waiting for the main loop (the controller's), beyond which requests are refused
/// and counted (`requests`).
pub const CONTROL_QUEUE_DEPTH: usize = 256;

/// What serving a service needs: the node, its participant and configuration, the service
/// mapping, the log and the endpoints' type hashes.
pub(super) struct Services<'a> {
    pub(super) node: &'a mut Node,
    pub(super) dp: &'a rustdds::DomainParticipant,
    pub(super) cfg: &'a NodeConfig,
    pub(super) mapping: ros2_client::ServiceMapping,
    pub(super) log: &'a log::Log,
    pub(super) type_hashes: &'a EndpointTypeHashes,
}

impl Services<'_> {
    /// Every service of the node: the control services (Trigger and simulation_interfaces; a
    /// read-only node, `control.read_only`, only those that read) into the controller's queue
    /// `control`, the parameter services into `params`, `get_type_description` into `types`.
    pub(super) fn serve_all(
        &mut self,
        control: &tokio::sync::mpsc::Sender<Control>,
        params: &tokio::sync::mpsc::Sender<ParameterRequest>,
        types: &tokio::sync::mpsc::Sender<TypeDescriptionRequest>,
    ) -> Result<(), StartError> {
        type MakeTrigger =
            fn(msg::TriggerRequest, tokio::sync::oneshot::Sender<msg::TriggerResponse>) -> Control;
        let triggers: [(&str, MakeTrigger); 5] = [
            ("pause", |_, tx| Control::Pause(tx)),
            ("unpause", |_, tx| Control::Unpause(tx)),
            ("reset", |_, tx| Control::Reset(tx)),
            ("start_recording", |_, tx| Control::StartRecording(Some(tx))),
            ("stop_recording", |_, tx| Control::StopRecording(Some(tx))),
        ];
        if !self.cfg.parameters.settings.control.read_only {
            for (name, make) in triggers {
                self.control::<Trigger>(name, control, make)?;
            }
            self.control::<ResetSimulation>("reset_simulation", control, Control::ResetSimulation)?;
            self.control::<StepSimulation>("step_simulation", control, |r, tx| {
                Control::StepSimulation(r.steps, tx)
            })?;
            self.control::<SetSimulationState>("set_simulation_state", control, |r, tx| {
                Control::SetSimulationState(r.state.state, tx)
            })?;
        }
        self.control::<GetSimulationState>("get_simulation_state", control, |_, tx| {
            Control::GetSimulationState(tx)
        })?;
        self.control::<GetSimulatorFeatures>("get_simulator_features", control, |_, tx| {
            Control::GetSimulatorFeatures(tx)
        })?;
        self.parameters(params)?;
        let fqn = self.cfg.fqn();
        self.serve::<msg::GetTypeDescription, _>(
            &format!("{fqn}/get_type_description"),
            types,
            |request, answer| (request, answer),
        )
    }

    /// The six parameter services (`parameter_services`), under the node's name.
    pub(super) fn parameters(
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
    pub(super) fn control<S: RosService>(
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
    pub(super) fn serve<S: RosService, T: Send + 'static>(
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
pub(super) const REPLY_MATCH_WAIT: std::time::Duration = std::time::Duration::from_secs(1);

/// What [`client_reader_ready`] found of the reader a reply is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ReplyReader {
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
pub(super) async fn client_reader_ready(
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
