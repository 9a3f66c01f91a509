//! `fuzzytrack robots` and `fuzzytrack dynamics`: the paper's arm from its closed form and from
//! its URDF agree, the JSON has the documented keys, inverse and forward dynamics invert each
//! other through the command line, and bad values are rejected naming the option.

use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fuzzytrack"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .unwrap()
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = run(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn robots_lists_the_built_ins() {
    let o = run(&["robots"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for name in [
        "planar2",
        "paper-2link",
        "puma560",
        "panda",
        "planar3-vertical",
    ] {
        assert!(text.contains(name), "{text}");
    }
}

#[test]
fn closed_form_and_urdf_agree_through_the_cli() {
    let args = [
        "--q", "0.3,-1.1", "--qd", "0.5,2.0", "--qdd", "1.0,-3.0", "--json",
    ];
    let a = json(&[&["dynamics", "planar2"], &args[..]].concat());
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/paper-2link.urdf");
    let b = json(&[&["dynamics", urdf], &args[..]].concat());
    for key in ["gravity", "bias", "tau"] {
        for (x, y) in floats(&a[key]).iter().zip(floats(&b[key])) {
            assert!((x - y).abs() < 1e-12, "{key}: {x} vs {y}");
        }
    }
    for key in ["mass_matrix", "coriolis_matrix"] {
        for (ra, rb) in a[key]
            .as_array()
            .unwrap()
            .iter()
            .zip(b[key].as_array().unwrap())
        {
            for (x, y) in floats(ra).iter().zip(floats(rb)) {
                assert!((x - y).abs() < 1e-12, "{key}: {x} vs {y}");
            }
        }
    }
    assert_eq!(b["joints"], serde_json::json!(["joint1", "joint2"]));
}

#[test]
fn inverse_then_forward_dynamics_gives_back_the_acceleration() {
    let q = "0.1,0.7,-2.9,0.3,0.8,-0.4";
    let qd = "0.2,-0.1,0.3,1.0,-0.5,0.25";
    let t = json(&[
        "dynamics",
        "puma560",
        "--q",
        q,
        "--qd",
        qd,
        "--qdd",
        "1,2,-1,0.5,3,-2",
        "--json",
    ]);
    let tau: Vec<String> = floats(&t["tau"]).iter().map(|x| format!("{x:e}")).collect();
    let f = json(&[
        "dynamics",
        "puma560",
        "--q",
        q,
        "--qd",
        qd,
        "--tau",
        &tau.join(","),
        "--json",
    ]);
    for (x, y) in floats(&f["qdd"])
        .iter()
        .zip([1.0, 2.0, -1.0, 0.5, 3.0, -2.0])
    {
        assert!((x - y).abs() < 1e-9, "{x} vs {y}");
    }
    assert_eq!(t["mass_matrix"].as_array().unwrap().len(), 6);
    assert!(t.get("qdd").is_none() && f.get("tau").is_none());
}

#[test]
fn gravity_can_be_overridden() {
    let down = json(&[
        "dynamics",
        "planar3-vertical",
        "--q",
        "0.2,0.3,0.1",
        "--json",
    ]);
    let none = json(&[
        "dynamics",
        "planar3-vertical",
        "--q",
        "0.2,0.3,0.1",
        "--gravity",
        "0,0,0",
        "--json",
    ]);
    assert!(floats(&down["gravity"]).iter().any(|g| g.abs() > 0.1));
    assert!(floats(&none["gravity"]).iter().all(|g| *g == 0.0));
}

#[test]
fn bad_values_are_rejected_naming_the_option() {
    for (args, needle) in [
        (
            vec!["dynamics", "planar2", "--q", "0.1"],
            "--q: 1 values given",
        ),
        (vec!["dynamics", "planar2", "--q", "0.1,x"], "--q: \"x\""),
        (
            vec!["dynamics", "planar2", "--q", "0.1,nan"],
            "--q: \"nan\"",
        ),
        (
            vec!["dynamics", "planar2", "--q", "0,0", "--qd", "1,2,3"],
            "--qd: 3 values",
        ),
        (vec!["dynamics", "r2d2", "--q", "0"], "r2d2"),
        (
            vec![
                "dynamics", "planar2", "--q", "0,0", "--qdd", "0,0", "--tau", "0,0",
            ],
            "cannot be used with",
        ),
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn compare_runs_the_puma_study_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("puma");
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/puma560.toml");
    let o = run(&[
        "compare",
        scenario,
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["scenario"]["joints"], 6);
    assert_eq!(j["units"]["command"], "N m");
    let names: Vec<&str> = j["controllers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["PD", "FLC", "CTC", "SMC", "PD+G"]);
    for (f, label) in [
        ("rms", "joint 6"),
        ("emax", "joint 6"),
        ("tracking-PD+G", "joint 6"),
        ("sliding-surfaces", "s, joint 6"),
        ("command-SMC", "(f) joint 6"),
    ] {
        let svg = std::fs::read_to_string(out.join(format!("figures/{f}.svg"))).unwrap();
        assert!(svg.contains(label), "{f} labels all six joints");
    }
}
