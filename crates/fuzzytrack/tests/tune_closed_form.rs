//! Tuning a PD where the optimal gains are known in closed form, and the search's guarantees
//! (constraints honoured or reported, identical results for any thread count and after a
//! resume).
//!
//! The plant is a double integrator: one revolute joint of unit inertia about its axis, no
//! gravity or friction, a unit torque drive with no limit, exact sensors, regulating an
//! initial error `e0` to a constant reference. With `u = kp e + kd ed` the error obeys
//! `e'' + kd e' + kp e = 0` (`wn = sqrt(kp)`, `zeta = kd / (2 wn)`).
//!
//! 1. ISE with `kp` fixed: for `e(0) = e0`, `e'(0) = 0`, the Lyapunov equation
//!    `A'P + PA = -diag(1, 0)` gives `ISE = e0² (1 + 4 zeta²) / (4 zeta wn)`, minimal at
//!    `zeta = 1/2`: `kd* = sqrt(kp)`.
//! 2. LQR: `J = ∫ e² + rho u² dt` over every control law is minimised by the Riccati gains of
//!    the double integrator with `Q = diag(1, 0)`, `R = rho`: `kp* = 1/sqrt(rho)`,
//!    `kd* = sqrt(2 kp*)`. That law is a PD law, so it is also the best PD from any initial
//!    state.
//!
//! The simulation is sampled (1 ms, zero-order hold: a delay of T/2) and the measures are
//! Riemann sums, so its optimum lies off the continuous one by O(wn T), a few tenths of a
//! percent; with the swarm's own precision at these budgets the tuned gains land 0.6-0.9 %
//! from the closed forms (measured 2026-12-14). Tolerance: 1.5 % on each gain.

use std::collections::BTreeMap;

use fuzzytrack::scenario::Scenario;
use fuzzytrack::tune::search::{self, Record, SearchSettings};
use fuzzytrack::tune::setup::{self, TuneOptions};
use fuzzytrack::tune::{OptimizerSettings, Problem, Statistic, Status};

fn scenario(kp: f64, kd: f64) -> Scenario {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    // Tests run in parallel: write under a name of this thread and rename into place, so
    // that no test reads the file half-written.
    let robot = dir.join("tune-unit-inertia.toml");
    let tmp = dir.join(format!(
        "tune-unit-inertia-{:?}.tmp",
        std::thread::current().id()
    ));
    std::fs::write(
        &tmp,
        r#"name = "unit-inertia"
convention = "standard"
gravity = [0.0, 0.0, 0.0]
[[link]]
name = "link1"
mass = 1.0
com = [0.0, 0.0, 0.0]
inertia = { ixx = 1.0, iyy = 1.0, izz = 1.0, ixy = 0.0, ixz = 0.0, iyz = 0.0 }
"#,
    )
    .unwrap();
    std::fs::rename(&tmp, &robot).unwrap();
    let text = format!(
        r#"[scenario]
name = "double-integrator"
[sim]
duration = 6.0
period = 0.001
substeps = 1
integrator = "rk4"
computation_delay = false
seed = 1
runaway_position = 100.0
runaway_velocity = 1000.0
[robot]
model = "dh"
file = "{}"
gravity = [0.0, 0.0, 0.0]
[rig.all.dac]
limit = "none"
bits = 0
range = 1.0
[rig.all.drive]
kind = "torque"
gain = 1.0
limit = "none"
[rig.all.friction]
model = "smooth"
viscous = 0.0
coulomb = 0.0
static = 0.0
stribeck_velocity = 0.1
zero_velocity = 0.01
[rig.all.sensor]
kind = "exact"
[rig.all.velocity]
kind = "exact"
[trajectory.all]
kind = "constant"
position_deg = 0.0
[initial]
q_deg = 10.0
qd_deg_s = 0.0
[metrics]
window_start = 0.0
settling_fraction = 0.05
settling_floor_deg = 0.1
[[controller]]
kind = "pd"
kp = {kp:?}
kd = {kd:?}
"#,
        robot.display()
    );
    Scenario::from_toml(&text, "double-integrator.toml").unwrap()
}

fn options(objective: &str, constraints: Vec<String>, bounds: &[&str]) -> TuneOptions {
    TuneOptions {
        controllers: Vec::new(),
        objective: Some(objective.into()),
        constraints: Some(constraints),
        bounds: bounds.iter().map(|s| (*s).to_owned()).collect(),
        statistic: Statistic::Mean,
        ideal: false,
        span_decades: None,
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn tune(p: &Problem, budget: usize, threads: usize) -> Vec<Record> {
    let settings = SearchSettings {
        budget,
        optimizer: OptimizerSettings::default(),
        seed: 1,
    };
    search::search(p, &settings, &pool(threads), &BTreeMap::new(), &mut |_| {
        Ok(())
    })
    .unwrap()
}

fn problem(s: &Scenario, o: &TuneOptions) -> Problem {
    setup::problems(s, None, o, None).unwrap().remove(0)
}

#[test]
fn ise_optimal_damping_is_one_half() {
    let kp = 9.0;
    let s = scenario(kp, 1.0);
    let p = problem(
        &s,
        &options("ise[1]", vec![], &["PD.kp=fixed", "PD.kd=0.3:30"]),
    );
    assert_eq!(p.params.len(), 1, "kp is fixed, kd tuned");
    let records = tune(&p, 200, 2);
    assert_eq!(records.len(), 200, "the budget is exact");
    let best = search::best(&records).unwrap();
    let kd_star = kp.sqrt();
    let kd = best.values[0];
    assert!(
        (kd / kd_star - 1.0).abs() < 0.015,
        "kd = {kd}, expected {kd_star} (zeta = 1/2)"
    );
}

#[test]
fn lqr_gains_of_the_double_integrator() {
    let rho: f64 = 0.01;
    let s = scenario(1.0, 1.0);
    // J = ISE + rho ∫u² dt = ISE + rho N T rms(u)², the window holding N samples.
    let n = s.sim.samples() as f64;
    let w = rho * n * s.sim.period;
    let p = problem(
        &s,
        &options(
            &format!("ise[1] + {w}*u_rms[1]^2"),
            vec![],
            &["PD.kp=0.5:200", "PD.kd=0.1:50"],
        ),
    );
    let records = tune(&p, 400, 2);
    let best = search::best(&records).unwrap();
    let kp_star = 1.0 / rho.sqrt();
    let kd_star = (2.0 * kp_star).sqrt();
    let (kp, kd) = (best.values[0], best.values[1]);
    assert!(
        (kp / kp_star - 1.0).abs() < 0.015 && (kd / kd_star - 1.0).abs() < 0.015,
        "kp = {kp}, kd = {kd}; expected {kp_star}, {kd_star}"
    );
}

#[test]
fn constraints_are_honoured_and_impossible_ones_reported() {
    let s = scenario(10.0, 4.0);
    // Unconstrained, the RMS error wants large gains, and large commands.
    let limit = 20.0;
    let p = problem(
        &s,
        &options(
            "rms[1]",
            vec![format!("u_peak_requested[1] <= {limit}")],
            &["PD.kp=1:1000", "PD.kd=0.1:100"],
        ),
    );
    let records = tune(&p, 200, 2);
    for r in &records {
        let peak = r.eval.constraints[0];
        assert_eq!(
            r.eval.status == Status::Feasible,
            peak <= limit,
            "feasibility follows the constraint: {r:?}"
        );
    }
    let best = search::best(&records).unwrap();
    assert_eq!(best.eval.status, Status::Feasible);
    assert!(best.eval.constraints[0] <= limit);
    // The constraint binds: without it the best gains ask for more than the limit, with it
    // the best sits on the limit.
    let free = problem(
        &s,
        &options("rms[1]", vec![], &["PD.kp=1:1000", "PD.kd=0.1:100"]),
    );
    let free_best = search::best(&tune(&free, 200, 2)).unwrap().clone();
    let unconstrained_peak = p.combine(&[p.run_case(&free_best.values, 0)]).constraints[0];
    assert!(unconstrained_peak > 1.5 * limit, "{unconstrained_peak}");
    // Within 10 % of the limit: a swarm approaches an optimum on a constraint slowly.
    assert!(
        best.eval.constraints[0] > 0.9 * limit,
        "peak {} with kp = {}, kd = {}",
        best.eval.constraints[0],
        best.values[0],
        best.values[1]
    );

    // A peak below what any gain in the box can give: nothing feasible, and the best record
    // says by how much.
    let p = problem(
        &s,
        &options(
            "rms[1]",
            vec!["u_peak_requested[1] <= 0.01".into()],
            &["PD.kp=1:1000", "PD.kd=0.1:100"],
        ),
    );
    let records = tune(&p, 40, 1);
    assert!(records.iter().all(|r| r.eval.status == Status::Infeasible));
    let best = search::best(&records).unwrap();
    assert!(best.eval.violation > 0.0 && best.eval.constraints[0] > 0.01);
}

#[test]
fn a_diverged_candidate_is_infeasible_not_a_crash() {
    // Negative damping in the box: the error grows until the runaway limit ends the run.
    let s = scenario(10.0, 4.0);
    let p = problem(
        &s,
        &options("rms[1]", vec![], &["PD.kp=fixed", "PD.kd=-30:-10:linear"]),
    );
    let records = tune(&p, 20, 2);
    assert!(records.iter().all(|r| r.eval.status == Status::Diverged));
    // Less negative damping lasts longer, and costs less.
    let mut by_kd: Vec<&Record> = records.iter().collect();
    by_kd.sort_by(|a, b| a.values[0].total_cmp(&b.values[0]));
    assert!(by_kd.first().unwrap().eval.cost > by_kd.last().unwrap().eval.cost);
}

#[test]
fn identical_for_any_thread_count_and_after_a_resume() {
    let s = scenario(10.0, 4.0);
    let p = problem(
        &s,
        &options(
            "itae[1] + 0.001*tv[1]",
            vec![],
            &["PD.kp=1:1000", "PD.kd=0.1:100"],
        ),
    );
    let one = tune(&p, 60, 1);
    let two = tune(&p, 60, 2);
    assert_eq!(one, two);

    // Interrupted after 27 evaluations (a generation cut in the middle), then resumed: the
    // replay reuses those 27 and evaluates only the rest.
    let known: BTreeMap<usize, Record> = one[..27].iter().map(|r| (r.index, r.clone())).collect();
    let settings = SearchSettings {
        budget: 60,
        optimizer: OptimizerSettings::default(),
        seed: 1,
    };
    let mut fresh = 0;
    let resumed = search::search(&p, &settings, &pool(2), &known, &mut |new| {
        fresh += new.len();
        Ok(())
    })
    .unwrap();
    assert_eq!(resumed, one);
    assert_eq!(fresh, 33);

    // A journal from another search is refused.
    let mut wrong = known.clone();
    wrong.get_mut(&3).unwrap().unit[0] += 1e-9;
    let err = search::search(&p, &settings, &pool(1), &wrong, &mut |_| Ok(())).unwrap_err();
    assert!(err.to_string().contains("another search"), "{err}");
}
