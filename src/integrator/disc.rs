//! The bladed disc in the time domain: N sectors of the paper's blade and damper on one disc
//! (`model::bladed_disc`), each damper between blade j and blade j+1 with two Jenkins contacts
//! of its own, stepped by the same RK4 with the contacts frozen inside a step and every
//! transition located inside the step.
//!
//! ```text
//! m1 (ÿ1_j − l1 α) + c1 ẏ1_j + k1_j y1_j + kc (2 y1_j − y1_{j−1} − y1_{j+1}) = Q_j − f_A,j − f_B,j−1
//! m2 (ÿ2_j − l2 α) + c2 ẏ2_j + k2 y2_j                                       = f_A,j + f_B,j
//! f_A,j = Jenkins(kd/2, μ N_j/2) on y1_j − y2_j,   f_B,j = Jenkins(kd/2, μ N_j/2) on y1_{j+1} − y2_j
//! N_j = m3 (l2 ω² − 2 ω ẏ2_j),   Q_j = F0 sin(ψ(t) + 2π n j / N)
//! ```
//!
//! with ψ the single blade's excitation phase (either form) and n the forcing's nodal
//! diameter. Each contact is the single blade's law (`model::friction`) with half the contact
//! stiffness and half the damper's normal load, so a tuned disc forced in phase (n = 0) is N
//! copies of the paper's blade: the two half contacts see the same motion and
//! `Jenkins(kd/2, μN/2) = ½ Jenkins(kd, μN)` holds bit for bit (halving is exact), and the
//! coupling `kc (2 y − y − y)` is exactly zero.
//!
//! **A step.** RK4 over the whole ring in the current contact states. If contacts are due for a
//! transition at the end, the first instant where one of them is due is bracketed to the event
//! tolerance on the length of an RK4 sub-step from the start (as for the single blade: the
//! lower end never due, the upper end due), the state there taken, every contact due there
//! switched, and the rest of the step integrated; this repeats up to
//! [`DiscSimulation::max_events_per_step`] times. The trial points are the Illinois method's on
//! the contacts' distance to their transition (`trip`), with a halving whenever the bracket
//! does not halve in two trials.
//!
//! A trial does not re-integrate the ring. An RK4 sub-step carries information from sector to
//! sector slower than a sector a stage (a sector's rates read its neighbours' positions, and
//! the damper before it its velocity through contact B's normal load; a stage's accelerations
//! reach the positions a stage later), so what a contact of damper j reads at the end of a
//! sub-step depends only on sectors j−2 … j+3 at its start. Each trial integrates that window
//! of [`WINDOW`] sectors alone, with the same arithmetic, so the same bits as the whole ring
//! (tested, with a window one sector shorter on either side failing the test); only the
//! located instant and the rest of the step cost a sub-step of the whole ring.
//!
//! Not modelled (docs/disc.md): blade-to-blade aerodynamic coupling, more than one mode per
//! blade, the damper's rotation; no energy account.

use super::drive_cursor::DriveCursor;
use super::rk4::axpy4;
use super::{Divergence, IntegrationSettings, MAX_EVENTS_PER_STEP, TransitionCounts, midpoint};
use crate::model::bladed_disc::{BladedDisc, forcing_phase};
use crate::model::friction::{ContactKinematics, STICK_LIMIT_SLACK};
use crate::model::normal_load::normal_load_rate;
use crate::model::{Contact, ContactKind, Drive, DriveSample, Excitation, Jenkins, Transition};

/// Sectors a bisection point integrates for one damper's contacts: j−2 … j+3 (module docs).
pub const WINDOW: usize = 6;
/// Sectors before damper j in its window.
const WINDOW_BEFORE: usize = 2;

/// Which of damper j's two contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// With blade j.
    A = 0,
    /// With blade j+1.
    B = 1,
}

impl Side {
    /// Both, A first.
    pub const BOTH: [Side; 2] = [Side::A, Side::B];
}

/// A contact transition of the disc as located inside a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscTransition {
    /// Located time (s) (within `event_tolerance`).
    pub time: f64,
    /// The damper j whose contact changed.
    pub damper: usize,
    /// Which of its contacts.
    pub side: Side,
    /// What changed.
    pub transition: Transition,
    /// The damper's normal load N_j at the transition (N); the contact carries half.
    pub normal_load: f64,
    /// The contact's friction force at the transition (N).
    pub friction_force: f64,
    /// The contact's relative displacement (blade minus damper) at the transition (m).
    pub relative_displacement: f64,
}

/// One sector's part of a sample: blade j, damper j and its two contacts (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectorSample {
    /// Blade j's displacement relative to the disc y1_j (m).
    pub y1: f64,
    /// Blade j's velocity (m/s).
    pub v1: f64,
    /// Damper j's displacement relative to the disc y2_j (m).
    pub y2: f64,
    /// Damper j's velocity (m/s).
    pub v2: f64,
    /// Damper j's normal load N_j (N), half on each contact.
    pub normal_load: f64,
    /// Friction forces of damper j's contacts A (with blade j) and B (with blade j+1) (N),
    /// each on its blade.
    pub friction_force: [f64; 2],
    /// States of contacts A and B.
    pub contact: [ContactKind; 2],
    /// Excitation force on blade j, Q_j (N).
    pub excitation_force: f64,
    /// Blade j of the undamped disc (m) (NaN when the baseline is off).
    pub undamped_y1: f64,
    /// Its velocity (m/s) (NaN when the baseline is off).
    pub undamped_v1: f64,
}

/// The disc at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscSample {
    /// Time t (s).
    pub time: f64,
    /// Disc speed ω (rad/s).
    pub disc_speed: f64,
    /// Disc acceleration α (rad/s²).
    pub disc_acceleration: f64,
    /// The sectors, blade 0 first.
    pub sectors: Vec<SectorSample>,
}

/// A sector's state `[y1_j, ẏ1_j, y2_j, ẏ2_j]` (m, m/s, m, m/s).
type SectorState = [f64; 4];

/// A sector's rates, with what its contacts read.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct SectorRates {
    state: SectorState,
    /// Damper j's normal load N_j (N).
    normal_load: f64,
    /// dN_j/dt (N/s), where a contact of damper j slips (else 0).
    normal_load_rate: f64,
    /// f_A,j and f_B,j (N).
    friction: [f64; 2],
}

/// The drive at one instant, with the quadrature `F0 cos ψ` the phase-shifted forces need.
#[derive(Debug, Clone, Copy)]
struct DriveInstant {
    d: DriveSample,
    quadrature: f64,
}

/// The constants shared by every sector.
#[derive(Debug, Clone, Copy)]
struct Coefficients {
    inv_m1: f64,
    c1: f64,
    l1: f64,
    inv_m2: f64,
    c2: f64,
    k2: f64,
    l2: f64,
    m3: f64,
    coriolis: bool,
    kc: f64,
    /// Each contact's law: kd/2, μ (on half the normal load).
    half: Jenkins,
}

impl Coefficients {
    fn of(disc: &BladedDisc) -> Self {
        let m = disc.sector;
        Self {
            inv_m1: 1.0 / m.blade.mass,
            c1: m.blade.damping,
            l1: m.blade.radius,
            inv_m2: 1.0 / m.damper.mass,
            c2: m.damper.damping,
            k2: m.damper.stiffness,
            l2: m.damper.radius,
            m3: m.contact_mass,
            coriolis: m.coriolis,
            kc: disc.coupling_stiffness,
            half: Jenkins {
                stiffness: m.contact.stiffness / 2.0,
                friction_coefficient: m.contact.friction_coefficient,
            },
        }
    }
}

/// (cos β_j, sin β_j), β_j = 2π n j / N: (1, 0) exactly where the phase is zero, so that a
/// blade forced in phase is forced by the single blade's Q1 to the bit.
fn phases(blades: usize, nodal_diameter: usize) -> Vec<(f64, f64)> {
    (0..blades)
        .map(|j| match forcing_phase(blades, nodal_diameter, j) {
            0.0 => (1.0, 0.0),
            b => (b.cos(), b.sin()),
        })
        .collect()
}

/// A run of consecutive sectors: the whole ring (`wrap`, its ends neighbours) or a window
/// whose ends read themselves for their missing neighbours (wrong there, and unused).
struct Segment<'a> {
    k1: &'a [f64],
    phase: &'a [(f64, f64)],
    laws: &'a [[Law; 2]],
    wrap: bool,
}

impl Segment<'_> {
    #[inline(always)]
    fn next(&self, i: usize) -> usize {
        if i + 1 < self.k1.len() {
            i + 1
        } else if self.wrap {
            0
        } else {
            i
        }
    }
}

/// The whole ring of `disc` as a segment (a function of the fields it borrows, so that a
/// step may borrow the others mutably beside it).
fn ring<'a>(disc: &'a BladedDisc, phase: &'a [(f64, f64)], laws: &'a [[Law; 2]]) -> Segment<'a> {
    Segment {
        k1: &disc.blade_stiffness,
        phase,
        laws,
        wrap: true,
    }
}

/// A contact's force in its frozen state as one expression, `k ((y1 − y2) − p) + m N/2`:
/// stuck `k = kd/2` and `p` its offset, slipping `m = s μ`, separated all zero. It is the
/// contact law's force (`Jenkins::friction_force`) to the bit, without a branch in the stage
/// loop.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Law {
    k: f64,
    p: f64,
    m: f64,
}

impl Law {
    fn of(half: &Jenkins, contact: Contact) -> Self {
        match contact {
            Contact::Stick { offset } => Self {
                k: half.stiffness,
                p: offset,
                m: 0.0,
            },
            Contact::Slip { direction } => Self {
                k: 0.0,
                p: 0.0,
                m: direction * half.friction_coefficient,
            },
            Contact::Separated => Self::default(),
        }
    }

    #[inline(always)]
    fn force(&self, y1: f64, y2: f64, half_load: f64) -> f64 {
        self.k * ((y1 - y2) - self.p) + self.m * half_load
    }
}

/// The rates of every sector of `seg` at states `x` and drive `at`: one pass, damper j's
/// contact B carried to blade j+1.
#[inline(always)]
fn rates(
    c: &Coefficients,
    seg: &Segment,
    x: &[SectorState],
    at: &DriveInstant,
    out: &mut [SectorRates],
) {
    let n = x.len();
    assert!(seg.k1.len() == n && seg.phase.len() == n && seg.laws.len() == n && out.len() == n);
    let (omega, alpha) = (at.d.disc.speed, at.d.disc.acceleration);
    // N = m3 l2 ω² − 2 m3 ω v2, as `normal_load` forms it.
    let centrifugal = c.m3 * c.l2 * omega * omega;
    let coriolis = if c.coriolis { 2.0 * c.m3 * omega } else { 0.0 };
    let load = |v2: f64| {
        if c.coriolis {
            centrifugal - coriolis * v2
        } else {
            centrifugal
        }
    };
    let next_y1 = |i: usize| {
        if i + 1 < n {
            x[i + 1][0]
        } else if seg.wrap {
            x[0][0]
        } else {
            x[i][0]
        }
    };
    // Contact B of the damper before blade 0: the last (ring), or blade 0's own (a window's
    // end, wrong and unused).
    let before = if seg.wrap { n - 1 } else { 0 };
    let mut b_before = {
        let [_, _, y2, v2] = x[before];
        seg.laws[before][1].force(next_y1(before), y2, 0.5 * load(v2))
    };
    for i in 0..n {
        let [y1, v1, y2, v2] = x[i];
        let prev_y1 = if i > 0 {
            x[i - 1][0]
        } else if seg.wrap {
            x[n - 1][0]
        } else {
            y1
        };
        let normal = load(v2);
        let half = 0.5 * normal;
        let [la, lb] = seg.laws[i];
        let fa = la.force(y1, y2, half);
        let fb = lb.force(next_y1(i), y2, half);
        let coupling = c.kc * ((2.0 * y1 - prev_y1) - next_y1(i));
        let (cos_b, sin_b) = seg.phase[i];
        let force = (at.d.force * cos_b + at.quadrature * sin_b) - coupling;
        let on_blade = fa + b_before;
        let a1 =
            ((force - c.c1 * v1 - seg.k1[i] * y1) * c.inv_m1 + c.l1 * alpha) - on_blade * c.inv_m1;
        let a2 = ((0.0 - c.c2 * v2 - c.k2 * y2) * c.inv_m2 + c.l2 * alpha) + (fa + fb) * c.inv_m2;
        out[i] = SectorRates {
            state: [v1, a1, v2, a2],
            normal_load: normal,
            // Read only where a contact slips (the slider's law); formed always, no branch.
            normal_load_rate: normal_load_rate(c.m3, c.l2, omega, alpha, v2, a2, c.coriolis),
            friction: [fa, fb],
        };
        b_before = fb;
    }
}

/// Scratch of one RK4 sub-step.
#[derive(Debug, Clone, Default)]
struct Stages {
    stage: Vec<SectorState>,
    k2: Vec<SectorRates>,
    k3: Vec<SectorRates>,
    k4: Vec<SectorRates>,
}

impl Stages {
    fn with_len(n: usize) -> Self {
        Self {
            stage: vec![[0.0; 4]; n],
            k2: vec![SectorRates::default(); n],
            k3: vec![SectorRates::default(); n],
            k4: vec![SectorRates::default(); n],
        }
    }
}

/// One RK4 sub-step of length `h` of segment `seg` from `x` with start rates `k1`, the drive
/// at the middle `dm` and end `d1`: the state into `end`, its rates into `end_rates` (the same
/// arithmetic as the single blade's step).
#[allow(clippy::too_many_arguments)]
fn rk4(
    c: &Coefficients,
    seg: &Segment,
    x: &[SectorState],
    k1: &[SectorRates],
    dm: &DriveInstant,
    d1: &DriveInstant,
    h: f64,
    w: &mut Stages,
    end: &mut [SectorState],
    end_rates: &mut [SectorRates],
) {
    let n = x.len();
    let (stage, k2, k3, k4) = (
        &mut w.stage[..n],
        &mut w.k2[..n],
        &mut w.k3[..n],
        &mut w.k4[..n],
    );
    for i in 0..n {
        stage[i] = axpy4(&x[i], h / 2.0, &k1[i].state);
    }
    rates(c, seg, stage, dm, k2);
    for i in 0..n {
        stage[i] = axpy4(&x[i], h / 2.0, &k2[i].state);
    }
    rates(c, seg, stage, dm, k3);
    for i in 0..n {
        stage[i] = axpy4(&x[i], h, &k3[i].state);
    }
    rates(c, seg, stage, d1, k4);
    for i in 0..n {
        let mut s = x[i];
        for (m, v) in s.iter_mut().enumerate() {
            *v += h / 6.0
                * (k1[i].state[m] + 2.0 * k2[i].state[m] + 2.0 * k3[i].state[m] + k4[i].state[m]);
        }
        end[i] = s;
    }
    rates(c, seg, end, d1, end_rates);
}

/// What contact `side` of the damper at index `i` of a segment reads.
#[inline(always)]
fn kinematics(
    seg: &Segment,
    x: &[SectorState],
    r: &[SectorRates],
    i: usize,
    side: Side,
) -> ContactKinematics {
    let blade = match side {
        Side::A => i,
        Side::B => seg.next(i),
    };
    ContactKinematics {
        y1: x[blade][0],
        v1: x[blade][1],
        y2: x[i][2],
        v2: x[i][3],
        normal_load: 0.5 * r[i].normal_load,
        normal_load_rate: 0.5 * r[i].normal_load_rate,
    }
}

/// The transition contact `contact` must make at kinematics `k`, if any: the contact law's
/// (`Jenkins::pending_transition`), except a stick→slip that only the rounding of the stick
/// force asks for. That force is `kd/2 (y1 − y2 − p)`, a difference of displacements, so it
/// is known to about `kd/2 · 4 ε max(|y1 − y2|, |p|)`; where the stick limit `μN/2` is smaller
/// than that (a normal load of piconewtons in the first milliseconds of a spin-up), a contact
/// just stuck would otherwise slip again at the same instant, over and over.
#[inline]
fn law_due(law: &Jenkins, contact: Contact, k: &ContactKinematics) -> Option<Transition> {
    let t = law.pending_transition(contact, k);
    if let (Some(Transition::StickToSlip), Contact::Stick { offset }) = (t, contact) {
        let excess = stick_excess(law, contact, k);
        let resolution = law.stiffness * 4.0 * f64::EPSILON * (k.y1 - k.y2).abs().max(offset.abs());
        if excess <= resolution {
            return None;
        }
    }
    t
}

/// How far a stuck contact's force is past its limit, `|f| − μN (1 + slack)` (N): positive
/// where the law's stick→slip test trips.
#[inline]
fn stick_excess(law: &Jenkins, contact: Contact, k: &ContactKinematics) -> f64 {
    let n = k.normal_load;
    law.friction_force(contact, k.y1, k.y2, n).abs()
        - law.friction_coefficient * n * (1.0 + STICK_LIMIT_SLACK)
}

/// How far contact `contact` is from its next transition at kinematics `k`, in newtons:
/// positive where the law asks for one (`Jenkins::pending_transition`), negative where not,
/// continuous across both (the larger of the separation's `−N` and the stick limit's
/// `|f| − μN`, or the slider's speed times `kd h` in slip). Only the event location's trial
/// points are chosen with it; whether a transition is due is always the law's answer.
#[inline]
fn trip(law: &Jenkins, contact: Contact, k: &ContactKinematics, h: f64) -> f64 {
    let n = k.normal_load;
    match contact {
        Contact::Stick { .. } => stick_excess(law, contact, k).max(-n),
        Contact::Slip { direction } => {
            (-law.slider_speed(direction, k) * law.stiffness * h).max(-n)
        }
        Contact::Separated => n,
    }
}

/// The window's copy of the ring around one damper, and its scratch.
#[derive(Debug, Clone, Default)]
struct Window {
    /// The sectors' constants and contact laws.
    sectors: WindowSectors,
    x: Vec<SectorState>,
    rates: Vec<SectorRates>,
    end: Vec<SectorState>,
    end_rates: Vec<SectorRates>,
}

/// The constants and contact laws of a window's sectors.
#[derive(Debug, Clone, Default)]
struct WindowSectors {
    k1: Vec<f64>,
    phase: Vec<(f64, f64)>,
    laws: Vec<[Law; 2]>,
}

impl WindowSectors {
    /// The window as a segment: its ends read themselves for the neighbours it lacks.
    fn segment(&self) -> Segment<'_> {
        Segment {
            k1: &self.k1,
            phase: &self.phase,
            laws: &self.laws,
            wrap: false,
        }
    }
}

/// Scratch of a step (allocated once).
#[derive(Debug, Clone, Default)]
struct Work {
    stages: Stages,
    end: Vec<SectorState>,
    end_rates: Vec<SectorRates>,
    /// Contacts due at the upper end of the current bracket.
    due: Vec<(usize, Side)>,
    still_due: Vec<(usize, Side)>,
    /// The contacts switched at one instant, with their new states.
    changes: Vec<(usize, Side, Contact)>,
    window: Window,
    window_stages: Stages,
    /// Sub-steps tried by the event location so far.
    trials: u64,
    undamped: [Vec<[f64; 2]>; 5],
}

/// The bladed disc and its undamped twin (every contact free), advanced together.
#[derive(Debug, Clone)]
pub struct DiscSimulation {
    disc: BladedDisc,
    c: Coefficients,
    /// (cos β_j, sin β_j), β_j = 2π n j / N.
    phase: Vec<(f64, f64)>,
    nodal_diameter: usize,
    drive: Drive,
    settings: IntegrationSettings,
    steps: u64,
    x: Vec<SectorState>,
    contacts: Vec<[Contact; 2]>,
    /// The contacts' forces as [`Law`]s, kept with `contacts`.
    laws: Vec<[Law; 2]>,
    rates: Vec<SectorRates>,
    undamped: Option<Vec<[f64; 2]>>,
    cursor: DriveCursor,
    counts: TransitionCounts,
    step_events: Vec<DiscTransition>,
    windows: bool,
    work: Work,
}

impl DiscSimulation {
    /// The disc at t = 0 at rest, forced in nodal diameter `nodal_diameter` (taken mod N),
    /// every contact separated if the normal load is zero (a spin-up) and stuck with an
    /// unloaded spring if not. The energy account of `settings` is not kept for the disc.
    pub fn new(
        disc: BladedDisc,
        nodal_diameter: usize,
        drive: Drive,
        settings: IntegrationSettings,
    ) -> Self {
        let n = disc.blades();
        let m = disc.sector;
        let c = Coefficients::of(&disc);
        let nodal_diameter = nodal_diameter % n;
        let phase = phases(n, nodal_diameter);
        let cursor = DriveCursor::new(&drive, settings.step);
        let contact = if m.normal_load(cursor.sample().disc.speed, 0.0) > 0.0 {
            Contact::Stick { offset: 0.0 }
        } else {
            Contact::Separated
        };
        let mut work = Work {
            stages: Stages::with_len(n),
            end: vec![[0.0; 4]; n],
            end_rates: vec![SectorRates::default(); n],
            window_stages: Stages::with_len(WINDOW),
            undamped: std::array::from_fn(|_| vec![[0.0; 2]; n]),
            ..Work::default()
        };
        work.due.reserve(2 * n);
        work.still_due.reserve(2 * n);
        let mut s = Self {
            c,
            phase,
            nodal_diameter,
            drive,
            settings,
            steps: 0,
            x: vec![[0.0; 4]; n],
            contacts: vec![[contact; 2]; n],
            laws: vec![[Law::of(&c.half, contact); 2]; n],
            rates: vec![SectorRates::default(); n],
            undamped: Some(vec![[0.0; 2]; n]),
            cursor,
            counts: TransitionCounts::default(),
            step_events: Vec::with_capacity(2 * n),
            windows: n > WINDOW,
            work,
            disc,
        };
        s.refresh_rates();
        s
    }

    /// Turns the undamped disc off or back on from rest.
    pub fn with_baseline(mut self, on: bool) -> Self {
        self.undamped = on.then(|| vec![[0.0; 2]; self.blades()]);
        self
    }

    /// Bisection points integrate the whole ring instead of a window around the damper
    /// (`false`): the same results bit for bit, slower (for tests and benchmarks).
    pub fn with_windows(mut self, on: bool) -> Self {
        self.windows = on && self.blades() > WINDOW;
        self
    }

    /// Starts from sector states `[y1, ẏ1, y2, ẏ2]` (m, m/s) and the contacts' states (A, B),
    /// one of each per sector (a periodic orbit's state at phase zero, say); `None`, and
    /// nothing used, if either has another length than N.
    pub fn with_state(mut self, states: &[[f64; 4]], contacts: &[[Contact; 2]]) -> Option<Self> {
        if states.len() != self.blades() || contacts.len() != self.blades() {
            return None;
        }
        self.x = states.to_vec();
        self.contacts = contacts.to_vec();
        for (laws, contacts) in self.laws.iter_mut().zip(&self.contacts) {
            *laws = contacts.map(|k| Law::of(&self.c.half, k));
        }
        self.refresh_rates();
        Some(self)
    }

    /// Number of blades N.
    pub fn blades(&self) -> usize {
        self.x.len()
    }

    /// The forcing's nodal diameter n (0 ≤ n < N).
    pub fn nodal_diameter(&self) -> usize {
        self.nodal_diameter
    }

    /// The disc being integrated.
    pub fn disc(&self) -> &BladedDisc {
        &self.disc
    }

    /// The drive.
    pub fn drive(&self) -> &Drive {
        &self.drive
    }

    /// Current time t (s).
    pub fn time(&self) -> f64 {
        self.cursor.sample().time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Transitions so far, over every contact.
    pub fn transition_counts(&self) -> TransitionCounts {
        self.counts
    }

    /// Most located instants in one step before the rest of it is accepted as is: the single
    /// blade's [`MAX_EVENTS_PER_STEP`], and four more for each of the 2N contacts, which
    /// switch independently (in the first milliseconds of a spin-up, when the Coriolis term
    /// dominates the normal load, every contact may separate and close again in one step).
    pub fn max_events_per_step(&self) -> usize {
        MAX_EVENTS_PER_STEP + 8 * self.blades()
    }

    /// Sub-steps the event location has tried so far (each of a window, or of the ring when
    /// many dampers are due at once).
    pub fn location_trials(&self) -> u64 {
        self.work.trials
    }

    /// The transitions located inside the last step, in time order.
    pub fn step_events(&self) -> impl Iterator<Item = &DiscTransition> {
        self.step_events.iter()
    }

    /// The contact states, damper by damper (A, B).
    pub fn contacts(&self) -> &[[Contact; 2]] {
        &self.contacts
    }

    /// Commands the disc from its current state to `target` (rad/s) over `ramp_time` (s).
    pub fn command_disc_speed(&mut self, target: f64, ramp_time: f64) {
        let t = self.time();
        self.drive.disc = self.drive.disc.commanded(t, target, ramp_time);
        self.restart_cursor();
    }

    /// Replaces the excitation from the next step on.
    pub fn set_excitation(&mut self, excitation: Excitation) {
        self.drive.excitation = excitation;
        self.restart_cursor();
    }

    /// Replaces the disc (its sectors' constants, coupling and blade stiffnesses) and the
    /// forcing's nodal diameter (taken mod N) from the next step on, the state and the contact
    /// states kept (a stuck contact keeps its slider): a parameter change while running. False,
    /// and nothing changed, if `disc` has another number of blades.
    pub fn set_disc(&mut self, disc: BladedDisc, nodal_diameter: usize) -> bool {
        let n = self.blades();
        if disc.blades() != n {
            return false;
        }
        self.c = Coefficients::of(&disc);
        self.nodal_diameter = nodal_diameter % n;
        self.phase = phases(n, self.nodal_diameter);
        for (laws, contacts) in self.laws.iter_mut().zip(&self.contacts) {
            *laws = contacts.map(|k| Law::of(&self.c.half, k));
        }
        self.disc = disc;
        self.refresh_rates();
        true
    }

    fn restart_cursor(&mut self) {
        self.cursor = DriveCursor::resume(&self.drive, self.settings.step, self.steps);
        self.refresh_rates();
    }

    fn ring(&self) -> Segment<'_> {
        ring(&self.disc, &self.phase, &self.laws)
    }

    fn now(&self) -> DriveInstant {
        DriveInstant {
            d: self.cursor.sample(),
            quadrature: self.cursor.quadrature(&self.drive),
        }
    }

    fn near(&self, t: f64) -> DriveInstant {
        let (d, quadrature) = self.cursor.near_with_quadrature(&self.drive, t);
        DriveInstant { d, quadrature }
    }

    fn refresh_rates(&mut self) {
        self.refresh_rates_at(&self.now());
    }

    fn refresh_rates_at(&mut self, at: &DriveInstant) {
        let mut r = std::mem::take(&mut self.rates);
        rates(&self.c, &self.ring(), &self.x, at, &mut r);
        self.rates = r;
    }

    /// The first quantity of the state that is not finite, if any.
    pub fn divergence(&self) -> Option<Divergence> {
        let sum: f64 = self
            .x
            .iter()
            .zip(&self.rates)
            .map(|(x, r)| x.iter().sum::<f64>() + r.normal_load + r.friction[0] + r.friction[1])
            .sum::<f64>()
            + self
                .undamped
                .iter()
                .flatten()
                .map(|u| u[0] + u[1])
                .sum::<f64>();
        if sum.is_finite() {
            return None;
        }
        let time = self.time();
        for (x, r) in self.x.iter().zip(&self.rates) {
            let named = [
                ("y1", x[0]),
                ("v1", x[1]),
                ("y2", x[2]),
                ("v2", x[3]),
                ("normal_load", r.normal_load),
                ("friction_force", r.friction[0]),
                ("friction_force", r.friction[1]),
            ];
            if let Some((quantity, value)) = named.into_iter().find(|(_, v)| !v.is_finite()) {
                return Some(Divergence {
                    time,
                    quantity,
                    value,
                });
            }
        }
        self.undamped.iter().flatten().find_map(|u| {
            [("undamped_y1", u[0]), ("undamped_v1", u[1])]
                .into_iter()
                .find(|(_, v)| !v.is_finite())
                .map(|(quantity, value)| Divergence {
                    time,
                    quantity,
                    value,
                })
        })
    }

    /// The sample at the current time.
    pub fn sample(&self) -> DiscSample {
        let at = self.now();
        let sectors = (0..self.blades())
            .map(|j| {
                let (x, r) = (self.x[j], self.rates[j]);
                let (cos_b, sin_b) = self.phase[j];
                let [uy, uv] = self.undamped.as_ref().map_or([f64::NAN; 2], |u| u[j]);
                SectorSample {
                    y1: x[0],
                    v1: x[1],
                    y2: x[2],
                    v2: x[3],
                    normal_load: r.normal_load,
                    friction_force: r.friction,
                    contact: self.contacts[j].map(|k| k.kind()),
                    excitation_force: at.d.force * cos_b + at.quadrature * sin_b,
                    undamped_y1: uy,
                    undamped_v1: uv,
                }
            })
            .collect();
        DiscSample {
            time: at.d.time,
            disc_speed: at.d.disc.speed,
            disc_acceleration: at.d.disc.acceleration,
            sectors,
        }
    }

    /// Advances the disc (and its undamped twin) by one step and returns the sample at its
    /// end.
    pub fn step(&mut self) -> DiscSample {
        self.advance();
        self.sample()
    }

    /// [`step`](Self::step) without building the sample.
    pub fn advance(&mut self) {
        let h = self.settings.step;
        let d0 = self.now();
        let ((dm, qm), (d1, q1)) = self.cursor.advance_with_quadrature(&self.drive);
        let (dm, d1) = (
            DriveInstant {
                d: dm,
                quadrature: qm,
            },
            DriveInstant {
                d: d1,
                quadrature: q1,
            },
        );
        self.step_events.clear();
        self.steps += 1;
        if self.undamped.is_some() {
            self.undamped_step(&d0, &dm, &d1, h);
        }
        self.ring_sub_step(&dm, &d1, h);
        if self.collect_due_at_end() {
            self.step_with_events(d0, d1);
        } else {
            self.accept_end();
        }
    }

    /// An RK4 sub-step of the whole ring from the current state, into `work.end`.
    fn ring_sub_step(&mut self, dm: &DriveInstant, d1: &DriveInstant, h: f64) {
        let seg = ring(&self.disc, &self.phase, &self.laws);
        let w = &mut self.work;
        rk4(
            &self.c,
            &seg,
            &self.x,
            &self.rates,
            dm,
            d1,
            h,
            &mut w.stages,
            &mut w.end,
            &mut w.end_rates,
        );
    }

    /// A sub-step of the ring from the current state at `t0` to the instant of `d1`.
    fn ring_sub_step_ending(&mut self, t0: f64, d1: &DriveInstant) {
        let tau = d1.d.time - t0;
        if tau <= 0.0 {
            self.work.end.copy_from_slice(&self.x);
            self.work.end_rates.copy_from_slice(&self.rates);
            return;
        }
        let dm = self.near(t0 + tau / 2.0);
        self.ring_sub_step(&dm, d1, tau);
    }

    fn accept_end(&mut self) {
        std::mem::swap(&mut self.x, &mut self.work.end);
        std::mem::swap(&mut self.rates, &mut self.work.end_rates);
    }

    /// Collects into `work.due` the contacts due for a transition at `work.end`; whether any is.
    fn collect_due_at_end(&mut self) -> bool {
        let seg = ring(&self.disc, &self.phase, &self.laws);
        let w = &mut self.work;
        w.due.clear();
        for j in 0..self.x.len() {
            for side in Side::BOTH {
                let k = kinematics(&seg, &w.end, &w.end_rates, j, side);
                if law_due(&self.c.half, self.contacts[j][side as usize], &k).is_some() {
                    w.due.push((j, side));
                }
            }
        }
        !w.due.is_empty()
    }

    /// Whether a contact is due at the current state.
    fn any_due_now(&self) -> bool {
        let seg = self.ring();
        (0..self.x.len()).any(|j| {
            Side::BOTH.into_iter().any(|side| {
                let k = kinematics(&seg, &self.x, &self.rates, j, side);
                law_due(&self.c.half, self.contacts[j][side as usize], &k).is_some()
            })
        })
    }

    /// The rest of a step that needs one or more transitions (module docs); `work.due` holds
    /// the contacts due at the end of the whole step.
    #[cold]
    fn step_with_events(&mut self, d0: DriveInstant, d1: DriveInstant) {
        let (mut t, t_end) = (d0.d.time, d1.d.time);
        for event in 0..self.max_events_per_step() {
            let remaining = t_end - t;
            let tau = if self.any_due_now() {
                // Due right at the start of the interval (a grazing or immediate switch).
                0.0
            } else {
                // The whole step was found to need a transition: no need to repeat it.
                if event > 0 {
                    self.ring_sub_step_ending(t, &d1);
                    if !self.collect_due_at_end() {
                        self.accept_end();
                        return;
                    }
                }
                let tau = self.locate(t, remaining);
                self.accept_end();
                tau
            };
            t += tau;
            self.switch_due(t);
        }
        // Too many switches in one step: finish it in the state reached.
        self.counts.event_limit_reached += 1;
        self.ring_sub_step_ending(t, &d1);
        self.accept_end();
    }

    /// The first instant in `(0, len]` after `t` where one of `work.due` is due, bracketed to
    /// `event_tolerance` as a bisection would: the lower end never due, the upper end due.
    /// The trial points are those of the Illinois method on the contacts' trip function
    /// ([`trip`]), which reaches the tolerance in a handful of sub-steps where halving takes
    /// about 24; a bisection point is taken instead whenever the bracket does not shrink to
    /// half in two trials. Returns the upper end, the ring's state there in `work.end`.
    fn locate(&mut self, t: f64, len: f64) -> f64 {
        let tolerance = self.settings.event_tolerance;
        let (mut lo, mut hi) = (0.0, len);
        let (mut g_lo, mut g_hi) = (self.trip_of_due(false), self.trip_of_due(true));
        // Which end the last trial replaced (true: the upper); the width two trials ago.
        let (mut replaced_hi, mut checkpoint, mut trials, mut halve) = (None, len, 0, false);
        while let Some(mid) = midpoint(lo, hi, tolerance) {
            let mut x = mid;
            if !halve && g_lo < 0.0 && g_hi > 0.0 {
                let secant = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
                let margin = 0.25 * tolerance;
                let clamped = secant.clamp(lo + margin, hi - margin);
                if lo < clamped && clamped < hi {
                    x = clamped;
                }
            }
            halve = false;
            trials += 1;
            let (due, g) = self.due_after(t, x);
            if due {
                hi = x;
                g_hi = g;
                if replaced_hi == Some(true) {
                    g_lo *= 0.5;
                }
                replaced_hi = Some(true);
            } else {
                lo = x;
                g_lo = g;
                if replaced_hi == Some(false) {
                    g_hi *= 0.5;
                }
                replaced_hi = Some(false);
            }
            if trials % 2 == 0 {
                halve = hi - lo > 0.5 * checkpoint;
                checkpoint = hi - lo;
            }
        }
        self.work.trials += trials;
        let d1 = self.near(t + hi);
        self.ring_sub_step_ending(t, &d1);
        hi
    }

    /// The largest trip function among `work.due`, at the current state or (`at_end`) at
    /// `work.end`.
    fn trip_of_due(&self, at_end: bool) -> f64 {
        let seg = self.ring();
        let (x, r) = if at_end {
            (&self.work.end, &self.work.end_rates)
        } else {
            (&self.x, &self.rates)
        };
        self.work
            .due
            .iter()
            .map(|&(j, side)| {
                let k = kinematics(&seg, x, r, j, side);
                trip(
                    &self.c.half,
                    self.contacts[j][side as usize],
                    &k,
                    self.settings.step,
                )
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Whether one of `work.due` is due after a sub-step of length `tau` from `t`, and their
    /// largest trip function there; if one is, `work.due` keeps those that are.
    fn due_after(&mut self, t: f64, tau: f64) -> (bool, f64) {
        let d1 = self.near(t + tau);
        let tau = d1.d.time - t;
        let dm = self.near(t + tau / 2.0);
        let mut due = std::mem::take(&mut self.work.due);
        let mut still = std::mem::take(&mut self.work.still_due);
        still.clear();
        let (h, law) = (self.settings.step, self.c.half);
        let mut g = f64::NEG_INFINITY;
        let mut judge = |contact: Contact, k: &ContactKinematics, c: (usize, Side)| {
            g = g.max(trip(&law, contact, k, h));
            if law_due(&law, contact, k).is_some() {
                still.push(c);
            }
        };
        let dampers = due.len() - due.windows(2).filter(|p| p[0].0 == p[1].0).count();
        if self.windows && dampers * WINDOW < self.blades() {
            let mut i = 0;
            while i < due.len() {
                let j = due[i].0;
                self.window_sub_step(j, &dm, &d1, tau);
                let w = &self.work.window;
                let seg = w.sectors.segment();
                while i < due.len() && due[i].0 == j {
                    let side = due[i].1;
                    let k = kinematics(&seg, &w.end, &w.end_rates, WINDOW_BEFORE, side);
                    judge(self.contacts[j][side as usize], &k, due[i]);
                    i += 1;
                }
            }
        } else {
            if tau <= 0.0 {
                self.work.end.copy_from_slice(&self.x);
                self.work.end_rates.copy_from_slice(&self.rates);
            } else {
                self.ring_sub_step(&dm, &d1, tau);
            }
            let seg = self.ring();
            for &(j, side) in &due {
                let k = kinematics(&seg, &self.work.end, &self.work.end_rates, j, side);
                judge(self.contacts[j][side as usize], &k, (j, side));
            }
        }
        let any = !still.is_empty();
        if any {
            std::mem::swap(&mut due, &mut still);
        }
        self.work.due = due;
        self.work.still_due = still;
        (any, g)
    }

    /// An RK4 sub-step of the window around damper `j` alone, into `work.window.end`.
    fn window_sub_step(&mut self, j: usize, dm: &DriveInstant, d1: &DriveInstant, tau: f64) {
        let n = self.blades();
        let w = &mut self.work.window;
        w.sectors.k1.clear();
        w.sectors.phase.clear();
        w.sectors.laws.clear();
        w.x.clear();
        w.rates.clear();
        for i in 0..WINDOW {
            let g = (j + n + i - WINDOW_BEFORE) % n;
            w.sectors.k1.push(self.disc.blade_stiffness[g]);
            w.sectors.phase.push(self.phase[g]);
            w.sectors.laws.push(self.laws[g]);
            w.x.push(self.x[g]);
            w.rates.push(self.rates[g]);
        }
        w.end.resize(WINDOW, [0.0; 4]);
        w.end_rates.resize(WINDOW, SectorRates::default());
        if tau <= 0.0 {
            w.end.copy_from_slice(&w.x);
            w.end_rates.copy_from_slice(&w.rates);
            return;
        }
        let seg = w.sectors.segment();
        rk4(
            &self.c,
            &seg,
            &w.x,
            &w.rates,
            dm,
            d1,
            tau,
            &mut self.work.window_stages,
            &mut w.end,
            &mut w.end_rates,
        );
    }

    /// Switches every contact due at the current state, at time `t`: each is judged on the
    /// state before any of them switched, and the rates are recomputed once after.
    fn switch_due(&mut self, t: f64) {
        let mut changes = std::mem::take(&mut self.work.changes);
        changes.clear();
        let seg = ring(&self.disc, &self.phase, &self.laws);
        for j in 0..self.x.len() {
            for side in Side::BOTH {
                let k = kinematics(&seg, &self.x, &self.rates, j, side);
                let contact = self.contacts[j][side as usize];
                if let Some(transition) = law_due(&self.c.half, contact, &k) {
                    self.step_events.push(DiscTransition {
                        time: t,
                        damper: j,
                        side,
                        transition,
                        normal_load: self.rates[j].normal_load,
                        friction_force: self.rates[j].friction[side as usize],
                        relative_displacement: k.y1 - k.y2,
                    });
                    changes.push((j, side, self.c.half.apply(contact, transition, &k)));
                    self.counts.count(transition);
                }
            }
        }
        for &(j, side, contact) in &changes {
            self.contacts[j][side as usize] = contact;
            self.laws[j][side as usize] = Law::of(&self.c.half, contact);
        }
        self.work.changes = changes;
        self.refresh_rates_at(&self.near(t));
    }

    /// One RK4 step of the undamped disc (the coupled blades, no dampers).
    fn undamped_step(&mut self, d0: &DriveInstant, dm: &DriveInstant, d1: &DriveInstant, h: f64) {
        let Some(u) = self.undamped.as_mut() else {
            return;
        };
        let n = u.len();
        let c = &self.c;
        let k1s = &self.disc.blade_stiffness;
        let phase = &self.phase;
        let accel = |x: &[[f64; 2]], i: usize, at: &DriveInstant| {
            let p = if i > 0 { i - 1 } else { n - 1 };
            let q = if i + 1 < n { i + 1 } else { 0 };
            let coupling = c.kc * ((2.0 * x[i][0] - x[p][0]) - x[q][0]);
            let (cos_b, sin_b) = phase[i];
            let force = (at.d.force * cos_b + at.quadrature * sin_b) - coupling;
            (force - c.c1 * x[i][1] - k1s[i] * x[i][0]) * c.inv_m1 + c.l1 * at.d.disc.acceleration
        };
        let [s, k1, k2, k3, k4] = &mut self.work.undamped;
        for i in 0..n {
            k1[i] = [u[i][1], accel(u, i, d0)];
        }
        for i in 0..n {
            s[i] = [u[i][0] + h / 2.0 * k1[i][0], u[i][1] + h / 2.0 * k1[i][1]];
        }
        for i in 0..n {
            k2[i] = [s[i][1], accel(s, i, dm)];
        }
        for i in 0..n {
            s[i] = [u[i][0] + h / 2.0 * k2[i][0], u[i][1] + h / 2.0 * k2[i][1]];
        }
        for i in 0..n {
            k3[i] = [s[i][1], accel(s, i, dm)];
        }
        for i in 0..n {
            s[i] = [u[i][0] + h * k3[i][0], u[i][1] + h * k3[i][1]];
        }
        for i in 0..n {
            k4[i] = [s[i][1], accel(s, i, d1)];
        }
        for i in 0..n {
            for m in 0..2 {
                u[i][m] += h / 6.0 * (k1[i][m] + 2.0 * k2[i][m] + 2.0 * k3[i][m] + k4[i][m]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Parameters;
    use crate::integrator::Simulation;

    fn paper() -> Parameters {
        Parameters::default()
    }

    /// `n` blades of stiffness k1 (1 + δ_j)², δ_j a fixed pattern within ±`amplitude`.
    fn mistuned(k1: f64, n: usize, amplitude: f64) -> Vec<f64> {
        (0..n)
            .map(|j| k1 * (1.0 + amplitude * ((j * 7 % 11) as f64 / 5.0 - 1.0)).powi(2))
            .collect()
    }

    fn disc_of(p: &Parameters, k1: Vec<f64>, kc: f64) -> BladedDisc {
        BladedDisc {
            sector: p.model(),
            coupling_stiffness: kc,
            blade_stiffness: k1,
        }
    }

    /// Tuned and forced in phase, every sector is the paper's blade (the issue's reduction 1):
    /// every blade of the disc against the single blade as `blade_sim run` steps it, over the
    /// paper's whole run (the 3 s spin-up and 7 s at speed), to round-off; and one blade alone
    /// (N = 1), where damper 0 sits between blade 0 and itself.
    #[test]
    fn a_tuned_disc_forced_in_phase_is_the_single_blade() {
        let p = paper();
        let k1 = p.model().blade.stiffness;
        for n in [1, 3, 24] {
            let mut single = Simulation::new(p.model(), p.drive(), p.integration());
            let mut disc = DiscSimulation::new(
                disc_of(&p, vec![k1; n], 0.3 * k1),
                0,
                p.drive(),
                p.integration(),
            );
            let (mut worst, mut peak, mut worst_n) = (0.0_f64, 0.0_f64, 0.0_f64);
            for _ in 0..p.steps() {
                let s = single.step();
                disc.advance();
                peak = peak.max(s.y1.abs());
                for (x, r) in disc.x.iter().zip(&disc.rates) {
                    worst = worst.max((x[0] - s.y1).abs()).max((x[2] - s.y2).abs());
                    worst_n = worst_n.max((r.normal_load - s.normal_load).abs());
                }
                let u = disc.undamped.as_ref().unwrap();
                worst = worst.max(
                    u.iter()
                        .map(|u| (u[0] - s.undamped_y1).abs())
                        .fold(0.0, f64::max),
                );
            }
            assert!(worst < 1e-11 * peak, "N = {n}: {worst:e} m of {peak:e} m");
            assert!(worst_n < 1e-8, "N = {n}: normal load {worst_n:e} N");
            let (a, b) = (single.transition_counts(), disc.transition_counts());
            assert!(a.total() > 1000, "{a:?}");
            assert_eq!(b.stick_to_slip, 2 * n as u64 * a.stick_to_slip, "N = {n}");
            assert_eq!(b.total(), 2 * n as u64 * a.total(), "N = {n}");
        }
    }

    /// A window around a damper gives the bisection the same bits as the whole ring: a
    /// mistuned disc with a travelling wave, through the spin-up, stepped both ways.
    #[test]
    fn windowed_event_location_equals_the_whole_ring_bit_for_bit() {
        let p = paper();
        let k1 = p.model().blade.stiffness;
        let n = 24;
        let stiffness = mistuned(k1, n, 0.03);
        let make = |windows| {
            DiscSimulation::new(
                disc_of(&p, stiffness.clone(), 0.1 * k1),
                3,
                p.drive(),
                p.integration(),
            )
            .with_windows(windows)
        };
        let (mut a, mut b) = (make(true), make(false));
        assert!(a.windows && !b.windows);
        for step in 0..150_000 {
            a.advance();
            b.advance();
            assert!(
                a.x.iter()
                    .flatten()
                    .zip(b.x.iter().flatten())
                    .all(|(u, v)| u.to_bits() == v.to_bits()),
                "step {step}"
            );
        }
        assert!(
            a.transition_counts().total() > 1000,
            "{:?}",
            a.transition_counts()
        );
        assert_eq!(a.transition_counts(), b.transition_counts());
    }

    /// The window is as small as it may be and no smaller: its sub-step gives the values a
    /// damper's contacts read (both blades' and the damper's end state, the damper's end
    /// rates) bit for bit as the ring's does, at every damper and several lengths, from a
    /// state with every kind of contact; a window one sector shorter on either side does not
    /// (checked by hand: WINDOW_BEFORE = 1, or WINDOW = 5, fail here).
    #[test]
    fn a_window_sub_step_gives_the_rings_values_where_the_contacts_read() {
        let p = paper();
        let k1 = p.model().blade.stiffness;
        let n = 17;
        let stiffness = mistuned(k1, n, 0.04);
        let mut sim = DiscSimulation::new(
            disc_of(&p, stiffness, 0.2 * k1),
            2,
            p.drive(),
            p.integration(),
        );
        let mut kinds = std::collections::HashSet::new();
        for _ in 0..60_000 {
            sim.advance();
            kinds.extend(sim.contacts.iter().flatten().map(|c| c.kind()));
        }
        assert!(kinds.contains(&ContactKind::Slip) && kinds.contains(&ContactKind::Stick));
        let t = sim.time();
        for tau in [1e-7, 3.3e-6, 2e-5] {
            let d1 = sim.near(t + tau);
            let tau = d1.d.time - t;
            let dm = sim.near(t + tau / 2.0);
            sim.ring_sub_step(&dm, &d1, tau);
            for j in 0..n {
                sim.window_sub_step(j, &dm, &d1, tau);
                let w = &sim.work.window;
                let (x, r) = (&sim.work.end, &sim.work.end_rates);
                let i = WINDOW_BEFORE;
                let same =
                    |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(
                    same(&w.end[i], &x[j]),
                    "tau {tau:e}, damper {j}: its sector"
                );
                assert!(
                    same(&w.end[i + 1], &x[(j + 1) % n]),
                    "tau {tau:e}, damper {j}: blade j+1"
                );
                assert!(
                    same(&w.end_rates[i].state, &r[j].state),
                    "tau {tau:e}, damper {j}: rates"
                );
                assert_eq!(
                    w.end_rates[i].normal_load.to_bits(),
                    r[j].normal_load.to_bits()
                );
                assert_eq!(
                    w.end_rates[i].normal_load_rate.to_bits(),
                    r[j].normal_load_rate.to_bits()
                );
            }
        }
    }

    /// A parameter change while running: the same disc again changes nothing (bit for bit), a
    /// disc of another number of blades is not taken, and a new friction coefficient is the
    /// disc's from then on.
    #[test]
    fn set_disc_keeps_the_state_and_takes_the_new_constants() {
        let mut p = Parameters::default();
        p.disc.blades = 5;
        p.disc.coupling_stiffness = 2e4;
        p.mistuning.scatter = 0.02;
        let new = || DiscSimulation::new(p.bladed_disc(), 1, p.drive(), p.integration());
        let (mut a, mut b) = (new(), new());
        for _ in 0..40_000 {
            a.advance();
            b.advance();
        }
        assert!(b.set_disc(p.bladed_disc(), 1));
        let mut four = p.clone();
        four.disc.blades = 4;
        assert!(!b.set_disc(four.bladed_disc(), 1));
        for _ in 0..5_000 {
            assert_eq!(a.step(), b.step());
        }
        let mut slippery = p.clone();
        slippery.contact.friction_coefficient = 0.05;
        assert!(b.set_disc(slippery.bladed_disc(), 1));
        assert_eq!(b.disc().sector.contact.friction_coefficient, 0.05);
        for _ in 0..2_000 {
            a.advance();
            b.advance();
        }
        assert_ne!(a.sample(), b.sample(), "the new friction acts");
        assert_eq!(b.blades(), 5);
    }
}
