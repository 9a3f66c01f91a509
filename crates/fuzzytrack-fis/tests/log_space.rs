//! Log-space evaluation: when it applies, and that it agrees with MATLAB's direct arithmetic
//! wherever the direct firing strengths do not underflow (two independent computations).

mod common;

use fuzzytrack_fis::{AggMethod, DefuzzMethod, EvalPath, Fis, FisType, ImpMethod, OutputStatus};

#[test]
fn applies_exactly_when_scale_invariant_and_exponential() {
    let dir = common::fis_dir();
    assert!(
        Fis::load(dir.join("paper-4rule.fis"))
            .unwrap()
            .uses_log_space()
    );
    // Triangles never underflow: direct.
    assert!(
        !Fis::load(dir.join("paper-4rule-triangular.fis"))
            .unwrap()
            .uses_log_space()
    );
    let mut def = Fis::load(dir.join("paper-4rule.fis"))
        .unwrap()
        .definition()
        .clone();
    def.defuzz_method = DefuzzMethod::Wtsum; // not invariant to scaling
    assert!(!Fis::new(def.clone()).unwrap().uses_log_space());
    assert!(Fis::with_path(def, EvalPath::LogSpace).is_err());
    // Mamdani: prod implication with max or sum aggregation only.
    let mut tipper = Fis::load(dir.join("pd-7x7.fis"))
        .unwrap()
        .definition()
        .clone();
    tipper.inputs[0].terms[0].mf = fuzzytrack_fis::MembershipFunction::Gaussian {
        sigma: 1.0,
        c: -3.0,
    };
    for (imp, agg, want) in [
        (ImpMethod::Prod, AggMethod::Max, true),
        (ImpMethod::Prod, AggMethod::Sum, true),
        (ImpMethod::Prod, AggMethod::Probor, false),
        (ImpMethod::Min, AggMethod::Max, false),
    ] {
        tipper.imp_method = imp;
        tipper.agg_method = agg;
        assert_eq!(
            Fis::new(tipper.clone()).unwrap().uses_log_space(),
            want,
            "{imp} {agg}"
        );
    }
}

#[test]
fn agrees_with_direct_arithmetic_on_random_systems() {
    let mut compared = 0;
    for seed in 0..3000u64 {
        let mut def = common::random_definition(seed);
        // Continuous defuzzifiers only: mom/som/lom/bisector jump between grid points on
        // rounding-level changes of the aggregate.
        match def.kind {
            FisType::Sugeno => def.defuzz_method = DefuzzMethod::Wtaver,
            FisType::Mamdani => {
                def.defuzz_method = DefuzzMethod::Centroid;
                def.imp_method = ImpMethod::Prod;
                if def.agg_method == AggMethod::Probor {
                    def.agg_method = AggMethod::Sum;
                }
            }
        }
        let Ok(log) = Fis::with_path(def.clone(), EvalPath::LogSpace) else {
            continue;
        };
        let direct = Fis::with_path(def, EvalPath::Direct).unwrap();
        let mut rng = common::Rng::new(seed);
        let (mut dl, mut dd) = (log.make_data(), direct.make_data());
        let (mut yl, mut yd) = (vec![0.0; log.num_outputs()], vec![0.0; log.num_outputs()]);
        for _ in 0..20 {
            let x: Vec<f64> = (0..log.num_inputs())
                .map(|i| {
                    let [lo, hi] = log.input_range(i);
                    rng.range(lo, hi)
                })
                .collect();
            direct.evaluate(&mut dd, &x, &mut yd);
            log.evaluate(&mut dl, &x, &mut yl);
            let max_w = dd.firing_strengths().iter().cloned().fold(0.0, f64::max);
            if max_w < 1e-100 {
                continue; // direct arithmetic is near underflow: nothing to compare
            }
            for j in 0..yl.len() {
                if dd.status(j) != OutputStatus::Fired {
                    continue;
                }
                assert_eq!(dl.status(j), OutputStatus::Fired);
                // Scale of the output: the range, or the largest term value for Sugeno.
                let [lo, hi] = log.output_range(j);
                let scale = (hi - lo).max(yd[j].abs()).max(1.0);
                let tol = 1e-9 * scale;
                assert!(
                    (yl[j] - yd[j]).abs() <= tol,
                    "seed {seed}, x {x:?}: log {} vs direct {}",
                    yl[j],
                    yd[j]
                );
                compared += 1;
            }
        }
    }
    assert!(compared > 5000, "only {compared} comparisons");
}

/// The plain-double shortcut for rule logs holds only when every term log is small (<= 16
/// in magnitude): a tiny term log added to a large one is lost in a plain sum but decides the
/// output. Rule 1 is `x1 is S and x2 is T`, rule 2 `x1 is S`, with Sugeno constants 1 and 0.
/// `ln mu_S(-60) = -ln(1 + e^60) = -60` in doubles, and `mu_T(33.4) = 1 / (1 + e^-33.4)`,
/// whose log is about -3.1e-15, less than half an ulp of 60 (3.6e-15): summed in plain
/// doubles the two rules tie and the output is exactly 1/2. The wtaver output is
/// `mu_S mu_T / (mu_S mu_T + mu_S) = 1 / (2 + e^-33.4)`, below 1/2 by about 8e-16.
#[test]
fn a_tiny_term_log_beside_a_large_one_is_not_rounded_away() {
    use fuzzytrack_fis::{
        AndMethod, FisDefinition, InputDef, MembershipFunction as M, OutputDef, RuleDef,
    };
    let sig = M::Sigmoid { a: 1.0, c: 0.0 };
    let mut def = FisDefinition::new("tie", FisType::Sugeno)
        .input(InputDef::new("x1", [-100.0, 100.0]).term("S", sig.clone()))
        .input(InputDef::new("x2", [-100.0, 100.0]).term("T", sig))
        .output(
            OutputDef::new("z", [0.0, 1.0])
                .term("one", M::Constant { value: 1.0 })
                .term("zero", M::Constant { value: 0.0 }),
        )
        .rule(RuleDef::and(&[1, 1], &[1]))
        .rule(RuleDef::and(&[1, 0], &[2]));
    def.and_method = AndMethod::Prod;
    def.defuzz_method = DefuzzMethod::Wtaver;
    let want = 1.0 / (2.0 + (-33.4f64).exp());
    assert!(
        0.5 - want > 7e-16,
        "the case must lie beyond rounding: {want}"
    );
    for path in [EvalPath::LogSpace, EvalPath::Direct] {
        let fis = Fis::with_path(def.clone(), path).unwrap();
        let mut data = fis.make_data();
        let mut y = [0.0];
        fis.evaluate(&mut data, &[-60.0, 33.4], &mut y);
        assert!(
            (y[0] - want).abs() <= 2e-16,
            "{path:?}: {} vs {want} (off by {:e})",
            y[0],
            y[0] - want
        );
    }
}
