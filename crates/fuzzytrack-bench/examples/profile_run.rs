//! Runs one controller of the paper's experiment many times, for profilers
//! (`valgrind --tool=callgrind target/release/examples/profile_run FLC twin 20 [SUBSTEPS]`).
//! The plant is `twin`, `ideal` (every rig imperfection off), `textbook` (the C++ reference's
//! set-up, `scenarios/textbook.toml`) or `trial` (trial 0 of `scenarios/robustness.toml`, as
//! `sweep` runs it: gear backlash, the eight-value fast path of the twin). The controller is
//! called as `compare` and `sweep` call it (`NamedController::instantiate`, no vtable). A fifth
//! argument picks the log: `full` (the default, the simulation's whole log), `cpp` (the C++
//! reference loop's 9 values per sample, `fuzzytrack_bench::textbook::CppLog`) or `none`.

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
    let sink = args.get(5).map_or("full", String::as_str);
    let mut cpp_log = fuzzytrack_bench::textbook::CppLog::with_capacity(scenario.sim.samples());
    for _ in 0..reps {
        match sink {
            "full" => sim.run(&mut c).unwrap(),
            "cpp" => sim.run_into(&mut c, &mut cpp_log, None).unwrap(),
            "none" => sim
                .run_into(&mut c, &mut fuzzytrack::sim::NoLog, None)
                .unwrap(),
            other => panic!("unknown log {other}: full, cpp or none"),
        };
    }
    eprintln!(
        "{name} on {plant}: {:.3} ms per run",
        start.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
}
