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

/// A Sugeno system with wtaver and product AND, Gaussian terms `A` on `x1` and `B` on `x2`
/// (sigma 1, centre 0), outputs `one` (1) and `zero` (0), and the given rules.
fn two_gaussians(rules: &[fuzzytrack_fis::RuleDef]) -> Fis {
    use fuzzytrack_fis::{AndMethod, FisDefinition, InputDef, MembershipFunction as M, OutputDef};
    let g = M::Gaussian { sigma: 1.0, c: 0.0 };
    let mut def = FisDefinition::new("two", FisType::Sugeno)
        .input(InputDef::new("x1", [-100.0, 100.0]).term("A", g.clone()))
        .input(InputDef::new("x2", [-100.0, 100.0]).term("B", g))
        .output(
            OutputDef::new("z", [0.0, 1.0])
                .term(
                    "one",
                    fuzzytrack_fis::MembershipFunction::Constant { value: 1.0 },
                )
                .term(
                    "zero",
                    fuzzytrack_fis::MembershipFunction::Constant { value: 0.0 },
                ),
        );
    for r in rules {
        def = def.rule(r.clone());
    }
    def.and_method = AndMethod::Prod;
    def.defuzz_method = DefuzzMethod::Wtaver;
    Fis::new(def).unwrap()
}

#[test]
fn a_not_of_a_degree_next_to_one_keeps_the_other_terms_exact() {
    use fuzzytrack_fis::RuleDef;
    // Rule 1: NOT A and B -> one; rule 2: NOT A -> zero. The common factor 1 - mu_A cancels
    // in the weighted average: z = mu_B / (mu_B + 1), whatever mu_A. At x1 = 1e-150,
    // mu_A = exp(-5e-301): 1 - mu_A = 5e-301 underflows nothing in log space, but its log,
    // about -691.5, carries an ulp of 1.1e-13; the rule logs must be added exactly (they
    // are beyond the magnitude 64 where plain sums are accurate to 1e-14), else rounding
    // the sum -691.5 + ln mu_B shows in z at the 1e-14 level.
    let fis = two_gaussians(&[RuleDef::and(&[-1, 1], &[1]), RuleDef::and(&[-1, 0], &[2])]);
    assert!(fis.uses_log_space());
    let mut data = fis.make_data();
    let mut z = [0.0];
    for x2 in [0.3, 0.7, 1.3, 2.9] {
        let mu_b = (-x2 * x2 / 2.0f64).exp();
        let want = mu_b / (mu_b + 1.0);
        fis.evaluate(&mut data, &[1e-150, x2], &mut z);
        assert!(
            (z[0] - want).abs() <= 4e-16,
            "x2 = {x2}: {} vs {want} (off by {:e})",
            z[0],
            z[0] - want
        );
    }
}

#[test]
fn a_rule_of_weight_zero_has_strength_zero_and_log_minus_infinity() {
    use fuzzytrack_fis::RuleDef;
    // At x1 = 10 the term log is -50 (beyond the plain range, so double-double sums): rule 2
    // has weight 0, so strength 0 and log -inf; rule 1 decides alone: z = 1.
    let fis = two_gaussians(&[
        RuleDef::and(&[1, 0], &[1]),
        RuleDef::and(&[1, 0], &[2]).weight(0.0),
    ]);
    for x1 in [10.0, 1.0] {
        let ex = fis.explain(&[x1, 0.0]);
        assert_eq!(ex.rules[1].strength, 0.0, "x1 = {x1}");
        assert_eq!(ex.rules[1].ln_strength, f64::NEG_INFINITY, "x1 = {x1}");
        assert_eq!(ex.rules[1].relative, 0.0, "x1 = {x1}");
        assert_eq!(ex.rules[0].ln_strength, -x1 * x1 / 2.0, "x1 = {x1}");
        assert_eq!(ex.outputs[0], 1.0);
    }
}
