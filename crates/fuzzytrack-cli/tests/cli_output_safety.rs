//! Output folders: nothing fuzzytrack did not write is ever deleted or replaced.
//!
//! `--force` replaces only a folder that carries the `.fuzzytrack` marker (written by every
//! command that makes an output folder) or an empty one; a foreign folder, a file, a link to
//! either and a dangling link are refused with exit code 2 and left as they were, by every
//! command. A link to a fuzzytrack folder is kept and the folder it points to is replaced.
//! Names taken from the scenario cannot leave `results/`. Ctrl-C and SIGTERM remove the
//! temporary folder and the process dies of the signal; temporary folders of killed
//! processes are cleaned the next time, others are reported and kept.

use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{bin, run_hint, stderr};

fn run_in(dir: &Path, args: &[&str]) -> Output {
    bin()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the binary runs")
}

/// The paper's experiment shortened to `duration` seconds, named `name`.
fn short_paper(dir: &Path, file: &str, name: &str, duration: f64) -> PathBuf {
    let text = fuzzytrack::scenario::PAPER
        .replacen("duration = 10.0 ", &format!("duration = {duration:?} #"), 1)
        .replacen("window_start = 2.0", "window_start = 0.1", 1)
        .replacen("name = \"paper\"", &format!("name = {name:?}"), 1);
    assert!(text.contains(&format!("duration = {duration:?}")));
    let p = dir.join(file);
    std::fs::write(&p, text).unwrap();
    p
}

/// A folder with a file of the user's in it.
fn users_folder(path: &Path) {
    std::fs::create_dir_all(path).unwrap();
    std::fs::write(path.join("thesis.tex"), "years of work").unwrap();
}

/// Every command that makes an output folder, writing to `out` (with --force).
fn commands(dir: &Path, out: &str) -> Vec<(&'static str, Vec<String>)> {
    let s = short_paper(dir, "short.toml", "short", 0.5);
    let s = s.to_str().unwrap().to_owned();
    let shard = dir.join("shard");
    if !shard.exists() {
        let study = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/robustness.toml"
        ))
        .unwrap()
        .replace(
            "duration = 10.0             # [s] [paper] 0 -> 45 deg in 10 s",
            "duration = 0.5",
        )
        .replace("window_start = 2.0", "window_start = 0.1")
        .replace("trials = 2000", "trials = 2");
        std::fs::write(dir.join("study.toml"), study).unwrap();
        let o = run_in(
            dir,
            &[
                "sweep",
                "study.toml",
                "--out",
                "shard",
                "--no-figures",
                "--jobs",
                "1",
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let fis = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fis/paper-4rule.fis");
    let v = |a: &[&str]| a.iter().map(|x| (*x).to_owned()).collect::<Vec<_>>();
    vec![
        (
            "compare",
            v(&["compare", &s, "--out", out, "--force", "--no-figures"]),
        ),
        (
            "run",
            v(&["run", "--controller", "PD", &s, "--out", out, "--force"]),
        ),
        (
            "run --trial",
            v(&[
                "run", "--trial", "1", "--study", "shard", "--out", out, "--force",
            ]),
        ),
        (
            "fis plot",
            v(&[
                "fis",
                "plot",
                fis,
                "--resolution",
                "5",
                "--out",
                out,
                "--force",
            ]),
        ),
        ("merge", v(&["merge", "shard", "--out", out, "--force"])),
        (
            "sweep",
            v(&[
                "sweep",
                "study.toml",
                "--out",
                out,
                "--force",
                "--no-figures",
                "--jobs",
                "1",
            ]),
        ),
    ]
}

fn args(a: &[String]) -> Vec<&str> {
    a.iter().map(String::as_str).collect()
}

#[test]
fn force_never_replaces_what_fuzzytrack_did_not_write() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    users_folder(&d.join("victim"));
    std::fs::write(d.join("notes.txt"), "mine").unwrap();
    users_folder(&d.join("elsewhere"));
    std::os::unix::fs::symlink("elsewhere", d.join("link-to-foreign")).unwrap();
    std::os::unix::fs::symlink("nowhere", d.join("dangling")).unwrap();
    for (target, what) in [
        ("victim", "did not write"),
        ("notes.txt", "a file"),
        ("link-to-foreign", "symbolic link"),
        ("dangling", "does not exist"),
    ] {
        for (name, cmd) in commands(d, target) {
            let o = run_in(d, &args(&cmd));
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{name} --out {target}: {err}");
            assert!(
                err.contains(what) && err.contains("not "),
                "{name} --out {target}: {err}"
            );
        }
    }
    assert_eq!(
        std::fs::read_to_string(d.join("victim/thesis.tex")).unwrap(),
        "years of work"
    );
    assert_eq!(
        std::fs::read_to_string(d.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(d.join("elsewhere/thesis.tex").exists());
    assert!(std::fs::symlink_metadata(d.join("dangling")).is_ok());
    assert!(!d.join("nowhere").exists());
    // Nothing was written beside them either.
    let names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(names.is_empty(), "{names:?}");
}

#[test]
fn every_command_marks_its_folder_and_force_replaces_only_marked_ones() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (name, cmd) in commands(d, "out") {
        let out = d.join("out");
        if out.exists() {
            std::fs::remove_dir_all(&out).unwrap();
        }
        // Into an empty folder (nothing to lose): allowed with --force.
        std::fs::create_dir(&out).unwrap();
        let o = run_in(d, &args(&cmd));
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let marker = std::fs::read_to_string(out.join(".fuzzytrack")).unwrap();
        assert!(
            marker.starts_with("# fuzzytrack output folder\n"),
            "{name}: {marker}"
        );
        assert!(!out.join(".fuzzytrack-writer").exists(), "{name}");
        // A marked folder is replaced with --force: a file of an earlier result goes.
        std::fs::write(out.join("stale-result.txt"), "old").unwrap();
        let o = run_in(d, &args(&cmd));
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert!(!out.join("stale-result.txt").exists(), "{name}");
        // Without --force it is refused, saying that --force replaces it; it does.
        let without: Vec<&str> = args(&cmd).into_iter().filter(|a| *a != "--force").collect();
        let o = run_in(d, &without);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains("replace it with --force"), "{name}: {err}");
        let o = run_in(d, &[&without[..], &["--force"]].concat());
        assert!(o.status.success(), "{name} --force: {}", stderr(&o));
        // Once the marker is deleted the folder is protected.
        std::fs::remove_file(out.join(".fuzzytrack")).unwrap();
        let o = run_in(d, &args(&cmd));
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(out.exists(), "{name}");
    }
}

#[test]
fn a_link_to_a_fuzzytrack_folder_is_kept_and_its_target_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = short_paper(d, "s.toml", "s", 0.5);
    std::fs::create_dir(d.join("big-disk")).unwrap();
    let o = run_in(
        d,
        &[
            "compare",
            s.to_str().unwrap(),
            "--out",
            "big-disk/r",
            "--no-figures",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    std::os::unix::fs::symlink("big-disk/r", d.join("r")).unwrap();
    std::fs::write(d.join("big-disk/r/old.txt"), "old").unwrap();
    let o = run_in(
        d,
        &[
            "compare",
            s.to_str().unwrap(),
            "--out",
            "r",
            "--force",
            "--no-figures",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let meta = std::fs::symlink_metadata(d.join("r")).unwrap();
    assert!(meta.file_type().is_symlink(), "the link is kept");
    assert_eq!(
        std::fs::read_link(d.join("r")).unwrap(),
        Path::new("big-disk/r")
    );
    assert!(d.join("big-disk/r/results.json").exists());
    assert!(!d.join("big-disk/r/old.txt").exists());
    // No temporary folder is left in either place.
    for p in [d.to_path_buf(), d.join("big-disk")] {
        let hidden: Vec<_> = std::fs::read_dir(&p)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .filter(|n| n.to_string_lossy().starts_with('.'))
            .collect();
        assert!(hidden.is_empty(), "{}: {hidden:?}", p.display());
    }
}

#[test]
fn names_from_the_scenario_stay_inside_results() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("work")).unwrap();
    users_folder(&d.join("work/results/keep"));
    for (i, (name, folder)) in [
        ("", "scenario"),
        ("../x", "_x"),
        ("/abs", "_abs"),
        ("..", "scenario"),
        (".hidden", "hidden"),
        ("a/b", "a_b"),
    ]
    .into_iter()
    .enumerate()
    {
        let s = short_paper(d, &format!("s{i}.toml"), name, 0.3);
        let o = run_in(
            &d.join("work"),
            &["compare", s.to_str().unwrap(), "--no-figures", "--force"],
        );
        assert!(o.status.success(), "{name:?}: {}", stderr(&o));
        assert!(
            d.join("work/results")
                .join(folder)
                .join("results.json")
                .exists(),
            "{name:?} -> results/{folder}: {}",
            stderr(&o)
        );
        if !name.is_empty() {
            assert!(stderr(&o).contains("not a plain folder name"), "{name:?}");
        }
    }
    assert!(d.join("work/results/keep/thesis.tex").exists());
    assert!(!d.join("x").exists() && !d.join("work/x").exists());
    assert!(!Path::new("/abs").exists());
    let top: Vec<_> = std::fs::read_dir(d.join("work")).unwrap().collect();
    assert_eq!(top.len(), 1, "only results/ in the working folder");
}

/// Starts `compare` on a scenario long enough to interrupt, and waits for its temporary folder.
fn start_long_compare(d: &Path) -> (std::process::Child, PathBuf) {
    let s = short_paper(d, "long.toml", "long", 60.0);
    let child = bin()
        .current_dir(d)
        .args(["compare", s.to_str().unwrap(), "--out", "out"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let tmp = d.join(format!(".out.tmp-{}", child.id()));
    let start = Instant::now();
    while !tmp.join(".fuzzytrack").exists() {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no temporary folder"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    (child, tmp)
}

/// Waits for `child` to end, at most `limit` (then kills it and fails).
fn wait_bounded(child: &mut std::process::Child, limit: Duration) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if start.elapsed() > limit {
            child.kill().ok();
            child.wait().ok();
            panic!("the child did not end within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn signal(child: &std::process::Child, sig: i32) {
    let pid = libc::pid_t::try_from(child.id()).unwrap();
    // SAFETY: sends a signal to our own child.
    assert_eq!(unsafe { libc::kill(pid, sig) }, 0);
}

#[test]
fn ctrl_c_and_sigterm_remove_the_temporary_folder() {
    for sig in [libc::SIGINT, libc::SIGTERM] {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        // The handler is installed before the temporary folder is marked: no need to wait.
        let (mut child, tmp) = start_long_compare(d);
        signal(&child, sig);
        let status = wait_bounded(&mut child, Duration::from_secs(30));
        assert_eq!(status.signal(), Some(sig), "dies of the signal: {status:?}");
        assert!(!tmp.exists(), "signal {sig}: {} left behind", tmp.display());
        assert!(!d.join("out").exists());
    }
}

#[test]
fn temporary_folders_of_killed_processes_are_cleaned_others_reported() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (mut child, tmp) = start_long_compare(d);
    signal(&child, libc::SIGKILL);
    wait_bounded(&mut child, Duration::from_secs(30));
    assert!(tmp.exists(), "SIGKILL leaves the folder");
    // A folder that looks temporary but is not ours, and one of a running process.
    users_folder(&d.join(".mine.tmp-1"));
    let live = d.join(format!(".other.tmp-{}", std::process::id()));
    std::fs::create_dir(&live).unwrap();
    std::fs::copy(tmp.join(".fuzzytrack"), live.join(".fuzzytrack")).unwrap();
    std::fs::write(
        live.join(".fuzzytrack-writer"),
        std::fs::read_to_string(tmp.join(".fuzzytrack-writer"))
            .unwrap()
            .replace(
                &format!("pid = {}", child.id()),
                &format!("pid = {}", std::process::id()),
            ),
    )
    .unwrap();
    let s = short_paper(d, "s.toml", "s", 0.3);
    let o = run_in(
        d,
        &[
            "compare",
            s.to_str().unwrap(),
            "--out",
            "out",
            "--no-figures",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        !tmp.exists(),
        "the killed process's folder is removed: {err}"
    );
    assert!(
        err.contains("removed") && err.contains(&format!("process {}", child.id())),
        "{err}"
    );
    assert!(d.join(".mine.tmp-1/thesis.tex").exists());
    assert!(
        err.contains(".mine.tmp-1") && err.contains("left alone"),
        "{err}"
    );
    assert!(live.exists(), "a running process's folder is kept");
}

#[test]
fn a_run_too_large_for_the_disk_is_refused_with_ways_out_that_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The case that once aborted with SIGABRT (out of memory): 99000 s at 1 ms, with time
    // series and figures. It needs no memory for its samples now (they stream to disk), but
    // its four time series (about 220 GB) do not fit on this disk (a limit set to 100G, in
    // case they would).
    let s = short_paper(d, "long.toml", "long", 99000.0);
    let o = bin()
        .current_dir(d)
        .env("FUZZYTRACK_MAX_DISK", "100G")
        .args(["compare", s.to_str().unwrap(), "--out", "long"])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("GiB of time series") && err.contains("99000000 samples"),
        "{err}"
    );
    assert!(err.contains("sim.duration = "), "{err}");
    assert!(
        !d.join("long").exists(),
        "refused before anything is written"
    );

    // A limit small enough to refuse a 60 s run; each printed way out must then be accepted.
    let s = short_paper(d, "s.toml", "s", 60.0);
    let limited = |a: &[&str]| {
        bin()
            .current_dir(d)
            .env("FUZZYTRACK_MAX_DISK", "12M")
            .args(a)
            .output()
            .unwrap()
    };
    let files = ["--out", "o", "--force", "--no-figures"];
    let o = limited(&[&["compare", s.to_str().unwrap()][..], &files].concat());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    let ways: Vec<&str> = err.lines().filter(|l| l.starts_with("  - ")).collect();
    assert!(ways.len() >= 3, "{err}");
    let text = std::fs::read_to_string(&s).unwrap();
    let value = |line: &str, key: &str| -> String {
        let at = line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len();
        line[at..].split([' ', ')']).next().unwrap().to_owned()
    };
    let mut tried = 0;
    for w in ways {
        let o = if w.contains("sim.duration = ") {
            let v = value(w, "sim.duration = ");
            let t = text.replacen("duration = 60.0", &format!("duration = {v}"), 1);
            std::fs::write(d.join("w.toml"), t).unwrap();
            limited(&[&["compare", "w.toml"][..], &files].concat())
        } else if w.contains("sim.period = ") {
            let (p, n) = (value(w, "sim.period = "), value(w, "sim.substeps = "));
            let t = text
                .replacen("period = 0.001 ", &format!("period = {p} #"), 1)
                .replacen("substeps = 4 ", &format!("substeps = {n} #"), 1);
            std::fs::write(d.join("w.toml"), t).unwrap();
            limited(&[&["compare", "w.toml"][..], &files].concat())
        } else if w.contains("fuzzytrack run") {
            // As printed, through the shell.
            run_hint(w, "e.g. ", d, &[("FUZZYTRACK_MAX_DISK", "12M")])
        } else if w.contains("--log-every ") {
            let k = value(w, "--log-every ");
            limited(
                &[
                    &["compare", s.to_str().unwrap(), "--log-every", &k][..],
                    &files,
                ]
                .concat(),
            )
        } else if w.contains("--no-files") {
            limited(&["compare", s.to_str().unwrap(), "--no-files"])
        } else if w.contains("--max-disk ") {
            let v = value(w, "--max-disk ");
            limited(
                &[
                    &["compare", s.to_str().unwrap(), "--max-disk", &v][..],
                    &files,
                ]
                .concat(),
            )
        } else {
            panic!("a way out the test does not know: {w}");
        };
        assert!(o.status.success(), "{w}: {}", stderr(&o));
        tried += 1;
    }
    assert!(tried >= 3);
    // A bad limit is bad input.
    let o = limited(&["compare", "--no-files", "--max-memory", "lots"]);
    assert_eq!(o.status.code(), Some(2));
    let o = limited(&["compare", "--max-disk", "lots"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn long_runs_without_files_and_studies_need_no_memory_for_their_samples() {
    // What needed 4 logs of 30 s (or 4 threads' logs) and was refused under 12-20 MiB runs
    // now: without files only the measures are kept, computed as each run goes.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = short_paper(d, "s.toml", "s", 30.0);
    let o = bin()
        .current_dir(d)
        .args([
            "compare",
            s.to_str().unwrap(),
            "--no-files",
            "--max-memory",
            "12M",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let study = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/robustness.toml"
    ))
    .unwrap()
    .replace(
        "duration = 10.0             # [s] [paper] 0 -> 45 deg in 10 s",
        "duration = 30.0",
    )
    .replace("trials = 2000", "trials = 2");
    std::fs::write(d.join("study.toml"), study).unwrap();
    let o = run_in(
        d,
        &[
            "sweep",
            "study.toml",
            "--jobs",
            "4",
            "--max-memory",
            "20M",
            "--no-figures",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // A bad limit is still bad input.
    let o = run_in(d, &["sweep", "study.toml", "--max-memory", "lots"]);
    assert_eq!(o.status.code(), Some(2));
}
