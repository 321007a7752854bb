/* The process's node fields: w and u_b belong to the core, every other one is
 * reserved by a plugin with the kind of motion it carries. */
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include "internal.h"

typedef struct field_entry {
    char owner[64];
    char name[32];
    char full[97]; /* "owner.name" */
    hda_field_kind kind;
    int used;
} field_entry;

static field_entry fields[HDA_NFIELD] = {
    [HDA_F_W] = {"core", "w", "core.w", HDA_FIELD_TRANSVERSE, 1},
    [HDA_F_UB] = {"core", "u_b", "core.u_b", HDA_FIELD_AXIAL, 1},
};
static pthread_mutex_t fields_lock = PTHREAD_MUTEX_INITIALIZER;

static const char *kind_name(hda_field_kind k)
{
    return k == HDA_FIELD_TRANSVERSE ? "transverse" : k == HDA_FIELD_AXIAL ? "axial" : "internal";
}

int hda_field_reserve(const char *owner, const char *name, hda_field_kind kind, int *field)
{
    *field = -1;
    if (!owner || !*owner || !name || !*name || strlen(owner) >= sizeof fields[0].owner ||
        strlen(name) >= sizeof fields[0].name)
        return hda_error(HDA_EPLUGIN, "a field is reserved with an owner of 1 to %zu and a name "
                         "of 1 to %zu characters", sizeof fields[0].owner - 1,
                         sizeof fields[0].name - 1);
    if (kind != HDA_FIELD_TRANSVERSE && kind != HDA_FIELD_AXIAL && kind != HDA_FIELD_INTERNAL)
        return hda_error(HDA_EPLUGIN, "%s: field '%s' has an unknown kind %d", owner, name,
                         (int)kind);
    pthread_mutex_lock(&fields_lock);
    int rc = HDA_OK, free_at = -1;
    for (int f = 0; f < HDA_NFIELD; f++) {
        if (!fields[f].used) {
            if (free_at < 0)
                free_at = f;
            continue;
        }
        if (strcmp(fields[f].owner, owner) || strcmp(fields[f].name, name))
            continue;
        if (fields[f].kind != kind)
            rc = hda_error(HDA_EPLUGIN, "%s: field '%s' is already reserved as %s, not %s", owner,
                           name, kind_name(fields[f].kind), kind_name(kind));
        else
            *field = f;
        pthread_mutex_unlock(&fields_lock);
        return rc;
    }
    if (free_at < 0) {
        rc = hda_error(HDA_EPLUGIN, "%s: no node field is left for '%s' (all %d are reserved)",
                       owner, name, HDA_NFIELD);
    } else {
        field_entry *e = &fields[free_at];
        snprintf(e->owner, sizeof e->owner, "%s", owner);
        snprintf(e->name, sizeof e->name, "%s", name);
        snprintf(e->full, sizeof e->full, "%s.%s", owner, name);
        e->kind = kind;
        e->used = 1;
        *field = free_at;
    }
    pthread_mutex_unlock(&fields_lock);
    return rc;
}

/* Entries are written once, under the lock, before any model uses them, and
 * never change after: reading them needs no lock. */
int hda_field_reserved(int field) { return field >= 0 && field < HDA_NFIELD && fields[field].used; }

hda_field_kind hda_field_kind_of(int field)
{
    return hda_field_reserved(field) ? fields[field].kind : HDA_FIELD_INTERNAL;
}

const char *hda_field_name(int field)
{
    return hda_field_reserved(field) ? fields[field].full : "an unreserved field";
}
