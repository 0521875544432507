# The plain-C importer checks of the FMUs (tests/c/README.md): the harness on
# each FMU as shipped, the same under valgrind, an ASan/UBSan build of the
# FMU's sources, and the seeded call-sequence fuzzer.
#   make ctest   build and run all of it with a fixed budget (part of make test)
#   make fuzz    FUZZ_SEEDS sequences per FMU on FUZZ_JOBS cores

CTEST_DIR := build/ctest
CTEST_MODELS = $(or $(FMUS),SpurGearPair)
CTEST_FMI_INCLUDE = $(shell $(PY) -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')
CTEST_CFLAGS := -std=c11 -D_GNU_SOURCE -g -Wall -Wextra -Werror -Itests/c
CTEST_SANITIZE := -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer
CTEST_COMMON := tests/c/importer.c tests/c/vars.c tests/c/me_loop.c tests/c/profile.c tests/c/platform.c tests/c/digest.c
CTEST_HARNESS := tests/c/harness.c tests/c/generic.c tests/c/trust.c tests/c/tables.c $(wildcard tests/c/model_*.c) $(CTEST_COMMON)
CTEST_FUZZ := tests/c/fuzz.c $(CTEST_COMMON)
CTEST_HEADERS := $(wildcard tests/c/*.h)
# the FMU's own compile flags and sources, as mk/fmu.mk builds it (recursive: that
# fragment is read after this one)
CTEST_FMU_CFLAGS = $(filter-out -O2 -O3,$(or $(FMU_CFLAGS),$(CFLAGS)))
ctest_fmu_sources = $(if $(FMU_COMMON),$(call fmu_c_sources,$(1)),$(FMU_SOURCES))
ctest_fmu_includes = $(if $(FMU_COMMON),-Ifmu_build/$(1) -I$(FMU_COMMON) -I$(FMU_SHARED),)

# budgets per FMU: make test (natively every case; on the ASan/UBSan build the
# quick set and the model's own cases, and a fuzz; under valgrind the quick
# generic set) and make fuzz
CTEST_TIMEOUT := 5
CTEST_CYCLES := 10000
CTEST_VALGRIND_CYCLES := 100
CTEST_FUZZ_SEEDS := 2000
CTEST_ASAN_FUZZ_SEEDS := 500
FUZZ_SEEDS := 100000
FUZZ_JOBS := 2
CTEST_SANITIZER_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:abort_on_error=1
VALGRIND := valgrind -q --error-exitcode=99 --leak-check=full --show-leak-kinds=definite,indirect \
  --errors-for-leak-kinds=definite,indirect --track-origins=yes

.PHONY: ctest fuzz ctest-build
TEST_PREREQUISITES += ctest

# second expansion: FMUS (mk/fmu.mk) and the portable math (mk/portable_math.mk) are defined
# by fragments read after this one
.SECONDEXPANSION:
ctest-build: $(CTEST_DIR)/bin/harness $(CTEST_DIR)/bin/fuzz $(CTEST_DIR)/bin/harness-asan $(CTEST_DIR)/bin/fuzz-asan \
  $$(foreach m,$$(CTEST_MODELS),build/$$(m).vars $(CTEST_DIR)/$$(m)/.unpacked $(CTEST_DIR)/$$(m)-asan.so)

# the importer's own few transcendental calls (the fuzzer's log-uniform values, the harness's
# reduced phase) through the FMUs' portable math too, so that its linux64 and win64 builds
# (mk/win64_ctest.mk) make the same calls with the same arguments
CTEST_PORTM = $(PORTM_INCLUDE_FLAGS)
CTEST_PORTM_PREREQUISITES = $$(call portm_lib,linux64) $$(PORTM_HEADER)

$(CTEST_DIR)/bin/harness: $(CTEST_HARNESS) $(CTEST_HEADERS) $(STAMP) $(CTEST_PORTM_PREREQUISITES)
	@mkdir -p $(@D)
	gcc $(CTEST_CFLAGS) $(CTEST_PORTM) -O2 -I$(CTEST_FMI_INCLUDE) -o $@ $(CTEST_HARNESS) $(call portm_lib,linux64) -ldl -lm -pthread

$(CTEST_DIR)/bin/fuzz: $(CTEST_FUZZ) $(CTEST_HEADERS) $(STAMP) $(CTEST_PORTM_PREREQUISITES)
	@mkdir -p $(@D)
	gcc $(CTEST_CFLAGS) $(CTEST_PORTM) -O2 -I$(CTEST_FMI_INCLUDE) -o $@ $(CTEST_FUZZ) $(call portm_lib,linux64) -ldl -lm

$(CTEST_DIR)/bin/harness-asan: $(CTEST_HARNESS) $(CTEST_HEADERS) $(STAMP) $(CTEST_PORTM_PREREQUISITES)
	@mkdir -p $(@D)
	gcc $(CTEST_CFLAGS) $(CTEST_PORTM) -O1 $(CTEST_SANITIZE) -I$(CTEST_FMI_INCLUDE) -o $@ $(CTEST_HARNESS) $(call portm_lib,linux64) -ldl -lm -pthread

$(CTEST_DIR)/bin/fuzz-asan: $(CTEST_FUZZ) $(CTEST_HEADERS) $(STAMP) $(CTEST_PORTM_PREREQUISITES)
	@mkdir -p $(@D)
	gcc $(CTEST_CFLAGS) $(CTEST_PORTM) -O1 $(CTEST_SANITIZE) -I$(CTEST_FMI_INCLUDE) -o $@ $(CTEST_FUZZ) $(call portm_lib,linux64) -ldl -lm

# what the harness knows of a model's variables, from its modelDescription.xml
build/%.vars: build/%.fmu tests/c/write_vars.py $(STAMP)
	$(PY) tests/c/write_vars.py $< $@

# the FMU as shipped, unpacked
$(CTEST_DIR)/%/.unpacked: build/%.fmu
	@rm -rf $(CTEST_DIR)/$* && mkdir -p $(CTEST_DIR)/$*
	$(PY) -c 'import sys, zipfile; zipfile.ZipFile(sys.argv[1]).extractall(sys.argv[2])' build/$*.fmu $(CTEST_DIR)/$*
	touch $@

# the FMU's sources built with ASan and UBSan, SUNDIALS linked statically as in mk/fmu.mk
$(CTEST_DIR)/%-asan.so: build/%.fmu $$(call ctest_fmu_sources,$$*)
	@mkdir -p $(@D)
	gcc $(CTEST_FMU_CFLAGS) -O1 -g $(CTEST_SANITIZE) $(call ctest_fmu_includes,$*) -I$(CTEST_FMI_INCLUDE) -shared -o $@ \
	  $(call ctest_fmu_sources,$*) -Wl,--exclude-libs,ALL $(SUNDIALS_STATIC) -lm

ctest_args = --vars build/$(1).vars --fmu-dir $(CTEST_DIR)/$(1)
# a run's whole output, its digest lines included (model, program, platform), for mk/win64_ctest.mk
ctest_out = $(CTEST_DIR)/$(1)-$(2).$(3).out

ctest: fmu ctest-build
	@set -o pipefail; status=0; for m in $(CTEST_MODELS); do \
	  echo "== ctest $$m: harness"; \
	  $(CTEST_DIR)/bin/harness $(call ctest_args,$$m) --timeout $(CTEST_TIMEOUT) --cycles $(CTEST_CYCLES) --jobs 2 --digest \
	    | tee $(call ctest_out,$$m,harness,linux64) | grep -v '^  info\|^digest' || status=1; \
	  echo "== ctest $$m: harness under valgrind memcheck"; \
	  $(VALGRIND) $(CTEST_DIR)/bin/harness $(call ctest_args,$$m) --quick --generic-only --no-heap-check \
	    --timeout 30 --cycles $(CTEST_VALGRIND_CYCLES) --no-fork --verbose | grep -v '^  info' \
	    || { echo "valgrind memcheck or the harness failed (valgrind's ==PID== lines come before the ok line of their case)"; status=1; }; \
	  echo "== ctest $$m: harness on the ASan/UBSan build"; \
	  $(CTEST_SANITIZER_ENV) $(CTEST_DIR)/bin/harness-asan $(call ctest_args,$$m) --lib $(CTEST_DIR)/$$m-asan.so \
	    --quick --no-heap-check --leak-check-children --timeout 10 --cycles 1000 --jobs 2 | grep -v '^  info' || status=1; \
	  echo "== ctest $$m: fuzzer, $(CTEST_FUZZ_SEEDS) sequences, and $(CTEST_ASAN_FUZZ_SEEDS) on the ASan/UBSan build"; \
	  $(CTEST_DIR)/bin/fuzz $(call ctest_args,$$m) --seeds $(CTEST_FUZZ_SEEDS) --jobs 2 --digest \
	    | tee $(call ctest_out,$$m,fuzz,linux64) | grep -v '^digest' || status=1; \
	  if ! $(CTEST_SANITIZER_ENV) $(CTEST_DIR)/bin/fuzz-asan $(call ctest_args,$$m) --lib $(CTEST_DIR)/$$m-asan.so \
	    --first 1000001 --seeds $(CTEST_ASAN_FUZZ_SEEDS) --jobs 2 2> $(CTEST_DIR)/$$m-fuzz-asan.log; then \
	    status=1; echo "sanitizer reports (all in $(CTEST_DIR)/$$m-fuzz-asan.log):"; \
	    grep -hoE '[^ ]+: runtime error: [a-z ]+|ERROR: [A-Za-z]+Sanitizer: [a-z-]+' $(CTEST_DIR)/$$m-fuzz-asan.log \
	      | sort | uniq -c | sort -rn | head -10; \
	  fi; \
	done; \
	if [ $$status != 0 ]; then echo "ctest: FAILED (the FMU breaks the importer rule; see the FAIL lines above)"; fi; \
	exit $$status

fuzz: fmu ctest-build
	@status=0; for m in $(CTEST_MODELS); do \
	  echo "== fuzz $$m: $(FUZZ_SEEDS) sequences on $(FUZZ_JOBS) jobs"; \
	  $(CTEST_DIR)/bin/fuzz $(call ctest_args,$$m) --seeds $(FUZZ_SEEDS) --jobs $(FUZZ_JOBS) --max-failures 50 || status=1; \
	done; exit $$status
