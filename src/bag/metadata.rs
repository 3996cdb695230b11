//! `metadata.yaml` of a rosbag2 directory (format version 9, as ROS 2 Jazzy writes it).

use yaml_rust2::{Yaml, YamlLoader};

/// The `metadata.yaml` format version written.
pub const METADATA_VERSION: i64 = 9;

/// One topic of a bag.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicInfo {
    /// Name.
    pub name: String,
    /// `pkg/msg/Name`.
    pub type_name: String,
    /// `cdr`.
    pub serialization_format: String,
    /// Offered QoS profiles: a YAML list (version 9) as text; read back only when the file
    /// holds them as a string (versions up to 8).
    pub qos: String,
    /// `type_description_hash`: the type's RIHS01 hash, empty if unknown (and in bags of
    /// versions before 8).
    pub type_hash: String,
    /// Messages.
    pub message_count: u64,
}

/// One storage file of a bag.
#[derive(Debug, Clone, PartialEq)]
pub struct FileInfo {
    /// Path relative to the bag directory.
    pub path: String,
    /// First log time (ns since the epoch).
    pub starting_time_ns: u64,
    /// Last minus first log time (ns).
    pub duration_ns: u64,
    /// Messages.
    pub message_count: u64,
}

/// What `metadata.yaml` says.
#[derive(Debug, Clone, PartialEq)]
pub struct BagMetadata {
    /// `mcap` or `sqlite3`.
    pub storage_identifier: String,
    /// First log time (ns since the epoch).
    pub starting_time_ns: u64,
    /// Last minus first log time (ns).
    pub duration_ns: u64,
    /// Messages.
    pub message_count: u64,
    /// Topics.
    pub topics: Vec<TopicInfo>,
    /// Storage files.
    pub files: Vec<FileInfo>,
}

use crate::config::yaml::quote as quoted;

impl BagMetadata {
    /// As rosbag2 writes it.
    pub fn to_yaml(&self) -> String {
        let mut s = String::from("rosbag2_bagfile_information:\n");
        s += &format!("  version: {METADATA_VERSION}\n");
        s += &format!("  storage_identifier: {}\n", self.storage_identifier);
        s += &format!("  duration:\n    nanoseconds: {}\n", self.duration_ns);
        s += &format!(
            "  starting_time:\n    nanoseconds_since_epoch: {}\n",
            self.starting_time_ns
        );
        s += &format!("  message_count: {}\n", self.message_count);
        s += "  topics_with_message_count:\n";
        for t in &self.topics {
            s += &format!(
                "    - topic_metadata:\n        name: {}\n        type: {}\n        serialization_format: {}\n        offered_qos_profiles:\n{}\n        type_description_hash: {}\n      message_count: {}\n",
                quoted(&t.name),
                t.type_name,
                t.serialization_format,
                t.qos
                    .lines()
                    .map(|l| format!("          {l}"))
                    .collect::<Vec<_>>()
                    .join("\n"),
                quoted(&t.type_hash),
                t.message_count
            );
        }
        s += "  compression_format: \"\"\n  compression_mode: \"\"\n";
        s += "  relative_file_paths:\n";
        for f in &self.files {
            s += &format!("    - {}\n", quoted(&f.path));
        }
        s += "  files:\n";
        for f in &self.files {
            s += &format!(
                "    - path: {}\n      starting_time:\n        nanoseconds_since_epoch: {}\n      duration:\n        nanoseconds: {}\n      message_count: {}\n",
                quoted(&f.path),
                f.starting_time_ns,
                f.duration_ns,
                f.message_count
            );
        }
        s += "  custom_data: ~\n";
        s += &format!(
            "  ros_distro: {}\n",
            quoted(&std::env::var("ROS_DISTRO").unwrap_or_default())
        );
        s
    }

    /// Reads a `metadata.yaml` (versions 1 to 9; fields a version lacks are left empty).
    pub fn parse(text: &str) -> Result<Self, String> {
        let docs = YamlLoader::load_from_str(text).map_err(|e| format!("not YAML: {e}"))?;
        let root = docs
            .first()
            .map(|d| &d["rosbag2_bagfile_information"])
            .filter(|d| !d.is_badvalue())
            .ok_or("no `rosbag2_bagfile_information`: not a rosbag2 metadata file")?;
        let int = |y: &Yaml| y.as_i64().map(|v| v.max(0) as u64).unwrap_or(0);
        let string = |y: &Yaml| y.as_str().unwrap_or("").to_string();
        let version = root["version"].as_i64().ok_or("no `version`")?;
        if version > METADATA_VERSION {
            return Err(format!(
                "metadata version {version}: this reader knows versions 1 to {METADATA_VERSION}"
            ));
        }
        let topics = root["topics_with_message_count"]
            .as_vec()
            .map(|v| {
                v.iter()
                    .map(|t| {
                        let m = &t["topic_metadata"];
                        TopicInfo {
                            name: string(&m["name"]),
                            type_name: string(&m["type"]),
                            serialization_format: string(&m["serialization_format"]),
                            qos: string(&m["offered_qos_profiles"]),
                            type_hash: string(&m["type_description_hash"]),
                            message_count: int(&t["message_count"]),
                        }
                    })
                    .collect()
            })
            .unwrap_or_default();
        let mut files: Vec<FileInfo> = root["files"]
            .as_vec()
            .map(|v| {
                v.iter()
                    .map(|f| FileInfo {
                        path: string(&f["path"]),
                        starting_time_ns: int(&f["starting_time"]["nanoseconds_since_epoch"]),
                        duration_ns: int(&f["duration"]["nanoseconds"]),
                        message_count: int(&f["message_count"]),
                    })
                    .collect()
            })
            .unwrap_or_default();
        if files.is_empty() {
            // Older versions list only relative_file_paths.
            files = root["relative_file_paths"]
                .as_vec()
                .map(|v| {
                    v.iter()
                        .map(|p| FileInfo {
                            path: string(p),
                            starting_time_ns: 0,
                            duration_ns: 0,
                            message_count: 0,
                        })
                        .collect()
                })
                .unwrap_or_default();
        }
        // A path may be written relative to the bag's parent (`bag/bag_0.mcap`) in old versions.
        for f in &mut files {
            if let Some(name) = std::path::Path::new(&f.path).file_name() {
                f.path = name.to_string_lossy().into_owned();
            }
        }
        Ok(Self {
            storage_identifier: string(&root["storage_identifier"]),
            starting_time_ns: int(&root["starting_time"]["nanoseconds_since_epoch"]),
            duration_ns: int(&root["duration"]["nanoseconds"]),
            message_count: int(&root["message_count"]),
            topics,
            files,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metadata_round_trips() {
        let m = BagMetadata {
            storage_identifier: "mcap".into(),
            starting_time_ns: 1_700_000_000_000_000_000,
            duration_ns: 5_000_000_000,
            message_count: 3,
            topics: vec![TopicInfo {
                name: "/disc/blade_00/state".into(),
                type_name: "blade_dynamics/msg/BladeState".into(),
                serialization_format: "cdr".into(),
                qos: crate::bag::qos_profile(10, false),
                type_hash:
                    "RIHS01_a5d4c3b2a1f0e9d8c7b6a5f4e3d2c1b0a9f8e7d6c5b4a3f2e1d0c9b8a7f6e5d4".into(),
                message_count: 3,
            }],
            files: vec![FileInfo {
                path: "b_0.mcap".into(),
                starting_time_ns: 1_700_000_000_000_000_000,
                duration_ns: 5_000_000_000,
                message_count: 3,
            }],
        };
        let back = BagMetadata::parse(&m.to_yaml()).unwrap();
        let docs = YamlLoader::load_from_str(&m.to_yaml()).unwrap();
        let qos = &docs[0]["rosbag2_bagfile_information"]["topics_with_message_count"][0]["topic_metadata"]
            ["offered_qos_profiles"][0];
        assert_eq!(qos["durability"].as_str(), Some("volatile"));
        assert_eq!(qos["depth"].as_i64(), Some(10));
        let mut expected = m.clone();
        expected.topics[0].qos = String::new();
        assert_eq!(back, expected);
        let e = BagMetadata::parse("rosbag2_bagfile_information:\n  version: 10\n").unwrap_err();
        assert!(e.contains("version 10"), "{e}");
        assert!(BagMetadata::parse("a: 1").unwrap_err().contains("rosbag2"));
    }
}
