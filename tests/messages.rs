//! Our messages and ROS 2 packaging against ROS 2's own definitions and tools, without a ROS
//! installation or a colcon run:
//! - every `msg/*.msg` parses with the ROS 2 IDL parser (`rosidl_adapter`, Debian
//!   `python3-rosidl`);
//! - each message struct of `src/node/msg.rs` has exactly the fields of its `.msg`, in order and
//!   with the same types, as serde sees them (serde-reflection): serde's field order and formats
//!   are what CDR puts on the wire; likewise the standard types the node sends, against their
//!   ROS 2 definitions written out below;
//! - the constants of the `.msg` files equal the Rust ones, the DDS type names follow
//!   `pkg::msg::dds_::Type_`;
//! - `package.xml`, `CMakeLists.txt` and the launch file agree with the messages, the crate and
//!   each other.

use blade_dynamics::config::PARAMETERS;
use blade_dynamics::model::{ContactKind, PhaseForm};
use blade_dynamics::node::msg::{
    BladeState, BladeStateBatch, Clock, DiscSpeedCommand, ExcitationCommand, Float64, Header,
    JointState, RosMessage, SimulationStats, WrenchStamped,
};
use serde::Deserialize;
use serde_json::Value as Json;
use serde_reflection::{ContainerFormat, Format, Registry, Tracer, TracerConfig};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const PACKAGE: &str = "blade_dynamics";
/// Debian's `python3-rosidl` installs for the system interpreter only; the `python3` first on
/// PATH may be another one (pyenv) without it.
const PYTHON: &str = "/usr/bin/python3";
const LAUNCH_FILE: &str = "launch_scripts/blade.launch.py";

/// The ROS 2 definitions of the standard types the node sends or uses (ROS 2 Humble and later;
/// comments and constants left out), as `(package, name, .msg text)`.
const STANDARD_MSGS: &[(&str, &str, &str)] = &[
    ("builtin_interfaces", "Time", "int32 sec\nuint32 nanosec\n"),
    (
        "std_msgs",
        "Header",
        "builtin_interfaces/Time stamp\nstring frame_id\n",
    ),
    ("std_msgs", "Float64", "float64 data\n"),
    ("rosgraph_msgs", "Clock", "builtin_interfaces/Time clock\n"),
    (
        "sensor_msgs",
        "JointState",
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
    ),
    (
        "geometry_msgs",
        "Vector3",
        "float64 x\nfloat64 y\nfloat64 z\n",
    ),
    ("geometry_msgs", "Wrench", "Vector3 force\nVector3 torque\n"),
    (
        "geometry_msgs",
        "WrenchStamped",
        "std_msgs/Header header\nWrench wrench\n",
    ),
];

/// Reads `PACKAGE PATH` pairs with rosidl_adapter; prints one JSON list, one entry per file.
const PARSE_MSGS: &str = r#"
import json, sys
try:
    from rosidl_adapter.parser import parse_message_file
except ImportError as e:
    print(f'{sys.executable}: {e}', file=sys.stderr)
    sys.exit(3)
out = []
args = sys.argv[1:]
for pkg, path in zip(args[::2], args[1::2]):
    try:
        spec = parse_message_file(pkg, path)
    except Exception as e:
        out.append({'path': path, 'error': f'{type(e).__name__}: {e}'})
        continue
    out.append({
        'path': path,
        'package': spec.base_type.pkg_name,
        'name': spec.msg_name,
        'fields': [[str(f.type), f.name] for f in spec.fields],
        'constants': [[c.type, c.name, c.value] for c in spec.constants],
    })
print(json.dumps(out))
"#;

/// package.xml as a JSON tree (a parse error is a traceback and exit status 1).
const PARSE_XML: &str = r#"
import json, sys, xml.etree.ElementTree as ET
def tree(e):
    return {'tag': e.tag, 'attrib': e.attrib, 'text': (e.text or '').strip(),
            'children': [tree(c) for c in e]}
print(json.dumps(tree(ET.parse(sys.argv[1]).getroot())))
"#;

/// What a Python launch file declares: its functions, launch arguments, the names it reads
/// with LaunchConfiguration, its Node actions and the packages whose share directory it uses.
const INSPECT_LAUNCH: &str = r#"
import ast, json, sys
tree = ast.parse(open(sys.argv[1], encoding='utf-8').read(), sys.argv[1])
consts = {t.id: n.value.value for n in tree.body if isinstance(n, ast.Assign)
          and isinstance(n.value, ast.Constant) for t in n.targets if isinstance(t, ast.Name)}
def value(v):
    if isinstance(v, ast.Constant):
        return v.value
    if isinstance(v, ast.Name) and v.id in consts:
        return consts[v.id]
    return None
def called(n):
    f = n.func
    return f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else ''
out = {'functions': [n.name for n in tree.body if isinstance(n, ast.FunctionDef)],
       'arguments': [], 'configurations': [], 'nodes': [], 'shares': [],
       'strings': [n.value for n in ast.walk(tree)
                   if isinstance(n, ast.Constant) and isinstance(n.value, str)]}
for n in ast.walk(tree):
    if not isinstance(n, ast.Call):
        continue
    first = value(n.args[0]) if n.args else None
    if called(n) == 'DeclareLaunchArgument':
        out['arguments'].append(first)
    elif called(n) == 'LaunchConfiguration':
        out['configurations'].append(first)
    elif called(n) == 'get_package_share_directory':
        out['shares'].append(first)
    elif called(n) == 'Node':
        kw = {k.arg: k.value for k in n.keywords}
        params = kw.get('parameters')
        names = [value(k) for d in (params.elts if isinstance(params, ast.List) else [])
                 if isinstance(d, ast.Dict) for k in d.keys]
        out['nodes'].append({'package': value(kw['package']) if 'package' in kw else None,
                             'executable': value(kw['executable']) if 'executable' in kw else None,
                             'parameter_names': names})
print(json.dumps(out))
"#;

fn root() -> &'static Path {
    Path::new(ROOT)
}

/// Runs a Python script with the system interpreter (not the PATH one); `prefix` is where
/// Python may write byte code, so that nothing lands in the source tree.
fn python(script: &str, args: &[&str], prefix: &Path) -> Output {
    Command::new(PYTHON)
        .arg("-c")
        .arg(script)
        .args(args)
        .current_dir(root())
        .env_remove("PYTHONPATH")
        .env_remove("PYTHONHOME")
        .env("PYTHONPYCACHEPREFIX", prefix)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run {PYTHON}: {e}; install Debian's python3 and python3-rosidl (apt-get install python3-rosidl)")
        })
}

fn stdout_json(out: &Output, what: &str) -> Json {
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{what}: bad JSON ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

/// A `.msg` file as rosidl_adapter reads it.
#[derive(Debug, Clone, Deserialize)]
struct MsgDef {
    path: String,
    #[serde(default)]
    error: Option<String>,
    #[serde(default)]
    package: String,
    #[serde(default)]
    name: String,
    /// `(type, name)`; a type is `float64`, `float64[]`, `std_msgs/Header`, ...
    #[serde(default)]
    fields: Vec<(String, String)>,
    /// `(type, name, value)`.
    #[serde(default)]
    constants: Vec<(String, String, Json)>,
}

impl MsgDef {
    fn full_name(&self) -> String {
        format!("{}/{}", self.package, self.name)
    }
}

/// Parses `(package, path)` pairs with the ROS 2 IDL parser.
fn parse_msgs(files: &[(String, PathBuf)]) -> Vec<MsgDef> {
    let cache = tempfile::tempdir().unwrap();
    let args: Vec<String> = files
        .iter()
        .flat_map(|(pkg, path)| [pkg.clone(), path.display().to_string()])
        .collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = python(PARSE_MSGS, &args, cache.path());
    if out.status.code() == Some(3) {
        panic!(
            "the ROS 2 IDL parser is missing from {PYTHON} ({}): apt-get install python3-rosidl \
             (.ci/run does this)",
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    serde_json::from_value(stdout_json(&out, "rosidl_adapter")).unwrap()
}

/// `msg/*.msg`, sorted.
fn msg_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("msg"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "msg"))
        .collect();
    files.sort();
    files
}

/// Our `.msg` files, parsed once.
fn our_msgs() -> &'static [MsgDef] {
    static MSGS: OnceLock<Vec<MsgDef>> = OnceLock::new();
    MSGS.get_or_init(|| {
        let files: Vec<(String, PathBuf)> = msg_files()
            .into_iter()
            .map(|p| (PACKAGE.to_string(), p))
            .collect();
        parse_msgs(&files)
    })
}

/// The standard definitions above, parsed once, from files laid out as in a ROS 2 install.
fn standard_msgs() -> &'static [MsgDef] {
    static MSGS: OnceLock<Vec<MsgDef>> = OnceLock::new();
    MSGS.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let files: Vec<(String, PathBuf)> = STANDARD_MSGS
            .iter()
            .map(|(pkg, name, text)| {
                let path = dir.path().join(pkg).join("msg").join(format!("{name}.msg"));
                std::fs::create_dir_all(path.parent().unwrap()).unwrap();
                std::fs::write(&path, text).unwrap();
                (pkg.to_string(), path)
            })
            .collect();
        parse_msgs(&files)
    })
}

/// Every definition by `pkg/Name`; a file the parser refused fails here.
fn definitions() -> BTreeMap<String, MsgDef> {
    let mut errors = Vec::new();
    let mut defs = BTreeMap::new();
    for def in our_msgs().iter().chain(standard_msgs()) {
        match &def.error {
            Some(e) => errors.push(format!("{}: {e}", def.path)),
            None => {
                defs.insert(def.full_name(), def.clone());
            }
        }
    }
    assert!(
        errors.is_empty(),
        "rosidl_adapter refused:\n{}",
        errors.join("\n")
    );
    defs
}

fn our_def(name: &str) -> MsgDef {
    definitions()
        .remove(&format!("{PACKAGE}/{name}"))
        .unwrap_or_else(|| panic!("no msg/{name}.msg"))
}

/// The wire format serde gives a ROS primitive type.
fn primitive(ros: &str) -> Option<Format> {
    Some(match ros {
        "bool" => Format::Bool,
        "byte" | "char" | "uint8" => Format::U8,
        "int8" => Format::I8,
        "int16" => Format::I16,
        "uint16" => Format::U16,
        "int32" => Format::I32,
        "uint32" => Format::U32,
        "int64" => Format::I64,
        "uint64" => Format::U64,
        "float32" => Format::F32,
        "float64" => Format::F64,
        "string" => Format::Str,
        _ => return None,
    })
}

/// `T`'s serde layout: its format and the containers it uses.
fn trace<T: for<'de> Deserialize<'de>>() -> (Format, Registry) {
    let mut tracer = Tracer::new(TracerConfig::default());
    let (format, _) = tracer.trace_simple_type::<T>().expect("serde trace");
    (format, tracer.registry().expect("serde registry"))
}

/// Every difference between the ROS definition `ros` (`pkg/Name`) and `T` as serde sees it.
fn layout_errors<T: for<'de> Deserialize<'de>>(
    ros: &str,
    defs: &BTreeMap<String, MsgDef>,
) -> Vec<String> {
    let (format, registry) = trace::<T>();
    let mut errors = Vec::new();
    check_type(ros, &format, &registry, defs, ros, &mut errors);
    errors
}

fn check_type(
    ros: &str,
    rust: &Format,
    registry: &Registry,
    defs: &BTreeMap<String, MsgDef>,
    path: &str,
    errors: &mut Vec<String>,
) {
    if let Some(element) = ros.strip_suffix("[]") {
        match rust {
            Format::Seq(inner) => {
                check_type(element, inner, registry, defs, &format!("{path}[]"), errors)
            }
            other => errors.push(format!("{path}: ROS {ros}, Rust {other:?} (not a Seq)")),
        }
    } else if let Some((_, name)) = ros.split_once('/') {
        match rust {
            Format::TypeName(rust_name) if rust_name == name => {
                check_struct(ros, rust_name, registry, defs, path, errors)
            }
            other => errors.push(format!(
                "{path}: ROS {ros}, Rust {other:?} (not TypeName({name:?}))"
            )),
        }
    } else {
        match primitive(ros) {
            Some(f) if &f == rust => {}
            Some(f) => errors.push(format!("{path}: ROS {ros} is {f:?}, Rust has {rust:?}")),
            None => errors.push(format!(
                "{path}: ROS type {ros} not handled by this test (add it to `primitive`)"
            )),
        }
    }
}

fn check_struct(
    ros: &str,
    rust_name: &str,
    registry: &Registry,
    defs: &BTreeMap<String, MsgDef>,
    path: &str,
    errors: &mut Vec<String>,
) {
    let Some(def) = defs.get(ros) else {
        errors.push(format!("{path}: no ROS definition of {ros} in this test"));
        return;
    };
    let Some(ContainerFormat::Struct(fields)) = registry.get(rust_name) else {
        errors.push(format!(
            "{path}: Rust {rust_name} is {:?}, not a struct with named fields",
            registry.get(rust_name)
        ));
        return;
    };
    let ros_names: Vec<&str> = def.fields.iter().map(|(_, n)| n.as_str()).collect();
    let rust_names: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
    if ros_names != rust_names {
        errors.push(format!(
            "{path}: the fields of {ros} are {ros_names:?}, of Rust {rust_name} {rust_names:?}"
        ));
        return;
    }
    for ((ty, name), field) in def.fields.iter().zip(fields) {
        check_type(
            ty,
            &field.value,
            registry,
            defs,
            &format!("{path}.{name}"),
            errors,
        );
    }
}

fn ros_name<T: RosMessage>() -> String {
    format!("{}/{}", T::PACKAGE, T::NAME)
}

fn message_errors<T: RosMessage>(defs: &BTreeMap<String, MsgDef>) -> Vec<String> {
    layout_errors::<T>(&ros_name::<T>(), defs)
}

/// Packages a message definition refers to, other than its own.
fn referenced_packages(defs: &[MsgDef]) -> BTreeSet<String> {
    defs.iter()
        .flat_map(|d| d.fields.iter().map(move |(ty, _)| (d, ty)))
        .filter_map(|(d, ty)| {
            let (pkg, _) = ty.trim_end_matches("[]").split_once('/')?;
            (pkg != d.package).then(|| pkg.to_string())
        })
        .collect()
}

#[test]
fn every_msg_file_parses_with_the_ros2_idl_parser() {
    let defs = definitions();
    let ours: Vec<&MsgDef> = defs.values().filter(|d| d.package == PACKAGE).collect();
    assert_eq!(ours.len(), msg_files().len());
    for def in &ours {
        assert!(!def.fields.is_empty(), "{}: no fields", def.path);
        for (ty, _) in &def.fields {
            let base = ty.trim_end_matches("[]");
            assert!(
                primitive(base).is_some() || defs.contains_key(base),
                "{}: field type {ty}: neither a primitive nor a type this test knows",
                def.path
            );
        }
    }
    let names: BTreeSet<&str> = ours.iter().map(|d| d.name.as_str()).collect();
    let structs = BTreeSet::from([
        BladeState::NAME,
        BladeStateBatch::NAME,
        DiscSpeedCommand::NAME,
        ExcitationCommand::NAME,
        SimulationStats::NAME,
    ]);
    assert_eq!(
        names, structs,
        "msg/*.msg and the message structs of src/node/msg.rs"
    );
}

#[test]
fn message_structs_have_the_fields_of_their_msg_files() {
    let defs = definitions();
    let errors: Vec<String> = [
        message_errors::<BladeState>(&defs),
        message_errors::<BladeStateBatch>(&defs),
        message_errors::<DiscSpeedCommand>(&defs),
        message_errors::<ExcitationCommand>(&defs),
        message_errors::<SimulationStats>(&defs),
    ]
    .concat();
    assert!(errors.is_empty(), "{}", errors.join("\n"));
    for pkg in [
        BladeState::PACKAGE,
        BladeStateBatch::PACKAGE,
        DiscSpeedCommand::PACKAGE,
        ExcitationCommand::PACKAGE,
        SimulationStats::PACKAGE,
    ] {
        assert_eq!(pkg, PACKAGE, "RosMessage::PACKAGE of our messages");
    }
}

/// The check above must see a swapped field, a wrong width and a wrong nested type.
#[test]
fn the_layout_check_finds_swapped_fields_and_wrong_types() {
    #[allow(dead_code)]
    mod wrong {
        use serde::Deserialize;
        #[derive(Deserialize)]
        pub struct DiscSpeedCommand {
            pub ramp_time: f64,
            pub target_speed: f64,
        }
        #[derive(Deserialize)]
        pub struct Float64 {
            pub data: f32,
        }
        #[derive(Deserialize)]
        pub struct Time {
            pub sec: u32,
            pub nanosec: u32,
        }
        #[derive(Deserialize)]
        pub struct Clock {
            pub clock: Time,
        }
        #[derive(Deserialize)]
        pub struct JointState {
            pub header: f64,
            pub name: Vec<String>,
            pub position: Vec<f64>,
            pub velocity: Vec<f64>,
            pub effort: f64,
        }
    }
    let defs = definitions();
    let cases = [
        (
            layout_errors::<wrong::DiscSpeedCommand>("blade_dynamics/DiscSpeedCommand", &defs),
            "the fields of",
        ),
        (
            layout_errors::<wrong::Float64>("std_msgs/Float64", &defs),
            "std_msgs/Float64.data: ROS float64 is F64, Rust has F32",
        ),
        (
            layout_errors::<wrong::Clock>("rosgraph_msgs/Clock", &defs),
            "rosgraph_msgs/Clock.clock.sec: ROS int32 is I32, Rust has U32",
        ),
        (
            layout_errors::<wrong::JointState>("sensor_msgs/JointState", &defs),
            "effort: ROS float64[], Rust F64",
        ),
    ];
    for (errors, expected) in cases {
        assert!(
            errors.iter().any(|e| e.contains(expected)),
            "expected an error containing {expected:?}, got {errors:?}"
        );
    }
}

#[test]
fn message_constants_equal_the_rust_constants() {
    let state = our_def(BladeState::NAME);
    let constants: BTreeMap<&str, (&str, &Json)> = state
        .constants
        .iter()
        .map(|(ty, name, value)| (name.as_str(), (ty.as_str(), value)))
        .collect();
    let expected = [
        ("STICK", BladeState::STICK, ContactKind::Stick),
        ("SLIP", BladeState::SLIP, ContactKind::Slip),
        ("SEPARATED", BladeState::SEPARATED, ContactKind::Separated),
    ];
    assert_eq!(
        constants.keys().copied().collect::<BTreeSet<_>>(),
        expected.iter().map(|(n, ..)| *n).collect::<BTreeSet<_>>(),
        "constants of BladeState.msg"
    );
    for (name, rust, kind) in expected {
        let (ty, value) = constants[name];
        assert_eq!(ty, "uint8", "BladeState.{name}: the type of contact_state");
        assert_eq!(value.as_u64(), Some(rust as u64), "BladeState.{name}");
        assert_eq!(
            kind as u8, rust,
            "ContactKind::{kind:?} and BladeState::{name}"
        );
    }

    let excitation = our_def(ExcitationCommand::NAME);
    let phases: Vec<(&str, String, &str)> = excitation
        .constants
        .iter()
        .map(|(ty, name, value)| (ty.as_str(), name.clone(), value.as_str().unwrap_or("?")))
        .collect();
    let expected: Vec<(&str, String, &str)> = PhaseForm::NAMES
        .iter()
        .map(|n| ("string", format!("PHASE_{}", n.to_uppercase()), *n))
        .collect();
    assert_eq!(
        phases, expected,
        "ExcitationCommand.msg PHASE_* and PhaseForm::NAMES"
    );

    // No other message carries constants without a Rust counterpart checked here.
    for def in our_msgs() {
        if def.name != BladeState::NAME && def.name != ExcitationCommand::NAME {
            assert!(
                def.constants.is_empty(),
                "{}: constants {:?} not checked against Rust",
                def.path,
                def.constants
            );
        }
    }
}

#[test]
fn standard_types_have_their_ros2_layout() {
    let defs = definitions();
    let errors: Vec<String> = [
        message_errors::<Header>(&defs),
        message_errors::<Float64>(&defs),
        message_errors::<Clock>(&defs),
        message_errors::<JointState>(&defs),
        message_errors::<WrenchStamped>(&defs),
        layout_errors::<blade_dynamics::node::msg::Time>("builtin_interfaces/Time", &defs),
    ]
    .concat();
    assert!(errors.is_empty(), "{}", errors.join("\n"));
}

#[test]
fn dds_type_names_are_pkg_msg_dds_type() {
    let names = [
        (
            BladeState::type_name().dds_msg_type(),
            "blade_dynamics::msg::dds_::BladeState_",
        ),
        (
            BladeStateBatch::type_name().dds_msg_type(),
            "blade_dynamics::msg::dds_::BladeStateBatch_",
        ),
        (
            DiscSpeedCommand::type_name().dds_msg_type(),
            "blade_dynamics::msg::dds_::DiscSpeedCommand_",
        ),
        (
            ExcitationCommand::type_name().dds_msg_type(),
            "blade_dynamics::msg::dds_::ExcitationCommand_",
        ),
        (
            SimulationStats::type_name().dds_msg_type(),
            "blade_dynamics::msg::dds_::SimulationStats_",
        ),
        (
            Header::type_name().dds_msg_type(),
            "std_msgs::msg::dds_::Header_",
        ),
        (
            Float64::type_name().dds_msg_type(),
            "std_msgs::msg::dds_::Float64_",
        ),
        (
            Clock::type_name().dds_msg_type(),
            "rosgraph_msgs::msg::dds_::Clock_",
        ),
        (
            JointState::type_name().dds_msg_type(),
            "sensor_msgs::msg::dds_::JointState_",
        ),
        (
            WrenchStamped::type_name().dds_msg_type(),
            "geometry_msgs::msg::dds_::WrenchStamped_",
        ),
    ];
    for (got, expected) in names {
        assert_eq!(got, expected);
    }
}

/// package.xml as a tree of `{tag, attrib, text, children}`.
fn package_xml() -> Json {
    let cache = tempfile::tempdir().unwrap();
    stdout_json(
        &python(PARSE_XML, &["package.xml"], cache.path()),
        "parsing package.xml",
    )
}

/// The texts of package.xml's top-level elements by tag.
fn package_elements(xml: &Json) -> BTreeMap<String, Vec<String>> {
    let mut out: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for child in xml["children"].as_array().unwrap() {
        out.entry(child["tag"].as_str().unwrap().to_string())
            .or_default()
            .push(child["text"].as_str().unwrap().to_string());
    }
    out
}

fn has(elements: &BTreeMap<String, Vec<String>>, tag: &str, value: &str) -> bool {
    elements
        .get(tag)
        .is_some_and(|v| v.iter().any(|x| x == value))
}

#[test]
fn package_xml_declares_the_package_and_every_dependency() {
    let xml = package_xml();
    assert_eq!(xml["tag"], "package");
    assert_eq!(xml["attrib"]["format"], "3", "package.xml format");
    let el = package_elements(&xml);
    assert_eq!(el["name"], [PACKAGE]);
    assert_eq!(
        el["version"],
        [env!("CARGO_PKG_VERSION")],
        "package.xml and Cargo.toml"
    );
    assert_eq!(
        el["license"],
        [env!("CARGO_PKG_LICENSE")],
        "package.xml and Cargo.toml"
    );
    assert!(!el["description"][0].is_empty());
    let maintainers: Vec<&Json> = xml["children"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["tag"] == "maintainer")
        .collect();
    assert!(
        !maintainers.is_empty() && maintainers.iter().all(|m| m["attrib"]["email"].is_string()),
        "format 3 needs a maintainer with an email"
    );
    for tool in ["ament_cmake", "rosidl_default_generators"] {
        assert!(
            has(&el, "buildtool_depend", tool),
            "buildtool_depend {tool}"
        );
    }
    assert!(
        has(&el, "exec_depend", "rosidl_default_runtime"),
        "exec_depend rosidl_default_runtime"
    );
    assert!(
        has(&el, "member_of_group", "rosidl_interface_packages"),
        "member_of_group rosidl_interface_packages"
    );
    let export = xml["children"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["tag"] == "export")
        .expect("<export>");
    assert!(
        export["children"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["tag"] == "build_type" && c["text"] == "ament_cmake"),
        "<export><build_type>ament_cmake</build_type>"
    );

    // Packages our .msg files use: needed to build, export and run the interfaces.
    let used = referenced_packages(our_msgs());
    assert!(used.contains("std_msgs"));
    for pkg in used {
        assert!(
            has(&el, "depend", &pkg)
                || (has(&el, "build_depend", &pkg) && has(&el, "exec_depend", &pkg)),
            "package.xml: <depend>{pkg}</depend> (used in msg/)"
        );
    }
    // Packages of the standard types on our topics: ros2 topic echo needs them installed.
    for pkg in [
        Header::PACKAGE,
        Float64::PACKAGE,
        Clock::PACKAGE,
        JointState::PACKAGE,
        WrenchStamped::PACKAGE,
        "builtin_interfaces",
    ] {
        assert!(
            has(&el, "depend", pkg) || has(&el, "exec_depend", pkg),
            "package.xml: <exec_depend>{pkg}</exec_depend> (a topic type)"
        );
    }
}

/// A CMake command: name (lower case) and arguments, unquoted, `${VAR}` expanded.
#[derive(Debug, Clone)]
struct CmakeCommand {
    name: String,
    args: Vec<String>,
}

/// Marks paths of the source and build trees in expanded CMake arguments.
const SRC: &str = "<source>";
const BUILD: &str = "<build>";

/// The commands of a CMakeLists.txt, with the variables set by `project`, `set` and
/// `find_program` expanded in order (enough for a flat file; no `if`, no functions).
fn cmake_commands(text: &str) -> Vec<CmakeCommand> {
    let mut raw: Vec<(String, Vec<String>)> = Vec::new();
    let mut chars = text.chars().peekable();
    let mut word = String::new();
    while let Some(c) = chars.next() {
        match c {
            '#' => {
                for c in chars.by_ref() {
                    if c == '\n' {
                        break;
                    }
                }
                word.clear();
            }
            '(' if !word.is_empty() => {
                let mut args = Vec::new();
                let mut arg = String::new();
                let mut depth = 0;
                while let Some(c) = chars.next() {
                    match c {
                        '"' => {
                            while let Some(c) = chars.next() {
                                match c {
                                    '"' => break,
                                    '\\' => arg.extend(chars.next()),
                                    c => arg.push(c),
                                }
                            }
                        }
                        '#' => {
                            for c in chars.by_ref() {
                                if c == '\n' {
                                    break;
                                }
                            }
                        }
                        '(' => depth += 1,
                        ')' if depth == 0 => break,
                        ')' => depth -= 1,
                        c if c.is_whitespace() => {
                            if !arg.is_empty() {
                                args.push(std::mem::take(&mut arg));
                            }
                        }
                        c => arg.push(c),
                    }
                }
                if !arg.is_empty() {
                    args.push(arg);
                }
                raw.push((std::mem::take(&mut word).to_lowercase(), args));
            }
            c if c.is_alphanumeric() || c == '_' => word.push(c),
            _ => word.clear(),
        }
    }
    let mut vars: BTreeMap<String, String> = [
        ("CMAKE_CURRENT_SOURCE_DIR", SRC),
        ("CMAKE_SOURCE_DIR", SRC),
        ("PROJECT_SOURCE_DIR", SRC),
        ("CMAKE_CURRENT_BINARY_DIR", BUILD),
        ("CMAKE_BINARY_DIR", BUILD),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect();
    let expand = |s: &str, vars: &BTreeMap<String, String>| {
        let mut s = s.to_string();
        while let Some(start) = s.find("${") {
            let end = start + s[start..].find('}').expect("unclosed ${");
            let value = vars
                .get(&s[start + 2..end])
                .unwrap_or_else(|| panic!("CMakeLists.txt: unknown variable in {s}"));
            s.replace_range(start..=end, value);
        }
        s
    };
    raw.into_iter()
        .map(|(name, args)| {
            let args: Vec<String> = args.iter().map(|a| expand(a, &vars)).collect();
            match (name.as_str(), args.as_slice()) {
                ("project", [p, ..]) => {
                    vars.insert("PROJECT_NAME".into(), p.clone());
                }
                ("set" | "find_program", [var, value, ..]) => {
                    vars.insert(var.clone(), value.clone());
                }
                _ => {}
            }
            CmakeCommand { name, args }
        })
        .collect()
}

fn cmake() -> Vec<CmakeCommand> {
    cmake_commands(&std::fs::read_to_string(root().join("CMakeLists.txt")).unwrap())
}

/// The value after `key` in `args`.
fn after<'a>(args: &'a [String], key: &str) -> Option<&'a str> {
    let i = args.iter().position(|a| a == key)?;
    args.get(i + 1).map(String::as_str)
}

/// Files the `install` commands put in the install prefix, with whether each is executable,
/// and the source of each (a path under the source tree, or a built file).
fn installed_files(commands: &[CmakeCommand]) -> Vec<(String, bool, String)> {
    const KEYWORDS: &[&str] = &[
        "DESTINATION",
        "USE_SOURCE_PERMISSIONS",
        "PATTERN",
        "EXCLUDE",
        "OPTIONAL",
    ];
    let mut out = Vec::new();
    for c in commands.iter().filter(|c| c.name == "install") {
        let (kind, rest) = c.args.split_first().expect("install()");
        let destination = after(rest, "DESTINATION").expect("install(... DESTINATION ...)");
        let sources: Vec<&String> = rest
            .iter()
            .take_while(|a| !KEYWORDS.contains(&a.as_str()))
            .collect();
        let excluded: Vec<&str> = rest
            .windows(3)
            .filter(|w| w[0] == "PATTERN" && w[2] == "EXCLUDE")
            .map(|w| w[1].as_str())
            .collect();
        let is_excluded = |name: &str| {
            excluded.iter().any(|p| match p.strip_prefix('*') {
                Some(suffix) => name.ends_with(suffix),
                None => name == *p,
            })
        };
        for source in sources {
            let relative = source
                .strip_prefix(&format!("{SRC}/"))
                .unwrap_or(source)
                .to_string();
            match kind.as_str() {
                "FILES" | "PROGRAMS" => {
                    let name = Path::new(&relative).file_name().unwrap().to_string_lossy();
                    out.push((
                        format!("{destination}/{name}"),
                        kind == "PROGRAMS",
                        source.clone(),
                    ));
                }
                "DIRECTORY" => {
                    let dir = root().join(relative.trim_end_matches('/'));
                    let base = if relative.ends_with('/') {
                        destination.to_string()
                    } else {
                        format!("{destination}/{relative}")
                    };
                    let keep_mode = rest.iter().any(|a| a == "USE_SOURCE_PERMISSIONS");
                    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| {
                        panic!("install(DIRECTORY {relative}): {e}");
                    }) {
                        let path = entry.unwrap().path();
                        assert!(path.is_file(), "subdirectories not handled: {path:?}");
                        let name = path.file_name().unwrap().to_string_lossy().to_string();
                        if is_excluded(&name) {
                            continue;
                        }
                        let executable = {
                            use std::os::unix::fs::PermissionsExt;
                            keep_mode && path.metadata().unwrap().permissions().mode() & 0o111 != 0
                        };
                        out.push((
                            format!("{base}/{name}"),
                            executable,
                            path.display().to_string(),
                        ));
                    }
                }
                other => panic!("install({other} ...) not handled by this test"),
            }
        }
    }
    out
}

#[test]
fn cmake_generates_every_msg_and_installs_node_config_and_launch_file() {
    let commands = cmake();
    let find = |name: &'static str| commands.iter().filter(move |c| c.name == name);
    assert_eq!(
        find("project").next().expect("project()").args[0],
        PACKAGE,
        "project() and package.xml's name"
    );
    assert_eq!(
        commands.last().map(|c| c.name.as_str()),
        Some("ament_package"),
        "ament_package() comes last"
    );

    // The interfaces: every msg/*.msg, and the packages they use.
    let gen_cmds: Vec<&CmakeCommand> = find("rosidl_generate_interfaces").collect();
    assert_eq!(gen_cmds.len(), 1, "one rosidl_generate_interfaces()");
    let generate = &gen_cmds[0].args;
    assert_eq!(generate[0], PACKAGE);
    let listed: Vec<&str> = generate
        .iter()
        .filter(|a| a.ends_with(".msg"))
        .map(|a| a.trim_start_matches(&format!("{SRC}/")))
        .collect();
    let files: Vec<String> = msg_files()
        .iter()
        .map(|p| format!("msg/{}", p.file_name().unwrap().to_string_lossy()))
        .collect();
    assert_eq!(
        listed.iter().copied().collect::<BTreeSet<_>>(),
        files.iter().map(String::as_str).collect::<BTreeSet<_>>(),
        "rosidl_generate_interfaces() and msg/*.msg"
    );
    assert_eq!(listed.len(), files.len(), "a msg file listed twice");
    let dependencies: BTreeSet<&str> = generate
        .iter()
        .skip_while(|a| *a != "DEPENDENCIES")
        .skip(1)
        .take_while(|a| a.chars().all(|c| c.is_lowercase() || c == '_'))
        .map(String::as_str)
        .collect();
    let found: BTreeSet<&str> = find("find_package").map(|c| c.args[0].as_str()).collect();
    for pkg in referenced_packages(our_msgs()) {
        assert!(
            dependencies.contains(pkg.as_str()),
            "rosidl_generate_interfaces(... DEPENDENCIES {pkg})"
        );
        assert!(found.contains(pkg.as_str()), "find_package({pkg} REQUIRED)");
    }
    let el = package_elements(&package_xml());
    for pkg in &found {
        assert!(
            ["buildtool_depend", "build_depend", "depend"]
                .iter()
                .any(|tag| has(&el, tag, pkg)),
            "find_package({pkg}) without a build dependency in package.xml"
        );
    }

    // The node: built by cargo from this manifest, installed where `ros2 run` looks.
    let cargo = commands
        .iter()
        .filter(|c| c.name == "add_custom_target" || c.name == "add_custom_command")
        .find(|c| c.args.iter().any(|a| a == "build") && c.args.iter().any(|a| a == "cargo"))
        .expect("a custom target or command running `cargo build`");
    if cargo.name == "add_custom_target" {
        assert_eq!(cargo.args[1], "ALL", "the cargo target is built by default");
    }
    assert!(cargo.args.iter().any(|a| a == "--release"));
    assert_eq!(after(&cargo.args, "--bin"), Some("blade_node"));
    assert_eq!(
        after(&cargo.args, "--manifest-path"),
        Some(format!("{SRC}/Cargo.toml").as_str())
    );
    let built = format!(
        "{}/release/blade_node",
        after(&cargo.args, "--target-dir").unwrap_or(&format!("{SRC}/target"))
    );

    let installed = installed_files(&commands);
    let share = format!("share/{PACKAGE}");
    let get = |path: &str| {
        installed
            .iter()
            .find(|(p, ..)| p == path)
            .unwrap_or_else(|| panic!("not installed: {path}; installed: {installed:#?}"))
    };
    let (_, executable, source) = get(&format!("lib/{PACKAGE}/blade_node"));
    assert!(executable, "blade_node installed with PROGRAMS");
    assert_eq!(
        source, &built,
        "the installed blade_node is the one cargo builds"
    );
    get(&format!("{share}/launch/blade.launch.py"));
    get(&format!("{share}/config/paper.yaml"));
    let (_, executable, _) = get(&format!("{share}/launch_scripts/blade_node.sh"));
    assert!(
        executable,
        "launch_scripts installed with USE_SOURCE_PERMISSIONS"
    );
    // `ros2 launch PKG FILE` searches all of share/PKG and refuses a name found twice.
    let mut names = BTreeMap::<&str, Vec<&str>>::new();
    for (path, ..) in installed.iter().filter(|(p, ..)| p.starts_with(&share)) {
        names
            .entry(path.rsplit('/').next().unwrap())
            .or_default()
            .push(path);
    }
    for (name, paths) in names {
        assert_eq!(
            paths.len(),
            1,
            "{name} installed twice under {share}: {paths:?}"
        );
    }
}

#[test]
fn launch_file_compiles_and_starts_the_node_with_its_arguments() {
    let cache = tempfile::tempdir().unwrap();
    let out = Command::new(PYTHON)
        .args(["-m", "py_compile", LAUNCH_FILE])
        .current_dir(root())
        .env("PYTHONPYCACHEPREFIX", cache.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "python3 -m py_compile {LAUNCH_FILE}:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let launch = stdout_json(
        &python(INSPECT_LAUNCH, &[LAUNCH_FILE], cache.path()),
        "reading the launch file",
    );
    let strings = |key: &str| -> BTreeSet<String> {
        launch[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap_or("<not a constant>").to_string())
            .collect()
    };
    assert!(strings("functions").contains("generate_launch_description"));
    let arguments = strings("arguments");
    assert_eq!(
        arguments,
        ["namespace", "params_file", "real_time_factor"]
            .map(String::from)
            .into(),
        "launch arguments"
    );
    assert_eq!(
        strings("configurations"),
        arguments,
        "every argument used, none undeclared"
    );
    assert_eq!(strings("shares"), [PACKAGE.to_string()].into());
    let text = strings("strings");
    assert!(
        text.contains("config") && text.contains("paper.yaml"),
        "default params_file config/paper.yaml"
    );
    assert!(root().join("config/paper.yaml").is_file());

    let nodes = launch["nodes"].as_array().unwrap();
    assert_eq!(nodes.len(), 1, "one Node action");
    assert_eq!(nodes[0]["package"], PACKAGE);
    assert_eq!(nodes[0]["executable"], "blade_node");
    for name in nodes[0]["parameter_names"].as_array().unwrap() {
        let name = name.as_str().expect("a parameter name as a constant");
        let spec = PARAMETERS
            .iter()
            .find(|p| p.name == name)
            .unwrap_or_else(|| panic!("launch file sets {name}, not a parameter of the node"));
        assert_eq!(
            (spec.name, spec.type_name),
            ("real_time_factor", "double"),
            "the launch argument real_time_factor is passed as a double"
        );
    }
}

#[test]
fn blade_node_script_is_executable_bash_and_documents_the_loopback_namespace() {
    use std::os::unix::fs::PermissionsExt;
    let script = root().join("launch_scripts/blade_node.sh");
    let mode = script.metadata().unwrap().permissions().mode();
    assert!(mode & 0o111 != 0, "launch_scripts/blade_node.sh executable");
    let out = Command::new("bash")
        .arg("-n")
        .arg(&script)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "bash -n: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&script).unwrap();
    let header: String = text
        .lines()
        .skip(1)
        .take_while(|l| l.starts_with('#'))
        .collect::<Vec<_>>()
        .join("\n");
    for needle in [
        "launch_scripts/netns.sh launch_scripts/blade_node.sh",
        "ros2 topic echo /state",
        "ros2 param set /blade_node excitation.amplitude",
    ] {
        assert!(header.contains(needle), "blade_node.sh header: {needle}");
    }
    assert!(
        text.contains("--ros-args --params-file") && text.contains("config/paper.yaml\" \"$@\""),
        "blade_node.sh runs the node with config/paper.yaml, then the caller's arguments"
    );
}
