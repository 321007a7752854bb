/* What the plugin loader checks before dlopen() runs a single instruction of
 * a plugin: the file's type, who can change it, and its ELF headers and hda
 * note, read from the file as data. */
#include <dlfcn.h>
#include <elf.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "hda/error.h"
#include "plugin_check.h"

/* Real plugins have a dozen program headers and notes of a few hundred bytes;
 * the caps keep a hostile file from making the loader allocate much. */
#define MAX_PHDRS 512
#define MAX_NOTE_SEGMENT 65536

/* ---- Who may change the file ------------------------------------------- */

/* Whether st belongs to the user or root and nobody else may write to it:
 * anyone else who could would be able to run code as the user.  A sticky
 * directory (/tmp) lets others add entries but not replace the user's. */
static int trusted(const struct stat *st, int is_dir)
{
    if (st->st_uid != 0 && st->st_uid != geteuid())
        return 0;
    if (!(st->st_mode & (S_IWGRP | S_IWOTH)))
        return 1;
    return is_dir && (st->st_mode & S_ISVTX);
}

/* The sentence for an untrusted st at path.  what is the subject ("plugin
 * F", "plugin directory D"); self says that path is what it names. */
static int untrusted(const char *what, const char *path, const struct stat *st, int is_dir,
                     int self)
{
    if (st->st_uid != 0 && st->st_uid != geteuid()) {
        if (self)
            return hda_error(HDA_EPLUGIN,
                             "%s belongs to user %u, not to you or root; hda runs only code "
                             "that you or root control",
                             what, (unsigned)st->st_uid);
        return hda_error(HDA_EPLUGIN,
                         "%s lies in %s, which belongs to user %u, not to you or root; hda runs "
                         "only code that you or root control",
                         what, path, (unsigned)st->st_uid);
    }
    const char *sticky = is_dir ? ", not sticky" : "";
    unsigned mode = (unsigned)(st->st_mode & 07777);
    if (self)
        return hda_error(HDA_EPLUGIN,
                         "%s is writable by others (mode %04o%s), who could make hda run their "
                         "code as you; run chmod go-w %s",
                         what, mode, sticky, path);
    return hda_error(HDA_EPLUGIN,
                     "%s lies in %s, which is writable by others (mode %04o%s), who could make "
                     "hda run their code as you; run chmod go-w %s",
                     what, path, mode, sticky, path);
}

/* hda_plugin_check_dir() with self set when what names dir itself. */
static int check_dir_chain(const char *dir, const char *what, int self)
{
    char *real = realpath(dir, NULL);
    if (!real)
        return hda_error(HDA_EPLUGIN, "%s cannot be resolved: %s", what, strerror(errno));
    /* From the directory itself up to the root: whoever can rename any of
     * them can put other files where the user expects these. */
    int rc = HDA_OK;
    for (int first = 1;; first = 0) {
        struct stat st;
        if (stat(real, &st) != 0) {
            rc = hda_error(HDA_EPLUGIN, "%s lies in %s, which cannot be examined: %s", what,
                           real, strerror(errno));
            break;
        }
        if (!trusted(&st, 1)) {
            rc = untrusted(what, real, &st, 1, self && first);
            break;
        }
        char *slash = strrchr(real, '/');
        if (!slash || strcmp(real, "/") == 0)
            break;
        slash[slash == real ? 1 : 0] = '\0';
    }
    free(real);
    return rc;
}

int hda_plugin_check_dir(const char *dir, const char *what)
{
    return check_dir_chain(dir, what, 1);
}

/* The directory part of path ("." for a bare name) into a new string, or
 * NULL when out of memory. */
static char *dir_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        return strdup(".");
    size_t n = slash == path ? 1 : (size_t)(slash - path);
    char *d = malloc(n + 1);
    if (d) {
        memcpy(d, path, n);
        d[n] = '\0';
    }
    return d;
}

/* The directories of file as named and, when a symbolic link leads
 * elsewhere, of the file it resolves to. */
static int check_dirs_of(const char *file, const char *what)
{
    char *named = dir_of(file), *real = realpath(file, NULL);
    char *real_dir = real ? dir_of(real) : NULL;
    int rc;
    if (!named || (real && !real_dir))
        rc = hda_error(HDA_ENOMEM, "out of memory checking plugin %s", file);
    else if (!real)
        rc = hda_error(HDA_EPLUGIN, "%s cannot be resolved: %s", what, strerror(errno));
    else if ((rc = check_dir_chain(named, what, 0)) == HDA_OK) {
        char *named_real = realpath(named, NULL);
        if (!named_real || strcmp(named_real, real_dir) != 0)
            rc = check_dir_chain(real_dir, what, 0);
        free(named_real);
    }
    free(named);
    free(real);
    free(real_dir);
    return rc;
}

/* ---- The ELF file ------------------------------------------------------ */

/* Reads exactly len bytes at off; 0 on success, -1 on a short read. */
static int read_at(int fd, void *buf, size_t len, unsigned long long off)
{
    size_t got = 0;
    errno = 0;
    while (got < len) {
        ssize_t n = pread(fd, (char *)buf + got, len - got, (off_t)(off + got));
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return -1;
        got += (size_t)n;
    }
    return 0;
}

/* e_machine of libhda's own ELF image, mapped at its load base; 0 when it
 * cannot be found, and then dlopen() is left to refuse a foreign machine. */
static unsigned host_machine(void)
{
    Dl_info info;
    if (!dladdr((void *)&hda_plugin_scan_elf, &info) || !info.dli_fbase)
        return 0;
    const Elf64_Ehdr *self = info.dli_fbase;
    return memcmp(self->e_ident, ELFMAG, SELFMAG) == 0 ? self->e_machine : 0;
}

static const char *elf_type_name(unsigned type)
{
    switch (type) {
    case ET_EXEC: return "an executable";
    case ET_REL: return "an object file (.o)";
    case ET_CORE: return "a core dump";
    default: return "an ELF file of an unknown type";
    }
}

/* Whether [off, off + len) lies in a file of size bytes, without overflow. */
static int within(unsigned long long off, unsigned long long len, unsigned long long size)
{
    return off <= size && len <= size - off;
}

/* Looks for the hda note in one PT_NOTE segment's bytes.  Notes are 4-byte
 * aligned, or 8-byte in a segment aligned to 8 (GNU property notes), as the
 * dynamic linker reads them.  Returns HDA_OK, or HDA_EPLUGIN. */
static int scan_notes(const unsigned char *seg, unsigned long long len, unsigned long long align,
                      unsigned long long seg_off, const char *file, hda_plugin_decl *decl)
{
    unsigned long long pos = 0;
    while (len - pos >= 12) {
        uint32_t hdr[3];
        memcpy(hdr, seg + pos, sizeof hdr);
        unsigned long long namesz = hdr[0], descsz = hdr[1];
        unsigned long long name_off = pos + 12;
        unsigned long long desc_off = (name_off + namesz + align - 1) / align * align;
        unsigned long long next = (desc_off + descsz + align - 1) / align * align;
        if (desc_off > len || descsz > len - desc_off)
            return hda_error(HDA_EPLUGIN,
                             "plugin %s is not a loadable shared object (malformed ELF note at "
                             "byte %llu: it runs past its segment)",
                             file, seg_off + pos);
        if (namesz == sizeof HDA_NOTE_OWNER && hdr[2] == HDA_NOTE_PLUGIN &&
            memcmp(seg + name_off, HDA_NOTE_OWNER, sizeof HDA_NOTE_OWNER) == 0) {
            if (decl->found)
                return hda_error(HDA_EPLUGIN,
                                 "plugin %s declares itself twice (two hda notes); it may hold "
                                 "one HDA_PLUGIN_DECLARE line only",
                                 file);
            if (descsz < sizeof(uint32_t))
                return hda_error(HDA_EPLUGIN,
                                 "plugin %s has a malformed hda note (%llu bytes of "
                                 "description, fewer than its ABI number needs)",
                                 file, descsz);
            uint32_t abi;
            memcpy(&abi, seg + desc_off, sizeof abi);
            decl->found = 1;
            decl->abi = abi;
            /* The name is read whatever the ABI, so that a refused plugin
             * can still be matched to the method a config asks for. */
            unsigned long long room = descsz - sizeof abi;
            const char *name = (const char *)seg + desc_off + sizeof abi;
            const char *nul = memchr(name, '\0', room < HDA_NOTE_METHOD_MAX ? room : HDA_NOTE_METHOD_MAX);
            if (nul)
                memcpy(decl->method, name, (size_t)(nul - name) + 1);
        }
        if (next >= len)
            break;
        pos = next;
    }
    return HDA_OK;
}

/* The note's verdict once every segment was scanned. */
static int judge_decl(const char *file, const hda_plugin_decl *decl)
{
    if (!decl->found)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s declares no hda plugin ABI (it lacks the "
                         "HDA_PLUGIN_DECLARE line of hda/plugin.h); rebuild it with that line "
                         "beside its hda_plugin_entry",
                         file);
    if (decl->abi != HDA_ABI_VERSION)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s declares hda plugin ABI %u, this hda speaks ABI %d; %s",
                         file, decl->abi, HDA_ABI_VERSION,
                         decl->abi > HDA_ABI_VERSION
                             ? "upgrade hda or rebuild the plugin against this hda's hda/plugin.h"
                             : "rebuild it against this hda's hda/plugin.h");
    if (!decl->method[0])
        return hda_error(HDA_EPLUGIN,
                         "plugin %s has a malformed hda note: its method name is empty or "
                         "longer than %d characters",
                         file, HDA_NOTE_METHOD_MAX - 1);
    return HDA_OK;
}

/* The ELF header's checks, in the order a user would want them named. */
static int check_ehdr(const Elf64_Ehdr *eh, const char *file)
{
    if (eh->e_ident[EI_CLASS] != ELFCLASS64)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s is not a loadable shared object (%s; this hda loads 64-bit "
                         "plugins)",
                         file, eh->e_ident[EI_CLASS] == ELFCLASS32 ? "a 32-bit ELF file"
                                                                     : "an invalid ELF class");
    union {
        uint16_t u;
        unsigned char b[2];
    } order = {1};
    unsigned char host_data = order.b[0] ? ELFDATA2LSB : ELFDATA2MSB;
    if (eh->e_ident[EI_DATA] != host_data)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s is not a loadable shared object (its byte order is not "
                         "this machine's)",
                         file);
    if (eh->e_ident[EI_VERSION] != EV_CURRENT || eh->e_version != EV_CURRENT)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s is not a loadable shared object (unknown ELF version)", file);
    if (eh->e_type != ET_DYN)
        return hda_error(HDA_EPLUGIN, "plugin %s is %s, not a shared object", file,
                         elf_type_name(eh->e_type));
    unsigned machine = host_machine();
    if (machine && eh->e_machine != machine)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s is built for another processor (ELF machine %u, this hda "
                         "runs on %u)",
                         file, eh->e_machine, machine);
    if (eh->e_phentsize != sizeof(Elf64_Phdr) || eh->e_phnum == 0 || eh->e_phnum > MAX_PHDRS)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s is not a loadable shared object (malformed ELF header: %u "
                         "program headers of %u bytes)",
                         file, eh->e_phnum, eh->e_phentsize);
    return HDA_OK;
}

/* Reads one PT_NOTE segment and scans it.  Returns HDA_OK or HDA_EPLUGIN. */
static int read_note_segment(int fd, const Elf64_Phdr *ph, const char *file,
                             hda_plugin_decl *decl)
{
    if (ph->p_filesz == 0)
        return HDA_OK;
    if (ph->p_filesz > MAX_NOTE_SEGMENT)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s is not a loadable shared object (a note segment of %llu "
                         "bytes, more than the %d hda reads)",
                         file, (unsigned long long)ph->p_filesz, MAX_NOTE_SEGMENT);
    unsigned char *seg = malloc(ph->p_filesz);
    if (!seg)
        return hda_error(HDA_ENOMEM, "out of memory reading plugin %s", file);
    int rc = HDA_OK;
    if (read_at(fd, seg, ph->p_filesz, ph->p_offset) != 0)
        rc = hda_error(HDA_EPLUGIN, "plugin %s could not be read: %s", file,
                       errno ? strerror(errno) : "short read");
    else
        rc = scan_notes(seg, ph->p_filesz, ph->p_align == 8 ? 8 : 4, ph->p_offset, file, decl);
    free(seg);
    return rc;
}

int hda_plugin_scan_elf(int fd, unsigned long long size, const char *file,
                        hda_plugin_decl *decl)
{
    memset(decl, 0, sizeof *decl);
    Elf64_Ehdr eh;
    size_t head = size < sizeof eh ? (size_t)size : sizeof eh;
    memset(&eh, 0, sizeof eh);
    if (size == 0)
        return hda_error(HDA_EPLUGIN, "plugin %s is an empty file, not a shared object", file);
    if (read_at(fd, &eh, head, 0) != 0)
        return hda_error(HDA_EPLUGIN, "plugin %s could not be read: %s", file,
                         errno ? strerror(errno) : "short read");
    if (head < SELFMAG || memcmp(eh.e_ident, ELFMAG, SELFMAG) != 0)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s is not a loadable shared object (not an ELF file)", file);
    if (head < sizeof eh)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s is truncated (%llu bytes, shorter than an ELF header)", file,
                         size);
    int rc = check_ehdr(&eh, file);
    if (rc)
        return rc;
    unsigned long long ph_len = (unsigned long long)eh.e_phnum * sizeof(Elf64_Phdr);
    if (!within(eh.e_phoff, ph_len, size))
        return hda_error(HDA_EPLUGIN,
                         "plugin %s is truncated (its program headers end past its %llu bytes)",
                         file, size);
    Elf64_Phdr ph[MAX_PHDRS];
    if (read_at(fd, ph, (size_t)ph_len, eh.e_phoff) != 0)
        return hda_error(HDA_EPLUGIN, "plugin %s could not be read: %s", file,
                         errno ? strerror(errno) : "short read");
    int nload = 0, ndynamic = 0;
    for (int i = 0; i < eh.e_phnum && !rc; i++) {
        /* Every segment the dynamic linker maps or reads must lie in the
         * file: a mapping past its end would fault on first use. */
        if ((ph[i].p_type == PT_LOAD || ph[i].p_type == PT_DYNAMIC || ph[i].p_type == PT_NOTE) &&
            !within(ph[i].p_offset, ph[i].p_filesz, size))
            return hda_error(HDA_EPLUGIN,
                             "plugin %s is truncated (segment %d ends at byte %llu of a "
                             "%llu-byte file)",
                             file, i,
                             (unsigned long long)ph[i].p_offset + ph[i].p_filesz, size);
        nload += ph[i].p_type == PT_LOAD;
        ndynamic += ph[i].p_type == PT_DYNAMIC;
        if (ph[i].p_type == PT_NOTE)
            rc = read_note_segment(fd, &ph[i], file, decl);
    }
    if (rc)
        return rc;
    if (!nload || !ndynamic)
        return hda_error(HDA_EPLUGIN,
                         "plugin %s is not a loadable shared object (it has no %s segment)",
                         file, nload ? "dynamic" : "loadable");
    return judge_decl(file, decl);
}

/* ---- The whole check --------------------------------------------------- */

static const char *file_kind(mode_t mode)
{
    if (S_ISDIR(mode))
        return "a directory";
    if (S_ISFIFO(mode))
        return "a FIFO";
    if (S_ISCHR(mode) || S_ISBLK(mode))
        return "a device";
    if (S_ISSOCK(mode))
        return "a socket";
    return "not a regular file";
}

int hda_plugin_check_file(const char *file, hda_plugin_decl *decl)
{
    memset(decl, 0, sizeof *decl);
    /* stat() first, so that a FIFO or a device is never opened at all; the
     * open below is non-blocking in case one is swapped in meanwhile. */
    struct stat st, fst;
    if (stat(file, &st) != 0) {
        if (errno == ENOENT)
            return hda_error(HDA_EPLUGIN, "plugin %s does not exist", file);
        return hda_error(HDA_EPLUGIN, "plugin %s cannot be opened: %s", file, strerror(errno));
    }
    if (!S_ISREG(st.st_mode))
        return hda_error(HDA_EPLUGIN, "plugin %s is %s, not a shared object", file,
                         file_kind(st.st_mode));
    int fd = open(file, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0)
        return hda_error(HDA_EPLUGIN, "plugin %s cannot be opened: %s", file, strerror(errno));
    int rc = HDA_OK;
    char what[600];
    snprintf(what, sizeof what, "plugin %s", file);
    if (fstat(fd, &fst) != 0)
        rc = hda_error(HDA_EPLUGIN, "plugin %s cannot be examined: %s", file, strerror(errno));
    else if (!S_ISREG(fst.st_mode) || fst.st_dev != st.st_dev || fst.st_ino != st.st_ino)
        rc = hda_error(HDA_EPLUGIN, "plugin %s changed while it was being opened", file);
    else if (!trusted(&fst, 0))
        rc = untrusted(what, file, &fst, 0, 1);
    else if ((rc = check_dirs_of(file, what)) == HDA_OK)
        rc = hda_plugin_scan_elf(fd, (unsigned long long)fst.st_size, file, decl);
    close(fd);
    return rc;
}
