//! Each defuzzifier on shapes with an answer known by hand, directly on sampled sets and
//! end-to-end through Mamdani and Sugeno systems.

use approx::assert_abs_diff_eq;
use fuzzytrack_fis::{
    AggMethod, DefuzzMethod as D, Fis, FisDefinition, FisType, ImpMethod, InputDef,
    MembershipFunction as M, OutputDef, RuleDef, defuzzify,
};

/// `mf` sampled on 101 points of [lo, hi], as a Mamdani output is.
fn sample(mf: &M, lo: f64, hi: f64) -> Vec<f64> {
    let step = (hi - lo) / 100.0;
    (0..101)
        .map(|k| mf.degree(lo + step * k as f64).unwrap())
        .collect()
}

#[test]
fn symmetric_triangle() {
    // trimf [2 5 8] on [0, 10]: symmetric about 5, so centroid, bisector and mom are 5; the
    // maximum is at 5 only, so som and lom are 5 too.
    let s = sample(
        &M::Triangular {
            a: 2.0,
            b: 5.0,
            c: 8.0,
        },
        0.0,
        10.0,
    );
    for m in [D::Centroid, D::Bisector, D::Mom, D::Som, D::Lom] {
        assert_abs_diff_eq!(defuzzify(m, &s, [0.0, 10.0]).unwrap(), 5.0, epsilon = 1e-12);
    }
}

#[test]
fn right_triangle_discrete_centroid_and_bisector() {
    // trimf [0 0 10] on [0, 10]: mu_k = 1 - k/100 at y_k = k/10, k = 0..100.
    // sum mu = 101 - 5050/100 = 50.5; sum mu y = 5050/10 - 338350/1000 = 166.65;
    // centroid = 166.65 / 50.5 = 3.3 (the continuous one is 10/3: MATLAB's is discrete).
    let s = sample(
        &M::Triangular {
            a: 0.0,
            b: 0.0,
            c: 10.0,
        },
        0.0,
        10.0,
    );
    assert_abs_diff_eq!(
        defuzzify(D::Centroid, &s, [0.0, 10.0]).unwrap(),
        3.3,
        epsilon = 1e-12
    );
    // Running sum S(k) = (k + 1) - k (k + 1)/200: S(28) = 24.94 < 25.25 = half <= S(29) = 25.65,
    // so the bisector is y_29 = 2.9 (continuous: 10 (1 - 1/sqrt 2) = 2.93).
    assert_abs_diff_eq!(
        defuzzify(D::Bisector, &s, [0.0, 10.0]).unwrap(),
        2.9,
        epsilon = 1e-12
    );
    // Maximum only at y = 0.
    assert_eq!(defuzzify(D::Mom, &s, [0.0, 10.0]).unwrap(), 0.0);
}

#[test]
fn plateau_mean_smallest_largest_of_maximum() {
    // trapmf [2 4 6 8] on [0, 10]: maximal on [4, 6].
    let s = sample(
        &M::Trapezoidal {
            a: 2.0,
            b: 4.0,
            c: 6.0,
            d: 8.0,
        },
        0.0,
        10.0,
    );
    assert_abs_diff_eq!(
        defuzzify(D::Mom, &s, [0.0, 10.0]).unwrap(),
        5.0,
        epsilon = 1e-12
    );
    assert_abs_diff_eq!(
        defuzzify(D::Som, &s, [0.0, 10.0]).unwrap(),
        4.0,
        epsilon = 1e-12
    );
    assert_abs_diff_eq!(
        defuzzify(D::Lom, &s, [0.0, 10.0]).unwrap(),
        6.0,
        epsilon = 1e-12
    );
    assert_abs_diff_eq!(
        defuzzify(D::Centroid, &s, [0.0, 10.0]).unwrap(),
        5.0,
        epsilon = 1e-12
    );
}

#[test]
fn som_and_lom_are_by_magnitude_as_in_matlab() {
    // trapmf [-8 -6 -4 -2] on [-10, 0]: maximal on [-6, -4]. MATLAB's som is the maximiser of
    // smallest |y|, -4 (not the smallest y, -6); lom is -6.
    let s = sample(
        &M::Trapezoidal {
            a: -8.0,
            b: -6.0,
            c: -4.0,
            d: -2.0,
        },
        -10.0,
        0.0,
    );
    assert_abs_diff_eq!(
        defuzzify(D::Som, &s, [-10.0, 0.0]).unwrap(),
        -4.0,
        epsilon = 1e-12
    );
    assert_abs_diff_eq!(
        defuzzify(D::Lom, &s, [-10.0, 0.0]).unwrap(),
        -6.0,
        epsilon = 1e-12
    );
    assert_abs_diff_eq!(
        defuzzify(D::Mom, &s, [-10.0, 0.0]).unwrap(),
        -5.0,
        epsilon = 1e-12
    );
}

#[test]
fn empty_set_and_sugeno_methods_give_none() {
    let zeros = vec![0.0; 101];
    assert_eq!(defuzzify(D::Centroid, &zeros, [0.0, 1.0]), None);
    assert_eq!(defuzzify(D::Wtaver, &[1.0, 1.0], [0.0, 1.0]), None);
}

/// One input x in [0, 10] with a single term 'all' (degree 1 everywhere on the range), one
/// rule 'x is all -> y is T' of weight `w`.
fn one_rule(t: M, w: f64, imp: ImpMethod, defuzz: D) -> Fis {
    let mut def = FisDefinition::new("one", FisType::Mamdani)
        .input(InputDef::new("x", [0.0, 10.0]).term(
            "all",
            M::Trapezoidal {
                a: -1.0,
                b: 0.0,
                c: 10.0,
                d: 11.0,
            },
        ))
        .output(OutputDef::new("y", [0.0, 10.0]).term("T", t))
        .rule(RuleDef::and(&[1], &[1]).weight(w));
    def.imp_method = imp;
    def.defuzz_method = defuzz;
    Fis::new(def).unwrap()
}

fn eval1(fis: &Fis, x: f64) -> f64 {
    let mut d = fis.make_data();
    let mut y = [0.0];
    fis.evaluate(&mut d, &[x], &mut y);
    y[0]
}

#[test]
fn clipped_triangle_through_a_mamdani_system() {
    // Weight 0.5 and min implication clip trimf [2 5 8] at 0.5: a plateau on [3.5, 6.5].
    let tri = M::Triangular {
        a: 2.0,
        b: 5.0,
        c: 8.0,
    };
    let cases = [
        (D::Centroid, 5.0),
        (D::Bisector, 5.0),
        (D::Mom, 5.0),
        (D::Som, 3.5),
        (D::Lom, 6.5),
    ];
    for (m, want) in cases {
        let fis = one_rule(tri.clone(), 0.5, ImpMethod::Min, m);
        assert_abs_diff_eq!(eval1(&fis, 3.0), want, epsilon = 1e-12);
    }
    // Product implication scales instead: the shape (and so every defuzzified value) is that
    // of the unclipped triangle, 5.
    for m in [D::Centroid, D::Bisector, D::Mom, D::Som, D::Lom] {
        let fis = one_rule(tri.clone(), 0.5, ImpMethod::Prod, m);
        assert_abs_diff_eq!(eval1(&fis, 3.0), 5.0, epsilon = 1e-12);
    }
}

#[test]
fn a_negated_consequent_is_the_complement_of_its_term() {
    // 'x is all -> y is not T' with T = trimf [0 10 10] (mu = y / 10): the output set is
    // 1 - y / 10, the right triangle of `right_triangle_discrete_centroid_and_bisector`, whose
    // discrete centroid on 101 points is 166.65 / 50.5 = 3.3.
    let mut def = FisDefinition::new("not", FisType::Mamdani)
        .input(InputDef::new("x", [0.0, 10.0]).term(
            "all",
            M::Trapezoidal {
                a: -1.0,
                b: 0.0,
                c: 10.0,
                d: 11.0,
            },
        ))
        .output(OutputDef::new("y", [0.0, 10.0]).term(
            "T",
            M::Triangular {
                a: 0.0,
                b: 10.0,
                c: 10.0,
            },
        ))
        .rule(RuleDef::and(&[1], &[-1]));
    def.imp_method = ImpMethod::Min;
    def.defuzz_method = D::Centroid;
    let fis = Fis::new(def).unwrap();
    assert_abs_diff_eq!(eval1(&fis, 3.0), 3.3, epsilon = 1e-12);
}

#[test]
fn probor_aggregation_by_hand() {
    // Two rules of weight 0.5 on 'x is all', product implication, probor aggregation:
    // 'y is LEFT' (trapmf [-1 -1 4 5]: 1 up to y = 4) and 'y is ALL' (1 everywhere). On
    // y <= 4 the aggregate is 0.5 + 0.5 - 0.5 * 0.5 = 0.75, on 4 < y < 5 it is
    // 0.5 + 0.25 mu < 0.75, beyond 5 it is 0.5. The maximum is the plateau y_k = k / 10,
    // k = 0..40, whose mean (mom) is 2.
    let all = M::Trapezoidal {
        a: -1.0,
        b: 0.0,
        c: 10.0,
        d: 11.0,
    };
    let left = M::Trapezoidal {
        a: -1.0,
        b: -1.0,
        c: 4.0,
        d: 5.0,
    };
    let mut def = FisDefinition::new("probor", FisType::Mamdani)
        .input(InputDef::new("x", [0.0, 10.0]).term("all", all.clone()))
        .output(
            OutputDef::new("y", [0.0, 10.0])
                .term("LEFT", left)
                .term("ALL", all),
        )
        .rule(RuleDef::and(&[1], &[1]).weight(0.5))
        .rule(RuleDef::and(&[1], &[2]).weight(0.5));
    def.imp_method = ImpMethod::Prod;
    def.agg_method = AggMethod::Probor;
    def.defuzz_method = D::Mom;
    let fis = Fis::new(def).unwrap();
    assert_abs_diff_eq!(eval1(&fis, 3.0), 2.0, epsilon = 1e-12);
}

#[test]
fn sugeno_weighted_average_and_sum() {
    // x in [0, 1]; A = linzmf [0 1] = 1 - x, B = linsmf [0 1] = x.
    // Rules: A -> 10 (weight 1), B -> 20 (weight 0.5). At x = 0.25: w = (0.75, 0.125).
    // wtaver = (7.5 + 2.5) / 0.875 = 80/7; wtsum = 7.5 + 2.5 = 10.
    let def = |defuzz: D| {
        let mut d = FisDefinition::new("s", FisType::Sugeno)
            .input(
                InputDef::new("x", [0.0, 1.0])
                    .term("A", M::LinearZ { a: 0.0, b: 1.0 })
                    .term("B", M::LinearS { a: 0.0, b: 1.0 }),
            )
            .output(
                OutputDef::new("z", [0.0, 30.0])
                    .term("ten", M::Constant { value: 10.0 })
                    .term("twenty", M::Constant { value: 20.0 }),
            )
            .rule(RuleDef::and(&[1], &[1]))
            .rule(RuleDef::and(&[2], &[2]).weight(0.5));
        d.defuzz_method = defuzz;
        Fis::new(d).unwrap()
    };
    assert_abs_diff_eq!(eval1(&def(D::Wtaver), 0.25), 80.0 / 7.0, epsilon = 1e-13);
    assert_abs_diff_eq!(eval1(&def(D::Wtsum), 0.25), 10.0, epsilon = 1e-13);
}

#[test]
fn first_order_sugeno() {
    // Two rules with linear outputs z1 = 2x + 1 (x is A = 1 - x) and z2 = -x + 4 (x is B = x):
    // at x = 0.5 both weigh 0.5, z = (2 + 3.5)/2 = 2.75.
    let fis = Fis::new(
        FisDefinition::new("ts1", FisType::Sugeno)
            .input(
                InputDef::new("x", [0.0, 1.0])
                    .term("A", M::LinearZ { a: 0.0, b: 1.0 })
                    .term("B", M::LinearS { a: 0.0, b: 1.0 }),
            )
            .output(
                OutputDef::new("z", [0.0, 5.0])
                    .term(
                        "up",
                        M::Linear {
                            coefficients: vec![2.0],
                            constant: 1.0,
                        },
                    )
                    .term(
                        "down",
                        M::Linear {
                            coefficients: vec![-1.0],
                            constant: 4.0,
                        },
                    ),
            )
            .rule(RuleDef::and(&[1], &[1]))
            .rule(RuleDef::and(&[2], &[2])),
    )
    .unwrap();
    assert_abs_diff_eq!(eval1(&fis, 0.5), 2.75, epsilon = 1e-14);
}

#[test]
fn two_rules_on_one_term_under_every_implication_and_aggregation() {
    // Two rules of weight 0.5 on 'x is all' (degree 1), both 'y is T' with T = trimf [0 0 10]:
    // mu_k = 1 - k/100 at y_k = k/10, k = 0..100. Each rule's implied set is imp(0.5, mu_k);
    // the aggregate combines the two. With S(f) = sum f_k and the centroid S(f y) / S(f):
    // - prod, max or sum: 0.5 mu or mu, a multiple of the triangle: its centroid 3.3
    //   (S(mu) = 50.5, S(mu y) = 166.65).
    // - min, max or sum: min(0.5, mu) or twice it; min(0.5, mu_k) is 0.5 for k <= 50 and
    //   1 - k/100 beyond (min does not distribute over the sum: not min(1, mu)):
    //     S(f)   = 0.5 * 51 + (50 - 3775/100)                        = 37.75
    //     S(f y) = 0.5 * 1275/10 + (3775/10 - (338350 - 42925)/1000) = 145.825
    // - min, probor: 2 m - m^2 with m = min(0.5, mu_k): 0.75 for k <= 50, 1 - u^2 beyond
    //   (u = k/100; sum_{51..100} k^2 = 295425, k^3 = 5050^2 - 1275^2 = 23876875):
    //     S(g)   = 0.75 * 51 + 50 - 29.5425            = 58.7075
    //     S(g y) = 0.75 * 127.5 + 377.5 - 238.76875    = 234.35625
    // - prod, probor: 0.5 mu + 0.5 mu - 0.25 mu^2 = mu - mu^2 / 4, not (0.5 + 0.5) mu
    //   (with j = 100 - k: S(mu^2) = 338350/1e4, S(mu^2 y) = (100 * 338350 - 5050^2)/1e5):
    //     S(g)   = 50.5 - 33.835 / 4   = 42.04125
    //     S(g y) = 166.65 - 83.325 / 4 = 145.81875
    let all = M::Trapezoidal {
        a: -1.0,
        b: 0.0,
        c: 10.0,
        d: 11.0,
    };
    let t = M::Triangular {
        a: 0.0,
        b: 0.0,
        c: 10.0,
    };
    let clipped = 145.825 / 37.75;
    for (imp, agg, want) in [
        (ImpMethod::Prod, AggMethod::Max, 3.3),
        (ImpMethod::Prod, AggMethod::Sum, 3.3),
        (ImpMethod::Min, AggMethod::Max, clipped),
        (ImpMethod::Min, AggMethod::Sum, clipped),
        (ImpMethod::Min, AggMethod::Probor, 234.35625 / 58.7075),
        (ImpMethod::Prod, AggMethod::Probor, 145.81875 / 42.04125),
    ] {
        let mut def = FisDefinition::new("two-on-one", FisType::Mamdani)
            .input(InputDef::new("x", [0.0, 10.0]).term("all", all.clone()))
            .output(OutputDef::new("y", [0.0, 10.0]).term("T", t.clone()))
            .rule(RuleDef::and(&[1], &[1]).weight(0.5))
            .rule(RuleDef::and(&[1], &[1]).weight(0.5));
        def.imp_method = imp;
        def.agg_method = agg;
        let fis = Fis::new(def).unwrap();
        assert_abs_diff_eq!(eval1(&fis, 3.0), want, epsilon = 1e-12);
    }
}

#[test]
fn two_samples_are_enough_and_one_is_not() {
    // [1, 1] at y = 0 and 10: centroid 5, bisector 0 (the running sum reaches half the
    // total, 1, at the first point), mom 5. One sample has no spacing: None.
    assert_eq!(defuzzify(D::Centroid, &[1.0, 1.0], [0.0, 10.0]), Some(5.0));
    assert_eq!(defuzzify(D::Bisector, &[1.0, 1.0], [0.0, 10.0]), Some(0.0));
    assert_eq!(defuzzify(D::Mom, &[1.0, 3.0], [0.0, 10.0]), Some(10.0));
    assert_eq!(defuzzify(D::Centroid, &[1.0], [0.0, 10.0]), None);
    assert_eq!(defuzzify(D::Centroid, &[], [0.0, 10.0]), None);
}

#[test]
fn a_centroid_that_overflows_gives_the_default_and_says_so() {
    // Output range [0, 1.7e308], one rule firing 'y is ALL' (1 on the whole range) at full
    // strength: the centroid's sum of y_k over the 101 points is 50.5 * 1.7e308, beyond the
    // largest double, so the output is the range's middle, 8.5e307, with status NonFinite.
    use fuzzytrack_fis::OutputStatus;
    let top = 1.7e308;
    let all = M::Trapezoidal {
        a: -1.0,
        b: 0.0,
        c: top,
        d: top,
    };
    let def = FisDefinition::new("huge", FisType::Mamdani)
        .input(InputDef::new("x", [0.0, 10.0]).term(
            "any",
            M::Trapezoidal {
                a: -1.0,
                b: 0.0,
                c: 10.0,
                d: 11.0,
            },
        ))
        .output(OutputDef::new("y", [0.0, top]).term("ALL", all))
        .rule(RuleDef::and(&[1], &[1]));
    let fis = Fis::new(def).unwrap();
    let mut data = fis.make_data();
    let mut y = [0.0];
    fis.evaluate(&mut data, &[3.0], &mut y);
    assert_eq!((y[0], data.status(0)), (top / 2.0, OutputStatus::NonFinite));
}

#[test]
fn som_and_lom_break_a_tie_of_magnitudes_towards_the_first_point() {
    // MATLAB's defuzz.m: tmp = x(mf == max(mf)); [~, which] = min(abs(tmp)) (som) or
    // max(abs(tmp)) (lom); out = tmp(which). min and max return the first index of a tie,
    // so of two maxima at -y and +y the first, -y, wins. Samples at y = -2, -1, 0, 1, 2.
    assert_eq!(
        defuzzify(D::Som, &[0.0, 1.0, 0.0, 1.0, 0.0], [-2.0, 2.0]),
        Some(-1.0)
    );
    assert_eq!(
        defuzzify(D::Lom, &[1.0, 0.0, 0.0, 0.0, 1.0], [-2.0, 2.0]),
        Some(-2.0)
    );
}
