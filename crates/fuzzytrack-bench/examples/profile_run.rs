//! Runs one controller of the paper's experiment many times, for profilers
//! (`valgrind --tool=callgrind target/release/examples/profile_run FLC twin 20 [SUBSTEPS]`).
//! The plant is `twin`, `ideal` (every rig imperfection off), `textbook` (the C++ reference's
//! set-up, `scenarios/textbook.toml`) or `trial` (trial 0 of `scenarios/robustness.toml`, as
//! `sweep` runs it: gear backlash, the eight-value fast path of the twin). The controller is
//! called as `compare` and `sweep` call it (`NamedController::instantiate`, no vtable).

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("FLC", String::as_str);
    let plant = args.get(2).map_or("twin", String::as_str);
    let reps: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(20);
    let mut scenario = match plant {
        "twin" => fuzzytrack::scenario::Scenario::paper(),
        "ideal" => fuzzytrack::scenario::Scenario::paper().idealised(),
        "textbook" => fuzzytrack_bench::textbook::scenario(),
        "trial" => {
            let nominal = fuzzytrack::scenario::Scenario::builtin("robustness").expect("built in");
            let study = fuzzytrack::study::Study::new(&nominal, None, Default::default())
                .expect("the built-in study");
            study.trial_scenario(0).expect("trial 0").1
        }
        other => panic!("unknown plant {other}: twin, ideal, textbook or trial"),
    };
    if let Some(sub) = args.get(4).and_then(|s| s.parse().ok()) {
        scenario.sim.substeps = sub;
    }
    let mut sim = scenario.simulation();
    let mut c = scenario
        .controller(name)
        .expect("controller")
        .instantiate()
        .unwrap();
    let start = std::time::Instant::now();
    for _ in 0..reps {
        sim.run(&mut c).unwrap();
    }
    eprintln!(
        "{name} on {plant}: {:.3} ms per run",
        start.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
}
