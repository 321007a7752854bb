/* The progress hook of libhda: long calls report their steps, the front end
 * that installed a function decides whether and how to show them. */
#include <stddef.h>
#include "hda/progress.h"

static hda_progress_fn progress_fn;
static void *progress_data;

/* Installs fn and data; NULL removes the hook. */
void hda_progress_set(hda_progress_fn fn, void *data)
{
    progress_fn = fn;
    progress_data = data;
}

/* Hands the report to the installed function; nothing when there is none. */
void hda_progress(const char *what, int done, int total)
{
    if (progress_fn)
        progress_fn(progress_data, what, done, total);
}
