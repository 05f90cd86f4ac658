# drl - closed-loop feed control for rotary blasthole drills
# Plain make: `make demo` and `make check` do everything, deps included.

PREFIX ?= /usr/local
BINDIR ?= $(PREFIX)/bin
MANDIR ?= $(PREFIX)/share/man/man1
DESTDIR ?=

CC ?= cc
CFLAGS ?= -O2 -g
WARN = -Wall -Wextra -Wshadow -Wstrict-prototypes
ifeq ($(WERROR),1)
WARN += -Werror
endif
ALL_CFLAGS = -std=c11 -D_DEFAULT_SOURCE -pthread $(WARN) $(CFLAGS) $(EXTRA_CFLAGS)
NLOPT_LIBS = $(shell pkg-config --libs nlopt 2>/dev/null || echo -lnlopt)
LDLIBS = $(NLOPT_LIBS) -lm -pthread

BUILD ?= build
# Three layers, each in its folder, each seeing only itself and those below
# (tests/layout/layers.py holds them to it): src/ the core library, lang/
# the language, cli/ the command line.
CORE_SRC = $(sort $(wildcard src/*.c src/*/*.c))
CORE_HDR = $(sort $(wildcard src/*.h src/*/*.h))
# the REPL is built with the program: it alone needs the line editor
REPL_SRC = lang/repl.c
LANG_SRC = $(filter-out $(REPL_SRC),$(sort $(wildcard lang/*.c)))
LANG_HDR = $(sort $(wildcard lang/*.h))
CLI_SRC = $(sort $(wildcard cli/*.c))
CLI_HDR = $(sort $(wildcard cli/*.h))
CORE_OBJ = $(CORE_SRC:%.c=$(BUILD)/%.o)
LANG_OBJ = $(LANG_SRC:%.c=$(BUILD)/%.o)
REPL_OBJ = $(REPL_SRC:%.c=$(BUILD)/%.o)
CLI_OBJ = $(CLI_SRC:%.c=$(BUILD)/%.o)
LIB = $(BUILD)/libdrl.a
LANG_LIB = $(BUILD)/libdrl-lang.a
DRL = $(BUILD)/drl
# each layer's include path: its own folder and those below, no higher
CORE_INC = -Isrc
LANG_INC = -Isrc -Ilang
CLI_INC = -Isrc -Ilang -Icli

UNIT_SRC = $(wildcard tests/unit/test_*.c)
UNIT_BIN = $(UNIT_SRC:tests/unit/%.c=$(BUILD)/tests/%)
SCORE_BIN = $(BUILD)/tests/test_scorecard

# Debian packages the build and the tests need (bookworm names)
DEPS = gcc make pkg-config libcmocka-dev libedit-dev libnlopt-dev libmodbus-dev python3-pandas mbpoll gnuplot-nox \
       libopenmpi-dev openmpi-bin nodejs
# npm too, unless one is there already (a nodejs from elsewhere carries its
# own, which Debian's npm package would fight)
DEPS += $(if $(shell command -v npm 2>/dev/null),,npm)
# the independent EtherNet/IP peers (tests/peers): npm packages, pinned by
# its package-lock.json, installed beside it; without them the peer suite
# skips, saying why
PEERS = tests/peers

.PHONY: all check test demo bench asan deps install uninstall clean plctests peertests fieldtests plottests \
        unit scorecard clitests recon-search fuzz fuzz-replay repl-noedit layers \
        asan-suites test-bin embed-lib mpitests

all: $(DRL) embed-lib

$(BUILD)/src/%.o: src/%.c $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $(CORE_INC) -c $< -o $@

$(BUILD)/lang/%.o: lang/%.c $(CORE_HDR) $(LANG_HDR)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $(LANG_INC) $(EDIT_CFLAGS) -c $< -o $@

$(BUILD)/cli/%.o: cli/%.c $(CORE_HDR) $(LANG_HDR) $(CLI_HDR)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $(CLI_INC) $(MODBUS_CFLAGS) -c $< -o $@

$(LIB): $(CORE_OBJ)
	rm -f $@
	$(AR) rcs $@ $^

$(LANG_LIB): $(LANG_OBJ)
	rm -f $@
	$(AR) rcs $@ $^

# ---- the library for embedding (man/drl.3): core and language in one,
# libdrl.so.0 (position-independent objects of their own) exporting only
# what the public headers declare, and libdrl.a for static linking
SO_VERSION = 0.1.0
SO_NAME = libdrl.so.0
SO_LIB = $(BUILD)/libdrl.so.$(SO_VERSION)
STATIC_LIB = $(BUILD)/embed/libdrl.a
PUB_HDR = src/drl.h $(wildcard src/*/drl_*.h) lang/lang.h
PIC_OBJ = $(CORE_SRC:%.c=$(BUILD)/pic/%.o) $(LANG_SRC:%.c=$(BUILD)/pic/%.o)

$(BUILD)/pic/src/%.o: src/%.c $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -fPIC $(CORE_INC) -c $< -o $@

$(BUILD)/pic/lang/%.o: lang/%.c $(CORE_HDR) $(LANG_HDR)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -fPIC $(LANG_INC) -c $< -o $@

# the export list: every defined global whose name a public header
# spells; all else (the lexer's, the evaluator's, the arena's) is local
$(BUILD)/libdrl.map: $(PUB_HDR) $(PIC_OBJ)
	grep -ho 'drl_[A-Za-z0-9_]*' $(PUB_HDR) | LC_ALL=C sort -u >$@.names
	{ echo 'DRL_0 {'; echo '  global:'; \
	  nm -g --defined-only $(PIC_OBJ) | awk 'NF == 3 {print $$3}' | LC_ALL=C sort -u | \
	  LC_ALL=C comm -12 - $@.names | sed 's/.*/    &;/'; \
	  echo '  local: *;'; echo '};'; } >$@.tmp
	mv $@.tmp $@

$(SO_LIB): $(PIC_OBJ) $(BUILD)/libdrl.map
	$(CC) -shared -Wl,-soname,$(SO_NAME) -Wl,--version-script=$(BUILD)/libdrl.map \
	  -Wl,-z,defs $(PIC_OBJ) $(LDLIBS) $(LDFLAGS) -o $@
	ln -sf libdrl.so.$(SO_VERSION) $(BUILD)/$(SO_NAME)
	ln -sf libdrl.so.$(SO_VERSION) $(BUILD)/libdrl.so

$(STATIC_LIB): $(CORE_OBJ) $(LANG_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $^

# drl.pc, written at install time: it names the folders installed into
DRL_PC = 'prefix=$(PREFIX)' 'libdir=$(LIBDIR_SO)' 'includedir=$(INCLUDEDIR)' \
  'stdlibdir=$(LIBDIR)' '' 'Name: drl' \
  'Description: closed-loop feed control for rotary blasthole drills: the .drl language and its core' \
  'Version: $(SO_VERSION)' 'Libs: -L$${libdir} -ldrl' 'Libs.private: $(strip $(LDLIBS))' \
  'Cflags: -I$${includedir}/drl'

embed-lib: $(SO_LIB) $(STATIC_LIB)

# line editing: libedit (BSD) when pkg-config finds it, unless NO_LIBEDIT=1;
# plain input otherwise.  GNU readline (GPL) only when asked: READLINE=1.
ifeq ($(READLINE),1)
EDIT_LIBS := -lreadline
EDIT_CFLAGS := -DDRL_EDITLINE -DDRL_GNU_READLINE
else
ifneq ($(NO_LIBEDIT),1)
EDIT_LIBS := $(shell pkg-config --libs libedit 2>/dev/null)
endif
ifneq ($(EDIT_LIBS),)
EDIT_CFLAGS := -DDRL_EDITLINE
endif
endif

# drl plc, the virtual PLC, serves Modbus through libmodbus (LGPL); the
# core's field runs use their own checked client (src/field/mbtcp.c)
MODBUS_CFLAGS = $(shell pkg-config --cflags libmodbus 2>/dev/null)
MODBUS_LIBS = $(shell pkg-config --libs libmodbus 2>/dev/null || echo -lmodbus)

# scale-out over machines: MPI (Open MPI, BSD-licensed) when pkg-config
# finds ompi-c, unless MPI=0; cli/mpi.c alone sees it, and without it is a
# stub that says "one process"
ifneq ($(MPI),0)
MPI_PC := $(shell pkg-config --exists ompi-c 2>/dev/null && echo ompi-c)
endif
ifneq ($(MPI_PC),)
MPI_CFLAGS := -DDRL_MPI $(shell pkg-config --cflags $(MPI_PC))
MPI_LIBS := $(shell pkg-config --libs $(MPI_PC))
endif

# (MPI's folders first: <mpi.h> is the library's, "mpi.h" ours)
$(BUILD)/cli/mpi.o: cli/mpi.c cli/mpi.h $(CORE_HDR)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $(MPI_CFLAGS) $(CLI_INC) -c $< -o $@

$(DRL): $(CLI_OBJ) $(REPL_OBJ) $(LANG_LIB) $(LIB)
	$(CC) $(CLI_OBJ) $(REPL_OBJ) $(LANG_LIB) $(LIB) $(LDLIBS) $(MODBUS_LIBS) $(EDIT_LIBS) $(MPI_LIBS) $(LDFLAGS) -o $@

# the layout stays true: no upward include, no loop of calls between files
layers: $(CORE_OBJ) $(LANG_OBJ) $(REPL_OBJ) $(CLI_OBJ)
	python3 tests/layout/layers.py . $^
	sh tests/layout/run.sh

$(BUILD)/tests:
	mkdir -p $(BUILD)/tests

CMOCKA_CFLAGS = $(shell pkg-config --cflags cmocka 2>/dev/null)
CMOCKA_LIBS = $(shell pkg-config --libs cmocka 2>/dev/null || echo -lcmocka)

$(BUILD)/tests/%: tests/unit/%.c $(LIB) | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) $(CMOCKA_CFLAGS) -Isrc $< $(LIB) $(CMOCKA_LIBS) $(LDLIBS) $(LDFLAGS) -o $@

# every allocation through a counter (the step loop must make none)
$(BUILD)/tests/test_noalloc: tests/unit/test_noalloc.c $(LIB) | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) $(CMOCKA_CFLAGS) -Isrc $< $(LIB) $(CMOCKA_LIBS) $(LDLIBS) \
	  -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc $(LDFLAGS) -o $@

$(SCORE_BIN): tests/scorecard/test_scorecard.c $(LIB) | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) $(CMOCKA_CFLAGS) -Isrc $< $(LIB) $(CMOCKA_LIBS) $(LDLIBS) $(LDFLAGS) -o $@

# ---- set-up: install what is missing (apt-get as root, else say how)
deps:
	@missing=""; for p in $(DEPS); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" \
	    || missing="$$missing $$p"; done; \
	if [ -z "$$missing" ]; then exit 0; fi; \
	if [ "$$(id -u)" = 0 ]; then \
	  echo "deps: installing$$missing"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	else \
	  echo "deps: missing Debian packages:$$missing"; \
	  echo "deps: run: sudo apt-get install -y$$missing"; exit 1; \
	fi
	@cd $(PEERS) && if [ node_modules/.package-lock.json -nt package-lock.json ]; then exit 0; fi; \
	if ! command -v npm >/dev/null 2>&1; then \
	  echo "deps: no npm: the EtherNet/IP peer tests will be skipped"; exit 0; fi; \
	echo "deps: installing the EtherNet/IP peers (npm ci in $(PEERS))"; \
	if timeout 300 npm ci --no-audit --no-fund --loglevel=error --fetch-retries=1 \
	  >npm-ci.log 2>&1; then rm -f npm-ci.log; \
	else echo "deps: npm could not install $(PEERS) (the registry unreachable?): the EtherNet/IP" \
	  "peer tests will be skipped; npm said:"; tail -3 npm-ci.log; rm -f npm-ci.log; \
	  rm -rf node_modules; mkdir node_modules; \
	  echo "npm ci failed at $$(date -u +%FT%TZ), the registry unreachable?" >node_modules/.drl-deps; fi

# ---- tests
unit: $(UNIT_BIN)
	@fail=0; for t in $(UNIT_BIN); do $$t || fail=1; done; exit $$fail

scorecard: $(SCORE_BIN)
	$(SCORE_BIN)

# the virtual PLC as a real server on 127.0.0.1, with a libmodbus client
$(BUILD)/tests/test_plc: tests/plc/test_plc.c tests/plc/plc_spawn.h | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) $(MODBUS_CFLAGS) $< $(MODBUS_LIBS) -lm $(LDFLAGS) -o $@

# drl's own Modbus driver against the same server
$(BUILD)/tests/test_drv: tests/plc/test_drv.c tests/plc/plc_spawn.h $(LIB) | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) $(MODBUS_CFLAGS) -Isrc $< $(LIB) $(LDLIBS) $(MODBUS_LIBS) $(LDFLAGS) -o $@

# drl's EtherNet/IP driver against drl plc --proto enip
$(BUILD)/tests/test_enip_drv: tests/plc/test_enip_drv.c tests/plc/plc_spawn.h $(LIB) | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) -Isrc $< $(LIB) $(LDLIBS) $(LDFLAGS) -o $@

# many clients at once, stalled, flooding or sending garbage
$(BUILD)/tests/test_clients: tests/plc/test_clients.c tests/plc/plc_spawn.h | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) $< -lm $(LDFLAGS) -o $@

# the EtherNet/IP server's edges, on raw sockets (no client code of drl's)
$(BUILD)/tests/test_enip_server: tests/plc/test_enip_server.c | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) $(CMOCKA_CFLAGS) $< $(CMOCKA_LIBS) -lm $(LDFLAGS) -o $@

# ---- the suites, each run by tests/suites.sh whatever the others did,
# which ends with one line for all: a suite is a script (tests/cli/tune.sh
# is the suite cli/tune) or 'NAME=COMMAND'.  The targets below run theirs
# the same way; check and asan run them all, after a build (a build that
# fails stops them: there is nothing to test).
PLC_BIN = $(BUILD)/tests/test_plc $(BUILD)/tests/test_drv $(BUILD)/tests/test_clients \
          $(BUILD)/tests/test_enip_server $(BUILD)/tests/test_enip_drv
TEST_BIN = $(UNIT_BIN) $(SCORE_BIN) $(PLC_BIN)
PLC_SUITES = 'plc=$(BUILD)/tests/test_plc' 'plc/drv=$(BUILD)/tests/test_drv' \
             'plc/clients=$(BUILD)/tests/test_clients' 'plc/enip=$(BUILD)/tests/test_enip_server' \
             'plc/enip-drv=$(BUILD)/tests/test_enip_drv'
# drl plc over EtherNet/IP against independent peers (npm's st-ethernet-ip
# and nodepccc; skipped without them)
PEER_SUITES = $(PEERS)/enip_peer.sh
# field runs against a real drl plc process, with faults injected (Modbus,
# EtherNet/IP)
FIELD_SUITES = tests/field/run.sh tests/field/enip.sh
# a virtual drill from a script (drl plc FILE --model NAME), and the
# commissioning rehearsal on one
FIELD_SUITES += tests/plc/plc_model.sh tests/plc/rehearsal.sh
# figures through gnuplot and without it, reports, drl plot and drl report
PLOT_SUITES = tests/plot/run.sh tests/plot/report.sh tests/plot/loop.sh tests/plot/depth.sh
CLI_SUITES = tests/cli/run.sh tests/cli/tune.sh tests/cli/model.sh tests/cli/measure.sh tests/cli/mwd.sh tests/cli/depth.sh tests/cli/align.sh tests/cli/hostile.sh tests/cli/fit.sh \
             tests/cli/metrics.sh tests/cli/tune_margins.sh tests/cli/jobs.sh tests/cli/sweep.sh \
             tests/cli/inputs.sh tests/cli/firsthour.sh tests/cli/explain_gen.sh tests/examples/run.sh tests/docs/run.sh tests/docs/scale_out.sh \
             tests/docs/readme_commands.sh tests/golden/run.sh tests/repl/run.sh
SUB_MAKE = $(MAKE) --no-print-directory
# what ASan checks too: all but the layout, the fuzz replay (its own
# sanitizer builds) and the second REPL build
# the suites paced by the wall clock against a PLC process, which cost
# little CPU, run in a second lane beside the rest (tests/suites.sh)
WALL_SUITES = $(PEER_SUITES) tests/field/run.sh tests/field/enip.sh tests/plc/plc_model.sh
# and after them, on the core they leave idle, suites that need the CPU
# but not the clock (the golden tests, the MWD and the generated drill
# logs end to end): the CI run stays well inside its 20 minutes
SIDE_SUITES = $(WALL_SUITES) tests/golden/run.sh tests/cli/mwd.sh tests/cli/explain_gen.sh
SAN_SUITES = 'unit=$(SUB_MAKE) unit' 'scorecard=$(SUB_MAKE) scorecard' $(PLC_SUITES) \
             $(addprefix beside:,$(SIDE_SUITES)) $(filter-out $(WALL_SUITES),$(FIELD_SUITES)) \
             $(PLOT_SUITES) $(filter-out $(SIDE_SUITES),$(CLI_SUITES))
# drl under mpirun (skipped without MPI): not under ASan, which would
# report the MPI library's own allocations
MPI_SUITES = tests/mpi/run.sh
# the library as installed (a DESTDIR stage), its C example and its Python
# module: not under ASan, whose objects an embedder's link would not take
EMBED_SUITES = tests/embed/run.sh
CHECK_SUITES = 'layers=$(SUB_MAKE) layers' tests/suites_selftest.sh $(SAN_SUITES) $(MPI_SUITES) $(EMBED_SUITES) \
               'fuzz-replay=$(SUB_MAKE) fuzz-replay' 'repl-noedit=$(SUB_MAKE) repl-noedit'
# $(call RUN_SUITES,LABEL): the runner, its logs in $(BUILD)/suites/LABEL
RUN_SUITES = DRL=$(DRL) SUITES_LOGS=$(BUILD)/suites/$(1) sh tests/suites.sh $(1)

# what the suites run besides drl, built with it
test-bin: $(DRL) $(TEST_BIN)

plctests: $(DRL) $(PLC_BIN)
	@$(call RUN_SUITES,$@) $(PLC_SUITES)

peertests: $(DRL)
	@$(call RUN_SUITES,$@) $(PEER_SUITES)

fieldtests: $(DRL)
	@$(call RUN_SUITES,$@) $(FIELD_SUITES)

mpitests: $(DRL)
	@$(call RUN_SUITES,$@) $(MPI_SUITES)

plottests: $(DRL)
	@$(call RUN_SUITES,$@) $(PLOT_SUITES)

clitests: $(DRL) $(PLC_BIN)
	@$(call RUN_SUITES,$@) $(PLC_SUITES) $(FIELD_SUITES) $(PLOT_SUITES) $(CLI_SUITES)

# the REPL without libedit too: plain line input behind the same layer
repl-noedit:
	$(MAKE) BUILD=$(BUILD)/noedit NO_LIBEDIT=1 $(BUILD)/noedit/drl
	DRL=$(BUILD)/noedit/drl sh tests/repl/run.sh

check: deps
	$(MAKE) all test-bin
	@$(call RUN_SUITES,check) $(CHECK_SUITES)

test: check

# ASan+UBSan build of the library and every test, in its own folder,
# through the same suites
ASAN_MAKE = $(MAKE) BUILD=build/asan CC=$(CC) \
	  CFLAGS="-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all" \
	  LDFLAGS="-fsanitize=address,undefined"
asan: deps
	$(ASAN_MAKE) all test-bin
	@$(ASAN_MAKE) --no-print-directory asan-suites

asan-suites:
	@$(call RUN_SUITES,asan) $(SAN_SUITES)

demo: deps $(DRL)
	$(DRL) demo --figures $(BUILD)/figures

# the benchmark measures an LTO build of the same sources (cross-file
# inlining of the block steps is worth about 20 %), in its own folder
bench: $(DRL)
	$(MAKE) BUILD=build/lto CFLAGS="-O2 -g -flto" AR=gcc-ar CC=gcc build/lto/bench build/lto/bench_tune build/lto/bench_meas build/lto/bench_field build/lto/bench_par build/lto/bench_fit
	DRL=$(DRL) build/lto/bench
	build/lto/bench_tune
	build/lto/bench_par
	build/lto/bench_meas build/bench_1h.csv
	build/lto/bench_field $(DRL) 10
	build/lto/bench_fit
	/usr/bin/python3 tests/bench/bench_explain.py --drl $(DRL)
	@if [ -n "$(MPI_PC)" ]; then $(MAKE) --no-print-directory $(BUILD)/bench_mpi_map && \
	  DRL=$(DRL) BENCH_MAP=$(BUILD)/bench_mpi_map sh tests/bench/bench_mpi.sh; \
	else echo "bench: built without MPI: no ranks measured"; fi

$(BUILD)/bench: tests/bench/bench.c $(LANG_LIB) $(LIB) | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) $(LANG_INC) $< $(LANG_LIB) $(LIB) $(LDLIBS) -o $@

$(BUILD)/bench_field: tests/bench/bench_field.c $(LIB) | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) -Isrc $< $(LIB) $(LDLIBS) -o $@

$(BUILD)/bench_par: tests/bench/bench_par.c $(LANG_LIB) $(LIB) | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) $(LANG_INC) $< $(LANG_LIB) $(LIB) $(LDLIBS) -o $@

$(BUILD)/bench_tune: tests/bench/bench_tune.c $(LANG_LIB) $(LIB) | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) $(LANG_INC) $< $(LANG_LIB) $(LIB) $(LDLIBS) -o $@

# one map's transport between ranks (cli/mpi.c), items empty
$(BUILD)/bench_mpi_map: tests/bench/bench_mpi_map.c $(BUILD)/cli/mpi.o $(LIB) | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) -Isrc -Icli $< $(BUILD)/cli/mpi.o $(LIB) $(LDLIBS) $(MPI_LIBS) -o $@

$(BUILD)/bench_meas: tests/bench/bench_meas.c $(LIB) | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) -Isrc $< $(LIB) $(LDLIBS) -o $@

# drl_fit on long logs (and on the real Volve log when ../shared has it)
$(BUILD)/bench_fit: tests/bench/bench_fit.c $(LIB) | $(BUILD)/tests
	$(CC) $(ALL_CFLAGS) -Isrc $< $(LIB) $(LDLIBS) -o $@

recon-search: $(LIB)
	$(CC) $(ALL_CFLAGS) -Isrc tests/tools/recon_search.c $(LIB) $(LDLIBS) -o $(BUILD)/recon_search
	$(BUILD)/recon_search $(RECON_ARGS)

MAN5DIR ?= $(PREFIX)/share/man/man5
LIBDIR ?= $(PREFIX)/share/drl/stdlib
# LIBDIR is the stdlib's: the library's own folders have names of theirs
LIBDIR_SO ?= $(PREFIX)/lib
PKGCONFIGDIR ?= $(LIBDIR_SO)/pkgconfig
INCLUDEDIR ?= $(PREFIX)/include
MAN3DIR ?= $(PREFIX)/share/man/man3
PYTHONDIR ?= $(PREFIX)/share/drl/python

# ---- fuzzing (tests/fuzz): three libFuzzer targets, each with its seeds
#   lang    a .drl script, checked, then typed into a REPL session
#   meas    a measured-data CSV log through the reader (src/meas/reader.c)
#   strata  a stratdata(...) table through drl_strata_parse
# `make fuzz` needs clang with libFuzzer (Debian: clang-14 libclang-rt-14-dev)
# and runs them one after the other, FUZZ_SECONDS each (FUZZ_TARGETS picks);
# `make fuzz-replay` (part of `make check`) replays the seeds, the fixed
# crashes and the generated large seeds (gen_large.py: inputs of up to
# 1 MB, which the small seeds never lead the fuzzer to) through the same
# entry points under gcc ASan+UBSan, and under clang's too when it is
# installed (only clang's UBSan reports NULL + 0).
FUZZ_CC ?= clang
FUZZ_SECONDS ?= 60
FUZZ_MAXLEN ?= 131072
# a hang, not a slow input: under the fuzzer's instrumentation a 128 KB
# script typed into the REPL, each line an error, takes seconds
FUZZ_TIMEOUT ?= 25
FUZZ_TARGETS ?= lang meas strata
FUZZ_DIR = $(BUILD)/fuzz
FUZZ_CFLAGS = -std=c11 -D_DEFAULT_SOURCE -O1 -g -fno-omit-frame-pointer \
              $(LANG_INC) -Itests/fuzz -DFUZZ_STDLIB='"stdlib"' $(MODBUS_CFLAGS)
FUZZ_DEPS = $(CORE_SRC) $(LANG_SRC) $(CORE_HDR) $(LANG_HDR) tests/fuzz/fuzz.h
# what each target is built from, its seeds, its fixed crashes, its words
FUZZ_SRC_lang = $(CORE_SRC) $(LANG_SRC)
FUZZ_SRC_meas = $(CORE_SRC)
FUZZ_SRC_strata = $(CORE_SRC)
FUZZ_SEEDS_lang = tests/fuzz/corpus
FUZZ_SEEDS_meas = tests/fuzz/corpus-meas
FUZZ_SEEDS_strata = tests/fuzz/corpus-strata
FUZZ_CRASHES_lang = tests/fuzz/crashes
FUZZ_CRASHES_meas = $(wildcard tests/fuzz/crashes-meas)
FUZZ_CRASHES_strata = $(wildcard tests/fuzz/crashes-strata)
FUZZ_DICT_lang = -dict=tests/fuzz/drl.dict
FUZZ_LARGE = $(FUZZ_DIR)/large/.made
FUZZ_SAN_OK = echo 'int main(void){return 0;}' | \
  $(FUZZ_CC) -x c -fsanitize=address,undefined -o /dev/null - 2>/dev/null

$(FUZZ_DIR)/fuzz_%: tests/fuzz/fuzz_%.c $(FUZZ_DEPS)
	mkdir -p $(FUZZ_DIR)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer,address,undefined \
	  $(FUZZ_SRC_$*) $< $(LDLIBS) -o $@

$(FUZZ_DIR)/replay_%: tests/fuzz/fuzz_%.c tests/fuzz/replay.c $(FUZZ_DEPS)
	mkdir -p $(FUZZ_DIR)
	gcc $(FUZZ_CFLAGS) -fsanitize=address,undefined -fno-sanitize-recover=all \
	  $(FUZZ_SRC_$*) $< tests/fuzz/replay.c $(LDLIBS) -o $@

$(FUZZ_DIR)/creplay_%: tests/fuzz/fuzz_%.c tests/fuzz/replay.c $(FUZZ_DEPS)
	mkdir -p $(FUZZ_DIR)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=address,undefined -fno-sanitize-recover=all \
	  $(FUZZ_SRC_$*) $< tests/fuzz/replay.c $(LDLIBS) -o $@

$(FUZZ_LARGE): tests/fuzz/gen_large.py
	rm -rf $(FUZZ_DIR)/large
	python3 tests/fuzz/gen_large.py $(FUZZ_DIR)/large
	touch $@

fuzz: $(FUZZ_TARGETS:%=$(FUZZ_DIR)/fuzz_%) $(FUZZ_LARGE)
	for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(FUZZ_DIR)/corpus-$$t $(FUZZ_DIR)/artifacts-$$t || exit 1; \
	done
	$(foreach t,$(FUZZ_TARGETS),$(FUZZ_DIR)/fuzz_$(t) -max_total_time=$(FUZZ_SECONDS) \
	  -max_len=$(FUZZ_MAXLEN) -timeout=$(FUZZ_TIMEOUT) -rss_limit_mb=2048 $(FUZZ_DICT_$(t)) \
	  -artifact_prefix=$(FUZZ_DIR)/artifacts-$(t)/ $(FUZZ_DIR)/corpus-$(t) \
	  $(FUZZ_SEEDS_$(t)) $(FUZZ_DIR)/large/$(t) &&) true

fuzz-replay: $(FUZZ_TARGETS:%=$(FUZZ_DIR)/replay_%) $(FUZZ_LARGE)
	$(foreach t,$(FUZZ_TARGETS),$(FUZZ_DIR)/replay_$(t) $(FUZZ_SEEDS_$(t)) \
	  $(FUZZ_CRASHES_$(t)) $(FUZZ_DIR)/large/$(t) &&) true
	@if $(FUZZ_SAN_OK); then \
	  $(MAKE) --no-print-directory $(FUZZ_DIR)/creplay_lang && \
	  $(FUZZ_DIR)/creplay_lang $(FUZZ_SEEDS_lang) $(FUZZ_CRASHES_lang) $(FUZZ_DIR)/large/lang; \
	else echo "fuzz-replay: no $(FUZZ_CC) with ASan+UBSan here: the clang replay is skipped"; fi

# the examples and the documents as in the source tree, so their links
# (README -> docs/, lang/reference.md) hold; the man pages name the
# installed folder
DOCDIR ?= $(PREFIX)/share/doc/drl
DOC_FILES = README.md lang/reference.md lang/grammar.ebnf docs/reconstruction.md docs/loop-analysis.md docs/scale-out.md docs/enip.md \
            docs/figures/sec74_switching.svg docs/figures/sec74_rn.svg docs/commissioning.md
DOC_FILES += docs/enip-client.md
EMBED_EXAMPLES = examples/embed/embed.c examples/embed/rig.c examples/embed/example.py
INC_DIRS = $(sort $(patsubst src/%,%,$(filter-out src/,$(dir $(wildcard src/*/drl_*.h)))))
install: $(DRL) embed-lib
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(MANDIR) $(DESTDIR)$(MAN5DIR) $(DESTDIR)$(LIBDIR)
	install -d $(DESTDIR)$(DOCDIR)/examples $(DESTDIR)$(DOCDIR)/lang $(DESTDIR)$(DOCDIR)/docs/figures
	install -m 755 $(DRL) $(DESTDIR)$(BINDIR)/drl
	sed 's|/usr/local/share/doc/drl|$(DOCDIR)|g' man/drl.1 >$(DESTDIR)$(MANDIR)/drl.1
	sed 's|/usr/local/share/doc/drl|$(DOCDIR)|g' man/drl.5 >$(DESTDIR)$(MAN5DIR)/drl.5
	chmod 644 $(DESTDIR)$(MANDIR)/drl.1 $(DESTDIR)$(MAN5DIR)/drl.5
	install -m 644 stdlib/*.drl $(DESTDIR)$(LIBDIR)/
	install -m 644 examples/*.drl examples/*.txt $(DESTDIR)$(DOCDIR)/examples/
	for f in $(DOC_FILES); do install -m 644 $$f $(DESTDIR)$(DOCDIR)/$$f || exit 1; done
	install -d $(DESTDIR)$(LIBDIR_SO) $(DESTDIR)$(PKGCONFIGDIR) $(DESTDIR)$(MAN3DIR) $(DESTDIR)$(PYTHONDIR)
	install -d $(addprefix $(DESTDIR)$(INCLUDEDIR)/drl/,$(INC_DIRS))
	install -m 755 $(SO_LIB) $(DESTDIR)$(LIBDIR_SO)/
	ln -sf libdrl.so.$(SO_VERSION) $(DESTDIR)$(LIBDIR_SO)/$(SO_NAME)
	ln -sf libdrl.so.$(SO_VERSION) $(DESTDIR)$(LIBDIR_SO)/libdrl.so
	install -m 644 $(STATIC_LIB) $(DESTDIR)$(LIBDIR_SO)/libdrl.a
	printf '%s\n' $(DRL_PC) >$(DESTDIR)$(PKGCONFIGDIR)/drl.pc
	install -m 644 python/drl.py $(DESTDIR)$(PYTHONDIR)/drl.py
	sed -e 's|/usr/local/share/doc/drl|$(DOCDIR)|g' -e 's|/usr/local/share/drl/python|$(PYTHONDIR)|g' \
	  -e 's|/usr/share/drl/stdlib|$(LIBDIR)|g' man/drl.3 >$(DESTDIR)$(MAN3DIR)/drl.3
	chmod 644 $(DESTDIR)$(MAN3DIR)/drl.3
	install -d $(DESTDIR)$(DOCDIR)/examples/embed
	install -m 644 $(EMBED_EXAMPLES) $(DESTDIR)$(DOCDIR)/examples/embed/
	for h in $(PUB_HDR); do install -m 644 $$h $(DESTDIR)$(INCLUDEDIR)/drl/$${h#*/} || exit 1; done

uninstall:
	rm -f $(DESTDIR)$(BINDIR)/drl $(DESTDIR)$(MANDIR)/drl.1 $(DESTDIR)$(MAN5DIR)/drl.5
	rm -f $(addprefix $(DESTDIR)$(LIBDIR_SO)/,libdrl.so.$(SO_VERSION) $(SO_NAME) libdrl.so libdrl.a)
	rm -f $(DESTDIR)$(PKGCONFIGDIR)/drl.pc $(DESTDIR)$(MAN3DIR)/drl.3 $(DESTDIR)$(PYTHONDIR)/drl.py
	for h in $(PUB_HDR); do rm -f $(DESTDIR)$(INCLUDEDIR)/drl/$${h#*/}; done
	-rmdir $(addprefix $(DESTDIR)$(INCLUDEDIR)/drl/,$(INC_DIRS)) $(DESTDIR)$(INCLUDEDIR)/drl \
	  $(DESTDIR)$(PYTHONDIR) $(DESTDIR)$(PKGCONFIGDIR) 2>/dev/null
	rm -f $(addprefix $(DESTDIR)$(LIBDIR)/,$(notdir $(wildcard stdlib/*.drl)))
	-rmdir $(DESTDIR)$(LIBDIR) $(DESTDIR)$(PREFIX)/share/drl 2>/dev/null
	rm -f $(addprefix $(DESTDIR)$(DOCDIR)/examples/,$(notdir $(wildcard examples/*.drl examples/*.txt)))
	rm -f $(addprefix $(DESTDIR)$(DOCDIR)/,$(DOC_FILES))
	rm -f $(addprefix $(DESTDIR)$(DOCDIR)/examples/embed/,$(notdir $(EMBED_EXAMPLES)))
	-rmdir $(DESTDIR)$(DOCDIR)/examples/embed $(DESTDIR)$(DOCDIR)/examples $(DESTDIR)$(DOCDIR)/lang $(DESTDIR)$(DOCDIR)/docs/figures \
	  $(DESTDIR)$(DOCDIR)/docs $(DESTDIR)$(DOCDIR) 2>/dev/null

clean:
	rm -rf build
