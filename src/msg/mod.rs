//! ROS 2 message layouts: ours (`msg/*.msg`) and the standard ones the node publishes and
//! receives, with their CDR encoding. What a bag stores and what a subscriber receives; it knows
//! no transport (the node adds the DDS type names and the services, `node::msg`).
//!
//! The structs are generated at build time (`build.rs`) from the `.msg` texts of
//! [`DEFINITIONS`] (ours are the files in `msg/`) with the parser the type hashes come from
//! (`crate::type_hash`): each has the fields of its text in the same order with the same types,
//! so that CDR serialisation by serde matches what rosidl generates (`tests/messages.rs` checks
//! them against rosidl's parser, `tests/type_hash.rs` the built-in [`TYPE_HASHES`] against
//! rosidl's generated JSON). A ROS 2 subscriber matches on the DDS type name `pkg::msg::dds_::Type_`, which
//! `node::msg::DdsTypeName` gives.

mod definitions;

pub use definitions::*;
use serde::{Deserialize, Serialize};

include!(concat!(env!("OUT_DIR"), "/messages.rs"));

/// A message type with its ROS 2 package and name.
pub trait RosMessage: Serialize + for<'de> Deserialize<'de> + 'static {
    /// ROS 2 package.
    const PACKAGE: &'static str;
    /// Message name.
    const NAME: &'static str;
    /// `pkg/Name`, as bags and `ros2 topic` write it (`pkg/msg/Name` is [`RosMessage::ros_type`]).
    const FULL_NAME: &'static str;
    /// `pkg/msg/Name`.
    fn ros_type() -> String {
        format!("{}/msg/{}", Self::PACKAGE, Self::NAME)
    }
}

/// The `.msg` text of `pkg/Name` (or `pkg/msg/Name`), from [`DEFINITIONS`].
pub fn definition(name: &str) -> Option<&'static str> {
    let name = name.replace("/msg/", "/");
    DEFINITIONS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, d)| *d)
}

/// The separator rosbag2 writes between a message's definition and each dependency's.
pub const DEFINITION_SEPARATOR: &str =
    "================================================================================\n";

/// The `ros2msg` schema of `pkg/Name` as rosbag2 embeds it in MCAP: the type's own `.msg`
/// text, then each type it uses, depth first in sorted order and each once, after a newline,
/// [`DEFINITION_SEPARATOR`] and a `MSG: pkg/Name` line. `None` if a type is not in
/// [`DEFINITIONS`].
pub fn concatenated_definition(name: &str) -> Option<String> {
    fn append(name: &str, seen: &mut Vec<String>, text: &mut String) -> Option<()> {
        let mut used = deps(name)?;
        used.sort();
        for dep in used {
            if seen.contains(&dep) {
                continue;
            }
            seen.push(dep.clone());
            text.push('\n');
            text.push_str(DEFINITION_SEPARATOR);
            text.push_str(&format!("MSG: {dep}\n"));
            text.push_str(definition(&dep)?);
            append(&dep, seen, text)?;
        }
        Some(())
    }
    let name = name.replace("/msg/", "/");
    let mut text = definition(&name)?.to_string();
    append(&name, &mut vec![name.clone()], &mut text)?;
    Some(text)
}

fn deps(name: &str) -> Option<Vec<String>> {
    let i = NESTED_TYPES.binary_search_by(|(n, _)| n.cmp(&name)).ok()?;
    Some(NESTED_TYPES[i].1.iter().map(|s| s.to_string()).collect())
}

/// The RIHS01 type hash of message `pkg/Name` or `pkg/msg/Name` among [`all_definitions`]
/// (computed at build time, `build.rs`).
pub fn type_hash(name: &str) -> Option<&'static str> {
    let name = name.replace("/msg/", "/");
    let i = TYPE_HASHES
        .binary_search_by(|(n, _)| (*n).cmp(name.as_str()))
        .ok()?;
    Some(TYPE_HASHES[i].1)
}

impl Time {
    /// From seconds (s) of simulated time.
    pub fn from_seconds(t: f64) -> Self {
        let t = t.max(0.0);
        let mut sec = t.floor();
        let mut nanosec = ((t - sec) * 1e9).round();
        if nanosec >= 1e9 {
            sec += 1.0;
            nanosec -= 1e9;
        }
        Self {
            sec: sec.min(i32::MAX as f64) as i32,
            nanosec: nanosec as u32,
        }
    }

    /// As seconds (s).
    pub fn seconds(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

/// CDR encapsulation header of little-endian plain CDR (`CDR_LE`).
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// `m` as CDR little endian with its encapsulation header.
pub fn cdr<M: RosMessage>(m: &M) -> Vec<u8> {
    let mut out = CDR_LE_HEADER.to_vec();
    // Writing to a Vec fails only if a type cannot be serialised, which ours all can.
    if let Err(e) = cdr_encoding::to_writer::<M, byteorder::LittleEndian, _>(&mut out, m) {
        unreachable!("CDR serialisation of {} failed: {e}", M::NAME);
    }
    out
}

/// Decodes CDR with its encapsulation header (either byte order).
pub fn from_cdr<M: RosMessage>(data: &[u8]) -> Result<M, String> {
    if data.len() < 4 {
        return Err(format!("{} bytes: shorter than the CDR header", data.len()));
    }
    let body = &data[4..];
    let r = match data[1] {
        0x01 | 0x03 => cdr_encoding::from_bytes::<M, byteorder::LittleEndian>(body),
        0x00 | 0x02 => cdr_encoding::from_bytes::<M, byteorder::BigEndian>(body),
        k => return Err(format!("encapsulation kind {k:#04x}: not plain CDR")),
    };
    r.map(|(m, _)| m)
        .map_err(|e| format!("{}: {e}", M::FULL_NAME))
}
