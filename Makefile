# A thin wrapper over CMake (as Neovim's): `make run`, `make test`, `make asan`.
BUILD      ?= build
ASAN_BUILD ?= build-asan
TSAN_BUILD ?= build-tsan
COV_BUILD  ?= build-cov
SECONDS    ?= 600
CMAKE      ?= cmake
PYTHON3    ?= python3
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)
# Debian 12 packages the build, the tests and the plots need.
DEB_PKGS   := cmake gcc make pkg-config liblua5.4-dev lua5.4 libreadline-dev libedit-dev libgsl-dev libnlopt-dev gnuplot-nox python3 groff-base parallel luarocks lcov valgrind

.PHONY: all deps build run test asan fuzz fuzz-repl repl-readline tsan valgrind coverage install clean bench

all: build

# Installs what is missing (as root through apt-get; otherwise prints the line).
deps:
	@missing=""; for p in $(DEB_PKGS); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then \
	    echo "installing:$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null || exit 1; \
	  else \
	    echo "camdyn needs these Debian packages; as root run:"; \
	    echo "  apt-get install -y$$missing"; exit 1; \
	  fi; \
	fi

$(BUILD)/CMakeCache.txt:
	$(CMAKE) -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo

build: deps $(BUILD)/CMakeCache.txt
	$(CMAKE) --build $(BUILD) -j$(JOBS)

run: build
	./$(BUILD)/camdyn -i examples/paper_valve.lua

test: build
	ctest --test-dir $(BUILD) -j$(JOBS) --output-on-failure

asan: deps
	$(CMAKE) -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DCAMDYN_SANITIZE=ON
	$(CMAKE) --build $(ASAN_BUILD) -j$(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir $(ASAN_BUILD) -j$(JOBS) --output-on-failure

# The Lua-API fuzzer for SECONDS (default 600) under ASan + UBSan, a seed a
# minute (SEED=n starts there): every finding and crash with its replay line.
fuzz: deps
	$(CMAKE) -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DCAMDYN_SANITIZE=ON
	$(CMAKE) --build $(ASAN_BUILD) -j$(JOBS)
	tests/fuzz/campaign.sh ./$(ASAN_BUILD)/camdyn $(SECONDS) $(SEED)

# The REPL's input fuzzer (tests/repl/test_repl_fuzz.py) for SECONDS (default
# 600) under ASan + UBSan through a pseudo-terminal: random keys, Ctrl-C
# storms during runs and sweeps, pasted megabytes; SEED=n replays a stream;
# EDITOR=libedit fuzzes the libedit program instead of readline's.
FUZZ_EXE = $(if $(filter libedit,$(EDITOR)),$(ASAN_BUILD)/tests/camdyn_libedit,$(ASAN_BUILD)/camdyn)
fuzz-repl: deps
	$(CMAKE) -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DCAMDYN_SANITIZE=ON
	$(CMAKE) --build $(ASAN_BUILD) -j$(JOBS)
	ASAN_OPTIONS=detect_leaks=1 $(PYTHON3) tests/repl/test_repl_fuzz.py ./$(FUZZ_EXE) \
	  --seconds $(or $(SECONDS),600) $(if $(SEED),--seed $(SEED),)

# The REPL's pty tests against another GNU readline built from its sources
# into READLINE_PREFIX (./configure --prefix=...; make install), in build-rl/:
# make repl-readline READLINE_PREFIX=$$HOME/rl/8.3 (docs/manual.md, "The line editor").
repl-readline: deps
	@test -n "$(READLINE_PREFIX)" || { echo "make repl-readline READLINE_PREFIX=<readline's install prefix>"; exit 1; }
	$(CMAKE) -S . -B build-rl -DCMAKE_BUILD_TYPE=RelWithDebInfo -DREADLINE_INCLUDE_DIR=$(READLINE_PREFIX)/include \
	  -DREADLINE_LIB=$(READLINE_PREFIX)/lib/libreadline.so -DCMAKE_BUILD_RPATH=$(READLINE_PREFIX)/lib
	$(CMAKE) --build build-rl -j$(JOBS)
	./build-rl/camdyn -v
	ctest --test-dir build-rl -j$(JOBS) --output-on-failure -R 'repl|lesson|tutorial|program' -E libedit

# ThreadSanitizer: the sweep tests (threads, Ctrl-C in the middle, failing points).
tsan: deps
	$(CMAKE) -S . -B $(TSAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DCAMDYN_TSAN=ON
	$(CMAKE) --build $(TSAN_BUILD) -j$(JOBS)
	TSAN_OPTIONS="halt_on_error=1 exitcode=66 suppressions=$(CURDIR)/tests/tsan.supp" \
	  ctest --test-dir $(TSAN_BUILD) -j$(JOBS) --output-on-failure -R '$(TSAN_TESTS)'
TSAN_TESTS := sweep|float_map|shards|fuzz_api

# valgrind's memcheck on the examples (optional; the plain build).
valgrind: build
	@for e in examples/*.lua; do \
	  echo "valgrind $$e"; \
	  (cd $(BUILD) && valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
	    --suppressions=$(CURDIR)/tests/valgrind.supp ./camdyn ../$$e >/dev/null) || exit 1; \
	done

# Line and branch coverage of the suite (gcov + lcov), in its own build.
coverage: deps
	$(CMAKE) -S . -B $(COV_BUILD) -DCMAKE_BUILD_TYPE=Debug -DCAMDYN_COVERAGE=ON
	$(CMAKE) --build $(COV_BUILD) -j$(JOBS)
	lcov -q --zerocounters --directory $(COV_BUILD)
	-ctest --test-dir $(COV_BUILD) -j$(JOBS) -E 'luarocks_make'
	lcov -q --capture --rc lcov_branch_coverage=1 --directory $(COV_BUILD) --output-file $(COV_BUILD)/all.info
	lcov -q --rc lcov_branch_coverage=1 --extract $(COV_BUILD)/all.info '$(CURDIR)/src/*' --output-file $(COV_BUILD)/camdyn.info
	genhtml -q --branch-coverage $(COV_BUILD)/camdyn.info --output-directory $(COV_BUILD)/html
	lcov --rc lcov_branch_coverage=1 --list $(COV_BUILD)/camdyn.info
	@echo "report: $(COV_BUILD)/html/index.html"

bench: build
	$(CMAKE) --build $(BUILD) --target bench_handc bench_engine bench_work
	./$(BUILD)/bench_engine
	./$(BUILD)/bench_work
	./$(BUILD)/camdyn bench/bench_dynamic.lua ./$(BUILD)/bench_handc
	$(CMAKE) --build $(BUILD) --target bench_sweep_peer
	./$(BUILD)/camdyn bench/bench_sweep.lua ./$(BUILD)/bench_sweep_peer
	$(CMAKE) --build $(BUILD) --target bench_compliant
	./$(BUILD)/camdyn bench/bench_compliant.lua ./$(BUILD)/bench_compliant
	./$(BUILD)/camdyn bench/bench_float_map.lua

install: build
	$(CMAKE) --install $(BUILD)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(TSAN_BUILD) $(COV_BUILD) build-rl
