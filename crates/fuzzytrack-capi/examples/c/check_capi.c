/*
 * Drives the fuzzytrack C API with the cases written by the Rust side
 * (cargo run -p fuzzytrack-capi --example capi_expected > expected.txt) and checks that every
 * output agrees with the Rust library's to 1e-12 (relative above 1):
 *
 *   ./check_capi expected.txt REPO_ROOT
 *
 * It also shows the API's ordinary use: version check, handles from gains, from a scenario
 * and from files, one update per control period on caller-owned arrays, and the error
 * codes with their messages. Prints "N passed, M failed" and exits non-zero on any failure.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzzytrack.h"

#define MAX_DOF 8
#define TOLERANCE 1e-12

static int passed = 0;
static int failed = 0;

static void check(int ok, const char *what) {
    if (ok) {
        passed++;
    } else {
        failed++;
        fprintf(stderr, "FAILED: %s\n", what);
    }
}

static int close_to(double got, double want) {
    double scale = fabs(want) > 1.0 ? fabs(want) : 1.0;
    return fabs(got - want) <= TOLERANCE * scale;
}

static void compare(const char *kind, const char *name, const double *got, const double *want,
                    size_t n) {
    char what[256];
    for (size_t i = 0; i < n; i++) {
        snprintf(what, sizeof what, "%s %s [%zu]: C API %.17g, Rust %.17g", kind, name, i,
                 got[i], want[i]);
        check(close_to(got[i], want[i]), what);
    }
}

static int read_numbers(FILE *f, double *v, size_t n) {
    for (size_t i = 0; i < n; i++) {
        if (fscanf(f, "%lf", &v[i]) != 1) {
            return 0;
        }
    }
    return 1;
}

/* Aborts with the library's message when a call that must succeed fails. */
static void must(FtStatus s, const char *what) {
    if (s != FT_OK) {
        fprintf(stderr, "%s failed (status %d): %s\n", what, (int)s, ft_last_error());
        exit(2);
    }
}

/* The library's ABI is usable by a program compiled against major.minor. */
static int abi_compatible(uint32_t version, uint32_t major, uint32_t minor) {
    return (version >> 16) == major && (version & 0xffff) >= minor;
}

struct named_controller {
    const char *name;
    FtController *handle;
};

struct named_fis {
    const char *name;
    FtFis *handle;
};

struct named_robot {
    const char *name;
    FtRobot *handle;
};

static const double PD_KP[2] = {40.0, 30.0}, PD_KD[2] = {0.01, 0.005};
static const double FLC_AU[2] = {5.0, 5.0}, FLC_AEP[2] = {10.0, 9.0}, FLC_AEV[2] = {0.05, 0.045};
static const double CTC_KP[2] = {8e6, 7e6}, CTC_KV[2] = {3.0, 2.5};
static const double SMC_C1[2] = {0.3, 0.2}, SMC_C2[2] = {50.0, 40.0}, SMC_K[2] = {40.0, 30.0};
static const double SMC_PHI[2] = {0.5, 0.5};
static const double SMC_M_HAT[4] = {0.5, 0.0, 0.0, 0.3}, SMC_H_HAT[2] = {0.01, 0.003};

static void error_paths(FtController *flc, FtFis *fis, FtRobot *robot) {
    double q[2] = {0.0, 0.0}, cmd[2] = {0.0, 0.0}, out[3];
    FtControlInput in = {0.0, 1e-3, 2, q, q, NULL, q, q};
    FtController *none = NULL;

    check(ft_controller_update(flc, &in, cmd, 2) == FT_OK, "update with qdd_ref = NULL");
    check(ft_controller_update(NULL, &in, cmd, 2) == FT_ERROR_NULL_POINTER,
          "update(NULL controller) is FT_ERROR_NULL_POINTER");
    check(strstr(ft_last_error(), "controller is NULL") != NULL, "message names the argument");
    check(ft_controller_update(flc, &in, cmd, 3) == FT_ERROR_LENGTH,
          "update with 3 commands for 2 joints is FT_ERROR_LENGTH");
    in.q_meas = NULL;
    check(ft_controller_update(flc, &in, cmd, 2) == FT_ERROR_NULL_POINTER,
          "update with q_meas = NULL is FT_ERROR_NULL_POINTER");
    in.q_meas = q;
    q[1] = NAN;
    check(ft_controller_update(flc, &in, cmd, 2) == FT_ERROR_INVALID_ARGUMENT,
          "update with a NaN position is FT_ERROR_INVALID_ARGUMENT");
    q[1] = 0.0;

    check(ft_controller_from_scenario("no-such-scenario", "FLC", &none) == FT_ERROR_BAD_INPUT,
          "unknown scenario is FT_ERROR_BAD_INPUT");
    check(strstr(ft_last_error(), "no such file, and not a built-in scenario") != NULL,
          "unknown scenario: the command line's message");
    check(none == NULL, "no handle on failure");
    check(ft_controller_from_scenario("paper", "LQR", &none) == FT_ERROR_BAD_INPUT,
          "unknown controller is FT_ERROR_BAD_INPUT");
    check(strstr(ft_last_error(), "no controller called LQR (it has: PD, FLC, CTC, SMC)") != NULL,
          "unknown controller: the message lists the ones there are");

    {
        const double bad_au[2] = {5.0, -1.0};
        check(ft_controller_flc_new(2, bad_au, FLC_AEP, FLC_AEV, &none) == FT_ERROR_BAD_INPUT,
              "negative a_u is FT_ERROR_BAD_INPUT");
        check(strstr(ft_last_error(), "a_u") != NULL, "the message names a_u");
        check(ft_controller_flc_new(0, FLC_AU, FLC_AEP, FLC_AEV, &none) == FT_ERROR_BAD_INPUT,
              "zero joints is FT_ERROR_BAD_INPUT");
        check(ft_controller_pd_new(2, PD_KP, NULL, &none) == FT_ERROR_NULL_POINTER,
              "kd = NULL is FT_ERROR_NULL_POINTER");
        check(ft_controller_pd_new(2, PD_KP, PD_KD, NULL) == FT_ERROR_NULL_POINTER,
              "out = NULL is FT_ERROR_NULL_POINTER");
        check(ft_controller_ctc_new(robot, 3, CTC_KP, CTC_KV, &none) == FT_ERROR_LENGTH,
              "a CTC of 3 joints on a 2-joint model is FT_ERROR_LENGTH");
    }

    check(ft_fis_eval(fis, q, 2, out, 3) == FT_ERROR_LENGTH,
          "3 outputs of a 1-output system is FT_ERROR_LENGTH");
    {
        FtFis *bad = NULL;
        check(ft_fis_from_file("no/such/file.fis", &bad) == FT_ERROR_BAD_INPUT,
              "missing .fis file is FT_ERROR_BAD_INPUT");
        check(strstr(ft_last_error(), "no/such/file.fis") != NULL, "the message names the file");
        check(ft_fis_from_string("[System]\nName='x'\nType='fuzzy'\n", FT_FIS_FORMAT_MATLAB,
                                 &bad) == FT_ERROR_BAD_INPUT,
              "malformed .fis text is FT_ERROR_BAD_INPUT");
        check(ft_fis_from_string("", 7, &bad) == FT_ERROR_INVALID_ARGUMENT,
              "unknown text format is FT_ERROR_INVALID_ARGUMENT");
    }
    {
        FtRobot *bad = NULL;
        check(ft_robot_builtin("no-such-robot", &bad) == FT_ERROR_BAD_INPUT,
              "unknown robot is FT_ERROR_BAD_INPUT");
        check(strstr(ft_last_error(), "no-such-robot: no such file, and no built-in robot") != NULL,
              "unknown robot: the command line's message");
        check(ft_robot_rnea(robot, 3, q, q, q, out) == FT_ERROR_LENGTH,
              "rnea with dof 3 on a 2-joint robot is FT_ERROR_LENGTH");
    }
    ft_controller_free(NULL);
    ft_fis_free(NULL);
    ft_robot_free(NULL);
    check(ft_controller_dof(NULL) == 0 && ft_fis_num_inputs(NULL) == 0 && ft_robot_dof(NULL) == 0,
          "queries on NULL return 0");
}

int main(int argc, char **argv) {
    char path[1024];
    FILE *f;
    struct named_controller controllers[10];
    struct named_fis fis[2];
    struct named_robot robots[3];
    size_t nc = 0, nf = 0, nr = 0;
    char kind[32], name[64];

    if (argc != 3) {
        fprintf(stderr, "usage: %s EXPECTED.txt REPO_ROOT\n", argv[0]);
        return 2;
    }
    if (!abi_compatible(ft_abi_version(), FT_ABI_VERSION_MAJOR, FT_ABI_VERSION_MINOR)) {
        fprintf(stderr, "libfuzzytrack_c ABI %u.%u, compiled against %d.%d\n",
                ft_abi_version() >> 16, ft_abi_version() & 0xffff, FT_ABI_VERSION_MAJOR,
                FT_ABI_VERSION_MINOR);
        return 2;
    }
    printf("fuzzytrack %s, ABI %u.%u\n", ft_version(), ft_abi_version() >> 16,
           ft_abi_version() & 0xffff);

    /* Robots. */
    robots[nr].name = "planar2";
    must(ft_robot_builtin("planar2", &robots[nr].handle), "ft_robot_builtin(planar2)");
    nr++;
    snprintf(path, sizeof path, "%s/robots/paper-2link.urdf", argv[2]);
    robots[nr].name = "paper-2link";
    must(ft_robot_from_urdf(path, &robots[nr].handle), "ft_robot_from_urdf");
    nr++;
    robots[nr].name = "panda";
    must(ft_robot_builtin("panda", &robots[nr].handle), "ft_robot_builtin(panda)");
    nr++;

    /* Rule bases. */
    snprintf(path, sizeof path, "%s/fis/paper-4rule.fis", argv[2]);
    fis[nf].name = "paper-4rule";
    must(ft_fis_from_file(path, &fis[nf].handle), "ft_fis_from_file(paper-4rule)");
    nf++;
    snprintf(path, sizeof path, "%s/fis/tipper.fis", argv[2]);
    fis[nf].name = "tipper";
    must(ft_fis_from_file(path, &fis[nf].handle), "ft_fis_from_file(tipper)");
    nf++;

    /* Controllers: the paper scenario's, and the same laws from their gains. */
    {
        static const char *names[4] = {"PD", "FLC", "CTC", "SMC"};
        static const char *labels[4] = {"paper/PD", "paper/FLC", "paper/CTC", "paper/SMC"};
        for (int i = 0; i < 4; i++) {
            controllers[nc].name = labels[i];
            must(ft_controller_from_scenario("paper", names[i], &controllers[nc].handle),
                 "ft_controller_from_scenario");
            nc++;
        }
    }
    controllers[nc].name = "gains/PD";
    must(ft_controller_pd_new(2, PD_KP, PD_KD, &controllers[nc++].handle), "pd_new");
    controllers[nc].name = "gains/FLC";
    must(ft_controller_flc_new(2, FLC_AU, FLC_AEP, FLC_AEV, &controllers[nc++].handle), "flc_new");
    controllers[nc].name = "gains/CTC";
    must(ft_controller_ctc_new(robots[0].handle, 2, CTC_KP, CTC_KV, &controllers[nc++].handle),
         "ctc_new");
    controllers[nc].name = "gains/SMC";
    must(ft_controller_smc_new(2, SMC_C1, SMC_C2, SMC_K, SMC_PHI, SMC_M_HAT, SMC_H_HAT,
                               &controllers[nc++].handle),
         "smc_new");
    controllers[nc].name = "fis/FuzzyPD";
    must(ft_controller_fuzzy_pd_new(fis[0].handle, 2, FLC_AEP, FLC_AEV, FLC_AU,
                                    FT_OUTPUT_SIGN_PAPER, &controllers[nc++].handle),
         "fuzzy_pd_new");
    check(strcmp(ft_controller_name(controllers[1].handle), "FLC") == 0, "name of paper/FLC");
    check(ft_controller_dof(controllers[0].handle) == 2, "dof of paper/PD");

    f = fopen(argv[1], "r");
    if (f == NULL) {
        fprintf(stderr, "cannot open %s\n", argv[1]);
        return 2;
    }
    while (fscanf(f, "%31s %63s", kind, name) == 2) {
        if (strcmp(kind, "ctrl") == 0) {
            double t, dt, q_ref[MAX_DOF], qd_ref[MAX_DOF], qdd_ref[MAX_DOF], q_meas[MAX_DOF],
                qd_est[MAX_DOF], want[MAX_DOF], got[MAX_DOF];
            size_t dof, i;
            FtController *c = NULL;
            if (fscanf(f, "%lf %lf %zu", &t, &dt, &dof) != 3 || dof > MAX_DOF ||
                !read_numbers(f, q_ref, dof) || !read_numbers(f, qd_ref, dof) ||
                !read_numbers(f, qdd_ref, dof) || !read_numbers(f, q_meas, dof) ||
                !read_numbers(f, qd_est, dof) || !read_numbers(f, want, dof)) {
                fprintf(stderr, "malformed ctrl line for %s\n", name);
                return 2;
            }
            for (i = 0; i < nc; i++) {
                if (strcmp(controllers[i].name, name) == 0) {
                    c = controllers[i].handle;
                }
            }
            if (c == NULL) {
                fprintf(stderr, "unknown controller %s\n", name);
                return 2;
            }
            {
                FtControlInput in = {t, dt, dof, q_ref, qd_ref, qdd_ref, q_meas, qd_est};
                if (t == 0.0) {
                    must(ft_controller_reset(c), "reset");
                }
                must(ft_controller_update(c, &in, got, dof), "ft_controller_update");
            }
            compare("ctrl", name, got, want, dof);
        } else if (strcmp(kind, "fis") == 0) {
            double x[MAX_DOF], want[MAX_DOF], got[MAX_DOF];
            size_t n_in, n_out, i;
            FtFis *h = NULL;
            for (i = 0; i < nf; i++) {
                if (strcmp(fis[i].name, name) == 0) {
                    h = fis[i].handle;
                }
            }
            if (h == NULL || fscanf(f, "%zu", &n_in) != 1 || n_in > MAX_DOF ||
                !read_numbers(f, x, n_in) || fscanf(f, "%zu", &n_out) != 1 || n_out > MAX_DOF ||
                !read_numbers(f, want, n_out)) {
                fprintf(stderr, "malformed fis line for %s\n", name);
                return 2;
            }
            must(ft_fis_eval(h, x, n_in, got, n_out), "ft_fis_eval");
            compare("fis", name, got, want, n_out);
        } else {
            double a[MAX_DOF], b[MAX_DOF], c[MAX_DOF], want[MAX_DOF * MAX_DOF],
                got[MAX_DOF * MAX_DOF];
            size_t dof, i;
            FtRobot *r = NULL;
            for (i = 0; i < nr; i++) {
                if (strcmp(robots[i].name, name) == 0) {
                    r = robots[i].handle;
                }
            }
            if (r == NULL || fscanf(f, "%zu", &dof) != 1 || dof > MAX_DOF) {
                fprintf(stderr, "malformed %s line for %s\n", kind, name);
                return 2;
            }
            if (strcmp(kind, "crba") == 0) {
                if (!read_numbers(f, a, dof) || !read_numbers(f, want, dof * dof)) {
                    return 2;
                }
                must(ft_robot_crba(r, dof, a, got), "ft_robot_crba");
                compare(kind, name, got, want, dof * dof);
            } else {
                if (!read_numbers(f, a, dof) || !read_numbers(f, b, dof) ||
                    !read_numbers(f, c, dof) || !read_numbers(f, want, dof)) {
                    return 2;
                }
                if (strcmp(kind, "rnea") == 0) {
                    must(ft_robot_rnea(r, dof, a, b, c, got), "ft_robot_rnea");
                } else if (strcmp(kind, "aba") == 0) {
                    must(ft_robot_aba(r, dof, a, b, c, got), "ft_robot_aba");
                } else {
                    fprintf(stderr, "unknown case kind %s\n", kind);
                    return 2;
                }
                compare(kind, name, got, want, dof);
            }
        }
    }
    fclose(f);

    error_paths(controllers[5].handle, fis[1].handle, robots[0].handle);

    for (size_t i = 0; i < nc; i++) {
        ft_controller_free(controllers[i].handle);
    }
    for (size_t i = 0; i < nf; i++) {
        ft_fis_free(fis[i].handle);
    }
    for (size_t i = 0; i < nr; i++) {
        ft_robot_free(robots[i].handle);
    }
    printf("capi: %d passed, %d failed\n", passed, failed);
    return failed == 0 && passed > 0 ? 0 : 1;
}
