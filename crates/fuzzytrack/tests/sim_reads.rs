//! A log sink says what it reads of a row (`LogSink::reads`), and the loop computes only that:
//! the true errors and the controller's internal signals are skipped for a sink that does not
//! read them, and everything else the sink sees, and the run itself, stays the same to the bit.
//! A pair of sinks reads what either reads.

use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::{Channel, LogSink, NoLog, Reads, Row};

/// Keeps every value of every row, as bits: `t`, every channel of every joint, the internals.
struct Probe {
    reads: Reads,
    rows: Vec<Vec<u64>>,
}

impl Probe {
    fn new(reads: Reads) -> Self {
        Self {
            reads,
            rows: Vec::new(),
        }
    }

    /// Column `c` of every row.
    fn column(&self, c: usize) -> Vec<u64> {
        self.rows.iter().map(|r| r[c]).collect()
    }
}

impl LogSink for Probe {
    fn begin(&mut self, _dof: usize, _internal_names: &'static [&'static str]) {
        self.rows.clear();
    }

    fn record(&mut self, row: &Row<'_>) {
        let mut values = vec![row.t.to_bits()];
        for ch in Channel::ALL {
            values.extend(row.channel(ch).iter().map(|v| v.to_bits()));
        }
        values.extend(row.internals().iter().map(|v| v.to_bits()));
        self.rows.push(values);
    }

    fn reads(&self) -> Reads {
        self.reads
    }
}

/// The paper's experiment, 0.3 s (300 rows).
fn scenario() -> Scenario {
    let mut s = Scenario::paper();
    s.sim.duration = 0.3;
    s
}

/// The columns of the errors `e`, `ed` of `dof` joints (after `t`).
fn error_columns(dof: usize) -> Vec<usize> {
    [Channel::E, Channel::Ed]
        .iter()
        .flat_map(|&ch| (0..dof).map(move |j| 1 + ch as usize * dof + j))
        .collect()
}

#[test]
fn the_full_probe_sees_the_log_of_the_run() {
    // The probe itself: what it records with `Reads::ALL` is the simulation's own log.
    let s = scenario();
    let mut sim = s.simulation();
    let mut c = s.controller("SMC").unwrap().instantiate().unwrap();
    let mut all = Probe::new(Reads::ALL);
    sim.run_into(&mut c, &mut all, None).unwrap();
    sim.run(&mut c).unwrap();
    let log = sim.log();
    assert_eq!(all.rows.len(), log.len());
    let n = 2;
    for (k, ch) in Channel::ALL.iter().enumerate() {
        for j in 0..n {
            let want: Vec<u64> = log.series(*ch, j).iter().map(|v| v.to_bits()).collect();
            assert_eq!(all.column(1 + k * n + j), want, "{ch:?} of joint {j}");
        }
    }
    let at = 1 + Channel::ALL.len() * n;
    for k in 0..log.internal_names().len() {
        for j in 0..n {
            let want: Vec<u64> = log.internal(k, j).iter().map(|v| v.to_bits()).collect();
            assert_eq!(
                all.column(at + k * n + j),
                want,
                "internal {k} of joint {j}"
            );
        }
    }
}

#[test]
fn a_sink_that_reads_less_sees_the_same_run_without_the_skipped_values() {
    let s = scenario();
    let n = 2;
    let skipped_errors = error_columns(n);
    for named in &s.controllers {
        let mut sim = s.simulation();
        let mut c = named.instantiate().unwrap();
        let mut all = Probe::new(Reads::ALL);
        let outcome = sim.run_into(&mut c, &mut all, None).unwrap();
        let internals_at = 1 + Channel::ALL.len() * n;
        let width = all.rows[0].len();
        for reads in [
            Reads::NOTHING,
            Reads {
                errors: true,
                internals: false,
            },
            Reads {
                errors: false,
                internals: true,
            },
        ] {
            let mut some = Probe::new(reads);
            assert_eq!(sim.run_into(&mut c, &mut some, None).unwrap(), outcome);
            assert_eq!(some.rows.len(), all.rows.len(), "{}", named.name);
            for col in 0..width {
                let errors = skipped_errors.contains(&col);
                let internal = col >= internals_at;
                let skipped = (errors && !reads.errors) || (internal && !reads.internals);
                if skipped {
                    // Not computed: left at the zero of the run's start.
                    assert!(
                        some.column(col).iter().all(|&b| b == 0),
                        "{} {reads:?}: column {col} computed",
                        named.name
                    );
                } else {
                    assert_eq!(
                        some.column(col),
                        all.column(col),
                        "{} {reads:?}: column {col}",
                        named.name
                    );
                }
            }
        }
        // The skipped errors are not zero when computed: the check above means something.
        assert!(
            skipped_errors
                .iter()
                .all(|&c| all.column(c).iter().any(|&b| b != 0))
        );
        // A later run that reads everything computes everything again.
        let mut again = Probe::new(Reads::ALL);
        sim.run_into(&mut c, &mut again, None).unwrap();
        assert_eq!(again.rows, all.rows, "{}", named.name);
    }
}

#[test]
fn a_pair_of_sinks_reads_what_either_reads() {
    let s = scenario();
    let mut sim = s.simulation();
    let mut c = s.controller("FLC").unwrap().instantiate().unwrap();
    let mut all = Probe::new(Reads::ALL);
    sim.run_into(&mut c, &mut all, None).unwrap();
    let mut pair = (NoLog, Probe::new(Reads::ALL));
    assert_eq!(pair.reads(), Reads::ALL);
    sim.run_into(&mut c, &mut pair, None).unwrap();
    assert_eq!(pair.1.rows, all.rows);
    let mut pair = (Probe::new(Reads::ALL), NoLog);
    sim.run_into(&mut c, &mut pair, None).unwrap();
    assert_eq!(pair.0.rows, all.rows);
    let errors = Reads {
        errors: true,
        internals: false,
    };
    let internals = Reads {
        errors: false,
        internals: true,
    };
    assert_eq!(errors.or(internals), Reads::ALL);
    assert_eq!(Reads::NOTHING.or(errors), errors);
    assert_eq!((NoLog, NoLog).reads(), Reads::NOTHING);
    assert_eq!(NoLog.reads(), Reads::NOTHING);
}
