/* The single error path of libhda: every failure records its sentence here. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "hda/error.h"
#include "hda/progress.h"

static _Thread_local char last_msg[2048];
static _Thread_local int last_status;
static int verbosity;

int hda_error(int status, const char *fmt, ...)
{
    /* Formatted apart first: a caller may pass hda_errmsg() itself as an
     * argument, to put a new sentence in front of the old one. */
    char msg[sizeof last_msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    memcpy(last_msg, msg, sizeof last_msg);
    last_status = status;
    return status;
}

const char *hda_errmsg(void) { return last_msg; }
int hda_errstatus(void) { return last_status; }

void hda_error_clear(void)
{
    last_msg[0] = '\0';
    last_status = HDA_OK;
}

void hda_warn(const char *fmt, ...)
{
    if (verbosity < 0)
        return;
    hda_progress(NULL, 0, 0); /* a progress bar makes room for the line */
    va_list ap;
    va_start(ap, fmt);
    fputs("hda: warning: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

void hda_set_verbosity(int level) { verbosity = level; }
int hda_verbosity(void) { return verbosity; }

int hda_exit_status(int status)
{
    switch (status) {
    case HDA_OK: case HDA_ERULES: case HDA_EINPUT: case HDA_ENUMERIC: case HDA_EPLUGIN:
        return status;
    default:
        return HDA_ENUMERIC;
    }
}
