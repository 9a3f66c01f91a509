//! Runs one controller kernel many times, for instruction counts under callgrind:
//!
//! ```text
//! valgrind --tool=callgrind target/release/examples/profile_kernels flc 100000
//! ```
//!
//! Kernels: `flc`, `pd` (the scenario's controllers, through its enum of laws, as the
//! loop calls them), `cpp_flc_std_tanh`, `cpp_flc_one_exp`, `cpp_pd` (the C++ references).
//! Subtract a run with 0 iterations and divide by the count for the cost of one update.

use std::hint::black_box;

use fuzzytrack::control::{ControlInput, Controller};
use fuzzytrack::scenario::{ControllerSpec, Scenario};
use fuzzytrack_bench::cpp;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let kernel = args.get(1).map_or("flc", String::as_str);
    let count: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let scenario = Scenario::paper();
    let (q_ref, qd_ref, qdd_ref) = ([0.3, 0.31], [0.1, 0.11], [0.01, 0.012]);
    let (q_meas, qd_est) = ([0.29, 0.315], [0.12, 0.09]);
    let input = || ControlInput {
        t: 1.0,
        dt: 1e-3,
        q_ref: black_box(&q_ref),
        qd_ref: black_box(&qd_ref),
        qdd_ref: black_box(&qdd_ref),
        q_meas: black_box(&q_meas),
        qd_est: black_box(&qd_est),
    };
    let mut u = [0.0; 2];
    let start = std::time::Instant::now();
    let spec = |name: &str| &scenario.controller(name).expect("a paper controller").spec;
    match kernel {
        "flc" | "pd" => {
            let mut c = scenario.controller(kernel).unwrap().instantiate().unwrap();
            for _ in 0..count {
                c.update(&input(), &mut u);
                black_box(u);
            }
        }
        "cpp_flc_std_tanh" | "cpp_flc_one_exp" => {
            let ControllerSpec::Flc(g) = spec("FLC") else {
                unreachable!()
            };
            let c = cpp::Flc::new(&g.a_u, &g.a_ep, &g.a_ev);
            for _ in 0..count {
                if kernel == "cpp_flc_std_tanh" {
                    c.update_std_tanh(&input(), &mut u);
                } else {
                    c.update_one_exp(&input(), &mut u);
                }
                black_box(u);
            }
        }
        "cpp_pd" => {
            let ControllerSpec::Pd(g) = spec("PD") else {
                unreachable!()
            };
            let c = cpp::Pd::new(&g.kp, &g.kd);
            for _ in 0..count {
                c.update(&input(), &mut u);
                black_box(u);
            }
        }
        "cpp_textbook" => {
            let p =
                fuzzytrack_bench::textbook::cpp_parameters(&fuzzytrack_bench::textbook::scenario())
                    .unwrap();
            let mut log = vec![0.0; cpp::LOG_WIDTH * p.samples];
            for _ in 0..count {
                black_box(cpp::textbook_flc(black_box(&p), Some(&mut log)));
            }
        }
        other => panic!("unknown kernel {other}"),
    }
    eprintln!(
        "{kernel}: {:.3} ns per call",
        start.elapsed().as_secs_f64() * 1e9 / count.max(1) as f64
    );
}
