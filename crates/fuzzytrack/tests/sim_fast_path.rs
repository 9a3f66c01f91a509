//! The simulation's fixed-size fast path for the closed-form two-link arm (`TwoLink`, taken by
//! the twin when the rig has no current states and no stick-slip friction, with or without
//! gear backlash) gives the same bits as the general path. The general path is forced by hiding the arm behind a model
//! that does not say it is the closed form (`Hidden`, which delegates every other method).

use fuzzytrack::control::Controller;
use fuzzytrack::model::{Dynamics, DynamicsError, Planar2};
use fuzzytrack::rig::RigParams;
use fuzzytrack::scenario::Scenario;
use fuzzytrack::sim::{Channel, Plant, Simulation};
use nalgebra::DMatrix;

/// The paper's arm, without [`Dynamics::as_planar2`].
#[derive(Debug, Clone)]
struct Hidden(Planar2);

impl Dynamics for Hidden {
    type Data = ();
    fn dof(&self) -> usize {
        2
    }
    fn make_data(&self) {}
    fn mass_matrix(&self, d: &mut (), q: &[f64], m: &mut DMatrix<f64>) {
        self.0.mass_matrix(d, q, m);
    }
    fn coriolis_matrix(&self, d: &mut (), q: &[f64], qd: &[f64], c: &mut DMatrix<f64>) {
        self.0.coriolis_matrix(d, q, qd, c);
    }
    fn gravity(&self, d: &mut (), q: &[f64], g: &mut [f64]) {
        self.0.gravity(d, q, g);
    }
    fn bias(&self, d: &mut (), q: &[f64], qd: &[f64], b: &mut [f64]) {
        self.0.bias(d, q, qd, b);
    }
    fn mass_matrix_and_bias(
        &self,
        d: &mut (),
        q: &[f64],
        qd: &[f64],
        m: &mut DMatrix<f64>,
        b: &mut [f64],
    ) {
        self.0.mass_matrix_and_bias(d, q, qd, m, b);
    }
    fn inverse_dynamics(&self, d: &mut (), q: &[f64], qd: &[f64], qdd: &[f64], t: &mut [f64]) {
        self.0.inverse_dynamics(d, q, qd, qdd, t);
    }
    fn forward_dynamics(
        &self,
        d: &mut (),
        q: &[f64],
        qd: &[f64],
        t: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        self.0.forward_dynamics(d, q, qd, t, qdd)
    }
    fn kinetic_energy(&self, d: &mut (), q: &[f64], qd: &[f64]) -> f64 {
        self.0.kinetic_energy(d, q, qd)
    }
    fn potential_energy(&self, d: &mut (), q: &[f64]) -> f64 {
        self.0.potential_energy(d, q)
    }
}

/// The rigs the fast path serves: the paper's twin (DC motors, smooth friction, sensors), the
/// idealised rig (no friction) and the textbook torque drives; with the paper's arm carrying a
/// payload under gravity too, so that every term of the closed form is exercised; a trial of
/// the robustness study (backlash in both gears, as in every trial of the study), and the
/// paper's twin with backlash in one gear only (a rotor block with one rigid joint in it).
fn scenarios() -> Vec<Scenario> {
    let textbook = include_str!("../../fuzzytrack-bench/scenarios/textbook.toml");
    let mut vertical = Scenario::paper();
    vertical.robot = Planar2::new(fuzzytrack::model::Planar2Params {
        gravity: 9.81,
        ..fuzzytrack::model::Planar2Params::PAPER.with_payload(0.1)
    })
    .unwrap()
    .into();
    let nominal = Scenario::builtin("robustness").unwrap();
    let study = fuzzytrack::study::Study::new(&nominal, None, Default::default()).unwrap();
    let trial = study.trial_scenario(3).unwrap().1;
    let mut one_gear = Scenario::paper();
    one_gear.name = "paper, backlash in gear 2".into();
    set_backlash(&mut one_gear.rig, 1, 0.3_f64.to_radians());
    vec![
        Scenario::paper(),
        Scenario::paper().idealised(),
        Scenario::from_toml(textbook, "textbook").unwrap(),
        vertical,
        trial,
        one_gear,
    ]
}

fn set_backlash(rig: &mut RigParams, joint: usize, width: f64) {
    match &mut rig.joints[joint].actuator {
        fuzzytrack::rig::ActuatorParams::DcMotor { gear, .. } => gear.backlash = width,
        fuzzytrack::rig::ActuatorParams::Torque(_) => panic!("a DC motor"),
    }
}

fn planar2(s: &Scenario) -> Planar2 {
    *s.robot.as_planar2().expect("a closed-form arm")
}

/// The fast derivative against the general one at random states and drives, for the state
/// length `N` of the fast path. Rotor angles are drawn within 0.02 rad of their joints, so
/// that gears in contact on either side and in their gap all occur.
fn compare_derivatives<const N: usize>(s: &Scenario) {
    let plant = Plant::new(planar2(s), s.rig.clone()).unwrap();
    let fast = plant.two_link().expect("the fast path applies");
    assert_eq!(fast.state_len(), N, "{}", s.name);
    assert_eq!(plant.layout().len, N, "{}", s.name);
    let mut data = plant.make_data();
    let mut dx = vec![0.0; N];
    let mut fast_dx = [0.0; N];
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = |scale: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        scale * ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
    };
    let mut contact = [0_usize; 2];
    for _ in 0..20_000 {
        let mut x = [0.0; N];
        for (i, xi) in x.iter_mut().take(4).enumerate() {
            *xi = uniform(if i < 2 { 8.0 } else { 4.0 });
        }
        if N == 8 {
            for i in 0..2 {
                x[4 + i] = x[i] + uniform(0.04);
                x[6 + i] = x[2 + i] + uniform(1.0);
            }
        }
        let drive = [uniform(30.0), uniform(30.0)];
        plant.derivative(&mut data, &drive, &x, &mut dx).unwrap();
        fast.derivative(&drive, &x, &mut fast_dx).unwrap();
        for i in 0..N {
            assert_eq!(fast_dx[i].to_bits(), dx[i].to_bits(), "{} x {x:?}", s.name);
        }
        if N == 8 {
            for i in 0..2 {
                // A rotor in contact is pushed or held back by its gear.
                contact[i] += usize::from(dx[6 + i] != dx[2 + i]);
            }
        }
    }
    if N == 8 {
        assert!(contact.iter().any(|&c| c > 1000), "{}: {contact:?}", s.name);
    }
}

#[test]
fn the_fast_derivative_is_the_general_one_to_the_bit() {
    for s in scenarios() {
        match Plant::new(planar2(&s), s.rig.clone()).unwrap().layout().len {
            4 => compare_derivatives::<4>(&s),
            8 => compare_derivatives::<8>(&s),
            other => panic!("{}: state length {other}", s.name),
        }
    }
}

#[test]
fn the_fast_path_is_not_taken_where_it_does_not_apply() {
    let s = Scenario::paper();
    let mut inductance: RigParams = s.rig.clone();
    if let fuzzytrack::rig::ActuatorParams::DcMotor { motor, .. } =
        &mut inductance.joints[0].actuator
    {
        motor.inductance = 1e-3;
    }
    assert!(
        Plant::new(planar2(&s), inductance)
            .unwrap()
            .two_link()
            .is_none()
    );
    let mut stick_slip = s.rig.clone();
    stick_slip.joints[1].friction.model = fuzzytrack::rig::FrictionModel::StickSlip;
    assert!(
        Plant::new(planar2(&s), stick_slip)
            .unwrap()
            .two_link()
            .is_none()
    );
    assert!(
        Plant::new(Hidden(planar2(&s)), s.rig.clone())
            .unwrap()
            .two_link()
            .is_none()
    );
}

#[test]
fn whole_runs_are_the_general_path_to_the_bit() {
    for s in scenarios() {
        let mut fast = s.simulation();
        let mut general = Simulation::new(
            Hidden(planar2(&s)),
            s.rig.clone(),
            s.trajectory.clone(),
            s.initial.clone(),
            s.sim.clone(),
        )
        .unwrap();
        for named in &s.controllers {
            let mut c: Box<dyn Controller> = named.build().unwrap();
            let a = fast.run(c.as_mut()).unwrap();
            let b = general.run(c.as_mut()).unwrap();
            assert_eq!(a, b, "{} {}", s.name, named.name);
            assert_eq!(fast.state(), general.state(), "{} {}", s.name, named.name);
            for ch in Channel::ALL {
                for i in 0..2 {
                    assert_eq!(
                        fast.log().series(ch, i),
                        general.log().series(ch, i),
                        "{} {} {ch:?}",
                        s.name,
                        named.name
                    );
                }
            }
        }
    }
}
