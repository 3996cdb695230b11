//! Validation of the node's command messages against the configuration: what is accepted, and
//! for what is not, a message naming the value and the allowed range. Pure functions.

use super::msg::{DiscSpeedCommand, ExcitationCommand};
use crate::config::{MAX_AMPLITUDE, Parameters};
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

/// A number as messages show it: the shortest text that reads back to it (`1e300`, not 301
/// digits).
fn number(x: f64) -> String {
    format!("{x:?}")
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
            number(target),
            format!("a speed in [0, disc.max_speed = {max}] rad/s"),
        ));
    }
    let ramp = cmd.ramp_time;
    let min = p.min_ramp_time();
    if !(ramp.is_finite() && (ramp == 0.0 || ramp >= min)) {
        return Err(reject(
            command,
            "ramp_time",
            number(ramp),
            format!(
                "a duration of at least {min:e} s ({} integration steps), or 0 for disc.ramp_time",
                crate::config::MIN_RAMP_STEPS
            ),
        ));
    }
    Ok((target, if ramp == 0.0 { p.disc.ramp_time } else { ramp }))
}

fn check_amplitude(command: &'static str, field: &'static str, a: f64) -> Result<(), CommandError> {
    if a.is_finite() && (0.0..=MAX_AMPLITUDE).contains(&a) {
        return Ok(());
    }
    Err(reject(
        command,
        field,
        number(a),
        format!("a force in [0, {MAX_AMPLITUDE:e}] N"),
    ))
}

/// A validated excitation, starting from the one of `p`.
pub fn excitation(cmd: &ExcitationCommand, p: &Parameters) -> Result<Excitation, CommandError> {
    const C: &str = "excitation_cmd";
    let current = p.excitation();
    check_amplitude(C, "amplitude", cmd.amplitude)?;
    let max_eo = p.max_engine_order();
    if !(cmd.engine_order.is_finite() && cmd.engine_order > 0.0 && cmd.engine_order <= max_eo) {
        return Err(reject(
            C,
            "engine_order",
            number(cmd.engine_order),
            format!(
                "a number > 0 and <= {max_eo:.4e} (pi / (disc.max_speed integration.step): the \
                 step samples the excitation at least twice per period)"
            ),
        ));
    }
    if p.bladed_disc_on()
        && p.excitation.nodal_diameter == -1
        && !(cmd.engine_order.fract() == 0.0 && cmd.engine_order < 1e15)
    {
        return Err(reject(
            C,
            "engine_order",
            number(cmd.engine_order),
            format!(
                "an integer on this bladed disc of {} blades: with excitation.nodal_diameter -1 \
                 the forcing's nodal diameter is EO mod N",
                p.disc.blades
            ),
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
pub fn amplitude(value: f64, p: &Parameters) -> Result<Excitation, CommandError> {
    check_amplitude("excitation_amplitude_cmd", "data", value)?;
    Ok(Excitation {
        amplitude: value,
        ..p.excitation()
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
        // A ramp shorter than 10 steps would accelerate beyond what the step resolves.
        for bad in [1e-300, 1e-5, -1.0, f64::NAN] {
            let cmd = DiscSpeedCommand {
                target_speed: 300.0,
                ramp_time: bad,
            };
            let e = disc_speed(&cmd, &p, "disc_speed_cmd").unwrap_err();
            assert!(
                e.to_string()
                    .contains("at least 2e-4 s (10 integration steps)"),
                "{e}"
            );
        }
        let short = DiscSpeedCommand {
            target_speed: 300.0,
            ramp_time: 2e-4,
        };
        assert_eq!(
            disc_speed(&short, &p, "disc_speed_cmd").unwrap(),
            (300.0, 2e-4)
        );
        for bad in [-1.0, 1.000001e6, 1e300, f64::INFINITY] {
            let e = amplitude(bad, &p).unwrap_err();
            assert!(e.to_string().contains("a force in [0, 1e6] N"), "{e}");
            assert!(e.to_string().len() < 120, "{e}");
        }
        assert_eq!(amplitude(1e6, &p).unwrap().amplitude, 1e6);
        // pi / (3000 rad/s 2e-5 s) = 52.36
        let e = excitation(
            &ExcitationCommand {
                amplitude: 100.0,
                engine_order: 53.0,
                phase_form: String::new(),
            },
            &p,
        )
        .unwrap_err();
        assert!(e.to_string().contains("<= 5.2360e1"), "{e}");
        let e = excitation(
            &ExcitationCommand {
                amplitude: 100.0,
                engine_order: 0.0,
                phase_form: String::new(),
            },
            &p,
        )
        .unwrap_err();
        assert_eq!(e.field, "engine_order");
        let e = excitation(
            &ExcitationCommand {
                amplitude: 100.0,
                engine_order: 2.0,
                phase_form: "sideways".into(),
            },
            &p,
        )
        .unwrap_err();
        assert!(e.to_string().contains("paper, integrated"));
    }

    /// On a bladed disc whose nodal diameter follows the engine order, a fractional engine
    /// order has no nodal diameter: refused, saying why; an integer one, or a fixed nodal
    /// diameter, is taken.
    #[test]
    fn a_disc_takes_only_integer_engine_orders_when_the_diameter_follows_them() {
        let mut p = Parameters::default();
        p.disc.blades = 24;
        let cmd = |engine_order| ExcitationCommand {
            amplitude: 100.0,
            engine_order,
            phase_form: String::new(),
        };
        let e = excitation(&cmd(2.5), &p).unwrap_err();
        assert_eq!(e.field, "engine_order");
        assert!(
            e.to_string()
                .contains("an integer on this bladed disc of 24 blades"),
            "{e}"
        );
        assert_eq!(excitation(&cmd(21.0), &p).unwrap().engine_order, 21.0);
        p.excitation.nodal_diameter = 3;
        assert_eq!(excitation(&cmd(2.5), &p).unwrap().engine_order, 2.5);
        p.disc.blades = 1;
        p.excitation.nodal_diameter = -1;
        assert_eq!(excitation(&cmd(2.5), &p).unwrap().engine_order, 2.5);
    }
}
