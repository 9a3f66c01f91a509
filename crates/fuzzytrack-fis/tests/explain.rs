//! `Fis::explain`: the firing strength of every rule for a given input, for diagnostics and a
//! CLI `--explain`; and the describe text for `fuzzytrack fis show`.

mod common;

use approx::assert_abs_diff_eq;
use fuzzytrack_fis::{
    Fis, FisDefinition, FisType, InputDef, MembershipFunction as M, OutputDef, OutputStatus,
    RuleDef,
};

fn paper() -> Fis {
    Fis::load(common::fis_dir().join("paper-4rule.fis")).unwrap()
}

#[test]
fn strengths_are_the_products_of_the_memberships() {
    let fis = paper();
    let (e, ed) = (0.3, -0.7);
    let ex = fis.explain(&[e, ed]);
    // P(x) = exp(-(x - 1)^2), N(x) = exp(-(x + 1)^2).
    let p = |x: f64| (-(x - 1.0) * (x - 1.0)).exp();
    let n = |x: f64| (-(x + 1.0) * (x + 1.0)).exp();
    assert_abs_diff_eq!(ex.memberships[0][0].1, n(e), epsilon = 1e-15);
    assert_abs_diff_eq!(ex.memberships[0][1].1, p(e), epsilon = 1e-15);
    assert_eq!(ex.memberships[1][1].0, "P");
    let want = [p(e) * p(ed), p(e) * n(ed), n(e) * p(ed), n(e) * n(ed)];
    let max = want.iter().cloned().fold(0.0, f64::max);
    for (r, w) in ex.rules.iter().zip(want) {
        assert_abs_diff_eq!(r.strength, w, epsilon = 1e-15);
        assert_abs_diff_eq!(r.ln_strength, w.ln(), epsilon = 1e-13);
        assert_abs_diff_eq!(r.relative, w / max, epsilon = 1e-14);
    }
    assert_eq!(
        ex.rules[0].text,
        "If (e is P) and (ed is P) then (u is N) (1)"
    );
    assert_eq!(ex.outputs.len(), 1);
    assert_eq!(ex.status[0], OutputStatus::Fired);
    assert_abs_diff_eq!(
        ex.outputs[0],
        -((2.0 * e).tanh() + (2.0 * ed).tanh()),
        epsilon = 1e-14
    );
    assert!(ex.log_space);
}

#[test]
fn log_strengths_stay_exact_where_strengths_underflow() {
    // At e = 9, ed = -9 (clamped range +-10): ln w of rule 3 (e N & ed P) is
    // -(9 + 1)^2 - (-9 - 1)^2 = -200 and of rule 2 (e P & ed N) -(8^2) - (8^2) = -128.
    let ex = paper().explain(&[9.0, -9.0]);
    assert_abs_diff_eq!(ex.rules[1].ln_strength, -128.0, epsilon = 1e-9);
    assert_abs_diff_eq!(ex.rules[2].ln_strength, -200.0, epsilon = 1e-9);
    assert_eq!(ex.rules[1].relative, 1.0);
    assert_abs_diff_eq!(ex.rules[2].relative, (-72.0f64).exp(), epsilon = 1e-40);
    // Out of range: clamped, and the explanation shows both values.
    let ex = paper().explain(&[1e3, 0.0]);
    assert_eq!(ex.inputs[0], 1e3);
    assert_eq!(ex.inputs_used[0], 10.0);
    let text = ex.to_string();
    assert!(text.contains("e = 1000 (clamped to 10)"), "{text}");
    assert!(
        text.contains("If (e is N) and (ed is N) then (u is P) (1)"),
        "{text}"
    );
}

#[test]
fn describe_lists_variables_terms_and_rules() {
    let text = paper().to_string();
    for needle in [
        "FIS 'paper-4rule' (sugeno): 2 inputs, 1 output, 4 rules",
        "Methods: and=prod or=probor defuzzification=wtaver; inputs out of range: clamp",
        "  1. e in [-10 10]",
        "       2. P: gaussmf [0.7071067811865476 1]",
        "  1. u in [-2 2], 0 when no rule fires",
        "    4. If (e is N) and (ed is N) then (u is P) (1)",
        "log-space",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
    let pd = Fis::load(common::fis_dir().join("pd-7x7.fis"))
        .unwrap()
        .to_string();
    assert!(
        pd.contains("implication=min aggregation=max defuzzification=centroid on 101 points"),
        "{pd}"
    );
    assert!(pd.contains("direct (MATLAB's)"), "{pd}");
}

#[test]
fn direct_arithmetic_strengths_are_relative_to_the_strongest_rule() {
    // Triangles and trapezoids: no log space. Both rules see 'x is all' (degree 1 on the
    // range), so their strengths are their weights, 0.5 and 0.25, relative 1 and 0.5.
    let all = M::Trapezoidal {
        a: -1.0,
        b: 0.0,
        c: 10.0,
        d: 11.0,
    };
    let tri = M::Triangular {
        a: 0.0,
        b: 5.0,
        c: 10.0,
    };
    let def = FisDefinition::new("two", FisType::Mamdani)
        .input(InputDef::new("x", [0.0, 10.0]).term("all", all))
        .output(OutputDef::new("y", [0.0, 10.0]).term("T", tri))
        .rule(RuleDef::and(&[1], &[1]).weight(0.5))
        .rule(RuleDef::and(&[1], &[1]).weight(0.25));
    let fis = Fis::new(def).unwrap();
    assert!(!fis.uses_log_space());
    assert_eq!(fis.input_range(0), [0.0, 10.0]);
    let ex = fis.explain(&[3.0]);
    assert_eq!(ex.rules.len(), 2);
    assert_eq!(ex.rules[0].strength, 0.5);
    assert_eq!(ex.rules[1].strength, 0.25);
    assert_eq!(ex.rules[0].relative, 1.0);
    assert_eq!(ex.rules[1].relative, 0.5);
    assert_abs_diff_eq!(ex.rules[1].ln_strength, 0.25f64.ln(), epsilon = 1e-15);
}

#[test]
fn the_accessors_read_the_file() {
    // paper-4rule.fis: Name='paper-4rule', inputs 'e' and 'ed' on [-10 10], output 'u' on
    // [-2 2], NumRules=4.
    let fis = paper();
    assert_eq!(fis.name(), "paper-4rule");
    assert_eq!(
        (fis.num_inputs(), fis.num_outputs(), fis.num_rules()),
        (2, 1, 4)
    );
    assert_eq!((fis.input_name(0), fis.input_name(1)), ("e", "ed"));
    assert_eq!(fis.output_name(0), "u");
    assert_eq!(fis.input_range(1), [-10.0, 10.0]);
    assert_eq!(fis.output_range(0), [-2.0, 2.0]);
    assert_eq!(
        (fis.input_index("ed"), fis.input_index("u")),
        (Some(1), None)
    );
    assert_eq!(
        (fis.output_index("u"), fis.output_index("e")),
        (Some(0), None)
    );
}

#[test]
fn out_of_range_means_strictly_outside_and_no_firing_is_relative_zero() {
    // paper-4rule.fis: both inputs on [-10 10], clamped. The ends are inside.
    let fis = paper();
    let mut d = fis.make_data();
    let mut out = [0.0];
    for (x, outside) in [(-10.0, false), (10.0, false), (-10.5, true), (10.5, true)] {
        fis.evaluate(&mut d, &[x, 0.0], &mut out);
        assert_eq!(d.input_out_of_range(0), outside, "e = {x}");
        assert!(!d.input_out_of_range(1));
    }
    // Direct arithmetic with no rule firing: x = 5 is outside the support of the only term
    // (trimf [0 1 2]), so the strength is 0 and so is its relative strength (not 0/0).
    let def = FisDefinition::new("none", FisType::Mamdani)
        .input(InputDef::new("x", [0.0, 10.0]).term(
            "low",
            M::Triangular {
                a: 0.0,
                b: 1.0,
                c: 2.0,
            },
        ))
        .output(OutputDef::new("y", [0.0, 10.0]).term(
            "T",
            M::Triangular {
                a: 0.0,
                b: 5.0,
                c: 10.0,
            },
        ))
        .rule(RuleDef::and(&[1], &[1]));
    let ex = Fis::new(def).unwrap().explain(&[5.0]);
    assert_eq!(ex.rules[0].rule, 1, "rules are numbered from 1");
    assert_eq!(ex.rules[0].strength, 0.0);
    assert_eq!(ex.rules[0].relative, 0.0);
    assert_eq!(ex.status[0], OutputStatus::NoRuleFired);
}
