/* libFuzzer harness of the plugin loader's ELF reader: any bytes as a plugin
 * file's contents, read through a memfd as the loader reads a file. */
#include <sys/mman.h>
#include "fuzz.h"
#include "../../core/src/plugin_check.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    hda_set_verbosity(-1);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    int fd = memfd_create("fuzz-plugin", MFD_CLOEXEC);
    if (fd < 0 || write(fd, data, size) != (ssize_t)size)
        abort();
    hda_plugin_decl decl;
    int rc = hda_plugin_scan_elf(fd, size, "fuzz.so", &decl);
    /* Accepted means a readable note of this ABI with a terminated name. */
    if (rc == HDA_OK && (!decl.found || decl.abi != HDA_ABI_VERSION || !decl.method[0] ||
                         !memchr(decl.method, '\0', sizeof decl.method)))
        abort();
    if (rc != HDA_OK && rc != HDA_EPLUGIN && rc != HDA_ENOMEM)
        abort();
    close(fd);
    return 0;
}
