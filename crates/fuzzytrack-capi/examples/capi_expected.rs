//! Writes the reference values the C and C++ programs of `examples/c` and `examples/cpp`
//! must reproduce through the C API, computed here with the Rust library directly (not
//! through the C API): `cargo run --release -p fuzzytrack-capi --example capi_expected >
//! expected.txt`.
//!
//! Each line is one case, numbers in Rust's shortest round-trip form:
//!
//! ```text
//! ctrl NAME t dt dof q_ref.. qd_ref.. qdd_ref.. q_meas.. qd_est.. command..
//! fis NAME n_in x.. n_out y..
//! rnea ROBOT dof q.. qd.. qdd.. tau..
//! aba ROBOT dof q.. qd.. tau.. qdd..
//! crba ROBOT dof q.. M (row-major)..
//! ```
//!
//! The controllers named `paper/X` are the paper scenario's; `gains/X` are built from the
//! paper's gains (the C program passes the same gains); `fis/FuzzyPD` is the fuzzy PD
//! controller around `fis/paper-4rule.fis` with the FLC's gains and the paper sign.
//! `ctrl` lines of one controller come in run order: the SMC integrates its error.

use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;

use fuzzytrack::control::{
    ControlInput, Controller, Ctc, CtcGains, Flc, FlcGains, FuzzyPd, FuzzyPdGains, OutputSign, Pd,
    PdGains, Smc, SmcEstimate, SmcGains,
};
use fuzzytrack::model::{Dynamics, Planar2};
use fuzzytrack::scenario::Scenario;
use fuzzytrack_fis::Fis;
use nalgebra::DMatrix;

/// A small deterministic generator (xorshift64*), so that the cases are the same on every
/// machine.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }

    fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }
}

fn nums(out: &mut String, v: &[f64]) {
    for x in v {
        let _ = write!(out, " {x:e}");
    }
}

fn controllers(out: &mut String, rng: &mut Rng) {
    let paper = Scenario::paper();
    let mut list: Vec<(String, Box<dyn Controller>)> = Vec::new();
    for name in ["PD", "FLC", "CTC", "SMC"] {
        let c = paper.controller(name).expect("the paper scenario has it");
        list.push((format!("paper/{name}"), c.build().expect("valid")));
    }
    list.push((
        "gains/PD".into(),
        Box::new(Pd::new(PdGains::paper()).unwrap()),
    ));
    list.push((
        "gains/FLC".into(),
        Box::new(Flc::new(FlcGains::paper()).unwrap()),
    ));
    list.push((
        "gains/CTC".into(),
        Box::new(Ctc::new(CtcGains::paper(), Planar2::paper()).unwrap()),
    ));
    list.push((
        "gains/SMC".into(),
        Box::new(Smc::new(SmcGains::paper(0.5), SmcEstimate::paper()).unwrap()),
    ));
    let fis = Arc::new(Fis::load(repo().join("fis/paper-4rule.fis")).unwrap());
    let g = FlcGains::paper();
    list.push((
        "fis/FuzzyPD".into(),
        Box::new(
            FuzzyPd::new(
                fis,
                FuzzyPdGains {
                    e_scale: g.a_ep,
                    ed_scale: g.a_ev,
                    output_scale: g.a_u,
                    sign: OutputSign::Paper,
                },
            )
            .unwrap(),
        ),
    ));
    let dt = 1e-3;
    for (name, c) in &mut list {
        c.reset();
        let n = c.dof();
        let mut command = vec![0.0; n];
        for k in 0..40 {
            let t = k as f64 * dt;
            let q_ref = rng.vec(n, -1.0, 1.0);
            let qd_ref = rng.vec(n, -0.5, 0.5);
            let qdd_ref = rng.vec(n, -0.2, 0.2);
            let q_meas: Vec<f64> = q_ref.iter().map(|q| q + rng.uniform(-0.3, 0.3)).collect();
            let qd_est: Vec<f64> = qd_ref.iter().map(|q| q + rng.uniform(-3.0, 3.0)).collect();
            let input = ControlInput {
                t,
                dt,
                q_ref: &q_ref,
                qd_ref: &qd_ref,
                qdd_ref: &qdd_ref,
                q_meas: &q_meas,
                qd_est: &qd_est,
            };
            c.update(&input, &mut command);
            let _ = write!(out, "ctrl {name} {t:e} {dt:e} {n}");
            for v in [&q_ref, &qd_ref, &qdd_ref, &q_meas, &qd_est, &command] {
                nums(out, v);
            }
            out.push('\n');
        }
    }
}

fn fis_cases(out: &mut String, rng: &mut Rng) {
    for (name, file, lo, hi) in [
        ("paper-4rule", "fis/paper-4rule.fis", -3.0, 3.0),
        ("tipper", "fis/tipper.fis", 0.0, 10.0),
    ] {
        let fis = Fis::load(repo().join(file)).unwrap();
        let mut data = fis.make_data();
        let mut y = vec![0.0; fis.num_outputs()];
        for _ in 0..25 {
            let x = rng.vec(fis.num_inputs(), lo, hi);
            fis.evaluate(&mut data, &x, &mut y);
            let _ = write!(out, "fis {name} {}", x.len());
            nums(out, &x);
            let _ = write!(out, " {}", y.len());
            nums(out, &y);
            out.push('\n');
        }
    }
}

fn dynamics(out: &mut String, rng: &mut Rng) {
    for name in ["planar2", "paper-2link", "panda"] {
        let robot = fuzzytrack::model::load(name, None).unwrap();
        let n = robot.dof();
        let mut data = robot.make_data();
        let (mut tau, mut qdd) = (vec![0.0; n], vec![0.0; n]);
        let mut mass = DMatrix::zeros(n, n);
        for _ in 0..5 {
            let q = rng.vec(n, -2.0, 2.0);
            let qd = rng.vec(n, -1.0, 1.0);
            let a = rng.vec(n, -3.0, 3.0);
            robot.inverse_dynamics(&mut data, &q, &qd, &a, &mut tau);
            let _ = write!(out, "rnea {name} {n}");
            for v in [&q, &qd, &a, &tau] {
                nums(out, v);
            }
            out.push('\n');
            let torque = rng.vec(n, -2.0, 2.0);
            robot
                .forward_dynamics(&mut data, &q, &qd, &torque, &mut qdd)
                .unwrap();
            let _ = write!(out, "aba {name} {n}");
            for v in [&q, &qd, &torque, &qdd] {
                nums(out, v);
            }
            out.push('\n');
            robot.mass_matrix(&mut data, &q, &mut mass);
            let rows: Vec<f64> = (0..n * n).map(|k| mass[(k / n, k % n)]).collect();
            let _ = write!(out, "crba {name} {n}");
            nums(out, &q);
            nums(out, &rows);
            out.push('\n');
        }
    }
}

fn repo() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn main() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut out = String::new();
    controllers(&mut out, &mut rng);
    fis_cases(&mut out, &mut rng);
    dynamics(&mut out, &mut rng);
    print!("{out}");
}
