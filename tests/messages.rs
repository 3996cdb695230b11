//! Our messages, services and ROS 2 packaging against ROS 2's own definitions and tools, without
//! a ROS installation or a colcon run:
//! - every `msg/*.msg` parses with the ROS 2 IDL parser (`rosidl_adapter`, Debian
//!   `python3-rosidl`), and so do the standard definitions the library embeds
//!   ([`DEFINITIONS`], whose entries for our package are the `msg/` files byte for byte), the
//!   `.srv` texts of the services the node serves and the `simulation_interfaces` messages they
//!   use;
//! - each message struct of `src/node/msg.rs` has exactly the fields of its `.msg`, in order and
//!   with the same types, as serde sees them (serde-reflection): serde's field order and formats
//!   are what CDR puts on the wire; likewise the standard types the node sends and the request
//!   and response of each service;
//! - the constants of the definitions equal the Rust ones, the DDS type names follow
//!   `pkg::msg::dds_::Type_` and `pkg::srv::dds_::Type_Request_`;
//! - the `ros2msg` schema a bag embeds for each published type
//!   ([`concatenated_definition`]) holds every type it uses once, each block parses with rosidl
//!   and the whole is read the same way by the `rosbags` Python package;
//! - `package.xml`, `CMakeLists.txt` and the launch file agree with the messages, the crate and
//!   each other.

use blade_dynamics::config::ParameterSet;
use blade_dynamics::model::{ContactKind, PhaseForm};
use blade_dynamics::node::msg::{
    self, BladeState, BladeStateBatch, BladedDiscState, BladedDiscStateBatch, Clock,
    DEFINITION_SEPARATOR, DEFINITIONS, DdsTypeName, DiscSpeedCommand, ExcitationCommand, Float64,
    GetSimulationState, GetSimulationStateRequest, GetSimulatorFeatures,
    GetSimulatorFeaturesRequest, Header, JointState, ResetSimulation, ResetSimulationRequest,
    RosMessage, RosService, SERVICES, SIMULATION_INTERFACES_MSGS, ServiceDefinition,
    SetSimulationState, SetSimulationStateResponse, SimResult, SimulationEvent, SimulationState,
    SimulationStats, SimulatorFeatures, StepSimulation, Trigger, TriggerRequest, WireTypes,
    WrenchStamped, concatenated_definition,
};
use blade_dynamics::session::EventKind;
use blade_dynamics::settings::Configuration;
use blade_dynamics::topics::PUBLISHED;
use serde::Deserialize;
use serde_json::{Value as Json, json};
use serde_reflection::{ContainerFormat, Format, Registry, Tracer, TracerConfig};
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const PACKAGE: &str = "blade_dynamics";
/// Debian's `python3-rosidl` installs for the system interpreter only; the `python3` first on
/// PATH may be another one (pyenv) without it.
const PYTHON: &str = "/usr/bin/python3";
/// The interpreter pip installs into (`rosbags`): the `python3` first on PATH.
const PATH_PYTHON: &str = "python3";
const LAUNCH_FILE: &str = "launch_scripts/blade.launch.py";

/// Parses interface definitions with rosidl_adapter. Reads a JSON list from stdin, each entry
/// `{kind, path, package, name, text}`: kind `msg_file` (a `.msg` file at `path`), `msg` or
/// `srv` (a `.msg` or `.srv` text; `path` only labels it). Prints one JSON list, one entry
/// each: a message as `{path, package, name, fields, members, constants}`, a service as
/// `{path, request, response}`, or `{path, error}`. `members` are the fields of the structure
/// rosidl generates: the fields, or for an empty message the one member its IDL template
/// (`struct.idl.em`, the step after this parser) adds.
const PARSE_INTERFACES: &str = r#"
import json, os, re, sys
try:
    import rosidl_adapter
    from rosidl_adapter.parser import (parse_message_file, parse_message_string,
                                       parse_service_string)
    from rosidl_parser.definition import EMPTY_STRUCTURE_REQUIRED_MEMBER_NAME as EMPTY
except ImportError as e:
    print(f'{sys.executable}: {e}', file=sys.stderr)
    sys.exit(3)
template = os.path.join(os.path.dirname(rosidl_adapter.__file__), 'resource', 'struct.idl.em')
with open(template, encoding='utf-8') as f:
    found = re.search(r'(\w+)\s+' + EMPTY + r'\s*;', f.read())
if not found:
    print(f'{template}: no member {EMPTY}', file=sys.stderr)
    sys.exit(1)
EMPTY_MEMBER = [found.group(1), EMPTY]
def spec(s, path):
    fields = [[str(f.type), f.name] for f in s.fields]
    return {'path': path, 'package': s.base_type.pkg_name, 'name': s.msg_name,
            'fields': fields, 'members': fields or [EMPTY_MEMBER],
            'constants': [[c.type, c.name, c.value] for c in s.constants]}
out = []
for item in json.load(sys.stdin):
    path = item['path']
    try:
        if item['kind'] == 'msg_file':
            out.append(spec(parse_message_file(item['package'], path), path))
        elif item['kind'] == 'msg':
            s = parse_message_string(item['package'], item['name'], item['text'])
            out.append(spec(s, path))
        elif item['kind'] == 'srv':
            s = parse_service_string(item['package'], item['name'], item['text'])
            out.append({'path': path, 'request': spec(s.request, path + ' (request)'),
                        'response': spec(s.response, path + ' (response)')})
        else:
            raise ValueError(f"kind {item['kind']}")
    except Exception as e:
        out.append({'path': path, 'error': f'{type(e).__name__}: {e}'})
print(json.dumps(out))
"#;

/// Reads `ros2msg` schemas with the `rosbags` package as a bag reader does: stdin is a JSON
/// list of `[pkg/Name, schema]`; prints, for each, `{name, types}` (every type the schema
/// defines, as `pkg/Name`, with its fields `[name, type]` and constants `[name, value]`,
/// types written as rosidl writes them) or `{name, error}`.
const ROSBAGS_TYPES: &str = r#"
import json, sys
try:
    from rosbags.typesys import get_types_from_msg
except ImportError as e:
    print(f'{sys.executable}: {e}', file=sys.stderr)
    sys.exit(3)
def short(name):
    return name.replace('/msg/', '/')
def typename(t):
    kind, arg = t
    kind = getattr(kind, 'name', kind)
    if kind == 'BASE':
        base, bound = arg
        return base + (f'<={bound}' if bound else '')
    if kind == 'NAME':
        return short(arg)
    inner, n = arg
    if kind == 'SEQUENCE':
        return typename(inner) + (f'[<={n}]' if n else '[]')
    if kind == 'ARRAY':
        return typename(inner) + f'[{n}]'
    return f'<{kind}>'
out = []
for name, text in json.load(sys.stdin):
    try:
        types = get_types_from_msg(text, name.replace('/', '/msg/', 1))
    except Exception as e:
        out.append({'name': name, 'error': f'{type(e).__name__}: {e}'})
        continue
    out.append({'name': name, 'types': {
        short(k): {'fields': [[f[0], typename(f[1])] for f in fields],
                   'constants': [[c[0], c[2]] for c in consts]}
        for k, (consts, fields) in types.items()}})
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
/// Runs a Python script with `interpreter`, `stdin` as its input; `prefix` is where Python may
/// write byte code, so that nothing lands in the source tree.
fn run_python(
    interpreter: &str,
    script: &str,
    args: &[&str],
    stdin: &[u8],
    prefix: &Path,
) -> std::io::Result<Output> {
    let mut child = Command::new(interpreter)
        .arg("-c")
        .arg(script)
        .args(args)
        .current_dir(root())
        .env_remove("PYTHONPATH")
        .env_remove("PYTHONHOME")
        .env("PYTHONPYCACHEPREFIX", prefix)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()?;
    let mut input = child.stdin.take().unwrap();
    let input = {
        let stdin = stdin.to_vec();
        // Written from another thread: a large input and a large output would deadlock.
        std::thread::spawn(move || input.write_all(&stdin))
    };
    let out = child.wait_with_output()?;
    input.join().unwrap()?;
    Ok(out)
}

/// Runs a Python script with the system interpreter (not the PATH one).
fn python(script: &str, args: &[&str], prefix: &Path) -> Output {
    run_python(PYTHON, script, args, &[], prefix).unwrap_or_else(|e| {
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

/// A message definition as rosidl_adapter reads it (also a service's request or response).
#[derive(Debug, Clone, Deserialize)]
struct MsgDef {
    /// The file, or a label saying where the text comes from.
    path: String,
    #[serde(default)]
    error: Option<String>,
    #[serde(default)]
    package: String,
    #[serde(default)]
    name: String,
    /// `(type, name)` as written; a type is `float64`, `float64[]`, `std_msgs/Header`, ...
    #[serde(default)]
    fields: Vec<(String, String)>,
    /// The members of the generated structure: `fields`, or rosidl's placeholder member for an
    /// empty message. What goes on the wire.
    #[serde(default)]
    members: Vec<(String, String)>,
    /// `(type, name, value)`.
    #[serde(default)]
    constants: Vec<(String, String, Json)>,
}

impl MsgDef {
    fn full_name(&self) -> String {
        format!("{}/{}", self.package, self.name)
    }
}

/// A `.srv` text as rosidl_adapter reads it.
#[derive(Debug, Clone, Deserialize)]
struct SrvDef {
    path: String,
    #[serde(default)]
    error: Option<String>,
    request: Option<MsgDef>,
    response: Option<MsgDef>,
}

/// Parses interface definitions (see [`PARSE_INTERFACES`]) with the ROS 2 IDL parser; one JSON
/// value each, in order.
fn parse_interfaces(items: &[Json]) -> Vec<Json> {
    let cache = tempfile::tempdir().unwrap();
    let input = serde_json::to_vec(items).unwrap();
    let out = run_python(PYTHON, PARSE_INTERFACES, &[], &input, cache.path()).unwrap_or_else(
        |e| {
            panic!("cannot run {PYTHON}: {e}; install Debian's python3 and python3-rosidl (apt-get install python3-rosidl)")
        },
    );
    if out.status.code() == Some(3) {
        panic!(
            "the ROS 2 IDL parser is missing from {PYTHON} ({}): apt-get install python3-rosidl \
             (.ci/run does this)",
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let parsed: Vec<Json> = serde_json::from_value(stdout_json(&out, "rosidl_adapter")).unwrap();
    assert_eq!(
        parsed.len(),
        items.len(),
        "rosidl_adapter: one answer per input"
    );
    parsed
}

/// Parses `.msg` texts `(pkg/Name, text, label)` with rosidl.
fn parse_msg_texts(texts: &[(String, String, String)]) -> Vec<MsgDef> {
    let items: Vec<Json> = texts
        .iter()
        .map(|(full, text, label)| {
            let (pkg, name) = full.split_once('/').expect("pkg/Name");
            json!({"kind": "msg", "package": pkg, "name": name, "text": text, "path": label})
        })
        .collect();
    parse_interfaces(&items)
        .into_iter()
        .map(|v| serde_json::from_value(v).unwrap())
        .collect()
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
        let items: Vec<Json> = msg_files()
            .iter()
            .map(|p| json!({"kind": "msg_file", "package": PACKAGE, "path": p.display().to_string()}))
            .collect();
        parse_interfaces(&items)
            .into_iter()
            .map(|v| serde_json::from_value(v).unwrap())
            .collect()
    })
}

/// The standard definitions of [`DEFINITIONS`] (those of other packages than ours, which come
/// from `msg/`) and the `simulation_interfaces` messages of [`SIMULATION_INTERFACES_MSGS`],
/// parsed once.
fn standard_msgs() -> &'static [MsgDef] {
    static MSGS: OnceLock<Vec<MsgDef>> = OnceLock::new();
    MSGS.get_or_init(|| {
        let texts: Vec<(String, String, String)> = DEFINITIONS
            .iter()
            .filter(|(name, _)| !name.starts_with(&format!("{PACKAGE}/")))
            .map(|(name, text)| (*name, *text, "msg::DEFINITIONS"))
            .chain(
                SIMULATION_INTERFACES_MSGS
                    .iter()
                    .map(|(name, text)| (*name, *text, "msg::SIMULATION_INTERFACES_MSGS")),
            )
            .map(|(name, text, table)| {
                (
                    name.to_string(),
                    text.to_string(),
                    format!("{table} {name}"),
                )
            })
            .collect();
        parse_msg_texts(&texts)
    })
}

/// Every message definition by `pkg/Name`; a definition the parser refused fails here.
fn definitions() -> BTreeMap<String, MsgDef> {
    let mut errors = Vec::new();
    let mut defs = BTreeMap::new();
    for def in our_msgs().iter().chain(standard_msgs()) {
        match &def.error {
            Some(e) => errors.push(format!("{}: {e}", def.path)),
            None => {
                if let Some(old) = defs.insert(def.full_name(), def.clone()) {
                    errors.push(format!(
                        "{} defined twice: {} and {}",
                        def.full_name(),
                        old.path,
                        def.path
                    ));
                }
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

/// Every service whose request and response structs are generated (`msg::SERVICES`), as
/// `(package, name, .srv text)`.
fn services() -> Vec<(&'static str, &'static str, &'static str)> {
    SERVICES
        .iter()
        .filter(|(_, _, wire)| *wire == WireTypes::Generated)
        .map(|(full, text, _)| {
            let (pkg, name) = full.split_once('/').unwrap();
            (pkg, name, *text)
        })
        .collect()
}

/// The `.srv` texts of [`services`], parsed once.
fn service_defs() -> &'static [SrvDef] {
    static SRVS: OnceLock<Vec<SrvDef>> = OnceLock::new();
    SRVS.get_or_init(|| {
        let items: Vec<Json> = services()
            .iter()
            .map(|(pkg, name, text)| {
                json!({"kind": "srv", "package": pkg, "name": name, "text": text,
                       "path": format!("{pkg}/srv/{name} (msg::SERVICES)")})
            })
            .collect();
        parse_interfaces(&items)
            .into_iter()
            .map(|v| serde_json::from_value(v).unwrap())
            .collect()
    })
}

/// [`definitions`] and the request and response of every service, as `pkg/Name_Request` and
/// `pkg/Name_Response`; a service the parser refused fails here.
fn definitions_with_services() -> BTreeMap<String, MsgDef> {
    let mut defs = definitions();
    let mut errors = Vec::new();
    for s in service_defs() {
        match (&s.error, &s.request, &s.response) {
            (None, Some(request), Some(response)) => {
                for half in [request, response] {
                    defs.insert(half.full_name(), half.clone());
                }
            }
            _ => errors.push(format!("{}: {}", s.path, s.error.as_deref().unwrap_or("?"))),
        }
    }
    assert!(
        errors.is_empty(),
        "rosidl_adapter refused:\n{}",
        errors.join("\n")
    );
    defs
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

/// The name serde gives `T`.
fn serde_name<T: for<'de> Deserialize<'de>>() -> String {
    match trace::<T>().0 {
        Format::TypeName(name) => name,
        other => panic!("{other:?}: not a named container"),
    }
}

/// `pkg/Name` → the Rust struct name of a message type whose Rust name is not its ROS name
/// (`simulation_interfaces/Result` is `SimResult`), from the [`RosMessage`] impls; other types
/// have their ROS name.
fn rust_struct_names() -> &'static BTreeMap<String, String> {
    static NAMES: OnceLock<BTreeMap<String, String>> = OnceLock::new();
    fn entry<T: RosMessage>() -> (String, String) {
        (ros_name::<T>(), serde_name::<T>())
    }
    NAMES.get_or_init(|| {
        [
            entry::<BladeState>(),
            entry::<BladeStateBatch>(),
            entry::<BladedDiscState>(),
            entry::<BladedDiscStateBatch>(),
            entry::<DiscSpeedCommand>(),
            entry::<ExcitationCommand>(),
            entry::<SimulationStats>(),
            entry::<SimulationEvent>(),
            entry::<Header>(),
            entry::<Float64>(),
            entry::<Clock>(),
            entry::<JointState>(),
            entry::<WrenchStamped>(),
            entry::<SimResult>(),
            entry::<SimulationState>(),
            entry::<SimulatorFeatures>(),
        ]
        .into_iter()
        .filter(|(ros, rust)| ros.rsplit('/').next() != Some(rust.as_str()))
        .collect()
    })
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

/// Like [`layout_errors`] for a struct whatever its Rust name (a service's request or
/// response: `ResetSimulationRequest` for `simulation_interfaces/ResetSimulation_Request`).
fn struct_layout_errors<T: for<'de> Deserialize<'de>>(
    ros: &str,
    defs: &BTreeMap<String, MsgDef>,
) -> Vec<String> {
    let (format, registry) = trace::<T>();
    let mut errors = Vec::new();
    match &format {
        Format::TypeName(rust_name) => {
            check_struct(ros, rust_name, &registry, defs, ros, &mut errors)
        }
        other => errors.push(format!("{ros}: Rust {other:?} is not a struct")),
    }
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
        let name = rust_struct_names().get(ros).map_or(name, String::as_str);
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
    let ros_names: Vec<&str> = def.members.iter().map(|(_, n)| n.as_str()).collect();
    let rust_names: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
    if ros_names != rust_names {
        errors.push(format!(
            "{path}: the fields of {ros} are {ros_names:?}, of Rust {rust_name} {rust_names:?}"
        ));
        return;
    }
    for ((ty, name), field) in def.members.iter().zip(fields) {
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

/// Every difference between service `S`'s request and response and their rosidl definitions.
fn service_errors<S: RosService>(defs: &BTreeMap<String, MsgDef>) -> Vec<String> {
    let base = format!("{}/{}", S::PACKAGE, S::NAME);
    [
        struct_layout_errors::<S::Request>(&format!("{base}_Request"), defs),
        struct_layout_errors::<S::Response>(&format!("{base}_Response"), defs),
    ]
    .concat()
}

/// Every difference between the constants of `def` and `rust` (`(name, value)`, all of type
/// `ty`); with `all`, `def` must have no constant but these.
fn constant_errors(def: &MsgDef, ty: &str, rust: &[(&str, u64)], all: bool) -> Vec<String> {
    let mut errors = Vec::new();
    let parsed: BTreeMap<&str, (&str, &Json)> = def
        .constants
        .iter()
        .map(|(ty, name, value)| (name.as_str(), (ty.as_str(), value)))
        .collect();
    for (name, value) in rust {
        match parsed.get(name) {
            None => errors.push(format!("{}: no constant {name}", def.full_name())),
            Some((t, v)) => {
                if *t != ty {
                    errors.push(format!(
                        "{}.{name}: type {t}, expected {ty}",
                        def.full_name()
                    ));
                }
                if v.as_u64() != Some(*value) {
                    errors.push(format!(
                        "{}.{name}: {v} in ROS, {value} in Rust",
                        def.full_name()
                    ));
                }
            }
        }
    }
    if all {
        let rust: BTreeSet<&str> = rust.iter().map(|(n, _)| *n).collect();
        for name in parsed.keys().filter(|n| !rust.contains(*n)) {
            errors.push(format!("{}.{name}: no Rust counterpart", def.full_name()));
        }
    }
    errors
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
    for def in defs.values() {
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
        BladedDiscState::NAME,
        BladedDiscStateBatch::NAME,
        DiscSpeedCommand::NAME,
        ExcitationCommand::NAME,
        SimulationEvent::NAME,
        SimulationStats::NAME,
    ]);
    assert_eq!(
        names, structs,
        "msg/*.msg and the message structs of src/node/msg.rs"
    );
}

/// Bags embed [`DEFINITIONS`]: ours must be the `msg/` files as they are, and every message
/// type the node uses must be there (the standard ones are parsed by rosidl through
/// [`standard_msgs`]).
#[test]
fn definitions_hold_our_msg_files_verbatim_and_every_type_the_node_uses() {
    let names: BTreeSet<&str> = DEFINITIONS.iter().map(|(n, _)| *n).collect();
    assert_eq!(
        names.len(),
        DEFINITIONS.len(),
        "a type twice in DEFINITIONS"
    );
    let ours: BTreeMap<&str, &str> = DEFINITIONS
        .iter()
        .filter_map(|(n, text)| Some((n.strip_prefix(&format!("{PACKAGE}/"))?, *text)))
        .collect();
    let files: BTreeMap<String, String> = msg_files()
        .iter()
        .map(|p| {
            (
                p.file_stem().unwrap().to_string_lossy().to_string(),
                std::fs::read_to_string(p).unwrap(),
            )
        })
        .collect();
    assert_eq!(
        ours.keys().copied().collect::<BTreeSet<_>>(),
        files.keys().map(String::as_str).collect::<BTreeSet<_>>(),
        "DEFINITIONS' {PACKAGE} entries and msg/*.msg"
    );
    for (name, text) in &files {
        assert!(
            ours[name.as_str()] == text,
            "DEFINITIONS {PACKAGE}/{name} is not msg/{name}.msg byte for byte"
        );
    }
    for ros in [
        ros_name::<BladeState>(),
        ros_name::<BladeStateBatch>(),
        ros_name::<BladedDiscState>(),
        ros_name::<BladedDiscStateBatch>(),
        ros_name::<DiscSpeedCommand>(),
        ros_name::<ExcitationCommand>(),
        ros_name::<SimulationEvent>(),
        ros_name::<SimulationStats>(),
        ros_name::<Header>(),
        ros_name::<Float64>(),
        ros_name::<Clock>(),
        ros_name::<JointState>(),
        ros_name::<WrenchStamped>(),
        "builtin_interfaces/Time".to_string(),
        "geometry_msgs/Vector3".to_string(),
        "geometry_msgs/Wrench".to_string(),
    ] {
        assert!(
            names.contains(ros.as_str()),
            "{ros} missing from DEFINITIONS"
        );
        assert!(msg::definition(&ros).is_some(), "msg::definition({ros:?})");
    }
}

#[test]
fn message_structs_have_the_fields_of_their_msg_files() {
    let defs = definitions();
    let errors: Vec<String> = [
        message_errors::<BladeState>(&defs),
        message_errors::<BladeStateBatch>(&defs),
        message_errors::<BladedDiscState>(&defs),
        message_errors::<BladedDiscStateBatch>(&defs),
        message_errors::<DiscSpeedCommand>(&defs),
        message_errors::<ExcitationCommand>(&defs),
        message_errors::<SimulationEvent>(&defs),
        message_errors::<SimulationStats>(&defs),
    ]
    .concat();
    assert!(errors.is_empty(), "{}", errors.join("\n"));
    for pkg in [
        BladeState::PACKAGE,
        BladeStateBatch::PACKAGE,
        BladedDiscState::PACKAGE,
        BladedDiscStateBatch::PACKAGE,
        DiscSpeedCommand::PACKAGE,
        ExcitationCommand::PACKAGE,
        SimulationEvent::PACKAGE,
        SimulationStats::PACKAGE,
    ] {
        assert_eq!(pkg, PACKAGE, "RosMessage::PACKAGE of our messages");
    }
}

/// The checks above and below must see a swapped field, a wrong width and a wrong nested type,
/// in messages and in service requests and responses.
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
        #[derive(Deserialize)]
        pub struct TriggerResponse {
            pub message: String,
            pub success: bool,
        }
        #[derive(Deserialize)]
        pub struct NoMember {}
        #[derive(Deserialize)]
        pub struct BoolMember {
            pub structure_needs_at_least_one_member: bool,
        }
        #[derive(Deserialize)]
        pub struct SimulatorFeatures {
            pub features: Vec<u8>,
            pub spawn_formats: Vec<String>,
            pub custom_info: String,
        }
        #[derive(Deserialize)]
        pub struct ResultResponse {
            pub result: u8,
        }
    }
    let defs = definitions_with_services();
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
        (
            struct_layout_errors::<wrong::TriggerResponse>("std_srvs/Trigger_Response", &defs),
            "the fields of std_srvs/Trigger_Response are [\"success\", \"message\"]",
        ),
        (
            struct_layout_errors::<wrong::NoMember>("std_srvs/Trigger_Request", &defs),
            "[\"structure_needs_at_least_one_member\"], of Rust NoMember []",
        ),
        (
            struct_layout_errors::<wrong::BoolMember>(
                "simulation_interfaces/GetSimulationState_Request",
                &defs,
            ),
            "structure_needs_at_least_one_member: ROS uint8 is U8, Rust has Bool",
        ),
        (
            layout_errors::<wrong::SimulatorFeatures>(
                "simulation_interfaces/SimulatorFeatures",
                &defs,
            ),
            "features[]: ROS uint16 is U16, Rust has U8",
        ),
        (
            struct_layout_errors::<wrong::ResultResponse>(
                "simulation_interfaces/StepSimulation_Response",
                &defs,
            ),
            "result: ROS simulation_interfaces/Result, Rust U8 (not TypeName(\"SimResult\"))",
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
    // The contact states of BladeState.msg and BladedDiscState.msg: ContactKind's.
    for (message, expected) in [
        (
            BladeState::NAME,
            [
                ("STICK", BladeState::STICK, ContactKind::Stick),
                ("SLIP", BladeState::SLIP, ContactKind::Slip),
                ("SEPARATED", BladeState::SEPARATED, ContactKind::Separated),
            ],
        ),
        (
            BladedDiscState::NAME,
            [
                ("STICK", BladedDiscState::STICK, ContactKind::Stick),
                ("SLIP", BladedDiscState::SLIP, ContactKind::Slip),
                (
                    "SEPARATED",
                    BladedDiscState::SEPARATED,
                    ContactKind::Separated,
                ),
            ],
        ),
    ] {
        let state = our_def(message);
        let constants: BTreeMap<&str, (&str, &Json)> = state
            .constants
            .iter()
            .map(|(ty, name, value)| (name.as_str(), (ty.as_str(), value)))
            .collect();
        assert_eq!(
            constants.keys().copied().collect::<BTreeSet<_>>(),
            expected.iter().map(|(n, ..)| *n).collect::<BTreeSet<_>>(),
            "constants of {message}.msg"
        );
        for (name, rust, kind) in expected {
            let (ty, value) = constants[name];
            assert_eq!(ty, "uint8", "{message}.{name}: the type of contact_state");
            assert_eq!(value.as_u64(), Some(rust as u64), "{message}.{name}");
            assert_eq!(
                kind as u8, rust,
                "ContactKind::{kind:?} and {message}::{name}"
            );
        }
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

    // SimulationEvent.msg: the Rust constants, and EventKind (what the runner emits).
    let event = our_def(SimulationEvent::NAME);
    let expected = [
        ("START", SimulationEvent::START, EventKind::Start),
        ("RESET", SimulationEvent::RESET, EventKind::Reset),
        (
            "DISC_SPEED",
            SimulationEvent::DISC_SPEED,
            EventKind::DiscSpeed,
        ),
        (
            "EXCITATION",
            SimulationEvent::EXCITATION,
            EventKind::Excitation,
        ),
        (
            "PARAMETERS",
            SimulationEvent::PARAMETERS,
            EventKind::Parameters,
        ),
        ("PAUSE", SimulationEvent::PAUSE, EventKind::Pause),
        ("RESUME", SimulationEvent::RESUME, EventKind::Resume),
    ];
    let rust: Vec<(&str, u64)> = expected
        .iter()
        .map(|(name, value, _)| (*name, u64::from(*value)))
        .collect();
    let errors = constant_errors(&event, "uint8", &rust, true);
    assert!(errors.is_empty(), "{}", errors.join("\n"));
    for (name, value, kind) in expected {
        assert_eq!(
            kind as u8, value,
            "EventKind::{kind:?} and SimulationEvent::{name}"
        );
    }
    for v in 0..=u8::MAX {
        let kind = expected.iter().find(|(_, x, _)| *x == v).map(|(.., k)| *k);
        assert_eq!(EventKind::from_u8(v), kind, "EventKind::from_u8({v})");
    }

    // No other message carries constants without a Rust counterpart checked here.
    for def in our_msgs() {
        if ![
            BladeState::NAME,
            BladedDiscState::NAME,
            ExcitationCommand::NAME,
            SimulationEvent::NAME,
        ]
        .contains(&def.name.as_str())
        {
            assert!(
                def.constants.is_empty(),
                "{}: constants {:?} not checked against Rust",
                def.path,
                def.constants
            );
        }
    }
}

/// The constant check must see a wrong value, a wrong type, a missing and an extra constant.
#[test]
fn the_constant_check_finds_wrong_missing_and_extra_constants() {
    let defs = definitions();
    let result = &defs["simulation_interfaces/Result"];
    let errors = constant_errors(
        result,
        "uint8",
        &[
            ("RESULT_FEATURE_UNSUPPORTED", 0),
            ("RESULT_OK", 2),
            ("RESULT_NOT_FOUND", 2),
            ("RESULT_INCORRECT_STATE", 3),
            ("RESULT_NO_SUCH", 9),
        ],
        true,
    );
    for expected in [
        "simulation_interfaces/Result.RESULT_OK: 1 in ROS, 2 in Rust",
        "simulation_interfaces/Result: no constant RESULT_NO_SUCH",
        "simulation_interfaces/Result.RESULT_OPERATION_FAILED: no Rust counterpart",
    ] {
        assert!(
            errors.iter().any(|e| e == expected),
            "expected {expected:?}, got {errors:?}"
        );
    }
    assert_eq!(errors.len(), 3, "{errors:?}");
    let errors = constant_errors(result, "uint16", &[("RESULT_OK", 1)], false);
    assert_eq!(
        errors,
        ["simulation_interfaces/Result.RESULT_OK: type uint8, expected uint16"]
    );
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
        layout_errors::<msg::Time>("builtin_interfaces/Time", &defs),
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
            SimulationEvent::type_name().dds_msg_type(),
            "blade_dynamics::msg::dds_::SimulationEvent_",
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
        (
            SimResult::type_name().dds_msg_type(),
            "simulation_interfaces::msg::dds_::Result_",
        ),
        (
            SimulationState::type_name().dds_msg_type(),
            "simulation_interfaces::msg::dds_::SimulationState_",
        ),
        (
            SimulatorFeatures::type_name().dds_msg_type(),
            "simulation_interfaces::msg::dds_::SimulatorFeatures_",
        ),
    ];
    for (got, expected) in names {
        assert_eq!(got, expected);
    }
}

// ---------------------------------------------------------------------------------------------
// Services.

#[test]
fn every_srv_definition_parses_with_the_ros2_idl_parser() {
    let defs = definitions_with_services();
    let mut empty = BTreeSet::new();
    for (pkg, name, _) in services() {
        for half in ["Request", "Response"] {
            let full = format!("{pkg}/{name}_{half}");
            let def = defs
                .get(&full)
                .unwrap_or_else(|| panic!("rosidl gave no {full}"));
            for (ty, _) in &def.members {
                let base = ty.trim_end_matches("[]");
                assert!(
                    primitive(base).is_some() || defs.contains_key(base),
                    "{}: field type {ty}: neither a primitive nor a type this test knows",
                    def.path
                );
            }
            if def.fields.is_empty() {
                // rosidl gives an empty structure one member (one byte on the wire).
                assert_eq!(
                    def.members,
                    [(
                        "uint8".to_string(),
                        "structure_needs_at_least_one_member".to_string()
                    )],
                    "{full}: the member of an empty structure"
                );
                empty.insert(full);
            }
        }
    }
    assert_eq!(
        empty,
        [
            "simulation_interfaces/GetSimulationState_Request",
            "simulation_interfaces/GetSimulatorFeatures_Request",
            "std_srvs/Trigger_Request",
        ]
        .map(String::from)
        .into(),
        "the services with an empty request"
    );
    let errors = [
        struct_layout_errors::<TriggerRequest>("std_srvs/Trigger_Request", &defs),
        struct_layout_errors::<GetSimulationStateRequest>(
            "simulation_interfaces/GetSimulationState_Request",
            &defs,
        ),
        struct_layout_errors::<GetSimulatorFeaturesRequest>(
            "simulation_interfaces/GetSimulatorFeatures_Request",
            &defs,
        ),
    ]
    .concat();
    assert!(errors.is_empty(), "{}", errors.join("\n"));
}

#[test]
fn service_requests_and_responses_have_the_fields_of_their_srv() {
    let defs = definitions_with_services();
    let errors: Vec<String> = [
        service_errors::<Trigger>(&defs),
        service_errors::<ResetSimulation>(&defs),
        service_errors::<StepSimulation>(&defs),
        service_errors::<GetSimulationState>(&defs),
        service_errors::<SetSimulationState>(&defs),
        service_errors::<GetSimulatorFeatures>(&defs),
        message_errors::<SimResult>(&defs),
        message_errors::<SimulationState>(&defs),
        message_errors::<SimulatorFeatures>(&defs),
    ]
    .concat();
    assert!(errors.is_empty(), "{}", errors.join("\n"));
    assert_eq!(Trigger::PACKAGE, "std_srvs");
    for pkg in [
        ResetSimulation::PACKAGE,
        StepSimulation::PACKAGE,
        GetSimulationState::PACKAGE,
        SetSimulationState::PACKAGE,
        GetSimulatorFeatures::PACKAGE,
        SimResult::PACKAGE,
        SimulationState::PACKAGE,
        SimulatorFeatures::PACKAGE,
    ] {
        assert_eq!(pkg, "simulation_interfaces");
    }
    // Every simulation_interfaces message the services use is defined, none more.
    let used: BTreeSet<String> = defs
        .values()
        .filter(|d| d.name.ends_with("_Request") || d.name.ends_with("_Response"))
        .flat_map(|d| d.members.iter())
        .filter(|(ty, _)| ty.contains('/'))
        .map(|(ty, _)| ty.trim_end_matches("[]").to_string())
        .collect();
    let given: BTreeSet<String> = SIMULATION_INTERFACES_MSGS
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    assert_eq!(
        used, given,
        "the service fields' types and SIMULATION_INTERFACES_MSGS"
    );
}

#[test]
fn service_constants_equal_the_rust_constants() {
    let defs = definitions_with_services();
    let def = |name: &str| {
        defs.get(name)
            .unwrap_or_else(|| panic!("no definition of {name}"))
    };
    let checked = [
        (
            "simulation_interfaces/Result",
            vec![
                (
                    "RESULT_FEATURE_UNSUPPORTED",
                    SimResult::RESULT_FEATURE_UNSUPPORTED,
                ),
                ("RESULT_OK", SimResult::RESULT_OK),
                ("RESULT_NOT_FOUND", SimResult::RESULT_NOT_FOUND),
                ("RESULT_INCORRECT_STATE", SimResult::RESULT_INCORRECT_STATE),
                (
                    "RESULT_OPERATION_FAILED",
                    SimResult::RESULT_OPERATION_FAILED,
                ),
            ],
            true,
        ),
        (
            "simulation_interfaces/SimulationState",
            vec![
                ("STATE_STOPPED", SimulationState::STATE_STOPPED),
                ("STATE_PLAYING", SimulationState::STATE_PLAYING),
                ("STATE_PAUSED", SimulationState::STATE_PAUSED),
                ("STATE_QUITTING", SimulationState::STATE_QUITTING),
                ("STATE_NO_WORLD", SimulationState::STATE_NO_WORLD),
                ("STATE_LOADING_WORLD", SimulationState::STATE_LOADING_WORLD),
            ],
            true,
        ),
        // Rust has the features this simulator can report, not the whole list.
        (
            "simulation_interfaces/SimulatorFeatures",
            vec![
                ("SIMULATION_RESET", SimulatorFeatures::SIMULATION_RESET),
                (
                    "SIMULATION_RESET_TIME",
                    SimulatorFeatures::SIMULATION_RESET_TIME,
                ),
                (
                    "SIMULATION_RESET_STATE",
                    SimulatorFeatures::SIMULATION_RESET_STATE,
                ),
                (
                    "SIMULATION_STATE_GETTING",
                    SimulatorFeatures::SIMULATION_STATE_GETTING,
                ),
                (
                    "SIMULATION_STATE_SETTING",
                    SimulatorFeatures::SIMULATION_STATE_SETTING,
                ),
                (
                    "SIMULATION_STATE_PAUSE",
                    SimulatorFeatures::SIMULATION_STATE_PAUSE,
                ),
                (
                    "STEP_SIMULATION_SINGLE",
                    SimulatorFeatures::STEP_SIMULATION_SINGLE,
                ),
                (
                    "STEP_SIMULATION_MULTIPLE",
                    SimulatorFeatures::STEP_SIMULATION_MULTIPLE,
                ),
            ],
            false,
        ),
        (
            "simulation_interfaces/ResetSimulation_Request",
            vec![
                ("SCOPE_DEFAULT", ResetSimulationRequest::SCOPE_DEFAULT),
                ("SCOPE_TIME", ResetSimulationRequest::SCOPE_TIME),
                ("SCOPE_STATE", ResetSimulationRequest::SCOPE_STATE),
                ("SCOPE_SPAWNED", ResetSimulationRequest::SCOPE_SPAWNED),
                ("SCOPE_ALL", ResetSimulationRequest::SCOPE_ALL),
            ],
            true,
        ),
        (
            "simulation_interfaces/SetSimulationState_Response",
            vec![
                (
                    "ALREADY_IN_TARGET_STATE",
                    SetSimulationStateResponse::ALREADY_IN_TARGET_STATE,
                ),
                (
                    "STATE_TRANSITION_ERROR",
                    SetSimulationStateResponse::STATE_TRANSITION_ERROR,
                ),
                (
                    "INCORRECT_TRANSITION",
                    SetSimulationStateResponse::INCORRECT_TRANSITION,
                ),
            ],
            true,
        ),
    ];
    let mut errors = Vec::new();
    for (name, rust, all) in &checked {
        let rust: Vec<(&str, u64)> = rust.iter().map(|(n, v)| (*n, u64::from(*v))).collect();
        errors.extend(constant_errors(def(name), "uint8", &rust, *all));
    }
    assert!(errors.is_empty(), "{}", errors.join("\n"));

    // No other service or simulation_interfaces definition carries constants.
    let names: BTreeSet<&str> = checked.iter().map(|(n, ..)| *n).collect();
    for (name, d) in &defs {
        if d.package != PACKAGE && !names.contains(name.as_str()) {
            assert!(
                d.constants.is_empty(),
                "{}: constants {:?} not checked against Rust",
                d.path,
                d.constants
            );
        }
    }
}

#[test]
fn service_dds_type_names_are_pkg_srv_dds_type_request_and_response() {
    /// ros2-client 0.12.1 builds the DDS names of a service's topics types in
    /// `ServiceTypeName::dds_request_type()` / `dds_response_type()`, which are `pub(crate)`:
    /// a test cannot call them. They are `{package}::{prefix}::dds_::{name}_Request_` and
    /// `..._Response_`, prefix `srv`: that rule is applied here to what the public accessors
    /// give, and the prefix is read from the `Debug` form.
    fn names<S: RosService>() -> (String, String, String) {
        let t = S::type_name();
        let (pkg, name) = (t.package_name(), t.type_name());
        (
            format!("{pkg}::srv::dds_::{name}_Request_"),
            format!("{pkg}::srv::dds_::{name}_Response_"),
            format!("{t:?}"),
        )
    }
    let expected = [
        (
            names::<Trigger>(),
            "std_srvs::srv::dds_::Trigger_Request_",
            "std_srvs::srv::dds_::Trigger_Response_",
        ),
        (
            names::<ResetSimulation>(),
            "simulation_interfaces::srv::dds_::ResetSimulation_Request_",
            "simulation_interfaces::srv::dds_::ResetSimulation_Response_",
        ),
        (
            names::<StepSimulation>(),
            "simulation_interfaces::srv::dds_::StepSimulation_Request_",
            "simulation_interfaces::srv::dds_::StepSimulation_Response_",
        ),
        (
            names::<GetSimulationState>(),
            "simulation_interfaces::srv::dds_::GetSimulationState_Request_",
            "simulation_interfaces::srv::dds_::GetSimulationState_Response_",
        ),
        (
            names::<SetSimulationState>(),
            "simulation_interfaces::srv::dds_::SetSimulationState_Request_",
            "simulation_interfaces::srv::dds_::SetSimulationState_Response_",
        ),
        (
            names::<GetSimulatorFeatures>(),
            "simulation_interfaces::srv::dds_::GetSimulatorFeatures_Request_",
            "simulation_interfaces::srv::dds_::GetSimulatorFeatures_Response_",
        ),
    ];
    assert_eq!(expected.len(), services().len());
    let defs = definitions_with_services();
    for ((request, response, debug), expected_request, expected_response) in expected {
        assert_eq!(request, expected_request);
        assert_eq!(response, expected_response);
        assert!(
            debug.contains("prefix: \"srv\""),
            "ros2-client's ServiceTypeName {debug}: not the srv prefix"
        );
        // rosidl's names of the two halves, in DDS form.
        for dds in [expected_request, expected_response] {
            let (pkg, rest) = dds.split_once("::srv::dds_::").unwrap();
            let ros = format!("{pkg}/{}", rest.trim_end_matches('_'));
            assert!(defs.contains_key(&ros), "{dds}: rosidl has no {ros}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The definitions bags embed.

/// What separates the blocks of a `ros2msg` schema (rosbag2: a newline, 80 `=`, a newline).
fn schema_separator() -> String {
    format!("\n{}\n", "=".repeat(80))
}

/// The blocks of the `ros2msg` schema of `root`: `(pkg/Name, text)`, the root first.
fn schema_blocks(root: &str, schema: &str) -> Result<Vec<(String, String)>, String> {
    let separator = schema_separator();
    let mut parts = schema.split(separator.as_str());
    let mut blocks = vec![(root.to_string(), parts.next().unwrap_or("").to_string())];
    for part in parts {
        let (header, text) = part.split_once('\n').unwrap_or((part, ""));
        let name = header.strip_prefix("MSG: ").ok_or_else(|| {
            format!("{root} schema: block header {header:?}, not `MSG: pkg/Name`")
        })?;
        blocks.push((name.to_string(), text.to_string()));
    }
    Ok(blocks)
}

/// `pkg/Name` of a message field type (`pkg/Name[]`, `pkg/Name[3]` ...), or `None` for a
/// primitive.
fn message_type(ty: &str) -> Option<&str> {
    let base = ty.split('[').next().unwrap_or(ty);
    base.contains('/').then_some(base)
}

/// The answers of the `rosbags` package on `(pkg/Name, schema)` (see [`ROSBAGS_TYPES`]).
fn rosbags_types(schemas: &[(String, String)]) -> Vec<Json> {
    let install = "pip install rosbags (for the python3 first on PATH; .ci/run does this)";
    let cache = tempfile::tempdir().unwrap();
    let input = serde_json::to_vec(schemas).unwrap();
    let out = run_python(PATH_PYTHON, ROSBAGS_TYPES, &[], &input, cache.path())
        .unwrap_or_else(|e| panic!("cannot run {PATH_PYTHON}: {e}; {install}"));
    if out.status.code() == Some(3) {
        panic!(
            "the rosbags package is not importable ({}): {install}",
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let answers: Vec<Json> = serde_json::from_value(stdout_json(&out, "rosbags")).unwrap();
    assert_eq!(
        answers.len(),
        schemas.len(),
        "rosbags: one answer per schema"
    );
    answers
}

/// Every fault of each `ros2msg` schema `(pkg/Name, schema)`: a block rosidl refuses, a type
/// used but not defined, defined twice or not used, and any difference between how rosbags
/// and rosidl read it.
fn schema_errors(schemas: &[(String, String)]) -> Vec<Vec<String>> {
    let mut errors = vec![Vec::new(); schemas.len()];
    let blocks: Vec<Vec<(String, String)>> = schemas
        .iter()
        .zip(&mut errors)
        .map(|((root, schema), errors)| {
            schema_blocks(root, schema).unwrap_or_else(|e| {
                errors.push(e);
                Vec::new()
            })
        })
        .collect();
    let texts: Vec<(String, String, String)> = schemas
        .iter()
        .zip(&blocks)
        .flat_map(|((root, _), blocks)| {
            blocks.iter().enumerate().map(move |(i, (name, text))| {
                (
                    name.clone(),
                    text.clone(),
                    format!("{root} schema, block {i} ({name})"),
                )
            })
        })
        .collect();
    let mut parsed = parse_msg_texts(&texts).into_iter();
    let rosbags = rosbags_types(schemas);
    for (((root, _), blocks), (errors, rosbags)) in schemas
        .iter()
        .zip(&blocks)
        .zip(errors.iter_mut().zip(&rosbags))
    {
        let defs: Vec<MsgDef> = parsed.by_ref().take(blocks.len()).collect();
        let mut count = BTreeMap::<String, usize>::new();
        for def in &defs {
            if let Some(e) = &def.error {
                errors.push(format!("{}: rosidl: {e}", def.path));
            }
            *count.entry(def.full_name()).or_default() += 1;
        }
        for (name, n) in count.iter().filter(|(_, n)| **n > 1) {
            errors.push(format!("{root} schema: {name} defined {n} times"));
        }
        let defined: BTreeSet<&str> = count.keys().map(String::as_str).collect();
        let used: BTreeSet<&str> = defs
            .iter()
            .flat_map(|d| d.fields.iter().filter_map(|(ty, _)| message_type(ty)))
            .collect();
        for name in used.difference(&defined) {
            errors.push(format!("{root} schema: {name} used but not defined"));
        }
        for name in defined.difference(&used).filter(|n| **n != root) {
            errors.push(format!("{root} schema: {name} defined but not used"));
        }

        // rosbags reads the same types, fields and constants, and resolves every type used.
        if let Some(e) = rosbags.get("error") {
            errors.push(format!("{root} schema: rosbags: {e}"));
            continue;
        }
        let types = rosbags["types"].as_object().unwrap();
        let found: BTreeSet<&str> = types.keys().map(String::as_str).collect();
        if found != defined {
            errors.push(format!(
                "{root} schema: rosbags defines {found:?}, rosidl {defined:?}"
            ));
        }
        for def in defs.iter().filter(|d| d.error.is_none()) {
            let Some(t) = types.get(&def.full_name()) else {
                continue;
            };
            let fields: Vec<(String, String)> =
                serde_json::from_value(t["fields"].clone()).unwrap();
            let ros: Vec<(String, String)> = def
                .fields
                .iter()
                .map(|(ty, name)| (name.clone(), ty.clone()))
                .collect();
            if fields != ros {
                errors.push(format!(
                    "{}: rosbags reads the fields {fields:?}, rosidl {ros:?}",
                    def.path
                ));
            }
            let constants: Vec<(String, Json)> =
                serde_json::from_value(t["constants"].clone()).unwrap();
            let ros: Vec<(String, Json)> = def
                .constants
                .iter()
                .map(|(_, name, value)| (name.clone(), value.clone()))
                .collect();
            if constants != ros {
                errors.push(format!(
                    "{}: rosbags reads the constants {constants:?}, rosidl {ros:?}",
                    def.path
                ));
            }
            for (name, ty) in &fields {
                if let Some(ty) = message_type(ty).filter(|ty| !types.contains_key(*ty)) {
                    errors.push(format!(
                        "{root} schema: rosbags cannot resolve {ty} ({}.{name})",
                        def.full_name()
                    ));
                }
            }
        }
    }
    errors
}

/// The schema of every type on a published topic, as the recorder embeds it.
fn published_schemas() -> Vec<(String, String)> {
    let types: BTreeSet<&str> = PUBLISHED.iter().map(|t| t.type_name).collect();
    types
        .into_iter()
        .map(|name| {
            let schema = concatenated_definition(name)
                .unwrap_or_else(|| panic!("concatenated_definition({name:?}): None"));
            (name.to_string(), schema)
        })
        .collect()
}

#[test]
fn bag_schemas_of_published_types_parse_with_rosidl_and_rosbags() {
    assert_eq!(DEFINITION_SEPARATOR, &schema_separator()[1..]);
    let schemas = published_schemas();
    assert!(schemas.len() >= 7, "{} published types", schemas.len());
    let errors: Vec<String> = schema_errors(&schemas).concat();
    assert!(errors.is_empty(), "{}", errors.join("\n"));
    for (name, schema) in &schemas {
        let blocks = schema_blocks(name, schema).unwrap();
        assert_eq!(
            blocks[0].1,
            msg::definition(name).unwrap(),
            "{name}: the schema starts with its own definition"
        );
        // Dependencies depth first, in sorted order, as rosbag2 writes them.
        let mut expected = Vec::new();
        fn visit(name: &str, defs: &BTreeMap<String, MsgDef>, out: &mut Vec<String>) {
            let mut used: Vec<&str> = defs[name]
                .fields
                .iter()
                .filter_map(|(ty, _)| message_type(ty))
                .collect();
            used.sort();
            for dep in used {
                if !out.iter().any(|d| d == dep) {
                    out.push(dep.to_string());
                    visit(dep, defs, out);
                }
            }
        }
        let defs = definitions();
        expected.push(name.clone());
        visit(name, &defs, &mut expected);
        let order: Vec<String> = blocks.into_iter().map(|(n, _)| n).collect();
        assert_eq!(order, expected, "{name}: the order of the schema's blocks");
    }
}

/// The schema check must see a missing, a doubled and an unused block, and one rosidl refuses.
#[test]
fn the_schema_check_finds_missing_doubled_unused_and_bad_blocks() {
    let root = "geometry_msgs/WrenchStamped".to_string();
    let schema = concatenated_definition(&root).unwrap();
    let separator = schema_separator();
    let parts: Vec<&str> = schema.split(separator.as_str()).collect();
    let join = |parts: &[&str]| parts.join(separator.as_str());
    let vector3 = parts
        .iter()
        .position(|p| p.starts_with("MSG: geometry_msgs/Vector3\n"))
        .expect("a Vector3 block");
    let header = parts
        .iter()
        .find(|p| p.starts_with("MSG: std_msgs/Header\n"))
        .expect("a Header block");
    let without: Vec<&str> = parts
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != vector3)
        .map(|(_, p)| *p)
        .collect();
    let float64 = "MSG: std_msgs/Float64\nfloat64 data\n";
    let bad = parts[vector3].replace("float64 x\n", "float64\n");
    let mut with_bad = parts.clone();
    with_bad[vector3] = &bad;
    let cases = [
        (
            join(&without),
            vec![
                "geometry_msgs/Vector3 used but not defined",
                "rosbags cannot resolve geometry_msgs/Vector3",
            ],
        ),
        (
            join(&[&parts[..], &[header]].concat()),
            vec!["std_msgs/Header defined 2 times"],
        ),
        (
            join(&[&parts[..], &[float64]].concat()),
            vec!["std_msgs/Float64 defined but not used"],
        ),
        (join(&with_bad), vec!["(geometry_msgs/Vector3): rosidl: "]),
        (
            schema.replace("\nMSG: ", "\nMESSAGE: "),
            vec!["not `MSG: pkg/Name`"],
        ),
    ];
    let schemas: Vec<(String, String)> = cases
        .iter()
        .map(|(schema, _)| (root.clone(), schema.clone()))
        .chain([(root.clone(), schema.clone())])
        .collect();
    let mut errors = schema_errors(&schemas);
    assert!(
        errors.pop().unwrap().is_empty(),
        "the unchanged schema has no error"
    );
    for ((_, expected), errors) in cases.iter().zip(errors) {
        for expected in expected {
            assert!(
                errors.iter().any(|e| e.contains(expected)),
                "expected an error containing {expected:?}, got {errors:?}"
            );
        }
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
    for topic in PUBLISHED {
        let (pkg, _) = topic.type_name.split_once('/').unwrap();
        assert!(
            pkg == PACKAGE || has(&el, "depend", pkg) || has(&el, "exec_depend", pkg),
            "package.xml: <exec_depend>{pkg}</exec_depend> (the type of topic {})",
            topic.name
        );
    }
    // Packages of the services the node serves: `ros2 service call` needs them installed.
    let served: BTreeSet<&str> = services().iter().map(|(pkg, ..)| *pkg).collect();
    assert_eq!(
        served,
        BTreeSet::from(["simulation_interfaces", "std_srvs"]),
        "the packages of the services"
    );
    for pkg in served {
        assert!(
            has(&el, "exec_depend", pkg),
            "package.xml: <exec_depend>{pkg}</exec_depend> (a service type)"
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
        let spec = Configuration::spec(name)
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
