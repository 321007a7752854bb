/* The worker pool hda_parallel_for(): the outcome of the one-thread loop it
 * stands for (lowest failing index, its message, the warnings in order),
 * inline runs, concurrent mode solves, and design's result for
 * any number of threads, with and without HDA_METHOD_CONCURRENT. */
#include <pthread.h>
#include <stdatomic.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "hda/hda.h"
#include "unit.h"

/* The number of threads of this process, from /proc (-1 if unreadable). */
static int thread_count(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    int n = -1;
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "Threads: %d", &n) == 1)
            break;
    if (f)
        fclose(f);
    return n;
}

/* A deterministic generator for the property tests (xorshift32). */
static unsigned next_rand(unsigned *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 17;
    *s ^= *s << 5;
    return *s;
}

/* ---- Tasks that record what happened ------------------------------------- */

#define MAXN 64

typedef struct record {
    int fail_status[MAXN]; /* 0: the task succeeds */
    int sleep_us[MAXN];
    int warnings[MAXN];    /* warnings the task prints */
    atomic_int runs[MAXN];
    pthread_t thread[MAXN];
    int threads_seen[MAXN]; /* thread_count() inside the task */
    atomic_int order;       /* tasks started so far */
    int started_as[MAXN];   /* the order task i started in */
} record;

static int record_task(void *data, int i)
{
    record *r = data;
    r->started_as[i] = atomic_fetch_add(&r->order, 1);
    atomic_fetch_add(&r->runs[i], 1);
    r->thread[i] = pthread_self();
    r->threads_seen[i] = thread_count();
    if (r->sleep_us[i])
        usleep((useconds_t)r->sleep_us[i]);
    for (int w = 0; w < r->warnings[i]; w++)
        hda_warn("task %d, warning %d of %d", i, w + 1, r->warnings[i]);
    if (r->fail_status[i])
        return hda_error(r->fail_status[i], "task %d failed with status %d", i,
                         r->fail_status[i]);
    return HDA_OK;
}

static void record_reset(record *r) { memset(r, 0, sizeof *r); }

/* Runs the pool with standard error into a temporary file; keeps the
 * status and the text written there. */
typedef struct captured {
    char text[65536];
    int rc;
} captured;

static void run_captured(captured *c, int n, int jobs, hda_task_fn fn, void *data)
{
    fflush(stderr);
    FILE *tmp = tmpfile();
    CU_ASSERT_PTR_NOT_NULL_FATAL(tmp);
    const int saved = dup(2);
    dup2(fileno(tmp), 2);
    c->rc = hda_parallel_for(n, jobs, fn, data);
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    rewind(tmp);
    size_t len = fread(c->text, 1, sizeof c->text - 1, tmp);
    c->text[len] = '\0';
    fclose(tmp);
}

/* ---- The pool ------------------------------------------------------------- */

static void test_jobs(void)
{
    const long cores = sysconf(_SC_NPROCESSORS_ONLN);
    const int want = cores < 1 ? 1 : cores > HDA_MAX_JOBS ? HDA_MAX_JOBS : (int)cores;
    CU_ASSERT_EQUAL(hda_parallel_jobs(0), want);
    CU_ASSERT_EQUAL(hda_parallel_jobs(-7), want);
    CU_ASSERT_EQUAL(hda_parallel_jobs(1), 1);
    CU_ASSERT_EQUAL(hda_parallel_jobs(3), 3);
    CU_ASSERT_EQUAL(hda_parallel_jobs(HDA_MAX_JOBS), HDA_MAX_JOBS);
    CU_ASSERT_EQUAL(hda_parallel_jobs(HDA_MAX_JOBS + 1), HDA_MAX_JOBS);
}

static void test_no_tasks(void)
{
    static record r;
    const int jobs[] = {1, 2, 8, 0};
    for (int k = 0; k < 4; k++) {
        record_reset(&r);
        hda_error(HDA_EINPUT, "left from before");
        CU_ASSERT_EQUAL(hda_parallel_for(0, jobs[k], record_task, &r), HDA_OK);
        CU_ASSERT_EQUAL(atomic_load(&r.order), 0);
        CU_ASSERT_STRING_EQUAL(hda_errmsg(), "left from before");
    }
    hda_error_clear();
}

/* jobs = 1: the plain loop on the calling thread, no thread created, in
 * order, stopping at the first failure. */
static void test_inline(void)
{
    static record r;
    record_reset(&r);
    r.fail_status[6] = HDA_ENUMERIC;
    r.fail_status[8] = HDA_EINPUT;
    const int before = thread_count();
    CU_ASSERT_EQUAL(hda_parallel_for(10, 1, record_task, &r), HDA_ENUMERIC);
    CU_ASSERT_STRING_EQUAL(hda_errmsg(), "task 6 failed with status 3");
    for (int i = 0; i < 10; i++) {
        CU_ASSERT_EQUAL(atomic_load(&r.runs[i]), i <= 6);
        if (i > 6)
            continue;
        CU_ASSERT(pthread_equal(r.thread[i], pthread_self()));
        CU_ASSERT_EQUAL(r.started_as[i], i);
        if (r.threads_seen[i] != before)
            fprintf(stderr, "  task %d saw %d threads, %d before the call\n", i,
                    r.threads_seen[i], before);
        CU_ASSERT_EQUAL(r.threads_seen[i], before);
    }
    /* n = 1 runs inline whatever jobs says */
    record_reset(&r);
    CU_ASSERT_EQUAL(hda_parallel_for(1, 8, record_task, &r), HDA_OK);
    CU_ASSERT(pthread_equal(r.thread[0], pthread_self()));
    CU_ASSERT_EQUAL(r.threads_seen[0], before);
}

/* More jobs than tasks: each task once, at most n threads in all. */
static void test_more_jobs_than_tasks(void)
{
    static record r;
    record_reset(&r);
    for (int i = 0; i < 3; i++)
        r.sleep_us[i] = 20000;
    const int before = thread_count();
    CU_ASSERT_EQUAL(hda_parallel_for(3, 16, record_task, &r), HDA_OK);
    for (int i = 0; i < 3; i++) {
        CU_ASSERT_EQUAL(atomic_load(&r.runs[i]), 1);
        /* the caller and at most n - 1 new threads */
        if (!(r.threads_seen[i] <= before + 2))
            fprintf(stderr, "  task %d saw %d threads, %d before the call, want at most %d\n", i,
                    r.threads_seen[i], before, before + 2);
        CU_ASSERT(r.threads_seen[i] <= before + 2);
    }
    CU_ASSERT_EQUAL(thread_count(), before); /* every thread joined */
}

/* The property: for random task counts, thread counts, failures, warnings
 * and durations, the pool's status, message and standard error are those of
 * the one-thread loop, and every task below the first failure ran once. */
static void test_lowest_failure_wins(void)
{
    static record r, one;
    static captured par, seq;
    int bad = 0;
    for (unsigned seed = 1; seed <= 60 && !bad; seed++) {
        unsigned s = seed * 2654435761u;
        const int n = 1 + (int)(next_rand(&s) % MAXN);
        const int jobs = 2 + (int)(next_rand(&s) % 7);
        record_reset(&r);
        for (int i = 0; i < n; i++) {
            /* about one task in eight fails, with any status 1-5 */
            r.fail_status[i] = next_rand(&s) % 8 == 0 ? 1 + (int)(next_rand(&s) % 5) : 0;
            r.sleep_us[i] = (int)(next_rand(&s) % 3000);
            r.warnings[i] = (int)(next_rand(&s) % 3);
        }
        one = r;
        int first = n;
        for (int i = n - 1; i >= 0; i--)
            if (r.fail_status[i])
                first = i;
        run_captured(&seq, n, 1, record_task, &one);
        char seq_msg[2048];
        snprintf(seq_msg, sizeof seq_msg, "%s", hda_errmsg());
        run_captured(&par, n, jobs, record_task, &r);
        const int want = first < n ? r.fail_status[first] : HDA_OK;
        int ok = par.rc == want && seq.rc == want && !strcmp(par.text, seq.text);
        if (first < n)
            ok = ok && !strcmp(hda_errmsg(), seq_msg);
        for (int i = 0; i < n; i++) {
            const int runs = atomic_load(&r.runs[i]);
            ok = ok && (i <= first ? runs == 1 : runs <= 1);
        }
        if (!ok) {
            bad = 1;
            fprintf(stderr, "  seed %u: n %d, jobs %d, first failure %d: status %d (one thread "
                    "%d, want %d), message '%s' (one thread '%s')\n  stderr:\n%s  one thread:\n%s",
                    seed, n, jobs, first, par.rc, seq.rc, want, hda_errmsg(), seq_msg, par.text,
                    seq.text);
        }
        CU_ASSERT(ok);
    }
    hda_error_clear();
}

/* Warnings are printed once, in index order, whatever order tasks end in;
 * none under verbosity -1. */
static void test_warnings_in_order(void)
{
    static record r;
    static captured c;
    record_reset(&r);
    /* task 0 ends last: its warnings still come first */
    const int us[6] = {60000, 0, 30000, 0, 10000, 0};
    for (int i = 0; i < 6; i++) {
        r.sleep_us[i] = us[i];
        r.warnings[i] = i % 2 ? 1 : 2;
    }
    run_captured(&c, 6, 3, record_task, &r);
    CU_ASSERT_EQUAL(c.rc, HDA_OK);
    char want[2048] = "";
    for (int i = 0; i < 6; i++)
        for (int w = 0; w < r.warnings[i]; w++) {
            size_t l = strlen(want);
            snprintf(want + l, sizeof want - l, "hda: warning: task %d, warning %d of %d\n", i,
                     w + 1, r.warnings[i]);
        }
    if (strcmp(c.text, want))
        fprintf(stderr, "  got:\n%s  want:\n%s", c.text, want);
    CU_ASSERT_STRING_EQUAL(c.text, want);
    record_reset(&r);
    for (int i = 0; i < 6; i++)
        r.warnings[i] = 1;
    hda_set_verbosity(-1);
    run_captured(&c, 6, 3, record_task, &r);
    hda_set_verbosity(0);
    CU_ASSERT_STRING_EQUAL(c.text, "");
}

/* A pool inside a task runs inline on that task's thread: each inner task
 * fails unless it runs on the thread of the outer task that started it. */
static _Thread_local pthread_t current_outer;

static int inner_task(void *data, int i)
{
    return pthread_equal(pthread_self(), current_outer) ? HDA_OK : HDA_ENUMERIC;
}

static int outer_task(void *data, int i)
{
    int *inner_rc = data;
    current_outer = pthread_self();
    usleep(5000);
    inner_rc[i] = hda_parallel_for(3, 4, inner_task, NULL);
    return HDA_OK;
}

static void test_nested(void)
{
    int inner_rc[4] = {-1, -1, -1, -1};
    CU_ASSERT_EQUAL(hda_parallel_for(4, 4, outer_task, inner_rc), HDA_OK);
    for (int i = 0; i < 4; i++)
        CU_ASSERT_EQUAL(inner_rc[i], HDA_OK);
}

/* ---- Mode solves under the pool -------------------------------------------- */

/* Concurrent mode solves share nothing: ARPACK, which hda_modes_solve once
 * called, kept its state in SAVE variables and gave wrong or failed results
 * here until it was serialised; its replacement runs unlocked.  Each task
 * solves a cantilever on its own mesh; the frequencies must equal those of
 * the same solves one at a time, bit for bit. */
#define NSOLVE 24
typedef struct solves {
    double f[NSOLVE][4];
    int rc[NSOLVE];
} solves;

static int solve_task(void *data, int i)
{
    solves *s = data;
    const hda_beam b = {0.2868, 0.040, 0.002, 70e9, 2700, 1e-4,
                        {HDA_BC_CLAMPED, HDA_BC_FREE}, HDA_CLAMP_BASE};
    hda_model *m = NULL;
    hda_modes *md = NULL;
    int rc = hda_model_new(&b, 293.15, &m);
    if (!rc)
        rc = hda_model_mesh(m, 60 + 10 * i);
    if (!rc)
        rc = hda_model_assemble(m);
    if (!rc)
        rc = hda_modes_solve(m, 100.0, 4, &md);
    for (int r = 0; !rc && r < 4; r++)
        s->f[i][r] = md->freq_hz[hda_modes_bending(md, r + 1)];
    s->rc[i] = rc;
    hda_modes_free(md);
    hda_model_free(m);
    return HDA_OK;
}

static void test_concurrent_modes(void)
{
    static solves one, many;
    memset(&one, 0, sizeof one);
    memset(&many, 0, sizeof many);
    /* The pool holds OpenBLAS at one thread; the serial reference too. */
    hda_blas_serial_begin();
    CU_ASSERT_EQUAL(hda_parallel_for(NSOLVE, 1, solve_task, &one), HDA_OK);
    for (int round = 0; round < 3; round++) {
        CU_ASSERT_EQUAL(hda_parallel_for(NSOLVE, 4, solve_task, &many), HDA_OK);
        int same = 1;
        for (int i = 0; i < NSOLVE; i++) {
            same = same && one.rc[i] == HDA_OK && many.rc[i] == HDA_OK;
            for (int r = 0; r < 4; r++)
                if (many.f[i][r] != one.f[i][r]) {
                    fprintf(stderr, "  round %d, mesh %d: mode %d at %.17g Hz, %.17g Hz alone\n",
                            round, 60 + 10 * i, r + 1, many.f[i][r], one.f[i][r]);
                    same = 0;
                }
        }
        CU_ASSERT(same);
    }
    hda_blas_serial_end();
}

/* ---- Design ------------------------------------------------------------------- */

static hda_plugins plugins;
static const char *design_file = "tests/cli/configs/design-cld.yaml";

/* The threads patch_check ran on, through a wrapper in the method table. */
static int (*real_check)(void *state, hda_patch *patch, const hda_model *m);
static pthread_mutex_t seen_lock = PTHREAD_MUTEX_INITIALIZER;
static pthread_t seen[64];
static int nseen, calls;

static int counting_check(void *state, hda_patch *patch, const hda_model *m)
{
    pthread_mutex_lock(&seen_lock);
    int known = 0;
    for (int k = 0; k < nseen; k++)
        known |= pthread_equal(seen[k], pthread_self());
    if (!known && nseen < 64)
        seen[nseen++] = pthread_self();
    calls++;
    pthread_mutex_unlock(&seen_lock);
    return real_check(state, patch, m);
}

/* Everything a design reports, as text: the layout as written, then each
 * target's choices and reasons. */
static char *design_text(const hda_design *d)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    fprintf(f, "%s\nevaluated %d\n", d->layout_text, d->evaluated);
    for (int t = 0; t < d->ntarget; t++) {
        const hda_target_result *tr = &d->result[t];
        fprintf(f, "mode %d chosen %d alone %.17g hybrid %.17g dropped '%s'\n", tr->mode,
                tr->chosen, tr->eta_alone, tr->eta_hybrid, tr->dropped);
        for (int k = 0; k < tr->nmethod; k++) {
            const hda_method_best *b = &tr->best[k];
            fprintf(f, "  %s ok %d evaluated %d eta %.17g span %.17g %.17g candidate %d "
                    "why '%s' placed '%s' summary '%s'\n", b->method->name, b->ok, b->evaluated,
                    b->eta, b->span[0], b->span[1], b->candidate, b->why, b->placed, b->summary);
        }
    }
    fclose(f);
    return buf;
}

static char *run_design(const hda_config *cfg, int jobs)
{
    hda_design *d = NULL;
    nseen = calls = 0;
    int rc = hda_design_run_jobs(cfg, &plugins, unit_datadir(), jobs, &d);
    if (rc)
        fprintf(stderr, "  design -j %d: %s\n", jobs, hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    char *text = design_text(d);
    hda_design_free(d);
    return text;
}

/* design_file's text with its 120-element mesh made 300, where OpenBLAS
 * left at two threads splits calls and changes the modes' last digits (see
 * parallel.c), and mode 2 its one target (12 candidates, 0.6 s). */
static hda_config *design_config(void)
{
    FILE *f = fopen(design_file, "r");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    static char text[8192];
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = '\0';
    char *mesh = strstr(text, "elements: 120"), *targets = strstr(text, "targets: [1, 2, 3]");
    CU_ASSERT_PTR_NOT_NULL_FATAL(mesh);
    CU_ASSERT_PTR_NOT_NULL_FATAL(targets);
    memcpy(mesh, "elements: 300", 13);
    memcpy(targets, "targets: [2]      ", 18);
    hda_config *cfg = NULL;
    int rc = hda_config_load_string(text, design_file, unit_datadir(), &cfg);
    if (rc)
        fprintf(stderr, "  %s\n", hda_errmsg());
    CU_ASSERT_EQUAL_FATAL(rc, HDA_OK);
    CU_ASSERT_EQUAL(cfg->mesh.elements, 300);
    return cfg;
}

static void test_design_jobs(void)
{
    hda_config *cfg = design_config();
    hda_method *cld = NULL;
    for (int i = 0; i < plugins.n; i++)
        if (!strcmp(plugins.plugin[i].method->name, "cld"))
            cld = (hda_method *)plugins.plugin[i].method; /* the host's own copy */
    CU_ASSERT_PTR_NOT_NULL_FATAL(cld);
    CU_ASSERT(cld->flags & HDA_METHOD_CONCURRENT);
    real_check = cld->patch_check;
    cld->patch_check = counting_check;

    char *one = run_design(cfg, 1);
    CU_ASSERT_EQUAL(nseen, 1);
    CU_ASSERT(pthread_equal(seen[0], pthread_self()));
    const int one_calls = calls;
    char *two = run_design(cfg, 2);
    CU_ASSERT(nseen >= 1 && nseen <= 2);
    CU_ASSERT_EQUAL(calls, one_calls);
    char *four = run_design(cfg, 4);
    CU_ASSERT(nseen >= 1 && nseen <= 4);
    if (strcmp(one, two) || strcmp(one, four))
        fprintf(stderr, "  -j 1:\n%s\n  -j 2:\n%s\n  -j 4:\n%s\n", one, two, four);
    CU_ASSERT_STRING_EQUAL(one, two);
    CU_ASSERT_STRING_EQUAL(one, four);

    /* A method that does not promise concurrency runs on the caller alone. */
    cld->flags &= ~HDA_METHOD_CONCURRENT;
    char *serial = run_design(cfg, 4);
    CU_ASSERT_EQUAL(nseen, 1);
    CU_ASSERT(pthread_equal(seen[0], pthread_self()));
    CU_ASSERT_STRING_EQUAL(one, serial);
    cld->flags |= HDA_METHOD_CONCURRENT;
    cld->patch_check = real_check;
    free(one);
    free(two);
    free(four);
    free(serial);
    hda_config_free(cfg);
}

static const unit_test tests[] = {
    {"hda_parallel_jobs: 0 and below are the processors, 256 at most", test_jobs},
    {"n = 0 runs nothing", test_no_tasks},
    {"jobs = 1 and n = 1 run inline, in order, no thread", test_inline},
    {"more jobs than tasks", test_more_jobs_than_tasks},
    {"the lowest failing task wins, as with one thread (seeded)", test_lowest_failure_wins},
    {"warnings replayed in task order", test_warnings_in_order},
    {"a pool in a task runs inline", test_nested},
    {"concurrent mode solves equal the serial ones", test_concurrent_modes},
    {"design: the same for -j 1, 2, 4; a method without the flag runs serially",
     test_design_jobs},
    {NULL, NULL}};

int main(void)
{
    const char *build = getenv("HDA_BUILD") ? getenv("HDA_BUILD") : "build";
    char dir[512];
    snprintf(dir, sizeof dir, "%s/lib/hda/plugins", build);
    if (hda_plugins_load_dirs(&plugins, dir) != HDA_OK) {
        fprintf(stderr, "test_parallel: %s\n", hda_errmsg());
        return 1;
    }
    int rc = unit_run("parallel", tests);
    hda_plugins_unload(&plugins);
    return rc;
}
