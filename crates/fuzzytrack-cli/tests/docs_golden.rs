//! Golden tests of the published numbers. Each output listed in `docs/results/commands.txt` is
//! rerun and its table compared with the committed `docs/results/NAME.txt`; the README's copy
//! of the paper's table is compared with that file; and every table of `docs/reproduction.md`
//! that carries a `<!-- golden: NAME -->` marker is checked, cell by cell, against a fresh run
//! at the precision it prints, and (for outputs run with `--digits`) for printing no more
//! digits than the model supports. A change that moves a published number therefore fails here
//! until the docs are regenerated with `scripts/make-docs.sh` (and the prose tables updated).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use serde_json::Value;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// `fuzzytrack ARGS` from the repository root (scenario paths in the tables are relative to
/// it); its stdout.
fn fuzzytrack(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_fuzzytrack"))
        .current_dir(root())
        .env("NO_COLOR", "1")
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(
        o.status.success(),
        "fuzzytrack {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// The published outputs: `(NAME, arguments)`.
fn published() -> Vec<(String, Vec<String>)> {
    read("docs/results/commands.txt")
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let mut words = l.split_whitespace().map(str::to_owned);
            (words.next().unwrap(), words.collect())
        })
        .collect()
}

/// The first line at which two texts differ, for a readable failure.
fn first_difference(want: &str, got: &str) -> String {
    for (k, (a, b)) in want.lines().zip(got.lines()).enumerate() {
        if a != b {
            return format!("line {}:\n  committed: {a}\n  fresh:     {b}", k + 1);
        }
    }
    format!(
        "{} lines committed, {} fresh",
        want.lines().count(),
        got.lines().count()
    )
}

/// A fresh run of a published output: its table (stdout) and, for `compare`, its results.
struct Fresh {
    table: String,
    results: Option<Value>,
}

/// Every published output, run once (about a second in all) and shared by the tests.
fn fresh() -> &'static HashMap<String, Fresh> {
    static FRESH: OnceLock<HashMap<String, Fresh>> = OnceLock::new();
    FRESH.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        published()
            .into_iter()
            .map(|(name, args)| {
                let out = tmp.path().join(&name);
                let out = out.to_str().unwrap();
                let mut args: Vec<&str> = args.iter().map(String::as_str).collect();
                args.extend(["--out", out]);
                let compare = args[0] == "compare";
                if compare {
                    args.push("--no-figures");
                }
                // `fis plot` names the folder it wrote: name the committed one instead.
                let table = fuzzytrack(&args).replace(out, &format!("docs/results/{name}"));
                let results = compare.then(|| {
                    let text = std::fs::read_to_string(Path::new(out).join("results.json"));
                    serde_json::from_str(&text.unwrap()).unwrap()
                });
                (name, Fresh { table, results })
            })
            .collect()
    })
}

#[test]
fn every_published_table_is_what_the_code_prints() {
    let mut stale = Vec::new();
    for (name, _) in published() {
        let committed = read(&format!("docs/results/{name}.txt"));
        let fresh = &fresh()[&name].table;
        if *fresh != committed {
            stale.push(format!(
                "docs/results/{name}.txt: {}",
                first_difference(&committed, fresh)
            ));
        }
    }
    assert!(
        stale.is_empty(),
        "published tables differ from a fresh run; if the change is intended, run \
         scripts/make-docs.sh and say in the docs why the numbers moved:\n{}",
        stale.join("\n")
    );
}

#[test]
fn the_readme_quotes_the_papers_table_verbatim() {
    let paper = read("docs/results/paper.txt");
    // From its title to the command table.
    let mut table: Vec<&str> = paper
        .lines()
        .skip_while(|l| !l.starts_with("Tracking error"))
        .take_while(|l| !l.starts_with("Command over"))
        .collect();
    while table.last().is_some_and(|l| l.is_empty()) {
        table.pop();
    }
    assert!(table.len() > 3, "docs/results/paper.txt has no error table");
    let readme = read("README.md");
    let quoted: Vec<&str> = readme
        .lines()
        .skip_while(|l| !l.starts_with("<!-- from docs/results/paper.txt"))
        .skip(2)
        .take_while(|l| !l.starts_with("```"))
        .collect();
    assert_eq!(
        quoted, table,
        "README.md's table is not docs/results/paper.txt's: run scripts/make-docs.sh"
    );
}

// ---------------------------------------------------------------------------------------------
// Tables in the prose.

/// A fresh run's results, by controller name.
struct Results(HashMap<String, Value>);

impl Results {
    fn of(name: &str) -> Self {
        let json = fresh()
            .get(name)
            .and_then(|f| f.results.as_ref())
            .unwrap_or_else(|| panic!("{name}: no `compare` in docs/results/commands.txt"));
        Self(
            json["controllers"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| (c["name"].as_str().unwrap().to_owned(), c.clone()))
                .collect(),
        )
    }

    /// Joint `j` (1-based) of `controller`.
    fn joint(&self, controller: &str, j: usize) -> Option<&Value> {
        self.0.get(controller)?["joints"].get(j - 1)
    }
}

/// What a column of a prose table shows, read from its header.
#[derive(Debug, Clone, Copy)]
enum Column {
    Controller,
    Joint,
    Ignored,
    /// A measure (JSON path under the joint, factor to the printed unit).
    Measure(&'static str, &'static str, f64),
    /// A measure of joint N, named by the table's marker.
    JointN(usize),
}

fn measure(header: &str) -> Option<Column> {
    let deg = 180.0 / std::f64::consts::PI;
    let h = header.to_lowercase();
    let table: [(&str, &str, &str, f64); 10] = [
        ("meas. rms [°]", "measured_error", "rms_rad", deg),
        ("rms [rad]", "error", "rms_rad", 1.0),
        ("rms [°]", "error", "rms_rad", deg),
        ("e_max [rad]", "error", "max_abs_rad", 1.0),
        ("e_max [°]", "error", "max_abs_rad", deg),
        ("command rms [v]", "command", "rms", 1.0),
        ("saturated", "command", "saturated_fraction", 100.0),
        ("total variation [v]", "command", "total_variation", 1.0),
        ("total variation [kv]", "command", "total_variation", 1e-3),
        ("settle [s]", "error", "settling_time_s", 1.0),
    ];
    table
        .iter()
        .find(|(prefix, ..)| h.starts_with(prefix))
        .map(|&(_, group, key, factor)| Column::Measure(group, key, factor))
}

fn column(header: &str) -> Column {
    let h = header.trim();
    match h.to_lowercase().as_str() {
        "controller" => Column::Controller,
        "joint" => Column::Joint,
        "rule base" | "parameter" => Column::Ignored,
        _ => {
            if let Ok(j) = h.parse::<usize>() {
                Column::JointN(j)
            } else {
                measure(h).unwrap_or_else(|| panic!("unknown column `{h}`"))
            }
        }
    }
}

/// A printed number and the half-width of its last printed digit.
fn printed(cell: &str) -> Option<(f64, f64)> {
    let s: String = cell
        .chars()
        .filter(|c| !matches!(c, ' ' | '\u{202f}' | '\u{a0}' | '*' | '%' | ','))
        .collect();
    let value: f64 = s.parse().ok()?;
    let (mantissa, exponent) = match s.find(['e', 'E']) {
        Some(k) => (&s[..k], s[k + 1..].parse::<i32>().ok()?),
        None => (s.as_str(), 0),
    };
    let decimals = mantissa.find('.').map_or(0, |k| mantissa.len() - k - 1) as i32;
    Some((value, 0.5 * 10f64.powi(exponent - decimals)))
}

/// Checks one table (its lines, header first) against `results`; `default_measure` serves
/// the columns named after a joint number.
fn check_table(
    results: &Results,
    lines: &[&str],
    default_measure: Option<Column>,
    what: &str,
) -> Vec<String> {
    let cells = |l: &str| -> Vec<String> {
        l.trim()
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().to_owned())
            .collect()
    };
    let headers = cells(lines[0]);
    let columns: Vec<Column> = headers.iter().map(|h| column(h)).collect();
    let mut wrong = Vec::new();
    for line in &lines[2..] {
        let row = cells(line);
        let controller = row[columns
            .iter()
            .position(|c| matches!(c, Column::Controller))
            .expect("a controller column")]
        .clone();
        let joints: Vec<usize> = match columns.iter().position(|c| matches!(c, Column::Joint)) {
            Some(k) => row[k]
                .split('/')
                .map(|j| j.trim().parse().unwrap())
                .collect(),
            None => vec![1],
        };
        for ((col, cell), header) in columns.iter().zip(&row).zip(&headers) {
            let (joint_list, (group, key, factor)) = match *col {
                // "RMS [rad] joint 1 / 2": the joints are in the header.
                Column::Measure(g, k, f) if header.contains("joint 1 / 2") => {
                    (vec![1, 2], (g, k, f))
                }
                Column::Measure(g, k, f) => (joints.clone(), (g, k, f)),
                Column::JointN(j) => match default_measure {
                    Some(Column::Measure(g, k, f)) => (vec![j], (g, k, f)),
                    _ => panic!("{what}: joint columns need a measure in the marker"),
                },
                _ => continue,
            };
            let parts: Vec<&str> = cell.split('/').collect();
            assert_eq!(
                parts.len(),
                joint_list.len(),
                "{what}: `{cell}` for joints {joint_list:?}"
            );
            for (part, &j) in parts.iter().zip(&joint_list) {
                let Some(joint) = results.joint(&controller, j) else {
                    wrong.push(format!("{what}: no {controller} joint {j} in a fresh run"));
                    continue;
                };
                let fresh = joint[group][key].as_f64().unwrap_or(f64::NAN) * factor;
                // With `compare --digits`: how far the measure moves under perturbations the
                // model cannot resolve. The last printed digit must be no finer than the
                // spread's leading digit (fuzzytrack::study::digits).
                let spread = joint["relative_spread"][group][key].as_f64();
                let finest = spread.map(|r| 10f64.powf((r * fresh.abs()).log10().floor()));
                match printed(part) {
                    Some((_, half)) if finest.is_some_and(|f| 2.0 * half < f * (1.0 - 1e-9)) => {
                        wrong.push(format!(
                            "{what}: {controller} joint {j} {group}.{key} = {}: more digits than \
                             the model supports (a fresh run gives {fresh:.6e}, which moves by \
                             {:.1e} under perturbations)",
                            part.trim(),
                            spread.unwrap_or(0.0) * fresh.abs()
                        ));
                    }
                    Some((shown, half)) if (fresh - shown).abs() <= half * (1.0 + 1e-9) => {}
                    Some(_) => wrong.push(format!(
                        "{what}: {controller} joint {j} {group}.{key}: the doc says {}, a fresh \
                         run gives {fresh:.6e}",
                        part.trim()
                    )),
                    None if part.trim() == "not settled" && fresh.is_nan() => {}
                    None => wrong.push(format!("{what}: cannot read `{part}`")),
                }
            }
        }
    }
    wrong
}

/// Every `<!-- golden: NAME [COLUMN HEADER] -->` table of a markdown file.
fn check_markdown(rel: &str) -> (usize, Vec<String>) {
    let text = read(rel);
    let lines: Vec<&str> = text.lines().collect();
    let mut cache: HashMap<String, Results> = HashMap::new();
    let mut wrong = Vec::new();
    let mut tables = 0;
    for (k, line) in lines.iter().enumerate() {
        let Some(spec) = line
            .trim()
            .strip_prefix("<!-- golden:")
            .and_then(|s| s.strip_suffix("-->"))
        else {
            continue;
        };
        let mut words = spec.split_whitespace();
        let name = words.next().expect("a results name").to_owned();
        let rest = words.collect::<Vec<_>>().join(" ");
        let default_measure = (!rest.is_empty()).then(|| {
            measure(&rest).unwrap_or_else(|| panic!("{rel}:{}: unknown measure {rest}", k + 1))
        });
        let table: Vec<&str> = lines[k + 1..]
            .iter()
            .skip_while(|l| l.trim().is_empty())
            .take_while(|l| l.trim_start().starts_with('|'))
            .copied()
            .collect();
        assert!(
            table.len() > 2,
            "{rel}:{}: no table after the marker",
            k + 1
        );
        let results = cache
            .entry(name.clone())
            .or_insert_with(|| Results::of(&name));
        wrong.extend(check_table(
            results,
            &table,
            default_measure,
            &format!("{rel}:{} ({name})", k + 1),
        ));
        tables += 1;
    }
    (tables, wrong)
}

#[test]
fn the_reproduction_tables_agree_with_a_fresh_run() {
    let (tables, wrong) = check_markdown("docs/reproduction.md");
    assert!(
        tables >= 4,
        "only {tables} golden tables in docs/reproduction.md"
    );
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn printed_precision_is_read_from_the_digits() {
    assert_eq!(printed("0.0914"), Some((0.0914, 0.00005)));
    assert_eq!(printed("48 064"), Some((48064.0, 0.5)));
    assert_eq!(printed("80.5 %"), Some((80.5, 0.05)));
    assert_eq!(printed("**0.142**"), Some((0.142, 0.0005)));
    let (v, h) = printed("2.5e-3").unwrap();
    assert!((v - 2.5e-3).abs() < 1e-18 && (h - 5e-5).abs() < 1e-18);
    assert_eq!(printed("not settled"), None);
}

// ---------------------------------------------------------------------------------------------
// Numbers in the prose: each is recomputed from a fresh run (or the committed study summary)
// and must appear in the doc exactly as formatted here.

fn measure_of(name: &str, controller: &str, joint: usize, group: &str, key: &str) -> f64 {
    Results::of(name).joint(controller, joint).unwrap()[group][key]
        .as_f64()
        .unwrap()
}

/// The claims of one file that are not in it, as formatted.
fn missing(rel: &str, claims: &[String]) -> Vec<String> {
    // Prose wraps lines: compare with single spaces.
    let text = read(rel).split_whitespace().collect::<Vec<_>>().join(" ");
    claims
        .iter()
        .filter(|c| !text.contains(c.as_str()))
        .map(|c| format!("{rel} should say: {c}"))
        .collect()
}

/// Over the whole run of the paper's SMC: the share of samples with |s| <= phi and the longest
/// stay inside, per joint.
fn boundary_layer_visits() -> Vec<(f64, f64)> {
    use fuzzytrack::scenario::Scenario;
    let s = Scenario::paper();
    let smc = s.controller("SMC").unwrap();
    let phi = match &smc.spec {
        fuzzytrack::scenario::ControllerSpec::SmcConstant(g, ..) => g.boundary_layer.clone(),
        _ => panic!("the paper's SMC has constant estimates"),
    };
    let mut sim = s.simulation();
    let mut c = smc.build().unwrap();
    sim.run(c.as_mut()).unwrap();
    (0..2)
        .map(|j| {
            let surface = sim.log().internal_by_name("s", j).unwrap();
            let inside: Vec<bool> = surface.iter().map(|x| x.abs() <= phi[j]).collect();
            let share = inside.iter().filter(|&&b| b).count() as f64 / inside.len() as f64;
            let (mut longest, mut run) = (0usize, 0usize);
            for &b in &inside {
                run = if b { run + 1 } else { 0 };
                longest = longest.max(run);
            }
            (100.0 * share, longest as f64 * s.sim.period * 1e3)
        })
        .collect()
}

#[test]
fn the_numbers_in_the_prose_agree_with_a_fresh_run() {
    let twin = |c: &str, j| measure_of("paper", c, j, "error", "rms_rad");
    let ideal = |c: &str, j| measure_of("paper-ideal", c, j, "error", "rms_rad");
    let emax = |c: &str, j| measure_of("paper", c, j, "error", "max_abs_rad");
    let mut claims = Vec::new();
    // The SMC's sliding variables and the boundary layer.
    let v = boundary_layer_visits();
    claims.push(format!(
        "|s| ≤ φ on {:.0} % (joint 1) and {:.0} % (joint 2) of the samples, for at most {:.0} ms \
         and {:.0} ms at a time",
        v[0].0, v[1].0, v[0].1, v[1].1
    ));
    // What the rig's imperfections change.
    let changes: Vec<f64> = ["PD", "FLC", "SMC"]
        .iter()
        .flat_map(|c| (1..=2).map(move |j| (c, j)))
        .map(|(c, j)| 100.0 * (twin(c, j) / ideal(c, j) - 1.0))
        .collect();
    let lo = changes.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = changes.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    claims.push(format!("by {lo:+.1} % to {hi:+.1} %"));
    claims.push(format!(
        "{:.0} times smaller on joint 1 and {:.0} times smaller on joint 2",
        twin("CTC", 1) / ideal("CTC", 1),
        twin("CTC", 2) / ideal("CTC", 2)
    ));
    // Claim 1: FLC against PD.
    let below = |a: f64, b: f64| 100.0 * (1.0 - a / b);
    claims.push(format!(
        "the FLC's RMS error is {:.0} % (joint 1) and {:.0} % (joint 2) below the PD's, and its \
         maximum error is {:.0} % and {:.0} % below",
        below(twin("FLC", 1), twin("PD", 1)),
        below(twin("FLC", 2), twin("PD", 2)),
        below(emax("FLC", 1), emax("PD", 1)),
        below(emax("FLC", 2), emax("PD", 2)),
    ));
    // Claim 3: the CTC against the FLC.
    let ratios = [
        twin("FLC", 1) / twin("CTC", 1),
        twin("FLC", 2) / twin("CTC", 2),
    ];
    let ctc_vs_flc = format!(
        "{:.0}-{:.0} times",
        ratios[0].min(ratios[1]),
        ratios[0].max(ratios[1])
    );
    claims.push(format!("{ctc_vs_flc} below the FLC's"));
    claims.push(format!("The CTC is {ctc_vs_flc} better"));
    let mut wrong = missing("docs/reproduction.md", &claims);
    wrong.extend(missing(
        "README.md",
        &[
            format!(
                "holds ({:.0}-{:.0} % lower)",
                below(twin("FLC", 1), twin("PD", 1)).min(below(twin("FLC", 2), twin("PD", 2))),
                below(twin("FLC", 1), twin("PD", 1)).max(below(twin("FLC", 2), twin("PD", 2)))
            ),
            format!("tracks {ctc_vs_flc} better"),
        ],
    ));
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The README's summary of the robustness study against the committed summary
/// (`docs/results/robustness/lhs/summary.json`; rerunning the 2000 trials takes a minute and is
/// `scripts/make-robustness.sh`'s job).
#[test]
fn the_robustness_summary_in_the_readme_agrees_with_the_study() {
    let summary: Value =
        serde_json::from_str(&read("docs/results/robustness/lhs/summary.json")).unwrap();
    let comparisons = summary["comparisons"].as_array().unwrap();
    // The share of trials in which `winner` has the smaller error than `other`, per joint
    // and measure.
    let wins = |winner: &str, other: &str| -> Vec<f64> {
        comparisons
            .iter()
            .filter_map(|c| {
                let n = c["n"].as_f64().unwrap();
                if c["a"] == winner && c["b"] == other {
                    Some(100.0 * c["a_better"].as_f64().unwrap() / n)
                } else if c["b"] == winner && c["a"] == other {
                    Some(100.0 * c["b_better"].as_f64().unwrap() / n)
                } else {
                    None
                }
            })
            .collect()
    };
    let range = |v: &[f64]| {
        (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let (flc_lo, flc_hi) = range(&wins("FLC", "PD"));
    let ctc: Vec<f64> = ["PD", "FLC", "SMC"]
        .iter()
        .flat_map(|o| wins("CTC", o))
        .collect();
    let (ctc_lo, _) = range(&ctc);
    let smc = summary["controllers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "SMC")
        .unwrap();
    let claims = [
        format!("the FLC beats the PD in {flc_lo:.0}-{flc_hi:.0} % of them"),
        format!("the CTC beats every other controller in at least {ctc_lo:.1} %"),
        format!(
            "the SMC fails {:.0} % of them",
            100.0 * smc["failure_rate"].as_f64().unwrap()
        ),
    ];
    let mut wrong = missing("README.md", &claims);
    // docs/robustness.md: the same comparisons per joint and measure, and the SMC's spread.
    let pick = |winner: &str, other: &str, joint: u64, metric: &str| -> f64 {
        let c = comparisons
            .iter()
            .find(|c| {
                c["joint"] == joint
                    && c["metric"] == metric
                    && ((c["a"] == winner && c["b"] == other)
                        || (c["b"] == winner && c["a"] == other))
            })
            .unwrap();
        let side = if c["a"] == winner {
            "a_better"
        } else {
            "b_better"
        };
        100.0 * c[side].as_f64().unwrap() / c["n"].as_f64().unwrap()
    };
    let band = |name: &str, joint: usize| -> f64 {
        let c = summary["controllers"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap();
        let r = &c["joints"][joint - 1]["rms_rad"];
        r["p95"].as_f64().unwrap() - r["p5"].as_f64().unwrap()
    };
    wrong.extend(missing(
        "docs/robustness.md",
        &[
            format!(
                "on maximum error in {:.1} % and {:.1} %",
                pick("FLC", "PD", 1, "max_abs_rad"),
                pick("FLC", "PD", 2, "max_abs_rad")
            ),
            format!(
                "than the SMC in {:.1} % (joint 1) and {:.1} % (joint 2)",
                pick("CTC", "SMC", 1, "rms_rad"),
                pick("CTC", "SMC", 2, "rms_rad")
            ),
            format!(
                "{:.0} times as wide as the PD's on joint 1 and {:.1} times on joint 2",
                band("SMC", 1) / band("PD", 1),
                band("SMC", 2) / band("PD", 2)
            ),
        ],
    ));
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
