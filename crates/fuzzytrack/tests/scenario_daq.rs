//! The `[daq]` section: the shipped card scenario reads as its comments say and is the paper's
//! experiment otherwise; the input gain is converted from V/deg once; every mistake is named
//! by its key before any card is opened.

use std::path::Path;

use fuzzytrack::hardware::daq::{Aref, DaqConfig, DaqSide};
use fuzzytrack::scenario::{BUILTIN, PAPER, Scenario};

fn card_file() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-pcidas6014.toml");
    std::fs::read_to_string(path).unwrap()
}

/// The text from `[sim]` up to `[daq]`, `[safety]` or the end: the experiment itself.
fn experiment(text: &str) -> &str {
    let from = text.find("\n[sim]").unwrap();
    let to = text
        .find("\n# The card.")
        .and_then(|card| text[..card].rfind("\n# ---"))
        .unwrap_or(text.len());
    &text[from..to]
}

#[test]
fn the_card_scenario_is_the_paper_wired_to_a_pcidas6014() {
    let text = card_file();
    assert_eq!(
        experiment(&text),
        experiment(PAPER),
        "paper.toml changed: copy it over"
    );
    let s = Scenario::from_toml(&text, "paper-pcidas6014.toml").unwrap();
    let gain = 0.033 * 180.0 / std::f64::consts::PI;
    let expected = DaqConfig {
        device: "/dev/comedi0".into(),
        input: DaqSide {
            subdevice: 0,
            channels: vec![0, 1],
            range: 0,
            aref: Aref::Ground,
            gain: vec![gain, gain],
            offset_volts: vec![0.0, 0.0],
        },
        output: DaqSide {
            subdevice: 1,
            channels: vec![0, 1],
            range: 0,
            aref: Aref::Ground,
            gain: vec![1.0, 1.0],
            offset_volts: vec![0.0, 0.0],
        },
    };
    let daq = s.daq.clone().unwrap();
    assert!(
        (daq.input.gain[0] - gain).abs() < 1e-12,
        "{:?}",
        daq.input.gain
    );
    assert_eq!(
        DaqConfig {
            input: DaqSide {
                gain: expected.input.gain.clone(),
                ..daq.input
            },
            ..daq
        },
        expected
    );
    assert!(s.safety.is_active(), "a real arm runs supervised");
    for (name, _) in BUILTIN {
        assert_eq!(Scenario::builtin(name).unwrap().daq, None, "{name}");
    }
}

fn error(edit: &str, to: &str) -> String {
    let text = card_file();
    let at = text.find("\n[daq]").unwrap();
    let (head, daq) = text.split_at(at);
    assert!(daq.contains(edit), "{edit}");
    let text = format!("{head}{}", daq.replacen(edit, to, 1));
    Scenario::from_toml(&text, "mine.toml")
        .unwrap_err()
        .to_string()
}

#[test]
fn every_mistake_is_named_by_its_key() {
    for (edit, to, message) in [
        (
            "aref = \"ground\"                # single",
            "aref = \"floating\" #",
            "daq.input.aref",
        ),
        (
            "range = 0                      # the card's",
            "range = -1 #",
            "daq.input.range",
        ),
        (
            "channels = [0, 1]              # joint 1",
            "channels = [0] #",
            "daq.input.channels",
        ),
        (
            "channels = [0, 1]              # joint 1",
            "channels = [2, 2] #",
            "daq.input.channels[1]",
        ),
        (
            "volts_per_deg = 0.033",
            "volts_per_deg = [0.033, 0.0]",
            "daq.input.volts_per_deg[1]",
        ),
        (
            "offset_volts = [0.0, 0.0]",
            "offset_volts = [0.0]",
            "daq.input.offset_volts",
        ),
        (
            "volts_per_command = 1.0",
            "volts_per_command = 0",
            "daq.output.volts_per_command[0]",
        ),
        ("subdevice = 1 ", "subdevice = -1 ", "daq.output.subdevice"),
        ("device = \"/dev/comedi0\"", "device = \"\"", "daq.device"),
        (
            "device = \"/dev/comedi0\"",
            "device = \"/dev/comedi0\"\ngain = 2",
            "gain",
        ),
    ] {
        let e = error(edit, to);
        assert!(e.contains("mine.toml") && e.contains(message), "{to}: {e}");
    }
}
