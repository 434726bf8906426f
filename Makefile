# Makefile - saccade: batch study engine for the oculomotor plant.
#
#   make                 build build/saccade (installs missing packages first)
#   make test            unit, reference and command-line tests
#   make bench           speed benchmarks (not part of the tests)
#   make study-NAME      run studies/NAME.yaml into out/NAME/
#   make studies         every study;  make study-thesis: every thesis figure
#   make report          out/report.html
#   make fuzz            libFuzzer run of the study parser (FUZZ_SECONDS)
#   make SANITIZE=1 test the same with ASan and UBSan, in build/asan/
#   make MPI=1           build/mpi/saccade with run --mpi (Open MPI), see README

# ---- user settings ---------------------------------------------------------
CC        ?= cc
OPT       ?= -O2
SANITIZE  ?=
MPI       ?=
MPICC     ?= mpicc
JOBS      ?=
FUZZ_SECONDS ?= 60
# ----------------------------------------------------------------------------

ifeq ($(SANITIZE),)
BUILD := build
SANFLAGS :=
else
BUILD := build/asan
SANFLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
endif

# ---- the optional MPI build (issue 7): make MPI=1 -------------------------
# Everything goes to build/mpi (build/mpi/asan with SANITIZE=1), so the normal
# build never sees it.  src/run/mpi/*.c joins the library; it and cli_study.c are
# compiled with -DSAC_MPI and Open MPI's include flags (from mpicc), and the
# binaries link Open MPI's libraries: the same $(CC) and warnings as the rest.
MPI_SRC :=
ifneq ($(MPI),)
BUILD := $(patsubst build%,build/mpi%,$(BUILD))
MPI_SRC := $(wildcard src/run/mpi/*.c)
MPI_CFLAGS := $(shell $(MPICC) --showme:compile 2>/dev/null)
MPI_LIBS := $(shell $(MPICC) --showme:link 2>/dev/null)
ifeq ($(MPI_LIBS),)
$(error MPI=1: '$(MPICC) --showme:link' gave nothing: install Open MPI (apt-get install libopenmpi-dev openmpi-bin))
endif
$(MPI_SRC:%.c=$(BUILD)/obj/%.o) $(BUILD)/obj/src/cli/cli_study.o: private CPPFLAGS += -DSAC_MPI $(MPI_CFLAGS)
$(BUILD)/saccade $(BUILD)/tests/%: private LDLIBS_ALL += $(MPI_LIBS)
.DEFAULT_GOAL := all # the .d below must not become the default goal
-include $(wildcard $(BUILD)/obj/src/run/mpi/*.d)
endif

# ---- the GL backends (issue 15): make GL=osmesa | GL=egl -------------------
# render/gl_osmesa.c (package osmesa) and render/gl_egl.c (egl + opengl:
# GLVND, -lEGL -lOpenGL) are each compiled, with -DRND_GL_OSMESA /
# -DRND_GL_EGL, when the build wants it and its packages are present; the
# run picks one (SACCADE_GL, render/gl.h).  Default: both where present.  A
# one-backend build goes to build/gl-egl (build/gl-egl/asan, ...), so it
# never mixes with the normal one.  GL_FOUND is expanded when config.mk is
# written, i.e. after .ci/deps installed what it could.
GL        ?=
GL_PC_osmesa := osmesa
GL_PC_egl := egl opengl
GL_DEF_osmesa := -DRND_GL_OSMESA
GL_DEF_egl := -DRND_GL_EGL
ifneq ($(filter-out osmesa egl,$(GL)),)
$(error GL=$(GL): accepted values: osmesa, egl, or both (the default: every one present))
endif
ifneq ($(GL),)
BUILD := $(patsubst build%,build/gl-$(subst $(eval) ,-,$(strip $(GL)))%,$(BUILD))
endif
GL_FOUND = $(foreach b,$(or $(strip $(GL)),osmesa egl),$(if $(shell pkg-config --exists $(GL_PC_$(b)) && echo y),$(b)))
GL_PKGS = $(foreach b,$(GL_FOUND),$(GL_PC_$(b)))
GL_DEFS = $(foreach b,$(GL_FOUND),$(GL_DEF_$(b)))

WARN := -Wall -Wextra -Wshadow -Wmissing-prototypes -Wstrict-prototypes \
        -Wpointer-arith -Wwrite-strings -Wformat=2 -Wundef -Wvla \
        -Wold-style-definition -Wnull-dereference -Wdouble-promotion -Werror=implicit-function-declaration
PKGS := libpng freetype2 libfyaml gsl
PKGS += libwebpmux libwebpdemux
SUNDIALS_LIBS := -lsundials_cvode -lsundials_ida -lsundials_nvecserial \
                 -lsundials_sunmatrixdense -lsundials_sunlinsoldense

# Package flags are computed once, after the deps step, into config.mk.
-include $(BUILD)/config.mk

VERSION := 0.1.0
GIT_COMMIT := $(shell git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
CPPFLAGS := -D_GNU_SOURCE -DSAC_VERSION='"$(VERSION)"' -Isrc -I.
# -pthread: render/png.c deflates a PNG's slices on threads (joined before
# it returns, so the runner's fork discipline is untouched); -lz: it calls
# zlib itself (zlib1g-dev comes with libpng-dev; named here rather than in
# PKGS, which an existing build's config.mk would not pick up)
CFLAGS_ALL := -std=c11 $(OPT) -g -pthread $(WARN) $(SANFLAGS) $(PKG_CFLAGS) -MMD -MP
LDLIBS_ALL := $(PKG_LIBS) $(SUNDIALS_LIBS) -lz -lm -pthread

# Every .c under src/ (but main.c and the optional MPI layer) and render/ is
# part of the library: a new file needs no Makefile edit.
LIB_SRC := $(filter-out src/cli/main.c src/run/mpi/%,$(shell find src -name '*.c' | LC_ALL=C sort)) \
           $(wildcard render/*.c) $(MPI_SRC)
LIB_OBJ := $(LIB_SRC:%.c=$(BUILD)/obj/%.o)
TEST_SRC := $(wildcard tests/unit_*.c)
TEST_BIN := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
BENCH_SRC := $(wildcard tests/bench_*.c)
BENCH_BIN := $(BENCH_SRC:tests/%.c=$(BUILD)/tests/%)
SACCADE := $(BUILD)/saccade

.PHONY: all deps test bench studies study-thesis report fuzz clean golden memcheck
# keep the test objects make would delete as intermediates
.SECONDARY:
all: $(SACCADE)

# ---- dependencies: check, install when possible ----------------------------
deps: $(BUILD)/.deps-ok
$(BUILD)/.deps-ok: .ci/deps
	@mkdir -p $(BUILD)
	@GL='$(GL)' sh .ci/deps
	@touch $@

$(BUILD)/config.mk: $(BUILD)/.deps-ok
	@gl='$(GL_FOUND)'; [ -n "$$gl" ] || { echo "no GL backend: pkg-config finds none of $(or $(GL),osmesa egl) (.ci/deps)" >&2; exit 1; }
	@printf 'PKG_CFLAGS := %s\nPKG_LIBS := %s\n' \
	  "$$(pkg-config --cflags $(PKGS) $(GL_PKGS)) $(GL_DEFS)" "$$(pkg-config --libs $(PKGS) $(GL_PKGS))" > $@

# Objects rebuild when the flags change: the flags live in a file that is
# rewritten only when its content differs.
# vec.c holds the solvers' inner loops (vec.h): -O3 vectorizes them (12 %
# off a complete-model job, bench side by side); no contraction into FMAs,
# whatever the compiler's default, keeps them bit-identical to the library's
# (tests/unit_vec.c).
VEC_CFLAGS := -O3 -ffp-contract=off
FLAGS_LINE := $(CC) $(CPPFLAGS) $(CFLAGS_ALL) vec: $(VEC_CFLAGS)
$(BUILD)/.flags: FORCE $(BUILD)/config.mk
	@mkdir -p $(BUILD)
	@echo '$(FLAGS_LINE)' | cmp -s - $@ || echo '$(FLAGS_LINE)' > $@
FORCE:

$(BUILD)/obj/src/solve/vec.o: CFLAGS_ALL += $(VEC_CFLAGS)

$(BUILD)/obj/%.o: %.c $(BUILD)/.flags
	@mkdir -p $(dir $@)
	@echo "CC $<"
	@$(CC) $(CPPFLAGS) $(CFLAGS_ALL) -c $< -o $@

# The commit is baked into a few objects only, so a new commit recompiles
# those: the runner writes it into study.json, and the engine id goes into
# the job key, the results records and the shard manifest, so that results
# of different builds never mix on --resume or merge.  The id is
# VERSION+COMMIT.SRCHASH: the short commit says where a build came from, and
# the hash of every source file and this Makefile (their contents in path
# order) changes whenever the computation can, committed or not, with or
# without git (a dirty flag could not tell two modified trees apart).
# tests/cli_engine.sh recomputes the hash.
ENGINE_SRC := $(shell find src render -name '*.[ch]' | LC_ALL=C sort) Makefile
SRC_HASH := $(shell cat $(ENGINE_SRC) | sha256sum | cut -c1-8)
ENGINE_ID := $(VERSION)+$(shell git rev-parse --short=8 HEAD 2>/dev/null || echo unknown).$(SRC_HASH)
ENGINE_OBJ := $(addprefix $(BUILD)/obj/src/,run/runner.o job/jobkey.o run/merge.o run/shard.o run/mpi/farm.o cli/main.o)
$(BUILD)/obj/src/run/runner.o: $(BUILD)/.commit
$(BUILD)/obj/src/run/runner.o: CPPFLAGS += -DSAC_GIT_COMMIT='"$(GIT_COMMIT)"'
$(ENGINE_OBJ): $(BUILD)/.commit
$(ENGINE_OBJ): CPPFLAGS += -DSAC_ENGINE_ID='"$(ENGINE_ID)"'
# FORCE must be phony: under the bare .SECONDARY: above, a missing FORCE
# does not make its targets out of date, and the stamps never changed.
.PHONY: FORCE
$(BUILD)/.commit: FORCE
	@mkdir -p $(BUILD)
	@echo '$(GIT_COMMIT) $(ENGINE_ID)' | cmp -s - $@ || echo '$(GIT_COMMIT) $(ENGINE_ID)' > $@

$(BUILD)/libsaccade.a: $(LIB_OBJ)
	@rm -f $@
	@ar rcs $@ $^

$(SACCADE): $(BUILD)/obj/src/cli/main.o $(BUILD)/libsaccade.a
	@echo "LD $@"
	@$(CC) $(SANFLAGS) -o $@ $^ $(LDLIBS_ALL)

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(BUILD)/libsaccade.a
	@mkdir -p $(dir $@)
	@echo "LD $@"
	@$(CC) $(SANFLAGS) -o $@ $^ $(LDLIBS_ALL)

# ---- tests and benchmarks --------------------------------------------------
test: $(SACCADE) $(TEST_BIN)
	@# an MPI build left from older sources would fail tests/cli_mpi.sh's
	@# comparison with the local binary: bring it up to date first
	@if [ -z "$(MPI)" ] && [ -x build/mpi/saccade ] && command -v $(MPICC) >/dev/null 2>&1; then \
	    $(MAKE) --no-print-directory -s MPI=1 SANITIZE= build/mpi/saccade; fi
	@BUILD=$(BUILD) SACCADE=$(SACCADE) sh tests/run $(TEST_BIN)

bench: $(SACCADE) $(BENCH_BIN)
	@for b in $(BENCH_BIN); do $$b || exit 1; done
	@BUILD=$(BUILD) SACCADE=$(SACCADE) sh tests/bench_runner.sh
	@SACCADE=$(SACCADE) sh tests/bench_sens_study.sh
	@sh tests/bench_mpi.sh

# valgrind memcheck of a small study and of simulate (about 30 s)
memcheck: $(SACCADE)
	@SACCADE=$(SACCADE) sh tests/memcheck.sh

# ---- studies and report ----------------------------------------------------
study-%: $(SACCADE) studies/%.yaml
	$(SACCADE) run studies/$*.yaml $(if $(JOBS),-j $(JOBS))

THESIS_STUDIES := eye3d muscle-curves activation saccades glissade
study-thesis: $(SACCADE)
	@for s in $(THESIS_STUDIES); do $(SACCADE) run studies/$$s.yaml $(if $(JOBS),-j $(JOBS)) || exit 1; done

studies: $(SACCADE)
	@for f in studies/*.yaml; do $(SACCADE) run $$f $(if $(JOBS),-j $(JOBS)) || exit 1; done

report: studies
	$(SACCADE) report --out out

# ---- fuzzing (tests/fuzz/fuzz_study.c, issue 6) -----------------------------
# libFuzzer + ASan + UBSan build of the study parser and what it links; the
# seeds in tests/fuzz/corpus stay untouched, new inputs go to build/fuzz/corpus,
# crashes to build/fuzz/crash-*.
FUZZ_CC ?= clang
FUZZ_SRC := tests/fuzz/fuzz_study.c $(wildcard src/study/*.c) src/job/sim_config.c src/plant/params.c src/plant/curves.c src/plant/input.c \
            src/util/util.c $(wildcard src/sens/*.c)
build/fuzz/fuzz_study: $(FUZZ_SRC) $(shell find src -name '*.h')
	@mkdir -p $(dir $@)
	$(FUZZ_CC) -std=c11 -g -O1 -D_GNU_SOURCE -DSTUDY_JOBS_HARD_LIMIT=20000L -Isrc -I. \
	  -fsanitize=fuzzer,address,undefined \
	  -fno-sanitize-recover=undefined $$(pkg-config --cflags libfyaml gsl) $(FUZZ_SRC) -o $@ \
	  $$(pkg-config --libs libfyaml gsl) -lm

fuzz: build/fuzz/fuzz_study
	@mkdir -p build/fuzz/corpus
	build/fuzz/fuzz_study -max_total_time=$(FUZZ_SECONDS) -max_len=8192 -timeout=20 \
	  -dict=tests/fuzz/study.dict -artifact_prefix=build/fuzz/ build/fuzz/corpus tests/fuzz/corpus

# Regenerate the renderer's golden images on purpose (after a deliberate
# change of the look); unit_render compares against them with a tolerance.
golden: $(BUILD)/tests/unit_render $(BUILD)/tests/unit_eye3d
	@mkdir -p tests/golden
	GOLDEN_UPDATE=1 $(BUILD)/tests/unit_render
	GOLDEN_UPDATE=1 $(BUILD)/tests/unit_eye3d

clean:
	rm -rf build

-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
