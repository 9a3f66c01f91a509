//! Preparation of the raw TOML table before it is read: non-finite numbers are rejected with
//! their key path, and per-joint sections are expanded from `all` (shared by every joint) and
//! `joint` (one table per joint, overriding `all` key by key).

use toml::{Table, Value};

/// A key path and what is wrong there.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// Key path, e.g. `rig.all.motor.resistance`.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

/// Every NaN or infinite number in `table`, in document order.
pub fn all_non_finite(table: &Table, prefix: &str) -> Vec<Problem> {
    let mut out = Vec::new();
    fn walk(v: &Value, path: &str, out: &mut Vec<Problem>) {
        match v {
            Value::Float(f) if !f.is_finite() => out.push(Problem {
                key: path.to_owned(),
                message: format!("{f} is not a finite number"),
            }),
            Value::Table(t) => {
                for (k, v) in t {
                    walk(v, &join(path, k), out);
                }
            }
            Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    walk(x, &format!("{path}[{i}]"), out);
                }
            }
            _ => {}
        }
    }
    for (k, v) in table {
        walk(v, &join(prefix, k), &mut out);
    }
    out
}

/// `prefix.key`, or `key` at the top.
pub fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_owned()
    } else {
        format!("{prefix}.{key}")
    }
}

/// Replaces the table at `section` (`rig` or `trajectory`) by `{ joint = [ ... ] }` with one
/// merged table per joint.
///
/// - `all` alone: every joint gets a copy of it;
/// - `joint` alone: exactly `dof` tables, used as they are;
/// - both: joint `i` is `all` overridden by `joint[i]`, key by key, recursively; a sub-table
///   whose `kind` differs from the one in `all` replaces it whole.
pub fn expand_joints(root: &mut Table, section: &str, dof: usize) -> Result<(), Problem> {
    let problem = |key: String, message: String| Problem { key, message };
    let Some(value) = root.get_mut(section) else {
        return Err(problem(
            section.to_owned(),
            "missing section: give [".to_owned()
                + section
                + ".all] or one [["
                + section
                + ".joint]] per joint",
        ));
    };
    let Value::Table(table) = value else {
        return Err(problem(section.to_owned(), "must be a table".to_owned()));
    };
    for key in table.keys() {
        if key != "all" && key != "joint" {
            return Err(problem(
                join(section, key),
                format!("unknown key: [{section}] holds only `all` and `joint`"),
            ));
        }
    }
    let all = match table.remove("all") {
        None => None,
        Some(Value::Table(t)) => Some(t),
        Some(_) => return Err(problem(join(section, "all"), "must be a table".to_owned())),
    };
    let joints = match table.remove("joint") {
        None => None,
        Some(Value::Array(a)) => Some(a),
        Some(_) => {
            return Err(problem(
                join(section, "joint"),
                "must be an array of tables ([[".to_owned() + section + ".joint]])",
            ));
        }
    };
    let merged: Vec<Value> = match (all, joints) {
        (None, None) => {
            return Err(problem(
                section.to_owned(),
                format!("give [{section}.all] or one [[{section}.joint]] per joint"),
            ));
        }
        (Some(all), None) => (0..dof).map(|_| Value::Table(all.clone())).collect(),
        (all, Some(joints)) => {
            if joints.len() != dof {
                return Err(problem(
                    join(section, "joint"),
                    format!(
                        "has {} entries but the robot has {dof} joints",
                        joints.len()
                    ),
                ));
            }
            joints
                .into_iter()
                .enumerate()
                .map(|(i, j)| match j {
                    Value::Table(t) => Ok(Value::Table(match &all {
                        Some(a) => merge(a.clone(), t),
                        None => t,
                    })),
                    _ => Err(problem(
                        format!("{section}.joint[{i}]"),
                        "must be a table".to_owned(),
                    )),
                })
                .collect::<Result<_, _>>()?
        }
    };
    table.insert("joint".to_owned(), Value::Array(merged));
    Ok(())
}

/// `base` overridden by `over`, recursively.
fn merge(mut base: Table, over: Table) -> Table {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(Value::Table(b)), Value::Table(o))
                if b.get("kind") == o.get("kind") || o.get("kind").is_none() =>
            {
                let b = std::mem::take(b);
                base.insert(k, Value::Table(merge(b, o)));
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
    base
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(s: &str) -> Table {
        s.parse().unwrap()
    }

    #[test]
    fn all_is_overridden_by_joint_key_by_key() {
        let mut t = table(
            "[rig.all.motor]\nr = 1\nl = 2\n[[rig.joint]]\n[[rig.joint]]\nmotor = { r = 5 }\n",
        );
        expand_joints(&mut t, "rig", 2).unwrap();
        let j = t["rig"]["joint"].as_array().unwrap();
        assert_eq!(j[0]["motor"]["r"].as_integer(), Some(1));
        assert_eq!(j[1]["motor"]["r"].as_integer(), Some(5));
        assert_eq!(j[1]["motor"]["l"].as_integer(), Some(2));
    }

    #[test]
    fn a_different_kind_replaces_the_table() {
        let mut t = table(
            "[rig.all.drive]\nkind = \"a\"\nx = 1\n[[rig.joint]]\ndrive = { kind = \"b\", y = 2 }\n",
        );
        expand_joints(&mut t, "rig", 1).unwrap();
        let d = &t["rig"]["joint"][0]["drive"];
        assert!(d.get("x").is_none());
        assert_eq!(d["y"].as_integer(), Some(2));
    }

    #[test]
    fn joint_count_and_stray_keys_are_checked() {
        let mut t = table("[[rig.joint]]\n");
        assert_eq!(
            expand_joints(&mut t, "rig", 2).unwrap_err().key,
            "rig.joint"
        );
        let mut t = table("[rig]\nfoo = 1\n");
        assert_eq!(expand_joints(&mut t, "rig", 2).unwrap_err().key, "rig.foo");
    }

    #[test]
    fn non_finite_numbers_are_found_with_their_path() {
        let t = table("[a]\nb = [1.0, nan]\n");
        assert_eq!(all_non_finite(&t, "")[0].key, "a.b[1]");
        let t = table("[a]\nb = -inf\nc = [nan, 1.0]\n");
        let keys: Vec<String> = all_non_finite(&t, "").into_iter().map(|p| p.key).collect();
        assert_eq!(keys, ["a.b", "a.c[0]"]);
    }
}
