/* Located YAML nodes over libyaml's document API: loading with syntax errors
 * that name file:line:column, key paths, and typed getters whose messages
 * point at the offending key. */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml.h>
#include "hda/config.h"
#include "hda/error.h"
#include "internal.h"

struct hda_doc {
    yaml_document_t doc;
    char *file; /* name used in messages */
    char *text; /* the source as loaded, NUL-terminated, for hda_doc_source() */
    size_t len;
    int utf8;   /* the source is UTF-8, so marks map onto its bytes */
};

/* Deeper nesting than this is refused, so walks cannot exhaust the stack. */
#define MAX_DEPTH 64

/* ---- Small helpers ---------------------------------------------------- */

/* The libyaml node behind n, or NULL when n is absent or invalid. */
static const yaml_node_t *ynode(hda_node n)
{
    if (!n.doc || n.id <= 0)
        return NULL;
    const yaml_document_t *d = &n.doc->doc;
    if (n.id > d->nodes.top - d->nodes.start)
        return NULL;
    return &d->nodes.start[n.id - 1];
}

/* A node of doc with the given id and path (truncated to fit). */
static hda_node make_node(const hda_doc *doc, int id, const char *path)
{
    hda_node n = {doc, id, ""};
    if (snprintf(n.path, sizeof n.path, "%s", path) >= (int)sizeof n.path)
        n.path[sizeof n.path - 1] = '\0';
    return n;
}

/* The node id under key of a mapping, with path parent.key. */
static hda_node child_key(hda_node parent, int id, const char *key)
{
    hda_node n = {parent.doc, id, ""};
    int w = parent.path[0] ? snprintf(n.path, sizeof n.path, "%s.%s", parent.path, key)
                           : snprintf(n.path, sizeof n.path, "%s", key);
    if (w < 0 || w >= (int)sizeof n.path)
        n.path[sizeof n.path - 1] = '\0';
    return n;
}

/* The node id at index i of a sequence, with path parent[i]. */
static hda_node child_index(hda_node parent, int id, int i)
{
    hda_node n = {parent.doc, id, ""};
    int w = snprintf(n.path, sizeof n.path, "%s[%d]", parent.path, i);
    if (w < 0 || w >= (int)sizeof n.path)
        n.path[sizeof n.path - 1] = '\0';
    return n;
}

/* The NUL-terminated text of scalar y, owned by its document. */
static const char *scalar_text(const yaml_node_t *y)
{
    return (const char *)y->data.scalar.value;
}

/* Whether y is a plain scalar YAML reads as null ("key:" with no value). */
static int is_null(const yaml_node_t *y)
{
    if (y->type != YAML_SCALAR_NODE || y->data.scalar.style != YAML_PLAIN_SCALAR_STYLE)
        return 0;
    const char *s = scalar_text(y);
    return !*s || !strcmp(s, "~") || !strcmp(s, "null") || !strcmp(s, "Null") ||
           !strcmp(s, "NULL");
}

/* Describes what n holds, for "expected X, got Y" messages; the text lives
 * in buf. */
static const char *describe(hda_node n, char *buf, size_t len)
{
    const yaml_node_t *y = ynode(n);
    if (!y || is_null(y))
        return "nothing";
    if (y->type == YAML_MAPPING_NODE)
        return "a mapping";
    if (y->type == YAML_SEQUENCE_NODE)
        return "a sequence";
    snprintf(buf, len, "'%.60s%s'", scalar_text(y), strlen(scalar_text(y)) > 60 ? "..." : "");
    return buf;
}

/* ---- Loading ---------------------------------------------------------- */

/* Line and column (1-based) of byte offset off in text. */
static void offset_position(const char *text, size_t len, size_t off, int *line, int *col)
{
    *line = 1;
    *col = 1;
    for (size_t i = 0; i < off && i < len; i++) {
        if (text[i] == '\n') {
            (*line)++;
            *col = 1;
        } else {
            (*col)++;
        }
    }
}

/* Records the parser's error as "file:line:col: YAML syntax error: ...";
 * returns HDA_EINPUT (HDA_ENOMEM when libyaml ran out of memory). */
static int syntax_error(const yaml_parser_t *p, const char *name, const char *text, size_t len)
{
    int line, col;
    if (p->error == YAML_MEMORY_ERROR)
        return hda_error(HDA_ENOMEM, "%s: out of memory while reading YAML", name);
    if (p->error == YAML_READER_ERROR) {
        offset_position(text, len, p->problem_offset, &line, &col);
    } else {
        line = (int)p->problem_mark.line + 1;
        col = (int)p->problem_mark.column + 1;
    }
    /* UTF-16 without a byte-order mark reads as UTF-8 with NUL bytes. */
    const int nul = p->error == YAML_READER_ERROR && p->problem_value == 0 &&
                    p->problem_offset < len && text[p->problem_offset] == '\0';
    return hda_error(HDA_EINPUT, "%s:%d:%d: YAML syntax error: %s%s%s%s", name, line, col,
                     p->problem ? p->problem : "unreadable input", p->context ? " " : "",
                     p->context ? p->context : "",
                     nul ? " (a NUL byte: hda reads UTF-8 only, and this may be UTF-16)" : "");
}

/* Fails unless y carries no tag but the one libyaml gives an untagged node
 * of its kind, or one of the YAML core schema's scalar tags (!!int and the
 * like, which say nothing hda does not infer).  Any other tag (!evil,
 * !!binary) would be silently ignored, so it is refused. */
static int check_tag(hda_node n, const yaml_node_t *y)
{
    static const char *const scalar_tags[] = {YAML_STR_TAG, YAML_INT_TAG, YAML_FLOAT_TAG,
                                              YAML_BOOL_TAG, YAML_NULL_TAG, NULL};
    const char *tag = (const char *)y->tag;
    if (!tag)
        return HDA_OK;
    if (y->type == YAML_SCALAR_NODE) {
        for (int i = 0; scalar_tags[i]; i++)
            if (!strcmp(tag, scalar_tags[i]))
                return HDA_OK;
    } else if (!strcmp(tag, y->type == YAML_SEQUENCE_NODE ? YAML_SEQ_TAG : YAML_MAP_TAG)) {
        return HDA_OK;
    }
    /* Shown as written: !local, !!core, or verbatim !<uri>. */
    static const char core[] = "tag:yaml.org,2002:";
    const int is_core = !strncmp(tag, core, sizeof core - 1), local = tag[0] == '!';
    return hda_node_error(n, "YAML tag '%s%.60s%s' is not allowed: a config is plain YAML "
                          "without tags", is_core ? "!!" : local ? "" : "!<",
                          is_core ? tag + sizeof core - 1 : tag, is_core || local ? "" : ">");
}

/* A mapping key's text and the index of its pair, for finding duplicates. */
typedef struct key_ref {
    const char *text;
    int index;
} key_ref;

static int key_ref_order(const void *a, const void *b)
{
    const key_ref *x = a, *y = b;
    int c = strcmp(x->text, y->text);
    return c ? c : (x->index > y->index) - (x->index < y->index);
}

/* For each pair of mapping y, the index of the first earlier pair with the
 * same scalar key, or -1, into the new array *first (the caller frees it).
 * Sorting the keys keeps this O(k log k): comparing every pair with every
 * earlier one took a minute for a 1 MiB mapping.  Returns HDA_OK or
 * HDA_ENOMEM. */
static int earlier_duplicates(const hda_doc *doc, const yaml_node_t *y, int **first)
{
    const int k = (int)(y->data.mapping.pairs.top - y->data.mapping.pairs.start);
    int *f = malloc(((size_t)k + 1) * sizeof *f);
    key_ref *ref = malloc(((size_t)k + 1) * sizeof *ref);
    if (!f || !ref) {
        free(f);
        free(ref);
        return hda_error(HDA_ENOMEM, "out of memory checking the keys of a mapping");
    }
    int n = 0;
    for (int i = 0; i < k; i++) {
        f[i] = -1;
        const yaml_node_t *key = ynode((hda_node){doc, y->data.mapping.pairs.start[i].key, ""});
        if (key && key->type == YAML_SCALAR_NODE)
            ref[n++] = (key_ref){scalar_text(key), i};
    }
    qsort(ref, (size_t)n, sizeof *ref, key_ref_order);
    for (int i = 1, head = 0; i < n; i++) {
        if (strcmp(ref[i].text, ref[head].text))
            head = i;
        else
            f[ref[i].index] = ref[head].index;
    }
    free(ref);
    *first = f;
    return HDA_OK;
}

/* Checks a mapping's pairs in order: plain-text keys without NUL or tags,
 * no key twice, then each value (see check_tree()). */
static int check_pairs(hda_node n, const yaml_node_t *y, unsigned char *seen, int depth);

/* Checks what libyaml accepts but a config must not contain: duplicate keys,
 * keys that are not scalars, NUL characters in text, tags, and absurd
 * nesting.  seen marks mapping/sequence nodes by walk state (aliases may
 * share a node or, refused here, nest one inside itself).  Returns HDA_OK or
 * HDA_EINPUT via hda_node_error(). */
static int check_tree(hda_node n, unsigned char *seen, int depth)
{
    const yaml_node_t *y = ynode(n);
    if (!y)
        return HDA_OK;
    int rc = check_tag(n, y);
    if (rc)
        return rc;
    if (y->type == YAML_SCALAR_NODE) {
        if (strlen(scalar_text(y)) != y->data.scalar.length)
            return hda_node_error(n, "text contains a NUL character");
        return HDA_OK;
    }
    /* 1: being walked (meeting it again means an alias refers to its own
     * ancestor, which would send every later walk round in circles); 2: done. */
    if (seen[n.id] == 1)
        return hda_node_error(n, "an alias refers to a node that contains it");
    if (seen[n.id] == 2)
        return HDA_OK;
    seen[n.id] = 1;
    if (depth >= MAX_DEPTH)
        return hda_node_error(n, "nested more than %d levels deep", MAX_DEPTH);

    if (y->type == YAML_SEQUENCE_NODE) {
        int i = 0;
        for (const yaml_node_item_t *it = y->data.sequence.items.start;
             it < y->data.sequence.items.top; it++, i++) {
            if ((rc = check_tree(child_index(n, *it, i), seen, depth + 1)))
                return rc;
        }
    } else if ((rc = check_pairs(n, y, seen, depth))) {
        return rc;
    }
    seen[n.id] = 2;
    return HDA_OK;
}

static int check_pairs(hda_node n, const yaml_node_t *y, unsigned char *seen, int depth)
{
    int *first = NULL;
    int rc = earlier_duplicates(n.doc, y, &first);
    if (rc)
        return rc;
    const yaml_node_pair_t *pairs = y->data.mapping.pairs.start;
    const int count = (int)(y->data.mapping.pairs.top - pairs);
    for (int i = 0; i < count && !rc; i++) {
        const yaml_node_t *k = ynode((hda_node){n.doc, pairs[i].key, ""});
        if (!k || k->type != YAML_SCALAR_NODE) {
            hda_node kn = make_node(n.doc, pairs[i].key, n.path);
            rc = hda_node_error(kn, "a mapping key must be plain text, not %s",
                                k && k->type == YAML_MAPPING_NODE ? "a mapping" : "a sequence");
            break;
        }
        hda_node kn = child_key(n, pairs[i].key, scalar_text(k));
        if (strlen(scalar_text(k)) != k->data.scalar.length)
            rc = hda_node_error(kn, "key contains a NUL character");
        else if (!(rc = check_tag(kn, k)) && first[i] >= 0)
            rc = hda_node_error(kn, "duplicate key '%s' (first given at line %d)",
                                scalar_text(k),
                                (int)ynode((hda_node){n.doc, pairs[first[i]].key, ""})
                                        ->start_mark.line + 1);
        if (!rc)
            rc = check_tree(child_key(n, pairs[i].value, scalar_text(k)), seen, depth + 1);
    }
    free(first);
    return rc;
}

/* Refuses flow collections nested deeper than MAX_DEPTH from the event
 * stream, before the document is composed: libyaml's scanner does work in
 * proportion to the flow depth for every token, so "[[[[..." 40,000 deep
 * (80 kB) took 27 s to load.  Syntax errors are left to the loader.
 * Returns HDA_OK, HDA_EINPUT or HDA_ENOMEM. */
static int check_flow_depth(const char *text, size_t len, const char *name)
{
    yaml_parser_t parser;
    if (!yaml_parser_initialize(&parser))
        return hda_error(HDA_ENOMEM, "%s: out of memory", name);
    yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
    int depth = 0, rc = HDA_OK;
    yaml_event_t ev;
    while (!rc && yaml_parser_parse(&parser, &ev)) {
        const yaml_event_type_t type = ev.type;
        if (type == YAML_SEQUENCE_START_EVENT || type == YAML_MAPPING_START_EVENT) {
            if (++depth > MAX_DEPTH)
                rc = hda_error(HDA_EINPUT, "%s:%d:%d: nested more than %d levels deep", name,
                               (int)ev.start_mark.line + 1, (int)ev.start_mark.column + 1,
                               MAX_DEPTH);
        } else if (type == YAML_SEQUENCE_END_EVENT || type == YAML_MAPPING_END_EVENT) {
            depth--;
        }
        yaml_event_delete(&ev);
        if (type == YAML_STREAM_END_EVENT)
            break;
    }
    yaml_parser_delete(&parser);
    return rc;
}

/* Parses len bytes of text into a new document named name.  Returns HDA_OK
 * and *out (freed by the caller with hda_doc_free()), or an error with
 * *out untouched. */
static int load_text(const char *text, size_t len, const char *name, hda_doc **out)
{
    /* libyaml reads UTF-16 after a byte-order mark, as YAML 1.1 allows; a
     * config is UTF-8 (its byte ranges are rewritten by hda sweep). */
    const unsigned char *t = (const unsigned char *)text;
    if (len >= 2 && ((t[0] == 0xFF && t[1] == 0xFE) || (t[0] == 0xFE && t[1] == 0xFF)))
        return hda_error(HDA_EINPUT, "%s:1:1: the file starts with a UTF-16 byte-order mark; "
                         "hda reads UTF-8 only: convert it, e.g. with 'iconv -f UTF-16 -t "
                         "UTF-8'", name);
    int depth_rc = check_flow_depth(text, len, name);
    if (depth_rc)
        return depth_rc;
    yaml_parser_t parser;
    hda_doc *doc = calloc(1, sizeof *doc);
    if (!doc || !(doc->file = strdup(name))) {
        free(doc);
        return hda_error(HDA_ENOMEM, "%s: out of memory", name);
    }
    if (!yaml_parser_initialize(&parser)) {
        free(doc->file);
        free(doc);
        return hda_error(HDA_ENOMEM, "%s: out of memory", name);
    }
    yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
    if (!yaml_parser_load(&parser, &doc->doc)) {
        /* libyaml has already released the partial document. */
        int rc = syntax_error(&parser, name, text, len);
        yaml_parser_delete(&parser);
        free(doc->file);
        free(doc);
        return rc;
    }
    doc->utf8 = parser.encoding == YAML_UTF8_ENCODING;

    /* A second document in the stream would be silently ignored: refuse it. */
    int rc = HDA_OK;
    if (yaml_document_get_root_node(&doc->doc)) {
        yaml_document_t next;
        if (!yaml_parser_load(&parser, &next)) {
            rc = syntax_error(&parser, name, text, len);
        } else {
            yaml_node_t *root = yaml_document_get_root_node(&next);
            if (root)
                rc = hda_error(HDA_EINPUT, "%s:%d:%d: a second YAML document starts here; "
                               "a config holds one", name, (int)root->start_mark.line + 1,
                               (int)root->start_mark.column + 1);
            yaml_document_delete(&next);
        }
    }
    yaml_parser_delete(&parser);

    /* A copy of the source, for commands that rewrite part of it. */
    if (rc == HDA_OK) {
        if ((doc->text = malloc(len + 1))) {
            memcpy(doc->text, text, len);
            doc->text[len] = '\0';
            doc->len = len;
        } else {
            rc = hda_error(HDA_ENOMEM, "%s: out of memory", name);
        }
    }
    if (rc == HDA_OK) {
        size_t nnodes = (size_t)(doc->doc.nodes.top - doc->doc.nodes.start);
        unsigned char *seen = calloc(nnodes + 1, 1);
        if (!seen)
            rc = hda_error(HDA_ENOMEM, "%s: out of memory", name);
        else
            rc = check_tree(hda_doc_root(doc), seen, 0);
        free(seen);
    }
    if (rc) {
        hda_doc_free(doc);
        return rc;
    }
    *out = doc;
    return HDA_OK;
}

/* What a file that is not a regular one is, for "cannot read" messages;
 * what names the file expected ("config file"), for a directory. */
static const char *file_kind(mode_t mode, const char *what, char *buf, size_t len)
{
    if (S_ISDIR(mode)) {
        snprintf(buf, len, "is a directory, expected a %s", what);
        return buf;
    }
    if (S_ISFIFO(mode))
        return "is a named pipe (FIFO), expected a regular file (read a pipe as '-', "
               "standard input)";
    if (S_ISCHR(mode))
        return "is a character device, expected a regular file";
    if (S_ISBLK(mode))
        return "is a block device, expected a regular file";
    if (S_ISSOCK(mode))
        return "is a socket, expected a regular file";
    return "is not a regular file";
}

/* Reads fd to its end into a new NUL-terminated buffer *text (the caller
 * frees it) of *len bytes, refusing more than HDA_MAX_INPUT_BYTES: standard
 * input may be endless (/dev/zero), so the bound is kept while reading.
 * name is for messages.  Returns HDA_OK, HDA_EINPUT or HDA_ENOMEM. */
static int read_bounded(int fd, const char *name, const char *what, char **text, size_t *len)
{
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap + 1);
    if (!buf)
        return hda_error(HDA_ENOMEM, "out of memory reading '%s'", name);
    for (;;) {
        if (n == cap) {
            size_t grown = cap * 2 > HDA_MAX_INPUT_BYTES + 1 ? HDA_MAX_INPUT_BYTES + 1 : cap * 2;
            char *bigger = realloc(buf, grown + 1);
            if (!bigger) {
                free(buf);
                return hda_error(HDA_ENOMEM, "out of memory reading '%s'", name);
            }
            buf = bigger;
            cap = grown;
        }
        ssize_t got = read(fd, buf + n, cap - n);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0) {
            int e = errno;
            free(buf);
            if (e == EISDIR)
                return hda_error(HDA_EINPUT, "cannot read '%s': is a directory, expected a %s",
                                 name, what);
            return hda_error(HDA_EINPUT, "cannot read '%s': %s", name, strerror(e));
        }
        if (got == 0)
            break;
        n += (size_t)got;
        if (n > HDA_MAX_INPUT_BYTES) {
            free(buf);
            return hda_error(HDA_EINPUT, "cannot read '%s': it holds more than %d KiB, the "
                             "most hda reads of one file (docs/user-guide.md, \"Limits and "
                             "bad input\")", name, HDA_MAX_INPUT_BYTES / 1024);
        }
    }
    buf[n] = '\0';
    *text = buf;
    *len = n;
    return HDA_OK;
}

/* Reads file, or standard input when file is "-" (named "<stdin>" in
 * messages), into a new NUL-terminated buffer *text (the caller frees it)
 * of *len bytes; what names the expected content ("config file") for
 * messages.  Only regular files are opened: a FIFO would block and a device
 * never end.  Returns HDA_OK; HDA_EINPUT when the file cannot be read or is
 * larger than HDA_MAX_INPUT_BYTES; HDA_ENOMEM. */
int hda_read_input(const char *file, const char *what, char **text, size_t *len)
{
    const int is_stdin = !strcmp(file, "-");
    const char *name = is_stdin ? "<stdin>" : file;
    char kind[96];
    /* O_NONBLOCK: opening a FIFO without a writer returns at once, so that
     * fstat() below can refuse it. */
    int fd = is_stdin ? STDIN_FILENO : open(file, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return hda_error(HDA_EINPUT, "cannot open '%s': %s", file, strerror(errno));
    struct stat st;
    int rc = HDA_OK;
    if (fstat(fd, &st) != 0)
        rc = hda_error(HDA_EINPUT, "cannot read '%s': %s", name, strerror(errno));
    else if ((is_stdin && S_ISDIR(st.st_mode)) || (!is_stdin && !S_ISREG(st.st_mode)))
        rc = hda_error(HDA_EINPUT, "cannot read '%s': %s", name,
                       file_kind(st.st_mode, what, kind, sizeof kind));
    else if (S_ISREG(st.st_mode) && st.st_size > HDA_MAX_INPUT_BYTES)
        rc = hda_error(HDA_EINPUT, "cannot read '%s': it holds %.1f MiB, more than the %d "
                       "KiB hda reads of one file (docs/user-guide.md, \"Limits and bad "
                       "input\")", name, (double)st.st_size / (1024.0 * 1024.0),
                       HDA_MAX_INPUT_BYTES / 1024);
    if (!rc)
        rc = read_bounded(fd, name, what, text, len);
    if (!is_stdin)
        close(fd);
    return rc;
}

/* Loads and checks file, or standard input when file is "-" (see
 * hda_read_input()).  Returns HDA_OK and *out, which the caller frees with
 * hda_doc_free(); HDA_EINPUT when the file cannot be read, is larger than
 * HDA_MAX_INPUT_BYTES or is not valid YAML (message "file:line:col: YAML
 * syntax error: ..."). */
int hda_doc_load(const char *file, hda_doc **out)
{
    char *text = NULL;
    size_t len = 0;
    int rc = hda_read_input(file, "config file", &text, &len);
    if (rc)
        return rc;
    rc = load_text(text, len, !strcmp(file, "-") ? "<stdin>" : file, out);
    free(text);
    return rc;
}

/* Same as hda_doc_load() from text in memory; name is used in messages.
 * The text is not referenced after the call returns. */
int hda_doc_load_string(const char *text, const char *name, hda_doc **out)
{
    return load_text(text ? text : "", text ? strlen(text) : 0, name ? name : "<string>", out);
}

/* Frees doc and everything it owns; NULL is allowed. */
void hda_doc_free(hda_doc *doc)
{
    if (!doc)
        return;
    yaml_document_delete(&doc->doc);
    free(doc->file);
    free(doc->text);
    free(doc);
}

/* The name doc was loaded under; owned by doc. */
const char *hda_doc_file(const hda_doc *doc)
{
    return doc ? doc->file : "";
}

/* The source text doc was loaded from (NUL-terminated, owned by doc) and
 * its length in bytes into *len when len is not NULL; "" for NULL. */
const char *hda_doc_source(const hda_doc *doc, size_t *len)
{
    if (len)
        *len = doc && doc->text ? doc->len : 0;
    return doc && doc->text ? doc->text : "";
}

/* The byte offset in doc's source of libyaml's mark index, which counts
 * characters (a CR LF pair as two) from after any byte-order mark. */
static size_t mark_offset(const hda_doc *doc, size_t index)
{
    const unsigned char *t = (const unsigned char *)doc->text;
    size_t off = doc->len >= 3 && t[0] == 0xEF && t[1] == 0xBB && t[2] == 0xBF ? 3 : 0;
    for (size_t k = 0; k < index && off < doc->len; k++) {
        off++;
        while (off < doc->len && (t[off] & 0xC0) == 0x80)
            off++; /* continuation bytes of a multi-byte character */
    }
    return off;
}

/* The mark index just after y's last character: a block collection's own
 * end mark lies at the next token, past blank lines and comments, so its
 * end is that of its last item instead. */
static size_t node_end_index(const hda_doc *doc, const yaml_node_t *y, int depth)
{
    const yaml_node_t *last = NULL;
    if (depth < MAX_DEPTH && y->type == YAML_SEQUENCE_NODE &&
        y->data.sequence.style == YAML_BLOCK_SEQUENCE_STYLE &&
        y->data.sequence.items.top > y->data.sequence.items.start)
        last = ynode((hda_node){doc, y->data.sequence.items.top[-1], ""});
    else if (depth < MAX_DEPTH && y->type == YAML_MAPPING_NODE &&
             y->data.mapping.style == YAML_BLOCK_MAPPING_STYLE &&
             y->data.mapping.pairs.top > y->data.mapping.pairs.start)
        last = ynode((hda_node){doc, y->data.mapping.pairs.top[-1].value, ""});
    if (!last)
        return y->end_mark.index;
    size_t end = node_end_index(doc, last, depth + 1);
    /* The value of "key:" with nothing after it is empty where the key ends. */
    return end > y->start_mark.index ? end : y->end_mark.index;
}

/* Byte range [*start, *end) of n's text in hda_doc_source(): a scalar
 * with its quotes, a flow collection with its brackets, a block collection
 * from its first item to the end of its last (no trailing blank lines or
 * comments).  Returns HDA_OK, or HDA_EINPUT when n is absent or the source
 * is not UTF-8. */
int hda_node_source_range(hda_node n, size_t *start, size_t *end)
{
    const yaml_node_t *y = ynode(n);
    if (!y)
        return hda_node_error(n, "not in the config, so it has no text to replace");
    if (!n.doc->text || !n.doc->utf8)
        return hda_error(HDA_EINPUT, "%s: the source is not UTF-8, so it cannot be rewritten",
                         hda_doc_file(n.doc));
    size_t a = mark_offset(n.doc, y->start_mark.index);
    size_t b = mark_offset(n.doc, node_end_index(n.doc, y, 0));
    if (b < a)
        b = a;
    *start = a;
    *end = b;
    return HDA_OK;
}

/* ---- Navigation ------------------------------------------------------- */

/* The root node (path ""), absent for an empty document. */
hda_node hda_doc_root(const hda_doc *doc)
{
    int has = doc && doc->doc.nodes.top > doc->doc.nodes.start;
    return make_node(doc, has ? 1 : 0, "");
}

/* The kind of n; HDA_NODE_NONE when absent. */
hda_node_kind hda_node_kind_of(hda_node n)
{
    const yaml_node_t *y = ynode(n);
    if (!y)
        return HDA_NODE_NONE;
    switch (y->type) {
    case YAML_SCALAR_NODE: return HDA_NODE_SCALAR;
    case YAML_SEQUENCE_NODE: return HDA_NODE_SEQ;
    case YAML_MAPPING_NODE: return HDA_NODE_MAP;
    default: return HDA_NODE_NONE;
    }
}

/* 1 when n refers to a node of its document, else 0. */
int hda_node_present(hda_node n)
{
    return ynode(n) != NULL;
}

/* The 1-based line of n, 0 when absent. */
int hda_node_line(hda_node n)
{
    const yaml_node_t *y = ynode(n);
    return y ? (int)y->start_mark.line + 1 : 0;
}

/* The 1-based column of n, 0 when absent. */
int hda_node_column(hda_node n)
{
    const yaml_node_t *y = ynode(n);
    return y ? (int)y->start_mark.column + 1 : 0;
}

/* The value under key in mapping map; an absent node (with the path it
 * would have) when the key is missing or map is not a mapping. */
hda_node hda_node_get(hda_node map, const char *key)
{
    const yaml_node_t *y = ynode(map);
    if (y && y->type == YAML_MAPPING_NODE && key) {
        for (const yaml_node_pair_t *p = y->data.mapping.pairs.start;
             p < y->data.mapping.pairs.top; p++) {
            const yaml_node_t *k = ynode((hda_node){map.doc, p->key, ""});
            if (k && k->type == YAML_SCALAR_NODE && strcmp(scalar_text(k), key) == 0)
                return child_key(map, p->value, key);
        }
    }
    return child_key(map, 0, key ? key : "?");
}

/* Items of a sequence or pairs of a mapping; 0 for anything else. */
int hda_node_len(hda_node n)
{
    const yaml_node_t *y = ynode(n);
    if (!y)
        return 0;
    if (y->type == YAML_SEQUENCE_NODE)
        return (int)(y->data.sequence.items.top - y->data.sequence.items.start);
    if (y->type == YAML_MAPPING_NODE)
        return (int)(y->data.mapping.pairs.top - y->data.mapping.pairs.start);
    return 0;
}

/* Item i of a sequence (path seq[i]); absent when out of range. */
hda_node hda_node_at(hda_node seq, int i)
{
    const yaml_node_t *y = ynode(seq);
    if (y && y->type == YAML_SEQUENCE_NODE && i >= 0 && i < hda_node_len(seq))
        return child_index(seq, y->data.sequence.items.start[i], i);
    return child_index(seq, 0, i);
}

/* The text of the i-th key of mapping map (owned by the document) and, if
 * value is not NULL, its value; NULL and an absent value when out of range. */
const char *hda_node_key_at(hda_node map, int i, hda_node *value)
{
    const yaml_node_t *y = ynode(map);
    if (!y || y->type != YAML_MAPPING_NODE || i < 0 || i >= hda_node_len(map)) {
        if (value)
            *value = make_node(map.doc, 0, map.path);
        return NULL;
    }
    const yaml_node_pair_t *p = &y->data.mapping.pairs.start[i];
    const yaml_node_t *k = ynode((hda_node){map.doc, p->key, ""});
    const char *key = k && k->type == YAML_SCALAR_NODE ? scalar_text(k) : "?";
    if (value)
        *value = child_key(map, p->value, key);
    return key;
}

/* The text of scalar n (owned by the document); NULL for other kinds. */
const char *hda_node_scalar(hda_node n)
{
    const yaml_node_t *y = ynode(n);
    return y && y->type == YAML_SCALAR_NODE ? scalar_text(y) : NULL;
}

/* The deepest present node along n's path, starting at the root: where an
 * absent node would have been, for locating "missing" messages. */
static hda_node nearest_present(hda_node n)
{
    hda_node cur = hda_doc_root(n.doc);
    const char *p = n.path;
    while (*p && hda_node_present(cur)) {
        hda_node next;
        if (*p == '[') {
            char *end;
            long i = strtol(p + 1, &end, 10);
            if (*end != ']' || i < 0 || i > INT_MAX)
                break;
            next = hda_node_at(cur, (int)i);
            p = end + 1;
        } else {
            if (*p == '.')
                p++;
            size_t k = strcspn(p, ".[");
            char key[192];
            if (k >= sizeof key)
                break;
            memcpy(key, p, k);
            key[k] = '\0';
            next = hda_node_get(cur, key);
            p += k;
        }
        if (!hda_node_present(next))
            break;
        cur = next;
    }
    return cur;
}

/* Formats "file:line:column: path: message" for n (an absent node is placed
 * at its nearest present ancestor), records it with hda_error() and returns
 * HDA_EINPUT. */
int hda_node_error(hda_node n, const char *fmt, ...)
{
    char msg[1536];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);

    hda_node at = hda_node_present(n) ? n : nearest_present(n);
    const char *file = hda_doc_file(n.doc);
    const char *sep = n.path[0] ? ": " : "";
    if (hda_node_present(at))
        return hda_error(HDA_EINPUT, "%s:%d:%d: %s%s%s", file, hda_node_line(at),
                         hda_node_column(at), n.path, sep, msg);
    if (file[0])
        return hda_error(HDA_EINPUT, "%s: %s%s%s", file, n.path, sep, msg);
    return hda_error(HDA_EINPUT, "%s%s%s", n.path, sep, msg);
}

/* Writes the NULL-terminated list as "a, b, c" into buf. */
static void join(const char *const *list, char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; list[i] && used < len; i++) {
        int w = snprintf(buf + used, len - used, "%s%s", i ? ", " : "", list[i]);
        if (w < 0)
            break;
        used += (size_t)w;
    }
}

/* Fails unless n is a mapping whose keys are all in allowed (NULL-terminated);
 * an unknown key is reported at its own line and column with the allowed
 * keys listed.  Returns HDA_OK or HDA_EINPUT. */
int hda_node_check_keys(hda_node n, const char *const *allowed)
{
    char list[768];
    join(allowed, list, sizeof list);
    const yaml_node_t *y = ynode(n);
    if (!y || y->type != YAML_MAPPING_NODE) {
        char buf[96];
        return hda_node_error(n, "expected a mapping with keys %s, got %s", list,
                              describe(n, buf, sizeof buf));
    }
    for (const yaml_node_pair_t *p = y->data.mapping.pairs.start;
         p < y->data.mapping.pairs.top; p++) {
        const char *key = hda_node_scalar((hda_node){n.doc, p->key, ""});
        if (!key)
            continue; /* refused at load time */
        int ok = 0;
        const char *nocase = NULL;
        for (int i = 0; allowed[i] && !ok; i++) {
            ok = strcmp(allowed[i], key) == 0;
            if (!nocase && strcasecmp(allowed[i], key) == 0)
                nocase = allowed[i];
        }
        if (ok)
            continue;
        hda_node kn = child_key(n, p->key, key);
        if (nocase)
            return hda_node_error(kn, "unknown key '%s' (keys are case-sensitive: did you "
                                  "mean '%s'?)", key, nocase);
        return hda_node_error(kn, "unknown key '%s'; allowed keys: %s", key, list);
    }
    return HDA_OK;
}

/* Fails unless n is a mapping; what describes the expected content ("a
 * mapping of material names to entries").  Returns HDA_OK or HDA_EINPUT. */
int hda_node_expect_map(hda_node n, const char *what)
{
    if (hda_node_kind_of(n) == HDA_NODE_MAP)
        return HDA_OK;
    char buf[96];
    return hda_node_error(n, "expected %s, got %s", what ? what : "a mapping",
                          describe(n, buf, sizeof buf));
}

/* ---- Typed getters ---------------------------------------------------- */

/* "a" or "an" before a dimension name; a static string. */
static const char *article(const char *word)
{
    return strchr("aeiou", word[0]) ? "an" : "a";
}

/* The error for a required key missing from map. */
static int missing_key(hda_node map, const char *key)
{
    return hda_node_error(map, "missing required key '%s'", key);
}

/* Fails unless n is a non-null scalar; what names the expected value.
 * Stores its text in *text. */
static int scalar_of(hda_node n, const char *what, const char **text)
{
    const yaml_node_t *y = ynode(n);
    char buf[96];
    if (!y)
        return hda_node_error(n, "missing value, expected %s", what);
    if (y->type != YAML_SCALAR_NODE || is_null(y))
        return hda_node_error(n, "expected %s, got %s", what, describe(n, buf, sizeof buf));
    *text = scalar_text(y);
    return HDA_OK;
}

/* Applies HDA_POSITIVE / HDA_NONNEG / HDA_FRACTION to v read from text. */
static int check_flags(hda_node n, unsigned flags, double v, const char *text)
{
    if ((flags & HDA_POSITIVE) && !(v > 0))
        return hda_node_error(n, "must be positive, got '%s'", text);
    if ((flags & HDA_NONNEG) && !(v >= 0))
        return hda_node_error(n, "must not be negative, got '%s'", text);
    if ((flags & HDA_FRACTION) && !(v >= 0 && v <= 1))
        return hda_node_error(n, "must lie between 0 and 1, got '%s'", text);
    return HDA_OK;
}

/* Reads scalar n as a number of dimension dim into *out (SI), in range r
 * unless r is NULL.  An absent n is an error only with HDA_REQUIRED, else
 * *out is left unchanged.  Returns HDA_OK or HDA_EINPUT with the node's
 * location. */
static int node_number(hda_node n, hda_dim dim, unsigned flags, const hda_range *r, double *out)
{
    if (!hda_node_present(n) && !(flags & HDA_REQUIRED))
        return HDA_OK;
    char what[64];
    const char *name = hda_dim_name(dim);
    if (dim == HDA_DIM_NONE)
        snprintf(what, sizeof what, "a number");
    else
        snprintf(what, sizeof what, "%s %s (number and unit)", article(name), name);
    const char *text;
    int rc = scalar_of(n, what, &text);
    if (rc)
        return rc;
    double v;
    char why[400];
    if (hda_unit_parse(text, dim, &v, why, sizeof why))
        return hda_node_error(n, "%s", why);
    if ((rc = check_flags(n, flags, v, text)))
        return rc;
    if (r && hda_unit_parse_in(text, *r, flags, &v, why, sizeof why))
        return hda_node_error(n, "%s", why);
    *out = v;
    return HDA_OK;
}

/* Reads scalar n as a number of dimension dim into *out (SI).  An absent n
 * is an error only with HDA_REQUIRED, else *out is left unchanged.  Returns
 * HDA_OK or HDA_EINPUT with the node's location. */
int hda_node_number(hda_node n, hda_dim dim, unsigned flags, double *out)
{
    return node_number(n, dim, flags, NULL, out);
}

/* hda_node_number() of dimension r.dim that also refuses a value outside r
 * (by magnitude with HDA_MAGNITUDE). */
int hda_node_number_in(hda_node n, hda_range r, unsigned flags, double *out)
{
    return node_number(n, r.dim, flags, &r, out);
}

/* Fails when map is present but not a mapping; absent maps pass (their
 * keys are then simply missing). */
static int need_map(hda_node map)
{
    if (!hda_node_present(map) || hda_node_kind_of(map) == HDA_NODE_MAP)
        return HDA_OK;
    return hda_node_expect_map(map, "a mapping");
}

/* Looks key up in map; *v gets the value.  Returns HDA_OK, or HDA_EINPUT when
 * map is not a mapping or a required key is missing.  *found says whether
 * the caller has a value to read. */
static int lookup(hda_node map, const char *key, unsigned flags, hda_node *v, int *found)
{
    int rc = need_map(map);
    if (rc)
        return rc;
    *v = hda_node_get(map, key);
    *found = hda_node_present(*v);
    if (!*found && (flags & HDA_REQUIRED))
        return missing_key(map, key);
    return HDA_OK;
}

/* Reads map[key] as a number of dimension dim; when absent and not
 * HDA_REQUIRED leaves *out unchanged.  Returns HDA_OK or HDA_EINPUT. */
int hda_cfg_number(hda_node map, const char *key, hda_dim dim, unsigned flags, double *out)
{
    hda_node v;
    int found, rc = lookup(map, key, flags, &v, &found);
    if (rc || !found)
        return rc;
    return node_number(v, dim, flags | HDA_REQUIRED, NULL, out);
}

/* hda_cfg_number() of dimension r.dim, refusing a value outside r. */
int hda_cfg_number_in(hda_node map, const char *key, hda_range r, unsigned flags, double *out)
{
    hda_node v;
    int found, rc = lookup(map, key, flags, &v, &found);
    if (rc || !found)
        return rc;
    return node_number(v, r.dim, flags | HDA_REQUIRED, &r, out);
}

/* Reads map[key] as a whole number (HDA_POSITIVE / HDA_NONNEG apply); when
 * absent and not HDA_REQUIRED leaves *out unchanged. */
int hda_cfg_int(hda_node map, const char *key, unsigned flags, long *out)
{
    hda_node v;
    int found, rc = lookup(map, key, flags, &v, &found);
    if (rc || !found)
        return rc;
    const char *text;
    rc = scalar_of(v, "a whole number", &text);
    if (rc)
        return rc;
    char *end;
    errno = 0;
    long x = strtol(text, &end, 10);
    while (*end == ' ' || *end == '\t')
        end++;
    if (end == text || *end || errno)
        return hda_node_error(v, "expected a whole number, got '%s'", text);
    rc = check_flags(v, flags & ~(unsigned)HDA_FRACTION, (double)x, text);
    if (rc)
        return rc;
    *out = x;
    return HDA_OK;
}

/* Reads map[key] as text (owned by the document); when absent and not
 * HDA_REQUIRED leaves *out unchanged. */
int hda_cfg_string(hda_node map, const char *key, unsigned flags, const char **out)
{
    hda_node v;
    int found, rc = lookup(map, key, flags, &v, &found);
    if (rc || !found)
        return rc;
    return scalar_of(v, "a string", out);
}

/* Reads map[key] as true/false (also yes/no, on/off); when absent and not
 * HDA_REQUIRED leaves *out unchanged. */
int hda_cfg_bool(hda_node map, const char *key, unsigned flags, int *out)
{
    static const char *const yes[] = {"true", "yes", "on", NULL};
    static const char *const no[] = {"false", "no", "off", NULL};
    hda_node v;
    int found, rc = lookup(map, key, flags, &v, &found);
    if (rc || !found)
        return rc;
    const char *text;
    rc = scalar_of(v, "true or false", &text);
    if (rc)
        return rc;
    for (int i = 0; yes[i]; i++) {
        if (strcasecmp(text, yes[i]) == 0) {
            *out = 1;
            return HDA_OK;
        }
        if (strcasecmp(text, no[i]) == 0) {
            *out = 0;
            return HDA_OK;
        }
    }
    return hda_node_error(v, "expected true or false, got '%s'", text);
}

/* Reads map[key], a scalar or a sequence of numbers of dimension dim (in
 * range r unless r is NULL), into out (at most max values) and their count
 * into *n.  When absent and not HDA_REQUIRED, *n is 0 and out is unchanged.
 * Flags apply to each value; with HDA_REQUIRED an empty sequence is an
 * error too. */
static int cfg_numbers(hda_node map, const char *key, hda_dim dim, unsigned flags,
                       const hda_range *r, double *out, int max, int *n)
{
    hda_node v;
    int found, rc = lookup(map, key, flags, &v, &found);
    *n = 0;
    if (rc || !found)
        return rc;
    unsigned each = flags | HDA_REQUIRED;
    if (hda_node_kind_of(v) == HDA_NODE_SEQ) {
        int len = hda_node_len(v);
        if (len > max)
            return hda_node_error(v, "takes at most %d value%s, got %d", max,
                                  max == 1 ? "" : "s", len);
        if (len == 0 && (flags & HDA_REQUIRED))
            return hda_node_error(v, "needs at least one value");
        for (int i = 0; i < len; i++) {
            rc = node_number(hda_node_at(v, i), dim, each, r, &out[i]);
            if (rc)
                return rc;
        }
        *n = len;
        return HDA_OK;
    }
    if (hda_node_kind_of(v) == HDA_NODE_MAP) {
        char buf[96];
        const char *name = hda_dim_name(dim);
        return hda_node_error(v, "expected %s %s or a list of them, got %s",
                              dim ? article(name) : "a", dim ? name : "number",
                              describe(v, buf, sizeof buf));
    }
    if (max < 1)
        return hda_node_error(v, "takes no values");
    rc = node_number(v, dim, each, r, &out[0]);
    if (rc)
        return rc;
    *n = 1;
    return HDA_OK;
}

/* Reads map[key], a scalar or a sequence of numbers of dimension dim, into
 * out (at most max values) and their count into *n.  When absent and not
 * HDA_REQUIRED, *n is 0 and out is unchanged.  Flags apply to each value;
 * with HDA_REQUIRED an empty sequence is an error too. */
int hda_cfg_numbers(hda_node map, const char *key, hda_dim dim, unsigned flags, double *out,
                    int max, int *n)
{
    return cfg_numbers(map, key, dim, flags, NULL, out, max, n);
}

/* hda_cfg_numbers() of dimension r.dim, refusing any value outside r. */
int hda_cfg_numbers_in(hda_node map, const char *key, hda_range r, unsigned flags, double *out,
                       int max, int *n)
{
    return cfg_numbers(map, key, r.dim, flags, &r, out, max, n);
}
