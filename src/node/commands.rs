//! Validation of the node's command messages against the configuration: what is accepted, and
//! for what is not, a message naming the value and the allowed range. Pure functions.

use super::msg::{DiscSpeedCommand, ExcitationCommand};
use crate::config::Parameters;
use crate::model::{Excitation, PhaseForm};
use thiserror::Error;

/// A rejected command; the simulation is left unchanged.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("rejected {command}: {field} = {value}; allowed: {allowed}")]
pub struct CommandError {
    /// Which command (topic).
    pub command: &'static str,
    /// The offending field.
    pub field: &'static str,
    /// Its value.
    pub value: String,
    /// What is accepted.
    pub allowed: String,
}

fn reject(
    command: &'static str,
    field: &'static str,
    value: impl ToString,
    allowed: String,
) -> CommandError {
    CommandError {
        command,
        field,
        value: value.to_string(),
        allowed,
    }
}

/// A validated speed change: target (rad/s) and ramp time (s).
pub fn disc_speed(
    cmd: &DiscSpeedCommand,
    p: &Parameters,
    command: &'static str,
) -> Result<(f64, f64), CommandError> {
    let max = p.disc.max_speed;
    let target = cmd.target_speed;
    if !(target.is_finite() && (0.0..=max).contains(&target)) {
        return Err(reject(
            command,
            "target_speed",
            target,
            format!("a speed in [0, disc.max_speed = {max}] rad/s"),
        ));
    }
    let ramp = cmd.ramp_time;
    if !ramp.is_finite() || ramp < 0.0 {
        return Err(reject(
            command,
            "ramp_time",
            ramp,
            "a duration > 0 s, or 0 for disc.ramp_time".into(),
        ));
    }
    Ok((target, if ramp == 0.0 { p.disc.ramp_time } else { ramp }))
}

/// A validated excitation, starting from the current one.
pub fn excitation(
    cmd: &ExcitationCommand,
    current: &Excitation,
) -> Result<Excitation, CommandError> {
    const C: &str = "excitation_cmd";
    if !(cmd.amplitude.is_finite() && cmd.amplitude >= 0.0) {
        return Err(reject(
            C,
            "amplitude",
            cmd.amplitude,
            "a finite force >= 0 N".into(),
        ));
    }
    if !(cmd.engine_order.is_finite() && cmd.engine_order > 0.0) {
        return Err(reject(
            C,
            "engine_order",
            cmd.engine_order,
            "a finite number > 0".into(),
        ));
    }
    let phase_form = match cmd.phase_form.as_str() {
        "" => current.phase_form,
        s => PhaseForm::from_name(s).ok_or_else(|| {
            reject(
                C,
                "phase_form",
                crate::config::shown(s),
                format!(
                    "one of {}, or empty to keep it",
                    PhaseForm::NAMES.join(", ")
                ),
            )
        })?,
    };
    Ok(Excitation {
        amplitude: cmd.amplitude,
        engine_order: cmd.engine_order,
        phase_form,
    })
}

/// A validated amplitude alone (std_msgs/Float64 on `excitation_amplitude_cmd`).
pub fn amplitude(value: f64, current: &Excitation) -> Result<Excitation, CommandError> {
    if !(value.is_finite() && value >= 0.0) {
        return Err(reject(
            "excitation_amplitude_cmd",
            "data",
            value,
            "a finite force >= 0 N".into(),
        ));
    }
    Ok(Excitation {
        amplitude: value,
        ..*current
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_commands_name_the_value_and_the_range() {
        let p = Parameters::default();
        for bad in [f64::NAN, f64::INFINITY, -1.0, 3000.5] {
            let cmd = DiscSpeedCommand {
                target_speed: bad,
                ramp_time: 0.0,
            };
            let e = disc_speed(&cmd, &p, "disc_speed_cmd").unwrap_err();
            assert!(e.to_string().contains("disc.max_speed = 3000"), "{e}");
        }
        let ok = DiscSpeedCommand {
            target_speed: 300.0,
            ramp_time: 0.0,
        };
        assert_eq!(disc_speed(&ok, &p, "disc_speed_cmd").unwrap(), (300.0, 1.0));
        let cur = p.excitation();
        assert!(amplitude(-1.0, &cur).is_err());
        let e = excitation(
            &ExcitationCommand {
                amplitude: 100.0,
                engine_order: 0.0,
                phase_form: String::new(),
            },
            &cur,
        )
        .unwrap_err();
        assert_eq!(e.field, "engine_order");
        let e = excitation(
            &ExcitationCommand {
                amplitude: 100.0,
                engine_order: 2.0,
                phase_form: "sideways".into(),
            },
            &cur,
        )
        .unwrap_err();
        assert!(e.to_string().contains("paper, integrated"));
    }
}
