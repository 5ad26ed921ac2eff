/* Step one FMU instance through a whole acquisition block in one native call.
 *
 * The caller passes the instance's own fmi2SetReal / fmi2DoStep / fmi2GetReal (as loaded from
 * its shared library), so this is the Python loop of rigs/fmu/window.py without the interpreter:
 * per step j: set inputs (row j, or row 0 once), doStep(t0 + j*h, h), get outputs into row j.
 * Built by rigs/fmu/build.py next to the FMUs (not part of any FMU).
 */
#include <stddef.h>

typedef int (*set_real_fn)(void *, const unsigned int *, size_t, const double *);
typedef int (*do_step_fn)(void *, double, double, int);
typedef int (*get_real_fn)(void *, const unsigned int *, size_t, double *);

/* in_rows: 0 = no inputs, 1 = set once before the first step, m = one row per step.
 * Returns 0, or 1/2/3 when fmi2SetReal/fmi2DoStep/fmi2GetReal returned an error status
 * (> fmi2Warning) at step *at, with that status in *status. */
int inertest_step_block(void *comp, void *set_p, void *step_p, void *get_p,
                        const unsigned int *in_vr, size_t n_in, const double *in, size_t in_rows,
                        const unsigned int *out_vr, size_t n_out, double *out,
                        double t0, double h, size_t m, size_t *at, int *status)
{
    set_real_fn set_real = (set_real_fn)set_p;
    do_step_fn do_step = (do_step_fn)step_p;
    get_real_fn get_real = (get_real_fn)get_p;
    int st;
    for (size_t j = 0; j < m; ++j) {
        *at = j;
        if (in_rows == m || (in_rows == 1 && j == 0)) {
            st = set_real(comp, in_vr, n_in, in + (in_rows == m ? j * n_in : 0));
            if (st > 1) { *status = st; return 1; }
        }
        st = do_step(comp, t0 + (double)j * h, h, 1);
        if (st > 1) { *status = st; return 2; }
        st = get_real(comp, out_vr, n_out, out + j * n_out);
        if (st > 1) { *status = st; return 3; }
    }
    return 0;
}

/* ------------------------------------------------------------------ several blocks per call
 * A record window of n_blocks equipment blocks as one call: per block the caller's program of
 * ops (the per-block Python of rigs/fmu/window.py, in its order) runs at the block's start
 * time t (t += H after each block, as the rig's clock adds it):
 *   SET     fmi2SetReal(vr, regs[reg[k]])           inputs from registers
 *   GET     fmi2GetReal(vr) -> regs[reg[k]]         outputs into registers
 *   STEP    fmi2DoStep(t, H)                        equipment: one step per block
 *   SAMPLES m x (fmi2DoStep(t + j h, h), fmi2GetReal(vr) -> out row)   the DUT's samples
 *   LOG     regs[reg[k]] -> log[b][col + k]         what the samples' context is built from
 *   SAME    regs[reg[k]] == ref[k] bitwise, else stop after this block (the pose would change)
 * log[b][0] is the block's start time. The program's registers carry values between ops and
 * blocks (the zero-order hold); the instance time after each step goes to *time.
 */
#include <string.h>

enum { OP_SET = 0, OP_GET = 1, OP_STEP = 2, OP_SAMPLES = 3, OP_LOG = 4, OP_SAME = 5 };

typedef struct {
    int kind;
    void *comp;
    void *fn;                  /* SET: fmi2SetReal, GET: fmi2GetReal, STEP/SAMPLES: fmi2DoStep */
    void *fn2;                 /* SAMPLES: fmi2GetReal */
    const unsigned int *vr;
    size_t n;
    const size_t *reg;
    const double *ref;         /* SAME */
    size_t col;                /* LOG */
    double *time;              /* STEP/SAMPLES: the instance's time after its last step */
} block_op;

/* Returns 0 (all blocks, or stopped by SAME after *done blocks), or 1/2/3 when a set/doStep/
 * get failed in block *done at op *at_op (sample *at_step of a SAMPLES op), status *status. */
int inertest_run_blocks(const block_op *ops, size_t n_ops, double *regs, double t0, double h,
                        size_t m, double H, size_t n_blocks, double *out, size_t n_out,
                        double *log, size_t n_log, double *t_end, size_t *done, size_t *at_op,
                        size_t *at_step, int *status)
{
    double t = t0;
    double buf[64];
    *done = 0;
    for (size_t b = 0; b < n_blocks; ++b) {
        int stop = 0;
        double *row = log + b * n_log;
        row[0] = t;
        for (size_t k = 0; k < n_ops; ++k) {
            const block_op *op = ops + k;
            int st;
            *at_op = k;
            *at_step = 0;
            switch (op->kind) {
            case OP_SET:
                for (size_t i = 0; i < op->n; ++i) buf[i] = regs[op->reg[i]];
                st = ((set_real_fn)op->fn)(op->comp, op->vr, op->n, buf);
                if (st > 1) { *status = st; *t_end = t; return 1; }
                break;
            case OP_GET:
                st = ((get_real_fn)op->fn)(op->comp, op->vr, op->n, buf);
                if (st > 1) { *status = st; *t_end = t; return 3; }
                for (size_t i = 0; i < op->n; ++i) regs[op->reg[i]] = buf[i];
                break;
            case OP_STEP:
                st = ((do_step_fn)op->fn)(op->comp, t, H, 1);
                if (st > 1) { *status = st; *t_end = t; return 2; }
                *op->time = t + H;
                break;
            case OP_SAMPLES: {
                double *o = out + b * m * n_out;
                for (size_t j = 0; j < m; ++j) {
                    double tj = t + (double)j * h;
                    *at_step = j;
                    st = ((do_step_fn)op->fn)(op->comp, tj, h, 1);
                    if (st > 1) { *status = st; *t_end = t; return 2; }
                    *op->time = tj + h;
                    st = ((get_real_fn)op->fn2)(op->comp, op->vr, n_out, o + j * n_out);
                    if (st > 1) { *status = st; *t_end = t; return 3; }
                }
                break;
            }
            case OP_LOG:
                for (size_t i = 0; i < op->n; ++i) row[op->col + i] = regs[op->reg[i]];
                break;
            case OP_SAME:
                for (size_t i = 0; i < op->n; ++i)
                    if (memcmp(regs + op->reg[i], op->ref + i, sizeof(double)) != 0) stop = 1;
                break;
            default:
                *status = -1; *t_end = t; return 4;
            }
        }
        t = t + H;
        *done = b + 1;
        if (stop) break;
    }
    *t_end = t;
    return 0;
}
