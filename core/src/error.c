/* The single error path of libhda: every failure records its sentence here. */
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "hda/error.h"
#include "hda/progress.h"
#include "internal.h"

static _Thread_local char last_msg[2048];
static _Thread_local int last_status;
/* Set before any worker thread exists and only read by them. */
static int verbosity;
/* Where this thread's warnings go instead of stderr (a task of the pool). */
static _Thread_local hda_warn_buf *warn_sink;
/* Who sees every warning written to stderr (hda_warn_observe), under a lock
 * because any thread may write one. */
static hda_warn_observer observer;
static void *observer_ctx;
static pthread_mutex_t observer_lock = PTHREAD_MUTEX_INITIALIZER;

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

#define WARN_PREFIX "hda: warning: "

/* Makes room for need bytes in buf; 0, or -1 with buf marked lost. */
static int buf_reserve(hda_warn_buf *buf, size_t need)
{
    if (need <= buf->cap)
        return 0;
    size_t cap = buf->cap ? 2 * buf->cap : 256;
    while (cap < need)
        cap *= 2;
    char *t = realloc(buf->text, cap);
    if (!t) {
        buf->lost = 1;
        return -1;
    }
    buf->text = t;
    buf->cap = cap;
    return 0;
}

/* Appends the line hda_warn() would print to buf; marks it lost when out
 * of memory. */
static void warn_append(hda_warn_buf *buf, const char *fmt, va_list ap)
{
    va_list aq;
    va_copy(aq, ap);
    const int n = vsnprintf(NULL, 0, fmt, aq);
    va_end(aq);
    const size_t pre = sizeof WARN_PREFIX - 1;
    if (n < 0) {
        buf->lost = 1;
        return;
    }
    if (buf_reserve(buf, buf->len + pre + (size_t)n + 2)) /* newline and NUL */
        return;
    memcpy(buf->text + buf->len, WARN_PREFIX, pre);
    vsnprintf(buf->text + buf->len + pre, (size_t)n + 1, fmt, ap);
    buf->len += pre + (size_t)n;
    buf->text[buf->len++] = '\n';
    buf->text[buf->len] = '\0';
}

void hda_warn_observe(hda_warn_observer fn, void *ctx)
{
    pthread_mutex_lock(&observer_lock);
    observer = fn;
    observer_ctx = ctx;
    pthread_mutex_unlock(&observer_lock);
}

/* Writes whole warning lines to stderr, the one place they reach it, and
 * shows them to the observer. */
static void warn_emit(const char *text, size_t len)
{
    if (!len)
        return;
    hda_progress(NULL, 0, 0); /* a progress bar makes room for the line */
    fwrite(text, 1, len, stderr);
    pthread_mutex_lock(&observer_lock);
    if (observer)
        observer(observer_ctx, text, len);
    pthread_mutex_unlock(&observer_lock);
}

void hda_warn(const char *fmt, ...)
{
    if (verbosity < 0)
        return;
    va_list ap;
    va_start(ap, fmt);
    hda_warn_buf line = {0};
    warn_append(warn_sink ? warn_sink : &line, fmt, ap);
    va_end(ap);
    warn_emit(line.text, line.len);
    free(line.text);
}

void hda_warn_capture(hda_warn_buf *buf) { warn_sink = buf; }
hda_warn_buf *hda_warn_capturing(void) { return warn_sink; }

/* warn_append()'s way for a line without the prefix. */
static void line_append(hda_warn_buf *buf, const char *line)
{
    const size_t n = strlen(line);
    if (buf_reserve(buf, buf->len + n + 2))
        return;
    memcpy(buf->text + buf->len, line, n);
    buf->len += n;
    buf->text[buf->len++] = '\n';
    buf->text[buf->len] = '\0';
}

void hda_warn_line(const char *line)
{
    hda_warn_buf one = {0};
    line_append(warn_sink ? warn_sink : &one, line);
    warn_emit(one.text, one.len);
    free(one.text);
}

void hda_warn_replay(hda_warn_buf *buf)
{
    warn_emit(buf->text, buf->len);
    free(buf->text);
    *buf = (hda_warn_buf){0};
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
