//! [`Config::to_toml_string`]: the configuration as a TOML file with each
//! key's doc comment, ranges and accepted names above it. All of it comes
//! from the key's definition in `types.rs` (and the relations between keys in
//! `validate.rs`); the values are TOML as the `toml` crate writes them.

use super::schema::{Key, Schema, Section};
use super::validate::RELATIONS;
use super::Config;

/// The first lines of the file.
const HEADER: &str = "\
# cooparm configuration. Every key is optional: a file needs only the keys it
# changes, and `cooparm config --print` writes the defaults (the paper's
# scenario on the embedded Scout). Assumptions: docs/scenario.md.
";

impl Config {
    /// The whole configuration as a commented TOML file, which
    /// [`Config::from_toml_str`] reads back to `self`. Above each key: its
    /// doc comment, what its value must be, and the names it accepts.
    pub fn to_toml_string(&self) -> String {
        // Only strings, numbers and tables of them: always representable.
        let values = toml::Table::try_from(self).expect("a Config is a TOML table");
        let mut out = String::from(HEADER);
        write_section(&mut out, "", &Config::schema(), &values, self);
        out
    }
}

/// Writes the section `name` (dotted; empty for the file's root) and its
/// subsections.
fn write_section(
    out: &mut String,
    name: &str,
    schema: &Schema,
    values: &toml::Table,
    config: &Config,
) {
    if !name.is_empty() {
        out.push('\n');
        write_doc(out, schema.doc);
        out.push_str(&format!("[{name}]\n"));
    }
    for key in &schema.keys {
        out.push('\n');
        write_key(
            out,
            &dotted(name, key.name),
            key,
            values.get(key.name),
            config,
        );
    }
    let empty = toml::Table::new();
    for (sub, sub_schema) in &schema.sections {
        let sub_values = values
            .get(*sub)
            .and_then(toml::Value::as_table)
            .unwrap_or(&empty);
        write_section(out, &dotted(name, sub), sub_schema, sub_values, config);
    }
}

/// `section.key`, or `key` at the root.
fn dotted(section: &str, key: &str) -> String {
    if section.is_empty() {
        key.to_string()
    } else {
        format!("{section}.{key}")
    }
}

/// One key: its doc, its ranges and relations, its names, then `key =
/// value` (a comment when an optional key is not set).
fn write_key(
    out: &mut String,
    dotted: &str,
    key: &Key,
    value: Option<&toml::Value>,
    config: &Config,
) {
    write_doc(out, key.doc);
    let relations = RELATIONS
        .iter()
        .filter(|r| r.key == dotted)
        .map(|r| (r.requirement)(config));
    for requirement in key.ranges.iter().cloned().chain(relations) {
        write_wrapped(out, "#", "#  ", &format!("Must be {requirement}."));
    }
    if !key.names.is_empty() {
        out.push_str("# One of:\n");
        for (name, doc) in key.names.iter().zip(key.name_docs) {
            write_wrapped(out, &format!("#   \"{name}\":"), "#    ", doc);
        }
    }
    match value {
        Some(v) => out.push_str(&format!("{} = {v}\n", key.name)),
        None => out.push_str(&format!("# {} is not set.\n", key.name)),
    }
}

/// Width of the lines [`write_wrapped`] writes.
const WIDTH: usize = 80;

/// The words of `text` after `first` on lines of at most [`WIDTH`]
/// columns (unless a word is longer), each further line starting with
/// `rest`.
fn write_wrapped(out: &mut String, first: &str, rest: &str, text: &str) {
    let mut line = first.to_string();
    let mut has_word = false;
    for word in text.split_whitespace() {
        if has_word && line.len() + 1 + word.len() > WIDTH {
            out.push_str(&line);
            out.push('\n');
            line = rest.to_string();
        }
        line.push(' ');
        line.push_str(word);
        has_word = true;
    }
    out.push_str(&line);
    out.push('\n');
}

/// A doc comment as TOML comment lines (`///` lines keep their space).
fn write_doc(out: &mut String, doc: &str) {
    for line in doc.lines() {
        out.push('#');
        out.push_str(line.trim_end());
        out.push('\n');
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{ControllerChoice, PathKind, TorqueCriterion};
    use crate::path::TimeSplit;
    use std::collections::BTreeMap;

    /// A configuration with every optional key set, so every key has a value.
    fn every_key_set() -> Config {
        let mut c = Config::default();
        c.robot.urdf = Some("robots/a \"quoted\" name.urdf".into());
        c.robot.lock = vec!["head_pan".into(), "head_tilt=0.25".into()];
        c.controller.final_time = Some(5.0);
        c.controller.qbar = Some(vec![vec![1.0], vec![2.0, 2.0, 2.0]]);
        c.path.start = Some(vec![0.1, -0.3, -1.4, -0.1, -0.3, -1.4]);
        c.path.rest = Some(vec![0.0, -0.4, -1.2, 0.0, -0.4, -1.2]);
        c
    }

    #[test]
    fn default_file_parses_back_to_the_default() {
        let text = Config::default().to_toml_string();
        let back = Config::from_toml_str(&text).expect("default file parses");
        assert_eq!(back, Config::default());
        // And independently of our writer: serde's own TOML of the default.
        let serde_text = toml::to_string(&Config::default()).expect("serialise");
        assert_eq!(
            Config::from_toml_str(&serde_text).expect("serde TOML"),
            Config::default()
        );
        // Every key of serde's output appears in the commented file.
        for l in serde_text.lines() {
            if let Some((k, _)) = l.split_once(" = ") {
                assert!(
                    text.contains(&format!("\n{k} = ")),
                    "key {k} missing from the template"
                );
            }
        }
    }

    #[test]
    fn a_changed_config_round_trips() {
        let mut c = every_key_set();
        c.path.kind = PathKind::Waypoints;
        c.path.z.time_split = TimeSplit::EqualTime;
        c.controller.which = ControllerChoice::Osmc;
        c.controller.r = vec![0.02, 0.01, 0.01, 0.02, 0.01, 0.01];
        c.simulation.plant_step = 5e-5;
        c.dlcc.torque_criterion = TorqueCriterion::Envelope;
        c.dlcc.error_tolerance = 1.5e-3;
        c.output.mcap = String::new();
        let back = Config::from_toml_str(&c.to_toml_string()).expect("parses");
        assert_eq!(back, c);
    }

    /// Every section and key of the definitions has a doc comment, and the
    /// definitions cover exactly the keys of the serialised configuration.
    #[test]
    fn every_key_is_defined_with_a_doc() {
        fn walk(prefix: &str, s: &Schema, t: &toml::Table, found: &mut Vec<String>) {
            assert!(!s.doc.trim().is_empty(), "section [{prefix}] has no doc");
            let mut names: Vec<&str> = s.keys.iter().map(|k| k.name).collect();
            names.extend(s.sections.iter().map(|(n, _)| *n));
            let mut in_table: Vec<&str> = t.keys().map(String::as_str).collect();
            names.sort_unstable();
            in_table.sort_unstable();
            assert_eq!(names, in_table, "keys of [{prefix}]");
            for k in &s.keys {
                let key = dotted(prefix, k.name);
                assert!(!k.doc.trim().is_empty(), "{key} has no doc");
                assert!(
                    !t[k.name].is_table(),
                    "{key} is a table, not declared as a section"
                );
                assert_eq!(k.names.len(), k.name_docs.len(), "{key}");
                for (n, d) in k.names.iter().zip(k.name_docs) {
                    assert!(!d.trim().is_empty(), "{key} = \"{n}\" has no doc");
                }
                found.push(key);
            }
            for (n, sub) in &s.sections {
                let table = t[*n].as_table().expect("a section is a table");
                walk(&dotted(prefix, n), sub, table, found);
            }
        }
        let values = toml::Table::try_from(every_key_set()).expect("table");
        let mut found = Vec::new();
        walk("", &Config::schema(), &values, &mut found);
        assert!(found.len() > 50, "{found:?}");
        for r in RELATIONS {
            assert!(found.iter().any(|k| k == r.key), "relation on {}", r.key);
        }
    }

    /// What the printed file says about each key, read back from the text:
    /// the comment lines above it, and its value (None: not set).
    struct Printed {
        comments: Vec<String>,
        value: Option<String>,
    }

    fn read_printed(text: &str) -> BTreeMap<String, Printed> {
        let mut keys = BTreeMap::new();
        let mut section = String::new();
        let mut comments = Vec::new();
        for line in text.lines() {
            if let Some(c) = line.strip_prefix('#') {
                if let Some(key) = c.trim().strip_suffix(" is not set.") {
                    let p = Printed {
                        comments: std::mem::take(&mut comments),
                        value: None,
                    };
                    keys.insert(format!("{section}.{key}"), p);
                } else {
                    comments.push(c.to_string());
                }
            } else if let Some(s) = line.strip_prefix('[') {
                section = s.trim_end_matches(']').to_string();
                comments.clear();
            } else if let Some((key, value)) = line.split_once(" = ") {
                let p = Printed {
                    comments: std::mem::take(&mut comments),
                    value: Some(value.to_string()),
                };
                keys.insert(format!("{section}.{key}"), p);
            } else {
                assert!(line.is_empty(), "unexpected line '{line}'");
                comments.clear();
            }
        }
        keys
    }

    /// The comment above each key in the file is its definition's doc
    /// comment, followed by its ranges and names.
    #[test]
    fn each_key_is_printed_under_its_own_doc() {
        fn walk(prefix: &str, s: &Schema, printed: &BTreeMap<String, Printed>, n: &mut usize) {
            for k in &s.keys {
                let key = dotted(prefix, k.name);
                let p = printed
                    .get(&key)
                    .unwrap_or_else(|| panic!("{key} not printed"));
                let doc: Vec<&str> = k.doc.lines().map(str::trim_end).collect();
                assert_eq!(p.comments[..doc.len()], doc[..], "{key}");
                *n += 1;
            }
            for (name, sub) in &s.sections {
                walk(&dotted(prefix, name), sub, printed, n);
            }
        }
        for config in [Config::default(), every_key_set()] {
            let printed = read_printed(&config.to_toml_string());
            let mut n = 0;
            walk("", &Config::schema(), &printed, &mut n);
            assert_eq!(n, printed.len(), "keys printed that are not defined");
        }
        let printed = read_printed(&Config::default().to_toml_string());
        assert!(printed["robot.urdf"].value.is_none());
        assert!(printed["controller.final_time"].value.is_none());
    }

    /// Docs explain a default; the value printed under them is the only
    /// statement of it.
    #[test]
    fn no_doc_restates_a_default_value() {
        fn walk(s: &Schema) {
            for k in &s.keys {
                let doc = k.doc.to_lowercase();
                for pattern in ["default:", "default ", "defaults "] {
                    if let Some(at) = doc.find(pattern) {
                        let next = doc[at + pattern.len()..].trim_start();
                        let starts_with_value =
                            next.starts_with(|c: char| c.is_ascii_digit() || "[\"+-".contains(c));
                        assert!(!starts_with_value, "{}: {}", k.name, k.doc);
                    }
                }
            }
            s.sections.iter().for_each(|(_, sub)| walk(sub));
        }
        walk(&Config::schema());
    }

    /// A value outside a stated range, made from the range's text: each
    /// form the template states must be listed here.
    fn outside(requirement: &str, default: Option<&str>) -> String {
        let number_after = |marker: &str| -> f64 {
            let rest = &requirement[requirement.find(marker).expect(marker) + marker.len()..];
            let word = rest.split_whitespace().next().unwrap_or_default();
            word.parse()
                .unwrap_or_else(|_| panic!("no number in '{requirement}'"))
        };
        let with_first_number_nan = |v: &str| {
            let at = v
                .find(|c: char| c.is_ascii_digit() || c == '-')
                .expect("a number");
            let end = at + v[at..].find([',', ']']).expect("end of number");
            format!("{}nan{}", &v[..at], &v[end..])
        };
        match requirement {
            "> 0" => "0.0".into(),
            ">= 0" => "-1.0".into(),
            // An unset list: a list of one NaN.
            "finite" => default.map_or_else(|| "[nan]".into(), with_first_number_nan),
            r if r.starts_with("<= ") && r.contains(" = ") => {
                format!("{:?}", 2.0 * number_after(" = "))
            }
            r if r.starts_with("<= ") => format!("{:?}", 2.0 * number_after("<= ")),
            r if r.starts_with("> ") && r.contains(" = ") => format!("{:?}", number_after(" = ")),
            r if r.starts_with("in [") => "1.0".into(),
            r if r.starts_with("in ") => format!("{}", number_after("..=") as usize + 1),
            r if r.starts_with("a list of ") => {
                let n = number_after("a list of ") as usize;
                format!("{:?}", vec![1.0; n - 1])
            }
            r if r.starts_with("at least 1 ") => "[]".into(),
            // A per-joint list: empty; unset, a list of lists: one empty.
            r if r.starts_with("one number for every ") => {
                default.map_or_else(|| "[[]]".into(), |_| "[]".into())
            }
            r if r.starts_with("arm tables with distinct prefixes") => {
                let arm = "{ urdf = \"a.urdf\", prefix = \"a\", end_effector = \"e\" }";
                format!("[{arm}, {arm}]")
            }
            r if r.starts_with("a rigid body's inertia") => {
                "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]]".into()
            }
            r if r.starts_with("a whole fraction of the ") => {
                format!("{:?}", 0.3e-3 * number_after("a whole fraction of the "))
            }
            r if r.starts_with("a whole fraction of 1 / ") => {
                format!("{:?}", 0.75 * number_after(" = "))
            }
            other => panic!("no value outside '{other}': add its form to this test"),
        }
    }

    /// Each range the file states is enforced: a value outside it is refused
    /// with an error naming the key and a range stated for it.
    #[test]
    fn each_stated_range_is_enforced() {
        let printed = read_printed(&Config::default().to_toml_string());
        let mut checked = 0;
        for (key, p) in &printed {
            // " Must be ..." and its continuation lines ("   ...").
            let mut stated: Vec<String> = Vec::new();
            let mut open = false;
            for c in &p.comments {
                if let Some(r) = c.strip_prefix(" Must be ") {
                    stated.push(r.to_string());
                    open = true;
                } else if let (true, Some(more), Some(last)) =
                    (open, c.strip_prefix("   "), stated.last_mut())
                {
                    last.push(' ');
                    last.push_str(more);
                } else {
                    open = false;
                }
            }
            let stated: Vec<&str> = stated
                .iter()
                .map(|r| r.strip_suffix('.').unwrap_or(r))
                .collect();
            let (section, name) = key.rsplit_once('.').expect("dotted");
            for requirement in &stated {
                let value = outside(requirement, p.value.as_deref());
                let text = format!("[{section}]\n{name} = {value}\n");
                let msg = match Config::from_toml_str(&text) {
                    Ok(_) => panic!("{key} must be {requirement}, but {value} passed"),
                    Err(e) => e.to_string(),
                };
                assert!(
                    stated
                        .iter()
                        .any(|s| msg.contains(&format!("{key} must be {s}"))
                            || s.starts_with("a list of ")
                                && msg.contains(&format!("{key} must be a list of"))
                            || s.starts_with("arm tables ")
                                && msg.contains(&format!("{key}[1].prefix must be"))),
                    "{key} = {value}: '{msg}' is none of {stated:?}"
                );
                checked += 1;
            }
        }
        assert!(checked > 40, "{checked}");
    }

    /// Each name the file lists for a key is accepted there, and a name it
    /// does not list is refused with the listed names.
    #[test]
    fn each_listed_name_is_accepted() {
        let printed = read_printed(&Config::default().to_toml_string());
        let mut lists = 0;
        for (key, p) in &printed {
            let names: Vec<&str> = p
                .comments
                .iter()
                .filter_map(|c| c.strip_prefix("   \""))
                .filter_map(|c| c.split_once("\":").map(|(n, _)| n))
                .collect();
            if names.is_empty() {
                continue;
            }
            lists += 1;
            let (section, name) = key.rsplit_once('.').expect("dotted");
            for n in &names {
                let text = format!("[{section}]\n{name} = \"{n}\"\n");
                let c = Config::from_toml_str(&text).unwrap_or_else(|e| panic!("{text}: {e}"));
                let again = read_printed(&c.to_toml_string());
                assert_eq!(again[key].value, Some(format!("\"{n}\"")));
            }
            let msg = Config::from_toml_str(&format!("[{section}]\n{name} = \"nope\"\n"))
                .expect_err("nope")
                .to_string();
            let quoted: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
            assert!(
                msg.contains(&format!(
                    "must be one of {} (got 'nope')",
                    quoted.join(", ")
                )),
                "{key}: {msg}"
            );
        }
        assert_eq!(lists, 16);
    }
}
