//! The key table (`scenario::keys`, printed by `fuzzytrack scenario keys`) lists exactly the
//! keys the parser (`scenario::schema`, serde with `deny_unknown_fields`) accepts: for every
//! table and every kind, serde's own list of accepted fields (from its "unknown field" error)
//! is compared with the table's.

use fuzzytrack::scenario::keys::{self, Section};
use fuzzytrack::scenario::schema::*;
use serde::de::DeserializeOwned;

/// The fields serde accepts for `T`, read from its error on an unknown field.
fn accepted<T: DeserializeOwned + std::fmt::Debug>(toml_text: &str) -> Vec<String> {
    let text = format!("zzz_not_a_key = 1\n{toml_text}");
    let err = toml::from_str::<T>(&text).expect_err("an unknown key is refused");
    let msg = err.to_string();
    if msg.contains("there are no fields") {
        return Vec::new();
    }
    let list = msg
        .split("expected one of ")
        .nth(1)
        .or_else(|| msg.split("expected ").nth(1))
        .unwrap_or_else(|| panic!("no field list in: {msg}"));
    let list = list.lines().next().unwrap();
    if list.contains("no fields") {
        return Vec::new();
    }
    let mut v: Vec<String> = list
        .replace(" or ", ",")
        .split(',')
        .map(|f| f.trim().trim_matches('`').to_owned())
        .filter(|f| !f.is_empty())
        .collect();
    v.sort();
    v
}

fn listed(sec: &Section, kind: Option<&str>) -> Vec<String> {
    let mut v: Vec<String> = sec
        .keys_for(kind)
        .iter()
        .map(|k| k.name.to_owned())
        .collect();
    v.sort();
    v
}

fn same(what: &str, parser: Vec<String>, mut table: Vec<String>, tag: Option<&str>) {
    // serde may or may not list the tag among the fields of a tagged variant.
    if let Some(t) = tag
        && parser.iter().any(|f| f == t)
    {
        table.push(t.to_owned());
        table.sort();
    }
    assert_eq!(
        parser, table,
        "{what}: the parser accepts {parser:?}, the key table lists {table:?}"
    );
}

#[test]
fn plain_tables_list_every_accepted_key() {
    same(
        "scenario",
        accepted::<ScenarioMeta>(""),
        listed(&keys::META, None),
        None,
    );
    same(
        "sim",
        accepted::<SimSection>(""),
        listed(&keys::SIM, None),
        None,
    );
    same(
        "initial",
        accepted::<InitialSection>(""),
        listed(&keys::INITIAL, None),
        None,
    );
    same(
        "metrics",
        accepted::<MetricsSection>(""),
        listed(&keys::METRICS, None),
        None,
    );
    same(
        "payload",
        accepted::<PayloadSection>(""),
        listed(&keys::PAYLOAD, None),
        None,
    );
    same(
        "dac",
        accepted::<DacSection>(""),
        listed(&keys::DAC, None),
        None,
    );
    same(
        "motor",
        accepted::<MotorSection>(""),
        listed(&keys::MOTOR, None),
        None,
    );
    same(
        "gear",
        accepted::<GearSection>(""),
        listed(&keys::GEAR, None),
        None,
    );
    same(
        "friction",
        accepted::<FrictionSection>(""),
        listed(&keys::FRICTION, None),
        None,
    );
    same(
        "rig.all",
        accepted::<JointRigSection>(""),
        listed(&keys::JOINT_RIG, None),
        None,
    );
    same(
        "the file",
        accepted::<ScenarioFile>(""),
        listed(&keys::ROOT, None),
        None,
    );
    use fuzzytrack::scenario::{daq, safety};
    same(
        "safety",
        accepted::<safety::SafetySection>(""),
        listed(&safety::KEYS, None),
        None,
    );
    same(
        "safety.sensor",
        accepted::<safety::SensorSafetySection>(""),
        listed(&safety::SENSOR_KEYS, None),
        None,
    );
    same(
        "daq",
        accepted::<daq::DaqSection>(""),
        listed(&daq::KEYS, None),
        None,
    );
    same(
        "daq.input",
        accepted::<daq::InputSection>(""),
        listed(&daq::INPUT_KEYS, None),
        None,
    );
    same(
        "daq.output",
        accepted::<daq::OutputSection>(""),
        listed(&daq::OUTPUT_KEYS, None),
        None,
    );
}

#[test]
fn every_kind_lists_every_accepted_key() {
    fn kinds<T: DeserializeOwned + std::fmt::Debug>(sec: &Section) {
        let (tag, _) = sec.tag.expect("a tagged section");
        for kind in sec.kinds() {
            let parser = accepted::<T>(&format!("{tag} = \"{kind}\"\n"));
            same(
                &format!("{} {tag} = {kind}", sec.path),
                parser,
                listed(sec, Some(kind)),
                Some(tag),
            );
        }
    }
    kinds::<DriveSection>(&keys::DRIVE);
    kinds::<SensorSection>(&keys::SENSOR);
    kinds::<VelocitySection>(&keys::VELOCITY);
    kinds::<JointTrajectorySection>(&keys::JOINT_TRAJECTORY);
    kinds::<ControllerSection>(&keys::CONTROLLER);
    kinds::<RobotSection>(&keys::ROBOT);
}

#[test]
fn every_section_a_key_points_to_exists() {
    for sec in keys::SECTIONS {
        let all = sec.keys.iter().chain(
            sec.tag
                .iter()
                .flat_map(|(_, k)| k.iter().flat_map(|(_, ks)| ks.iter())),
        );
        for k in all {
            if let keys::Ty::Table(id) = k.ty {
                assert!(
                    keys::section(id).is_some(),
                    "{}.{} -> {id}",
                    sec.path,
                    k.name
                );
            }
        }
    }
}

/// The keys a hand-written parser accepts, read from its error on an unknown key
/// (`... (expected one of: a, b)`, `... (known: a or b, c)`).
fn accepted_by_hand(err: &str) -> Vec<String> {
    let list = err
        .split("expected one of: ")
        .nth(1)
        .or_else(|| err.split("known: ").nth(1))
        .unwrap_or_else(|| panic!("no key list in: {err}"));
    let list = list.split(')').next().unwrap();
    let mut v: Vec<String> = list
        .replace(" or ", ",")
        .split(',')
        .map(|f| f.trim().to_owned())
        .filter(|f| !f.is_empty())
        .collect();
    v.sort();
    v
}

#[test]
fn study_and_tune_list_every_accepted_key() {
    use fuzzytrack::scenario::study_tune as st;
    use fuzzytrack::study::StudySpec;
    use fuzzytrack::tune::spec::TuneSection;
    let table = |text: &str| -> toml::Table { toml::from_str(text).unwrap() };
    let study = |text: &str| {
        StudySpec::parse(&table(text))
            .expect_err("an unknown key is refused")
            .to_string()
    };
    same(
        "study",
        accepted_by_hand(&study("zzz_not_a_key = 1")),
        listed(&st::STUDY_KEYS, None),
        None,
    );
    for kind in st::STUDY_PARAM_KEYS.kinds() {
        let err = study(&format!(
            "seed = 1\n[[param]]\nkey = \"sim.dt\"\ndist = \"{kind}\"\nzzz_not_a_key = 1"
        ));
        same(
            &format!("study.param with dist = \"{kind}\""),
            accepted_by_hand(&err),
            listed(&st::STUDY_PARAM_KEYS, Some(kind)),
            Some("dist"),
        );
    }
    let tune = |text: &str| {
        TuneSection::parse(Some(&table(text)))
            .expect_err("an unknown key is refused")
            .to_string()
    };
    same(
        "tune",
        accepted_by_hand(&tune("zzz_not_a_key = 1")),
        listed(&st::TUNE_KEYS, None),
        None,
    );
    same(
        "tune.param",
        accepted_by_hand(&tune("[[param]]\nzzz_not_a_key = 1")),
        listed(&st::TUNE_PARAM_KEYS, None),
        None,
    );
}
