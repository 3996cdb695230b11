//! The shells' settings: how the node runs the simulation (pacing and rates), lossless
//! batching, recording and access control. They sit beside the physics ([`Parameters`], the
//! core's) in one parameters file and one set of ROS 2 parameters ([`Configuration`]), with
//! the same names, YAML keys and docs' table as before they were apart; the core knows nothing
//! of them.

use crate::config::{
    ConfigErrors, Param, ParamInfo, ParamSpec, ParameterSet, Parameters, Rule, TextRule, Value,
    define_parameters, invalid, shown_number,
};
use std::sync::LazyLock;

define_parameters! {
    /// The shells' settings: the node's pacing and rates, batching, recording, access control.
    Settings, SETTINGS;
    /// How the ROS 2 node runs the simulation (top-level names, as ROS users expect them).
    node(""): NodeParams {
        /// Pacing: simulated seconds per wall second (1 real time, 0.1 slow motion, 10 faster, 0 as fast as possible).
        real_time_factor: f64 = 1.0, unit "-", Rule::NonNegative, live true;
        /// Rate of `state`, `joint_states` and `contact_wrench`, in simulated time.
        publish_rate: f64 = 100.0, unit "Hz", Rule::PositiveAtMost(MAX_RATE), live true;
        /// Publish `/clock` (rosgraph_msgs/Clock) with the simulated time.
        publish_clock: bool = true, unit "-", Rule::Any, live true;
        /// Rate of the `stats` topic, in wall time.
        stats_rate: f64 = 1.0, unit "Hz", Rule::PositiveAtMost(MAX_STATS_RATE), live true;
    }
    /// Lossless streaming: every sample at `batch.sample_rate`, grouped per batch period (`state_batch`).
    batch("batch."): BatchParams {
        /// Publish `state_batch`.
        enabled: bool = true, unit "-", Rule::Any, live false;
        /// Sample rate of `state_batch`, in simulated time; the sample interval is rounded to a whole number of steps (each message states its exact sample_period).
        sample_rate: f64 = 10000.0, unit "Hz", Rule::PositiveAtMost(MAX_RATE), live false;
        /// Simulated time covered by one `state_batch` message.
        period: f64 = 0.01, unit "s", Rule::Positive, live false;
    }
    /// Recording to a rosbag2 directory in MCAP storage, in-process and lossless (the node's topics, `/clock` and `events`).
    record("record."): RecordParams {
        /// Record while true; each change to true starts a new bag at `record.path`.
        enabled: bool = false, unit "-", Rule::Any, live true;
        /// Bag directory of the next recording, relative to the node's recording directory (`--record-dir`, default the working directory); it must not exist yet. Empty: `<node>_YYYY_MM_DD-HH_MM_SS`, as rosbag2 names its bags.
        path: String = String::new(), unit "-", Rule::Text(&BAG_PATH), live true;
        /// Record every integration step on `state_batch` instead of every sample at `batch.sample_rate` (taken at the start of a recording).
        every_step: bool = false, unit "-", Rule::Any, live true;
        /// Largest size of a recording's messages (bytes; 0: no limit); when the next message would pass it the recording ends cleanly with a reason, as rosbag2 ends a bag at --max-bag-size. Fixed at start.
        max_size: i64 = 4_294_967_296, unit "B", Rule::IntegerAtLeast(0), live false;
        /// Largest size of all the recordings of this node together, since it started (bytes of their files on disk; 0: no limit): a recording is given at most what is left (it ends cleanly there, as at `record.max_size`), and one asked for when nothing is left is refused with the reason. A bound on what anyone who may start recordings can make the node write. Fixed at start.
        max_total_size: i64 = 17_179_869_184, unit "B", Rule::IntegerAtLeast(0), live false;
    }
    /// Who may steer the node.
    control("control."): ControlParams {
        /// Publish only: no command topics and no control services (pause, reset, step, recording, simulation state), and every parameter set refused; for a node that others on the domain must not steer. Fixed at start.
        read_only: bool = false, unit "-", Rule::Any, live false;
    }
}

/// Smallest `real_time_factor` but 0 (slower would wait hours per publication).
pub const MIN_REAL_TIME_FACTOR: f64 = 1e-3;

/// Most integration steps in one `batch.period` (a batch's samples are held in memory).
pub const MAX_SAMPLES_PER_BATCH: f64 = 1e6;

/// Highest rate of the sampled topics (`publish_rate`, `batch.sample_rate`; Hz): one sample a
/// step at the smallest step, 1 / [`crate::config::MIN_STEP`]; the node also holds them to 1 /
/// `integration.step`.
pub const MAX_RATE: f64 = 1e9;

/// Highest `stats_rate` (Hz, wall time): a thousand reports a second is more than any monitor
/// reads.
pub const MAX_STATS_RATE: f64 = 1e3;

/// Longest `record.path` (bytes).
pub const MAX_BAG_PATH: usize = 1024;
/// Longest component of `record.path` (bytes; `NAME_MAX` of Linux file systems).
pub const MAX_BAG_COMPONENT: usize = 255;

/// The rule of `record.path`: empty, or a plain relative path inside the recording directory.
pub static BAG_PATH: TextRule = TextRule {
    allowed: || {
        format!(
            "empty, or a relative path inside the node's recording directory (--record-dir): \
             components of 1 to {MAX_BAG_COMPONENT} bytes separated by `/`, none `.` or `..`, \
             no control characters, at most {MAX_BAG_PATH} bytes in all"
        )
    },
    problem: bag_path_problem,
};

/// What is wrong with `path` as a bag directory name inside the recording directory, if
/// anything: absolute, `..` or `.`, an empty component, a control character (a newline would
/// forge log lines), a backslash, or too long. Empty is allowed (a name from the time).
pub fn bag_path_problem(path: &str) -> Option<String> {
    if path.is_empty() {
        return None;
    }
    if path.len() > MAX_BAG_PATH {
        return Some(format!("{} bytes long", path.len()));
    }
    if let Some(c) = path.chars().find(|c| c.is_control()) {
        return Some(format!("contains the control character {c:?}"));
    }
    if path.starts_with('/') {
        return Some("is absolute".into());
    }
    if path.contains('\\') {
        return Some("contains a backslash".into());
    }
    for c in path.split('/') {
        match c {
            "" => return Some("has an empty component (`//` or a trailing `/`)".into()),
            "." | ".." => return Some(format!("has a `{c}` component")),
            c if c.len() > MAX_BAG_COMPONENT => {
                return Some(format!("has a component of {} bytes", c.len()));
            }
            _ => {}
        }
    }
    None
}

/// The whole parameter set of a node or a run: the simulation's [`Parameters`] and the
/// shells' [`Settings`], in one parameters file and one set of ROS 2 parameters.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Configuration {
    /// The simulation's parameters (the core's).
    pub physics: Parameters,
    /// The shells' settings.
    pub settings: Settings,
}

/// A parameter of a [`Configuration`]: a row of the physics' table or of the settings'.
#[derive(Debug, Clone, Copy)]
pub enum ConfigParam {
    /// A row of [`crate::config::PARAMETERS`].
    Physics(&'static ParamSpec<Parameters>),
    /// A row of [`SETTINGS`].
    Setting(&'static ParamSpec<Settings>),
}

impl std::ops::Deref for ConfigParam {
    type Target = ParamInfo;
    fn deref(&self) -> &ParamInfo {
        self.info()
    }
}

impl Param<Configuration> for ConfigParam {
    fn info(self) -> &'static ParamInfo {
        match self {
            ConfigParam::Physics(s) => &s.info,
            ConfigParam::Setting(s) => &s.info,
        }
    }
    fn value_in(self, c: &Configuration) -> Value {
        match self {
            ConfigParam::Physics(s) => (s.get)(&c.physics),
            ConfigParam::Setting(s) => (s.get)(&c.settings),
        }
    }
    fn write(self, c: &mut Configuration, value: &Value) -> Result<(), crate::config::Mismatch> {
        match self {
            ConfigParam::Physics(s) => (s.set)(&mut c.physics, value),
            ConfigParam::Setting(s) => (s.set)(&mut c.settings, value),
        }
    }
}

/// Where each group of settings sits among the physics' groups in the parameters files and
/// the docs' table: before the physics group named second (a group of neither list goes
/// last). The order users have always seen: the node's own names and batching first, then
/// the physics, with recording and access control before the mistuning.
const PLACES: [(&str, &str); 4] = [
    ("", "blade."),
    ("batch.", "blade."),
    ("record.", "mistuning."),
    ("control.", "mistuning."),
];

/// The group of a dotted name with its dot (`blade.`), or `` for a top-level name.
fn group(name: &str) -> &str {
    name.rfind('.').map_or("", |i| &name[..=i])
}

/// The settings of group `g`, in their table's order.
fn settings_in(g: &str) -> impl Iterator<Item = ConfigParam> + '_ {
    SETTINGS
        .iter()
        .filter(move |s| group(s.name) == g)
        .map(ConfigParam::Setting)
}

/// Every parameter of a [`Configuration`], in order ([`PLACES`]): the physics' table with each
/// settings group before the physics group it is placed at, then the settings groups placed
/// nowhere that exists.
static ORDER: LazyLock<Vec<ConfigParam>> = LazyLock::new(|| {
    let mut order = Vec::with_capacity(crate::config::PARAMETERS.len() + SETTINGS.len());
    let mut placed = [false; PLACES.len()];
    for p in crate::config::PARAMETERS {
        for (i, (g, before)) in PLACES.iter().enumerate() {
            if !placed[i] && *before == group(p.name) {
                placed[i] = true;
                order.extend(settings_in(g));
            }
        }
        order.push(ConfigParam::Physics(p));
    }
    for (i, (g, _)) in PLACES.iter().enumerate() {
        if !placed[i] {
            order.extend(settings_in(g));
        }
    }
    order.extend(
        SETTINGS
            .iter()
            .filter(|s| !PLACES.iter().any(|(g, _)| group(s.name) == *g))
            .map(ConfigParam::Setting),
    );
    order
});

impl ParameterSet for Configuration {
    type Param = ConfigParam;

    fn params() -> impl Iterator<Item = ConfigParam> {
        ORDER.iter().copied()
    }

    fn check_between(&self, errors: &mut ConfigErrors) {
        self.physics.check_between(errors);
    }

    fn constraints(name: &str) -> String {
        let physics = Parameters::constraints(name);
        if !physics.is_empty() {
            return physics;
        }
        match name {
            "publish_rate" => "must be <= 1 / integration.step".to_string(),
            "batch.sample_rate" => {
                "must be <= 1 / integration.step (when batch.enabled)".to_string()
            }
            "batch.period" => format!(
                "must be >= 1 / batch.sample_rate and <= {MAX_SAMPLES_PER_BATCH:.0} / max(disc.blades, 1) integration steps (when batch.enabled)"
            ),
            "real_time_factor" => {
                format!("0 (as fast as possible) or >= {MIN_REAL_TIME_FACTOR} (slow motion)")
            }
            _ => String::new(),
        }
    }
}

impl Configuration {
    /// The rules of what a node publishes and records, on top of [`ParameterSet::validate`]:
    /// rates against the step, the batch period, slow motion. The node applies them at start
    /// and to every parameter set, and so does a recording (`blade_sim run --bag`); an offline
    /// run that publishes nothing is not held to them.
    pub fn validate_publishing(&self) -> Result<(), ConfigErrors> {
        let mut errors = ConfigErrors::new();
        let h = self.physics.integration.step;
        let batch = self.settings.batch.enabled;
        let rates = [
            ("publish_rate", self.settings.node.publish_rate, true),
            ("batch.sample_rate", self.settings.batch.sample_rate, batch),
        ];
        for (name, rate, _) in rates.into_iter().filter(|r| r.2) {
            if rate * h > 1.0 + 1e-9 {
                errors.push(invalid(
                    name,
                    rate,
                    format!(
                        "at most 1 / integration.step = {} Hz",
                        shown_number(1.0 / h)
                    ),
                ));
            }
        }
        if batch && self.settings.batch.period < 1.0 / self.settings.batch.sample_rate {
            errors.push(invalid(
                "batch.period",
                self.settings.batch.period,
                format!(
                    "at least one sample period, 1 / batch.sample_rate = {} s",
                    shown_number(1.0 / self.settings.batch.sample_rate)
                ),
            ));
        }
        let rtf = self.settings.node.real_time_factor;
        if rtf != 0.0 && rtf < MIN_REAL_TIME_FACTOR {
            errors.push(invalid(
                "real_time_factor",
                rtf,
                format!("0 (as fast as possible) or at least {MIN_REAL_TIME_FACTOR} (slow motion)"),
            ));
        }
        // A batch holds a sample of every sector: the bound is on sector-samples, so that a
        // disc's batch (and a recording of its every step) stays as large as a blade's can be.
        let sectors = self.physics.disc.blades.max(1) as f64;
        if self.settings.batch.period / self.physics.integration.step * sectors
            > MAX_SAMPLES_PER_BATCH
        {
            errors.push(invalid(
                "batch.period",
                self.settings.batch.period,
                if sectors > 1.0 {
                    format!(
                        "at most {} integration steps of {} s on this disc of {sectors} blades ({MAX_SAMPLES_PER_BATCH:.0} sector-samples: a batch, and a recording of every step, holds one period of every blade)",
                        shown_number((MAX_SAMPLES_PER_BATCH / sectors).floor()),
                        shown_number(self.physics.integration.step)
                    )
                } else {
                    format!(
                        "at most {MAX_SAMPLES_PER_BATCH:.0} integration steps of {} s (a batch, and a recording of every step, holds one period)",
                        shown_number(self.physics.integration.step)
                    )
                },
            ));
        }
        errors.into_result()
    }

    /// [`ParameterSet::validate`] and [`Configuration::validate_publishing`]: every rule of a node.
    pub fn validate_for_node(&self) -> Result<(), ConfigErrors> {
        self.validate()?;
        self.validate_publishing()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A batch holds a sample of every blade: its period is bounded by sector-samples, so a
    /// disc of 144 blades takes a 1 s batch period no more than a blade takes 20 s of them.
    #[test]
    fn a_discs_batch_period_is_bounded_by_its_blades() {
        let mut c = Configuration::default();
        c.settings.batch.period = 1.0;
        assert!(c.validate_publishing().is_ok(), "50 000 samples of a blade");
        c.physics.disc.blades = 144;
        let e = c.validate_publishing().unwrap_err().to_string();
        assert!(
            e.contains("batch.period")
                && e.contains("at most 6944 integration steps")
                && e.contains("144 blades"),
            "{e}"
        );
        c.settings.batch.period = 0.01;
        c.physics.disc.blades = 1024;
        assert!(
            c.validate_publishing().is_ok(),
            "the defaults on the largest disc"
        );
    }

    #[test]
    fn every_parameter_is_in_the_order_once() {
        let names: Vec<&str> = Configuration::params().map(|p| p.name).collect();
        assert_eq!(
            names.len(),
            crate::config::PARAMETERS.len() + SETTINGS.len()
        );
        let mut unique = names.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), names.len());
        assert_eq!(&names[..2], ["real_time_factor", "publish_rate"]);
        let at = |n: &str| names.iter().position(|x| *x == n).unwrap();
        assert!(at("batch.period") < at("blade.mass"));
        assert!(at("simulation.baseline") < at("record.enabled"));
        assert!(at("control.read_only") < at("mistuning.scatter"));
    }
}
