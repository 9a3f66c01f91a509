//! Reading logs: the fuzzytrack time series and a plain rig's CSV are read column by name;
//! a missing column, a value that is not a finite number, time that does not increase, a
//! missing sample and a log too short are refused with the file and the row.

use fuzzytrack::identify::{LogError, LogFormat, RunLog};

/// A fuzzytrack time series of two joints, `rows` rows at 1 ms, with the columns `run` writes.
fn fuzzytrack_log(rows: usize) -> String {
    let mut s = String::from(
        "t_s,q_ref_1_rad,q_ref_2_rad,q_1_rad,q_2_rad,q_meas_1_rad,q_meas_2_rad,command_1_V,command_2_V,current_1_A,current_2_A\n",
    );
    for k in 0..rows {
        let t = k as f64 * 1e-3;
        s.push_str(&format!(
            "{t},0,0,{t},{},{},{},{},{},0.01,-0.01\n",
            -t,
            t + 1e-4,
            -t,
            2.0,
            -2.0
        ));
    }
    s
}

#[test]
fn fuzzytrack_logs_are_read_by_column_name() {
    let log = RunLog::parse(&fuzzytrack_log(100), "run.csv", 2).unwrap();
    assert_eq!(log.format, LogFormat::Fuzzytrack);
    assert_eq!(log.len(), 100);
    assert_eq!(log.command[1][5], -2.0);
    assert!((log.q_meas[0][10] - (0.01 + 1e-4)).abs() < 1e-15);
    assert_eq!(log.current.as_ref().unwrap()[0][3], 0.01);
    assert!((log.q_true.as_ref().unwrap()[1][10] + 0.01).abs() < 1e-15);
    assert!((log.period() - 1e-3).abs() < 1e-15);
}

fn error(text: &str, dof: usize) -> String {
    let e: LogError = RunLog::parse(text, "rig.csv", dof).unwrap_err();
    assert_eq!(e.file(), "rig.csv");
    e.to_string()
}

#[test]
fn a_missing_column_is_named_with_the_formats_accepted() {
    let text = fuzzytrack_log(100).replace("command_2_V", "cmd_2");
    let e = error(&text, 2);
    assert!(
        e.starts_with("rig.csv: missing column command_2_<unit>"),
        "{e}"
    );
    let e = error("time,a,b\n0,1,2\n", 2);
    assert!(e.contains("missing column t;"), "{e}");
    assert!(e.contains("The header has: time, a, b"), "{e}");
    // A plain log without the second joint's command.
    let e = error("t,q1,q2,u1\n0,0,0,0\n", 2);
    assert!(e.contains("missing column u2"), "{e}");
}

#[test]
fn nan_and_text_are_refused_with_row_and_line() {
    let text = fuzzytrack_log(100).replacen(",2,-2,", ",NaN,-2,", 1);
    let e = error(&text, 2);
    assert!(
        e.contains("rig.csv: row 1 (line 2), column command_1_V: \"NaN\" is not finite"),
        "{e}"
    );
    let mut lines: Vec<String> = fuzzytrack_log(100).lines().map(str::to_owned).collect();
    // Row 41 is t = 0.04 s: its measured angle of joint 1 becomes text.
    let mut fields: Vec<&str> = lines[41].split(',').collect();
    fields[5] = "zero";
    lines[41] = fields.join(",");
    let e = error(&lines.join("\n"), 2);
    assert!(e.contains("row 41 (line 42), column q_meas_1_rad"), "{e}");
    assert!(e.contains("\"zero\" is not a number"), "{e}");
    // Columns that are not read are not checked.
    let text = fuzzytrack_log(100).replacen(",0,0,", ",x,0,", 1);
    assert!(RunLog::parse(&text, "rig.csv", 2).is_ok());
}

#[test]
fn time_must_increase_and_samples_must_not_be_missing() {
    let mut lines: Vec<String> = fuzzytrack_log(100).lines().map(str::to_owned).collect();
    lines[31] = lines[31].replacen("0.03", "0.02", 1);
    let e = error(&lines.join("\n"), 2);
    assert!(
        e.contains("rig.csv: row 31 (line 32): time 0.02 s does not come after"),
        "{e}"
    );
    let mut lines: Vec<String> = fuzzytrack_log(100).lines().map(str::to_owned).collect();
    lines.remove(60);
    let e = error(&lines.join("\n"), 2);
    assert!(e.contains("row 60 (line 61)"), "{e}");
    assert!(e.contains("a sample is missing"), "{e}");
}

#[test]
fn short_logs_and_extra_joints_are_refused() {
    let e = error(&fuzzytrack_log(20), 2);
    assert!(e.contains("20 rows; a log needs at least 50"), "{e}");
    let e = error(&fuzzytrack_log(100), 1);
    assert!(
        e.contains("has a column q_meas_2_rad but the robot has 1 joints"),
        "{e}"
    );
}

#[test]
fn plain_logs_take_degrees_comments_and_any_column_order() {
    let mut s = String::from("# from another rig\nu2,t,q2_deg,u1,q1\n");
    for k in 0..60 {
        let t = k as f64 * 0.002;
        s.push_str(&format!("-1,{t},{},1,{}\n", 90.0, 0.5));
    }
    let log = RunLog::parse(&s, "other.csv", 2).unwrap();
    assert_eq!(log.format, LogFormat::Plain);
    assert!((log.q_meas[1][0] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    assert_eq!(log.q_meas[0][0], 0.5);
    assert_eq!((log.command[0][0], log.command[1][0]), (1.0, -1.0));
    assert!(log.current.is_none());
}
