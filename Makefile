# hda build: libhda, the hda command, one shared object per plugin, tests, benchmark.
# The build tree mirrors an install prefix (bin/, lib/, lib/hda/plugins/, share/hda/)
# so the same relative look-ups work before and after `make install`.

BUILD   ?= build
PREFIX  ?= /usr/local
CC      ?= cc
OPT     ?= -O2
CFLAGS  ?= $(OPT) -g
WARN    := -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes -Wno-unused-parameter
CPPFLAGS += -Icore/include -DHDA_PREFIX='"$(PREFIX)"' -D_GNU_SOURCE
# -fcx-limited-range: complex products and quotients as plain arithmetic; the
# default inf/NaN-safe library calls cost a third of a complex band solve.
COMPLEX_RANGE ?= -fcx-limited-range
ALLCFLAGS = -std=c11 -fPIC $(COMPLEX_RANGE) $(WARN) $(CFLAGS) $(SANITIZE)
# NLopt: the global and local searches of hda optimize (rules/optimize.c).
NLOPT_CFLAGS := $(shell pkg-config --cflags nlopt 2>/dev/null)
NLOPT_LIBS   := $(shell pkg-config --libs nlopt 2>/dev/null || echo -lnlopt)
CPPFLAGS += $(NLOPT_CFLAGS)
LDLIBS_CORE = -lyaml -llapacke -llapack -lblas -ldl -lm -pthread $(NLOPT_LIBS)
LDFLAGS += $(SANITIZE)
# cairo draws the plots of the hda command only, in the plotter lib/hda/hda-plot.so
# (core/cli/plot.c) that the command loads the first time it draws; neither libhda
# nor the hda executable links it.  fontconfig (a dependency of cairo's) is named so
# that the plots can free its caches.
CAIRO_CFLAGS := $(shell pkg-config --cflags cairo fontconfig 2>/dev/null)
CAIRO_LIBS   := $(shell pkg-config --libs cairo fontconfig 2>/dev/null || echo -lcairo -lfontconfig)
# nettle hashes the config for the HTML report's provenance (hda --report).
NETTLE_LIBS  := $(shell pkg-config --libs nettle 2>/dev/null || echo -lnettle)

CORE_SRC := $(wildcard core/src/*.c) $(wildcard rules/*.c)
CLI_SRC  := $(filter-out core/cli/plot.c,$(wildcard core/cli/*.c))
# plugins/active and plugins/sandwich are no plugins: code that several
# plugins share, as static archives linked into each (PLUGIN_ARCHIVES_*).
PLUGIN_SHARED := active sandwich
PLUGINS  := $(filter-out $(PLUGIN_SHARED),$(notdir $(wildcard plugins/*)))
UNIT_SRC := $(wildcard tests/unit/test_*.c)
TPLUG_SRC := $(wildcard tests/plugins/*.c)
DATA     := $(wildcard configs/*.yaml) $(wildcard rules/*.yaml)

CORE_OBJ := $(CORE_SRC:%.c=$(BUILD)/obj/%.o)
CLI_OBJ  := $(CLI_SRC:%.c=$(BUILD)/obj/%.o)
LIBHDA   := $(BUILD)/lib/libhda.so
HDA      := $(BUILD)/bin/hda
PLOT_SO  := $(BUILD)/lib/hda/hda-plot.so
PLUGIN_SO := $(PLUGINS:%=$(BUILD)/lib/hda/plugins/%.so)
UNIT_BIN := $(UNIT_SRC:tests/unit/%.c=$(BUILD)/tests/%)
TPLUG_SO := $(TPLUG_SRC:tests/plugins/%.c=$(BUILD)/tests/plugins/%.so) $(BUILD)/tests/plugins/not-elf.so \
  $(BUILD)/tests/plugins/truncated.so
DATA_OUT := $(addprefix $(BUILD)/share/hda/,$(notdir $(DATA)))
HEADERS  := $(wildcard core/include/hda/*.h)

.PHONY: all deps run check check-asan check-valgrind bench install clean fuzz fuzz-build
all: $(LIBHDA) $(HDA) $(PLOT_SO) $(PLUGIN_SO) $(DATA_OUT)

deps:
	@sh scripts/install-deps

run: deps
	@$(MAKE) --no-print-directory all
	$(HDA) design configs/examples/paper-cantilever.yaml

$(BUILD)/obj/%.o: %.c $(HEADERS) $(wildcard core/src/*.h) $(wildcard rules/*.h) $(wildcard core/cli/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(ALLCFLAGS) -c $< -o $@

$(LIBHDA): $(CORE_OBJ)
	@mkdir -p $(dir $@)
	$(CC) -shared -Wl,-soname,libhda.so $(LDFLAGS) $^ -o $@ $(LDLIBS_CORE)

$(HDA): $(CLI_OBJ) $(LIBHDA)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) $(CLI_OBJ) -o $@ -L$(BUILD)/lib -lhda -Wl,-rpath,'$$ORIGIN/../lib' $(NETTLE_LIBS) -ldl -lm
$(BUILD)/obj/core/cli/plot.o: CPPFLAGS += $(CAIRO_CFLAGS)
# The plotter takes libhda's symbols from the hda process that loads it.
$(PLOT_SO): $(BUILD)/obj/core/cli/plot.o
	@mkdir -p $(dir $@)
	$(CC) -shared $(LDFLAGS) $< -o $@ $(CAIRO_LIBS) -lm

# Each plugin is every .c in its directory, linked as one shared object that
# needs nothing from the host but the table it is handed (LAPACKE is there for
# the plugins' own small dense problems).
PLUGIN_LIBS = -llapacke -llapack -lblas -lm
# A shared directory's archive (hidden symbols, -fPIC) goes into every plugin
# that names it; nothing of it is installed.
PLUGIN_ARCHIVES_cld := sandwich
PLUGIN_ARCHIVES_piezo-ad := active
PLUGIN_ARCHIVES_acld := active sandwich
PLUGIN_HEADERS := $(wildcard plugins/*/*.h)
.SECONDEXPANSION:
$(BUILD)/obj/plugins/%.o: plugins/%.c $(HEADERS) $(PLUGIN_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(ALLCFLAGS) $(PLUGIN_CFLAGS) -c $< -o $@
$(BUILD)/obj/plugins/libhda-%.a: $$(addprefix $(BUILD)/obj/,$$(subst .c,.o,$$(wildcard plugins/$$*/*.c)))
	@mkdir -p $(dir $@)
	rm -f $@
	ar rcs $@ $^
# pz_eig's QR a second time, for AVX at -O3 (plugins/active/qr_avx.c; chosen
# at run time on a CPU with AVX).  The vectoriser keeps every sum in its order
# and no multiply-add is fused (-ffp-contract=off: the default under -std=c11,
# said here), so it gives the portable copy's bits.  Elsewhere it is portable.
QR_AVX_CFLAGS := $(if $(filter x86_64,$(shell uname -m)),-mavx -O3 -ffp-contract=off)
$(BUILD)/obj/plugins/active/qr_avx.o: plugins/active/qr_avx.c $(HEADERS) $(PLUGIN_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(ALLCFLAGS) $(PLUGIN_CFLAGS) $(QR_AVX_CFLAGS) -c $< -o $@
# Kept, so that a plugin relinks without rebuilding its archives.
.PRECIOUS: $(BUILD)/obj/plugins/%.o $(BUILD)/obj/plugins/libhda-%.a
$(BUILD)/lib/hda/plugins/%.so: $$(wildcard plugins/%/*.c) $(HEADERS) $(PLUGIN_HEADERS) \
    $$(addprefix $(BUILD)/obj/plugins/libhda-,$$(addsuffix .a,$$(PLUGIN_ARCHIVES_$$*)))
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(ALLCFLAGS) $(PLUGIN_CFLAGS) -shared $(LDFLAGS) $(filter %.c,$^) \
	  $(filter %.a,$^) -o $@ $(PLUGIN_LIBS)

$(BUILD)/share/hda/%.yaml: configs/%.yaml
	@mkdir -p $(dir $@)
	cp $< $@
$(BUILD)/share/hda/%.yaml: rules/%.yaml
	@mkdir -p $(dir $@)
	cp $< $@

$(BUILD)/tests/plugins/%.so: tests/plugins/%.c $(HEADERS) $(wildcard tests/plugins/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(ALLCFLAGS) -shared $(LDFLAGS) $< -o $@
$(BUILD)/tests/plugins/not-elf.so:
	@mkdir -p $(dir $@)
	echo "this is a text file, not a shared object" > $@
# good.so cut after its headers and notes: its loadable segments run past the end.
$(BUILD)/tests/plugins/truncated.so: $(BUILD)/tests/plugins/good.so
	head -c 2048 $< > $@

# Suites may compile a plugin's pure functions in, so they depend on its sources.
$(BUILD)/tests/%: tests/unit/%.c tests/unit/unit.h $(LIBHDA) $(wildcard plugins/*/*.c plugins/*/*.h) $(wildcard rules/*.c)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(ALLCFLAGS) $< $(TEST_EXTRA) -o $@ -L$(BUILD)/lib -lhda -Wl,-rpath,'$$ORIGIN/../lib' -lcunit -llapacke -lm -pthread $(NLOPT_LIBS)
# test_master draws a master curve: the command's plotter and cairo linked in.
$(BUILD)/tests/test_master: $(BUILD)/obj/core/cli/plot.o
$(BUILD)/tests/test_master: TEST_EXTRA = $(BUILD)/obj/core/cli/plot.o $(CAIRO_LIBS)
# test_piezo compiles the active code in, and links the AVX copy of the QR as
# the plugins get it (built with its own flags), to compare the two.
$(BUILD)/tests/test_piezo: $(BUILD)/obj/plugins/active/qr_avx.o
$(BUILD)/tests/test_piezo: TEST_EXTRA = $(BUILD)/obj/plugins/active/qr_avx.o

check: all $(UNIT_BIN) $(TPLUG_SO) python-venv
	@sh tests/run.sh $(BUILD)

# The Python package (python/) installed into a venv over Debian's python3, so
# that it sees Debian's numpy and pytest; pip builds it with Debian's
# setuptools from a copy in the build tree, without PyPI or network.
DEBIAN_PYTHON ?= /usr/bin/python3
VENV := $(BUILD)/venv
PYTHON_SRC := $(wildcard python/pyproject.toml python/hda/*.py)
.PHONY: python-venv
python-venv: $(VENV)/.installed
$(VENV)/.installed: $(PYTHON_SRC)
	rm -rf $(VENV) $(BUILD)/python
	$(DEBIAN_PYTHON) -m venv --system-site-packages $(VENV)
	mkdir -p $(BUILD)/python && cp -R python/pyproject.toml python/hda $(BUILD)/python/
	$(VENV)/bin/pip install --quiet --no-build-isolation --no-index $(BUILD)/python
	touch $@

check-asan:
	@$(MAKE) --no-print-directory BUILD=build-asan OPT=-O1 \
	  SANITIZE="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" check

check-valgrind: all $(UNIT_BIN) $(TPLUG_SO) python-venv
	@HDA_VALGRIND=1 sh tests/run.sh $(BUILD)

# ---- fuzz: libFuzzer harnesses (tests/fuzz) over a clang ASan+UBSan build ----
# build-fuzz/ is a whole build tree (libhda, plugins, data) instrumented for
# coverage, so the harnesses load the real plugins through the real loader.
# clang 14 knows no -fcx-limited-range; the fuzzers only need the same code paths.
# Comparison tracing stays in libhda's parsers but leaves the plugins' numerics,
# where it cost half of a design input's time.
FUZZ_TIME ?= 60
FUZZ_SANITIZE := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
FUZZ_BIN := $(patsubst tests/fuzz/%.c,$(BUILD)/fuzz/%,$(wildcard tests/fuzz/fuzz_*.c))

fuzz: fuzz-build
	@sh tests/fuzz/run.sh build-fuzz $(FUZZ_TIME)

fuzz-build:
	@$(MAKE) --no-print-directory BUILD=build-fuzz CC=clang OPT=-O1 COMPLEX_RANGE= \
	  SANITIZE="$(FUZZ_SANITIZE) -fsanitize=fuzzer-no-link" \
	  PLUGIN_CFLAGS=-fno-sanitize-coverage=trace-cmp fuzz-harnesses

.PHONY: fuzz-harnesses
fuzz-harnesses: $(LIBHDA) $(PLUGIN_SO) $(DATA_OUT) $(FUZZ_BIN) $(TPLUG_SO)

$(BUILD)/fuzz/%: tests/fuzz/%.c tests/fuzz/fuzz.h $(LIBHDA)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(ALLCFLAGS) -fsanitize=fuzzer $< -o $@ -L$(BUILD)/lib -lhda \
	  -Wl,-rpath,'$$ORIGIN/../lib' -lm

# The benchmark links libhda like any client; the plugins' parts (bench_*.c)
# call their plugin's functions compiled in, as the unit tests do.
BENCH_SRC := $(wildcard bench/*.c)
# bench_piezo.c compiles the active code in: the QR's AVX copy is linked as
# the plugins get it.
$(BUILD)/bench/bench: $(BENCH_SRC) bench/bench.h $(LIBHDA) $(PLUGIN_SO) $(BUILD)/obj/plugins/active/qr_avx.o
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(ALLCFLAGS) $(BENCH_SRC) $(BUILD)/obj/plugins/active/qr_avx.o -o $@ -L$(BUILD)/lib -lhda -Wl,-rpath,'$$ORIGIN/../lib' $(PLUGIN_LIBS)

bench: all $(BUILD)/bench/bench
	$(BUILD)/bench/bench

# ---- install: the build tree's layout under $(DESTDIR)$(PREFIX) ----------------
# hda finds lib/ (rpath $ORIGIN/../lib), its plugins and share/hda relative to its
# own executable, so the installed tree needs no environment variables.
HDA_VERSION := $(shell sed -n 's/^\#define HDA_VERSION "\(.*\)"/\1/p' core/include/hda/hda.h)
INSTALL ?= install
INST = $(DESTDIR)$(PREFIX)

.PHONY: uninstall
install: all
	$(INSTALL) -d $(INST)/bin $(INST)/lib/pkgconfig $(INST)/lib/hda/plugins $(INST)/include/hda \
	  $(INST)/share/hda $(INST)/share/man/man1
	$(INSTALL) -m 755 $(HDA) $(INST)/bin/hda
	$(INSTALL) -m 755 $(LIBHDA) $(INST)/lib/libhda.so
	$(INSTALL) -m 755 $(PLOT_SO) $(INST)/lib/hda/hda-plot.so
	$(INSTALL) -m 644 $(HEADERS) $(INST)/include/hda/
	$(INSTALL) -m 755 $(PLUGIN_SO) $(INST)/lib/hda/plugins/
	$(INSTALL) -m 644 $(DATA_OUT) $(INST)/share/hda/
	$(INSTALL) -m 644 docs/hda.1 $(INST)/share/man/man1/hda.1
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(HDA_VERSION)|g' core/hda.pc.in \
	  > $(INST)/lib/pkgconfig/hda.pc

uninstall:
	rm -f $(INST)/bin/hda $(INST)/lib/libhda.so $(INST)/lib/hda/hda-plot.so $(INST)/lib/pkgconfig/hda.pc \
	  $(INST)/share/man/man1/hda.1 $(addprefix $(INST)/include/hda/,$(notdir $(HEADERS))) \
	  $(addprefix $(INST)/lib/hda/plugins/,$(notdir $(PLUGIN_SO))) \
	  $(addprefix $(INST)/share/hda/,$(notdir $(DATA_OUT)))
	rmdir $(INST)/include/hda $(INST)/lib/hda/plugins $(INST)/lib/hda $(INST)/share/hda 2>/dev/null || true

clean:
	rm -rf build build-asan build-fuzz
