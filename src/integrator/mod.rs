//! The stepper: fixed-step classical RK4 (as in the paper) with the contact state frozen inside
//! a step and every contact transition located inside the step by bisection.
//!
//! One call of [`Simulation::step`] advances the damped system and, alongside, the undamped
//! baseline blade by the fixed step `h` and returns the [`Sample`] at the end of the step, so the
//! output lies on a uniform time grid `t_n = n h`. Within a step:
//!
//! 1. RK4 over the whole step in the current contact state; the rates at the end are kept (they
//!    are the first stage of the next step, so a step costs four evaluations of the equations).
//! 2. If the contact law (`model::friction`) asks for a transition at the end of the step, the
//!    instant where it first does is bracketed by bisection on the length `τ` of an RK4 sub-step
//!    from the start, until the bracket is shorter than `event_tolerance` (about 1e-12 s). The
//!    state at the upper end of the bracket is taken, the transition applied, and the rest of the
//!    step integrated in the new state; this repeats if that part needs a transition too.
//!
//! Away from transitions the solution is fourth-order accurate; a transition costs about
//! `log2(h / event_tolerance)` extra sub-steps. The step loop allocates nothing, does no I/O and
//! calls nothing through a trait object.
//! Position in the data flow: validated model + drive -> [`Simulation`] -> samples.

pub mod disc;
mod drive_cursor;
mod rk4;
mod step_map;
mod sub_step_polynomial;

use crate::model::equations::{
    Coefficients, DampedRates, DampedState, Powers, UndampedState, damped_rates, damped_rates_with,
    mechanical_energy,
};
use crate::model::friction::ContactKinematics;
use crate::model::{
    BladeDamper, Contact, ContactKind, DiscMotion, Drive, DriveSample, Excitation, Transition,
};
pub use disc::{DiscSample, DiscSimulation, DiscTransition, SectorSample, Side};
use drive_cursor::DriveCursor;
use rk4::{DampedStep, damped_step, damped_step_with, undamped_step};
use step_map::{StepMaps, UndampedStepMap};
use sub_step_polynomial::SubStepPolynomial;

/// Most transitions handled inside one step before the rest of the step is accepted as is
/// (guards against endless switching at a grazing contact; counted when it happens).
pub const MAX_EVENTS_PER_STEP: usize = 16;

/// A contact transition as located inside a step: when it happened and the contact's state
/// at that instant (f1 and N are continuous across it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransitionEvent {
    /// Located time (s) (within `event_tolerance`).
    pub time: f64,
    /// What changed.
    pub transition: Transition,
    /// Normal load N at the transition (N).
    pub normal_load: f64,
    /// Friction force f1 at the transition (N).
    pub friction_force: f64,
    /// Relative displacement y1 − y2 at the transition (m).
    pub relative_displacement: f64,
}

/// Integration settings (validated by `crate::config`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegrationSettings {
    /// Fixed time step h (s).
    pub step: f64,
    /// Width (s) to which a transition is located by bisection.
    pub event_tolerance: f64,
    /// Keep the energy account (work in, dissipation by kind). It needs the stage values of
    /// every step, so it turns off the precomputed step map (`step_map`) and costs speed.
    pub energy_account: bool,
}

impl Default for IntegrationSettings {
    fn default() -> Self {
        Self {
            step: 2e-5,
            event_tolerance: 1e-12,
            energy_account: false,
        }
    }
}

/// Counts of contact transitions by kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct TransitionCounts {
    /// Stick → slip.
    pub stick_to_slip: u64,
    /// Slip → stick.
    pub slip_to_stick: u64,
    /// Stick or slip → separated.
    pub separation: u64,
    /// Separated → stick.
    pub recontact: u64,
    /// Steps in which [`MAX_EVENTS_PER_STEP`] was reached (expected 0).
    pub event_limit_reached: u64,
}

impl TransitionCounts {
    fn count(&mut self, t: Transition) {
        match t {
            Transition::StickToSlip => self.stick_to_slip += 1,
            Transition::SlipToStick => self.slip_to_stick += 1,
            Transition::Separation => self.separation += 1,
            Transition::Recontact => self.recontact += 1,
        }
    }

    /// All transitions.
    pub fn total(&self) -> u64 {
        self.stick_to_slip + self.slip_to_stick + self.separation + self.recontact
    }
}

/// Energy account of the damped system since t = 0 (J).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct EnergyAccount {
    /// Work of the excitation and of the tangential inertial forces.
    pub input: f64,
    /// Dissipated by the blade's viscous damping c1.
    pub blade_damping: f64,
    /// Dissipated by the damper's viscous damping c2.
    pub damper_damping: f64,
    /// Dissipated by sliding friction.
    pub friction: f64,
    /// Spring energy of the contact released at separations.
    pub separation: f64,
}

impl EnergyAccount {
    fn add(&mut self, w: &Powers) {
        self.input += w.input;
        self.blade_damping += w.blade_damping;
        self.damper_damping += w.damper_damping;
        self.friction += w.friction;
    }

    /// Everything dissipated.
    pub fn dissipated(&self) -> f64 {
        self.blade_damping + self.damper_damping + self.friction + self.separation
    }
}

/// One output sample: the state of both blades and of the drive at one instant (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time t (s).
    pub time: f64,
    /// Blade displacement relative to the disc y1 (m).
    pub y1: f64,
    /// Blade velocity ẏ1 (m/s).
    pub v1: f64,
    /// Damper displacement relative to the disc y2 (m).
    pub y2: f64,
    /// Damper velocity ẏ2 (m/s).
    pub v2: f64,
    /// Normal load N (N) (eq. 5).
    pub normal_load: f64,
    /// Rate of change of the normal load dN/dt (N/s).
    pub normal_load_rate: f64,
    /// Friction force f1 (N) (eq. 7).
    pub friction_force: f64,
    /// Rate of change of the friction force df1/dt (N/s).
    pub friction_force_rate: f64,
    /// Contact state.
    pub contact: ContactKind,
    /// Disc speed ω (rad/s).
    pub disc_speed: f64,
    /// Disc acceleration α (rad/s²).
    pub disc_acceleration: f64,
    /// Excitation force Q1 (N).
    pub excitation_force: f64,
    /// Undamped blade displacement y1' (m) (NaN when the baseline is off).
    pub undamped_y1: f64,
    /// Undamped blade velocity (m/s) (NaN when the baseline is off).
    pub undamped_v1: f64,
}

impl Sample {
    /// Relative displacement across the contact y1 − y2 (m).
    pub fn relative_displacement(&self) -> f64 {
        self.y1 - self.y2
    }
}

/// A quantity of the state that is no longer finite: the step has carried the state beyond
/// what `f64` holds (an unstable step for the model's damping or stiffness, or loads past every
/// physical scale). The run cannot go on from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Divergence {
    /// Time of the first state found not finite (s).
    pub time: f64,
    /// Which quantity, as the sample names it (`y1`, `v1`, `y2`, `v2`, `normal_load`,
    /// `friction_force`, `undamped_y1`, `undamped_v1`).
    pub quantity: &'static str,
    /// Its value (NaN or infinite).
    pub value: f64,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the simulation diverged at t = {} s: {} = {} (the step does not resolve the model; \
             a smaller integration.step, or smaller damping, stiffness or loads, keep it finite)",
            self.time, self.quantity, self.value
        )
    }
}

/// The damped blade and its undamped baseline, advanced together under one drive.
#[derive(Debug, Clone)]
pub struct Simulation {
    model: BladeDamper,
    coefficients: Coefficients,
    drive: Drive,
    settings: IntegrationSettings,
    steps: u64,
    x: DampedState,
    contact: Contact,
    rates: DampedRates,
    undamped: Option<UndampedState>,
    undamped_map: UndampedStepMap,
    maps: StepMaps,
    cursor: DriveCursor,
    counts: TransitionCounts,
    energy: EnergyAccount,
    step_events: [Option<TransitionEvent>; MAX_EVENTS_PER_STEP],
    step_event_count: usize,
}

impl Simulation {
    /// A simulation at t = 0 with everything at rest (y = ẏ = 0). The contact starts separated
    /// if the normal load is zero (a spin-up from rest), stuck with an unloaded spring if not.
    pub fn new(model: BladeDamper, drive: Drive, settings: IntegrationSettings) -> Self {
        let cursor = DriveCursor::new(&drive, settings.step);
        let d0 = cursor.sample();
        let x = [0.0; 4];
        let contact = if model.normal_load(d0.disc.speed, 0.0) > 0.0 {
            Contact::Stick { offset: 0.0 }
        } else {
            Contact::Separated
        };
        let coefficients = Coefficients::from(&model);
        Self {
            rates: damped_rates(&coefficients, contact, &x, &d0),
            undamped_map: UndampedStepMap::new(&coefficients, settings.step),
            maps: StepMaps::default(),
            coefficients,
            model,
            drive,
            settings,
            steps: 0,
            x,
            contact,
            undamped: Some([0.0; 2]),
            cursor,
            counts: TransitionCounts::default(),
            energy: EnergyAccount::default(),
            step_events: [None; MAX_EVENTS_PER_STEP],
            step_event_count: 0,
        }
    }

    /// Same, from initial state `x = [y1, ẏ1, y2, ẏ2]` with the contact in state `contact`
    /// (the undamped blade starts at the same `y1, ẏ1`).
    pub fn with_initial_state(mut self, x: DampedState, contact: Contact) -> Self {
        self.x = x;
        self.contact = contact;
        self.undamped = self.undamped.map(|_| [x[0], x[1]]);
        self.rates = damped_rates(&self.coefficients, contact, &x, &self.cursor.sample());
        self
    }

    /// Turns the undamped baseline off (it costs about a quarter of a step) or back on from
    /// rest.
    pub fn with_baseline(mut self, on: bool) -> Self {
        self.undamped = on.then_some([0.0; 2]);
        self
    }

    /// Current time t (s).
    pub fn time(&self) -> f64 {
        self.cursor.sample().time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Transitions so far.
    pub fn transition_counts(&self) -> TransitionCounts {
        self.counts
    }

    /// The transitions located inside the last step, in time order.
    pub fn step_events(&self) -> impl Iterator<Item = &TransitionEvent> {
        self.step_events[..self.step_event_count].iter().flatten()
    }

    /// Energy account since t = 0, if it is kept (`IntegrationSettings::energy_account`).
    pub fn energy(&self) -> Option<EnergyAccount> {
        self.settings.energy_account.then_some(self.energy)
    }

    /// Kinetic and elastic energy now stored in blade, damper and contact spring (J).
    pub fn stored_energy(&self) -> f64 {
        let spring = match self.contact {
            Contact::Separated => 0.0,
            _ => self.model.contact.spring_energy(self.rates.friction_force),
        };
        mechanical_energy(&self.model, &self.x) + spring
    }

    /// The first quantity of the current state that is not finite, if any. Once one is, every
    /// later state is meaningless: a caller checks after each step and stops.
    #[inline]
    pub fn divergence(&self) -> Option<Divergence> {
        let [y1, v1, y2, v2] = self.x;
        let (n, f) = (self.rates.normal_load, self.rates.friction_force);
        let [uy, uv] = self.undamped.unwrap_or([0.0; 2]);
        // One test in the common case: a sum of finite numbers that is not finite overflowed,
        // which the named check below then finds (or not: a mere overflow of the sum).
        if (y1 + v1 + y2 + v2 + n + f + uy + uv).is_finite() {
            return None;
        }
        let named = [
            ("y1", y1),
            ("v1", v1),
            ("y2", y2),
            ("v2", v2),
            ("normal_load", n),
            ("friction_force", f),
            ("undamped_y1", uy),
            ("undamped_v1", uv),
        ];
        named
            .into_iter()
            .find(|(_, v)| !v.is_finite())
            .map(|(quantity, value)| Divergence {
                time: self.time(),
                quantity,
                value,
            })
    }

    /// Current contact state.
    pub fn contact(&self) -> Contact {
        self.contact
    }

    /// The model being integrated.
    pub fn model(&self) -> &BladeDamper {
        &self.model
    }

    /// The drive.
    pub fn drive(&self) -> &Drive {
        &self.drive
    }

    /// Integration settings.
    pub fn settings(&self) -> &IntegrationSettings {
        &self.settings
    }

    /// Replaces the model constants from the next step on (state and contact state are kept).
    pub fn set_model(&mut self, model: BladeDamper) {
        self.model = model;
        self.coefficients = Coefficients::from(&model);
        self.undamped_map = UndampedStepMap::new(&self.coefficients, self.settings.step);
        self.maps = StepMaps::default();
        self.refresh_rates();
    }

    /// Commands the disc from its current state to `target` (rad/s) over `ramp_time` (s).
    pub fn command_disc_speed(&mut self, target: f64, ramp_time: f64) {
        let t = self.time();
        self.set_disc(self.drive.disc.commanded(t, target, ramp_time));
    }

    /// Replaces the excitation from the next step on.
    pub fn set_excitation(&mut self, excitation: Excitation) {
        self.drive.excitation = excitation;
        self.restart_cursor();
    }

    fn set_disc(&mut self, disc: DiscMotion) {
        self.drive.disc = disc;
        self.restart_cursor();
    }

    fn restart_cursor(&mut self) {
        self.cursor = DriveCursor::resume(&self.drive, self.settings.step, self.steps);
        self.refresh_rates();
    }

    fn refresh_rates(&mut self) {
        self.rates = damped_rates(
            &self.coefficients,
            self.contact,
            &self.x,
            &self.cursor.sample(),
        );
    }

    /// The sample at the current time.
    pub fn sample(&self) -> Sample {
        self.sample_of(&self.cursor.sample(), &self.x, &self.rates, self.undamped)
    }

    /// The sample for drive `d`, state `x` with rates `rates` in the current contact state and
    /// baseline state `undamped`. The step passes the values it has just computed rather than
    /// reading them back from `self`, which would stall on store-to-load forwarding.
    #[inline(always)]
    fn sample_of(
        &self,
        d: &DriveSample,
        x: &DampedState,
        rates: &DampedRates,
        undamped: Option<UndampedState>,
    ) -> Sample {
        let [y1, v1, y2, v2] = *x;
        let [uy, uv] = undamped.unwrap_or([f64::NAN; 2]);
        let m = &self.model;
        let normal_load_rate = crate::model::normal_load::normal_load_rate(
            m.contact_mass,
            m.damper.radius,
            d.disc.speed,
            d.disc.acceleration,
            v2,
            rates.state[3],
            m.coriolis,
        );
        let friction_force_rate = match self.contact {
            Contact::Stick { .. } => m.contact.stiffness * (v1 - v2),
            Contact::Slip { direction } => {
                direction * m.contact.friction_coefficient * normal_load_rate
            }
            Contact::Separated => 0.0,
        };
        Sample {
            time: d.time,
            y1,
            v1,
            y2,
            v2,
            normal_load: rates.normal_load,
            normal_load_rate,
            friction_force: rates.friction_force,
            friction_force_rate,
            contact: self.contact.kind(),
            disc_speed: d.disc.speed,
            disc_acceleration: d.disc.acceleration,
            excitation_force: d.force,
            undamped_y1: uy,
            undamped_v1: uv,
        }
    }

    /// Advances both blades by one step and returns the sample at its end. Inlined into the
    /// session's loop, so that the sample's fields reach the sinks in registers: returned
    /// through memory, they were written 8 bytes at a time and read 16 at a time, which
    /// misses the store-to-load forwarding.
    #[inline(always)]
    pub fn step(&mut self) -> Sample {
        let h = self.settings.step;
        let d0 = self.cursor.sample();
        let (dm, d1) = self.cursor.advance(&self.drive);
        self.step_event_count = 0;
        self.steps += 1;
        if self.settings.energy_account {
            if let Some(u) = self.undamped.as_mut() {
                *u = undamped_step(&self.coefficients, u, &d0, &dm, &d1, h);
            }
            let full = damped_step(
                &self.coefficients,
                self.contact,
                &self.x,
                &self.rates,
                &dm,
                &d1,
                h,
            );
            match self.pending(&full) {
                None => self.accept(&full),
                Some(_) => self.step_with_events(d0, d1),
            }
            return self.sample();
        }
        let undamped = self.undamped.map(|u| {
            let u = self.undamped_map.apply(&u, [&d0, &dm, &d1]);
            self.undamped = Some(u);
            u
        });
        let (x, rates) = self.mapped_step(d0, dm, d1);
        self.sample_of(&d1, &x, &rates, undamped)
    }

    /// A step by the precomputed map where the frozen system allows it, else stage by stage
    /// (without the energy account); returns the new state and its rates.
    #[inline(always)]
    fn mapped_step(
        &mut self,
        d0: DriveSample,
        dm: DriveSample,
        d1: DriveSample,
    ) -> (DampedState, DampedRates) {
        let h = self.settings.step;
        let contact = self.contact;
        let speed_constant = d0.time >= self.drive.disc.ramp_end();
        let c = &self.coefficients;
        let end = match self.maps.get(c, contact, d0.disc.speed, speed_constant, h) {
            Some((map, shift)) => {
                let mut x = map.apply(&self.x, [&d0, &dm, &d1]);
                for (xi, si) in x.iter_mut().zip(shift) {
                    *xi += si;
                }
                (x, damped_rates_with::<false>(c, contact, &x, &d1))
            }
            None => {
                let s = damped_step_with::<false>(c, contact, &self.x, &self.rates, &dm, &d1, h);
                (s.state, s.end_rates)
            }
        };
        if self.pending_at(contact, &end.0, &end.1).is_none() {
            (self.x, self.rates) = end;
            end
        } else {
            self.step_with_events(d0, d1);
            (self.x, self.rates)
        }
    }

    #[inline]
    fn pending_at(&self, contact: Contact, x: &DampedState, r: &DampedRates) -> Option<Transition> {
        self.model
            .contact
            .pending_transition(contact, &kinematics(x, r))
    }

    #[inline]
    fn pending(&self, s: &DampedStep) -> Option<Transition> {
        self.pending_at(self.contact, &s.state, &s.end_rates)
    }

    #[inline]
    fn accept(&mut self, s: &DampedStep) {
        self.x = s.state;
        self.rates = s.end_rates;
        if self.settings.energy_account {
            self.energy.add(&s.work);
        }
    }

    /// A sub-step of length `tau` from the current state at time `t0` in the current contact.
    fn sub_step(&self, t0: f64, tau: f64) -> DampedStep {
        self.sub_step_ending(t0, &self.cursor.near(&self.drive, t0 + tau))
    }

    /// A sub-step from the current state at time `t0` to the instant of drive sample `d1`.
    fn sub_step_ending(&self, t0: f64, d1: &DriveSample) -> DampedStep {
        let tau = d1.time - t0;
        if tau <= 0.0 {
            return DampedStep {
                state: self.x,
                end_rates: self.rates,
                work: Powers::default(),
            };
        }
        let dm = self.cursor.near(&self.drive, t0 + tau / 2.0);
        let (c, contact) = (&self.coefficients, self.contact);
        if self.settings.energy_account {
            damped_step(c, contact, &self.x, &self.rates, &dm, d1, tau)
        } else {
            damped_step_with::<false>(c, contact, &self.x, &self.rates, &dm, d1, tau)
        }
    }

    /// The rest of a step that needs one or more transitions (module docs, point 2). The
    /// caller has found that the whole step does.
    #[cold]
    fn step_with_events(&mut self, d0: DriveSample, d1: DriveSample) {
        let (mut t, t_end) = (d0.time, d1.time);
        let speed_constant = d0.time >= self.drive.disc.ramp_end();
        for event in 0..MAX_EVENTS_PER_STEP {
            let remaining = t_end - t;
            let (tau, at_event) = match self.pending_at(self.contact, &self.x, &self.rates) {
                // Due right at the start of the interval (a grazing or immediate switch).
                Some(_) => (0.0, None),
                None => {
                    // The whole step was found to need a transition: no need to repeat it.
                    if event > 0 {
                        let end = self.sub_step_ending(t, &d1);
                        if self.pending(&end).is_none() {
                            self.accept(&end);
                            return;
                        }
                    }
                    let linear = match self.contact {
                        Contact::Slip { .. } => speed_constant,
                        Contact::Stick { .. } | Contact::Separated => true,
                    };
                    let (tau, s) = if linear && !self.settings.energy_account {
                        self.locate_linear(t, remaining, d1.disc.speed, speed_constant)
                    } else {
                        self.locate(t, remaining)
                    };
                    (tau, Some(s))
                }
            };
            if let Some(s) = at_event {
                self.accept(&s);
            }
            t += tau;
            // The upper bracket is where the law asked for the transition, so it is due here.
            if let Some(transition) = self.pending_at(self.contact, &self.x, &self.rates) {
                self.switch(transition, t);
            }
        }
        // Too many switches in one step: finish it in the state reached.
        self.counts.event_limit_reached += 1;
        let end = self.sub_step_ending(t, &d1);
        self.accept(&end);
    }

    /// Bisection for the first instant in `(0, len]` after `t` where a transition is due:
    /// returns the upper bracket and the sub-step that reaches it.
    fn locate(&self, t: f64, len: f64) -> (f64, DampedStep) {
        let (hi, at_hi) = bisect(len, self.settings.event_tolerance, (), |_, _, mid| {
            let s = self.sub_step(t, mid);
            (self.pending(&s).is_some(), s, ())
        });
        let s = at_hi.unwrap_or_else(|| self.sub_step(t, hi));
        (hi, s)
    }

    /// [`Simulation::locate`] for a linear, time-invariant frozen system (the cases of the step
    /// map) at disc speed `speed`: the same bisection on the same RK4 sub-steps, evaluated as
    /// a polynomial in their length (`sub_step_polynomial`).
    ///
    /// Once the disc turns uniformly (`uniform`), the excitation phase is linear in time, and
    /// every bisection point lies half the current bracket beyond the lower end: the sine and
    /// cosine of the phase at the end and at the middle of the sub-step are then rotated from
    /// their values at the lower end by that half width, instead of being evaluated afresh
    /// from the step's phases. This takes the series out of each iteration's dependency chain.
    fn locate_linear(&self, t: f64, len: f64, speed: f64, uniform: bool) -> (f64, DampedStep) {
        let (c, contact) = (&self.coefficients, self.contact);
        let poly = SubStepPolynomial::new(c, contact, speed, &self.x, &self.rates.state);
        let sub_step_at = |tau: f64, dm: &DriveSample, d1: &DriveSample| {
            let state = poly.state(tau, dm, d1);
            DampedStep {
                state,
                end_rates: damped_rates_with::<false>(c, contact, &state, d1),
                work: Powers::default(),
            }
        };
        let sub_step = |tau: f64| {
            let d1 = self.cursor.near(&self.drive, t + tau);
            let tau = d1.time - t;
            let dm = self.cursor.near(&self.drive, t + tau / 2.0);
            sub_step_at(tau, &dm, &d1)
        };
        let tolerance = self.settings.event_tolerance;
        let (hi, at_hi) = if uniform {
            let rate = self.drive.excitation.engine_order * speed;
            let amplitude = self.drive.excitation.amplitude;
            // The right-hand side reads speed, acceleration and force only.
            let drive_at = |time: f64, sin: f64| DriveSample {
                time,
                disc: crate::model::DiscState {
                    speed,
                    acceleration: 0.0,
                    angle: 0.0,
                },
                force: amplitude * sin,
            };
            let rotate =
                |(s, c): (f64, f64), (sd, cd): (f64, f64)| (s * cd + c * sd, c * cd - s * sd);
            // (sin, cos) of the phase at t + lo (end) and at t + lo/2 (middle stage).
            let end = self.cursor.uniform_excitation_sin_cos(&self.drive, t);
            bisect(
                len,
                tolerance,
                (end, end),
                |lo, &(end, middle): &((f64, f64), (f64, f64)), mid| {
                    let half_width = mid - lo;
                    let mid_end = rotate(end, drive_cursor::increment_sin_cos(rate * half_width));
                    let mid_middle = rotate(
                        middle,
                        drive_cursor::increment_sin_cos(rate * 0.5 * half_width),
                    );
                    let s = sub_step_at(
                        mid,
                        &drive_at(t + 0.5 * mid, mid_middle.0),
                        &drive_at(t + mid, mid_end.0),
                    );
                    (self.pending(&s).is_some(), s, (mid_end, mid_middle))
                },
            )
        } else {
            bisect(len, tolerance, (), |_, _, mid| {
                let s = sub_step(mid);
                (self.pending(&s).is_some(), s, ())
            })
        };
        let s = at_hi.unwrap_or_else(|| sub_step(hi));
        (hi, s)
    }

    /// Applies `transition` at time `t` to the current state.
    fn switch(&mut self, transition: Transition, t: f64) {
        let k = kinematics(&self.x, &self.rates);
        if transition == Transition::Separation {
            self.energy.separation += self.model.contact.spring_energy(self.rates.friction_force);
        }
        if let Some(slot) = self.step_events.get_mut(self.step_event_count) {
            *slot = Some(TransitionEvent {
                time: t,
                transition,
                normal_load: self.rates.normal_load,
                friction_force: self.rates.friction_force,
                relative_displacement: self.x[0] - self.x[2],
            });
            self.step_event_count += 1;
        }
        self.contact = self.model.contact.apply(self.contact, transition, &k);
        self.counts.count(transition);
        self.rates = damped_rates(
            &self.coefficients,
            self.contact,
            &self.x,
            &self.cursor.near(&self.drive, t),
        );
    }
}

/// What the contact law reads of state `x` with rates `r`.
#[inline]
fn kinematics(x: &DampedState, r: &DampedRates) -> ContactKinematics {
    ContactKinematics {
        y1: x[0],
        v1: x[1],
        y2: x[2],
        v2: x[3],
        normal_load: r.normal_load,
        normal_load_rate: r.normal_load_rate,
    }
}

/// The bisection for the first instant in `(0, len]` where a transition is due: the upper end
/// of the final bracket and the sub-step that reached it (none if no point was found due).
/// `eval(lo, at_lo, mid)` gives whether it is due at `mid`, the sub-step there, and what the
/// next evaluation needs if `mid` becomes the lower end (`at_lo` is that of `lo`). One loop
/// for the three ways a sub-step is evaluated (`Simulation::locate`, and
/// `Simulation::locate_linear` during and after a speed change).
#[inline(always)]
fn bisect<S: Copy, T>(
    len: f64,
    tolerance: f64,
    at_zero: S,
    eval: impl Fn(f64, &S, f64) -> (bool, T, S),
) -> (f64, Option<T>) {
    let (mut lo, mut hi) = (0.0, len);
    let mut at_lo = at_zero;
    let mut at_hi = None;
    while let Some(mid) = midpoint(lo, hi, tolerance) {
        let (due, step, at_mid) = eval(lo, &at_lo, mid);
        if due {
            hi = mid;
            at_hi = Some(step);
        } else {
            lo = mid;
            at_lo = at_mid;
        }
    }
    (hi, at_hi)
}

/// The next bisection point of the bracket `[lo, hi]`, or `None` once the bracket is no longer
/// than `tolerance` or has no float strictly inside it. The second condition ends every
/// bisection by construction: each point strictly shrinks the bracket, and there are finitely
/// many floats in it, so a tolerance below the resolution of the bracket (1e-21 s at a 1e-5 s
/// step) cannot make it loop forever.
fn midpoint(lo: f64, hi: f64, tolerance: f64) -> Option<f64> {
    let mid = 0.5 * (lo + hi);
    (hi - lo > tolerance && lo < mid && mid < hi).then_some(mid)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bisection of the loop `bisect` replaced.
    fn plain_bisection(len: f64, tolerance: f64, due: &dyn Fn(f64) -> bool) -> (f64, Vec<f64>) {
        let (mut lo, mut hi) = (0.0, len);
        let mut points = Vec::new();
        while let Some(mid) = midpoint(lo, hi, tolerance) {
            points.push(mid);
            if due(mid) { hi = mid } else { lo = mid }
        }
        (hi, points)
    }

    /// The same points, final bracket and sub-step as the loop it replaced, for one switch,
    /// several (the predicate need not be monotonic), none, and a switch at the start, at
    /// tolerances from coarse to below the resolution of the bracket; and the state carried
    /// from the lower end is that of the last lower end.
    #[test]
    fn bisect_is_the_plain_bisection() {
        let len = 2e-5;
        let predicates: Vec<Box<dyn Fn(f64) -> bool>> = vec![
            Box::new(|x| x >= 7.3e-6),
            Box::new(|x| x >= 1.9999e-5),
            Box::new(|_| false),
            Box::new(|_| true),
            Box::new(|x| (x * 1.7e6).sin() > 0.3),
            Box::new(|x| (x * 9.1e5).cos() < -0.2 || x > 1.5e-5),
        ];
        for due in &predicates {
            for tolerance in [1e-6, 1e-9, 1e-12, 1e-15, 0.0] {
                let (hi, points) = plain_bisection(len, tolerance, due);
                let evaluated = std::cell::RefCell::new(Vec::new());
                let (fast_hi, at_hi) = bisect(len, tolerance, 0.0, |lo, at_lo: &f64, mid| {
                    evaluated.borrow_mut().push(mid);
                    // The carried state is the lower end the plain loop has at this point.
                    assert_eq!(*at_lo, lo);
                    (due(mid), mid, mid)
                });
                assert_eq!(fast_hi.to_bits(), hi.to_bits(), "tolerance {tolerance:e}");
                let last_due = points.iter().rev().find(|&&p| p == hi).copied();
                assert_eq!(at_hi, last_due, "tolerance {tolerance:e}");
                assert_eq!(evaluated.into_inner(), points, "tolerance {tolerance:e}");
            }
        }
    }

    #[test]
    fn a_bisection_ends_below_the_resolution_of_its_bracket() {
        for tolerance in [1e-21, 1e-25, 0.0, 1e-300] {
            let (mut lo, mut hi, mut n) = (0.0, 1e-5, 0);
            while let Some(mid) = midpoint(lo, hi, tolerance) {
                // Transition due from 3.3e-6 s on.
                if mid >= 3.3e-6 {
                    hi = mid
                } else {
                    lo = mid
                }
                n += 1;
                assert!(n < 2000, "tolerance {tolerance:e}: no end");
            }
            assert!(lo < hi && hi - lo <= 1e-21, "{lo:e} {hi:e}");
            assert!((hi - 3.3e-6).abs() < 1e-20);
        }
        // A tolerance above resolution: the usual bisection.
        let (mut lo, mut hi, mut n) = (0.0_f64, 1e-5_f64, 0);
        while let Some(mid) = midpoint(lo, hi, 1e-12) {
            if mid >= 3.3e-6 {
                hi = mid
            } else {
                lo = mid
            }
            n += 1;
        }
        assert_eq!(n, 24);
        assert!(hi - lo <= 1e-12 && hi >= 3.3e-6 && lo < 3.3e-6);
    }
}
