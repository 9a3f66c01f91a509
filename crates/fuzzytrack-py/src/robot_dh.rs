//! `Robot.from_dh(table, masses, coms, inertias, ...)`: a DH chain from arrays. The arrays
//! become the `[[link]]` tables of a DH file (`fuzzytrack::model::dh`), which the file loader
//! then reads: the same conventions, the same checks and the same messages (`link[i].mass =
//! -1: ...`, row `i` of the arrays being `link[i]`), with `Robot.from_dh` in place of the file
//! name.

use fuzzytrack::model::Chain;
use fuzzytrack::model::dh;
use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pyo3::prelude::*;
use toml::{Table, Value};

use crate::arrays;
use crate::errors;

/// What names the arrays in messages.
pub const ORIGIN: &str = "Robot.from_dh";

/// The arrays and options of `Robot.from_dh`, as Python passed them.
pub struct DhArrays<'a, 'py> {
    pub table: &'a PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    pub masses: &'a PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    pub coms: &'a PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    pub inertias: &'a PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    pub convention: &'a str,
    pub joints: Option<&'a Bound<'py, PyAny>>,
    pub qlim: Option<&'a PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
    pub per_joint: [(&'static str, Option<&'a Bound<'py, PyAny>>); 5],
    pub waive_triangle_inequality: Option<&'a Bound<'py, PyAny>>,
    pub link_names: Option<Vec<String>>,
    pub joint_names: Option<Vec<String>>,
    pub name: &'a str,
    pub base_placement: Option<([f64; 3], [f64; 3])>,
}

/// The rows of `value`, each of `width` numbers (`width` 0: one number per row).
fn rows(
    value: &PyArrayLikeDyn<'_, f64, AllowTypeChange>,
    name: &str,
    n: Option<usize>,
    width: &[usize],
) -> PyResult<Vec<Vec<f64>>> {
    let view = value.as_array();
    let shape = view.shape().to_vec();
    let expected = || {
        let rows = n.map_or_else(|| "n".to_owned(), |n| n.to_string());
        let dims: Vec<String> = std::iter::once(rows)
            .chain(width.iter().map(ToString::to_string))
            .collect();
        format!(
            "({}{})",
            dims.join(", "),
            if width.is_empty() { "," } else { "" }
        )
    };
    if shape.len() != 1 + width.len()
        || shape[1..] != *width
        || n.is_some_and(|n| shape[0] != n)
        || shape[0] == 0
    {
        return Err(errors::shape(format!(
            "{name}: shape {shape:?}; expected {}{}",
            expected(),
            if n.is_some() {
                ", one row per row of the DH table"
            } else {
                ", one row [a, alpha, d, theta] per joint"
            }
        )));
    }
    let per_row: usize = width.iter().product();
    let flat: Vec<f64> = view.iter().copied().collect();
    Ok(flat.chunks(per_row.max(1)).map(<[f64]>::to_vec).collect())
}

fn float_array(values: &[f64]) -> Value {
    Value::Array(values.iter().map(|&x| Value::Float(x)).collect())
}

/// The joint kinds: `None` (all revolute), a string of `R`/`P` letters or a list of
/// `"revolute"`/`"prismatic"`.
fn joint_kinds(joints: Option<&Bound<'_, PyAny>>, n: usize) -> PyResult<Vec<&'static str>> {
    let Some(joints) = joints else {
        return Ok(vec!["revolute"; n]);
    };
    let words: Vec<String> = if let Ok(letters) = joints.extract::<String>() {
        letters.chars().map(String::from).collect()
    } else {
        joints.extract::<Vec<String>>().map_err(|_| {
            errors::robot(format!(
                "{ORIGIN}: joints: expected a string of R and P letters or a list of \"revolute\" and \"prismatic\""
            ))
        })?
    };
    if words.len() != n {
        return Err(errors::shape(format!(
            "joints: {} joints given, the DH table has {n} rows",
            words.len()
        )));
    }
    words
        .iter()
        .enumerate()
        .map(|(i, w)| match w.to_ascii_lowercase().as_str() {
            "r" | "revolute" => Ok("revolute"),
            "p" | "prismatic" => Ok("prismatic"),
            _ => Err(errors::robot(format!(
                "{ORIGIN}: joints[{i}] = {w:?}: expected R or revolute, P or prismatic"
            ))),
        })
        .collect()
}

/// `n` booleans from a bool or a sequence of them.
fn flags(value: Option<&Bound<'_, PyAny>>, name: &str, n: usize) -> PyResult<Vec<bool>> {
    let Some(value) = value else {
        return Ok(vec![false; n]);
    };
    if let Ok(b) = value.extract::<bool>() {
        return Ok(vec![b; n]);
    }
    let v: Vec<bool> = value
        .extract()
        .map_err(|_| errors::param(format!("{name}: expected a bool or a sequence of bools")))?;
    if v.len() != n {
        return Err(errors::shape(format!(
            "{name}: {} values, the DH table has {n} rows",
            v.len()
        )));
    }
    Ok(v)
}

/// Names given or `prefix1`, `prefix2`, ...
fn names(given: Option<Vec<String>>, what: &str, prefix: &str, n: usize) -> PyResult<Vec<String>> {
    match given {
        Some(v) if v.len() != n => Err(errors::shape(format!(
            "{what}: {} names, the DH table has {n} rows",
            v.len()
        ))),
        Some(v) => Ok(v),
        None => Ok((1..=n).map(|i| format!("{prefix}{i}")).collect()),
    }
}

/// The DH file the arrays describe, as TOML text.
fn to_toml(a: &DhArrays<'_, '_>) -> PyResult<String> {
    if !matches!(a.convention, "standard" | "modified") {
        return Err(errors::robot(format!(
            "{ORIGIN}: convention = {:?}: expected \"standard\" or \"modified\"",
            a.convention
        )));
    }
    let table = rows(a.table, "table", None, &[4])?;
    let n = table.len();
    let masses = rows(a.masses, "masses", Some(n), &[])?;
    let coms = rows(a.coms, "coms", Some(n), &[3])?;
    let inertias = match a.inertias.as_array().shape() {
        [_, 3] => rows(a.inertias, "inertias", Some(n), &[3])?
            .into_iter()
            .map(|d| vec![d[0], 0.0, 0.0, 0.0, d[1], 0.0, 0.0, 0.0, d[2]])
            .collect(),
        _ => rows(a.inertias, "inertias", Some(n), &[3, 3]).map_err(|_| {
            errors::shape(format!(
                "inertias: shape {:?}; expected ({n}, 3, 3) (about each centre of mass, in DH frame i) or ({n}, 3) (the diagonal)",
                a.inertias.as_array().shape()
            ))
        })?,
    };
    let qlim = a.qlim.map(|q| rows(q, "qlim", Some(n), &[2])).transpose()?;
    let mut per_joint = Vec::new();
    for (key, value) in &a.per_joint {
        if let Some(v) = value {
            let v = arrays::broadcast(arrays::per_joint(v, key)?, n);
            if v.len() != n {
                return Err(errors::shape(format!(
                    "{key}: {} values, the DH table has {n} rows",
                    v.len()
                )));
            }
            per_joint.push((*key, v));
        }
    }
    let kinds = joint_kinds(a.joints, n)?;
    let waive = flags(a.waive_triangle_inequality, "waive_triangle_inequality", n)?;
    let link_names = names(a.link_names.clone(), "link_names", "link", n)?;
    let joint_names = names(a.joint_names.clone(), "joint_names", "joint", n)?;

    let mut links = Vec::with_capacity(n);
    for i in 0..n {
        let [a_i, alpha, d, theta] = [table[i][0], table[i][1], table[i][2], table[i][3]];
        let inertia = &inertias[i];
        for (r, c) in [(0, 1), (0, 2), (1, 2)] {
            if inertia[3 * r + c].to_bits() != inertia[3 * c + r].to_bits() {
                return Err(errors::robot(format!(
                    "{ORIGIN}: inertias[{i}] is not symmetric: [{r}][{c}] = {} but [{c}][{r}] = {}",
                    inertia[3 * r + c],
                    inertia[3 * c + r]
                )));
            }
        }
        let mut link = Table::new();
        link.insert("name".into(), link_names[i].clone().into());
        link.insert("joint_name".into(), joint_names[i].clone().into());
        link.insert("joint".into(), kinds[i].into());
        link.insert("a".into(), a_i.into());
        link.insert("alpha".into(), alpha.into());
        link.insert("d".into(), d.into());
        link.insert("theta".into(), theta.into());
        link.insert("mass".into(), masses[i][0].into());
        link.insert("com".into(), float_array(&coms[i]));
        let mut it = Table::new();
        for (key, k) in [
            ("ixx", 0),
            ("iyy", 4),
            ("izz", 8),
            ("ixy", 1),
            ("ixz", 2),
            ("iyz", 5),
        ] {
            it.insert(key.into(), inertia[k].into());
        }
        link.insert("inertia".into(), Value::Table(it));
        if let Some(q) = &qlim {
            link.insert("qlim".into(), float_array(&q[i]));
        }
        for (key, v) in &per_joint {
            link.insert((*key).into(), v[i].into());
        }
        if waive[i] {
            link.insert("waive_triangle_inequality".into(), true.into());
        }
        links.push(Value::Table(link));
    }
    let mut root = Table::new();
    root.insert("name".into(), a.name.into());
    root.insert("convention".into(), a.convention.into());
    if let Some((xyz, rpy)) = a.base_placement {
        let mut p = Table::new();
        p.insert("xyz".into(), float_array(&xyz));
        p.insert("rpy".into(), float_array(&rpy));
        root.insert("base_placement".into(), Value::Table(p));
    }
    root.insert("link".into(), Value::Array(links));
    toml::to_string(&root).map_err(|e| errors::robot(format!("{ORIGIN}: {e}")))
}

/// The chain the arrays describe, read by the DH file loader.
pub fn chain(a: &DhArrays<'_, '_>) -> PyResult<Chain> {
    let text = to_toml(a)?;
    dh::from_str(&text, ORIGIN).map_err(errors::robot)
}
