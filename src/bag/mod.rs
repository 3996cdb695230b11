//! rosbag2 directories in MCAP storage: a writer ([`BagWriter`]; the run's outputs as the
//! node's topics, [`OutputWriter`], for the node's recorder; a session recorded as the node
//! would, [`Recording`], for `blade_sim run --bag`) and a reader (`blade_sim analyze BAG_DIR`).
//!
//! A bag is a directory holding `metadata.yaml` and `<dir name>_0.mcap`, as `ros2 bag record
//! -s mcap` leaves it: MCAP profile `ros2`, one `ros2msg` schema per type with the `.msg`
//! definitions of the type and its dependencies, `cdr` channels whose messages carry the CDR
//! encapsulation header, and the offered QoS profiles as channel metadata. The writer finishes
//! a chunk and rewrites `metadata.yaml` at every [`BagWriter::flush`], and completes a chunk
//! every [`CHUNK_SIZE`] bytes, so that after a crash everything up to the last complete chunk
//! is readable; [`BagWriter::finish`] writes the summary.
//!
//! The reader does not depend on this writer: it reads any rosbag2 MCAP bag (several files,
//! compressed chunks, channels in any order, a missing summary or a truncated last chunk, as
//! a killed recorder leaves it), and a bare `.mcap` file.

pub mod disc;
mod metadata;
pub mod record;
pub mod run;

pub use metadata::{BagMetadata, FileInfo, TopicInfo};
pub use record::{OutputWriter, Recorded, Recording, node_topics, root_namespace};

use crate::session::SinkError;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// What went wrong with a bag.
#[derive(Debug, Error)]
pub enum BagError {
    /// The bag directory exists already.
    #[error(
        "bag directory {0} exists already: choose a new one (rosbag2 does not overwrite bags either)"
    )]
    Exists(PathBuf),
    /// A file could not be created, written or read.
    #[error("{path}: {source}")]
    Io {
        /// Which file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The MCAP layer refused.
    #[error("{path}: MCAP: {message}")]
    Mcap {
        /// Which file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// The recording's messages reached its size limit (`record.max_size`, or what
    /// `record.max_total_size` left for it).
    #[error("the recording reached its size limit of {} bytes ({})", limit.bytes, limit.parameter)]
    SizeLimit {
        /// The limit and where it comes from.
        limit: ByteLimit,
    },
    /// Not a bag this reader understands.
    #[error("{path}: {message}")]
    Format {
        /// Which file or directory.
        path: PathBuf,
        /// What is wrong and what is expected.
        message: String,
    },
}

impl From<BagError> for SinkError {
    /// A bag's write as a sink's: the file and the reason for a file that failed.
    fn from(e: BagError) -> Self {
        match e {
            BagError::Io { path, source } => SinkError::file(path, source),
            BagError::Mcap { path, message } => SinkError::file(path, format!("MCAP: {message}")),
            BagError::Format { path, message } => SinkError::file(path, message),
            e @ (BagError::Exists(_) | BagError::SizeLimit { .. }) => {
                SinkError::Refused(e.to_string())
            }
        }
    }
}

/// A bag's size limit: the bytes its message records may take, and the parameter that set it,
/// as the error that reaches it names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ByteLimit {
    /// Bytes of message records (headers and data).
    pub bytes: u64,
    /// Where it comes from (`record.max_size`, ...).
    pub parameter: &'static str,
}

impl ByteLimit {
    /// `record.max_size` of a recording, if it sets one (0: none).
    pub fn max_size(max_size: i64) -> Option<Self> {
        u64::try_from(max_size)
            .ok()
            .filter(|n| *n > 0)
            .map(|bytes| Self {
                bytes,
                parameter: "record.max_size",
            })
    }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> BagError + '_ {
    move |source| BagError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn mcap_err(path: &Path) -> impl FnOnce(mcap::McapError) -> BagError + '_ {
    move |e| {
        // The cause (e.g. "No space left on device") is in the source chain.
        let mut message = e.to_string();
        let mut source = std::error::Error::source(&e);
        while let Some(s) = source {
            message.push_str(&format!(": {s}"));
            source = s.source();
        }
        BagError::Mcap {
            path: path.to_path_buf(),
            message,
        }
    }
}

/// A topic to record.
#[derive(Debug, Clone, PartialEq)]
pub struct Topic {
    /// Absolute ROS name, e.g. `/state`.
    pub name: String,
    /// `pkg/msg/Name`.
    pub type_name: String,
    /// The `ros2msg` schema: the concatenated `.msg` definitions.
    pub definition: String,
    /// Offered QoS, as rosbag2 writes it (a YAML list of profiles).
    pub qos: String,
    /// The type's RIHS01 hash (`RIHS01_<64 hex>`, [`crate::type_hash`]), or empty if unknown:
    /// `type_description_hash` in `metadata.yaml` and the channel's `topic_type_hash`, as
    /// rosbag2 (Jazzy and later) writes them.
    pub type_hash: String,
}

/// The offered QoS profiles rosbag2 stores for a reliable, keep-last publisher
/// (`transient_local` for latched topics): a YAML list in the form of `metadata.yaml` version 9
/// (string enumerations; infinite durations as rosbag2 writes them).
pub fn qos_profile(depth: usize, transient_local: bool) -> String {
    let inf = "{sec: 9223372036, nsec: 854775807}";
    format!(
        "- history: keep_last\n  depth: {depth}\n  reliability: reliable\n  durability: {}\n  deadline: {inf}\n  lifespan: {inf}\n  liveliness: automatic\n  liveliness_lease_duration: {inf}\n  avoid_ros_namespace_conventions: false",
        if transient_local {
            "transient_local"
        } else {
            "volatile"
        }
    )
}

/// Checks that bag directory `dir` (inside `root`, as `root.join(relative)` gives it) stays
/// inside `root`: no part of it below `root` that exists already may be a symbolic link or
/// anything but a directory. (The name itself is checked by the `record.path` rule: relative,
/// no `..`.)
pub fn confined(root: &Path, dir: &Path) -> Result<(), BagError> {
    let relative = dir.strip_prefix(root).map_err(|_| BagError::Format {
        path: dir.to_path_buf(),
        message: format!("is not inside the recording directory {}", root.display()),
    })?;
    let mut at = root.to_path_buf();
    let mut parts = relative.components().peekable();
    while let Some(part) = parts.next() {
        if !matches!(part, std::path::Component::Normal(_)) {
            return Err(BagError::Format {
                path: dir.to_path_buf(),
                message: "only plain names may follow the recording directory".into(),
            });
        }
        at.push(part);
        match std::fs::symlink_metadata(&at) {
            Ok(m) if m.file_type().is_symlink() => {
                return Err(BagError::Format {
                    path: at,
                    message: format!(
                        "is a symbolic link: recordings stay inside {}",
                        root.display()
                    ),
                });
            }
            Ok(m) if parts.peek().is_some() && !m.is_dir() => {
                return Err(BagError::Format {
                    path: at,
                    message: "is not a directory".into(),
                });
            }
            _ => {}
        }
    }
    Ok(())
}

/// Uncompressed size at which a chunk is completed (bytes).
pub const CHUNK_SIZE: u64 = 256 * 1024;

/// Writes one bag.
pub struct BagWriter {
    dir: PathBuf,
    file: PathBuf,
    mcap: Option<mcap::Writer<BufWriter<File>>>,
    topics: Vec<Topic>,
    channels: Vec<u16>,
    counts: Vec<u64>,
    sequence: u32,
    bounds: Option<(u64, u64)>,
    /// Bytes of the message records written (header and data).
    bytes: u64,
    /// Largest `bytes` allowed ([`BagWriter::with_size_limit`]).
    size_limit: Option<ByteLimit>,
}

/// Size of an MCAP message record besides its data: opcode, record length, channel id,
/// sequence, log time and publish time.
const MESSAGE_RECORD_OVERHEAD: u64 = 1 + 8 + 2 + 4 + 8 + 8;

impl BagWriter {
    /// Creates bag directory `dir` (which must not exist; its parent is created) for `topics`.
    pub fn create(dir: &Path, topics: Vec<Topic>) -> Result<Self, BagError> {
        if dir.exists() {
            return Err(BagError::Exists(dir.to_path_buf()));
        }
        if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(io(parent))?;
        }
        std::fs::create_dir(dir).map_err(io(dir))?;
        let stem = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "bag".into());
        let file = dir.join(format!("{stem}_0.mcap"));
        let out = File::create(&file).map_err(io(&file))?;
        let mut mcap = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("blade_dynamics ", env!("CARGO_PKG_VERSION")))
            .compression(None)
            // Smaller than the crate's 1 MiB, so that a crash loses less: a chunk is the unit
            // a reader recovers.
            .chunk_size(Some(CHUNK_SIZE))
            .create(BufWriter::with_capacity(1 << 16, out))
            .map_err(mcap_err(&file))?;
        let mut channels = Vec::with_capacity(topics.len());
        let mut schemas: BTreeMap<&str, u16> = BTreeMap::new();
        for t in &topics {
            let schema = match schemas.get(t.type_name.as_str()) {
                Some(id) => *id,
                None => {
                    let id = mcap
                        .add_schema(&t.type_name, "ros2msg", t.definition.as_bytes())
                        .map_err(mcap_err(&file))?;
                    schemas.insert(&t.type_name, id);
                    id
                }
            };
            let metadata = BTreeMap::from([
                ("offered_qos_profiles".to_string(), t.qos.clone()),
                ("topic_type_hash".to_string(), t.type_hash.clone()),
            ]);
            channels.push(
                mcap.add_channel(schema, &t.name, "cdr", &metadata)
                    .map_err(mcap_err(&file))?,
            );
        }
        let mut w = Self {
            dir: dir.to_path_buf(),
            file,
            mcap: Some(mcap),
            counts: vec![0; topics.len()],
            topics,
            channels,
            sequence: 0,
            bounds: None,
            bytes: 0,
            size_limit: None,
        };
        w.flush()?;
        Ok(w)
    }

    /// Refuses, with [`BagError::SizeLimit`], any message that would take the message records
    /// past `limit` bytes; the bag stays whole and can be finished.
    pub fn with_size_limit(mut self, limit: Option<ByteLimit>) -> Self {
        self.size_limit = limit;
        self
    }

    /// The bag directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Bytes of the message records written so far.
    pub fn message_bytes(&self) -> u64 {
        self.bytes
    }

    /// Messages written so far.
    pub fn message_count(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// Writes message `data` (CDR with its encapsulation header) on topic index `topic`.
    pub fn write(&mut self, topic: usize, log_time_ns: u64, data: &[u8]) -> Result<(), BagError> {
        let mcap = self.mcap.as_mut().ok_or_else(|| BagError::Format {
            path: self.file.clone(),
            message: "written after finish".into(),
        })?;
        let channel_id = *self.channels.get(topic).ok_or_else(|| BagError::Format {
            path: self.file.clone(),
            message: format!("no topic {topic}"),
        })?;
        let record = MESSAGE_RECORD_OVERHEAD + data.len() as u64;
        if let Some(limit) = self.size_limit
            && self.bytes + record > limit.bytes
        {
            return Err(BagError::SizeLimit { limit });
        }
        self.sequence = self.sequence.wrapping_add(1);
        mcap.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id,
                sequence: self.sequence,
                log_time: log_time_ns,
                publish_time: log_time_ns,
            },
            data,
        )
        .map_err(mcap_err(&self.file))?;
        self.counts[topic] += 1;
        self.bytes += record;
        self.bounds = Some(match self.bounds {
            None => (log_time_ns, log_time_ns),
            Some((a, b)) => (a.min(log_time_ns), b.max(log_time_ns)),
        });
        Ok(())
    }

    /// Completes the current chunk, writes it to disk and rewrites `metadata.yaml`: after a
    /// crash, everything written before this call is readable.
    pub fn flush(&mut self) -> Result<(), BagError> {
        if let Some(m) = self.mcap.as_mut() {
            m.flush().map_err(mcap_err(&self.file))?;
        }
        self.write_metadata()
    }

    /// Writes the summary and the final `metadata.yaml`.
    pub fn finish(mut self) -> Result<BagMetadata, BagError> {
        if let Some(mut m) = self.mcap.take() {
            m.finish().map_err(mcap_err(&self.file))?;
            let mut out = m.into_inner();
            out.flush().map_err(io(&self.file))?;
            out.get_ref().sync_all().map_err(io(&self.file))?;
        }
        self.write_metadata()?;
        Ok(self.metadata())
    }

    fn metadata(&self) -> BagMetadata {
        let (start, end) = self.bounds.unwrap_or((0, 0));
        let total = self.message_count();
        let path = self
            .file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        BagMetadata {
            storage_identifier: "mcap".into(),
            starting_time_ns: start,
            duration_ns: end - start,
            message_count: total,
            topics: self
                .topics
                .iter()
                .zip(&self.counts)
                .map(|(t, n)| TopicInfo {
                    name: t.name.clone(),
                    type_name: t.type_name.clone(),
                    serialization_format: "cdr".into(),
                    qos: t.qos.clone(),
                    type_hash: t.type_hash.clone(),
                    message_count: *n,
                })
                .collect(),
            files: vec![FileInfo {
                path,
                starting_time_ns: start,
                duration_ns: end - start,
                message_count: total,
            }],
        }
    }

    fn write_metadata(&self) -> Result<(), BagError> {
        let path = self.dir.join("metadata.yaml");
        let part = self.dir.join("metadata.yaml.part");
        if let Err(e) = std::fs::write(&part, self.metadata().to_yaml()) {
            // The last complete metadata.yaml stays; no half-written one is left beside it.
            let _ = std::fs::remove_file(&part);
            return Err(io(&part)(e));
        }
        std::fs::rename(&part, &path).map_err(io(&path))
    }
}

impl Drop for BagWriter {
    fn drop(&mut self) {
        // Dropped without finish (an error path): keep what can be kept.
        if self.mcap.is_some() {
            if let Some(mut m) = self.mcap.take() {
                let _ = m.finish();
            }
            let _ = self.write_metadata();
        }
    }
}

/// One message read from a bag.
#[derive(Debug, Clone, Copy)]
pub struct BagMessage<'a> {
    /// Topic name.
    pub topic: &'a str,
    /// Schema name, `pkg/msg/Name`.
    pub type_name: &'a str,
    /// Log time (ns).
    pub log_time: u64,
    /// The serialised message.
    pub data: &'a [u8],
}

/// What reading a bag found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadReport {
    /// Messages read.
    pub messages: u64,
    /// Files read.
    pub files: Vec<PathBuf>,
    /// Files whose end was missing or cut (a recorder that was killed): what they held up to
    /// the cut was read.
    pub truncated: Vec<(PathBuf, String)>,
}

/// A bag to read: a rosbag2 directory (with or without `metadata.yaml`) or one `.mcap` file.
#[derive(Debug, Clone)]
pub struct BagReader {
    path: PathBuf,
    files: Vec<PathBuf>,
    /// The bag's `metadata.yaml`, if it has one.
    pub metadata: Option<BagMetadata>,
}

impl BagReader {
    /// Opens `path`.
    pub fn open(path: &Path) -> Result<Self, BagError> {
        if path.is_file() {
            return Ok(Self {
                path: path.to_path_buf(),
                files: vec![path.to_path_buf()],
                metadata: None,
            });
        }
        if !path.is_dir() {
            return Err(BagError::Format {
                path: path.to_path_buf(),
                message: "no such bag: expected a rosbag2 directory or an .mcap file".into(),
            });
        }
        let meta_path = path.join("metadata.yaml");
        let metadata = if meta_path.is_file() {
            let text = std::fs::read_to_string(&meta_path).map_err(io(&meta_path))?;
            Some(
                BagMetadata::parse(&text).map_err(|message| BagError::Format {
                    path: meta_path.clone(),
                    message,
                })?,
            )
        } else {
            None
        };
        if let Some(m) = &metadata
            && m.storage_identifier != "mcap"
        {
            return Err(BagError::Format {
                path: meta_path,
                message: format!(
                    "storage `{}`: this reader reads MCAP bags; convert with `ros2 bag convert` to storage mcap",
                    m.storage_identifier
                ),
            });
        }
        let mut files: Vec<PathBuf> = match &metadata {
            Some(m) if !m.files.is_empty() => m.files.iter().map(|f| path.join(&f.path)).collect(),
            _ => Vec::new(),
        };
        files.retain(|f| f.is_file());
        if files.is_empty() {
            // No usable metadata (a recorder killed before writing it): every .mcap file.
            let mut found: Vec<PathBuf> = std::fs::read_dir(path)
                .map_err(io(path))?
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
                .collect();
            found.sort();
            files = found;
        }
        if files.is_empty() {
            return Err(BagError::Format {
                path: path.to_path_buf(),
                message: "no .mcap file in the bag".into(),
            });
        }
        Ok(Self {
            path: path.to_path_buf(),
            files,
            metadata,
        })
    }

    /// The bag's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Every message of every file, in file order, then in the order stored.
    pub fn read(&self, mut f: impl FnMut(BagMessage<'_>)) -> Result<ReadReport, BagError> {
        let mut report = ReadReport::default();
        for file in &self.files {
            let bytes = std::fs::read(file).map_err(io(file))?;
            if bytes.len() < 8 || &bytes[..8] != mcap::MAGIC {
                return Err(BagError::Format {
                    path: file.clone(),
                    message: "not an MCAP file (no MCAP magic at its start)".into(),
                });
            }
            let stream = mcap::MessageStream::new_with_options(
                &bytes,
                mcap::read::Options::IgnoreEndMagic.into(),
            )
            .map_err(mcap_err(file))?;
            for m in stream {
                match m {
                    Ok(m) => {
                        report.messages += 1;
                        f(BagMessage {
                            topic: &m.channel.topic,
                            type_name: m
                                .channel
                                .schema
                                .as_ref()
                                .map(|s| s.name.as_str())
                                .unwrap_or(""),
                            log_time: m.log_time,
                            data: &m.data,
                        });
                    }
                    Err(e) => {
                        report.truncated.push((file.clone(), e.to_string()));
                        break;
                    }
                }
            }
            report.files.push(file.clone());
        }
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn topic() -> Topic {
        Topic {
            name: "/x".into(),
            type_name: "std_msgs/msg/Float64".into(),
            definition: "float64 data\n".into(),
            qos: qos_profile(10, false),
            type_hash: crate::msg::type_hash("std_msgs/msg/Float64")
                .unwrap()
                .into(),
        }
    }

    fn float64(x: f64) -> Vec<u8> {
        let mut v = vec![0, 1, 0, 0];
        v.extend_from_slice(&x.to_le_bytes());
        v
    }

    /// A writer that dies without finishing (as under `kill -9`) leaves a bag whose
    /// metadata and messages up to the last flush are readable; a finished one holds all.
    #[test]
    fn a_crashed_writer_leaves_everything_up_to_its_last_flush() {
        let dir = tempfile::tempdir().unwrap();
        let bag = dir.path().join("crash");
        let mut w = BagWriter::create(&bag, vec![topic()]).unwrap();
        for i in 0..100 {
            w.write(0, 1_000 + i, &float64(i as f64)).unwrap();
        }
        w.flush().unwrap();
        for i in 100..150 {
            w.write(0, 1_000 + i, &float64(i as f64)).unwrap();
        }
        // No finish, no drop: the process is gone.
        std::mem::forget(w);
        let r = BagReader::open(&bag).unwrap();
        assert_eq!(r.metadata.as_ref().unwrap().message_count, 100);
        let mut seen = Vec::new();
        let report = r
            .read(|m| {
                assert_eq!(m.topic, "/x");
                assert_eq!(m.type_name, "std_msgs/msg/Float64");
                seen.push(f64::from_le_bytes(m.data[4..12].try_into().unwrap()));
            })
            .unwrap();
        assert_eq!(seen, (0..100).map(f64::from).collect::<Vec<_>>());
        assert_eq!(report.truncated.len(), 1, "{report:?}");

        let done = dir.path().join("done");
        let mut w = BagWriter::create(&done, vec![topic()]).unwrap();
        for i in 0..150 {
            w.write(0, 1_000 + i, &float64(i as f64)).unwrap();
        }
        let m = w.finish().unwrap();
        assert_eq!((m.message_count, m.duration_ns), (150, 149));
        let report = BagReader::open(&done).unwrap().read(|_| {}).unwrap();
        assert_eq!((report.messages, report.truncated.len()), (150, 0));
        // A bag directory is never overwritten.
        assert!(matches!(
            BagWriter::create(&done, vec![topic()]),
            Err(BagError::Exists(_))
        ));
    }
}
