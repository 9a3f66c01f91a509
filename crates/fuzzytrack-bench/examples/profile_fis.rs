//! Evaluates one of the benchmarked rule bases many times on the inputs of `benches/fis.rs`,
//! for instruction counts that do not depend on the machine's load:
//!
//! ```sh
//! cargo build --release -p fuzzytrack-bench --example profile_fis
//! valgrind --tool=callgrind target/release/examples/profile_fis pd-7x7 100000
//! valgrind --tool=callgrind target/release/examples/profile_fis pd-7x7-prod-probor 100000
//! ```
//!
//! Rule bases: `paper-4rule` (log space), `paper-4rule-direct`, `paper-4rule-triangular`,
//! `pd-7x7` (min-max), `pd-7x7-prod-probor`. Divide the instruction count of a run with N
//! evaluations minus that of a run with none by N.

use std::hint::black_box;

use fuzzytrack_fis::{AggMethod, EvalPath, Fis, ImpMethod};

fn fis(name: &str) -> (Fis, f64) {
    let text = |f: &str| {
        std::fs::read_to_string(format!("{}/../../fis/{f}", env!("CARGO_MANIFEST_DIR"))).unwrap()
    };
    match name {
        "paper-4rule" => (Fis::from_fis_str(&text("paper-4rule.fis")).unwrap(), 1.5),
        "paper-4rule-direct" => {
            let def = Fis::from_fis_str(&text("paper-4rule.fis"))
                .unwrap()
                .definition()
                .clone();
            (Fis::with_path(def, EvalPath::Direct).unwrap(), 1.5)
        }
        "paper-4rule-triangular" => (
            Fis::from_fis_str(&text("paper-4rule-triangular.fis")).unwrap(),
            1.5,
        ),
        "pd-7x7" => (Fis::from_fis_str(&text("pd-7x7.fis")).unwrap(), 2.5),
        "pd-7x7-prod-probor" => {
            let mut def = Fis::from_fis_str(&text("pd-7x7.fis"))
                .unwrap()
                .definition()
                .clone();
            def.agg_method = AggMethod::Probor;
            def.imp_method = ImpMethod::Prod;
            (Fis::new(def).unwrap(), 2.5)
        }
        other => panic!("unknown rule base {other}"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (fis, scale) = fis(args.get(1).map_or("pd-7x7", String::as_str));
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    // The inputs of benches/fis.rs.
    let xs: Vec<[f64; 2]> = (0..64)
        .map(|k| {
            let t = k as f64 * 0.37;
            [scale * t.sin(), scale * (1.3 * t).cos() * 0.8]
        })
        .collect();
    let mut data = fis.make_data();
    let mut out = [0.0];
    let mut sum = 0.0;
    for k in 0..n {
        fis.evaluate(&mut data, black_box(&xs[k & 63]), &mut out);
        sum += out[0];
    }
    println!("{sum}");
}
