//! Every CDR decode the node does, under mutated input (issue 19): the command topics' types
//! and the request of every service the node serves are decoded as the node's readers decode
//! them (rustdds's CDR decoder with the whole-sample check, `vendor/rustdds` patch 8), from
//! mutations of valid samples; what decodes goes on to what the node does with it (the command
//! checks of [`super::commands`], the parameter services' [`super::parameter_services::handle`]
//! on a host that applies the node's own checks, the type-description answer). A panic fails
//! the run, and so does any single allocation above [`LARGEST_ALLOWED`] while one input is
//! handled (the inputs are at most a datagram's 64 kB; the node's readers take samples of at
//! most [`super::refusals::MAX_RECEIVED_SAMPLE_SIZE`]).
//!
//! ```text
//! BLADE_FUZZ_SECONDS=3600 BLADE_FUZZ_SEED=7 cargo test --release --lib decode_fuzz -- --nocapture
//! ```
//!
//! (2 s and seed 0x5eed by default, as the test command runs it.) Every input is a function of
//! (seed, iteration), printed with the input on a failure.

use super::commands;
use super::msg::{
    GetSimulationStateRequest, GetSimulatorFeaturesRequest, ResetSimulationRequest,
    SetSimulationStateRequest, SimulationState, StepSimulationRequest, TriggerRequest,
};
use super::parameter_services::{self, ParameterHost, ParameterRequest};
use super::type_description_service::{self, GetTypeDescriptionRequest};
use crate::config::{Param, ParameterSet};
use crate::msg::{DiscSpeedCommand, ExcitationCommand, Float64};
use crate::settings::Configuration;
use ros2_client::ParameterValue;
use ros2_client::rcl_interfaces as rcl;
use rustdds::RepresentationIdentifier;
use rustdds::no_key::Decode;
use rustdds::serialization::CdrDeserializeSeedDecoder;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::{Cell, RefCell};
use std::marker::PhantomData;
use std::panic::{self, AssertUnwindSafe};
use std::time::{Duration, Instant};

// --- The allocation watch (this test binary's allocator) ----------------------------------

struct Watching;

thread_local! {
    static WATCH: Cell<bool> = const { Cell::new(false) };
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

fn note(size: usize) {
    if WATCH.try_with(Cell::get).unwrap_or(false) {
        let _ = LARGEST.try_with(|l| l.set(l.get().max(size)));
    }
}

// SAFETY: every call is handed to the system allocator unchanged; `note` only reads and writes
// two thread-local cells, which allocate nothing.
unsafe impl GlobalAlloc for Watching {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size);
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Watching = Watching;

/// The bound on one allocation while an input is handled: a request's answer may hold the
/// whole parameter table's descriptors or a type description (tens of kB); 4 MiB is two orders
/// above what any legitimate input makes and far below what a length field of 2^32 would.
const LARGEST_ALLOWED: usize = 4 << 20;

// --- A deterministic generator (splitmix64) -----------------------------------------------

struct Rng(u64);

impl Rng {
    fn new(seed: u64, iteration: u64) -> Self {
        let mut r = Rng(seed ^ iteration.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        r.next();
        r
    }
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

const INTERESTING: [u32; 10] = [
    0,
    1,
    3,
    0xFF,
    0xFFFF,
    0x7FFF_FFFF,
    0x8000_0000,
    0xFFFF_FFFE,
    0xFFFF_FFFF,
    0x0010_0000,
];

/// A mutation of `seed` (the CDR body, without its 4-byte encapsulation header).
fn mutate(seed: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut m = seed.to_vec();
    for _ in 0..1 + rng.below(3) {
        let len = m.len().max(1);
        match rng.below(7) {
            0 => {
                if let Some(b) = m.get_mut(rng.below(len)) {
                    *b ^= 1 << rng.below(8);
                }
            }
            1 => {
                if let Some(b) = m.get_mut(rng.below(len)) {
                    *b = rng.next() as u8;
                }
            }
            2 | 3 => {
                // A length, count or number at a 4-byte boundary, where CDR puts them.
                let v = INTERESTING[rng.below(INTERESTING.len())].to_le_bytes();
                let at = rng.below(len / 4 + 1) * 4;
                for (k, b) in v.iter().enumerate() {
                    if let Some(x) = m.get_mut(at + k) {
                        *x = *b;
                    }
                }
            }
            4 => {
                // NaN, infinities, the largest double, at an 8-byte boundary.
                let v = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MAX, -0.0][rng.below(5)];
                let at = rng.below(len / 8 + 1) * 8;
                for (k, b) in v.to_le_bytes().iter().enumerate() {
                    if let Some(x) = m.get_mut(at + k) {
                        *x = *b;
                    }
                }
            }
            5 => m.truncate(rng.below(len)),
            _ => {
                let a = rng.below(len);
                let b = (a + rng.below(32)).min(m.len());
                let slice = m.get(a..b).map(<[u8]>::to_vec).unwrap_or_default();
                m.extend(slice);
            }
        }
    }
    m.truncate(64 * 1024);
    m
}

// --- The node's decoding, and what it does with a decoded value ----------------------------

/// Decodes `body` as the node's readers do (little-endian CDR, the whole sample).
fn decode<T: DeserializeOwned>(body: &[u8]) -> Option<T> {
    CdrDeserializeSeedDecoder::new(PhantomData::<T>, PhantomData::<()>)
        .decode_bytes(body, RepresentationIdentifier::CDR_LE)
        .ok()
}

fn body<T: Serialize>(value: &T) -> Vec<u8> {
    cdr_encoding::to_vec::<T, byteorder::LittleEndian>(value).expect("CDR")
}

/// Hands `body`, if it decodes as the request `Q`, to the parameter services as the node's
/// main loop does (`make` is the request's [`ParameterRequest`] variant).
fn serve<Q: DeserializeOwned, A>(
    body: &[u8],
    host: &Host,
    make: impl FnOnce(Q, tokio::sync::oneshot::Sender<A>) -> ParameterRequest,
) {
    if let Some(request) = decode::<Q>(body) {
        let (tx, _) = tokio::sync::oneshot::channel();
        parameter_services::handle(host, make(request, tx));
    }
}

/// A parameter host with the node's checks (type, rules between parameters).
struct Host(RefCell<Configuration>);

impl ParameterHost for Host {
    fn value(&self, name: &str) -> Option<ParameterValue> {
        Configuration::spec(name).map(|s| super::to_ros(&s.value_in(&self.0.borrow())))
    }
    fn names(&self) -> Vec<String> {
        Configuration::params()
            .map(|s| s.name.to_string())
            .collect()
    }
    fn parameters(&self) -> Configuration {
        self.0.borrow().clone()
    }
    fn set(&self, name: &str, value: ParameterValue) -> Result<(), String> {
        let current = self.0.borrow().clone();
        super::check_ros_type(&current, name, &value)?;
        let next = super::check_parameter_set(&current, name, &value)?;
        *self.0.borrow_mut() = next;
        Ok(())
    }
}

/// One kind of input: its name, valid seeds, and what the node does with a body.
struct Target {
    name: &'static str,
    seeds: Vec<Vec<u8>>,
    handle: fn(&[u8], &Host),
}

fn json<T: DeserializeOwned>(v: serde_json::Value) -> T {
    serde_json::from_value(v).expect("seed")
}

fn parameter(name: &str, ptype: u8, double: f64, string: &str) -> serde_json::Value {
    serde_json::json!({"name": name, "value": {
        "ptype": ptype, "boolean_value": true, "int_value": 7, "double_value": double,
        "string_value": string, "byte_array": [1, 2], "bool_array": [true],
        "int_array": [1, -1], "double_array": [0.5], "string_array": ["a", "bc"]}})
}

fn targets() -> Vec<Target> {
    let names = serde_json::json!({"names": ["damper.mass", "excitation.amplitude", "nope"]});
    let set = serde_json::json!({"parameter": [
        parameter("excitation.amplitude", 3, 500.0, ""),
        parameter("disc.profile", 4, 0.0, "constant"),
        parameter("damper.mass", 3, -1.0, ""),
    ]});
    vec![
        Target {
            name: "std_msgs/Float64 (disc_speed_cmd, excitation_amplitude_cmd)",
            seeds: [0.0, 300.0, 1e6]
                .iter()
                .map(|&data| body(&Float64 { data }))
                .collect(),
            handle: |b, h| {
                if let Some(m) = decode::<Float64>(b) {
                    let p = h.parameters().physics;
                    let _ = commands::disc_speed(
                        &DiscSpeedCommand {
                            target_speed: m.data,
                            ramp_time: 0.0,
                        },
                        &p,
                        "disc_speed_cmd",
                    );
                    let _ = commands::amplitude(m.data, &p);
                }
            },
        },
        Target {
            name: "blade_dynamics/DiscSpeedCommand",
            seeds: vec![body(&DiscSpeedCommand {
                target_speed: 500.0,
                ramp_time: 2.0,
            })],
            handle: |b, h| {
                if let Some(m) = decode::<DiscSpeedCommand>(b) {
                    let _ = commands::disc_speed(&m, &h.parameters().physics, "disc_speed_command");
                }
            },
        },
        Target {
            name: "blade_dynamics/ExcitationCommand",
            seeds: ["paper", "integrated", ""]
                .iter()
                .map(|form| {
                    body(&ExcitationCommand {
                        amplitude: 400.0,
                        engine_order: 2.0,
                        phase_form: form.to_string(),
                    })
                })
                .collect(),
            handle: |b, h| {
                if let Some(m) = decode::<ExcitationCommand>(b) {
                    let _ = commands::excitation(&m, &h.parameters().physics);
                }
            },
        },
        Target {
            name: "simulation_interfaces and std_srvs requests",
            seeds: vec![
                body(&TriggerRequest::default()),
                body(&StepSimulationRequest { steps: 5000 }),
                body(&ResetSimulationRequest::default()),
                body(&SetSimulationStateRequest {
                    state: SimulationState { state: 2 },
                }),
            ],
            handle: |b, _| {
                let _ = decode::<TriggerRequest>(b);
                let _ = decode::<GetSimulationStateRequest>(b);
                let _ = decode::<GetSimulatorFeaturesRequest>(b);
                let _ = decode::<StepSimulationRequest>(b);
                let _ = decode::<ResetSimulationRequest>(b);
                let _ = decode::<SetSimulationStateRequest>(b);
            },
        },
        Target {
            name: "rcl_interfaces parameter requests",
            seeds: vec![
                body(&json::<rcl::GetParametersRequest>(names.clone())),
                body(&json::<rcl::ListParametersRequest>(
                    serde_json::json!({"prefixes": ["damper", "disc"], "depth": 0}),
                )),
                body(&json::<rcl::SetParametersRequest>(set)),
            ],
            handle: |b, h| {
                serve(b, h, ParameterRequest::Get);
                serve(b, h, ParameterRequest::Types);
                serve(b, h, ParameterRequest::Describe);
                serve(b, h, ParameterRequest::List);
                serve(b, h, ParameterRequest::Set);
                serve(b, h, ParameterRequest::SetAtomically);
            },
        },
        Target {
            name: "type_description_interfaces/GetTypeDescription request",
            seeds: vec![body(&GetTypeDescriptionRequest {
                type_name: "blade_dynamics/msg/BladeState".into(),
                type_hash: String::new(),
                include_type_sources: true,
            })],
            handle: |b, _| {
                if let Some(r) = decode::<GetTypeDescriptionRequest>(b) {
                    let _ = type_description_service::answer(&r);
                }
            },
        },
    ]
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| {
            let v = v.trim();
            v.strip_prefix("0x")
                .map_or_else(|| v.parse().ok(), |h| u64::from_str_radix(h, 16).ok())
        })
        .unwrap_or(default)
}

#[test]
fn every_decode_of_the_node_survives_mutated_input() {
    let seconds = env_u64("BLADE_FUZZ_SECONDS", 2);
    let seed = env_u64("BLADE_FUZZ_SEED", 0x5eed);
    let targets = targets();
    let host = Host(RefCell::new(Configuration::default()));
    let start = Instant::now();
    let mut iterations = 0u64;
    let mut largest = 0;
    while iterations < 1000 || start.elapsed() < Duration::from_secs(seconds) {
        let mut rng = Rng::new(seed, iterations);
        let k = rng.below(targets.len());
        let t = &targets[k];
        let input = mutate(&t.seeds[rng.below(t.seeds.len())], &mut rng);
        WATCH.with(|w| w.set(true));
        LARGEST.with(|l| l.set(0));
        let outcome = panic::catch_unwind(AssertUnwindSafe(|| (t.handle)(&input, &host)));
        WATCH.with(|w| w.set(false));
        let biggest = LARGEST.with(Cell::get);
        let hex: String = input.iter().map(|b| format!("{b:02x}")).collect();
        assert!(
            outcome.is_ok(),
            "seed {seed:#x} iteration {iterations}: {} panicked on the body {hex}",
            t.name
        );
        assert!(
            biggest <= LARGEST_ALLOWED,
            "seed {seed:#x} iteration {iterations}: {} allocated {biggest} bytes at once \
             (at most {LARGEST_ALLOWED}) for the body {hex}",
            t.name
        );
        largest = largest.max(biggest);
        iterations += 1;
    }
    println!(
        "decode_fuzz: seed {seed:#x}: {iterations} inputs in {:.1} s over {} types, largest \
         single allocation {largest} bytes",
        start.elapsed().as_secs_f64(),
        targets.len()
    );
}
