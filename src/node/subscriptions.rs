//! The command subscriptions: each message decoded, checked and turned into a command for the
//! simulation thread, a refusal said on `/rosout`.

use super::*;

/// The command topics: each message is validated against the current configuration and
/// forwarded to the simulation thread, or refused with a reason. An excitation command changes
/// the owner's parameters.
pub(super) fn subscribe_commands(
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
            let r = commands::disc_speed(&c, &params.lock().physics, "disc_speed_cmd")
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
                let r = commands::disc_speed(&m, &params.lock().physics, "disc_speed_command")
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
pub(super) enum Refused {
    /// Not valid against the current configuration.
    Invalid(commands::CommandError),
    /// Valid, but not queued (the queue is full, or the thread has ended).
    Dropped(runner::QueueError),
}

/// Runs `f` on every message of `sub`. A message that does not decode is reported on
/// `/rosout` and skipped: the subscription, like the simulation, goes on.
pub(super) fn each_message<M: RosMessage + Send + Sync>(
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
pub(super) fn decode_reason(e: &ros2_client::ReadError) -> String {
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
pub(super) fn update_excitation(
    owner: &ParameterOwner,
    commands: &runner::CommandSender,
    f: impl FnOnce(&Parameters) -> Result<Excitation, commands::CommandError>,
) -> Result<(), Refused> {
    owner.update(|p| {
        // `p` is the owner's copy to change: a refusal below leaves the owner as it was.
        let next = f(&p.physics).map_err(Refused::Invalid)?;
        p.physics.excitation.amplitude = next.amplitude;
        p.physics.excitation.engine_order = next.engine_order;
        p.physics.excitation.phase = next.phase_form;
        commands
            .send(Command::Excitation(next))
            .map_err(Refused::Dropped)
    })
}
