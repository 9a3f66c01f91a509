/*
 * A simulated Measurement Computing PCI-DAS6014 behind comedilib's own API: this library
 * defines the comedilib functions fuzzytrack's Comedi backend calls, with the prototypes of
 * comedilib.h (0.11), and is preloaded (LD_PRELOAD) in front of the real libcomedi, so that
 * the backend's real FFI path runs against a card that is not there.
 *
 * The card, as Comedi's cb_pcidas64 driver presents a PCI-DAS6014:
 *   subdevice 0  analog input, 16 channels, 16 bits, ranges +-10, +-5, +-0.5, +-0.05 V
 *   subdevice 1  analog output, 2 channels, 16 bits, range +-10 V
 *   subdevice 2  digital input, 4 channels;  3 digital output, 4 channels;  4 digital I/O, 8
 *
 * The test drives it through the comedi_double_* functions: the device file that exists,
 * the counts on each input, a hook called after each analog output write (a plant wired to
 * the card), failures injected from a given read or write on, a lock held by another program.
 */
#define _GNU_SOURCE
#include <comedi_errno.h>
#include <comedilib.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define N_AI 16
#define N_AO 2
#define LOG 65536

struct comedi_t_struct {
    int open;
};

static struct comedi_t_struct card;
static char device[256];
static int last_error;
static lsampl_t inputs[N_AI];
static lsampl_t outputs[N_AO];
static unsigned long reads, writes;
static unsigned log_chan[LOG];
static lsampl_t log_counts[LOG];
static long fail_reads_from = -1, fail_writes_from = -1;
static int fail_read_errno, fail_write_errno;
static unsigned last_range = ~0u, last_aref = ~0u;
static int locked[5], held_elsewhere[5];
static int opens, closes;
static void (*hook)(void *, unsigned);
static void *hook_ctx;

static comedi_range ai_ranges[] = {
    {-10.0, 10.0, UNIT_volt}, {-5.0, 5.0, UNIT_volt}, {-0.5, 0.5, UNIT_volt},
    {-0.05, 0.05, UNIT_volt}};
static comedi_range ao_range = {-10.0, 10.0, UNIT_volt};
static comedi_range digital_range = {0.0, 5.0, UNIT_volt};
static const int kinds[5] = {COMEDI_SUBD_AI, COMEDI_SUBD_AO, COMEDI_SUBD_DI, COMEDI_SUBD_DO,
                             COMEDI_SUBD_DIO};
static const int n_channels[5] = {N_AI, N_AO, 4, 4, 8};

static int fail(int e) {
    last_error = e;
    return -1;
}

static int valid(comedi_t *it) {
    if (it != &card || !card.open) {
        last_error = EBAD_CT;
        return 0;
    }
    return 1;
}

static int valid_chan(comedi_t *it, unsigned s, unsigned c) {
    if (!valid(it))
        return 0;
    if (s >= 5) {
        last_error = EINVAL_SUBD;
        return 0;
    }
    if (c >= (unsigned)n_channels[s]) {
        last_error = EINVAL_CHAN;
        return 0;
    }
    return 1;
}

/* ---- the test's side ---- */

void comedi_double_reset(const char *dev) {
    strncpy(device, dev, sizeof device - 1);
    card.open = 0;
    last_error = 0;
    for (int i = 0; i < N_AI; i++)
        inputs[i] = 32768;
    for (int i = 0; i < N_AO; i++)
        outputs[i] = 0;
    reads = writes = 0;
    fail_reads_from = fail_writes_from = -1;
    last_range = last_aref = ~0u;
    memset(locked, 0, sizeof locked);
    memset(held_elsewhere, 0, sizeof held_elsewhere);
    opens = closes = 0;
    hook = 0;
    hook_ctx = 0;
}
void comedi_double_set_input(unsigned chan, lsampl_t counts) { inputs[chan % N_AI] = counts; }
lsampl_t comedi_double_output(unsigned chan) { return outputs[chan % N_AO]; }
unsigned long comedi_double_reads(void) { return reads; }
unsigned long comedi_double_writes(void) { return writes; }
/* The i-th write (0-based) of the last LOG ones: its channel and counts; 0 if not kept. */
int comedi_double_write_at(unsigned long i, unsigned *chan, lsampl_t *counts) {
    if (i >= writes || writes - i > LOG)
        return 0;
    *chan = log_chan[i % LOG];
    *counts = log_counts[i % LOG];
    return 1;
}
void comedi_double_fail_reads_from(long n, int e) {
    fail_reads_from = n;
    fail_read_errno = e;
}
void comedi_double_fail_writes_from(long n, int e) {
    fail_writes_from = n;
    fail_write_errno = e;
}
void comedi_double_last_read(unsigned *range, unsigned *aref) {
    *range = last_range;
    *aref = last_aref;
}
int comedi_double_is_open(void) { return card.open; }
int comedi_double_opens(void) { return opens; }
int comedi_double_closes(void) { return closes; }
int comedi_double_locked(unsigned s) { return s < 5 && locked[s]; }
void comedi_double_hold_lock_elsewhere(unsigned s) { held_elsewhere[s % 5] = 1; }
void comedi_double_on_write(void (*h)(void *, unsigned), void *ctx) {
    hook = h;
    hook_ctx = ctx;
}

/* ---- comedilib ---- */

comedi_t *comedi_open(const char *fn) {
    const char *env = getenv("COMEDI_DOUBLE_DEVICE");
    if (!device[0] && env)
        comedi_double_reset(env);
    if (!device[0] || strcmp(fn, device) != 0) {
        last_error = ENOENT;
        return 0;
    }
    card.open = 1;
    opens++;
    return &card;
}

int comedi_close(comedi_t *it) {
    if (!valid(it))
        return -1;
    card.open = 0;
    closes++;
    memset(locked, 0, sizeof locked);
    const char *report = getenv("COMEDI_DOUBLE_REPORT");
    FILE *f = report ? fopen(report, "w") : 0;
    if (f) {
        fprintf(f, "writes %lu out0 %u out1 %u\n", writes, outputs[0], outputs[1]);
        fclose(f);
    }
    return 0;
}

int comedi_errno(void) { return last_error; }

const char *comedi_strerror(int e) {
    switch (e) {
    case EBAD_CT:
        return "bad comedi_t struct";
    case EINVAL_SUBD:
        return "invalid subdevice";
    case EINVAL_CHAN:
        return "invalid channel";
    default:
        return e < COMEDI_NOERROR ? strerror(e) : "unknown error";
    }
}

const char *comedi_get_driver_name(comedi_t *it) { return valid(it) ? "cb_pcidas64" : 0; }
const char *comedi_get_board_name(comedi_t *it) { return valid(it) ? "pci-das6014" : 0; }
int comedi_get_n_subdevices(comedi_t *it) { return valid(it) ? 5 : -1; }

int comedi_get_subdevice_type(comedi_t *it, unsigned s) {
    if (!valid(it))
        return -1;
    return s < 5 ? kinds[s] : fail(EINVAL_SUBD);
}

int comedi_get_n_channels(comedi_t *it, unsigned s) {
    if (!valid(it))
        return -1;
    return s < 5 ? n_channels[s] : fail(EINVAL_SUBD);
}

int comedi_get_n_ranges(comedi_t *it, unsigned s, unsigned c) {
    if (!valid_chan(it, s, c))
        return -1;
    return s == 0 ? 4 : 1;
}

comedi_range *comedi_get_range(comedi_t *it, unsigned s, unsigned c, unsigned r) {
    if (!valid_chan(it, s, c))
        return 0;
    if (r >= (unsigned)comedi_get_n_ranges(it, s, c)) {
        last_error = EINVAL;
        return 0;
    }
    return s == 0 ? &ai_ranges[r] : s == 1 ? &ao_range : &digital_range;
}

lsampl_t comedi_get_maxdata(comedi_t *it, unsigned s, unsigned c) {
    if (!valid_chan(it, s, c))
        return 0;
    return s <= 1 ? 0xffff : 1;
}

int comedi_lock(comedi_t *it, unsigned s) {
    if (!valid(it))
        return -1;
    if (s >= 5)
        return fail(EINVAL_SUBD);
    if (held_elsewhere[s] || locked[s])
        return fail(EBUSY);
    locked[s] = 1;
    return 0;
}

int comedi_unlock(comedi_t *it, unsigned s) {
    if (!valid(it))
        return -1;
    if (s >= 5)
        return fail(EINVAL_SUBD);
    locked[s] = 0;
    return 0;
}

int comedi_data_read(comedi_t *it, unsigned s, unsigned c, unsigned r, unsigned aref,
                     lsampl_t *data) {
    if (!valid_chan(it, s, c))
        return -1;
    if (fail_reads_from >= 0 && reads >= (unsigned long)fail_reads_from)
        return fail(fail_read_errno);
    if (kinds[s] != COMEDI_SUBD_AI || r >= 4)
        return fail(EINVAL);
    reads++;
    last_range = r;
    last_aref = aref;
    *data = inputs[c];
    return 1;
}

int comedi_data_write(comedi_t *it, unsigned s, unsigned c, unsigned r, unsigned aref,
                      lsampl_t data) {
    (void)aref;
    if (!valid_chan(it, s, c))
        return -1;
    if (fail_writes_from >= 0 && writes >= (unsigned long)fail_writes_from)
        return fail(fail_write_errno);
    if (kinds[s] != COMEDI_SUBD_AO || r != 0 || data > 0xffff)
        return fail(EINVAL);
    outputs[c] = data;
    log_chan[writes % LOG] = c;
    log_counts[writes % LOG] = data;
    writes++;
    if (hook)
        hook(hook_ctx, c);
    return 1;
}
