# Spur-gear pair: FMU, analysis harness, reproduction of the seed study.
# `make reproduce` sets everything up and runs the study; `make test` runs the tests.

SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
FMU := build/SpurGearPair.fmu
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
APT_PACKAGES := gcc make zip libsundials-dev python3-venv
LIBDIR := /usr/lib/x86_64-linux-gnu
SUNDIALS_STATIC := $(addprefix $(LIBDIR)/libsundials_,cvode.a sunlinsoldense.a sunmatrixdense.a sunnonlinsolnewton.a nvecserial.a)
CFLAGS := -std=c11 -D_GNU_SOURCE -O2 -fPIC -fvisibility=hidden -Wall -Wextra -Werror
FMU_SOURCES := $(wildcard fmu_build/src/*.c)
FMU_HEADERS := $(wildcard fmu_build/src/*.h)

.PHONY: setup apt fmu test reproduce regression regression-update bench clean

setup: $(STAMP) fmu

apt:
	@missing=$$(for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "installing apt packages: $$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq $$missing; \
	fi

$(STAMP): requirements.txt pyproject.toml | apt
	python3 -m venv $(VENV)
	$(PY) -m pip install -q -r requirements.txt
	$(PY) -m pip install -q --no-deps -e .
	touch $@

fmu: $(FMU)

$(FMU): $(FMU_SOURCES) $(FMU_HEADERS) fmu_build/modelDescription.xml fmu_build/documentation/index.html $(STAMP)
	@rm -rf build/fmu && mkdir -p build/fmu/binaries/linux64 build/fmu/sources build/fmu/documentation
	gcc $(CFLAGS) -I"$$($(PY) -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')" \
	  -shared -o build/fmu/binaries/linux64/SpurGearPair.so $(FMU_SOURCES) \
	  -Wl,--exclude-libs,ALL -Wl,--no-undefined $(SUNDIALS_STATIC) -lm
	cp fmu_build/modelDescription.xml build/fmu/
	cp $(FMU_SOURCES) $(FMU_HEADERS) build/fmu/sources/
	cp fmu_build/documentation/* build/fmu/documentation/
	cd build/fmu && rm -f ../SpurGearPair.fmu && zip -q -r ../SpurGearPair.fmu modelDescription.xml binaries sources documentation
	@echo "built $@"

test: setup
	$(PY) -m pysim regression
	$(PY) -m pytest -q tests

reproduce: setup
	$(PY) -m pysim reproduce --out results

regression: setup
	$(PY) -m pysim regression

regression-update: setup
	$(PY) -m pysim regression --update

bench: setup
	$(PY) -m pysim.bench --out results/bench.json

clean:
	rm -rf build results
