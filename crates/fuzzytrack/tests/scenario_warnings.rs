//! Warnings before a run (`scenario::warnings`): each one fires on a scenario built to need
//! more than its set-up gives, and stays silent just inside the limit. The limits are worked
//! out by hand from the paper's rated data and Table 2, not taken from the code:
//!
//! - no-load speed: 1.25 x the rated 2 rpm = 2.5 rpm = 15 deg/s at the full 24 V (10 V times
//!   the bridge's 2.4 V/V), proportional to the voltage;
//! - stall torque: 1.5 N m / (1 - 1/1.25) = 7.5 N m at 24 V, proportional to the voltage;
//! - the cubic from 0 to D in T seconds peaks at 1.5 D / T at T/2;
//! - gravity at joint 1 of the vertical two-link arm: (m1 lc1 + m2 l1) g cos q1
//!   + m2 lc2 g cos(q1 + q2), 0.9531 N m at q = 0 with Table 2 and g = 9.81;
//! - the potentiometer reads +-150 deg (300 deg span); an ADC of +-R V at 0.033 V/deg reads
//!   +-R / 0.033 deg.

use fuzzytrack::scenario::warnings::warnings;
use fuzzytrack::scenario::{BUILTIN, PAPER, Problem, Scenario, TEXTBOOK};

/// `base` with each `(from, to)` replaced once (each `from` must be there).
fn edited(base: &str, edits: &[(&str, &str)]) -> Scenario {
    let mut text = base.to_owned();
    for (from, to) in edits {
        assert!(text.contains(from), "{from:?} is not in the scenario");
        text = text.replacen(from, to, 1);
    }
    Scenario::from_toml(&text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

fn paper(edits: &[(&str, &str)]) -> Vec<Problem> {
    warnings(&edited(PAPER, edits))
}

fn textbook(edits: &[(&str, &str)]) -> Vec<Problem> {
    warnings(&edited(TEXTBOOK, edits))
}

/// The one warning whose text contains `what`.
fn only<'a>(w: &'a [Problem], what: &str) -> &'a Problem {
    let found: Vec<_> = w.iter().filter(|p| p.to_string().contains(what)).collect();
    assert!(!found.is_empty(), "no warning with {what:?}: {w:#?}");
    found[0]
}

/// The number after `before` in `text`.
fn number_after(text: &str, before: &str) -> f64 {
    let at = text
        .find(before)
        .unwrap_or_else(|| panic!("{before:?} in {text}"))
        + before.len();
    text[at..]
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn the_shipped_scenarios_ask_nothing_their_set_up_cannot_do() {
    for (name, _) in BUILTIN {
        let s = Scenario::builtin(name).unwrap();
        assert_eq!(warnings(&s), Vec::new(), "{name}");
        assert_eq!(warnings(&s.idealised()), Vec::new(), "{name}, idealised");
    }
}

#[test]
fn a_reference_faster_than_the_no_load_speed() {
    // 0 -> 90 deg in 10 s peaks at 13.5 deg/s, under 15; 0 -> 110 deg at 16.5, over.
    assert_eq!(paper(&[("end_deg = 45.0", "end_deg = 90.0")]), Vec::new());
    let w = paper(&[("end_deg = 45.0", "end_deg = 110.0")]);
    assert_eq!(w.len(), 2, "one per joint: {w:#?}");
    let p = only(&w, "joint 1's no-load speed");
    assert_eq!(p.key, "trajectory.all", "named as written");
    assert!(p.at.is_some(), "with its line");
    let text = p.to_string();
    assert!(
        (number_after(&text, "reaches ") - 16.5f64.to_radians()).abs() < 1e-4,
        "{text}"
    );
    assert!(text.contains("(16.5 deg/s) at t = 5 s"), "{text}");
    assert!(
        text.contains("no-load speed of 0.2618 rad/s (15 deg/s)"),
        "{text}"
    );
    // Half the bridge gain halves the voltage and the speed: 7.5 deg/s; 0 -> 45 deg
    // (6.75 deg/s) still fits, 0 -> 60 deg (9 deg/s) does not. So does a 12 V supply.
    let half = [("gain = 2.4 ", "gain = 1.2 ")];
    assert_eq!(paper(&half), Vec::new());
    let w = paper(&[half[0], ("end_deg = 45.0", "end_deg = 60.0")]);
    assert!(
        only(&w, "joint 2's no-load speed")
            .to_string()
            .contains("(7.5 deg/s)")
    );
    let w = paper(&[
        ("supply_volts = 24.0", "supply_volts = 12.0"),
        ("end_deg = 45.0", "end_deg = 60.0"),
    ]);
    assert_eq!(w.len(), 2, "{w:#?}");
    // One joint's own gear (in [[rig.joint]]) is named there.
    let w = paper(&[
        ("end_deg = 45.0", "end_deg = 60.0"),
        (
            "sensor = { offset_volts = -0.0045 }",
            "sensor = { offset_volts = -0.0045 }\ngear = { ratio = 3000.0 }",
        ),
    ]);
    assert_eq!(w.len(), 1, "{w:#?}");
    assert!(w[0].message.contains("joint 2's no-load speed"), "{w:#?}");
    // A torque drive has no speed limit of its own.
    assert_eq!(
        textbook(&[("end_deg = 45.0", "end_deg = 2000.0")]),
        Vec::new()
    );
}

#[test]
fn gravity_beyond_the_stall_torque() {
    let vertical = ("gravity = 0.0 ", "gravity = 9.81 ");
    // At the paper's 24 V the stall torque is 7.5 N m, far above 0.9531 N m.
    assert_eq!(paper(&[vertical]), Vec::new());
    // The stall torque goes as 1 / R (the no-load speed does not): R = 2000 ohm gives
    // 7.5 x 293.354 / 2000 = 1.100 N m, which holds; 10 R gives 0.75 N m, which does not.
    let r = "resistance = 293.354391";
    assert_eq!(paper(&[vertical, (r, "resistance = 2000.0")]), Vec::new());
    let w = paper(&[vertical, (r, "resistance = 2933.54391")]);
    let p = only(&w, "gravity needs");
    assert_eq!(w.len(), 1, "joint 2 needs only 0.0965 N m: {w:#?}");
    assert_eq!(p.key, "rig.all.motor");
    let text = p.to_string();
    let (m1, m2, l1, lc1, lc2, g) = (0.471, 0.096, 0.154, 0.154, 0.1025, 9.81);
    let g1 = (m1 * lc1 + m2 * l1) * g + m2 * lc2 * g;
    assert!(
        (number_after(&text, "up to ") - g1).abs() < 1e-3,
        "{g1} {text}"
    );
    assert!(
        text.contains("at joint 1 on the reference at t = 0 s"),
        "{text}"
    );
    assert!(
        (number_after(&text, "stall torque of ") - 0.75).abs() < 1e-9,
        "{text}"
    );

    // A torque drive: its limit, or its gain times the DAC's limit.
    let tb = [("gravity = 0.0 ", "gravity = 9.81 ")];
    assert_eq!(textbook(&tb), Vec::new(), "no limit");
    assert_eq!(
        textbook(&[tb[0], ("limit = \"none\" ", "limit = 1.0 ")]),
        Vec::new()
    );
    let w = textbook(&[tb[0], ("limit = \"none\" ", "limit = 0.9 ")]);
    assert_eq!(only(&w, "gravity needs").key, "rig.all.drive");
    assert!(
        w[0].message.contains("the 0.9 N m its drive can apply"),
        "{w:#?}"
    );
    let w = textbook(&[
        tb[0],
        ("gain = 1.0 ", "gain = 0.09 "),
        (
            "# No [rig.all.dac]",
            "[rig.all.dac]\nlimit = 10.0\nbits = 0\nrange = 10.0\n# No",
        ),
    ]);
    assert!(
        only(&w, "gravity needs").message.contains("0.9 N m"),
        "{w:#?}"
    );

    // Held straight up the arm needs little (0.0965 N m at each joint); from the initial
    // angle q = 0 joint 1 needs 0.9531 N m.
    let up = [
        tb[0],
        ("limit = \"none\" ", "limit = 0.5 "),
        ("start_deg = 0.0", "start_deg = 90.0"),
        ("end_deg = 45.0", "end_deg = 90.0"),
    ];
    let w = textbook(&[
        up[0],
        up[1],
        up[2],
        up[3],
        ("q_deg = [10.0, -10.0]", "q_deg = [90.0, 0.0]"),
    ]);
    assert_eq!(w, Vec::new());
    let w = textbook(&[
        up[0],
        up[1],
        up[2],
        up[3],
        ("q_deg = [10.0, -10.0]", "q_deg = [0.0, 0.0]"),
    ]);
    assert_eq!(w.len(), 1, "{w:#?}");
    assert!(
        w[0].message.contains("at joint 1 at the initial angle"),
        "{w:#?}"
    );
}

#[test]
fn a_measure_window_beyond_the_run() {
    // The last sample of a 10 s run at 1 ms is at 9.999 s.
    assert_eq!(
        paper(&[("window_start = 2.0", "window_start = 9.999")]),
        Vec::new()
    );
    let w = paper(&[("window_start = 2.0", "window_start = 10.0")]);
    assert_eq!(w.len(), 1, "{w:#?}");
    assert_eq!(w[0].key, "metrics.window_start");
    assert!(
        w[0].message.contains("every measure would be empty"),
        "{w:#?}"
    );
    assert!(w[0].at.is_some());
    assert_eq!(
        paper(&[("# window_end = 10.0 ", "window_end = 10.0 #")]),
        Vec::new()
    );
    let w = paper(&[("# window_end = 10.0 ", "window_end = 12.0 #")]);
    assert_eq!(w.len(), 1, "{w:#?}");
    assert_eq!(w[0].key, "metrics.window_end");
    assert!(w[0].message.contains("cover 2 s to 10 s only"), "{w:#?}");
}

#[test]
fn angles_outside_what_the_sensor_reads() {
    // The potentiometer's 300 deg span: +-150 deg.
    assert_eq!(
        paper(&[
            ("q_deg = [10.0, -10.0]", "q_deg = [149.0, -149.0]"),
            ("end_deg = 45.0", "end_deg = 90.0")
        ]),
        Vec::new()
    );
    let w = paper(&[("q_deg = [10.0, -10.0]", "q_deg = [10.0, -160.0]")]);
    assert_eq!(w.len(), 1, "{w:#?}");
    assert_eq!(w[0].key, "initial.q_deg[1]");
    assert_eq!(w[0].value.as_deref(), Some("-160"));
    assert!(w[0].message.contains("+-150 deg"), "{w:#?}");
    // The reference leaving the span, slowly enough for the motors (1.5 x 160 / 20 = 12 deg/s).
    let slow = [
        (
            "duration = 10.0             # [s] [paper]",
            "duration = 20.0 # [s]",
        ),
        ("duration = 10.0             # [s]\n", "duration = 20.0\n"),
    ];
    assert_eq!(
        paper(&[slow[0], slow[1], ("end_deg = 45.0", "end_deg = 140.0")]),
        Vec::new()
    );
    let w = paper(&[slow[0], slow[1], ("end_deg = 45.0", "end_deg = 160.0")]);
    assert_eq!(w.len(), 2, "{w:#?}");
    assert!(only(&w, "the reference reaches 160 deg").key == "trajectory.all");
    // An ADC of +-3 V reads (3 V - 4.5 mV of offset) / 0.033 V/deg = 90.77 deg, before the
    // potentiometer's end.
    let adc = ("adc_range_volts = 10.0", "adc_range_volts = 3.0");
    let w = paper(&[adc, ("q_deg = [10.0, -10.0]", "q_deg = [80.0, -10.0]")]);
    assert_eq!(w, Vec::new());
    let w = paper(&[adc, ("q_deg = [10.0, -10.0]", "q_deg = [100.0, -10.0]")]);
    assert_eq!(w.len(), 1, "{w:#?}");
    assert!((number_after(&w[0].message, "+-") - (3.0 - 0.0045) / 0.033).abs() < 0.01);
    // Exact sensors read any angle.
    assert_eq!(
        textbook(&[("q_deg = [10.0, -10.0]", "q_deg = [170.0, -170.0]")]),
        Vec::new()
    );
}
