//! Configuration through the library API: the paper's parameters file, the ROS 2 parameters
//! file format, and every kind of bad input, each rejected with an error that names the
//! parameter, the value and what is allowed.

use blade_dynamics::config::{ConfigError, ConfigErrors, Param, ParameterSet, Value};
use blade_dynamics::settings::Configuration;
use std::collections::BTreeSet;

const NODE: &str = "/blade_node";
const SOURCE: &str = "test.yaml";

fn paper_yaml() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/config/paper.yaml");
    std::fs::read_to_string(path).expect("config/paper.yaml is readable")
}

/// A parameters file for `/**` whose `ros__parameters:` body is `body` (indented by 4).
fn file(body: &str) -> String {
    let mut s = String::from("/**:\n  ros__parameters:\n");
    for line in body.lines() {
        s.push_str("    ");
        s.push_str(line);
        s.push('\n');
    }
    s
}

fn load(text: &str) -> Result<Configuration, ConfigErrors> {
    Configuration::default().with_yaml(text, SOURCE, NODE)
}

/// The errors of a file that must be rejected.
fn load_errors(text: &str) -> Vec<ConfigError> {
    match load(text) {
        Ok(p) => panic!("accepted:\n{text}\nas {p:?}"),
        Err(errors) => {
            let errors = errors.into_vec();
            assert!(!errors.is_empty(), "an Err without errors");
            errors
        }
    }
}

/// The single error of a file that must be rejected.
fn load_error(text: &str) -> ConfigError {
    let errors = load_errors(text);
    assert_eq!(
        errors.len(),
        1,
        "expected one error for\n{text}\ngot {errors:#?}"
    );
    errors.into_iter().next().unwrap()
}

/// The single error of setting `values` on the defaults.
fn values_error(values: &[(&str, Value)]) -> ConfigError {
    match Configuration::default().with_values(values.iter().map(|(n, v)| (*n, v))) {
        Ok(p) => panic!("accepted {values:?} as {p:?}"),
        Err(errors) => {
            let errors = errors.into_vec();
            assert_eq!(
                errors.len(),
                1,
                "expected one error for {values:?}: {errors:#?}"
            );
            errors.into_iter().next().unwrap()
        }
    }
}

/// The single error of the node's publishing rules after setting `values` on the defaults
/// (which the rules of a run accept).
fn publishing_error(values: &[(&str, Value)]) -> ConfigError {
    let p = Configuration::default()
        .with_values(values.iter().map(|(n, v)| (*n, v)))
        .unwrap_or_else(|e| panic!("{values:?} refused as a run: {e}"));
    match p.validate_publishing() {
        Ok(()) => panic!("the node accepts {values:?}"),
        Err(errors) => {
            let errors = errors.into_vec();
            assert_eq!(errors.len(), 1, "{errors:#?}");
            errors.into_iter().next().unwrap()
        }
    }
}

/// The node's rules (rates against the step, the batch period, slow motion) hold for the node
/// and a recording, not for an offline run that publishes nothing.
#[test]
fn the_node_rules_apply_to_the_node_only() {
    for (name, value, allowed) in [
        (
            "publish_rate",
            Value::Double(1e6),
            "at most 1 / integration.step",
        ),
        (
            "batch.sample_rate",
            Value::Double(1e6),
            "at most 1 / integration.step",
        ),
        (
            "batch.period",
            Value::Double(1e-6),
            "at least one sample period",
        ),
    ] {
        let e = publishing_error(&[(name, value)]);
        assert_mentions(&e, &[name, allowed]);
    }
    // Batches off: their rules do not apply.
    let p = Configuration::default()
        .with_values([
            ("batch.enabled", &Value::Bool(false)),
            ("batch.sample_rate", &Value::Double(1e6)),
        ])
        .unwrap();
    p.validate_for_node().unwrap();
}

fn assert_mentions(e: &ConfigError, parts: &[&str]) {
    let message = e.to_string();
    for part in parts {
        assert!(
            message.contains(part),
            "message `{message}` does not mention `{part}`"
        );
    }
}

/// Asserts `e` is an `InvalidParameter` for `name` with `value` (as displayed) and an
/// `allowed` that contains `allowed`, and that the message says all three.
fn assert_invalid(e: &ConfigError, name: &str, value: &str, allowed: &str) {
    match e {
        ConfigError::InvalidParameter {
            name: n,
            value: v,
            allowed: a,
        } => {
            assert_eq!(n, name, "{e}");
            assert_eq!(v, value, "{e}");
            assert!(a.contains(allowed), "allowed `{a}` lacks `{allowed}`");
        }
        other => panic!("expected InvalidParameter for {name}, got {other:?}"),
    }
    assert_mentions(e, &[name, value, allowed]);
}

fn assert_wrong_type(e: &ConfigError, name: &str, found: &str, value: &str, expected: &str) {
    match e {
        ConfigError::WrongType {
            name: n,
            found: f,
            value: v,
            expected: x,
        } => {
            assert_eq!(n, name, "{e}");
            assert_eq!(*f, found, "{e}");
            assert_eq!(v, value, "{e}");
            assert_eq!(*x, expected, "{e}");
        }
        other => panic!("expected WrongType for {name}, got {other:?}"),
    }
    assert_mentions(e, &[name, found, value, expected]);
}

fn assert_file_error(e: &ConfigError, parts: &[&str]) {
    match e {
        ConfigError::File { source_name, .. } => assert_eq!(source_name, SOURCE),
        other => panic!("expected a File error, got {other:?}"),
    }
    assert_mentions(e, parts);
}

// ---------------------------------------------------------------------------------------------
// The paper's file and round trips

#[test]
fn paper_yaml_is_the_default_configuration() {
    let text = paper_yaml();
    let p = Configuration::default()
        .with_yaml(&text, "config/paper.yaml", "/blade_node")
        .unwrap_or_else(|e| panic!("config/paper.yaml rejected:\n{e}"));
    assert_eq!(p, Configuration::default());

    // Read onto a different base, the file must still give the defaults: it sets everything.
    let other = Configuration::default()
        .with_values([
            ("blade.mass", &Value::Double(0.7)),
            ("contact.coriolis", &Value::Bool(false)),
            ("excitation.phase", &Value::String("integrated".into())),
            ("integration.output_every", &Value::Integer(3)),
        ])
        .unwrap();
    assert_eq!(
        other
            .with_yaml(&text, "config/paper.yaml", "/blade_node")
            .unwrap(),
        Configuration::default()
    );
}

#[test]
fn paper_yaml_lists_every_parameter_once_with_its_type_unit_and_source() {
    let text = paper_yaml();
    let pairs = blade_dynamics::config::yaml::parse(&text, "config/paper.yaml", NODE).unwrap();
    let given: Vec<&str> = pairs.iter().map(|(n, _)| n.as_str()).collect();
    let table: Vec<&str> = Configuration::params().map(|s| s.name).collect();
    assert_eq!(
        given, table,
        "paper.yaml must list the parameters in table order"
    );
    for (name, value) in &pairs {
        let spec = Configuration::spec(name).unwrap();
        // ROS 2 does not convert integer to double for a declared parameter: 1.0, not 1.
        assert_eq!(
            value.type_name(),
            spec.type_name,
            "{name} is written as {value}"
        );
    }
    // Every parameter line has a trailing comment with the table's unit and a source.
    let mut seen = 0;
    let mut group = "";
    for line in text.lines() {
        let (key, comment) = line.split_once('#').unwrap_or((line, ""));
        if let Some(g) = key
            .trim_end()
            .strip_prefix("    ")
            .and_then(|k| k.strip_suffix(':'))
            && !g.starts_with(' ')
        {
            group = g;
        }
        // Top-level parameters (the node's `real_time_factor`, ...) sit at four spaces with a
        // value; grouped ones at six.
        let name = if let Some(entry) = key.strip_prefix("      ") {
            format!("{group}.{}", entry.split_once(':').unwrap().0)
        } else if let Some(entry) = key
            .strip_prefix("    ")
            .filter(|e| !e.starts_with(' ') && !e.trim_end().ends_with(':'))
        {
            entry.split_once(':').unwrap().0.to_string()
        } else {
            continue;
        };
        let spec = Configuration::spec(&name)
            .unwrap_or_else(|| panic!("line `{line}` is not a parameter ({name})"));
        let comment = comment.trim();
        assert!(
            comment.starts_with(&format!("[{}]", spec.unit)),
            "{}: comment `{comment}` does not start with the unit [{}]",
            spec.name,
            spec.unit
        );
        assert!(
            ["Table", "eq.", "Section", "not in the paper"]
                .iter()
                .any(|s| comment.contains(s)),
            "{}: comment `{comment}` gives no source",
            spec.name
        );
        seen += 1;
    }
    assert_eq!(seen, Configuration::params().count());
    assert!(text.contains("blade_sim run --params config/paper.yaml"));
}

#[test]
fn to_yaml_reads_back_to_the_same_parameters() {
    let defaults = Configuration::default();
    let text = defaults.to_yaml("/**");
    assert_eq!(load(&text).unwrap(), defaults, "{text}");

    let changed = defaults
        .with_values([
            ("blade.mass", &Value::Double(0.123_456_789_012_345_67)),
            ("blade.stiffness", &Value::Double(3.3e5)),
            ("damper.equivalent_mass", &Value::Double(0.089)),
            ("damper.mass", &Value::Double(0.08)),
            ("contact.friction_coefficient", &Value::Double(0.0)),
            ("contact.coriolis", &Value::Bool(false)),
            ("disc.profile", &Value::String("constant".into())),
            ("disc.speed", &Value::Double(1_234.567_890_123)),
            ("excitation.amplitude", &Value::Double(612.5)),
            ("excitation.phase", &Value::String("integrated".into())),
            ("excitation.engine_order", &Value::Integer(3)),
            ("integration.step", &Value::Double(2.5e-6)),
            ("integration.event_tolerance", &Value::Double(1e-14)),
            ("integration.output_every", &Value::Integer(7)),
            ("simulation.duration", &Value::Double(0.25)),
            ("simulation.baseline", &Value::Bool(false)),
        ])
        .unwrap();
    assert_ne!(changed, defaults);
    let text = changed.to_yaml("/**");
    assert_eq!(load(&text).unwrap(), changed, "{text}");
    // Onto a base that differs in everything changed: the text alone determines the result.
    assert_eq!(
        changed
            .with_yaml(&defaults.to_yaml("/**"), SOURCE, NODE)
            .unwrap(),
        defaults
    );
    // A node-specific section key works too.
    assert_eq!(load(&changed.to_yaml("blade_node")).unwrap(), changed);
}

// ---------------------------------------------------------------------------------------------
// Sections, keys and file-level errors

#[test]
fn sections_for_every_node_and_for_this_node_apply() {
    for key in ["/**", "blade_node", "/blade_node", "/**/blade_node"] {
        let text = format!("{key}:\n  ros__parameters:\n    blade:\n      mass: 0.6\n");
        let p = load(&text).unwrap_or_else(|e| panic!("section `{key}` rejected: {e}"));
        let mut expected = Configuration::default();
        expected.physics.blade.mass = 0.6;
        assert_eq!(p, expected, "section `{key}`");
    }
}

#[test]
fn later_sections_override_earlier_ones_and_other_nodes_are_ignored() {
    let text = "\
/**:
  ros__parameters:
    blade:
      mass: 0.6
      damping: 2.0
other_node:
  ros__parameters:
    blade:
      mass: 0.1
blade_node:
  ros__parameters:
    blade:
      mass: 0.7
";
    let p = load(text).unwrap();
    assert_eq!(p.physics.blade.mass, 0.7);
    assert_eq!(p.physics.blade.damping, 2.0);
}

#[test]
fn a_file_only_for_other_nodes_is_a_file_error_naming_the_sections() {
    let text = "\
other_node:
  ros__parameters:
    blade:
      mass: 0.6
/ns/blade_node:
  ros__parameters:
    blade:
      mass: 0.6
";
    let e = load_error(text);
    assert_file_error(
        &e,
        &[SOURCE, "/blade_node", "other_node", "/ns/blade_node", "/**"],
    );
}

#[test]
fn dotted_keys_work_like_nested_ones() {
    let dotted = load(&file(
        "blade.mass: 0.6\ncontact.coriolis: false\nexcitation.phase: integrated",
    ))
    .unwrap();
    let nested = load(&file(
        "blade:\n  mass: 0.6\ncontact:\n  coriolis: false\nexcitation:\n  phase: integrated",
    ))
    .unwrap();
    let mut expected = Configuration::default();
    expected.physics.blade.mass = 0.6;
    expected.physics.contact.coriolis = false;
    expected.physics.excitation.phase = blade_dynamics::model::PhaseForm::Integrated;
    assert_eq!(dotted, expected);
    assert_eq!(nested, expected);
    // Mixed: a dotted key inside a group.
    let mixed = load(&file("blade:\n  mass: 0.6\ncontact.coriolis: false")).unwrap();
    assert_eq!(mixed.physics.blade.mass, 0.6);
    assert!(!mixed.physics.contact.coriolis);
}

#[test]
fn an_integer_is_accepted_for_a_double() {
    let p = load(&file("blade:\n  stiffness: 500000")).unwrap();
    assert_eq!(p.physics.blade.stiffness, 5.0e5);
}

#[test]
fn invalid_yaml_is_a_file_error() {
    let e = load_error("/**:\n  ros__parameters:\n    blade: [0.5, \n");
    assert_file_error(&e, &[SOURCE, "not valid YAML"]);

    let e =
        load_error("/**:\n  ros__parameters:\n    blade:\n      mass: 0.5\n     stiffness: 1\n");
    assert_file_error(&e, &[SOURCE, "not valid YAML"]);

    let e = load_error("just a string\n");
    assert_file_error(&e, &[SOURCE, "ros__parameters"]);

    let e = load_error("/**:\n  blade:\n    mass: 0.5\n");
    assert_file_error(&e, &[SOURCE, "/**", "ros__parameters"]);
}

#[test]
fn a_list_or_an_empty_value_is_a_wrong_type() {
    // A list of numbers is a double_array (disc.stiffness_deviations), not a double.
    let e = load_error(&file("blade:\n  mass: [0.5, 0.6]"));
    assert!(
        matches!(&e, ConfigError::WrongType { name, found: "double_array", .. } if name == "blade.mass"),
        "{e:?}"
    );
    let e = load_error(&file("blade:\n  mass:"));
    assert!(
        matches!(&e, ConfigError::WrongType { name, found: "null", .. } if name == "blade.mass"),
        "{e:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// Values a single parameter rejects

#[test]
fn nan_and_infinities_are_rejected_by_name() {
    for (text, shown) in [
        (".nan", "NaN"),
        (".NaN", "NaN"),
        (".inf", "inf"),
        (".Inf", "inf"),
        ("+.inf", "inf"),
        ("+.Inf", "inf"),
        ("+.INF", "inf"),
        ("-.inf", "-inf"),
        ("-.INF", "-inf"),
    ] {
        let e = load_error(&file(&format!("blade:\n  mass: {text}")));
        assert_invalid(&e, "blade.mass", shown, "a finite number > 0");
        let e = load_error(&file(&format!("blade.damping: {text}")));
        assert_invalid(&e, "blade.damping", shown, "a finite number in [0, 1e10]");
    }
    let e = values_error(&[("contact.stiffness", Value::Double(f64::NAN))]);
    assert_invalid(&e, "contact.stiffness", "NaN", "a finite number > 0");
    let e = values_error(&[("disc.speed", Value::Double(f64::INFINITY))]);
    assert_invalid(&e, "disc.speed", "inf", "a finite number >= 0");
}

#[test]
fn masses_and_stiffnesses_must_be_positive() {
    let names = [
        "blade.mass",
        "blade.stiffness",
        "damper.equivalent_mass",
        "damper.mass",
        "damper.stiffness",
        "contact.stiffness",
    ];
    for name in names {
        for (value, shown) in [(0.0, "0.0"), (-1.0, "-1.0"), (-1e-9, "-1e-9")] {
            let e = values_error(&[(name, Value::Double(value))]);
            assert_invalid(&e, name, shown, "a finite number > 0");
        }
        // The same from a file, given as an integer.
        let (group, field) = name.split_once('.').unwrap();
        let e = load_error(&file(&format!("{group}:\n  {field}: 0")));
        assert_invalid(&e, name, "0", "> 0");
    }
}

#[test]
fn damping_and_friction_must_not_be_negative() {
    for name in [
        "blade.damping",
        "damper.damping",
        "contact.friction_coefficient",
    ] {
        let e = values_error(&[(name, Value::Double(-0.5))]);
        assert_invalid(&e, name, "-0.5", "a finite number in [0, 1e");
        // Zero is allowed: no damping, or a frictionless contact.
        let p = Configuration::default()
            .with_values([(name, &Value::Double(0.0))])
            .unwrap();
        assert_eq!(p.get(name).unwrap(), Value::Double(0.0));
    }
    let e = load_error(&file("contact:\n  friction_coefficient: -0.1"));
    assert_invalid(&e, "contact.friction_coefficient", "-0.1", "[0, 1e6]");
}

#[test]
fn damper_mass_must_be_below_the_equivalent_mass() {
    // m3 = m2
    let e = values_error(&[("damper.mass", Value::Double(0.059))]);
    assert_invalid(&e, "damper.mass", "0.059", "damper.equivalent_mass");
    assert_mentions(&e, &["below", "m2 = 0.059"]);
    // m3 > m2
    let e = load_error(&file("damper:\n  mass: 0.07"));
    assert_invalid(&e, "damper.mass", "0.07", "below damper.equivalent_mass");
    // m2 lowered below the default m3: still named as the damper mass against the new m2.
    let e = values_error(&[("damper.equivalent_mass", Value::Double(0.04))]);
    assert_invalid(&e, "damper.mass", "0.05", "m2 = 0.04");
    // Both changed consistently is fine, whatever the order.
    for order in [
        [("damper.mass", 0.07), ("damper.equivalent_mass", 0.079)],
        [("damper.equivalent_mass", 0.079), ("damper.mass", 0.07)],
    ] {
        let values: Vec<(&str, Value)> =
            order.iter().map(|(n, v)| (*n, Value::Double(*v))).collect();
        let p = Configuration::default()
            .with_values(values.iter().map(|(n, v)| (*n, v)))
            .unwrap();
        assert_eq!(
            (p.physics.damper.mass, p.physics.damper.equivalent_mass),
            (0.07, 0.079)
        );
    }
}

/// The largest step that `validate` says it accepts, read from its message.
fn stated_step_limit(e: &ConfigError) -> f64 {
    let ConfigError::InvalidParameter { allowed, .. } = e else {
        panic!("{e:?}");
    };
    let rest = allowed
        .strip_prefix("at most ")
        .unwrap_or_else(|| panic!("`{allowed}` does not start with `at most`"));
    let number = rest.split_whitespace().next().unwrap();
    assert!(
        rest[number.len()..].starts_with(" s"),
        "limit without unit: {allowed}"
    );
    number
        .parse()
        .unwrap_or_else(|_| panic!("limit `{number}` is not a number"))
}

#[test]
fn a_step_too_large_for_the_stiffest_mode_is_rejected_with_the_limit() {
    let e = values_error(&[("integration.step", Value::Double(1e-3))]);
    assert_invalid(&e, "integration.step", "0.001", "at most");
    assert_mentions(&e, &["stiffest mode", "w_max", "rad/s"]);
    let limit = stated_step_limit(&e);
    assert!(
        limit > Configuration::default().physics.integration.step && limit < 1e-3,
        "{limit}"
    );
    // The stated limit is the real one (to its three printed decimals).
    let e = values_error(&[("integration.step", Value::Double(limit * 1.01))]);
    assert_invalid(
        &e,
        "integration.step",
        &format!("{:?}", limit * 1.01),
        "at most",
    );
    // (With such an odd step the 10 kHz batch rate is no whole number of steps: switch it off.)
    let p = Configuration::default()
        .with_values([
            ("integration.step", &Value::Double(limit * 0.99)),
            ("batch.enabled", &Value::Bool(false)),
        ])
        .unwrap();
    assert_eq!(p.physics.integration.step, limit * 0.99);
    // A stiffer contact lowers the limit.
    let stiff = values_error(&[
        ("contact.stiffness", Value::Double(1e8)),
        ("integration.step", Value::Double(limit * 0.99)),
    ]);
    assert!(stated_step_limit(&stiff) < limit);
}

#[test]
fn disc_speed_must_not_exceed_the_maximum() {
    let e = values_error(&[("disc.speed", Value::Double(4000.0))]);
    assert_invalid(&e, "disc.speed", "4000.0", "at most disc.max_speed = 3000");
    // Raising the maximum in the same update makes it acceptable.
    let p = Configuration::default()
        .with_values([
            ("disc.speed", &Value::Double(4000.0)),
            ("disc.max_speed", &Value::Double(5000.0)),
        ])
        .unwrap();
    assert_eq!(p.physics.disc.speed, 4000.0);
    let e = values_error(&[("disc.max_speed", Value::Double(500.0))]);
    assert_invalid(&e, "disc.speed", "600.0", "disc.max_speed = 500");
}

#[test]
fn output_every_must_be_an_integer_of_at_least_one() {
    let e = values_error(&[("integration.output_every", Value::Integer(0))]);
    assert_invalid(&e, "integration.output_every", "0", "an integer >= 1");
    let e = load_error(&file("integration:\n  output_every: -3"));
    assert_invalid(&e, "integration.output_every", "-3", "an integer >= 1");
    let e = values_error(&[("integration.output_every", Value::Double(2.5))]);
    assert_wrong_type(&e, "integration.output_every", "double", "2.5", "integer");
    // As in ROS 2, 10.0 is a double, not an integer.
    let e = load_error(&file("integration:\n  output_every: 10.0"));
    assert_wrong_type(&e, "integration.output_every", "double", "10.0", "integer");
}

#[test]
fn unknown_names_suggest_the_closest_parameter() {
    for (given, suggestion) in [
        ("blade.mas", "blade.mass"),
        ("contact.friction", "contact.friction_coefficient"),
    ] {
        let e = values_error(&[(given, Value::Double(1.0))]);
        match &e {
            ConfigError::UnknownParameter {
                name,
                suggestion: Some(s),
            } => {
                assert_eq!(name, given);
                assert_eq!(s, suggestion);
            }
            other => panic!("expected UnknownParameter with a suggestion, got {other:?}"),
        }
        assert_mentions(
            &e,
            &[
                &format!("`{given}`"),
                &format!("did you mean `{suggestion}`"),
            ],
        );
    }
    // From a file, nested.
    let e = load_error(&file("blade:\n  mas: 0.5"));
    assert!(
        matches!(&e, ConfigError::UnknownParameter { name, suggestion: Some(s) }
            if name == "blade.mas" && s == "blade.mass"),
        "{e:?}"
    );
}

#[test]
fn an_unknown_name_far_from_every_parameter_has_no_suggestion() {
    let e = load_error(&file("xyzzy:\n  plugh: 1"));
    match &e {
        ConfigError::UnknownParameter { name, suggestion } => {
            assert_eq!(name, "xyzzy.plugh");
            assert_eq!(suggestion, &None, "{e}");
        }
        other => panic!("expected UnknownParameter, got {other:?}"),
    }
    assert_mentions(&e, &["xyzzy.plugh", "blade_sim params"]);
    assert!(!e.to_string().contains("did you mean"), "{e}");
    assert_eq!(Configuration::suggest("qqqqqqqq"), None);
    assert!(matches!(
        Configuration::default().get("blade.mas"),
        Err(ConfigError::UnknownParameter { .. })
    ));
}

#[test]
fn values_of_the_wrong_type_are_rejected() {
    // String for a double, from a file and as an override would give it.
    let e = load_error(&file("blade:\n  mass: heavy"));
    assert_wrong_type(&e, "blade.mass", "string", "\"heavy\"", "double");
    let e = load_error(&file("blade:\n  mass: \"0.5\""));
    assert_wrong_type(&e, "blade.mass", "string", "\"0.5\"", "double");
    let e = values_error(&[("blade.mass", Value::parse_scalar("heavy"))]);
    assert_wrong_type(&e, "blade.mass", "string", "\"heavy\"", "double");
    // Bool for a double.
    let e = load_error(&file("blade:\n  damping: true"));
    assert_wrong_type(&e, "blade.damping", "bool", "true", "double");
    // Double for a bool.
    let e = load_error(&file("contact:\n  coriolis: 1.5"));
    assert_wrong_type(&e, "contact.coriolis", "double", "1.5", "bool");
    // Integer for a bool.
    let e = values_error(&[("simulation.baseline", Value::Integer(1))]);
    assert_wrong_type(&e, "simulation.baseline", "integer", "1", "bool");
    // Bool for a string enum.
    let e = load_error(&file("excitation:\n  phase: true"));
    assert_wrong_type(&e, "excitation.phase", "bool", "true", "string");
    let e = values_error(&[("disc.profile", Value::Double(1.0))]);
    assert_wrong_type(&e, "disc.profile", "double", "1.0", "string");
}

#[test]
fn an_enum_value_not_among_the_choices_lists_them() {
    let e = load_error(&file("excitation:\n  phase: sideways"));
    assert_invalid(
        &e,
        "excitation.phase",
        "\"sideways\"",
        "one of paper, integrated",
    );
    let e = values_error(&[("disc.profile", Value::String("fast".into()))]);
    assert_invalid(&e, "disc.profile", "\"fast\"", "one of spin_up, constant");
    // Names are exact.
    let e = values_error(&[("excitation.phase", Value::String("Paper".into()))]);
    assert_invalid(&e, "excitation.phase", "\"Paper\"", "paper, integrated");
}

// ---------------------------------------------------------------------------------------------
// Several errors; nothing applied on error

#[test]
fn every_error_in_a_file_is_reported() {
    let text = file(
        "\
blade:
  mass: -1.0
  mas: 1.0
contact:
  coriolis: 1.5
excitation:
  phase: sideways
integration:
  output_every: 0",
    );
    let errors = load_errors(&text);
    assert_eq!(errors.len(), 5, "{errors:#?}");
    assert_invalid(&errors[0], "blade.mass", "-1.0", "> 0");
    assert!(
        matches!(&errors[1], ConfigError::UnknownParameter { name, suggestion: Some(s) }
            if name == "blade.mas" && s == "blade.mass"),
        "{:?}",
        errors[1]
    );
    assert_wrong_type(&errors[2], "contact.coriolis", "double", "1.5", "bool");
    assert_invalid(
        &errors[3],
        "excitation.phase",
        "\"sideways\"",
        "paper, integrated",
    );
    assert_invalid(&errors[4], "integration.output_every", "0", ">= 1");

    // The combined message has one line per error.
    let message = load(&text).unwrap_err().to_string();
    assert_eq!(message.lines().count(), 5, "{message}");
    for name in [
        "blade.mass",
        "blade.mas`",
        "contact.coriolis",
        "excitation.phase",
        "integration.output_every",
    ] {
        assert!(message.contains(name), "{message}");
    }
}

#[test]
fn every_error_between_parameters_is_reported() {
    let text = file("damper:\n  mass: 0.07\ndisc:\n  speed: 4000.0\nintegration:\n  step: 1.0e-3");
    let errors = load_errors(&text);
    let names: Vec<&str> = errors
        .iter()
        .map(|e| match e {
            ConfigError::InvalidParameter { name, .. } => name.as_str(),
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(names, ["damper.mass", "disc.speed", "integration.step"]);
}

#[test]
fn on_error_nothing_is_applied() {
    let base = Configuration::default()
        .with_values([("blade.mass", &Value::Double(0.6))])
        .unwrap();
    let before = base.clone();

    // A file with good values and one bad one.
    let text = file("blade:\n  stiffness: 5.0e+5\n  damping: 3.0\ndamper:\n  stiffness: -1.0");
    assert!(base.with_yaml(&text, SOURCE, NODE).is_err());
    assert_eq!(base, before);

    // Good values and a rule between parameters that fails.
    let values = [
        ("blade.stiffness", Value::Double(5.0e5)),
        ("disc.speed", Value::Double(4000.0)),
    ];
    assert!(
        base.with_values(values.iter().map(|(n, v)| (*n, v)))
            .is_err()
    );
    assert_eq!(base, before);

    // The result of a successful update is a new value; the original keeps its values.
    let next = base
        .with_values([("blade.stiffness", &Value::Double(5.0e5))])
        .unwrap();
    assert_eq!(next.physics.blade.stiffness, 5.0e5);
    assert_eq!(base, before);

    // `set` also leaves the parameters unchanged when it rejects a value.
    let mut p = base.clone();
    assert!(p.set("blade.mass", &Value::Double(-1.0)).is_err());
    assert!(p.set("blade.mass", &Value::String("x".into())).is_err());
    assert!(p.set("blade.mas", &Value::Double(1.0)).is_err());
    assert_eq!(p, before);
}

// ---------------------------------------------------------------------------------------------
// Scalars and the table

/// `-p` and a parameters file read the same integer forms (YAML 1.2 core: decimal, `0x`,
/// `0o`) to the same value, and refuse the same non-integers.
#[test]
fn a_value_means_the_same_in_a_file_and_in_dash_p() {
    for (text, expected) in [("0x10", 16), ("0o17", 15), ("12", 12)] {
        let from_file = load(&file(&format!("integration:\n  output_every: {text}")))
            .unwrap_or_else(|e| panic!("{text} in a file: {e}"));
        let from_p = Configuration::default()
            .with_values([("integration.output_every", &Value::parse_scalar(text))])
            .unwrap_or_else(|e| panic!("-p {text}: {e}"));
        assert_eq!(
            from_file.physics.integration.output_every, expected,
            "{text} in a file"
        );
        assert_eq!(from_p, from_file, "-p integration.output_every:={text}");
    }
    for text in ["0x", "0x-1", "0xg", "0o8"] {
        assert!(
            load(&file(&format!("integration:\n  output_every: {text}"))).is_err(),
            "{text} in a file"
        );
        assert!(
            Configuration::default()
                .with_values([("integration.output_every", &Value::parse_scalar(text))])
                .is_err(),
            "-p {text}"
        );
    }
}

#[test]
fn scalars_are_typed_as_ros_types_them() {
    assert_eq!(Value::parse_scalar("1"), Value::Integer(1));
    assert_eq!(Value::parse_scalar("-42"), Value::Integer(-42));
    assert_eq!(Value::parse_scalar(" 7 "), Value::Integer(7));
    assert_eq!(Value::parse_scalar("1.5"), Value::Double(1.5));
    assert_eq!(Value::parse_scalar("1e-5"), Value::Double(1e-5));
    assert_eq!(Value::parse_scalar("1.0e+5"), Value::Double(1e5));
    assert_eq!(Value::parse_scalar("-0.25"), Value::Double(-0.25));
    assert_eq!(Value::parse_scalar("1.0"), Value::Double(1.0));
    assert_eq!(Value::parse_scalar("true"), Value::Bool(true));
    assert_eq!(Value::parse_scalar("false"), Value::Bool(false));
    assert_eq!(Value::parse_scalar("abc"), Value::String("abc".into()));
    assert_eq!(
        Value::parse_scalar("spin_up"),
        Value::String("spin_up".into())
    );
    assert_eq!(Value::parse_scalar("'1'"), Value::String("1".into()));
    assert_eq!(
        Value::parse_scalar("\"true\""),
        Value::String("true".into())
    );
    assert!(matches!(Value::parse_scalar(".nan"), Value::Double(x) if x.is_nan()));
    assert_eq!(Value::parse_scalar(".inf"), Value::Double(f64::INFINITY));
    assert_eq!(
        Value::parse_scalar("-.inf"),
        Value::Double(f64::NEG_INFINITY)
    );

    assert_eq!(Value::Integer(1).type_name(), "integer");
    assert_eq!(Value::Double(1.0).type_name(), "double");
    assert_eq!(Value::Bool(true).type_name(), "bool");
    assert_eq!(Value::String("a".into()).type_name(), "string");
}

#[test]
fn the_parameter_table_is_complete_and_consistent() {
    assert!(Configuration::params().count() > 0);
    let mut names = BTreeSet::new();
    for spec in Configuration::params() {
        assert!(names.insert(spec.name), "duplicate parameter {}", spec.name);
        // `group.field`, or a bare top-level name (the node's runtime parameters).
        let (group, field) = spec.name.split_once('.').unwrap_or(("top", spec.name));
        assert!(!group.is_empty() && !field.is_empty() && !field.contains('.'));
        assert!(
            !spec.description.trim().is_empty(),
            "{} has no description",
            spec.name
        );
        assert!(!spec.unit.trim().is_empty(), "{} has no unit", spec.name);
        let default = spec.default_value();
        assert_eq!(default.type_name(), spec.type_name, "{}", spec.name);
        spec.check(&default)
            .unwrap_or_else(|e| panic!("default of {} fails its own check: {e}", spec.name));
        assert_eq!(Configuration::default().get(spec.name).unwrap(), default);
        assert!(std::ptr::eq(
            Configuration::spec(spec.name).unwrap().info(),
            spec.info()
        ));
    }
    Configuration::default()
        .validate()
        .expect("the defaults are valid");
}

fn mistuned(seed: i64, blade: i64, scatter: f64) -> Configuration {
    Configuration::default()
        .with_values([
            ("mistuning.seed", &Value::Integer(seed)),
            ("mistuning.blade", &Value::Integer(blade)),
            ("mistuning.scatter", &Value::Double(scatter)),
        ])
        .unwrap()
}

/// The scatter of a blade depends on seed and blade index alone: the same on every call (and
/// so on every machine of a fleet), different between blades and seeds, none at scatter 0,
/// and of about the asked size over many blades.
#[test]
fn mistuning_is_fixed_by_seed_and_blade() {
    let tuned = Configuration::default().physics.model();
    let m = mistuned(0, 3, 0.0).physics.model();
    assert_eq!(m, tuned, "scatter 0 is the tuned blade");
    let a = mistuned(7, 3, 0.02);
    assert_eq!(a.physics.model(), mistuned(7, 3, 0.02).physics.model());
    assert_ne!(a.physics.model(), mistuned(7, 4, 0.02).physics.model());
    assert_ne!(a.physics.model(), mistuned(8, 3, 0.02).physics.model());
    let f = a.physics.mistuning_factors();
    assert_eq!(a.physics.model().blade.stiffness, 4.0e5 * f.blade_stiffness);
    assert_eq!(
        a.physics.model().contact.stiffness,
        1.0e6 * f.contact_stiffness
    );
    assert_eq!(
        a.physics.model().contact.friction_coefficient,
        0.2 * f.friction_coefficient
    );
    // Masses, damping and radii are not scattered.
    assert_eq!(a.physics.model().blade.mass, tuned.blade.mass);
    assert_eq!(a.physics.model().damper, tuned.damper);
    // Over 2000 blades: the deviations δ (k1 (1 + δ)²) have mean 0 and standard deviation
    // the scatter (within sampling error), and none is beyond the 3-sigma clip.
    let k: Vec<f64> = (0..2000)
        .map(|i| {
            mistuned(11, i, 0.05)
                .physics
                .mistuning_factors()
                .blade_stiffness
                .sqrt()
        })
        .collect();
    let mean = k.iter().sum::<f64>() / k.len() as f64;
    let sd = (k.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k.len() - 1) as f64).sqrt();
    assert!((mean - 1.0).abs() < 0.005, "mean factor {mean}");
    assert!((sd - 0.05).abs() < 0.005, "standard deviation {sd}");
    assert!(k.iter().all(|x| (x - 1.0).abs() <= 0.15 + 1e-12));
}

#[test]
fn mistuning_out_of_range_is_refused_with_the_limit() {
    let e = values_error(&[("mistuning.scatter", Value::Double(0.2))]);
    assert_invalid(&e, "mistuning.scatter", "0.2", "at most 0.1");
    let e = values_error(&[("mistuning.blade", Value::Integer(-1))]);
    assert_invalid(&e, "mistuning.blade", "-1", "an integer >= 0");
    let e = values_error(&[("mistuning.seed", Value::Double(1.5))]);
    assert_wrong_type(&e, "mistuning.seed", "double", "1.5", "integer");
}

/// `record.path` is a plain relative name inside the recording directory: anything that
/// would leave it, forge a log line or exceed the file system's limits is refused, naming the
/// problem and what is allowed.
#[test]
fn record_path_stays_inside_the_recording_directory() {
    for ok in ["", "bag", "runs/2026/bag_1", "a b/ü", "x..y/.hidden"] {
        assert!(
            Configuration::default()
                .with_values([("record.path", &Value::String(ok.into()))])
                .is_ok(),
            "{ok:?}"
        );
    }
    let long_component = "x".repeat(256);
    let long_path = ["y"; 600].join("/");
    for (bad, problem) in [
        ("/etc/bag", "is absolute"),
        ("..", "has a `..` component"),
        ("runs/../../bag", "has a `..` component"),
        ("./bag", "has a `.` component"),
        ("runs//bag", "empty component"),
        ("runs/", "empty component"),
        ("bag\nINFO forged", "control character '\\n'"),
        ("bag\u{1b}[2J", "control character '\\u{1b}'"),
        ("c:\\bag", "backslash"),
        (long_component.as_str(), "a component of 256 bytes"),
        (long_path.as_str(), "1199 bytes long"),
    ] {
        let e = values_error(&[("record.path", Value::String(bad.into()))]).to_string();
        assert!(
            e.contains("record.path") && e.contains(problem) && e.contains("relative path inside"),
            "{bad:?}: {e}"
        );
        assert!(!e.contains("\nINFO"), "the value is escaped: {e}");
    }
}

/// A string with quotes, spaces, YAML punctuation and non-ASCII text reads
/// back from the YAML the node writes (parameters files, the `events` topic) as it was.
#[test]
fn odd_strings_survive_the_yaml_round_trip() {
    let odd = "bags/a \"b\" 'c' d é:#{x} [y]";
    let p = Configuration::default()
        .with_values([("record.path", &Value::String(odd.into()))])
        .unwrap();
    let back = Configuration::default()
        .with_yaml(&p.to_yaml("/**"), "round trip", "/blade_node")
        .unwrap();
    assert_eq!(back.settings.record.path, odd);
    let e = publishing_error(&[("real_time_factor", Value::Double(1e-20))]);
    assert_invalid(&e, "real_time_factor", "1e-20", "at least 0.001");
    let e = publishing_error(&[("batch.period", Value::Double(100.0))]);
    assert_invalid(
        &e,
        "batch.period",
        "100.0",
        "at most 1000000 integration steps",
    );
}

/// Aliases are refused before anything is expanded: a few hundred bytes of nested aliases
/// ("billion laughs") would otherwise expand to gigabytes (here 10^5 nodes, in a section no
/// node reads, which the loader expanded and the file then passed).
#[test]
fn yaml_aliases_are_refused_before_they_are_expanded() {
    let mut bomb = String::from("a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n");
    for i in 1..5 {
        let p = format!("*a{}", i - 1);
        bomb.push_str(&format!("a{i}: &a{i} [{}]\n", [p.as_str(); 10].join(", ")));
    }
    let text = format!("{}{bomb}", file("blade:\n  mass: 0.5"));
    let e = load_error(&text);
    assert_mentions(&e, &["line 6", "YAML aliases (`*name`) are not accepted"]);
    assert!(e.to_string().len() < 300, "{e}");
}

/// One parameter given dotted and nested in one section is an error, not a silent last-wins.
#[test]
fn a_parameter_given_dotted_and_nested_in_one_section_is_refused() {
    let e = load_error(&file("blade.mass: 0.4\nblade:\n  mass: 0.6"));
    assert_mentions(&e, &["section `/**` gives blade.mass twice"]);
}

/// A file of many errors lists the first few and counts the rest.
#[test]
fn a_file_of_many_errors_lists_twenty_and_counts_the_rest() {
    let body: String = (0..1000).map(|i| format!("no_such_{i}: 1\n")).collect();
    let Err(errors) = load(&file(&body)) else {
        panic!("accepted")
    };
    assert_eq!(errors.len(), 1000);
    // Only the listed ones are kept (issue 19: 50 MB of unknown keys gave 176 MB of errors).
    assert_eq!((errors.listed().len(), errors.unlisted()), (20, 980));
    let message = errors.to_string();
    assert_eq!(message.lines().count(), 21, "{message}");
    assert!(
        message.ends_with("… and 980 more errors (the first 20 are listed)"),
        "{message}"
    );
}

/// Issue 19: a 50 MB flow-style list took 3.4 GB to load. A file past 1 MiB is refused by its
/// length before it is parsed, naming the file, its size and the limit.
#[test]
fn a_file_larger_than_the_limit_is_refused_before_it_is_parsed() {
    use blade_dynamics::config::MAX_PARAMETERS_FILE_BYTES;
    let mut text = file("blade:\n  mass: [");
    text.pop();
    while text.len() <= MAX_PARAMETERS_FILE_BYTES {
        text.push_str("x, ");
    }
    text.push_str("x]\n");
    let e = load_error(&text);
    assert_mentions(
        &e,
        &[
            SOURCE,
            &format!("{} bytes", text.len()),
            "at most 1048576 bytes (1 MiB)",
        ],
    );
    // At the limit, a file is parsed (and this one's list is the error).
    let mut text = file("blade:\n  mass: 0.5\n# ");
    text.pop();
    text.push_str(&"x".repeat(MAX_PARAMETERS_FILE_BYTES - text.len() - 1));
    text.push('\n');
    assert_eq!(text.len(), MAX_PARAMETERS_FILE_BYTES);
    assert!(load(&text).is_ok());
}

/// Issue 19: `--params /dev/zero` read 2 GiB before it was refused. The reader takes at most
/// the limit and one byte from an endless input.
#[test]
fn reading_stops_one_byte_past_the_limit() {
    use blade_dynamics::config::MAX_PARAMETERS_FILE_BYTES;
    use blade_dynamics::output::read_parameters;
    struct Endless(usize);
    impl std::io::Read for Endless {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            buf.fill(b'#');
            self.0 += buf.len();
            Ok(buf.len())
        }
    }
    let mut endless = Endless(0);
    let e = read_parameters(&mut endless).unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::FileTooLarge);
    assert!(
        e.to_string()
            .contains("more than 1048576 bytes; a parameters file may hold at most 1048576"),
        "{e}"
    );
    assert!(
        endless.0 <= MAX_PARAMETERS_FILE_BYTES + 1,
        "read {} bytes",
        endless.0
    );
    // Text that is not UTF-8 says where.
    let e = read_parameters(&b"/**: \xff"[..]).unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::InvalidData);
    assert!(e.to_string().contains("byte 5"), "{e}");
    assert_eq!(
        read_parameters(paper_yaml().as_bytes()).unwrap(),
        paper_yaml()
    );
}

/// Issue 19: a NUL byte was accepted (inside a quoted scalar, as here, and elsewhere). YAML
/// allows no control character but tab and line breaks; the first is named with its place.
#[test]
fn a_nul_or_other_control_character_is_refused_with_its_place() {
    let e = load_error(&file("blade:\n  mass: \"0.\u{0}5\""));
    assert_mentions(
        &e,
        &[
            SOURCE,
            "line 4, column 16",
            "U+0000 (NUL) is not allowed in YAML",
        ],
    );
    let e = load_error(&file("blade:\n  mass: 0.5 # \u{1b}[2J"));
    assert_mentions(&e, &["line 4, column 19", "U+001B"]);
    // Tabs in a comment, CRLF line ends and non-ASCII text are fine.
    let text = file("blade:\n  mass: 0.5 #\tm₁ in kg").replace('\n', "\r\n");
    assert_eq!(load(&text).unwrap().physics.blade.mass, 0.5);
}

/// Issue 19: a second YAML document was accepted (and ignored). A parameters file is one.
#[test]
fn a_second_document_is_refused() {
    for (second, line) in [
        (
            "---\n/**:\n  ros__parameters:\n    blade:\n      mass: 0.6\n",
            "line 5",
        ),
        ("--- x\n", "line 5"),
        ("...\n---\nx: 1\n", "line 6"),
    ] {
        let text = format!("{}{second}", file("blade:\n  mass: 0.5"));
        let e = load_error(&text);
        assert_mentions(&e, &[SOURCE, line, "a second YAML document"]);
    }
    // One document, with its explicit start and end, is fine.
    let text = format!("---\n{}...\n", file("blade:\n  mass: 0.4"));
    assert_eq!(load(&text).unwrap().physics.blade.mass, 0.4);
}

/// Past the listed errors nothing more is built: a thousand unknown names give twenty
/// suggestions' worth of messages, whatever the file holds, and the count of the rest.
#[test]
fn errors_past_the_listed_ones_are_counted_not_kept() {
    let values: Vec<(String, Value)> = (0..5000)
        .map(|i| (format!("blade.mas{i}"), Value::Double(1.0)))
        .chain([("blade.mass".to_string(), Value::Double(-1.0))])
        .collect();
    let errors = Configuration::default()
        .with_values(values.iter().map(|(n, v)| (n.as_str(), v)))
        .unwrap_err();
    assert_eq!((errors.len(), errors.listed().len()), (5001, 20));
    assert!(
        errors
            .to_string()
            .ends_with("… and 4981 more errors (the first 20 are listed)"),
        "{errors}"
    );
}

/// Issue 19: radii and masses had no upper bound (`damper.radius:=1e300` ran to N = 1.8e304 N
/// and exited 0). Every physical quantity has one, stated with the value; the paper's values
/// and the extremes the tests use (a 10 t grounded damper, mu = 1e6 for the stuck limit,
/// c1 = 1e9 N s/m for a divergence) stay allowed.
#[test]
fn every_physical_quantity_has_an_upper_bound() {
    for (name, too_large, shown, allowed) in [
        (
            "blade.mass",
            1e300,
            "1e300",
            "a finite number > 0 and <= 1e5",
        ),
        ("damper.equivalent_mass", 2e5, "200000.0", "<= 1e5"),
        ("damper.mass", 1e6, "1000000.0", "<= 1e5"),
        ("blade.stiffness", 1e13, "10000000000000.0", "<= 1e12"),
        ("damper.stiffness", 1e300, "1e300", "<= 1e12"),
        ("contact.stiffness", 1e300, "1e300", "<= 1e12"),
        ("blade.damping", 1e11, "100000000000.0", "in [0, 1e10]"),
        ("damper.damping", 1e300, "1e300", "in [0, 1e10]"),
        ("blade.radius", 11.0, "11.0", "a finite number in [0, 10]"),
        (
            "damper.radius",
            1e300,
            "1e300",
            "a finite number in [0, 10]",
        ),
        (
            "contact.friction_coefficient",
            1e7,
            "10000000.0",
            "in [0, 1e6]",
        ),
        ("disc.spin_up_time", 1e300, "1e300", "<= 1e5"),
        ("disc.ramp_time", 2e5, "200000.0", "<= 1e5"),
        ("publish_rate", 1e300, "1e300", "<= 1e9"),
        ("batch.sample_rate", 2e9, "2000000000.0", "<= 1e9"),
        ("stats_rate", 1e4, "10000.0", "<= 1000"),
    ] {
        let e = values_error(&[(name, Value::Double(too_large))]);
        assert_invalid(&e, name, shown, allowed);
    }
    let limits = [
        ("damper.equivalent_mass", 1e4),
        ("contact.friction_coefficient", 1e6),
        ("blade.damping", 1e9),
        ("damper.radius", 10.0),
        ("blade.radius", 10.0),
    ];
    for (name, value) in limits {
        Configuration::default()
            .with_values([(name, &Value::Double(value))])
            .unwrap_or_else(|e| panic!("{name} = {value}: {e}"));
    }
    // Every double has a finite upper bound: its own, or one between parameters (the pacing
    // factor is no physical quantity: more is only faster).
    let between = [
        "disc.speed",
        "excitation.engine_order",
        "integration.step",
        "integration.event_tolerance",
        "simulation.duration",
        "batch.period",
        "mistuning.scatter",
        "real_time_factor",
    ];
    for s in Configuration::params().filter(|s| s.type_name == "double") {
        let bounded = matches!(s.rule, blade_dynamics::config::Rule::Within(_, max) | blade_dynamics::config::Rule::PositiveAtMost(max) if max.is_finite());
        assert!(
            bounded || between.contains(&s.name),
            "{} has no upper bound",
            s.name
        );
    }
}
