/* Status codes and the single error path every failure in libhda passes through. */
#ifndef HDA_ERROR_H
#define HDA_ERROR_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes double as the CLI's exit statuses (docs/user-guide.md §6),
 * except HDA_ENOMEM, which the CLI reports as a numerical failure (3). */
enum hda_status {
    HDA_OK = 0,
    HDA_ERULES = 1,   /* a verification or design found failing rules */
    HDA_EINPUT = 2,   /* bad input or usage */
    HDA_ENUMERIC = 3, /* singular, unstable, not converged */
    HDA_EPLUGIN = 4,  /* plugin load or ABI error */
    HDA_ENOMEM = 5    /* out of memory */
};

/* Records a one-sentence message for the most recent failure and returns
 * status, so callers write `return hda_error(HDA_EINPUT, "...")`.  Set a
 * breakpoint here to catch every failure.  A later call replaces the message. */
int hda_error(int status, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* The message of the last failure ("" when none); owned by libhda. */
const char *hda_errmsg(void);

/* The status of the last failure (HDA_OK when none). */
int hda_errstatus(void);

void hda_error_clear(void);

/* Prints "hda: warning: ..." on stderr unless verbosity is below 0. */
void hda_warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* Has fn(ctx, text, len) called with every warning as it is written to
 * stderr (whole "hda: warning: ..." lines with their newlines), so that a
 * report can list the warnings hda printed; fn NULL stops it.  One observer
 * per process; called under a lock, from whichever thread warns. */
typedef void (*hda_warn_observer)(void *ctx, const char *text, size_t len);
void hda_warn_observe(hda_warn_observer fn, void *ctx);

/* -1 quiet, 0 normal, 1 verbose. */
void hda_set_verbosity(int level);
int hda_verbosity(void);

/* Maps a status to the CLI's exit status. */
int hda_exit_status(int status);

#ifdef __cplusplus
}
#endif
#endif
