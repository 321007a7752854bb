/* The worker pool of hda_parallel_for(): pthreads taking task indices in
 * order from a shared counter, per-task warning buffers replayed in order,
 * and the lowest failing task's status and message handed to the caller. */
#include <dlfcn.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "hda/parallel.h"
#include "internal.h"

int hda_parallel_jobs(int jobs)
{
    if (jobs <= 0) {
        const long cores = sysconf(_SC_NPROCESSORS_ONLN);
        jobs = cores < 1 ? 1 : cores > HDA_MAX_JOBS ? HDA_MAX_JOBS : (int)cores;
    }
    return jobs > HDA_MAX_JOBS ? HDA_MAX_JOBS : jobs;
}

/* ---- OpenBLAS's own threads ------------------------------------------------
 * OpenBLAS's pthread build runs a call on its server threads once the
 * operands are large enough, and calls from several application threads
 * then queue for that one server (its FAQ: a multithreaded program should
 * set OpenBLAS to one thread).  The split also changes the rounding: the
 * modes of a 280-element cantilever differ in the 13th digit between one
 * and two OpenBLAS threads (measured with test_parallel's solves), so a
 * design's bits could depend on -j.  hda's dense problems are small, and
 * one thread was no slower (paper cantilever design, medians of 5: 0.92 s
 * with one OpenBLAS thread, 0.90 s with two, on a loaded two-core machine).
 * The symbols are looked up at run time: with the reference BLAS, or any
 * other, they are absent and nothing is done.  The setting is process-wide,
 * so holders share one saved value: the first one in sets it, the last one
 * out restores it. */

static pthread_mutex_t blas_lock = PTHREAD_MUTEX_INITIALIZER;
static int blas_holders, blas_saved;

/* Holds (enter) or releases OpenBLAS at one thread. */
static void blas_single(int enter)
{
    void (*set)(int) = NULL;
    int (*get)(void) = NULL;
    /* dlsym returns an object pointer; memcpy converts it without the
     * pedantic warning. */
    void *s = dlsym(RTLD_DEFAULT, "openblas_set_num_threads");
    void *g = dlsym(RTLD_DEFAULT, "openblas_get_num_threads");
    if (!s || !g)
        return;
    memcpy(&set, &s, sizeof set);
    memcpy(&get, &g, sizeof get);
    pthread_mutex_lock(&blas_lock);
    if (enter && blas_holders++ == 0) {
        blas_saved = get();
        set(1);
    } else if (!enter && blas_holders > 0 && --blas_holders == 0) {
        set(blas_saved);
    }
    pthread_mutex_unlock(&blas_lock);
}

void hda_blas_serial_begin(void) { blas_single(1); }
void hda_blas_serial_end(void) { blas_single(0); }

/* ---- The pool ------------------------------------------------------------ */

typedef struct pool {
    int n;
    hda_task_fn fn;
    void *data;
    pthread_mutex_t lock;
    int next;            /* the next index to hand out */
    int failed;          /* the lowest failing index so far, n when none */
    int status;          /* its status */
    char msg[2048];      /* its message (hda_errmsg() holds as much) */
    hda_warn_buf *warn;  /* n: each task's warnings */
} pool;

/* A thread of the pool, the caller's included, taking tasks in index order
 * until none is left below the first failure. */
static void *worker(void *arg)
{
    pool *p = arg;
    for (;;) {
        pthread_mutex_lock(&p->lock);
        const int i = p->next;
        const int stop = i >= p->n || i > p->failed;
        if (!stop)
            p->next++;
        pthread_mutex_unlock(&p->lock);
        if (stop)
            break;
        hda_error_clear();
        hda_warn_capture(&p->warn[i]);
        int rc = p->fn(p->data, i);
        hda_warn_capture(NULL);
        if (!rc && p->warn[i].lost)
            rc = hda_error(HDA_ENOMEM, "out of memory keeping the warnings of a parallel task");
        if (rc) {
            pthread_mutex_lock(&p->lock);
            if (i < p->failed) {
                p->failed = i;
                p->status = rc;
                snprintf(p->msg, sizeof p->msg, "%s", hda_errmsg());
            }
            pthread_mutex_unlock(&p->lock);
        }
    }
    return NULL;
}

/* Set on a pool's threads while they run tasks: a nested call runs inline. */
static _Thread_local int in_pool;

/* The loop every pool stands for, on the calling thread. */
static int run_inline(int n, hda_task_fn fn, void *data)
{
    for (int i = 0; i < n; i++) {
        int rc = fn(data, i);
        if (rc)
            return rc;
    }
    return HDA_OK;
}

static void *pool_thread(void *arg)
{
    in_pool = 1;
    return worker(arg);
}

int hda_parallel_for(int n, int jobs, hda_task_fn fn, void *data)
{
    jobs = hda_parallel_jobs(jobs);
    if (jobs > n)
        jobs = n;
    if (jobs <= 1 || in_pool)
        return run_inline(n, fn, data);
    pool p = {.n = n, .fn = fn, .data = data, .failed = n};
    pthread_t *tid = malloc((size_t)(jobs - 1) * sizeof *tid);
    p.warn = calloc((size_t)n, sizeof *p.warn);
    if (!tid || !p.warn || pthread_mutex_init(&p.lock, NULL)) {
        /* No room to run in parallel: the same loop, on this thread. */
        free(tid);
        free(p.warn);
        return run_inline(n, fn, data);
    }
    blas_single(1);
    int started = 0;
    while (started < jobs - 1 && !pthread_create(&tid[started], NULL, pool_thread, &p))
        started++;
    in_pool = 1;
    worker(&p);
    in_pool = 0;
    for (int k = 0; k < started; k++)
        pthread_join(tid[k], NULL);
    blas_single(0);
    pthread_mutex_destroy(&p.lock);
    free(tid);
    /* Tasks past the first failure would not have run: their warnings go. */
    for (int i = 0; i < n; i++) {
        if (i <= p.failed)
            hda_warn_replay(&p.warn[i]);
        else
            free(p.warn[i].text);
    }
    free(p.warn);
    if (p.failed < n)
        return hda_error(p.status, "%s", p.msg);
    return HDA_OK;
}
