//! `fuzzytrack fis show | eval | plot` end to end on the repository's rule bases.
//!
//! Cross-checks, not echoes: `eval` against the closed forms the files are built to equal
//! (`paper-4rule.fis`: `-[tanh(2x) + tanh(2y)]`; `paper-4rule-triangular.fis`:
//! `-[sat(2x) + sat(2y)]`), `--explain` firing strengths against the Gaussian products by
//! hand, and the Lyapunov map's failing fraction against the same grid computed from the
//! closed form. Bad input exits with 2 and names the file or the input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fuzzytrack"));
    c.env("NO_COLOR", "1");
    c
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A rule base of the repository's `fis/` folder.
fn fis(name: &str) -> String {
    let p: PathBuf = [env!("CARGO_MANIFEST_DIR"), "..", "..", "fis", name]
        .iter()
        .collect();
    p.to_str().unwrap().to_owned()
}

/// The paper's normalised controller, as `paper-4rule.fis` says in its header.
fn paper(x: f64, y: f64) -> f64 {
    -((2.0 * x).tanh() + (2.0 * y).tanh())
}

fn sat(s: f64) -> f64 {
    s.clamp(-1.0, 1.0)
}

/// Runs `fis eval FILE x y` and reads the one output line `u = value`.
fn eval_u(file: &str, x: f64, y: f64) -> f64 {
    let (xs, ys) = (x.to_string(), y.to_string());
    let o = run(&["fis", "eval", file, &xs, &ys]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let v = out
        .trim()
        .strip_prefix("u = ")
        .unwrap_or_else(|| panic!("not `u = value`: {out}"));
    v.parse().unwrap()
}

fn eval_json(args: &[&str]) -> serde_json::Value {
    let o = run(args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap()
}

fn assert_bad_input(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "exit code; stderr: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr should contain {n:?}: {err}");
    }
}

#[test]
fn show_prints_variables_terms_and_rules() {
    for file in [fis("paper-4rule.fis"), fis("paper-4rule.toml")] {
        let o = run(&["fis", "show", &file]);
        assert!(o.status.success(), "{}", stderr(&o));
        let s = stdout(&o);
        assert!(
            s.contains("FIS 'paper-4rule' (sugeno): 2 inputs, 1 output, 4 rules"),
            "{s}"
        );
        assert!(
            s.contains("1. e in [-10 10]") && s.contains("2. ed in [-10 10]"),
            "{s}"
        );
        assert!(s.contains("P: gaussmf [0.7071067811865476 1]"), "{s}");
        for rule in [
            "1. If (e is P) and (ed is P) then (u is N) (1)",
            "2. If (e is P) and (ed is N) then (u is Z) (1)",
            "3. If (e is N) and (ed is P) then (u is Z) (1)",
            "4. If (e is N) and (ed is N) then (u is P) (1)",
        ] {
            assert!(s.contains(rule), "missing {rule}: {s}");
        }
    }
    let o = run(&["fis", "show", &fis("pd-7x7.fis")]);
    assert!(o.status.success());
    assert!(stdout(&o).contains("49 rules"));
}

#[test]
fn eval_reproduces_the_closed_forms_of_the_paper_rule_bases() {
    let points = [
        (0.0, 0.0),
        (0.3, -0.1),
        (-0.7, 0.45),
        (1.5, 2.0),
        (-3.0, -0.02),
        (9.5, -9.5),
    ];
    for (x, y) in points {
        let u = eval_u(&fis("paper-4rule.fis"), x, y);
        assert!(
            (u - paper(x, y)).abs() < 1e-12,
            "paper-4rule at ({x}, {y}): {u} vs {}",
            paper(x, y)
        );
        let u = eval_u(&fis("paper-4rule-triangular.fis"), x, y);
        let closed = -(sat(2.0 * x) + sat(2.0 * y));
        assert!(
            (u - closed).abs() < 1e-12,
            "triangular at ({x}, {y}): {u} vs {closed}"
        );
    }
    // Beyond the range the input is clamped, and the file says that changes nothing.
    let o = run(&["fis", "eval", &fis("paper-4rule.fis"), "30", "0.2"]);
    assert!(o.status.success());
    assert!(stderr(&o).contains("input 1 ('e') = 30 is outside its range [-10, 10]"));
    let u: f64 = stdout(&o).trim()[4..].parse().unwrap();
    assert!((u - paper(30.0, 0.2)).abs() < 1e-12);
}

#[test]
fn eval_json_names_inputs_and_outputs() {
    let file = fis("paper-4rule.fis");
    let j = eval_json(&["fis", "eval", &file, "0.3", "-0.1", "--json"]);
    assert_eq!(j["system"], "paper-4rule");
    assert_eq!(j["inputs"]["e"], 0.3);
    assert_eq!(j["inputs"]["ed"], -0.1);
    assert_eq!(j["status"]["u"], "fired");
    let u = j["outputs"]["u"].as_f64().unwrap();
    assert!((u - paper(0.3, -0.1)).abs() < 1e-12);
    assert!(j.get("rules").is_none(), "rules only with --explain");
    // A Mamdani system: its centroid by hand is not simple, but its symmetry is: the
    // MacVicar-Whelan table is odd, u(-e, -ed) = -u(e, ed), and u(e, -e) = 0.
    let file = fis("pd-5x5.fis");
    let a = eval_json(&["fis", "eval", &file, "0.7", "-0.2", "--json"])["outputs"]["u"]
        .as_f64()
        .unwrap();
    let b = eval_json(&["fis", "eval", &file, "-0.7", "0.2", "--json"])["outputs"]["u"]
        .as_f64()
        .unwrap();
    assert!(a > 0.0 && (a + b).abs() < 1e-12, "{a} {b}");
    let z = eval_json(&["fis", "eval", &file, "1.3", "-1.3", "--json"])["outputs"]["u"]
        .as_f64()
        .unwrap();
    assert!(z.abs() < 1e-12, "{z}");
}

#[test]
fn explain_lists_four_rules_whose_strengths_are_the_gaussian_products() {
    let (x, y) = (0.3, -0.1);
    let mu = |v: f64, c: f64| (-(v - c) * (v - c)).exp(); // gaussmf, sigma = 1/sqrt 2
    // Rules (Table 1): (P,P) -> -2, (P,N) -> 0, (N,P) -> 0, (N,N) -> +2.
    let expected = [
        (mu(x, 1.0) * mu(y, 1.0), -2.0),
        (mu(x, 1.0) * mu(y, -1.0), 0.0),
        (mu(x, -1.0) * mu(y, 1.0), 0.0),
        (mu(x, -1.0) * mu(y, -1.0), 2.0),
    ];
    let file = fis("paper-4rule.fis");
    let j = eval_json(&["fis", "eval", &file, "0.3", "-0.1", "--explain", "--json"]);
    let rules = j["rules"].as_array().unwrap();
    assert_eq!(rules.len(), 4);
    let mut sum = 0.0;
    let mut weighted = 0.0;
    for (r, (w, z)) in rules.iter().zip(expected) {
        let s = r["strength"].as_f64().unwrap();
        assert!((s - w).abs() < 1e-14, "rule {}: {s} vs {w}", r["rule"]);
        assert!((r["ln_strength"].as_f64().unwrap() - w.ln()).abs() < 1e-12);
        sum += s;
        weighted += s * z;
    }
    // The strengths sum to the product of each input's membership sums...
    let total = (mu(x, -1.0) + mu(x, 1.0)) * (mu(y, -1.0) + mu(y, 1.0));
    assert!((sum - total).abs() < 1e-14, "{sum} vs {total}");
    // ...and their weighted average is the output (wtaver).
    let u = j["outputs"]["u"].as_f64().unwrap();
    assert!((u - weighted / sum).abs() < 1e-12);
    assert!((j["memberships"]["e"]["P"].as_f64().unwrap() - mu(x, 1.0)).abs() < 1e-15);
    assert_eq!(j["log_space"], true);

    // The text form: one line per rule with its strength, and their sum.
    let o = run(&["fis", "eval", &file, "0.3", "-0.1", "--explain"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    let lines: Vec<&str> = s.lines().filter(|l| l.contains(" w = ")).collect();
    assert_eq!(lines.len(), 4, "{s}");
    assert!(lines[0].contains("If (e is P) and (ed is P) then (u is N)"));
    let printed: f64 = s
        .lines()
        .find_map(|l| l.strip_prefix("sum of firing strengths: "))
        .expect("a sum line")
        .parse()
        .unwrap();
    assert!((printed - total).abs() < 1e-14);
}

#[test]
fn bad_inputs_exit_2_and_name_the_input() {
    let file = fis("paper-4rule.fis");
    assert_bad_input(
        &run(&["fis", "eval", &file, "0.3"]),
        &["paper-4rule.fis", "2 inputs (e, ed)", "got 1 value"],
    );
    assert_bad_input(
        &run(&["fis", "eval", &file, "0.3", "0.1", "0.2"]),
        &["2 inputs", "got 3 values"],
    );
    assert_bad_input(
        &run(&["fis", "eval", &file, "0.3", "abc"]),
        &["input 2 ('ed')", "'abc' is not a number"],
    );
    for v in ["nan", "inf", "1e400"] {
        assert_bad_input(
            &run(&["fis", "eval", &file, v, "0"]),
            &["input 1 ('e')", &format!("'{v}' is not a finite number")],
        );
    }
    // A leading '-' that is not a number is an option to clap; after `--` it is a value.
    assert_bad_input(
        &run(&["fis", "eval", &file, "--", "0.3", "-inf"]),
        &["input 2 ('ed')", "not a finite number"],
    );
    assert_bad_input(&run(&["fis", "eval", &file, "0.3", "-inf"]), &["-i"]);
}

#[test]
fn missing_or_malformed_files_exit_2_and_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.fis");
    let m = missing.to_str().unwrap();
    for args in [
        vec!["fis", "show", m],
        vec!["fis", "eval", m, "0", "0"],
        vec![
            "fis",
            "plot",
            m,
            "--out",
            dir.path().join("o").to_str().unwrap(),
        ],
    ] {
        assert_bad_input(&run(&args), &["nope.fis", "No such file"]);
    }
    assert!(
        !dir.path().join("o").exists(),
        "no folder for a failed plot"
    );

    let bad = dir.path().join("broken.fis");
    let text = std::fs::read_to_string(fis("paper-4rule.fis"))
        .unwrap()
        .replace(
            "MF2='P':'gaussmf',[0.7071067811865476 1]",
            "MF2='P':'gaussmf',[0 1]",
        );
    std::fs::write(&bad, text).unwrap();
    let b = bad.to_str().unwrap();
    assert_bad_input(
        &run(&["fis", "show", b]),
        &["broken.fis", "input 'e' term 'P'", "sigma must be positive"],
    );
    std::fs::write(&bad, "[System]\nName='x'\nType='sugeno'\nColour='blue'\n").unwrap();
    assert_bad_input(
        &run(&["fis", "eval", b, "1"]),
        &["broken.fis", "line 4", "unknown key 'Colour'"],
    );
    let txt = dir.path().join("rules.txt");
    std::fs::write(&txt, "").unwrap();
    assert_bad_input(
        &run(&["fis", "show", txt.to_str().unwrap()]),
        &["rules.txt", "unknown file extension"],
    );
}

/// A minimal well-formedness check of XML: every element closed in order, one root. (Also
/// runs python's parser when python3 is installed.)
fn assert_well_formed(path: &Path) {
    let s = std::fs::read_to_string(path).unwrap();
    let mut stack: Vec<String> = Vec::new();
    let mut roots = 0;
    let mut rest = s.as_str();
    while let Some(start) = rest.find('<') {
        let end = rest[start..].find('>').expect("unclosed tag") + start;
        let tag = &rest[start + 1..end];
        rest = &rest[end + 1..];
        if tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(
                stack.pop().as_deref(),
                Some(name.trim()),
                "{}",
                path.display()
            );
        } else {
            let name = tag.split_whitespace().next().unwrap().trim_end_matches('/');
            if stack.is_empty() {
                roots += 1;
            }
            if !tag.ends_with('/') {
                stack.push(name.to_owned());
            }
        }
    }
    assert!(stack.is_empty() && roots == 1, "{}", path.display());
    assert!(s.trim_start().starts_with("<svg"), "{}", path.display());
    if let Ok(o) = Command::new("python3")
        .args([
            "-c",
            "import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])",
        ])
        .arg(path)
        .output()
    {
        assert!(o.status.success(), "{}: {}", path.display(), stderr(&o));
    }
}

/// A figure's text with XML's character entities decoded, to search it for labels.
fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name))
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .replace("&apos;", "'")
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

/// The reported "fails ... on X %" of the Lyapunov map.
fn fails_percent(summary: &str) -> f64 {
    let line = summary
        .lines()
        .find(|l| l.contains("lyapunov.svg"))
        .unwrap();
    let before = line.split(" % ").next().unwrap();
    before.rsplit(' ').next().unwrap().parse().unwrap()
}

#[test]
fn plot_writes_parseable_figures_with_labels_legends_and_the_lyapunov_region() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p4");
    let n = 41usize;
    let o = run(&[
        "fis",
        "plot",
        &fis("paper-4rule.fis"),
        "--out",
        out.to_str().unwrap(),
        "--resolution",
        &n.to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let names = [
        ".fuzzytrack",
        "input1-e.svg",
        "input2-ed.svg",
        "output1-u.svg",
        "surface.svg",
        "lyapunov.svg",
    ];
    let mut files: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let mut expected: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(files, expected);
    for f in &names[1..] {
        assert_well_formed(&out.join(f));
    }

    let e = read(&out, "input1-e.svg");
    assert!(e.contains("e (input 1, range [-10 10])"), "x axis label");
    assert!(e.contains("degree of membership"), "y axis label");
    assert!(e.contains("N: gaussmf [0.7071 -1]") && e.contains("P: gaussmf [0.7071 1]"));
    let u = read(&out, "output1-u.svg");
    assert!(u.contains("u (output 1, range [-2 2])") && u.contains("Z: constant [0]"));

    let s = read(&out, "surface.svg");
    assert!(
        s.contains("e (input 1, range [-10 10])") && s.contains("ed (input 2, range [-10 10])")
    );
    assert!(s.contains("u (output 1, range [-2 2])"), "colour bar label");
    assert!(s.contains("contours of u every 0.5"), "legend");
    assert!(s.matches("<rect").count() > n, "a heat map of cells");
    assert!(s.matches("<polyline").count() > 50, "contour lines");

    let l = read(&out, "lyapunov.svg");
    assert!(l.contains("e·ed + α·ed·u"), "the condition in the legend");
    assert!(l.contains("fails:") && l.contains("holds:"));
    assert!(l.contains("fill=\"#F4C3C3\""), "a shaded failing region");

    // The failing fraction against the same grid from the closed form.
    let node = |i: usize| -10.0 + 20.0 * i as f64 / (n - 1) as f64;
    let mut fails = 0;
    for k in 0..n - 1 {
        for i in 0..n - 1 {
            let (x, y) = (0.5 * (node(i) + node(i + 1)), 0.5 * (node(k) + node(k + 1)));
            if x * y + y * paper(x, y) > 0.0 {
                fails += 1;
            }
        }
    }
    let expected = 100.0 * fails as f64 / ((n - 1) * (n - 1)) as f64;
    let reported = fails_percent(&stdout(&o));
    assert!(
        (reported - expected).abs() <= 0.05 + 1e-9,
        "{reported} vs {expected}"
    );
    assert!(reported > 1.0 && reported < 99.0);
}

#[test]
fn plot_in_physical_units_labels_the_axes_with_units() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("phys");
    let o = run(&[
        "fis",
        "plot",
        &fis("paper-4rule.fis"),
        "--out",
        out.to_str().unwrap(),
        "--resolution",
        "31",
        "--e-scale",
        "10",
        "--ed-scale",
        "0.05",
        "--output-scale",
        "5",
        "--alpha",
        "0.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["surface.svg", "lyapunov.svg"] {
        let s = read(&out, f);
        assert!(
            s.contains("e [rad]") && s.contains("input 'e' = 10 × e"),
            "{f}"
        );
        assert!(
            s.contains("ed [rad/s]") && s.contains("input 'ed' = 0.05 × ed"),
            "{f}"
        );
    }
    let s = read(&out, "surface.svg");
    assert!(s.contains("u [command unit] = 5 × output 'u'"));
    assert!(read(&out, "lyapunov.svg").contains("α = 0.5"));
    // The membership functions keep the rule base's axis and add the controller's on top.
    let e = read(&out, "input1-e.svg");
    assert!(e.contains("e (input 1, range [-10 10])"));
    assert!(e.contains("controller's e [rad]; input 'e' = 10 × e"));
    assert!(read(&out, "output1-u.svg").contains("u [command unit] = 5 × output 'u'"));
    // Scaled ranges: e in [-1, 1] rad, ed in [-200, 200] rad/s.
    assert!(
        s.contains("\n-200\n") && s.contains("\n-1\n"),
        "ticks of the scaled ranges"
    );
}

#[test]
fn plot_refuses_an_existing_folder_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figs");
    let file = fis("pd-5x5.fis");
    // An earlier plot (fuzzytrack's folder), with a file added since.
    let o = run(&[
        "fis",
        "plot",
        &file,
        "--out",
        out.to_str().unwrap(),
        "--resolution",
        "5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(out.join("old.txt"), "keep me").unwrap();
    let o = run(&[
        "fis",
        "plot",
        &file,
        "--out",
        out.to_str().unwrap(),
        "--resolution",
        "11",
    ]);
    assert_bad_input(&o, &["figs", "already exists", "--force"]);
    assert!(out.join("old.txt").exists(), "left untouched");
    let o = run(&[
        "fis",
        "plot",
        &file,
        "--out",
        out.to_str().unwrap(),
        "--resolution",
        "11",
        "--force",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join("old.txt").exists(), "replaced as a whole");
    assert!(out.join("lyapunov.svg").exists());
}

#[test]
fn plot_defaults_to_results_fis_stem_and_hints_at_the_sign_of_alpha() {
    let dir = tempfile::tempdir().unwrap();
    let o = bin()
        .current_dir(dir.path())
        .args(["fis", "plot", &fis("pd-7x7.fis"), "--resolution", "21"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.path().join("results").join("fis-pd-7x7");
    assert!(out.join("surface.svg").exists() && out.join("input1-e.svg").exists());
    // The PD table's output grows with e and ed: eq. (24) needs alpha < 0 for it.
    assert!(stderr(&o).contains("needs alpha < 0"), "{}", stderr(&o));
    let with_one = fails_percent(&stdout(&o));
    let o = run(&[
        "fis",
        "plot",
        &fis("pd-7x7.fis"),
        "--resolution",
        "21",
        "--alpha",
        "-1",
        "--out",
        dir.path().join("neg").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("needs alpha"));
    assert!(fails_percent(&stdout(&o)) < with_one);
}

#[test]
fn plot_rejects_bad_options() {
    let dir = tempfile::tempdir().unwrap();
    let file = fis("paper-4rule.fis");
    let out = dir.path().join("x");
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (vec!["--resolution", "2"], "--resolution 2"),
        (vec!["--resolution", "5000"], "--resolution 5000"),
        (vec!["--alpha", "nan"], "--alpha NaN"),
        (vec!["--e-scale", "0"], "--e-scale 0"),
        (vec!["--output-scale", "inf"], "--output-scale inf"),
    ] {
        let mut a = vec!["fis", "plot", &file, "--out", o];
        a.extend(args);
        assert_bad_input(&run(&a), &[needle]);
    }
    assert!(!out.exists());
}

#[test]
fn plot_of_a_one_input_system_draws_its_response_curve() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("ramp.fis");
    std::fs::write(
        &file,
        "[System]\nName='ramp'\nType='sugeno'\nNumInputs=1\nNumOutputs=1\nNumRules=2\n\
         AndMethod='prod'\nOrMethod='probor'\nImpMethod='prod'\nAggMethod='sum'\n\
         DefuzzMethod='wtaver'\n\n[Input1]\nName='x'\nRange=[0 1]\nNumMFs=2\n\
         MF1='lo':'linzmf',[0 1]\nMF2='hi':'linsmf',[0 1]\n\n[Output1]\nName='y'\n\
         Range=[0 10]\nNumMFs=2\nMF1='zero':'constant',[0]\nMF2='ten':'linear',[5 5]\n\n\
         [Rules]\n1, 1 (1) : 1\n2, 2 (1) : 1\n",
    )
    .unwrap();
    // y = (1 - x) * 0 + x * (5x + 5) with weights summing to 1.
    let j = eval_json(&["fis", "eval", file.to_str().unwrap(), "0.5", "--json"]);
    assert!((j["outputs"]["y"].as_f64().unwrap() - 0.5 * 7.5).abs() < 1e-12);
    let out = dir.path().join("figs");
    let o = run(&[
        "fis",
        "plot",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("response.svg").exists() && !out.join("lyapunov.svg").exists());
    assert_well_formed(&out.join("response.svg"));
    assert_well_formed(&out.join("output1-y.svg"));
    let y = read(&out, "output1-y.svg");
    assert!(y.contains("ten: linear [5 5] (depends on the inputs; not drawn)"));
}
