// Hand-written C++ references for the benchmarks of `benches/reference.rs`, compiled with -O3 by
// the bench crate's build script (the `cc` crate) for the same baseline x86-64 target as the
// Rust code, so that each ratio is measured in one `cargo bench` run on the machine at hand.
//
// 1. The textbook loop: the paper's two-link arm in closed form (Spong, as in
//    `crates/fuzzytrack/src/model/planar2.rs`), ideal torque drives, exact sensors, the FLC of
//    eq. (25) and one classic RK4 step per control period. It keeps a small log (t, q_ref, q,
//    qd, command per sample) in a buffer the caller preallocates, as a hand-written experiment
//    would to compute its measures afterwards.
// 2. The FLC update alone, with `std::tanh` and with a one-exponential tanh.
// 3. The PD update alone.
//
// Every function reads the same inputs as the Rust code it is compared with and writes what it
// computes, so that `tests/cpp_reference.rs` can check that both sides compute the same thing.

#include <cmath>
#include <cstddef>

namespace {

struct Arm {
    double a;  // m1 lc1^2 + m2 (l1^2 + lc2^2) + I1 + I2
    double b;  // m2 l1 lc2
    double d;  // m2 lc2^2 + I2
};

// Joint accelerations of the horizontal two-link arm under joint torques `tau`.
inline void accelerations(const Arm& arm, const double x[4], const double tau[2], double dx[4]) {
    const double q2 = x[1], qd1 = x[2], qd2 = x[3];
    const double s2 = std::sin(q2), c2 = std::cos(q2);
    const double bc = arm.b * c2;
    const double m11 = arm.a + 2.0 * bc, m12 = arm.d + bc, m22 = arm.d;
    const double hc = -arm.b * s2;
    const double r1 = tau[0] - hc * qd2 * (2.0 * qd1 + qd2);
    const double r2 = tau[1] + hc * qd1 * qd1;
    const double det = m11 * m22 - m12 * m12;
    dx[0] = qd1;
    dx[1] = qd2;
    dx[2] = (m22 * r1 - m12 * r2) / det;
    dx[3] = (m11 * r2 - m12 * r1) / det;
}

// The cubic reference of eq. (27) by Horner, held after its end.
inline void cubic(const double c[4], double t_end, double t, double& q, double& qd, double& qdd) {
    if (t >= t_end) {
        t = t_end;
        q = ((c[3] * t + c[2]) * t + c[1]) * t + c[0];
        qd = 0.0;
        qdd = 0.0;
        return;
    }
    q = ((c[3] * t + c[2]) * t + c[1]) * t + c[0];
    qd = (3.0 * c[3] * t + 2.0 * c[2]) * t + c[1];
    qdd = 6.0 * c[3] * t + 2.0 * c[2];
}

inline double tanh_one_exp(double x) {
    const double t = std::exp(-2.0 * std::fabs(x));
    return std::copysign((1.0 - t) / (1.0 + t), x);
}

}  // namespace

extern "C" {

// Everything the textbook loop needs; filled in by the Rust side from the same scenario.
struct FtRefTextbook {
    double mass[2], length[2], com[2], inertia[2];
    double a_u[2], a_ep[2], a_ev[2];
    double drive_gain;   // [N m per command unit]
    double dac_limit;    // [command unit]
    double cubic[2][4];  // per joint, a0..a3
    double cubic_end;    // [s]
    double q0[2], qd0[2];
    double period;       // [s]
    size_t samples;
};

// Runs the loop and writes the final state (q1, q2, qd1, qd2) to `x_end`. `log`, if not null,
// receives 9 values per sample: t, q_ref (2), q (2), qd (2), command (2).
void ft_ref_textbook_flc(const FtRefTextbook* p, double* x_end, double* log) {
    const double m1 = p->mass[0], m2 = p->mass[1], l1 = p->length[0];
    const double lc1 = p->com[0], lc2 = p->com[1];
    const Arm arm = {m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2) + p->inertia[0] + p->inertia[1],
                     m2 * l1 * lc2, m2 * lc2 * lc2 + p->inertia[1]};
    const double two_a_ep[2] = {2.0 * p->a_ep[0], 2.0 * p->a_ep[1]};
    const double two_a_ev[2] = {2.0 * p->a_ev[0], 2.0 * p->a_ev[1]};
    const double dt = p->period, h2 = 0.5 * dt, h6 = dt / 6.0;
    double x[4] = {p->q0[0], p->q0[1], p->qd0[0], p->qd0[1]};
    for (size_t k = 0; k < p->samples; ++k) {
        const double t = static_cast<double>(k) * dt;
        double tau[2], u[2], q_ref[2];
        for (int i = 0; i < 2; ++i) {
            double qd_ref, qdd_ref;
            cubic(p->cubic[i], p->cubic_end, t, q_ref[i], qd_ref, qdd_ref);
            const double e = q_ref[i] - x[i], ed = qd_ref - x[2 + i];
            u[i] = p->a_u[i] * (std::tanh(two_a_ep[i] * e) + std::tanh(two_a_ev[i] * ed));
            const double held = std::fmin(std::fmax(u[i], -p->dac_limit), p->dac_limit);
            tau[i] = p->drive_gain * held;
        }
        if (log) {
            double* row = log + 9 * k;
            row[0] = t;
            row[1] = q_ref[0];
            row[2] = q_ref[1];
            row[3] = x[0];
            row[4] = x[1];
            row[5] = x[2];
            row[6] = x[3];
            row[7] = u[0];
            row[8] = u[1];
        }
        double k1[4], k2[4], k3[4], k4[4], tmp[4];
        accelerations(arm, x, tau, k1);
        for (int j = 0; j < 4; ++j) tmp[j] = x[j] + h2 * k1[j];
        accelerations(arm, tmp, tau, k2);
        for (int j = 0; j < 4; ++j) tmp[j] = x[j] + h2 * k2[j];
        accelerations(arm, tmp, tau, k3);
        for (int j = 0; j < 4; ++j) tmp[j] = x[j] + dt * k3[j];
        accelerations(arm, tmp, tau, k4);
        for (int j = 0; j < 4; ++j) x[j] += h6 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
    }
    for (int j = 0; j < 4; ++j) x_end[j] = x[j];
}

// Per-joint inputs of one controller update, as the Rust `ControlInput` holds them.
struct FtRefInput {
    const double* q_ref;
    const double* qd_ref;
    const double* q_meas;
    const double* qd_est;
};

// FLC update, eq. (25) with the actuator sign: u = a_u (tanh(2 a_ep e) + tanh(2 a_ev ed)).
// `two_a_ep` and `two_a_ev` are precomputed, as in the Rust controller.
void ft_ref_flc_update_std_tanh(const double* a_u, const double* two_a_ep, const double* two_a_ev,
                                const FtRefInput* in, double* u, size_t n) {
    for (size_t i = 0; i < n; ++i) {
        const double e = in->q_ref[i] - in->q_meas[i], ed = in->qd_ref[i] - in->qd_est[i];
        u[i] = a_u[i] * (std::tanh(two_a_ep[i] * e) + std::tanh(two_a_ev[i] * ed));
    }
}

// The same with tanh(x) = sgn(x) (1 - exp(-2|x|)) / (1 + exp(-2|x|)).
void ft_ref_flc_update_one_exp(const double* a_u, const double* two_a_ep, const double* two_a_ev,
                               const FtRefInput* in, double* u, size_t n) {
    for (size_t i = 0; i < n; ++i) {
        const double e = in->q_ref[i] - in->q_meas[i], ed = in->qd_ref[i] - in->qd_est[i];
        u[i] = a_u[i] * (tanh_one_exp(two_a_ep[i] * e) + tanh_one_exp(two_a_ev[i] * ed));
    }
}

// PD update, eq. (31): u = K_P e + K_D ed.
void ft_ref_pd_update(const double* kp, const double* kd, const FtRefInput* in, double* u,
                      size_t n) {
    for (size_t i = 0; i < n; ++i) {
        u[i] = kp[i] * (in->q_ref[i] - in->q_meas[i]) + kd[i] * (in->qd_ref[i] - in->qd_est[i]);
    }
}

}  // extern "C"
