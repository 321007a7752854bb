/* Progress of libhda's long calls (the targets of a design, the modes of an
 * analysis), reported to a front end that may draw a bar; libhda never draws. */
#ifndef HDA_PROGRESS_H
#define HDA_PROGRESS_H

#ifdef __cplusplus
extern "C" {
#endif

/* Called with done of total steps of the task what ("design") finished;
 * done == total ends the task.  what == NULL asks the front end to take its
 * bar off the line, because a message is about to be printed there. */
typedef void (*hda_progress_fn)(void *data, const char *what, int done, int total);

/* Installs fn (NULL: none) with its data for the whole process. */
void hda_progress_set(hda_progress_fn fn, void *data);

/* Reports progress to the installed function, if any. */
void hda_progress(const char *what, int done, int total);

#ifdef __cplusplus
}
#endif
#endif
