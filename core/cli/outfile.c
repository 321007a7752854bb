/* Output files of the hda command: each is written to a temporary file beside
 * its target and renamed into place once complete, so that a failure or an
 * interrupt never leaves half a file or replaces one the command reads. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio_ext.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "hda/hda.h"
#include "outfile.h"

/* ---- Clean-up on a fatal signal --------------------------------------------- */

/* Temporary files and directories that exist right now, so that SIGINT,
 * SIGTERM, a closed pipe or the file-size limit remove them before hda
 * dies.  A slot is filled before its count is raised and emptied (NULL)
 * when its file is gone, so the handler sees consistent entries. */
#define CLEANUP_SLOTS 512
static struct {
    const char *volatile path;
    volatile sig_atomic_t dir;
} cleanup[CLEANUP_SLOTS];
static volatile sig_atomic_t ncleanup;

static void cleanup_handler(int sig)
{
    for (int i = 0; i < ncleanup; i++)
        if (cleanup[i].path && !cleanup[i].dir)
            unlink(cleanup[i].path);
    for (int i = ncleanup; i-- > 0;)
        if (cleanup[i].path && cleanup[i].dir)
            rmdir(cleanup[i].path);
    /* SA_RESETHAND restored the default action; the signal is blocked while
     * the handler runs, so it kills hda as soon as the handler returns. */
    raise(sig);
}

/* Installs the handler for the signals that end hda, except those the
 * caller ignores (nohup, a shell's trap ''), once. */
static void cleanup_install(void)
{
    static int installed;
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGXFSZ};
    if (installed)
        return;
    installed = 1;
    for (size_t k = 0; k < sizeof sigs / sizeof *sigs; k++) {
        struct sigaction old, sa;
        if (sigaction(sigs[k], NULL, &old) != 0 || old.sa_handler == SIG_IGN)
            continue;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = cleanup_handler;
        sa.sa_flags = SA_RESETHAND;
        sigemptyset(&sa.sa_mask);
        sigaction(sigs[k], &sa, NULL);
    }
}

/* Registers path (kept alive by the caller until cleanup_forget()); returns
 * its slot, or -1 when all are taken (the normal failure paths still remove
 * the file then). */
static int cleanup_add(const char *path, int dir)
{
    cleanup_install();
    if (ncleanup >= CLEANUP_SLOTS)
        return -1;
    const int i = ncleanup;
    cleanup[i].dir = dir;
    cleanup[i].path = path;
    ncleanup = i + 1;
    return i;
}

static void cleanup_forget(const char *path)
{
    for (int i = 0; path && i < ncleanup; i++)
        if (cleanup[i].path == path)
            cleanup[i].path = NULL;
}

/* ---- Paths ------------------------------------------------------------------- */

/* "dir/name", malloc'ed; NULL when out of memory. */
static char *join(const char *dir, const char *name)
{
    char *p = NULL;
    return asprintf(&p, "%s/%s", dir, name) < 0 ? NULL : p;
}

/* The directory part of path ("." when there is none), malloc'ed. */
static char *dir_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        return strdup(".");
    if (slash == path)
        return strdup("/");
    return strndup(path, (size_t)(slash - path));
}

/* path with its symbolic links followed to the file they name, which may
 * not exist yet (writing through a link replaces the file it points to,
 * not the link); malloc'ed, NULL when out of memory. */
static char *follow_links(const char *path)
{
    char *cur = strdup(path);
    for (int hops = 0; cur && hops < 40; hops++) {
        struct stat st;
        if (lstat(cur, &st) != 0 || !S_ISLNK(st.st_mode))
            return cur;
        char link[4096];
        const ssize_t n = readlink(cur, link, sizeof link - 1);
        if (n < 0)
            return cur;
        link[n] = '\0';
        char *next;
        if (link[0] == '/') {
            next = strdup(link);
        } else {
            char *dir = dir_of(cur);
            next = dir ? join(dir, link) : NULL;
            free(dir);
        }
        free(cur);
        cur = next;
    }
    return cur; /* a loop: opening it fails with ELOOP and says so */
}

static mode_t file_mode(void)
{
    const mode_t mask = umask(0);
    umask(mask);
    return 0666 & ~mask;
}

static int out_of_memory(void)
{
    return hda_error(HDA_ENOMEM, "out of memory for an output file");
}

/* ---- Inputs ---------------------------------------------------------------- */

int cli_inputs_add(cli_inputs *in, const char *file)
{
    struct stat st;
    if (!file || stat(file, &st) != 0)
        return HDA_OK;
    if (in->n == in->cap) {
        const int cap = in->cap ? 2 * in->cap : 16;
        cli_input *f = realloc(in->file, (size_t)cap * sizeof *f);
        if (!f)
            return out_of_memory();
        in->file = f;
        in->cap = cap;
    }
    char *name = strdup(file);
    if (!name)
        return out_of_memory();
    in->file[in->n++] = (cli_input){st.st_dev, st.st_ino, name};
    return HDA_OK;
}

int cli_inputs_add_dir(cli_inputs *in, const char *dir)
{
    DIR *d = dir && *dir ? opendir(dir) : NULL;
    if (!d)
        return HDA_OK;
    int rc = HDA_OK;
    for (struct dirent *e; !rc && (e = readdir(d));) {
        if (e->d_name[0] == '.')
            continue;
        char *path = join(dir, e->d_name);
        struct stat st;
        rc = !path ? out_of_memory()
             : stat(path, &st) == 0 && S_ISREG(st.st_mode) ? cli_inputs_add(in, path)
                                                           : HDA_OK;
        free(path);
    }
    closedir(d);
    return rc;
}

void cli_inputs_free(cli_inputs *in)
{
    for (int i = 0; in && i < in->n; i++)
        free(in->file[i].name);
    if (in) {
        free(in->file);
        in->file = NULL;
        in->n = in->cap = 0;
    }
}

/* The input that st is, or NULL. */
static const cli_input *input_of(const cli_inputs *in, const struct stat *st)
{
    for (int i = 0; in && i < in->n; i++)
        if (in->file[i].dev == st->st_dev && in->file[i].ino == st->st_ino)
            return &in->file[i];
    return NULL;
}

int cli_inputs_refuse(const cli_inputs *in, const char *path, const char *what)
{
    struct stat st;
    const cli_input *f = stat(path, &st) == 0 ? input_of(in, &st) : NULL;
    if (!f)
        return HDA_OK;
    return hda_error(HDA_EINPUT, "cannot write %s: it is the same file as the input %s; "
                     "write the output elsewhere", what, f->name);
}

/* ---- One output document ----------------------------------------------------- */

/* Set when standard output was closed when hda started (cli_reserve_std_fds). */
static int stdout_was_closed;
/* Set once a failed write to standard output was reported, so that
 * cli_close_stdout() does not say it again. */
static int stdout_failure_said;

void cli_reserve_std_fds(void)
{
    for (int fd = 0; fd <= 2; fd++) {
        if (fcntl(fd, F_GETFD) != -1 || errno != EBADF)
            continue;
        const int got = open("/dev/null", fd == 0 ? O_RDONLY : O_WRONLY);
        if (got >= 0 && got != fd) {
            dup2(got, fd);
            close(got);
        }
        if (fd == 1) {
            stdout_was_closed = 1;
            /* Text written directly (--help, --version) stays in the buffer
             * until exit, where cli_close_stdout() finds it pending. */
            setvbuf(stdout, NULL, _IOFBF, 1 << 16);
        }
    }
}

/* The document goes to memory: standard output, a device or a pipe. */
static int open_memory(cli_out *o)
{
    o->fp = open_memstream(&o->mem, &o->len);
    return o->fp ? HDA_OK : out_of_memory();
}

/* A temporary file beside o->target, mode 0666 less the umask as a new file
 * gets: ".hda-NAME.XXXXXX", hidden, and named after the target so that one
 * left by `kill -9` says whose it was. */
static int open_temporary(cli_out *o)
{
    char *dir = dir_of(o->target);
    const char *base = strrchr(o->target, '/') ? strrchr(o->target, '/') + 1 : o->target;
    if (!dir || asprintf(&o->tmp, "%s/.hda-%.200s.XXXXXX", dir, base) < 0) {
        free(dir);
        o->tmp = NULL;
        return out_of_memory();
    }
    free(dir);
    const int fd = mkstemp(o->tmp);
    if (fd < 0) {
        const int e = errno;
        free(o->tmp);
        o->tmp = NULL;
        struct stat st;
        /* A file one may write in a directory one may not: say why. */
        if (stat(o->target, &st) == 0 && (e == EACCES || e == EPERM || e == EROFS)) {
            char *d = dir_of(o->target);
            int rc = hda_error(HDA_EINPUT, "cannot write %s: no temporary file can be made "
                               "beside it in %s (%s), and hda replaces a file only whole",
                               o->name, d ? d : "its directory", strerror(e));
            free(d);
            return rc;
        }
        return hda_error(HDA_EINPUT, "cannot write %s: %s", o->name, strerror(e));
    }
    cleanup_add(o->tmp, 0);
    if (fchmod(fd, file_mode()) != 0 || !(o->fp = fdopen(fd, "w"))) {
        const int e = errno;
        close(fd);
        return hda_error(HDA_EINPUT, "cannot write %s: %s", o->name, strerror(e));
    }
    return HDA_OK;
}

int cli_out_open(cli_out *o, const char *path, const cli_inputs *in)
{
    memset(o, 0, sizeof *o);
    o->fd = -1;
    hda_print_reset();
    struct stat st;
    if (!path || !strcmp(path, "-")) {
        if (fstat(1, &st) == 0 && S_ISREG(st.st_mode) && input_of(in, &st))
            return hda_error(HDA_EINPUT, "cannot write standard output: it is the same file "
                             "as the input %s; write the output elsewhere",
                             input_of(in, &st)->name);
        return open_memory(o);
    }
    int rc = HDA_OK;
    if (!*path)
        rc = hda_error(HDA_EINPUT, "cannot write '': %s", strerror(ENOENT));
    else if (!(o->name = strdup(path)) || !(o->target = follow_links(path)))
        rc = out_of_memory();
    else if ((rc = cli_inputs_refuse(in, path, path)))
        ;
    else if (stat(o->target, &st) != 0) {
        if (errno != ENOENT)
            rc = hda_error(HDA_EINPUT, "cannot write %s: %s", path, strerror(errno));
        else
            rc = open_temporary(o);
    } else if (S_ISDIR(st.st_mode)) {
        rc = hda_error(HDA_EINPUT, "cannot write %s: it is a directory", path);
    } else if (!S_ISREG(st.st_mode)) {
        /* A device or a pipe cannot be replaced: open it now, so that a
         * refusal comes before the computation, and write it at commit. */
        o->fd = open(o->target, O_WRONLY | O_NOCTTY | O_CLOEXEC);
        rc = o->fd < 0 ? hda_error(HDA_EINPUT, "cannot write %s: %s", path, strerror(errno))
                       : open_memory(o);
    } else if (access(o->target, W_OK) != 0) {
        /* Renaming over a file one may not write would bypass its mode. */
        rc = hda_error(HDA_EINPUT, "cannot write %s: %s", path, strerror(errno));
    } else {
        rc = open_temporary(o);
    }
    if (rc)
        cli_out_abort(o);
    return rc;
}

/* Writes len bytes of buf to fd; 0, or -1 with errno. */
static int write_all(int fd, const char *buf, size_t len)
{
    while (len > 0) {
        const ssize_t n = write(fd, buf, len);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            return -1;
        buf += n;
        len -= (size_t)n;
    }
    return 0;
}

/* Puts a memory document on standard output or its device. */
static int commit_memory(cli_out *o)
{
    const int failed = fclose(o->fp) != 0;
    o->fp = NULL;
    if (failed || (o->len && !o->mem))
        return out_of_memory();
    const char *what = o->name ? o->name : "standard output";
    if (o->fd >= 0) {
        int e = write_all(o->fd, o->mem, o->len) ? errno : 0;
        if (close(o->fd) != 0 && !e)
            e = errno;
        o->fd = -1;
        return e ? hda_error(HDA_ENUMERIC, "cannot write %s: %s", what, strerror(e)) : HDA_OK;
    }
    if (stdout_was_closed && o->len)
        return hda_error(HDA_ENUMERIC, "cannot write %s: %s", what, strerror(EBADF));
    errno = 0;
    if (fwrite(o->mem, 1, o->len, stdout) != o->len || fflush(stdout) != 0 || ferror(stdout)) {
        stdout_failure_said = 1;
        return hda_error(HDA_ENUMERIC, "cannot write %s: %s", what,
                         errno ? strerror(errno) : "write error");
    }
    return HDA_OK;
}

/* Flushes, syncs and closes the temporary file and renames it over the
 * target.  fsync first: a rename that reached the disk before the data
 * would leave an empty file after a crash. */
static int commit_file(cli_out *o)
{
    int e = 0;
    if (fflush(o->fp) != 0 || ferror(o->fp) || fsync(fileno(o->fp)) != 0)
        e = errno ? errno : EIO;
    if (fclose(o->fp) != 0 && !e)
        e = errno;
    o->fp = NULL;
    if (!e && rename(o->tmp, o->target) != 0)
        e = errno;
    if (e)
        return hda_error(HDA_ENUMERIC, "cannot write %s: %s", o->name, strerror(e));
    cleanup_forget(o->tmp);
    free(o->tmp);
    o->tmp = NULL;
    return HDA_OK;
}

int cli_out_commit(cli_out *o)
{
    int rc;
    if (hda_print_refused())
        rc = hda_error(HDA_ENUMERIC, "%s", hda_print_refused());
    else if (!o->fp)
        rc = hda_error(HDA_ENUMERIC, "internal error: an output committed twice");
    else
        rc = o->tmp ? commit_file(o) : commit_memory(o);
    cli_out_abort(o);
    return rc;
}

void cli_out_abort(cli_out *o)
{
    if (o->fp)
        fclose(o->fp);
    if (o->tmp) {
        unlink(o->tmp);
        cleanup_forget(o->tmp);
    }
    if (o->fd >= 0)
        close(o->fd);
    free(o->tmp);
    free(o->mem);
    free(o->name);
    free(o->target);
    memset(o, 0, sizeof *o);
    o->fd = -1;
}

/* ---- A set of files in one directory ----------------------------------------- */

/* Creates dir and its missing parents, noting each one created in d. */
static int make_dirs(cli_outdir *d, const char *dir)
{
    char *path = strdup(dir);
    if (!path)
        return out_of_memory();
    int rc = HDA_OK;
    for (char *p = path + 1; !rc; p++) {
        if (*p != '/' && *p != '\0')
            continue;
        const char keep = *p;
        *p = '\0';
        struct stat st;
        if (stat(path, &st) != 0) {
            if (mkdir(path, 0777) == 0) {
                char **made = realloc(d->made, (size_t)(d->nmade + 1) * sizeof *made);
                if (made && (made[d->nmade] = strdup(path)))
                    cleanup_add(made[d->nmade++], 1);
                if (made)
                    d->made = made;
            } else if (errno != EEXIST) {
                rc = hda_error(HDA_EINPUT, "cannot create the directory %s: %s", path,
                               strerror(errno));
            }
        } else if (!S_ISDIR(st.st_mode)) {
            rc = hda_error(HDA_EINPUT, "cannot write into %s: it is not a directory", path);
        }
        *p = keep;
        if (!keep)
            break;
    }
    free(path);
    return rc;
}

int cli_outdir_open(cli_outdir *d, const char *dir)
{
    memset(d, 0, sizeof *d);
    if (!*dir)
        return hda_error(HDA_EINPUT, "cannot write into '': %s", strerror(ENOENT));
    if (!(d->target = strdup(dir)))
        return out_of_memory();
    int rc = make_dirs(d, dir);
    if (!rc && asprintf(&d->tmp, "%s/.hda-XXXXXX", dir) < 0) {
        d->tmp = NULL;
        rc = out_of_memory();
    }
    if (!rc && !mkdtemp(d->tmp)) {
        rc = hda_error(HDA_EINPUT, "cannot write into %s: %s", dir, strerror(errno));
        free(d->tmp);
        d->tmp = NULL;
    }
    if (!rc)
        cleanup_add(d->tmp, 1);
    if (rc)
        cli_outdir_abort(d);
    return rc;
}

int cli_outdir_refuse(const cli_outdir *d, const char *name, const cli_inputs *in)
{
    char *path = join(d->target, name);
    int rc = path ? cli_inputs_refuse(in, path, path) : out_of_memory();
    free(path);
    return rc;
}

const char *cli_outdir_file(cli_outdir *d, const char *name)
{
    if (strchr(name, '/')) {
        hda_error(HDA_EINPUT, "internal error: a plot file name '%s' holds a '/'", name);
        return NULL;
    }
    char **file = realloc(d->file, (size_t)(d->nfile + 1) * sizeof *file);
    if (file)
        d->file = file;
    char **tmp = realloc(d->tmp_path, (size_t)(d->nfile + 1) * sizeof *tmp);
    if (tmp)
        d->tmp_path = tmp;
    char *path = file && tmp ? join(d->tmp, name) : NULL;
    char *copy = path ? strdup(name) : NULL;
    if (!copy) {
        free(path);
        out_of_memory();
        return NULL;
    }
    d->file[d->nfile] = copy;
    d->tmp_path[d->nfile++] = path;
    cleanup_add(path, 0);
    return path;
}

int cli_outdir_error(const cli_outdir *d, int rc)
{
    char prefix[4096];
    const char *msg = hda_errmsg();
    if (!rc || !d->tmp || snprintf(prefix, sizeof prefix, "%s/", d->tmp) >= (int)sizeof prefix)
        return rc;
    const char *at = strstr(msg, prefix);
    if (!at)
        return rc;
    char *fixed = NULL;
    if (asprintf(&fixed, "%.*s%s/%s", (int)(at - msg), msg, d->target, at + strlen(prefix)) < 0)
        return rc;
    hda_error(rc, "%s", fixed);
    free(fixed);
    return rc;
}

int cli_outdir_commit(cli_outdir *d, const cli_inputs *in)
{
    int rc = HDA_OK;
    char **final = calloc((size_t)d->nfile + 1, sizeof *final);
    if (!final)
        rc = out_of_memory();
    /* Everything that can be checked, before the first file moves. */
    for (int i = 0; !rc && i < d->nfile; i++) {
        struct stat st;
        if (!(final[i] = join(d->target, d->file[i])))
            rc = out_of_memory();
        else if ((rc = cli_inputs_refuse(in, final[i], final[i])))
            ;
        else if (lstat(final[i], &st) == 0 && S_ISDIR(st.st_mode))
            rc = hda_error(HDA_EINPUT, "cannot write %s: it is a directory", final[i]);
    }
    for (int i = 0; !rc && i < d->nfile; i++) {
        if (rename(d->tmp_path[i], final[i]) != 0)
            rc = hda_error(HDA_ENUMERIC, "cannot write %s: %s", final[i], strerror(errno));
        else
            cleanup_forget(d->tmp_path[i]);
    }
    /* Committed, the made directories are the user's now. */
    for (int i = 0; !rc && i < d->nmade; i++) {
        cleanup_forget(d->made[i]);
        free(d->made[i]);
        d->made[i] = NULL;
    }
    for (int i = 0; final && i < d->nfile; i++)
        free(final[i]);
    free(final);
    cli_outdir_abort(d);
    return rc;
}

void cli_outdir_abort(cli_outdir *d)
{
    for (int i = 0; i < d->nfile; i++) {
        unlink(d->tmp_path[i]);
        cleanup_forget(d->tmp_path[i]);
        free(d->tmp_path[i]);
        free(d->file[i]);
    }
    if (d->tmp) {
        rmdir(d->tmp);
        cleanup_forget(d->tmp);
    }
    /* Innermost first; rmdir removes only what is empty, so nothing of the
     * user's can go (a directory made here but filled meanwhile stays). */
    for (int i = d->nmade; i-- > 0;) {
        if (d->made[i])
            rmdir(d->made[i]);
        cleanup_forget(d->made[i]);
        free(d->made[i]);
    }
    free(d->made);
    free(d->file);
    free(d->tmp_path);
    free(d->tmp);
    free(d->target);
    memset(d, 0, sizeof *d);
}

/* ---- Standard output at exit ----------------------------------------------- */

int cli_close_stdout(void)
{
    const int pending = __fpending(stdout) > 0;
    const int had_error = ferror(stdout);
    errno = 0;
    if (stdout_was_closed && pending) {
        fprintf(stderr, "hda: cannot write standard output: %s\n", strerror(EBADF));
        return HDA_ENUMERIC;
    }
    const int close_failed = fclose(stdout) != 0;
    /* A closed standard output is no error when nothing was written to it. */
    if (!had_error && (!close_failed || (errno == EBADF && !pending)))
        return HDA_OK;
    if (stdout_failure_said)
        return HDA_ENUMERIC;
    fprintf(stderr, "hda: cannot write standard output: %s\n",
            errno ? strerror(errno) : "write error");
    return HDA_ENUMERIC;
}
