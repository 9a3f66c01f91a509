//! The Comedi backend through its real FFI path, linked against Debian's comedilib, on a
//! simulated PCI-DAS6014 (`tests/daq_double/comedi_double.c`: comedilib's functions over a
//! card in memory, preloaded in front of libcomedi). Counts to angles through the range and
//! the calibration, commands to DAC counts, every bad setting named by its key, the lifecycle
//! (zero at activation, the safe command and close at the end), a card error ending the run as
//! a device fault, a supervisor trip, and the paper's FLC closing the loop on the twin wired
//! to the card.
//!
//! Run: `cargo test --release -p fuzzytrack --features comedi --test daq_comedi`. The test
//! builds the double with the system's C compiler (`$CC`, default `cc`) and runs itself again
//! with it preloaded; the card's state is global, so the tests run one after the other.

use std::ffi::{CString, c_char, c_int, c_uint, c_ulong, c_void};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::sync::OnceLock;

use fuzzytrack::hardware::daq::comedilib::Comedilib;
use fuzzytrack::hardware::daq::{DaqConfig, DaqRig};
use fuzzytrack::hardware::{Applied, Fault, Hardware, HardwareError, Sample, Twin};
use fuzzytrack::model::Robot;
use fuzzytrack::safety::TripCause;
use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::{Channel, Log, Outcome};

// ---- the simulated card ---------------------------------------------------------------------

/// The double's control functions, found in the running process (the preloaded library).
struct Card {
    reset: unsafe extern "C" fn(*const c_char),
    set_input: unsafe extern "C" fn(c_uint, c_uint),
    output: unsafe extern "C" fn(c_uint) -> c_uint,
    reads: unsafe extern "C" fn() -> c_ulong,
    writes: unsafe extern "C" fn() -> c_ulong,
    write_at: unsafe extern "C" fn(c_ulong, *mut c_uint, *mut c_uint) -> c_int,
    fail_reads_from: unsafe extern "C" fn(i64, c_int),
    fail_writes_from: unsafe extern "C" fn(i64, c_int),
    last_read: unsafe extern "C" fn(*mut c_uint, *mut c_uint),
    is_open: unsafe extern "C" fn() -> c_int,
    closes: unsafe extern "C" fn() -> c_int,
    locked: unsafe extern "C" fn(c_uint) -> c_int,
    hold_lock_elsewhere: unsafe extern "C" fn(c_uint),
    on_write: unsafe extern "C" fn(Option<unsafe extern "C" fn(*mut c_void, c_uint)>, *mut c_void),
}

fn symbol(name: &str) -> Option<*mut c_void> {
    let name = CString::new(name).unwrap();
    // SAFETY: a valid C string; RTLD_DEFAULT searches the process's libraries.
    let p = unsafe { libc::dlsym(libc::RTLD_DEFAULT, name.as_ptr()) };
    (!p.is_null()).then_some(p)
}

fn card() -> &'static Card {
    static CARD: OnceLock<Card> = OnceLock::new();
    CARD.get_or_init(|| {
        macro_rules! f {
            ($name:literal) => {
                // SAFETY: the double defines the function with this signature, and a function
                // pointer has the size of a data pointer on the platforms comedilib runs on.
                unsafe {
                    std::mem::transmute_copy(
                        &symbol(concat!("comedi_double_", $name)).expect($name),
                    )
                }
            };
        }
        Card {
            reset: f!("reset"),
            set_input: f!("set_input"),
            output: f!("output"),
            reads: f!("reads"),
            writes: f!("writes"),
            write_at: f!("write_at"),
            fail_reads_from: f!("fail_reads_from"),
            fail_writes_from: f!("fail_writes_from"),
            last_read: f!("last_read"),
            is_open: f!("is_open"),
            closes: f!("closes"),
            locked: f!("locked"),
            hold_lock_elsewhere: f!("hold_lock_elsewhere"),
            on_write: f!("on_write"),
        }
    })
}

/// A fresh card at `/dev/comedi0`, every input at mid-scale.
fn fresh_card() -> &'static Card {
    let c = card();
    let dev = CString::new("/dev/comedi0").unwrap();
    // SAFETY: the double's functions, called from one thread.
    unsafe { (c.reset)(dev.as_ptr()) };
    c
}

impl Card {
    fn set_volts(&self, chan: u32, v: f64) {
        // SAFETY: as above.
        unsafe { (self.set_input)(chan, counts(v)) }
    }
    fn output(&self, chan: u32) -> u32 {
        // SAFETY: as above.
        unsafe { (self.output)(chan) }
    }
    fn writes(&self) -> c_ulong {
        // SAFETY: as above.
        unsafe { (self.writes)() }
    }
    fn reads(&self) -> c_ulong {
        // SAFETY: as above.
        unsafe { (self.reads)() }
    }
    fn write_at(&self, i: c_ulong) -> (u32, u32) {
        let (mut ch, mut c) = (0, 0);
        // SAFETY: as above, valid pointers.
        assert_eq!(unsafe { (self.write_at)(i, &raw mut ch, &raw mut c) }, 1);
        (ch, c)
    }
    fn is_open(&self) -> bool {
        // SAFETY: as above.
        unsafe { (self.is_open)() != 0 }
    }
}

/// Counts of `volts` on a 16-bit ±10 V channel of the card (its data sheet: 0 counts at
/// -10 V, 65535 at +10 V, straight in between), nearest, clamped.
fn counts(volts: f64) -> u32 {
    ((volts + 10.0) / 20.0 * 65535.0)
        .round()
        .clamp(0.0, 65535.0) as u32
}

/// Volts of `counts` on a 16-bit ±10 V channel.
fn volts(counts: u32) -> f64 {
    -10.0 + 20.0 * f64::from(counts) / 65535.0
}

// ---- the wiring -----------------------------------------------------------------------------

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The shipped scenario of the paper's card, wired as the tests need: pots on channels 3
/// and 4 (differential), joint 2's falling, offsets 0.1 and -0.2 V; drives with 2 V per
/// command unit and 0.05 V offset on joint 1.
fn scenario_text() -> String {
    let text = std::fs::read_to_string(repo().join("scenarios/paper-pcidas6014.toml")).unwrap();
    let at = text.find("\n[daq]").expect("a [daq] section");
    let (paper, daq) = text.split_at(at);
    let input = "channels = [0, 1]              # joint 1, joint 2";
    assert!(daq.contains(input));
    let daq = daq
        .replacen(input, "channels = [3, 4]", 1)
        .replacen(
            "aref = \"ground\"                # single-ended",
            "aref = \"diff\" #",
            1,
        )
        .replacen(
            "volts_per_deg = 0.033 ",
            "volts_per_deg = [0.033, -0.033] ",
            1,
        )
        .replacen(
            "offset_volts = [0.0, 0.0] ",
            "offset_volts = [0.1, -0.2] ",
            1,
        )
        .replacen(
            "volts_per_command = 1.0 ",
            "volts_per_command = [2.0, 0.5] ",
            1,
        )
        .replacen("offset_volts = 0.0 ", "offset_volts = [0.05, 0.0] ", 1);
    format!("{paper}{daq}")
}

fn scenario() -> Scenario {
    Scenario::from_toml(&scenario_text(), "test-card.toml").unwrap()
}

const V_PER_RAD: f64 = 0.033 * 180.0 / std::f64::consts::PI;
/// Joint angle of one ADC count [rad].
const LSB_RAD: f64 = 20.0 / 65535.0 / V_PER_RAD;

fn rig_for(s: &Scenario, config: DaqConfig) -> DaqRig<Comedilib> {
    let velocity = s.rig.joints.iter().map(|j| j.velocity).collect();
    DaqRig::new(config, velocity, s.sim.period, Comedilib::new()).unwrap()
}

fn rig(s: &Scenario) -> DaqRig<Comedilib> {
    rig_for(s, s.daq.clone().expect("the scenario has [daq]"))
}

// ---- the tests ------------------------------------------------------------------------------

fn the_test_runs_on_debians_comedilib_and_the_double() {
    let maps = std::fs::read_to_string("/proc/self/maps").unwrap();
    assert!(maps.contains("libcomedi.so"), "libcomedi is not linked in");
    assert!(
        maps.contains("libcomedi_double.so"),
        "the double is not preloaded"
    );
    // comedi_open resolves to the double's (it knows /dev/comedi0), not to libcomedi's.
    let card = fresh_card();
    let mut r = rig(&scenario());
    r.configure().unwrap();
    assert!(card.is_open());
}

fn counts_become_angles_through_the_range_and_the_calibration() {
    let card = fresh_card();
    let s = scenario();
    let mut r = rig(&s);
    r.configure().unwrap();
    r.activate().unwrap();
    // Joint 1 at 0.5 rad: 0.1 + 0.5 * 1.8908 V on channel 3; joint 2 at -0.3 rad on its
    // falling pot: -0.2 + 0.3 * 1.8908 V on channel 4.
    card.set_volts(3, 0.1 + 0.5 * V_PER_RAD);
    card.set_volts(4, -0.2 + 0.3 * V_PER_RAD);
    let mut sample = Sample::new(2);
    r.read(&mut sample).unwrap();
    assert!(
        (sample.q_meas[0] - 0.5).abs() <= LSB_RAD / 2.0,
        "{}",
        sample.q_meas[0]
    );
    assert!(
        (sample.q_meas[1] + 0.3).abs() <= LSB_RAD / 2.0,
        "{}",
        sample.q_meas[1]
    );
    assert_eq!(sample.q, sample.q_meas, "no ground truth on a card");
    assert_eq!(sample.qd_est, vec![0.0, 0.0], "at rest at the first sample");
    // The read went to the configured range and reference (AREF_DIFF = 2).
    let (mut range, mut aref) = (9, 9);
    // SAFETY: the double's function, valid pointers.
    unsafe { (card.last_read)(&raw mut range, &raw mut aref) };
    assert_eq!((range, aref), (0, 2));
    // Exactly: mid-scale (32768 counts, +0.15 mV) on joint 1 is (0.000153 - 0.1) / 1.8908 rad.
    // SAFETY: as above.
    unsafe { (card.set_input)(3, 32768) };
    r.read(&mut sample).unwrap();
    let v = -10.0 + 20.0 * 32768.0 / 65535.0;
    assert!((sample.q_meas[0] - (v - 0.1) / V_PER_RAD).abs() < 1e-12);
}

fn commands_become_dac_counts_through_the_calibration_clipped_to_the_range() {
    let card = fresh_card();
    let s = scenario();
    let mut r = rig(&s);
    r.configure().unwrap();
    r.activate().unwrap();
    // Activation put out the zero command: 0.05 V on joint 1, 0 V on joint 2.
    assert_eq!(
        (card.output(0), card.output(1)),
        (counts(0.05), counts(0.0))
    );
    let mut a = Applied::new(2);
    // Joint 1: 0.05 + 2 * 1.2 = 2.45 V; joint 2: 0.5 * -3 = -1.5 V.
    r.write(&[1.2, -3.0], &mut a).unwrap();
    assert_eq!(
        (card.output(0), card.output(1)),
        (counts(2.45), counts(-1.5))
    );
    // What the DAC puts out, in command units: within half a count of the command.
    assert!(
        (a.dac[0] - 1.2).abs() <= 0.5 * 20.0 / 65535.0 / 2.0,
        "{}",
        a.dac[0]
    );
    assert!(
        (a.dac[1] + 3.0).abs() <= 0.5 * 20.0 / 65535.0 / 0.5,
        "{}",
        a.dac[1]
    );
    assert_eq!(a.dac[0], (volts(counts(2.45)) - 0.05) / 2.0);
    assert!(
        a.drive[0].is_nan() && a.current[0].is_nan(),
        "unknown on a card"
    );
    // Beyond the ±10 V range: clipped to the ends (0.05 + 2 * 7 = 14.05 V, 0.5 * -30 = -15 V).
    r.write(&[7.0, -30.0], &mut a).unwrap();
    assert_eq!((card.output(0), card.output(1)), (65535, 0));
    assert_eq!(a.dac, vec![(10.0 - 0.05) / 2.0, -10.0 / 0.5]);
}

fn velocity_is_the_rigs_estimator_on_the_sampled_angle() {
    let card = fresh_card();
    let s = scenario();
    let mut r = rig(&s);
    r.configure().unwrap();
    r.activate().unwrap();
    let mut sample = Sample::new(2);
    let mut a = Applied::new(2);
    let mut previous: Option<f64> = None;
    for k in 0..5u32 {
        let q = 0.2 + 0.01 * f64::from(k);
        card.set_volts(3, 0.1 + q * V_PER_RAD);
        r.read(&mut sample).unwrap();
        assert_eq!(sample.k, u64::from(k));
        if let Some(p) = previous {
            // The paper's backward difference, (q_k - q_(k-1)) / T, at 10 rad/s.
            assert!((sample.qd_est[0] - (sample.q_meas[0] - p) / 0.001).abs() < 1e-9);
            assert!((sample.qd_est[0] - 10.0).abs() <= 2.0 * LSB_RAD / 0.001);
        }
        previous = Some(sample.q_meas[0]);
        r.write(&[0.0, 0.0], &mut a).unwrap();
    }
}

/// `configure`'s message for the scenario text changed by `edit`.
fn setup_error(edit: impl Fn(String) -> String) -> String {
    let card = fresh_card();
    let s = Scenario::from_toml(&edit(scenario_text()), "test-card.toml").unwrap();
    let mut r = rig(&s);
    match r.configure() {
        Err(HardwareError::Setup(m)) => {
            assert!(!card.is_open(), "closed after a failed configure: {m}");
            m
        }
        other => panic!("{other:?}"),
    }
}

fn every_bad_setting_of_the_card_is_named_by_its_key() {
    let cases: [(&str, &str, &str); 6] = [
        (
            "device = \"/dev/comedi0\"",
            "device = \"/dev/comedi7\"",
            "daq.device = \"/dev/comedi7\": cannot open it: comedi_open: No such file or directory",
        ),
        (
            "subdevice = 0                  # cb_pcidas64: subdevice 0",
            "subdevice = 4 #",
            "daq.input.subdevice = 4: subdevice 4 of /dev/comedi0 is a digital input/output, not \
             an analog input (driver cb_pcidas64, board pci-das6014)",
        ),
        (
            "subdevice = 1                  # cb_pcidas64: subdevice 1",
            "subdevice = 0 #",
            "daq.output.subdevice = 0: subdevice 0 of /dev/comedi0 is an analog input, not an \
             analog output",
        ),
        (
            "subdevice = 1                  # cb_pcidas64: subdevice 1",
            "subdevice = 9 #",
            "daq.output.subdevice = 9: /dev/comedi0 has subdevices 0 to 4",
        ),
        (
            "channels = [0, 1]\nrange = 0                      # +-10 V",
            "channels = [0, 2]\nrange = 0 #",
            "daq.output.channels[1] = 2: subdevice 1 of /dev/comedi0 has channels 0 to 1",
        ),
        (
            "range = 0                      # the card's range table",
            "range = 4 #",
            "daq.input.range = 4: channel 3 of subdevice 0 has 4 ranges: 0 [-10, 10] V, \
             1 [-5, 5] V, 2 [-0.5, 0.5] V, 3 [-0.05, 0.05] V",
        ),
    ];
    for (from, to, message) in cases {
        let m = setup_error(|t| {
            assert!(t.contains(from), "{from}");
            t.replacen(from, to, 1)
        });
        assert!(m.starts_with(message), "\n{m}\n{message}");
    }
}

fn a_card_held_by_another_program_is_refused() {
    let card = fresh_card();
    // SAFETY: the double's function.
    unsafe { (card.hold_lock_elsewhere)(1) };
    let mut r = rig(&scenario());
    match r.configure() {
        Err(HardwareError::Setup(m)) => assert!(
            m.starts_with(
                "daq.output.subdevice = 1: cannot lock it (another program using the card?): \
                 comedi_lock: Device or resource busy"
            ),
            "{m}"
        ),
        other => panic!("{other:?}"),
    }
    assert_eq!(card.writes(), 0, "nothing was written to a card in use");
    assert!(!card.is_open());
}

fn the_lifecycle_zeroes_at_activation_and_leaves_the_safe_command_at_the_end() {
    let card = fresh_card();
    let s = scenario();
    let mut r = rig(&s);
    r.configure().unwrap();
    // SAFETY: the double's function.
    assert!(unsafe { (card.locked)(0) == 1 && (card.locked)(1) == 1 });
    assert_eq!(card.writes(), 0, "configure does not drive");
    r.activate().unwrap();
    assert_eq!(card.writes(), 2);
    assert_eq!(card.write_at(0), (0, counts(0.05)));
    assert_eq!(card.write_at(1), (1, counts(0.0)));
    let mut a = Applied::new(2);
    r.write(&[3.0, 3.0], &mut a).unwrap();
    r.deactivate(&[0.5, -1.0]);
    // The safe command (0.05 + 2 * 0.5 V, 0.5 * -1 V), then unlocked and closed.
    assert_eq!(card.write_at(4), (0, counts(1.05)));
    assert_eq!(card.write_at(5), (1, counts(-0.5)));
    assert!(!card.is_open());
    // SAFETY: the double's functions.
    assert!(unsafe { (card.locked)(0) == 0 && (card.closes)() == 1 });
    assert!(matches!(r.activate(), Err(HardwareError::Setup(_))));
    drop(r);
    // SAFETY: as above.
    assert_eq!(unsafe { (card.closes)() }, 1, "closed once");
}

fn a_rig_dropped_without_deactivation_is_left_at_the_zero_command() {
    let card = fresh_card();
    let mut r = rig(&scenario());
    r.configure().unwrap();
    r.activate().unwrap();
    r.write(&[4.0, 4.0], &mut Applied::new(2)).unwrap();
    drop(r);
    assert_eq!(
        (card.output(0), card.output(1)),
        (counts(0.05), counts(0.0))
    );
    assert!(!card.is_open());
}

/// The scenario's twin wired to the card: the DAC outputs drive its motors for one period
/// (the drives see volts, the controller's command units are `volts_per_command` of them),
/// and its true angles come back through the pots' volts on channels 3 and 4.
struct Plant {
    twin: Twin<Robot>,
    sample: Sample,
    applied: Applied,
    activated: bool,
}

fn pot_volts(q: &[f64]) -> [f64; 2] {
    [0.1 + q[0] * V_PER_RAD, -0.2 - q[1] * V_PER_RAD]
}

unsafe extern "C" fn plant_hook(ctx: *mut c_void, chan: c_uint) {
    if chan != 1 {
        return;
    }
    // SAFETY: ctx is the `Plant` the test registered, alive while the rig runs.
    let p = unsafe { &mut *ctx.cast::<Plant>() };
    let c = card();
    // The rig's own zeroing at activation is not a period of the run.
    if std::mem::replace(&mut p.activated, true) {
        // SAFETY: the double's function.
        let u = [
            (volts(unsafe { (c.output)(0) }) - 0.05) / 2.0,
            volts(unsafe { (c.output)(1) }) / 0.5,
        ];
        p.twin.write(&u, &mut p.applied).unwrap();
        p.twin.read(&mut p.sample).unwrap();
    }
    let v = pot_volts(&p.sample.q);
    // SAFETY: the double's function.
    unsafe {
        (c.set_input)(3, counts(v[0]));
        (c.set_input)(4, counts(v[1]));
    }
}

fn wire_plant(s: &Scenario) -> Box<Plant> {
    let mut twin = Twin::new(
        s.robot.clone(),
        s.rig.clone(),
        s.initial.clone(),
        s.sim.clone(),
    )
    .unwrap();
    twin.activate().unwrap();
    let mut sample = Sample::new(2);
    twin.read(&mut sample).unwrap();
    let card = card();
    let v = pot_volts(&sample.q);
    card.set_volts(3, v[0]);
    card.set_volts(4, v[1]);
    let mut plant = Box::new(Plant {
        twin,
        sample,
        applied: Applied::new(2),
        activated: false,
    });
    // SAFETY: the plant outlives the run (the caller keeps the box until the end).
    unsafe { (card.on_write)(Some(plant_hook), (&raw mut *plant).cast()) };
    plant
}

fn control_on_card(s: &Scenario) -> (Outcome, Log) {
    let mut r = rig(s);
    r.configure().unwrap();
    let mut control = s.control_loop();
    let mut log = Log::with_capacity(2, s.sim.samples());
    let mut c = s.controller("FLC").unwrap().build().unwrap();
    let outcome = control.run(c.as_mut(), &mut r, &mut log).unwrap();
    (outcome, log)
}

fn unhook() {
    // SAFETY: the double's function.
    unsafe { (card().on_write)(None, std::ptr::null_mut()) };
}

fn the_flc_closes_the_loop_on_the_twin_through_the_card() {
    let card = fresh_card();
    let mut s = scenario();
    s.sim.duration = 4.0;
    let plant = wire_plant(&s);
    let (outcome, log) = control_on_card(&s);
    unhook();
    drop(plant);
    assert_eq!(outcome, Outcome::Completed);
    assert_eq!(log.len(), 4000);
    // The same experiment simulated: through the card's channels, offsets, gains and joint
    // 2's falling pot, the tracking error is the simulated run's (the card quantises once
    // more: 16 bits at 0.033 V/deg, a count is 0.0093 deg).
    let mut sim = s.simulation();
    sim.run(s.controller("FLC").unwrap().build().unwrap().as_mut())
        .unwrap();
    for joint in 0..2 {
        let rms = |l: &Log| {
            let e = l.series(Channel::E, joint);
            (e[2000..].iter().map(|x| x * x).sum::<f64>() / (e.len() - 2000) as f64).sqrt()
        };
        let (ours, theirs) = (rms(&log), rms(sim.log()));
        assert!(
            (ours - theirs).abs() <= 0.25 * theirs + 2.0 * LSB_RAD,
            "joint {joint}: RMS {ours} rad through the card, {theirs} rad simulated"
        );
    }
    // Two reads and two writes a period; at the end the safe command (zero: 0.05 V, 0 V).
    assert_eq!(card.reads(), 2 * 4000);
    assert_eq!(card.writes(), 2 + 2 * 4000 + 2);
    assert_eq!(
        (card.output(0), card.output(1)),
        (counts(0.05), counts(0.0))
    );
    assert!(!card.is_open());
}

fn a_card_error_ends_the_run_as_a_device_fault_with_the_safe_command_out() {
    let card = fresh_card();
    let mut s = scenario();
    s.sim.duration = 1.0;
    let plant = wire_plant(&s);
    // Two reads a period: the second read of period 300 fails with EIO.
    // SAFETY: the double's function.
    unsafe { (card.fail_reads_from)(2 * 300 + 1, libc::EIO) };
    let (outcome, log) = control_on_card(&s);
    unhook();
    drop(plant);
    match outcome {
        Outcome::Fault {
            time,
            fault: Fault::Device { code },
        } => {
            assert_eq!(code, libc::EIO);
            assert!((time - 0.3).abs() < 1e-9, "{time}");
            assert_eq!(
                Fault::Device { code }.to_string(),
                "device error 5 (Input/output error (os error 5))"
            );
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(log.len(), 300, "the log so far is kept");
    let last = card.writes() - 1;
    assert_eq!(card.write_at(last - 1), (0, counts(0.05)));
    assert_eq!(card.write_at(last), (1, counts(0.0)));
    assert!(!card.is_open());
}

fn a_write_error_ends_the_run_with_the_safe_command_tried_on_every_output() {
    let card = fresh_card();
    let mut s = scenario();
    s.sim.duration = 1.0;
    let plant = wire_plant(&s);
    // Zeroing (2) then 100 periods of 2 writes: the 203rd write on (period 100, joint 2)
    // fails, and so does every later one.
    // SAFETY: the double's function.
    unsafe { (card.fail_writes_from)(2 + 2 * 100 + 1, libc::EIO) };
    let (outcome, log) = control_on_card(&s);
    unhook();
    drop(plant);
    assert!(
        matches!(outcome, Outcome::Fault { fault: Fault::Device { code: 5 }, time } if (time - 0.1).abs() < 1e-9),
        "{outcome:?}"
    );
    assert!(log.len() >= 100, "{}", log.len());
    assert_eq!(card.writes(), 2 + 2 * 100 + 1);
    assert!(!card.is_open());
}

fn a_sensor_jump_trips_the_supervisor_and_leaves_the_safe_command_out() {
    let card = fresh_card();
    let mut s = scenario();
    s.sim.duration = 1.0;
    let mut r = rig(&s);
    r.configure().unwrap();
    let mut control = s.control_loop();
    let mut log = Log::with_capacity(2, s.sim.samples());
    let mut c = s.controller("FLC").unwrap().build().unwrap();
    // The arm held at its initial angles (10 and -10 deg); at period 50 joint 2's pot jumps
    // by 5 deg (a broken wiper), more than [safety.sensor] jump_max_deg = 2.
    let q0 = [10f64.to_radians(), -10f64.to_radians()];
    let v = pot_volts(&q0);
    card.set_volts(3, v[0]);
    card.set_volts(4, v[1]);
    control.start(c.as_mut(), &mut r, &mut log).unwrap();
    let mut outcome = None;
    for k in 0..1000 {
        if k == 50 {
            card.set_volts(4, v[1] - 5f64.to_radians() * V_PER_RAD);
        }
        if let Some(o) = control.step(c.as_mut(), &mut r, &mut log) {
            outcome = Some(o);
            break;
        }
    }
    match outcome.unwrap() {
        Outcome::Tripped {
            time,
            joint,
            cause: TripCause::SensorJump { jump, .. },
        } => {
            assert_eq!(joint, 1);
            assert!((time - 0.05).abs() < 1e-9, "{time}");
            assert!(
                (jump.abs() - 5f64.to_radians()).abs() < 2.0 * LSB_RAD,
                "{jump}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        (card.output(0), card.output(1)),
        (counts(0.05), counts(0.0))
    );
    assert!(!card.is_open());
}

// ---- the harness ----------------------------------------------------------------------------

const TESTS: &[(&str, fn())] = &[
    (
        "the_test_runs_on_debians_comedilib_and_the_double",
        the_test_runs_on_debians_comedilib_and_the_double,
    ),
    (
        "counts_become_angles_through_the_range_and_the_calibration",
        counts_become_angles_through_the_range_and_the_calibration,
    ),
    (
        "commands_become_dac_counts_through_the_calibration_clipped_to_the_range",
        commands_become_dac_counts_through_the_calibration_clipped_to_the_range,
    ),
    (
        "velocity_is_the_rigs_estimator_on_the_sampled_angle",
        velocity_is_the_rigs_estimator_on_the_sampled_angle,
    ),
    (
        "every_bad_setting_of_the_card_is_named_by_its_key",
        every_bad_setting_of_the_card_is_named_by_its_key,
    ),
    (
        "a_card_held_by_another_program_is_refused",
        a_card_held_by_another_program_is_refused,
    ),
    (
        "the_lifecycle_zeroes_at_activation_and_leaves_the_safe_command_at_the_end",
        the_lifecycle_zeroes_at_activation_and_leaves_the_safe_command_at_the_end,
    ),
    (
        "a_rig_dropped_without_deactivation_is_left_at_the_zero_command",
        a_rig_dropped_without_deactivation_is_left_at_the_zero_command,
    ),
    (
        "the_flc_closes_the_loop_on_the_twin_through_the_card",
        the_flc_closes_the_loop_on_the_twin_through_the_card,
    ),
    (
        "a_card_error_ends_the_run_as_a_device_fault_with_the_safe_command_out",
        a_card_error_ends_the_run_as_a_device_fault_with_the_safe_command_out,
    ),
    (
        "a_write_error_ends_the_run_with_the_safe_command_tried_on_every_output",
        a_write_error_ends_the_run_with_the_safe_command_tried_on_every_output,
    ),
    (
        "a_sensor_jump_trips_the_supervisor_and_leaves_the_safe_command_out",
        a_sensor_jump_trips_the_supervisor_and_leaves_the_safe_command_out,
    ),
];

/// Builds the double into the target's scratch folder.
fn build_double() -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/daq_double/comedi_double.c");
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("libcomedi_double.so");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let status = Command::new(&cc)
        .args([
            "-shared", "-fPIC", "-O1", "-Wall", "-Wextra", "-Werror", "-o",
        ])
        .arg(&out)
        .arg(&src)
        .status()
        .unwrap_or_else(|e| panic!("{cc}: {e} (a C compiler builds the simulated card)"));
    assert!(status.success(), "{cc} could not build {}", src.display());
    out
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if symbol("comedi_double_reset").is_none() {
        // Not under the double yet: build it and run again with it preloaded.
        let double = build_double();
        let status = Command::new(std::env::current_exe().unwrap())
            .args(&args)
            .env("LD_PRELOAD", &double)
            .status()
            .unwrap();
        return if status.success() {
            ExitCode::SUCCESS
        } else {
            ExitCode::FAILURE
        };
    }
    let filter: Vec<&String> = args.iter().filter(|a| !a.starts_with('-')).collect();
    let list = args.iter().any(|a| a == "--list");
    let chosen: Vec<_> = TESTS
        .iter()
        .filter(|(name, _)| filter.is_empty() || filter.iter().any(|f| name.contains(f.as_str())))
        .collect();
    if list {
        for (name, _) in chosen {
            println!("{name}: test");
        }
        return ExitCode::SUCCESS;
    }
    println!("\nrunning {} tests (one at a time: one card)", chosen.len());
    let mut failed = Vec::new();
    for (name, test) in &chosen {
        let ok = std::panic::catch_unwind(test).is_ok();
        unhook();
        println!("test {name} ... {}", if ok { "ok" } else { "FAILED" });
        if !ok {
            failed.push(*name);
        }
    }
    println!(
        "\ntest result: {}. {} passed; {} failed\n",
        if failed.is_empty() { "ok" } else { "FAILED" },
        chosen.len() - failed.len(),
        failed.len()
    );
    if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
