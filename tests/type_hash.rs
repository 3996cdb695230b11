//! The type hashes and type descriptions of `blade_dynamics::type_hash` against the ones rosidl
//! generated, for every message type the node knows and every service it serves
//! (`msg::SERVICE_TYPES`, their hashes built in at build time): the JSON
//! that rosidl_generator_type_description writes to `<prefix>/share/<pkg>/<msg|srv>/<Name>.json`,
//! found through `AMENT_PREFIX_PATH` (the venv for the standard packages, the colcon workspace
//! for `blade_dynamics` and `simulation_interfaces`):
//!
//! ```sh
//! launch_scripts/setup_ros.sh          # once
//! . launch_scripts/ros_env.sh && cargo test --release --test type_hash
//! ```

use blade_dynamics::msg::{self, ServiceHashes, ServiceType};
use blade_dynamics::type_hash::{self, service_type_description};
use serde_json::Value;
use std::path::PathBuf;

/// The install prefixes in `AMENT_PREFIX_PATH`; a missing variable fails the test, since
/// without it nothing would be compared.
fn prefixes() -> Vec<PathBuf> {
    let path = std::env::var("AMENT_PREFIX_PATH").unwrap_or_default();
    let prefixes: Vec<PathBuf> = path
        .split(':')
        .filter(|p| !p.is_empty())
        .map(PathBuf::from)
        .collect();
    assert!(
        !prefixes.is_empty(),
        "AMENT_PREFIX_PATH is not set, so rosidl's type hashes cannot be found: run \
         launch_scripts/setup_ros.sh once, then `. launch_scripts/ros_env.sh && cargo test \
         --release --test type_hash` (or launch_scripts/run_tests.sh)"
    );
    prefixes
}

/// rosidl's `<Name>.json` for `package/kind/name` (`kind` is `msg` or `srv`).
fn generated(package: &str, kind: &str, name: &str) -> Value {
    let relative = format!("share/{package}/{kind}/{name}.json");
    let prefixes = prefixes();
    let Some(path) = prefixes
        .iter()
        .map(|p| p.join(&relative))
        .find(|p| p.is_file())
    else {
        panic!(
            "no {relative} under AMENT_PREFIX_PATH {prefixes:?}: run launch_scripts/setup_ros.sh"
        );
    };
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The `hash_string` of `type_name` in a generated JSON's `type_hashes`.
fn generated_hash<'a>(json: &'a Value, type_name: &str) -> &'a str {
    json["type_hashes"]
        .as_array()
        .and_then(|hashes| hashes.iter().find(|h| h["type_name"] == type_name))
        .and_then(|h| h["hash_string"].as_str())
        .unwrap_or_else(|| panic!("no hash of {type_name} in its JSON"))
}

#[test]
fn every_message_hash_and_description_is_rosidls() {
    let names: Vec<&str> = msg::all_definitions().map(|(name, _)| *name).collect();
    let mut wrong = Vec::new();
    for name in &names {
        let (package, short) = name.split_once('/').expect("pkg/Name");
        let json = generated(package, "msg", short);
        let type_name = format!("{package}/msg/{short}");
        let hash = type_hash::message_type_hash(name).unwrap_or_else(|e| panic!("{e}"));
        let expected = generated_hash(&json, &type_name);
        if hash != expected {
            wrong.push(format!("{type_name}: {hash}, rosidl {expected}"));
        }
        // The hash build.rs wrote into the crate (what endpoints and bags announce).
        match msg::type_hash(name) {
            Some(built) if built == expected => {}
            built => wrong.push(format!(
                "{type_name}: built-in hash {built:?}, rosidl {expected}"
            )),
        }
        let description = type_hash::type_description(name).unwrap_or_else(|e| panic!("{e}"));
        if serde_json::to_value(&description).ok().as_ref() != Some(&json["type_description_msg"]) {
            wrong.push(format!("{type_name}: description differs from rosidl's"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    assert_eq!(
        msg::TYPE_HASHES.len(),
        names.len(),
        "one built-in hash a definition"
    );
    eprintln!(
        "{} message types: hashes and descriptions as rosidl's",
        names.len()
    );
}

/// What differs between our hashes and description of service `s` and rosidl's.
fn service_differences(s: &ServiceType) -> Vec<String> {
    let json = generated(s.package, "srv", s.name);
    let name = format!("{}/srv/{}", s.package, s.name);
    let ServiceHashes {
        service,
        request,
        response,
        event,
    } = s.hashes;
    let mut wrong = Vec::new();
    for (type_name, hash) in [
        (name.clone(), service),
        (format!("{name}_Request"), request),
        (format!("{name}_Response"), response),
        (format!("{name}_Event"), event),
    ] {
        let expected = generated_hash(&json, &type_name);
        if hash != expected {
            wrong.push(format!("{type_name}: {hash}, rosidl {expected}"));
        }
    }
    let description =
        service_type_description(s.package, s.name, s.definition).unwrap_or_else(|e| panic!("{e}"));
    if serde_json::to_value(&description).ok().as_ref() != Some(&json["type_description_msg"]) {
        wrong.push(format!("{name}: description differs from rosidl's"));
    }
    wrong
}

#[test]
fn every_service_hash_and_description_is_rosidls() {
    let checks = msg::SERVICE_TYPES;
    assert_eq!(
        checks.len(),
        msg::SERVICES.len(),
        "one service type a definition"
    );
    assert!(
        checks
            .iter()
            .any(|s| s.package == "type_description_interfaces" && s.name == "GetTypeDescription"),
        "GetTypeDescription among the services"
    );
    let wrong: Vec<String> = checks.iter().flat_map(service_differences).collect();
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    eprintln!(
        "{} service types: hashes of service, request, response and event, and descriptions, as rosidl's",
        checks.len()
    );
}
