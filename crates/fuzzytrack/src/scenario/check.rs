//! Checks a scenario table against the key table ([`super::keys`]) and collects every
//! problem: unknown keys (with the keys the table takes), values of the wrong type (with the
//! type and unit expected), missing keys, unknown kinds. Problems of the per-joint sections are
//! named where the user wrote them (`rig.all.motor.resistance`, not the merged
//! `rig.joint[0].motor.resistance`), see [`user_key`]; and where the text is known, with its
//! line and column ([`positions`]).

use std::collections::HashMap;

use toml::{Table, Value};

use super::keys::{self, Key, Section, Ty};
use super::merge::join;

/// One problem of a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// Key path as the user wrote it, e.g. `rig.all.motor.resistance`.
    pub key: String,
    /// The value, when the problem is a rule it breaks (`key = value: rule`).
    pub value: Option<String>,
    /// What is wrong.
    pub message: String,
    /// Line and column (1-based) of the key in the file, when known.
    pub at: Option<(usize, usize)>,
}

impl Problem {
    /// A problem at `key`.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            value: None,
            message: message.into(),
            at: None,
        }
    }

    /// `key = value` breaks `rule`.
    pub fn rule(key: impl Into<String>, value: impl Into<String>, rule: impl Into<String>) -> Self {
        Self {
            value: Some(value.into()),
            ..Self::new(key, rule)
        }
    }
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}", self.message)?;
        } else if let Some(v) = &self.value {
            write!(f, "{} = {v}: {}", self.key, self.message)?;
        } else {
            write!(f, "{}: {}", self.key, self.message)?;
        }
        if let Some((l, c)) = self.at {
            write!(f, " (line {l}, column {c})")?;
        }
        Ok(())
    }
}

/// `value` of the key at `path` of `file` with the key's unit (`-2 [ohm]`), when it is a
/// number and the key has one.
#[must_use]
pub fn with_unit(file: &Table, path: &str, value: String) -> String {
    match keys::find(file, path) {
        Some(k) if !k.unit.is_empty() && value.parse::<f64>().is_ok() => {
            format!("{value} [{}]", k.unit)
        }
        _ => value,
    }
}

/// A value for a person: its TOML type, and the value when it is short.
fn found(v: &Value) -> String {
    let shown = v.to_string();
    if shown.len() <= 30 {
        format!("{} {shown}", v.type_str())
    } else {
        v.type_str().to_owned()
    }
}

fn is_number(v: &Value) -> bool {
    matches!(v, Value::Integer(_) | Value::Float(_))
}

fn numbers(v: &Value) -> Option<usize> {
    v.as_array()
        .filter(|a| a.iter().all(is_number))
        .map(Vec::len)
}

/// The closest of `names` to `word`, if it is close (a likely typo), or the only name that is
/// `word` with a suffix (`jump_max` for `jump_max_deg`: the unit left out).
fn suggest<'a>(word: &str, names: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    fn distance(a: &str, b: &str) -> usize {
        let b: Vec<char> = b.chars().collect();
        let mut row: Vec<usize> = (0..=b.len()).collect();
        for (i, ca) in a.chars().enumerate() {
            let mut prev = row[0];
            row[0] = i + 1;
            for (j, cb) in b.iter().enumerate() {
                let cur = row[j + 1];
                row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
                prev = cur;
            }
        }
        row[b.len()]
    }
    let names: Vec<&'a str> = names.into_iter().collect();
    let longer: Vec<&'a str> = names
        .iter()
        .copied()
        .filter(|n| {
            n.strip_prefix(word)
                .is_some_and(|rest| rest.starts_with('_'))
        })
        .collect();
    if let [only] = longer[..] {
        return Some(only);
    }
    names
        .into_iter()
        .map(|n| (distance(word, n), n))
        .filter(|(d, n)| *d <= 2.max(n.len() / 4))
        .min()
        .map(|(_, n)| n)
}

fn unit(k: &Key) -> String {
    if k.unit.is_empty() {
        String::new()
    } else {
        format!(" [{}]", k.unit)
    }
}

/// Checks `v` (the value of key `k` at `path`) and recurses into tables.
fn value(path: &str, k: &Key, v: &Value, out: &mut Vec<Problem>) {
    let wrong = |out: &mut Vec<Problem>| {
        out.push(Problem::new(
            path,
            format!(
                "expected {}{}, found {}",
                k.ty.describe(),
                unit(k),
                found(v)
            ),
        ));
    };
    match k.ty {
        Ty::Num if !is_number(v) => wrong(out),
        Ty::Int if !v.is_integer() => wrong(out),
        Ty::Bool if !v.is_bool() => wrong(out),
        Ty::Str if !v.is_str() => wrong(out),
        Ty::Choice(c) => match v.as_str() {
            Some(s) if c.contains(&s) => {}
            _ => wrong(out),
        },
        Ty::PerJoint if !(is_number(v) || numbers(v).is_some()) => wrong(out),
        Ty::List(n) if numbers(v) != Some(n) => wrong(out),
        Ty::Numbers if numbers(v).is_none_or(|n| n == 0) => wrong(out),
        Ty::Strings if !v.as_array().is_some_and(|a| a.iter().all(Value::is_str)) => {
            wrong(out);
        }
        Ty::KeyPaths
            if !(v.is_str()
                || v.as_array()
                    .is_some_and(|a| !a.is_empty() && a.iter().all(Value::is_str))) =>
        {
            wrong(out);
        }
        Ty::Limit if !(is_number(v) || v.as_str() == Some("none")) => wrong(out),
        Ty::Matrix => {
            let rows = v
                .as_array()
                .is_some_and(|a| a.iter().all(|r| numbers(r).is_some()));
            if !(is_number(v) || numbers(v).is_some() || rows) {
                wrong(out);
            }
        }
        Ty::Model => match v {
            Value::String(s) if s == "robot" => {}
            Value::Table(t) => table(t, &keys::ROBOT, path, out),
            _ => wrong(out),
        },
        Ty::Table(id) => {
            let sec = keys::section(id).expect("every Ty::Table names a section");
            let array = matches!(k.name, "controller" | "joint" | "param");
            match (v, array) {
                (Value::Table(t), false) => table(t, sec, path, out),
                (Value::Array(a), true) if a.iter().all(Value::is_table) => {
                    for (i, t) in a.iter().enumerate() {
                        if let Value::Table(t) = t {
                            table(t, sec, &format!("{path}[{i}]"), out);
                        }
                    }
                }
                (_, true) => out.push(Problem::new(
                    path,
                    format!(
                        "expected an array of tables ([[{path}]], one per {}), found {}",
                        match k.name {
                            "joint" => "joint",
                            "controller" => "controller",
                            _ => "parameter",
                        },
                        found(v)
                    ),
                )),
                _ => wrong(out),
            }
        }
        _ => {}
    }
}

/// Checks table `t` at `prefix` against section `sec`.
pub fn table(t: &Table, sec: &Section, prefix: &str, out: &mut Vec<Problem>) {
    let (kind, tag) = match sec.tag {
        None => (None, None),
        Some((tag, _)) => {
            let kinds = sec.kinds();
            let list = || {
                kinds
                    .iter()
                    .map(|k| format!("\"{k}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            match t.get(tag) {
                None => {
                    out.push(Problem::new(
                        join(prefix, tag),
                        format!("missing: say which {tag} this is, one of {}", list()),
                    ));
                    return;
                }
                Some(Value::String(s)) if kinds.contains(&s.as_str()) => {
                    (Some(s.as_str()), Some(tag))
                }
                Some(v) => {
                    let hint = v
                        .as_str()
                        .and_then(|s| suggest(s, kinds.iter().copied()))
                        .map_or_else(String::new, |s| format!(" (did you mean \"{s}\"?)"));
                    out.push(Problem::new(
                        join(prefix, tag),
                        format!("unknown {tag} {}: expected one of {}{hint}", v, list()),
                    ));
                    return;
                }
            }
        }
    };
    let allowed = sec.keys_for(kind);
    for (name, v) in t {
        let path = join(prefix, name);
        if Some(name.as_str()) == tag {
            continue;
        }
        match allowed.iter().find(|k| k.name == name) {
            Some(k) => value(&path, k, v, out),
            None => {
                let names: Vec<&str> = allowed.iter().map(|k| k.name).collect();
                let hint = suggest(name, names.iter().copied())
                    .map_or_else(String::new, |s| format!(" (did you mean `{s}`?)"));
                // The table by its last name: the merged path of a per-joint table is not
                // the one the user wrote.
                // A table the user writes where it is checked goes by its whole path.
                let unindexed = prefix
                    .strip_suffix(']')
                    .and_then(|p| p.rsplit_once('['))
                    .map_or(prefix, |(p, _)| p);
                let last = if prefix == sec.path || unindexed == sec.path {
                    sec.path
                } else {
                    prefix.rsplit('.').next().unwrap_or(prefix)
                };
                let last = last.split('[').next().unwrap_or(last);
                let what = match (kind, prefix.is_empty()) {
                    (Some(k), _) => format!("[{last}] with {} = \"{k}\"", tag.unwrap_or("")),
                    (None, true) => "a scenario file".to_owned(),
                    (None, false) => format!("[{last}]"),
                };
                out.push(Problem::new(
                    path,
                    format!(
                        "unknown key{hint}; {what} takes {}",
                        if names.is_empty() {
                            "no other keys".to_owned()
                        } else {
                            names.join(", ")
                        }
                    ),
                ));
            }
        }
    }
    for k in allowed {
        if k.default.is_none() && !t.contains_key(k.name) {
            let path = join(prefix, k.name);
            let what = if prefix.is_empty() {
                format!("missing section [{}] ({})", k.name, k.doc)
            } else {
                format!("missing key: {} ({}{})", k.doc, k.ty.describe(), unit(k))
            };
            out.push(Problem::new(path, what));
        }
    }
}

/// Depth to which `path` (dot-separated keys) exists in `t`, and the table reached.
fn depth<'a>(t: &'a Table, path: &[&str]) -> (usize, Option<&'a Table>) {
    let mut cur = t;
    for (i, p) in path.iter().enumerate() {
        let name = p.split('[').next().unwrap_or(p);
        match cur.get(name) {
            Some(Value::Table(next)) => cur = next,
            Some(_) => return (i + 1, None),
            None => return (i, Some(cur)),
        }
    }
    (path.len(), Some(cur))
}

/// The key path the user wrote for `key`, a path of the merged table: a per-joint key
/// (`rig.joint[1].motor.resistance`) is named in `rig.joint[1]` if that joint's own table
/// gives it (or replaces the table that holds it by one of another kind), else in
/// `rig.all`. `raw` is the table as written, before merging.
#[must_use]
pub fn user_key(raw: &Table, key: &str) -> String {
    for section in ["rig", "trajectory"] {
        let Some(rest) = key.strip_prefix(&format!("{section}.joint[")) else {
            continue;
        };
        let Some((index, rest)) = rest.split_once(']') else {
            continue;
        };
        let Ok(i) = index.parse::<usize>() else {
            continue;
        };
        let rest = rest.strip_prefix('.').unwrap_or(rest);
        let sec = raw.get(section).and_then(Value::as_table);
        let all = sec.and_then(|s| s.get("all")).and_then(Value::as_table);
        let joint = sec
            .and_then(|s| s.get("joint"))
            .and_then(Value::as_array)
            .and_then(|a| a.get(i))
            .and_then(Value::as_table);
        let parts: Vec<&str> = if rest.is_empty() {
            Vec::new()
        } else {
            rest.split('.').collect()
        };
        let in_joint = joint.map(|j| depth(j, &parts));
        let in_all = all.map(|a| depth(a, &parts));
        let joint_path = format!("{section}.joint[{i}]");
        let all_path = format!("{section}.all");
        let full = parts.len();
        let (dj, tj) = in_joint.unwrap_or((0, None));
        let (da, ta) = in_all.unwrap_or((0, None));
        let pick_joint = if joint.is_some() && (all.is_none() || (full > 0 && dj == full)) {
            true
        } else if da == full && all.is_some() {
            false
        } else {
            // Missing in both: in the joint if its table there replaces the shared one by
            // one of another kind, or goes deeper.
            let replaced = tj.is_some_and(|t| t.contains_key("kind"))
                && tj.and_then(|t| t.get("kind")) != ta.and_then(|t| t.get("kind"));
            dj > da || (dj == da && dj > 0 && replaced)
        };
        let base = if pick_joint { joint_path } else { all_path };
        return if rest.is_empty() {
            base
        } else {
            format!("{base}.{rest}")
        };
    }
    key.to_owned()
}

/// Line and column of every key of `text` (1-based), by key path (`rig.all.dac.bits`,
/// `controller[2].kp`, `rig.joint[0]`).
#[must_use]
pub fn positions(text: &str) -> HashMap<String, (usize, usize)> {
    let mut out = HashMap::new();
    let Ok(doc) = toml::de::DeTable::parse(text) else {
        return out;
    };
    let line_col = |offset: usize| {
        let before = &text[..offset.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, col)
    };
    fn walk(
        t: &toml::de::DeTable<'_>,
        prefix: &str,
        line_col: &dyn Fn(usize) -> (usize, usize),
        out: &mut HashMap<String, (usize, usize)>,
    ) {
        for (k, v) in t {
            let path = join(prefix, k.get_ref());
            out.entry(path.clone())
                .or_insert_with(|| line_col(k.span().start));
            match v.get_ref() {
                toml::de::DeValue::Table(sub) => walk(sub, &path, line_col, out),
                toml::de::DeValue::Array(a) => {
                    for (i, item) in a.iter().enumerate() {
                        let p = format!("{path}[{i}]");
                        out.entry(p.clone())
                            .or_insert_with(|| line_col(item.span().start));
                        if let toml::de::DeValue::Table(sub) = item.get_ref() {
                            walk(sub, &p, line_col, out);
                        }
                    }
                }
                _ => {}
            }
        }
    }
    walk(doc.get_ref(), "", &line_col, &mut out);
    out
}

/// Puts the line and column on each problem: of its key, else of the closest enclosing key
/// that is in the file.
pub fn locate(problems: &mut [Problem], text: &str) {
    let at = positions(text);
    for p in problems.iter_mut() {
        let mut key = p.key.as_str();
        loop {
            if let Some(pos) = at.get(key) {
                p.at = Some(*pos);
                break;
            }
            match key.rfind(['.', '[']) {
                Some(i) => key = &key[..i],
                None => break,
            }
        }
    }
    problems.sort_by_key(|p| p.at.unwrap_or((usize::MAX, 0)));
}

/// Drops repeated problems (a key of `rig.all` wrong on every joint is reported once).
pub fn dedupe(problems: &mut Vec<Problem>) {
    let mut seen = std::collections::HashSet::new();
    problems.retain(|p| seen.insert((p.key.clone(), p.message.clone())));
}
