# Builds the tmd example plugin against an installed hda, which it finds
# through pkg-config alone (set PKG_CONFIG_PATH to PREFIX/lib/pkgconfig for
# an install outside pkg-config's default path).
PKG_CONFIG ?= pkg-config
CC ?= cc
CFLAGS ?= -O2 -g -Wall -Wextra -Wno-unused-parameter

ifneq ($(MAKECMDGOALS),clean)
ifneq ($(shell $(PKG_CONFIG) --exists hda && echo yes),yes)
$(error pkg-config finds no hda; install hda and set PKG_CONFIG_PATH to its lib/pkgconfig)
endif
endif
HDA_CFLAGS := $(shell $(PKG_CONFIG) --cflags hda)
HDA_LIBS   := $(shell $(PKG_CONFIG) --libs hda)

.PHONY: all install clean
all: tmd.so

# A plugin calls hda only through the host table it is handed, so
# --as-needed drops libhda from the plugin's dependencies: it loads into any
# hda of the same plugin ABI.
tmd.so: tmd.c
	$(CC) -std=c11 -fPIC -shared $(CFLAGS) $(HDA_CFLAGS) tmd.c -o $@ -Wl,--as-needed $(HDA_LIBS) -lm

# Copies the plugin where the installed hda looks for plugins.
install: tmd.so
	install -m 755 tmd.so $(DESTDIR)$(shell $(PKG_CONFIG) --variable=plugindir hda)/

clean:
	rm -f tmd.so
