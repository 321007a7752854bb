/* A small worker pool: n independent tasks on several threads, with the
 * result and the warnings a single-threaded loop over them would give. */
#ifndef HDA_PARALLEL_H
#define HDA_PARALLEL_H

#ifdef __cplusplus
extern "C" {
#endif

/* The most worker threads hda_parallel_for() runs (the CLI's -j bound). */
#define HDA_MAX_JOBS 256

/* The number of threads a request for jobs gives: jobs itself for 1 to
 * HDA_MAX_JOBS, the number of online processors (at least 1, at most
 * HDA_MAX_JOBS) for jobs <= 0, HDA_MAX_JOBS above it. */
int hda_parallel_jobs(int jobs);

/* A task: does item i of data and returns an hda status (HDA_OK, or the
 * status of an hda_error() it recorded). */
typedef int (*hda_task_fn)(void *data, int i);

/* Runs fn(data, i) for i = 0 .. n-1 on up to hda_parallel_jobs(jobs)
 * threads, the calling thread among them, and returns when every task that
 * was started has ended.
 *
 * Same outcome as `for (i = 0; i < n; i++) if ((rc = fn(data, i))) return rc;`:
 *   - the return value is HDA_OK, or the status of the failing task with the
 *     lowest index, and hda_errmsg() on the calling thread is that task's
 *     message; tasks of higher index may have run or not, and their results
 *     and messages are dropped;
 *   - every task below the first failing one ran exactly once;
 *   - the warnings (hda_warn) of a task run on a worker are kept per task and
 *     printed by the calling thread after the tasks, in index order, up to
 *     and including the first failing task, so that standard error reads as
 *     it does with one thread.
 * With jobs == 1, n < 2 or when called from inside a task (nested), the
 * loop above runs on the calling thread and no thread is created.  If no
 * thread can be created the calling thread does every task.  On success the
 * calling thread's hda_errmsg() is whatever the tasks left; do not rely on it.
 *
 * While more than one thread runs, OpenBLAS is held at one thread of its
 * own (hda_blas_serial_begin): each task's small LAPACK calls then run on
 * the task's thread instead of queueing for OpenBLAS's shared server.
 *
 * A task may: read anything the caller will not change until the call
 * returns; write only to its own item (its own slot of an array, its own
 * objects); call libhda's model, solver, loss-factor and material functions
 * on objects of its own (they keep no shared mutable state); record errors (hda_error and
 * its message are per thread); call hda_warn().
 * A task must not: call hda_progress() (the front end's bar is not
 * thread-safe; report progress between calls); print to stdout or stderr
 * directly (the order would depend on timing); change the verbosity, the
 * progress hook or the loaded plugins; depend on the order in which tasks
 * run or on which thread runs them. */
int hda_parallel_for(int n, int jobs, hda_task_fn fn, void *data);

/* Holds OpenBLAS, when it is the BLAS loaded, at one thread of its own
 * until the matching hda_blas_serial_end(), which restores the setting
 * found (calls nest; the setting is process-wide).  How OpenBLAS splits a
 * call among its threads changes the rounding, so a result computed with
 * it held is the same bits whatever the number of hda's own threads;
 * hda_design_run_jobs() holds it, and so does the hda command throughout.
 * Nothing happens with another BLAS. */
void hda_blas_serial_begin(void);
void hda_blas_serial_end(void);

#ifdef __cplusplus
}
#endif
#endif
