# A thin wrapper over CMake (as Neovim's): `make run`, `make test`, `make asan`.
BUILD      ?= build
ASAN_BUILD ?= build-asan
CMAKE      ?= cmake
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)
# Debian 12 packages the build, the tests and the plots need.
DEB_PKGS   := cmake gcc make pkg-config liblua5.4-dev lua5.4 libreadline-dev libgsl-dev gnuplot-nox python3 groff-base parallel luarocks

.PHONY: all deps build run test asan install clean bench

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

bench: build
	$(CMAKE) --build $(BUILD) --target bench_handc bench_engine
	./$(BUILD)/bench_engine
	./$(BUILD)/camdyn bench/bench_dynamic.lua ./$(BUILD)/bench_handc
	./$(BUILD)/camdyn bench/bench_sweep.lua
	$(CMAKE) --build $(BUILD) --target bench_compliant
	./$(BUILD)/camdyn bench/bench_compliant.lua ./$(BUILD)/bench_compliant
	./$(BUILD)/camdyn bench/bench_float_map.lua

install: build
	$(CMAKE) --install $(BUILD)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)
