//! The identified scenario: the scenario's own text, comments and layout kept, with the
//! identified numbers written in and marked.
//!
//! Each identified key gets its estimate and a trailing comment
//! `[identified ± STD] was OLD (ORIGINAL COMMENT)`; a key the logs could not determine keeps
//! its start value and says so, `[not identifiable from these logs: kept at START]`. A
//! parameter named for every joint (`rig.all.drive.gain`) is written where its value came
//! from: into `[rig.all]` when the file gives it there, else into each joint's table; a
//! per-joint parameter whose value came from `[rig.all]` goes into that joint's
//! `[[rig.joint]]` table (created when the file has none). An inline table that receives an
//! identified key (`sensor = { offset_volts = 0.0045 }`) becomes a table of its own, since a
//! comment cannot sit inside an inline table. An element of a list (`robot.mass[1]`) is set
//! in place and the comment, naming the element, goes after the list.
//!
//! The text is then read back as a scenario and every identified key checked to hold its
//! estimate, so what is written runs.

use std::path::Path;

use toml_edit::{ArrayOfTables, DocumentMut, Item, Table, TableLike, Value};

use super::IdentifyError;
use crate::model::base_params::significant;
use crate::scenario::{Scenario, expand};
use crate::study::apply::{self, KeyPath, Step};

/// One identified key.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifiedKey {
    /// Key path as given (`rig.all.drive.gain`, `rig.joint[1].sensor.offset_volts`).
    pub key: String,
    /// The value to write.
    pub value: f64,
    /// Its standard error; `None` when the logs do not determine it.
    pub std: Option<f64>,
}

/// The scenario text `source` (of `scenario`, whose relative file names are relative to
/// `base`) with the identified keys written in, after a header of comment lines `header`.
///
/// # Errors
/// [`IdentifyError::Param`] when a key cannot be placed in the text (a list of inline
/// tables, say) or the result does not read back with the identified values.
pub fn write(
    scenario: &Scenario,
    base: Option<&Path>,
    keys: &[IdentifiedKey],
    header: &[String],
) -> Result<String, IdentifyError> {
    let source = &scenario.source;
    let mut doc: DocumentMut = source.parse().map_err(|e| IdentifyError::Param {
        key: "--scenario".into(),
        message: format!("{}: cannot be edited: {e}", scenario.origin),
    })?;
    let dof = scenario.rig.dof();
    let nominal = expand(source, &scenario.origin, base)?;
    for k in keys {
        place(&mut doc, k, &nominal, dof).map_err(|message| IdentifyError::Param {
            key: format!("--params {}", k.key),
            message,
        })?;
    }
    let mut text = String::new();
    for line in header {
        text.push_str("# ");
        text.push_str(line);
        text.push('\n');
    }
    if !header.is_empty() {
        text.push('\n');
    }
    text.push_str(&doc.to_string());
    check(&text, scenario, base, keys)?;
    Ok(text)
}

/// Our note on an identified key: `[identified ± STD] was OLD`.
fn note(k: &IdentifiedKey, was: Option<f64>, element: Option<&str>) -> String {
    let what = element.map_or(String::new(), |e| format!("{e}: "));
    let was = match was {
        Some(o) if o != k.value => format!(" was {o}"),
        _ => String::new(),
    };
    match k.std {
        Some(s) => format!("{what}[identified ± {}]{was}", significant(s, 2)),
        None => format!(
            "{what}[not identifiable from these logs: kept at {}]",
            k.value
        ),
    }
}

/// Splits a trailing comment into our earlier notes and the file's own comment.
fn split_comment(suffix: &str) -> (Vec<String>, String) {
    let text = suffix.trim().trim_start_matches('#').trim();
    let ours = |t: &str| t.contains("[identified ±") || t.contains("[not identifiable");
    match text.split_once(" | ") {
        Some((notes, original)) if ours(notes) => (
            notes.split("; ").map(str::to_owned).collect(),
            original.to_owned(),
        ),
        _ if ours(text) => (text.split("; ").map(str::to_owned).collect(), String::new()),
        _ => (Vec::new(), text.to_owned()),
    }
}

/// The trailing comment with `note` added to (or, for the same element, replacing) the
/// notes already there.
fn comment(suffix: &str, note: String, element: Option<&str>) -> String {
    let (mut notes, original) = split_comment(suffix);
    if let Some(e) = element {
        notes.retain(|n| !n.starts_with(&format!("{e}: ")));
    } else {
        notes.clear();
    }
    notes.push(note);
    notes.sort();
    let mut c = format!("  # {}", notes.join("; "));
    if !original.is_empty() {
        c.push_str(" | ");
        c.push_str(&original);
    }
    c
}

/// Writes one key into the document.
fn place(
    doc: &mut DocumentMut,
    k: &IdentifiedKey,
    nominal: &toml::Table,
    dof: usize,
) -> Result<(), String> {
    let path = KeyPath::parse(&k.key)?;
    let was = path
        .targets(nominal)
        .first()
        .and_then(|t| apply::get(nominal, t))
        .and_then(apply::as_number);
    let steps = &path.steps;
    if let [Step::Key(section), Step::Key(all), rest @ ..] = steps.as_slice()
        && (section == "rig" || section == "trajectory")
        && all == "all"
    {
        // Shared by every joint: into [section.all] when the file has the key there, and into
        // every joint table that overrides it.
        let mut placed = false;
        let all_path: Vec<Step> = steps.clone();
        if exists(doc.as_table(), &all_path) {
            set(doc.as_table_mut(), &all_path, k, was, dof, false)?;
            placed = true;
        }
        for i in 0..dof {
            let mut jp = vec![
                Step::Key(section.clone()),
                Step::Key("joint".into()),
                Step::Index(i),
            ];
            jp.extend_from_slice(rest);
            if exists(doc.as_table(), &jp) || !placed {
                ensure_joints(doc, section, dof)?;
                set(doc.as_table_mut(), &jp, k, was, dof, true)?;
            }
        }
        return Ok(());
    }
    if let [Step::Key(section), Step::Key(joint), Step::Index(_), ..] = steps.as_slice()
        && (section == "rig" || section == "trajectory")
        && joint == "joint"
        && !exists(doc.as_table(), steps)
    {
        ensure_joints(doc, section, dof)?;
    }
    set(doc.as_table_mut(), steps, k, was, dof, true)
}

/// Makes sure `[[section.joint]]` has `dof` tables.
fn ensure_joints(doc: &mut DocumentMut, section: &str, dof: usize) -> Result<(), String> {
    let root = doc.as_table_mut();
    let sec = root
        .entry(section)
        .or_insert_with(|| {
            let mut t = Table::new();
            t.set_implicit(true);
            Item::Table(t)
        })
        .as_table_like_mut()
        .ok_or_else(|| format!("[{section}] is not a table"))?;
    let joints = sec
        .entry("joint")
        .or_insert(Item::ArrayOfTables(ArrayOfTables::new()));
    let aot = joints
        .as_array_of_tables_mut()
        .ok_or_else(|| format!("{section}.joint is not written as [[{section}.joint]] tables"))?;
    while aot.len() < dof {
        aot.push(Table::new());
    }
    Ok(())
}

/// Whether `steps` leads to a value in `t`.
fn exists(t: &dyn TableLike, steps: &[Step]) -> bool {
    let Some((Step::Key(k), rest)) = steps.split_first() else {
        return false;
    };
    let Some(item) = t.get(k) else { return false };
    match rest.first() {
        None => item.is_value(),
        Some(Step::Index(i)) => match item {
            Item::ArrayOfTables(a) => a.get(*i).is_some_and(|t| exists(t, &rest[1..])),
            Item::Value(Value::Array(a)) => rest.len() == 1 && *i < a.len(),
            Item::Value(v) if v.is_float() || v.is_integer() => rest.len() == 1,
            _ => false,
        },
        Some(Step::Key(_)) => item.as_table_like().is_some_and(|t| exists(t, rest)),
    }
}

/// Sets the key at `steps` below `t`, creating missing tables and the last key when `create`.
fn set(
    t: &mut dyn TableLike,
    steps: &[Step],
    k: &IdentifiedKey,
    was: Option<f64>,
    dof: usize,
    create: bool,
) -> Result<(), String> {
    let Some((Step::Key(key), rest)) = steps.split_first() else {
        return Err("a key path starts with a key".into());
    };
    match rest {
        [] => {
            let old_comment = match t.get(key) {
                Some(Item::Value(v)) => v
                    .decor()
                    .suffix()
                    .and_then(|s| s.as_str())
                    .unwrap_or("")
                    .to_owned(),
                Some(_) => return Err(format!("{key} is a table, not a number")),
                None if create => String::new(),
                None => return Err(format!("{key} is missing")),
            };
            let mut v = Value::from(k.value);
            v.decor_mut().set_prefix(" ");
            v.decor_mut()
                .set_suffix(comment(&old_comment, note(k, was, None), None));
            t.insert(key, Item::Value(v));
            Ok(())
        }
        [Step::Index(i)] => {
            let item = t.get_mut(key).ok_or_else(|| format!("{key} is missing"))?;
            let Item::Value(value) = item else {
                return Err(format!("{key} is not a list of numbers"));
            };
            let old_comment = value
                .decor()
                .suffix()
                .and_then(|s| s.as_str())
                .unwrap_or("")
                .to_owned();
            // A per-joint scalar spreads to one value per joint first.
            if let Some(x) = value.as_float().or(value.as_integer().map(|i| i as f64)) {
                let mut a = toml_edit::Array::new();
                for _ in 0..dof {
                    a.push(x);
                }
                *value = Value::Array(a);
            }
            let Value::Array(a) = value else {
                return Err(format!("{key} is not a list of numbers"));
            };
            if *i >= a.len() {
                return Err(format!("{key}[{i}]: the list has {} entries", a.len()));
            }
            a.replace(*i, k.value);
            let element = format!("{key}[{i}]");
            value.decor_mut().set_suffix(comment(
                &old_comment,
                note(k, was, Some(&element)),
                Some(&element),
            ));
            Ok(())
        }
        [Step::Index(i), deeper @ ..] => {
            let item = t.get_mut(key).ok_or_else(|| format!("{key} is missing"))?;
            let aot = item
                .as_array_of_tables_mut()
                .ok_or_else(|| format!("{key} is not written as [[{key}]] tables"))?;
            let len = aot.len();
            let table = aot
                .get_mut(*i)
                .ok_or_else(|| format!("{key}[{i}]: there are {len} tables"))?;
            set(table, deeper, k, was, dof, create)
        }
        _ => {
            if t.get(key).is_none() {
                if !create {
                    return Err(format!("{key} is missing"));
                }
                let mut sub = Table::new();
                sub.set_implicit(true);
                t.insert(key, Item::Table(sub));
            }
            let item = t.get_mut(key).expect("present");
            // An inline table cannot hold a comment: make it a table of its own.
            if let Item::Value(Value::InlineTable(inline)) = item {
                let table = std::mem::take(inline).into_table();
                *item = Item::Table(table);
                if let Some((mut k, _)) = t.get_key_value_mut(key) {
                    k.fmt();
                }
            }
            let item = t.get_mut(key).expect("present");
            let sub = item
                .as_table_like_mut()
                .ok_or_else(|| format!("{key} is not a table"))?;
            set(sub, rest, k, was, dof, create)
        }
    }
}

/// Reads the text back and checks every identified key.
fn check(
    text: &str,
    scenario: &Scenario,
    base: Option<&Path>,
    keys: &[IdentifiedKey],
) -> Result<(), IdentifyError> {
    let origin = format!("{} (identified)", scenario.origin);
    let bad = |message: String| IdentifyError::Param {
        key: "--scenario".into(),
        message: format!("the identified scenario does not read back: {message}"),
    };
    Scenario::from_toml_in(text, &origin, base).map_err(|e| bad(e.to_string()))?;
    let table = expand(text, &origin, base).map_err(|e| bad(e.to_string()))?;
    for k in keys {
        let path = KeyPath::parse(&k.key).map_err(bad)?;
        for target in path.targets(&table) {
            let got = apply::get(&table, &target).and_then(apply::as_number);
            if got != Some(k.value) {
                return Err(bad(format!(
                    "{} reads {got:?}, not {}",
                    apply::render(&target),
                    k.value
                )));
            }
        }
    }
    Ok(())
}
