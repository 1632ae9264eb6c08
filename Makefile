# crashpulse — build, test, benchmark.
#
#   make            build build/crashpulse and build/libcrashpulse.a
#   make test       build and run every test (also under ASan+UBSan: make test-asan)
#   make update-baselines  rewrite the golden images of tests/baselines/ from
#                   this build (CP_UPDATE_BASELINES=1; review before committing)
#   make bench      run the benchmarks (not tests; prints "bench NAME median VALUE UNIT (n=N)")
#   make report     write reports/brach2003.pdf and its figures
#   make figures    regenerate the paper's figures under reports/figures/
#   make deps       install the Debian packages crashpulse needs
#   make fuzz       run each libFuzzer harness of tests/fuzz/ for FUZZ_S seconds
#                   (default 60; built with clang under ASan+UBSan in build-fuzz/)
#   make test-valgrind  the test programs under valgrind (0 errors, 0 bytes lost)
#
# Dependencies come from Debian packages only; `make` checks them first and
# runs `make deps` when one is missing (the package list is in .ci/deps).
# PKG_* are expanded lazily, after the dependency check has run.

# The version is written once, in include/crashpulse/version.h.
VERSION := $(shell sed -n 's/^\#define CP_VERSION_STRING "\(.*\)"/\1/p' include/crashpulse/version.h)
VERSION_MAJOR := $(firstword $(subst ., ,$(VERSION)))
GIT_REV := $(shell git describe --always --dirty --abbrev=12 2>/dev/null || echo unknown)

CC      ?= cc
BUILD   ?= build
CSTD    := -std=c11
WARN    := -Wall -Wextra -Werror -Wpedantic -Wshadow -Wstrict-prototypes \
           -Wmissing-prototypes -Wpointer-arith -Wcast-qual -Wvla \
           -Wformat=2 -Wundef -Wdouble-promotion
# GCC's -Wformat-truncation flags snprintf into fixed buffers that crashpulse
# sizes on purpose; clang has no such warning (and would reject the flag).
ifeq ($(shell $(CC) --version 2>/dev/null | grep -c clang),0)
WARN    += -Wno-format-truncation
endif
OPT     ?= -O2 -g
# Installation (make install): PREFIX is compiled into the library as the
# data directory it falls back to once the checkout is gone.
PREFIX  ?= /usr/local
DESTDIR ?=
BINDIR  := $(PREFIX)/bin
LIBDIR  := $(PREFIX)/lib
INCDIR  := $(PREFIX)/include
DATADIR := $(PREFIX)/share/crashpulse
MANDIR  := $(PREFIX)/share/man/man1
CPPFLAGS += -Iinclude -Isrc -D_XOPEN_SOURCE=700 \
            -DCP_VERSION=\"$(VERSION)\" -DCP_GIT_REV=\"$(GIT_REV)\" \
            -DCP_DATA_DIR=\"$(CURDIR)\" -DCP_INSTALL_DATA_DIR=\"$(DATADIR)\"
PKG_CFLAGS = $(shell pkg-config --cflags cairo freetype2 libpng 2>/dev/null)
PKG_LIBS   = $(shell pkg-config --libs cairo freetype2 libpng 2>/dev/null)
# -fPIC: the same objects make the static and the shared library.
CFLAGS  += $(CSTD) $(WARN) $(OPT) -fPIC -pthread $(PKG_CFLAGS) $(EXTRA_CFLAGS)
LDLIBS  += -lsundials_arkode -lsundials_nvecserial -linih -ljansson -lhpdf \
           $(PKG_LIBS) -lgsl -lgslcblas -lcrypto -lm
LDFLAGS += -pthread $(EXTRA_LDFLAGS)

# One archive per layer, so a layer's tests link only what they use.
# One archive per layer, bottom up: base (status and error messages, file
# output, the data directory, allocation) is what every other layer uses.
LAYERS  := base engine io plot figures report
$(foreach L,$(LAYERS),$(eval SRC_$(L) := $(sort $(wildcard src/$(L)/*.c))))
$(foreach L,$(LAYERS),$(eval OBJ_$(L) := $(patsubst src/%.c,$(BUILD)/obj/%.o,$(SRC_$(L)))))
OBJ_ALL := $(foreach L,$(LAYERS),$(OBJ_$(L)))
SRC_CLI := $(sort $(wildcard src/cli/*.c))
OBJ_CLI := $(patsubst src/%.c,$(BUILD)/obj/%.o,$(SRC_CLI))

LIB     := $(BUILD)/libcrashpulse.a
SONAME  := libcrashpulse.so.$(VERSION_MAJOR)
SOLIB   := $(BUILD)/libcrashpulse.so.$(VERSION)
BIN     := $(BUILD)/crashpulse

TEST_SRC := $(sort $(wildcard tests/test_*.c))
TEST_BIN := $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
# The fuzz harnesses (tests/fuzz/fuzz_NAME.c), one per parser; make test
# replays each on its kept inputs (see "fuzzing" below).
FUZZ_HARNESSES := case units template physics csv uncertainty ev5 mme shard
TEST_BIN += $(patsubst %,$(BUILD)/tests/fuzz_replay_%,$(FUZZ_HARNESSES))
BENCH_SRC := $(sort $(wildcard bench/bench_*.c))
BENCH_BIN := $(patsubst bench/%.c,$(BUILD)/bench/%,$(BENCH_SRC))

DEPS_STAMP := $(BUILD)/.deps-ok

# `make V=1` shows the full compiler command lines.
ifeq ($(V),1)
Q :=
else
Q = @echo "  CC      $<";
endif

.SECONDEXPANSION:
.SECONDARY:
.PHONY: all deps install uninstall test-install test-layers test test-asan update-baselines bench report figures clean check-deps
.PHONY: fuzz fuzz-build test-valgrind
.DEFAULT_GOAL := all

all: $(BIN) $(LIB) $(SOLIB)

# --- dependencies -----------------------------------------------------------
deps:
	@sh .ci/deps install

$(DEPS_STAMP): .ci/deps
	@sh .ci/deps check || sh .ci/deps install
	@mkdir -p $(@D) && touch $@

# --- library and program ----------------------------------------------------
$(BUILD)/obj/%.o: src/%.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(Q)$(CC) $(CPPFLAGS) $(CFLAGS) -MMD -MP -c $< -o $@

define layer_archive
$(BUILD)/libcp_$(1).a: $(OBJ_$(1))
	@mkdir -p $$(@D)
	@rm -f $$@
	$$(AR) rcs $$@ $$^
endef
$(foreach L,$(LAYERS),$(eval $(call layer_archive,$(L))))

$(LIB): $(OBJ_ALL)
	@mkdir -p $(@D)
	@rm -f $@
	$(AR) rcs $@ $^

# The git revision is compiled into the program and the reports: rebuild the
# objects that print it whenever it changes.
REV_STAMP := $(BUILD)/rev.stamp
$(shell mkdir -p $(BUILD) && (echo '$(GIT_REV)' | cmp -s - $(REV_STAMP) || echo '$(GIT_REV)' > $(REV_STAMP)))
$(OBJ_CLI) $(OBJ_report): $(REV_STAMP)
# Likewise the install prefix, compiled into the data directory lookup.
PREFIX_STAMP := $(BUILD)/prefix.stamp
$(shell mkdir -p $(BUILD) && (echo '$(PREFIX)' | cmp -s - $(PREFIX_STAMP) || echo '$(PREFIX)' > $(PREFIX_STAMP)))
$(BUILD)/obj/base/fileio.o: $(PREFIX_STAMP)

# The shared library exports the public cp_ names only (src/libcrashpulse.map).
$(SOLIB): $(OBJ_ALL) src/libcrashpulse.map
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -shared -Wl,-soname,$(SONAME) -Wl,--version-script=src/libcrashpulse.map \
	  -o $@ $(OBJ_ALL) $(LDLIBS)
	ln -sf $(notdir $(SOLIB)) $(BUILD)/$(SONAME)
	ln -sf $(SONAME) $(BUILD)/libcrashpulse.so

$(BUILD)/crashpulse.pc: src/crashpulse.pc.in $(PREFIX_STAMP)
	@mkdir -p $(@D)
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(VERSION)|g' src/crashpulse.pc.in > $@

$(BIN): $(OBJ_CLI) $(LIB)
	$(CC) $(LDFLAGS) $(OBJ_CLI) $(LIB) $(LDLIBS) -o $@

# --- tests ------------------------------------------------------------------
# tests/test_<layer>_<module>.c links the layers it may use: base tests base,
# engine tests the engine and base, io tests io+engine+base, plot tests plot+io+engine+base
# (the shared test helpers run the engine; the plot archive itself needs only
# base, which tests/layers_test.sh checks), report and cli tests everything.
# The runner prints the closing "N passed, N failed" line.
layer_libs = $(if $(filter test_base_%,$(1)),$(BUILD)/libcp_base.a,\
             $(if $(filter test_engine_%,$(1)),$(BUILD)/libcp_engine.a $(BUILD)/libcp_base.a,\
             $(if $(filter test_io_%,$(1)),$(BUILD)/libcp_io.a $(BUILD)/libcp_engine.a $(BUILD)/libcp_base.a,\
             $(if $(filter test_plot_%,$(1)),$(BUILD)/libcp_plot.a $(BUILD)/libcp_io.a $(BUILD)/libcp_engine.a $(BUILD)/libcp_base.a,\
             $(LIB)))))

$(BUILD)/obj/tests/%.o: tests/%.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(Q)$(CC) $(CPPFLAGS) -Itests $(CFLAGS) -MMD -MP -c $< -o $@

TEST_SUPPORT := $(BUILD)/obj/tests/support/testutil.o $(BUILD)/obj/tests/support/enginetest.o \
                $(BUILD)/obj/tests/support/imagecmp.o
# An archive, so that a test program takes only the helpers it calls: the
# image helpers use the plot layer, which engine tests do not link.
TEST_SUPPORT_LIB := $(BUILD)/libcptest.a
$(TEST_SUPPORT_LIB): $(TEST_SUPPORT)
	@rm -f $@
	$(AR) rcs $@ $^

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $$(call layer_libs,$$*) $(TEST_SUPPORT_LIB)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) $(LDFLAGS_$*) $< $(TEST_SUPPORT_LIB) $(call layer_libs,$*) $(LDLIBS) -lcmocka -o $@

# Fault injection by the linker: the solver's set-up fails in this test.
LDFLAGS_test_engine_solver_faults := -Wl,--wrap=ERKStepSetTableNum

$(BUILD)/obj/tests/support/%.o: tests/support/%.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(Q)$(CC) $(CPPFLAGS) -Itests $(CFLAGS) -MMD -MP -c $< -o $@

# The install test builds the example against a staged install; a
# sanitizer build (test-asan) leaves it out, since an uninstrumented program
# cannot link the instrumented library.
ifeq ($(findstring sanitize,$(EXTRA_CFLAGS)),)
TEST_INSTALL := test-install
endif

test: $(TEST_BIN) $(BIN) $(TEST_INSTALL) test-layers
	@CP_BIN=$(abspath $(BIN)) CP_BUILD=$(abspath $(BUILD)) sh tests/run.sh $(TEST_BIN)

# Each layer archive uses only the layers below it (tests/layers_test.sh).
test-layers: $(foreach L,$(LAYERS),$(BUILD)/libcp_$(L).a)
	@CP_BUILD=$(abspath $(BUILD)) sh tests/layers_test.sh

# The programs that compare images with tests/baselines/ (tests/support/imagecmp.h),
# run so that every baseline whose pixels differ is rewritten instead of compared.
BASELINE_TESTS := $(BUILD)/tests/test_report_pdf $(BUILD)/tests/test_plot_golden

update-baselines: $(BASELINE_TESTS) $(BIN)
	@CP_UPDATE_BASELINES=1 CP_BIN=$(abspath $(BIN)) CP_BUILD=$(abspath $(BUILD)) \
	  sh tests/run.sh $(BASELINE_TESTS)
	@git status --short tests/baselines

test-asan:
	$(MAKE) BUILD=build-asan OPT="-O1 -g -fno-omit-frame-pointer" \
	  EXTRA_CFLAGS="-fsanitize=address,undefined -fno-sanitize-recover=all" \
	  EXTRA_LDFLAGS="-fsanitize=address,undefined" test

# --- benchmarks -------------------------------------------------------------
$(BUILD)/obj/bench/%.o: bench/%.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(Q)$(CC) $(CPPFLAGS) -Ibench $(CFLAGS) -MMD -MP -c $< -o $@

$(BUILD)/bench/%: $(BUILD)/obj/bench/%.o $(BUILD)/obj/bench/support/benchutil.o $(LIB)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) $< $(BUILD)/obj/bench/support/benchutil.o $(LIB) $(LDLIBS) -o $@

bench: $(BENCH_BIN) $(BIN)
	@sh bench/run.sh $(BENCH_BIN)

# --- products ---------------------------------------------------------------
report: $(BIN)
	$(BIN) report templates/brach2003.ini -o reports/brach2003.pdf --figures reports/brach2003

figures: $(BIN)
	$(BIN) figures -o reports/figures

# --- installation -------------------------------------------------------------
INSTALL_HEADERS := $(sort $(wildcard include/crashpulse/*.h))
INSTALL_FONTS   := $(sort $(wildcard fonts/*.ttf)) fonts/LICENSE
INSTALL_TMPL    := $(sort $(wildcard templates/*.tmpl templates/*.ini))

install: all $(BUILD)/crashpulse.pc
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(LIBDIR)/pkgconfig $(DESTDIR)$(INCDIR)/crashpulse \
	  $(DESTDIR)$(DATADIR)/fonts $(DESTDIR)$(DATADIR)/templates $(DESTDIR)$(MANDIR)
	install -m 755 $(BIN) $(DESTDIR)$(BINDIR)/crashpulse
	install -m 644 $(LIB) $(DESTDIR)$(LIBDIR)/libcrashpulse.a
	install -m 755 $(SOLIB) $(DESTDIR)$(LIBDIR)/$(notdir $(SOLIB))
	ln -sf $(notdir $(SOLIB)) $(DESTDIR)$(LIBDIR)/$(SONAME)
	ln -sf $(SONAME) $(DESTDIR)$(LIBDIR)/libcrashpulse.so
	install -m 644 $(BUILD)/crashpulse.pc $(DESTDIR)$(LIBDIR)/pkgconfig/crashpulse.pc
	install -m 644 include/crashpulse.h $(DESTDIR)$(INCDIR)/crashpulse.h
	install -m 644 $(INSTALL_HEADERS) $(DESTDIR)$(INCDIR)/crashpulse/
	install -m 644 $(INSTALL_FONTS) $(DESTDIR)$(DATADIR)/fonts/
	install -m 644 $(INSTALL_TMPL) $(DESTDIR)$(DATADIR)/templates/
	install -m 644 src/cli/crashpulse.1 $(DESTDIR)$(MANDIR)/crashpulse.1

# Removes exactly what install wrote, then the directories it made if empty.
uninstall:
	rm -f $(DESTDIR)$(BINDIR)/crashpulse $(DESTDIR)$(LIBDIR)/libcrashpulse.a \
	  $(DESTDIR)$(LIBDIR)/$(notdir $(SOLIB)) $(DESTDIR)$(LIBDIR)/$(SONAME) \
	  $(DESTDIR)$(LIBDIR)/libcrashpulse.so $(DESTDIR)$(LIBDIR)/pkgconfig/crashpulse.pc \
	  $(DESTDIR)$(INCDIR)/crashpulse.h $(DESTDIR)$(MANDIR)/crashpulse.1 \
	  $(addprefix $(DESTDIR)$(INCDIR)/crashpulse/,$(notdir $(INSTALL_HEADERS))) \
	  $(addprefix $(DESTDIR)$(DATADIR)/fonts/,$(notdir $(INSTALL_FONTS))) \
	  $(addprefix $(DESTDIR)$(DATADIR)/templates/,$(notdir $(INSTALL_TMPL)))
	-rmdir $(DESTDIR)$(INCDIR)/crashpulse $(DESTDIR)$(DATADIR)/fonts \
	  $(DESTDIR)$(DATADIR)/templates $(DESTDIR)$(DATADIR) 2>/dev/null

# A staged install, the example built against it with pkg-config (shared and
# static) and run, the installed program run from elsewhere, and uninstall.
# It installs what this build made, with this build's PREFIX, so that
# nothing is rebuilt while other tests link.
test-install: all
	@CP_BUILD=$(abspath $(BUILD)) CP_BUILD_DIR=$(BUILD) CP_PREFIX=$(PREFIX) sh tests/install_test.sh
# --- fuzzing ----------------------------------------------------------------
# One libFuzzer harness per parser: tests/fuzz/fuzz_NAME.c, NAME listed here
# (see tests/fuzz/fuzz_input.h). `make fuzz` builds them with clang and runs
# each for FUZZ_S seconds; `make test` replays each on its kept inputs
# (tests/fuzz/regressions/NAME/, tests/fuzz/seeds/NAME/) through an ordinary
# build of the same harness.
FUZZ_S ?= 60
FUZZ_BUILD := build-fuzz
FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all
# clang warns where gcc does not on code gcc checks: float-to-double of
# library macros (NAN, HPDF_REAL) and a vsnprintf passing its caller's format
FUZZ_WARN := -Wno-unknown-warning-option -Wno-double-promotion -Wno-format-nonliteral

$(BUILD)/fuzz/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_input.h tests/fuzz/fuzz_files.h tests/fuzz/fuzz_trace.h $(LIB)
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) -Itests $(CFLAGS) -fsanitize=fuzzer $< $(LIB) $(LDFLAGS) $(LDLIBS) -o $@

fuzz-build: $(patsubst %,$(BUILD)/fuzz/fuzz_%,$(FUZZ_HARNESSES))

fuzz:
	$(MAKE) BUILD=$(FUZZ_BUILD) CC=clang OPT="-O1 -g -fno-omit-frame-pointer" \
	  EXTRA_CFLAGS="-fsanitize=fuzzer-no-link $(FUZZ_SAN) $(FUZZ_WARN)" \
	  EXTRA_LDFLAGS="$(FUZZ_SAN)" fuzz-build
	@sh tests/fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_S) $(FUZZ_HARNESSES)

$(BUILD)/obj/tests/fuzz/replay_%.o: tests/fuzz/replay.c tests/fuzz/fuzz_input.h | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(Q)$(CC) $(CPPFLAGS) -Itests -DFUZZ_NAME=\"$*\" $(CFLAGS) -c $< -o $@
$(BUILD)/obj/tests/fuzz/fuzz_%.o: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_input.h | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(Q)$(CC) $(CPPFLAGS) -Itests $(CFLAGS) -MMD -MP -c $< -o $@
$(BUILD)/tests/fuzz_replay_%: $(BUILD)/obj/tests/fuzz/replay_%.o $(BUILD)/obj/tests/fuzz/fuzz_%.o \
                              $(LIB) $(TEST_SUPPORT)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) $(filter %.o,$^) $(LIB) $(LDLIBS) -lcmocka -o $@

# --- valgrind ---------------------------------------------------------------
# Every test program under memcheck, from a build without sanitizers; a
# program that the tool faults (any error, any byte definitely, indirectly or
# possibly lost) fails. The commands the tests start are not traced.
VALGRIND := valgrind --quiet --error-exitcode=99 --leak-check=full \
            --errors-for-leak-kinds=definite,indirect,possible \
            --show-leak-kinds=definite,indirect,possible --track-origins=yes

test-valgrind:
	$(MAKE) BUILD=build-valgrind OPT="-O1 -g" $(patsubst $(BUILD)/%,build-valgrind/%,$(TEST_BIN)) build-valgrind/crashpulse
	@CP_BIN=$(abspath build-valgrind/crashpulse) CP_BUILD=$(abspath build-valgrind) \
	  CP_TEST_WRAP="$(VALGRIND)" sh tests/run.sh $(patsubst $(BUILD)/%,build-valgrind/%,$(TEST_BIN))

clean:
	rm -rf build build-asan build-fuzz build-valgrind

-include $(shell find $(BUILD) build-asan -name '*.d' 2>/dev/null)
