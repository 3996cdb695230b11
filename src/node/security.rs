//! DDS Security (SROS2), set up from the environment as rcl sets it up:
//!
//! - `ROS_SECURITY_ENABLE=true` turns it on (any other value, or none: off);
//! - `ROS_SECURITY_KEYSTORE` is the keystore (`launch_scripts/keystore.sh` lays one out as
//!   `ros2 security create_keystore` does);
//! - the enclave is `ROS_SECURITY_ENCLAVE_OVERRIDE`, else `--ros-args --enclave NAME`, else `/`;
//!   its files are in `KEYSTORE/enclaves/NAME`: `identity_ca.cert.pem`, `cert.pem`, `key.pem`,
//!   `permissions_ca.cert.pem`, `governance.p7s`, `permissions.p7s`;
//! - `ROS_SECURITY_STRATEGY=Enforce` refuses to start without them; otherwise (Permissive)
//!   the node starts unsecured and says why;
//! - a certificate revocation list (`crl.pem`) is not used: rustdds does not read one, and the
//!   node says so when the enclave has one.
//!
//! The participant is then built with rustdds's builtin security plugins: peers must
//! authenticate with a certificate of the same identity CA, their permissions (signed by the
//! same permissions CA) decide what they may publish and subscribe, and the governance decides
//! what is encrypted.

use std::path::{Path, PathBuf};
use thiserror::Error;

/// The files of an enclave, as rcl (rmw_dds_common) names them.
pub const ENCLAVE_FILES: [&str; 6] = [
    "identity_ca.cert.pem",
    "cert.pem",
    "key.pem",
    "permissions_ca.cert.pem",
    "governance.p7s",
    "permissions.p7s",
];

/// Longest enclave name accepted.
pub const MAX_ENCLAVE: usize = 255;
/// Longest keystore path accepted.
pub const MAX_KEYSTORE: usize = 4096;

/// A DDS Security setup that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SecurityError {
    /// The enclave name is not a ROS name.
    #[error(
        "enclave {0}: not an enclave name; allowed: an absolute ROS name such as /blade_dynamics (components of letters, digits and underscores, at most {MAX_ENCLAVE} characters)"
    )]
    Enclave(String),
    /// `ROS_SECURITY_KEYSTORE` too long, or (under Enforce) unset or empty.
    #[error(
        "ROS_SECURITY_ENABLE is true but ROS_SECURITY_KEYSTORE {0}; set it to the keystore directory (launch_scripts/keystore.sh create_keystore DIR)"
    )]
    Keystore(String),
    /// Enforce, and the enclave's files are not all there.
    #[error(
        "ROS_SECURITY_STRATEGY is Enforce and {0}; create the enclave (launch_scripts/keystore.sh create_enclave KEYSTORE ENCLAVE) or choose another with --ros-args --enclave"
    )]
    Missing(String),
}

/// What the environment decides.
#[derive(Debug, Clone, PartialEq)]
pub enum Decision {
    /// Security off (`ROS_SECURITY_ENABLE` is not `true`).
    Off,
    /// Permissive, and the enclave's files are not all there: unsecured, for this reason.
    Unsecured(String),
    /// On, with the enclave in this directory.
    Secure(Enclave),
}

/// An enclave whose files are all present.
#[derive(Debug, Clone, PartialEq)]
pub struct Enclave {
    /// The enclave has a `crl.pem`, which is not used.
    pub has_crl: bool,
    /// Its name, e.g. `/blade_dynamics/blade_node`.
    pub name: String,
    /// `KEYSTORE/enclaves/NAME`.
    pub dir: PathBuf,
    /// `ROS_SECURITY_STRATEGY=Enforce`.
    pub enforce: bool,
}

/// An enclave name rcl accepts: `/`, or `/` followed by components of letters, digits and
/// underscores (no `..`: it cannot leave the keystore).
fn valid_enclave(name: &str) -> bool {
    name.len() <= MAX_ENCLAVE
        && name.starts_with('/')
        && (name == "/"
            || name[1..].split('/').all(|c| {
                c.chars().next().is_some_and(|f| !f.is_ascii_digit())
                    && c.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
            }))
}

/// Decides from the environment (`env` looks a variable up) and the `--enclave` argument.
pub fn decide(
    env: impl Fn(&str) -> Option<String>,
    enclave_arg: Option<&str>,
) -> Result<Decision, SecurityError> {
    // rcl checks the enclave name whether security is on or not.
    if let Some(arg) = enclave_arg.filter(|a| !valid_enclave(a)) {
        return Err(SecurityError::Enclave(crate::config::shown(arg)));
    }
    if env("ROS_SECURITY_ENABLE").as_deref() != Some("true") {
        return Ok(Decision::Off);
    }
    let enforce = env("ROS_SECURITY_STRATEGY").as_deref() == Some("Enforce");
    let name = env("ROS_SECURITY_ENCLAVE_OVERRIDE")
        .filter(|s| !s.is_empty())
        .or(enclave_arg.map(str::to_string))
        .unwrap_or_else(|| "/".into());
    if !valid_enclave(&name) {
        return Err(SecurityError::Enclave(crate::config::shown(&name)));
    }
    let keystore = match env("ROS_SECURITY_KEYSTORE") {
        Some(k) if k.len() > MAX_KEYSTORE => {
            return Err(SecurityError::Keystore(format!(
                "is longer than {MAX_KEYSTORE} bytes"
            )));
        }
        Some(k) if !k.is_empty() => PathBuf::from(k),
        // As rcl: no keystore, no secure root; refused under Enforce, unsecured otherwise.
        unset => {
            let what = if unset.is_none() {
                "is not set"
            } else {
                "is empty"
            };
            if enforce {
                return Err(SecurityError::Keystore(what.into()));
            }
            return Ok(Decision::Unsecured(format!("ROS_SECURITY_KEYSTORE {what}")));
        }
    };
    let dir = keystore.join("enclaves").join(name.trim_start_matches('/'));
    let missing: Vec<&str> = ENCLAVE_FILES
        .iter()
        .copied()
        .filter(|f| !dir.join(f).is_file())
        .collect();
    if missing.is_empty() {
        return Ok(Decision::Secure(Enclave {
            has_crl: dir.join("crl.pem").exists(),
            name,
            dir,
            enforce,
        }));
    }
    let why = if dir.is_dir() {
        format!(
            "enclave {name} in {} lacks {}",
            dir.display(),
            missing.join(", ")
        )
    } else {
        format!(
            "there is no enclave {name} in keystore {} (no directory {})",
            keystore.display(),
            dir.display()
        )
    };
    if enforce {
        Err(SecurityError::Missing(why))
    } else {
        Ok(Decision::Unsecured(why))
    }
}

/// A ros2-client context on `domain` whose participant has rustdds's builtin security
/// plugins, with the enclave in `dir` (rcl's file names, unencrypted key); the error is
/// rustdds's reason.
pub fn secured_context(
    domain: u16,
    dir: &Path,
    type_hashes: ros2_client::TypeHashes,
) -> Result<ros2_client::Context, String> {
    let files =
        rustdds::DomainParticipantSecurityConfigFiles::with_ros_default_names(dir, String::new());
    let dp = rustdds::DomainParticipantBuilder::new(domain)
        .builtin_security(files)
        .build()
        .map_err(|e| e.to_string())?;
    ros2_client::Context::from_domain_participant_with_type_hashes(dp, Some(type_hashes))
        .map_err(|e| format!("{e:?}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn with(vars: &[(&str, &str)], arg: Option<&str>) -> Result<Decision, SecurityError> {
        let map: HashMap<String, String> = vars
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        decide(|k| map.get(k).cloned(), arg)
    }

    fn enclave(root: &Path, name: &str, files: &[&str]) {
        let dir = root.join("enclaves").join(name.trim_start_matches('/'));
        std::fs::create_dir_all(&dir).unwrap();
        for f in files {
            std::fs::write(dir.join(f), "x").unwrap();
        }
    }

    #[test]
    fn only_true_turns_security_on() {
        assert_eq!(with(&[], None), Ok(Decision::Off));
        for v in ["1", "TRUE", "yes", ""] {
            assert_eq!(with(&[("ROS_SECURITY_ENABLE", v)], None), Ok(Decision::Off));
        }
    }

    #[test]
    fn the_override_beats_the_argument_and_the_files_must_all_be_there() {
        let ks = tempfile::tempdir().unwrap();
        let k = ks.path().to_str().unwrap();
        enclave(ks.path(), "/lab/blade", &ENCLAVE_FILES);
        enclave(ks.path(), "/half", &ENCLAVE_FILES[..3]);
        let on = [
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_KEYSTORE", k),
        ];
        let Ok(Decision::Secure(e)) = with(&on, Some("/lab/blade")) else {
            panic!("not secure");
        };
        assert_eq!(e.dir, ks.path().join("enclaves/lab/blade"));
        assert!(!e.enforce);
        let over = [
            on[0],
            on[1],
            ("ROS_SECURITY_ENCLAVE_OVERRIDE", "/lab/blade"),
        ];
        assert!(matches!(
            with(&over, Some("/elsewhere")),
            Ok(Decision::Secure(_))
        ));
        // Permissive: unsecured, saying what is missing; Enforce: refused.
        let Ok(Decision::Unsecured(why)) = with(&on, Some("/half")) else {
            panic!("not unsecured");
        };
        assert!(
            why.contains("lacks permissions_ca.cert.pem, governance.p7s"),
            "{why}"
        );
        let enforce = [on[0], on[1], ("ROS_SECURITY_STRATEGY", "Enforce")];
        let e = with(&enforce, Some("/nowhere")).unwrap_err();
        assert!(
            e.to_string().contains("no enclave /nowhere in keystore"),
            "{e}"
        );
        assert!(matches!(
            with(&enforce, Some("/lab/blade")),
            Ok(Decision::Secure(Enclave { enforce: true, .. }))
        ));
    }

    #[test]
    fn bad_enclaves_and_keystores_are_refused_with_a_reason() {
        let on = [
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_KEYSTORE", "/k"),
        ];
        for bad in [
            "lab",
            "/../etc",
            "/lab/../..",
            "/a b",
            "/9lives",
            "/lab/",
            "//x",
        ] {
            let e = with(&on, Some(bad)).unwrap_err();
            assert!(matches!(e, SecurityError::Enclave(_)), "{bad}: {e}");
            assert!(e.to_string().contains("allowed:"), "{e}");
        }
        let long = format!("/{}", "a".repeat(MAX_ENCLAVE));
        assert!(matches!(
            with(&on, Some(&long)),
            Err(SecurityError::Enclave(_))
        ));
        // rcl checks --enclave with security off too.
        assert!(matches!(
            with(&[], Some("/../etc")),
            Err(SecurityError::Enclave(_))
        ));
        // No keystore: refused under Enforce, unsecured (saying why) under Permissive.
        let enforce = ("ROS_SECURITY_STRATEGY", "Enforce");
        let e = with(&[on[0], enforce], None).unwrap_err();
        assert!(
            e.to_string().contains("ROS_SECURITY_KEYSTORE is not set"),
            "{e}"
        );
        let e = with(&[on[0], enforce, ("ROS_SECURITY_KEYSTORE", "")], None).unwrap_err();
        assert!(e.to_string().contains("is empty"), "{e}");
        assert_eq!(
            with(&[on[0]], None),
            Ok(Decision::Unsecured(
                "ROS_SECURITY_KEYSTORE is not set".into()
            ))
        );
    }
}
