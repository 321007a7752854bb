/* The progress bar hda draws on a terminal's standard error for the steps
 * that libhda and the commands report through hda_progress():
 * "hda design: targets [##########          ] 3/9, 4 s left". */
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"

#define BAR_WIDTH 30
/* Wide enough to blank the longest bar line. */
#define LINE_WIDTH (BAR_WIDTH + 100)

/* The one bar of the process. */
static struct {
    int shown;     /* a bar is on the line */
    char what[96]; /* its task */
    double start;  /* when the task began, s */
} bar;

/* Seconds on a clock that only moves forward. */
static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

void cli_progress_clear(void)
{
    if (!bar.shown)
        return;
    fprintf(stderr, "\r%*s\r", LINE_WIDTH, "");
    fflush(stderr);
    bar.shown = 0;
}

/* The hda_progress_fn: redraws the bar of what after done of total steps,
 * with the time left once a second has passed; the last step draws the
 * full bar and takes it off the line, so that what follows starts clean. */
static void draw(void *data, const char *what, int done, int total)
{
    (void)data;
    if (!what) {
        cli_progress_clear();
        return;
    }
    if (done <= 0 || strcmp(what, bar.what) != 0) {
        snprintf(bar.what, sizeof bar.what, "%s", what);
        bar.start = now_s();
    }
    if (total < 1)
        return;
    if (done > total)
        done = total;
    if (done < 0)
        done = 0;
    static const char hashes[] = "##############################";
    const int fill = done * BAR_WIDTH / total;
    const double elapsed = now_s() - bar.start;
    char left[40] = "";
    if (done > 0 && done < total && elapsed >= 1)
        snprintf(left, sizeof left, ", %.0f s left", elapsed * (total - done) / done);
    fprintf(stderr, "\rhda %s [%.*s%*s] %d/%d%-16s", bar.what, fill, hashes, BAR_WIDTH - fill, "",
            done, total, left);
    fflush(stderr);
    bar.shown = 1;
    if (done == total)
        cli_progress_clear();
}

void cli_progress_install(const hda_cli *cli)
{
    if (!cli->quiet && isatty(STDERR_FILENO))
        hda_progress_set(draw, NULL);
}
