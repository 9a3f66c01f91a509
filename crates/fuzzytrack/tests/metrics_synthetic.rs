//! The measures on synthetic signals with values computed by hand.

use fuzzytrack::metrics::{MetricsConfig, command_metrics, error_metrics, settling_time};

#[test]
fn error_measures_of_a_square_wave_by_hand() {
    // 10 samples at dt = 0.5 s (t = 0, 0.5, ..., 4.5); e alternates +0.2, -0.2 from t = 0.
    let dt = 0.5;
    let time: Vec<f64> = (0..10).map(|k| f64::from(k) * dt).collect();
    let e: Vec<f64> = (0..10)
        .map(|k| if k % 2 == 0 { 0.2 } else { -0.2 })
        .collect();
    let cfg = MetricsConfig {
        window_start: 2.0,
        window_end: None,
        settling_fraction: 0.5,
        settling_floor: 0.0,
        settling_hold: 1.0,
    };
    let m = error_metrics(&time, &e, dt, &cfg);
    // Window t >= 2: samples k = 4..9, six samples of |e| = 0.2.
    assert!((m.rms - 0.2).abs() < 1e-15);
    assert!((m.max_abs - 0.2).abs() < 1e-15);
    assert!((m.iae - 6.0 * 0.2 * 0.5).abs() < 1e-15); // 0.6 rad s
    assert!((m.ise - 6.0 * 0.04 * 0.5).abs() < 1e-15); // 0.12 rad² s
    // ITAE = dt * 0.2 * (2 + 2.5 + 3 + 3.5 + 4 + 4.5) = 0.5 * 0.2 * 19.5 = 1.95.
    assert!((m.itae - 1.95).abs() < 1e-14);
    // Band 0.1 is never reached: not settled.
    assert_eq!(m.settling_time, None);
}

#[test]
fn rms_of_a_ramp_by_hand() {
    // e_k = k for k = 0..4 at dt = 1 from t = 0; window from 0: RMS = sqrt((0+1+4+9+16)/5) = sqrt(6).
    let time = [0.0, 1.0, 2.0, 3.0, 4.0];
    let e = [0.0, 1.0, 2.0, 3.0, 4.0];
    let cfg = MetricsConfig {
        window_start: 0.0,
        ..MetricsConfig::default()
    };
    let m = error_metrics(&time, &e, 1.0, &cfg);
    assert!((m.rms - 6f64.sqrt()).abs() < 1e-14);
    assert_eq!(m.max_abs, 4.0);
    // With a window ending at 2 s: samples 0, 1, 2, RMS = sqrt(5/3).
    let cfg = MetricsConfig {
        window_start: 0.0,
        window_end: Some(2.0),
        ..MetricsConfig::default()
    };
    assert!((error_metrics(&time, &e, 1.0, &cfg).rms - (5.0f64 / 3.0).sqrt()).abs() < 1e-14);
}

#[test]
fn settling_time_is_the_last_entry_into_the_band() {
    let time = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
    // Enters the band at 2, leaves at 3, re-enters for good at 4; the record ends at 5.
    let e = [1.0, 0.5, 0.05, 0.2, 0.05, 0.01];
    assert_eq!(settling_time(&time, &e, 0.1, 1.0), Some(4.0));
    assert_eq!(settling_time(&time, &e, 2.0, 1.0), Some(0.0));
    assert_eq!(settling_time(&time, &[1.0; 6], 0.1, 1.0), None);
    assert_eq!(settling_time(&[], &[], 0.1, 1.0), None);
}

#[test]
fn the_band_is_closed_a_sample_on_its_edge_is_inside() {
    // The module's definition is |e| <= b: a sample exactly on the band (0.25 and 1.0
    // are exact in binary) counts as inside, one just above does not.
    let time = [0.0, 1.0, 2.0, 3.0];
    assert_eq!(
        settling_time(&time, &[1.0, 0.25, 0.25, -0.25], 0.25, 1.0),
        Some(1.0)
    );
    assert_eq!(
        settling_time(&time, &[1.0, 0.26, 0.25, 0.0], 0.25, 1.0),
        Some(2.0)
    );
    // Through error_metrics: band = fraction |e(0)| = 0.25 * 1.0, the floor below it.
    let cfg = MetricsConfig {
        window_start: 0.0,
        window_end: None,
        settling_fraction: 0.25,
        settling_floor: 0.0,
        settling_hold: 1.0,
    };
    let m = error_metrics(&time, &[1.0, 0.25, -0.25, 0.25], 1.0, &cfg);
    assert_eq!(m.settling_time, Some(1.0));
}

#[test]
fn settled_means_inside_for_at_least_the_hold_before_the_end() {
    // 10 s at 0.1 s: outside (|e| = 1) until t_in, inside (0.01) from t_in on.
    let time: Vec<f64> = (0..=100).map(|k| f64::from(k) * 0.1).collect();
    let signal = |t_in: f64| -> Vec<f64> {
        time.iter()
            .map(|&t| if t < t_in - 1e-9 { 1.0 } else { 0.01 })
            .collect()
    };
    // Inside only on the last sample: not settled, whatever the hold.
    assert_eq!(settling_time(&time, &signal(10.0), 0.1, 1.0), None);
    assert_eq!(settling_time(&time, &signal(10.0), 0.1, 0.05), None);
    // Inside for the last 0.5 s: not settled with the 1 s hold, settled with a 0.5 s one.
    assert_eq!(settling_time(&time, &signal(9.5), 0.1, 1.0), None);
    assert_eq!(settling_time(&time, &signal(9.5), 0.1, 0.5), Some(time[95]));
    // Inside for exactly the hold (t_s = 9 s, end 10 s): settled at 9 s.
    assert_eq!(settling_time(&time, &signal(9.0), 0.1, 1.0), Some(time[90]));
    assert_eq!(settling_time(&time, &signal(8.9), 0.1, 1.0), Some(time[89]));
    // Through error_metrics, with the default 1 s hold.
    let cfg = MetricsConfig {
        window_start: 0.0,
        settling_fraction: 0.05,
        settling_floor: 0.0,
        ..MetricsConfig::default()
    };
    assert_eq!(cfg.settling_hold, 1.0);
    let m = |e: &[f64], c: &MetricsConfig| error_metrics(&time, e, 0.1, c).settling_time;
    assert_eq!(m(&signal(9.5), &cfg), None);
    assert_eq!(m(&signal(3.0), &cfg), Some(time[30]));
    let short = MetricsConfig {
        settling_hold: 0.4,
        ..cfg
    };
    assert_eq!(m(&signal(9.5), &short), Some(time[95]));
}

#[test]
fn settling_ends_with_the_window() {
    // Inside from 2 s to 5 s, outside again from 6 s on.
    let time: Vec<f64> = (0..=100).map(|k| f64::from(k) * 0.1).collect();
    let e: Vec<f64> = time
        .iter()
        .map(|&t| {
            if (2.0 - 1e-9..6.0 - 1e-9).contains(&t) {
                0.01
            } else {
                1.0
            }
        })
        .collect();
    let cfg = MetricsConfig {
        window_start: 0.0,
        window_end: None,
        settling_fraction: 0.05,
        settling_floor: 0.0,
        settling_hold: 1.0,
    };
    // Over the whole run it leaves the band again: not settled.
    assert_eq!(error_metrics(&time, &e, 0.1, &cfg).settling_time, None);
    // Over a window that ends at 5 s it stayed from 2 s to the end, 3 s: settled at 2 s.
    let to5 = MetricsConfig {
        window_end: Some(5.0),
        ..cfg
    };
    assert_eq!(
        error_metrics(&time, &e, 0.1, &to5).settling_time,
        Some(time[20])
    );
    // A window ending at 2.5 s leaves it only half a second: not settled.
    let to25 = MetricsConfig {
        window_end: Some(2.5),
        ..cfg
    };
    assert_eq!(error_metrics(&time, &e, 0.1, &to25).settling_time, None);
}

#[test]
fn command_measures_by_hand() {
    // Requested 12, -3, 4, -12 V; applied (clipped) 10, -3, 4, -10 V; limit 10 V; window all.
    let time = [0.0, 1.0, 2.0, 3.0];
    let requested = [12.0, -3.0, 4.0, -12.0];
    let applied = [10.0, -3.0, 4.0, -10.0];
    let cfg = MetricsConfig {
        window_start: 0.0,
        ..MetricsConfig::default()
    };
    let m = command_metrics(&time, &requested, &applied, Some(10.0), &cfg);
    assert!((m.rms - ((100.0 + 9.0 + 16.0 + 100.0) / 4.0f64).sqrt()).abs() < 1e-14);
    assert_eq!(m.peak, 10.0);
    assert_eq!(m.peak_requested, 12.0);
    assert_eq!(m.saturated_fraction, 0.5);
    // TV = |-3 - 10| + |4 + 3| + |-10 - 4| = 13 + 7 + 14 = 34.
    assert_eq!(m.total_variation, 34.0);
}

#[test]
fn the_window_includes_both_ends_despite_accumulated_rounding() {
    // Sample times k * 0.1, with the ends of the window off by a rounding error (as k * T
    // accumulated in a loop can be): 2 s comes out 1e-12 s early, 2.5 s 1e-12 s late. Both
    // samples belong to the window [2, 2.5].
    let mut time: Vec<f64> = (0..31).map(|k| f64::from(k) * 0.1).collect();
    time[20] = 2.0 - 1e-12;
    time[25] = 2.5 + 1e-12;
    // e = 1 on samples 20..=25 (t = 2.0 .. 2.5), 100 elsewhere.
    let e: Vec<f64> = (0..31)
        .map(|k| if (20..=25).contains(&k) { 1.0 } else { 100.0 })
        .collect();
    let cfg = MetricsConfig {
        window_start: 2.0,
        window_end: Some(2.5),
        settling_fraction: 0.05,
        settling_floor: 0.0,
        settling_hold: 1.0,
    };
    let m = error_metrics(&time, &e, 0.1, &cfg);
    assert_eq!(m.max_abs, 1.0);
    assert!((m.rms - 1.0).abs() < 1e-15);
    // Six samples of |e| = 1 at dt = 0.1: IAE = ISE = 0.6.
    assert!((m.iae - 0.6).abs() < 1e-14, "{}", m.iae);
    assert!((m.ise - 0.6).abs() < 1e-14, "{}", m.ise);
    // ITAE weights each sample by its time from the start of the run:
    // 0.1 * (2.0 + 2.1 + ... + 2.5) = 0.1 * 13.5 = 1.35.
    assert!((m.itae - 1.35).abs() < 1e-12, "{}", m.itae);
}

#[test]
fn an_empty_window_gives_nan_not_zero() {
    let time = [0.0, 1.0, 2.0];
    let e = [0.1, 0.2, 0.3];
    let cfg = MetricsConfig {
        window_start: 5.0,
        ..MetricsConfig::default()
    };
    let m = error_metrics(&time, &e, 1.0, &cfg);
    assert!(m.rms.is_nan() && m.max_abs.is_nan());
    assert_eq!((m.iae, m.ise, m.itae), (0.0, 0.0, 0.0));
    let c = command_metrics(&time, &e, &e, Some(1.0), &cfg);
    assert_eq!(c, fuzzytrack::metrics::CommandMetrics::default());
}

#[test]
fn rms_divides_by_the_sample_count_not_the_period() {
    // Two samples of 3 and 4 at dt = 0.25: RMS = sqrt((9 + 16) / 2), ISE = 25 * 0.25.
    let time = [0.0, 0.25];
    let e = [3.0, -4.0];
    let cfg = MetricsConfig {
        window_start: 0.0,
        ..MetricsConfig::default()
    };
    let m = error_metrics(&time, &e, 0.25, &cfg);
    assert!((m.rms - 12.5f64.sqrt()).abs() < 1e-15);
    assert!((m.ise - 6.25).abs() < 1e-15);
    assert!((m.iae - 1.75).abs() < 1e-15);
    assert!((m.itae - 0.25 * 0.25 * 4.0).abs() < 1e-15);
    assert_eq!(m.max_abs, 4.0);
}

#[test]
fn settling_band_is_a_fraction_of_the_initial_error_with_a_floor() {
    let time = [0.0, 1.0, 2.0, 3.0, 4.0];
    // |e(0)| = 2: 10 % is a band of 0.2, entered at 3 s and held to the end (1 s).
    let e = [-2.0, 0.5, 0.3, 0.15, 0.1];
    let frac = MetricsConfig {
        window_start: 0.0,
        settling_fraction: 0.1,
        settling_floor: 0.0,
        ..MetricsConfig::default()
    };
    assert_eq!(
        error_metrics(&time, &e, 1.0, &frac).settling_time,
        Some(3.0)
    );
    // A floor of 0.4 widens it: inside from t = 2 s.
    let floor = MetricsConfig {
        settling_floor: 0.4,
        ..frac
    };
    assert_eq!(
        error_metrics(&time, &e, 1.0, &floor).settling_time,
        Some(2.0)
    );
}

#[test]
fn command_measures_respect_the_window() {
    // Samples before t = 2 s are ignored, including for the total variation: its first term
    // is between the first two samples inside the window.
    let time = [0.0, 1.0, 2.0, 3.0, 4.0];
    let requested = [50.0, -50.0, 10.0, -2.0, 3.0];
    let applied = [10.0, -10.0, 10.0, -2.0, 3.0];
    let cfg = MetricsConfig::default();
    let m = command_metrics(&time, &requested, &applied, Some(10.0), &cfg);
    // Window samples 10, -2, 3: RMS sqrt(113 / 3), peak 10, one of three at the limit.
    assert!((m.rms - (113.0f64 / 3.0).sqrt()).abs() < 1e-14);
    assert_eq!(m.peak, 10.0);
    assert_eq!(m.peak_requested, 10.0);
    assert!((m.saturated_fraction - 1.0 / 3.0).abs() < 1e-15);
    assert_eq!(m.total_variation, 12.0 + 5.0);
    // Without a limit nothing saturates.
    let free = command_metrics(&time, &requested, &applied, None, &cfg);
    assert_eq!(free.saturated_fraction, 0.0);
    // A negative request beyond the limit saturates too.
    let m = command_metrics(&[0.0], &[-10.5], &[-10.0], Some(10.0), &cfg_from(0.0));
    assert_eq!(m.saturated_fraction, 1.0);
    assert_eq!(m.peak_requested, 10.5);
}

fn cfg_from(start: f64) -> MetricsConfig {
    MetricsConfig {
        window_start: start,
        ..MetricsConfig::default()
    }
}

#[test]
fn metrics_config_validation_names_the_setting() {
    let key = |c: MetricsConfig| c.validate().unwrap_err().key;
    let d = MetricsConfig::default();
    assert!(d.validate().is_ok());
    assert_eq!(
        key(MetricsConfig {
            window_start: -1.0,
            ..d
        }),
        "window_start"
    );
    assert_eq!(
        key(MetricsConfig {
            window_end: Some(2.0),
            ..d
        }),
        "window_end"
    );
    assert_eq!(
        key(MetricsConfig {
            window_end: Some(f64::NAN),
            ..d
        }),
        "window_end"
    );
    assert_eq!(
        key(MetricsConfig {
            settling_fraction: 1.5,
            ..d
        }),
        "settling_fraction"
    );
    assert_eq!(
        key(MetricsConfig {
            settling_floor: -1.0,
            ..d
        }),
        "settling_floor"
    );
    assert_eq!(
        key(MetricsConfig {
            settling_hold: 0.0,
            ..d
        }),
        "settling_hold"
    );
    // The paper's defaults: from 2 s, 5 % of e(0), at least 0.1 deg.
    assert_eq!(d.window_start, 2.0);
    assert_eq!(d.window_end, None);
    assert_eq!(d.settling_fraction, 0.05);
    assert!((d.settling_floor - 0.1f64.to_radians()).abs() < 1e-18);
}

/// `from_log` takes the true error from `e = q_ref - q`, the measured one from
/// `q_ref - q_meas` and the command measures from the requested command and the DAC output.
#[test]
fn from_log_reads_the_right_channels() {
    use fuzzytrack::metrics::from_log;
    use fuzzytrack::scenario::Scenario;
    use fuzzytrack::sim::Channel;
    let mut s = Scenario::paper();
    s.sim.duration = 3.0;
    let mut sim = s.simulation();
    let named = s.controller("SMC").unwrap();
    let mut c = named.build().unwrap();
    sim.run(c.as_mut()).unwrap();
    let log = sim.log();
    let limits = s.command_limits();
    let got = from_log(log, s.sim.period, &limits, &s.metrics);
    let time = log.time();
    for (j, m) in got.iter().enumerate() {
        let diff = |a: Channel, b: Channel| -> Vec<f64> {
            log.series(a, j)
                .iter()
                .zip(log.series(b, j))
                .map(|(x, y)| x - y)
                .collect()
        };
        let true_e = diff(Channel::QRef, Channel::Q);
        let meas_e = diff(Channel::QRef, Channel::QMeas);
        assert_eq!(
            m.error,
            error_metrics(time, &true_e, s.sim.period, &s.metrics)
        );
        assert_eq!(
            m.measured_error,
            error_metrics(time, &meas_e, s.sim.period, &s.metrics)
        );
        assert_ne!(m.error, m.measured_error, "the ADC offset separates them");
        let cm = command_metrics(
            time,
            log.series(Channel::Command, j),
            log.series(Channel::Dac, j),
            limits[j],
            &s.metrics,
        );
        assert_eq!(m.command, cm);
        // The SMC requests more than the DAC gives on joint 1.
        assert!(m.command.peak_requested > m.command.peak);
    }
    assert!(got[0].command.saturated_fraction > 0.5);
}
