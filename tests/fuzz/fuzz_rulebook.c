/* libFuzzer harness of the rulebook loader: YAML text read as a rulebook file
 * (through a memfd, since the loader reads files), then every rule queried. */
#include <sys/mman.h>
#include "fuzz.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    fuzz_find_root();
    hda_set_verbosity(-1);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    int fd = memfd_create("fuzz-rulebook", MFD_CLOEXEC);
    if (fd < 0 || write(fd, data, size) != (ssize_t)size)
        abort();
    char path[64];
    snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    hda_rulebook *rb = NULL;
    if (hda_rulebook_load(path, fuzz_datadir, &rb) == HDA_OK) {
        /* What the engine reads from a loaded rule: its kind and params. */
        for (int i = 0; i < rb->n; i++) {
            const hda_rule *r = &rb->rule[i];
            if (hda_rulebook_kind(rb, r->kind) == NULL)
                abort();
            volatile double x = hda_rule_number(r, "max", 0) + hda_rule_list_number(r, "range", 1, 0);
            (void)x;
            (void)hda_rule_list_len(r, "range");
            (void)hda_rule_string(r, "peak", "lobe");
        }
        hda_rulebook_free(rb);
    }
    close(fd);
    return 0;
}
