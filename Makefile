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
#
# Dependencies come from Debian packages only; `make` checks them first and
# runs `make deps` when one is missing (the package list is in .ci/deps).
# PKG_* are expanded lazily, after the dependency check has run.

VERSION := 0.1.0
GIT_REV := $(shell git describe --always --dirty --abbrev=12 2>/dev/null || echo unknown)

CC      ?= cc
BUILD   ?= build
CSTD    := -std=c11
WARN    := -Wall -Wextra -Werror -Wpedantic -Wshadow -Wstrict-prototypes \
           -Wmissing-prototypes -Wpointer-arith -Wcast-qual -Wvla \
           -Wformat=2 -Wno-format-truncation -Wundef -Wdouble-promotion -Wno-error=double-promotion
OPT     ?= -O2 -g
CPPFLAGS += -Iinclude -Isrc -D_XOPEN_SOURCE=700 \
            -DCP_VERSION=\"$(VERSION)\" -DCP_GIT_REV=\"$(GIT_REV)\" \
            -DCP_DATA_DIR=\"$(CURDIR)\"
PKG_CFLAGS = $(shell pkg-config --cflags cairo freetype2 libpng 2>/dev/null)
PKG_LIBS   = $(shell pkg-config --libs cairo freetype2 libpng 2>/dev/null)
CFLAGS  += $(CSTD) $(WARN) $(OPT) $(PKG_CFLAGS) $(EXTRA_CFLAGS)
LDLIBS  += -lsundials_arkode -lsundials_nvecserial -linih -ljansson -lhpdf -lgsl -lgslcblas \
           $(PKG_LIBS) -lcrypto -lm
LDFLAGS += $(EXTRA_LDFLAGS)

# One archive per layer, so a layer's tests link only what they use.
LAYERS  := engine io plot report
$(foreach L,$(LAYERS),$(eval SRC_$(L) := $(sort $(wildcard src/$(L)/*.c))))
$(foreach L,$(LAYERS),$(eval OBJ_$(L) := $(patsubst src/%.c,$(BUILD)/obj/%.o,$(SRC_$(L)))))
OBJ_ALL := $(foreach L,$(LAYERS),$(OBJ_$(L)))
SRC_CLI := $(sort $(wildcard src/cli/*.c))
OBJ_CLI := $(patsubst src/%.c,$(BUILD)/obj/%.o,$(SRC_CLI))

LIB     := $(BUILD)/libcrashpulse.a
BIN     := $(BUILD)/crashpulse

TEST_SRC := $(sort $(wildcard tests/test_*.c))
TEST_BIN := $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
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
.PHONY: all deps test test-asan update-baselines bench report figures clean check-deps
.DEFAULT_GOAL := all

all: $(BIN) $(LIB)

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

$(BIN): $(OBJ_CLI) $(LIB)
	$(CC) $(LDFLAGS) $(OBJ_CLI) $(LIB) $(LDLIBS) -o $@

# --- tests ------------------------------------------------------------------
# tests/test_<layer>_<module>.c links the layers it may use: engine tests the
# engine only, io tests io+engine, plot tests plot+io (the engine archive
# only for fileio's status helpers), report and cli tests everything. The runner prints the closing "N passed, N failed" line.
layer_libs = $(if $(filter test_engine_%,$(1)),$(BUILD)/libcp_engine.a,\
             $(if $(filter test_io_%,$(1)),$(BUILD)/libcp_io.a $(BUILD)/libcp_engine.a,\
             $(if $(filter test_plot_%,$(1)),$(BUILD)/libcp_plot.a $(BUILD)/libcp_io.a $(BUILD)/libcp_engine.a,\
             $(LIB))))

$(BUILD)/obj/tests/%.o: tests/%.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(Q)$(CC) $(CPPFLAGS) -Itests $(CFLAGS) -MMD -MP -c $< -o $@

TEST_SUPPORT := $(BUILD)/obj/tests/support/testutil.o $(BUILD)/obj/tests/support/enginetest.o \
                $(BUILD)/obj/tests/support/imagecmp.o

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $$(call layer_libs,$$*) $(TEST_SUPPORT)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) $(LDFLAGS_$*) $< $(TEST_SUPPORT) $(call layer_libs,$*) $(LDLIBS) -lcmocka -o $@

# Fault injection by the linker: the solver's set-up fails in this test.
LDFLAGS_test_engine_solver_faults := -Wl,--wrap=ERKStepSetTableNum

$(BUILD)/obj/tests/support/%.o: tests/support/%.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(Q)$(CC) $(CPPFLAGS) -Itests $(CFLAGS) -MMD -MP -c $< -o $@

test: $(TEST_BIN) $(BIN)
	@CP_BIN=$(abspath $(BIN)) CP_BUILD=$(abspath $(BUILD)) sh tests/run.sh $(TEST_BIN)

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

clean:
	rm -rf build build-asan

-include $(shell find $(BUILD) build-asan -name '*.d' 2>/dev/null)
