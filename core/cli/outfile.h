/* Output files of the hda command, written whole or not at all and never over
 * one of the command's inputs. */
#ifndef HDA_CLI_OUTFILE_H
#define HDA_CLI_OUTFILE_H

#include <stdio.h>
#include <sys/types.h>

/* The files a command reads (its config, the shipped data, the plugins), so
 * that no output replaces one of them. */
typedef struct cli_input {
    dev_t dev;
    ino_t ino;
    char *name;
} cli_input;

typedef struct cli_inputs {
    int n, cap;
    cli_input *file;
} cli_inputs;

/* Adds file (symbolic links followed); a file that does not exist is left
 * out (reading it will fail with its own message).  Returns an hda status. */
int cli_inputs_add(cli_inputs *in, const char *file);
/* Adds every regular file of directory dir. */
int cli_inputs_add_dir(cli_inputs *in, const char *dir);
void cli_inputs_free(cli_inputs *in);
/* Returns HDA_OK, or HDA_EINPUT after recording "cannot write WHAT: it is
 * the same file as the input NAME" when path (followed through links) is
 * one of the inputs; what names the output in the message. */
int cli_inputs_refuse(const cli_inputs *in, const char *path, const char *what);

/* One output document.  Writers write to fp; nothing reaches the target
 * before cli_out_commit().  A regular file (or a name not yet taken) is
 * written to a temporary file in the same directory and renamed over the
 * target; standard output, devices and pipes get the document from memory
 * at commit. */
typedef struct cli_out {
    FILE *fp;
    char *name;   /* the path as given, for messages; NULL: standard output */
    char *target; /* the file to replace, links followed; NULL: standard output */
    char *tmp;    /* the temporary file beside it, or NULL */
    char *mem;    /* the document in memory (no temporary file) */
    size_t len;
    int fd;       /* a device or pipe opened at cli_out_open(), else -1 */
} cli_out;

/* Opens the output path ("-" or NULL: standard output), refusing one of in
 * (may be NULL).  Call it before the computation, so that an unwritable
 * path fails at once.  Returns HDA_OK, or HDA_EINPUT with a message naming
 * path and the reason.  Also clears hda_print_refused(). */
int cli_out_open(cli_out *o, const char *path, const cli_inputs *in);
/* Puts the document in place: fails with HDA_ENUMERIC and writes nothing
 * when hda_print() refused a number since cli_out_open(); otherwise
 * flushes, syncs and closes the temporary file and renames it over the
 * target (or writes the memory to standard output or the device).  Returns
 * HDA_OK or HDA_ENUMERIC with a message; either way o is released. */
int cli_out_commit(cli_out *o);
/* Drops the document and removes the temporary file; for every path out of
 * a command, harmless after cli_out_commit() or on a zeroed cli_out. */
void cli_out_abort(cli_out *o);

/* A set of files in one directory (the plots), put in place together: they
 * are drawn into a fresh temporary directory inside DIR and moved into DIR
 * only when all of them are complete.  Files of other names in DIR are never
 * touched; a directory this run created is removed again on failure. */
typedef struct cli_outdir {
    char *target;   /* DIR as given */
    char *tmp;      /* DIR/.hda-XXXXXX */
    int nmade;      /* directories created for DIR, outermost first */
    char **made;
    int nfile;      /* file names drawn into tmp */
    char **file;
    char **tmp_path;
} cli_outdir;

/* Creates DIR and its missing parents and the temporary directory inside
 * it.  Returns HDA_OK or HDA_EINPUT with a message (a file in the way, no
 * permission). */
int cli_outdir_open(cli_outdir *d, const char *dir);
/* HDA_EINPUT with a message when DIR/name is one of in (checked before
 * drawing, so that the command refuses before it computes). */
int cli_outdir_refuse(const cli_outdir *d, const char *name, const cli_inputs *in);
/* The temporary path to draw file name into; NULL (with an hda error)
 * when out of memory or when name holds a '/'. */
const char *cli_outdir_file(cli_outdir *d, const char *name);
/* Returns rc, having made the last error's message name DIR/NAME where it
 * named the temporary path of NAME (a drawing that failed). */
int cli_outdir_error(const cli_outdir *d, int rc);
/* Moves every file drawn into DIR, replacing files of the same names, after
 * checking again that none of them is an input.  Returns HDA_OK, or an hda
 * status with a message; either way d is released. */
int cli_outdir_commit(cli_outdir *d, const cli_inputs *in);
/* Removes the temporary directory with what was drawn, and the directories
 * cli_outdir_open() created when they are empty; harmless when committed. */
void cli_outdir_abort(cli_outdir *d);

/* Checks standard output once everything is written: flush, error flag and
 * close, as gnulib's close_stdout does.  Returns HDA_OK, or HDA_ENUMERIC
 * after printing "hda: cannot write standard output: REASON". */
int cli_close_stdout(void);
/* Opens /dev/null on a closed standard descriptor (0, 1 or 2), so that no
 * temporary file gets its number and receives messages meant for it; a
 * closed standard output is remembered and reported when written. */
void cli_reserve_std_fds(void);

#endif
