//! Safe wrappers around the C++ references of `cpp/reference.cpp`.

use fuzzytrack::control::ControlInput;

/// Everything the C++ textbook loop needs (`FtRefTextbook` in C++), per joint where a pair.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Textbook {
    /// Link masses [kg].
    pub mass: [f64; 2],
    /// Link lengths [m].
    pub length: [f64; 2],
    /// Centre-of-mass distances [m].
    pub com: [f64; 2],
    /// Link inertias about their centres of mass [kg m²].
    pub inertia: [f64; 2],
    /// FLC output scales `a_u` [command unit].
    pub a_u: [f64; 2],
    /// FLC position-error scales `a_ep` [1/rad].
    pub a_ep: [f64; 2],
    /// FLC velocity-error scales `a_ev` [s/rad].
    pub a_ev: [f64; 2],
    /// Torque per command unit [N m].
    pub drive_gain: f64,
    /// Command limit [command unit].
    pub dac_limit: f64,
    /// Cubic reference coefficients `a0..a3` per joint.
    pub cubic: [[f64; 4]; 2],
    /// End of the cubic [s].
    pub cubic_end: f64,
    /// Initial positions [rad].
    pub q0: [f64; 2],
    /// Initial velocities [rad/s].
    pub qd0: [f64; 2],
    /// Control period [s].
    pub period: f64,
    /// Number of periods.
    pub samples: usize,
}

/// Values per sample of the C++ loop's log: t, q_ref (2), q (2), qd (2), command (2).
pub const LOG_WIDTH: usize = 9;

#[repr(C)]
struct Input {
    q_ref: *const f64,
    qd_ref: *const f64,
    q_meas: *const f64,
    qd_est: *const f64,
}

unsafe extern "C" {
    fn ft_ref_textbook_flc(p: *const Textbook, x_end: *mut f64, log: *mut f64);
    fn ft_ref_flc_update_std_tanh(
        a_u: *const f64,
        two_a_ep: *const f64,
        two_a_ev: *const f64,
        input: *const Input,
        u: *mut f64,
        n: usize,
    );
    fn ft_ref_flc_update_one_exp(
        a_u: *const f64,
        two_a_ep: *const f64,
        two_a_ev: *const f64,
        input: *const Input,
        u: *mut f64,
        n: usize,
    );
    fn ft_ref_pd_update(kp: *const f64, kd: *const f64, input: *const Input, u: *mut f64, n: usize);
}

/// Runs the C++ textbook loop and returns its final state `(q1, q2, qd1, qd2)`. With a log, it
/// records [`LOG_WIDTH`] values per sample.
///
/// # Panics
/// When the log has fewer than `LOG_WIDTH * p.samples` values.
#[must_use]
pub fn textbook_flc(p: &Textbook, log: Option<&mut [f64]>) -> [f64; 4] {
    let mut x = [0.0; 4];
    let log = log.map_or(std::ptr::null_mut(), |l| {
        assert!(l.len() >= LOG_WIDTH * p.samples, "log too short");
        l.as_mut_ptr()
    });
    // SAFETY: `p` and `x` are valid for the reads and writes the C++ function does (a struct of
    // the same layout, 4 values), and `log` is null or holds LOG_WIDTH values per sample.
    unsafe { ft_ref_textbook_flc(p, x.as_mut_ptr(), log) };
    x
}

/// Checks that every slice of `input` and the command have `n` entries, and passes them on.
fn raw(input: &ControlInput<'_>, n: usize, u: &[f64]) -> Input {
    for s in [input.q_ref, input.qd_ref, input.q_meas, input.qd_est, u] {
        assert_eq!(s.len(), n, "one value per joint");
    }
    Input {
        q_ref: input.q_ref.as_ptr(),
        qd_ref: input.qd_ref.as_ptr(),
        q_meas: input.q_meas.as_ptr(),
        qd_est: input.qd_est.as_ptr(),
    }
}

/// The FLC update of eq. (25) in C++, with the gains precomputed as the Rust controller does.
#[derive(Debug, Clone)]
pub struct Flc {
    a_u: Vec<f64>,
    two_a_ep: Vec<f64>,
    two_a_ev: Vec<f64>,
}

impl Flc {
    /// Gains per joint: `a_u`, `a_ep`, `a_ev` (the same lengths).
    ///
    /// # Panics
    /// When the lengths differ.
    #[must_use]
    pub fn new(a_u: &[f64], a_ep: &[f64], a_ev: &[f64]) -> Self {
        assert!(a_u.len() == a_ep.len() && a_u.len() == a_ev.len());
        Self {
            a_u: a_u.to_vec(),
            two_a_ep: a_ep.iter().map(|a| 2.0 * a).collect(),
            two_a_ev: a_ev.iter().map(|a| 2.0 * a).collect(),
        }
    }

    /// The update with `std::tanh`.
    ///
    /// # Panics
    /// When a slice does not have one value per joint.
    pub fn update_std_tanh(&self, input: &ControlInput<'_>, u: &mut [f64]) {
        let n = self.a_u.len();
        let raw = raw(input, n, u);
        // SAFETY: every pointer covers `n` values (checked by `raw`).
        unsafe {
            ft_ref_flc_update_std_tanh(
                self.a_u.as_ptr(),
                self.two_a_ep.as_ptr(),
                self.two_a_ev.as_ptr(),
                &raw,
                u.as_mut_ptr(),
                n,
            );
        }
    }

    /// The update with a one-exponential tanh, `sgn(x) (1 - exp(-2|x|)) / (1 + exp(-2|x|))`.
    ///
    /// # Panics
    /// When a slice does not have one value per joint.
    pub fn update_one_exp(&self, input: &ControlInput<'_>, u: &mut [f64]) {
        let n = self.a_u.len();
        let raw = raw(input, n, u);
        // SAFETY: every pointer covers `n` values (checked by `raw`).
        unsafe {
            ft_ref_flc_update_one_exp(
                self.a_u.as_ptr(),
                self.two_a_ep.as_ptr(),
                self.two_a_ev.as_ptr(),
                &raw,
                u.as_mut_ptr(),
                n,
            );
        }
    }
}

/// The PD update of eq. (31) in C++.
#[derive(Debug, Clone)]
pub struct Pd {
    kp: Vec<f64>,
    kd: Vec<f64>,
}

impl Pd {
    /// Gains per joint.
    ///
    /// # Panics
    /// When the lengths differ.
    #[must_use]
    pub fn new(kp: &[f64], kd: &[f64]) -> Self {
        assert_eq!(kp.len(), kd.len());
        Self {
            kp: kp.to_vec(),
            kd: kd.to_vec(),
        }
    }

    /// The update.
    ///
    /// # Panics
    /// When a slice does not have one value per joint.
    pub fn update(&self, input: &ControlInput<'_>, u: &mut [f64]) {
        let n = self.kp.len();
        let raw = raw(input, n, u);
        // SAFETY: every pointer covers `n` values (checked by `raw`).
        unsafe { ft_ref_pd_update(self.kp.as_ptr(), self.kd.as_ptr(), &raw, u.as_mut_ptr(), n) };
    }
}
