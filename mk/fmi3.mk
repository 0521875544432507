# The FMI 3.0 FMUs (issue 19): the same model code as the FMI 2.0 FMUs of mk/fmu.mk behind the FMI 3.0
# adapter (fmu_build/common/fmi3Functions.c on common/instance.c), into build/fmi3/<Model>.fmu:
# modelDescription.xml and sources/buildDescription.xml written by tools/write_fmi3.py from the model's
# FMI 2.0 modelDescription.xml and its fmi3.json (one variable table, so the versions cannot drift),
# binaries/x86_64-linux/<Model>.so and binaries/x86_64-windows/<Model>.dll built as mk/fmu.mk and
# mk/win64.mk build theirs, the FMI 3.0 headers taken from fmpy's c-code folder at build time.

FMI3_DIR := build/fmi3
FMI3_MODELS := $(patsubst fmu_build/%/fmi3.json,%,$(wildcard fmu_build/*/fmi3.json))
FMI3_FILES := $(FMI3_MODELS:%=$(FMI3_DIR)/%.fmu)
FMI3_WRITER := tools/write_fmi3.py
FMI3_HEADERS = $(addprefix $(CTEST_FMI_INCLUDE)/,fmi3Functions.h fmi3FunctionTypes.h fmi3PlatformTypes.h)
# the FMI 2.0 headers and adapter are not part of an FMI 3.0 FMU's sources
fmi3_common_headers = $(filter-out $(FMU_COMMON)/fmi2%,$(wildcard $(FMU_COMMON)/*.h))
# the C files of the FMI 3.0 build as the written build description lists them (shell words: the
# list exists only once the recipe's first lines ran): $(call fmi3_sources,Model)
fmi3_sources = $$(sed 's|^|$(FMI3_DIR)/$(1).dir/sources/|' $(FMI3_DIR)/$(1).dir/sources.txt)

fmu: $(FMI3_FILES)

.SECONDEXPANSION:
$(FMI3_DIR)/%.fmu: fmu_build/%/modelDescription.xml fmu_build/%/fmi3.json $(FMI3_WRITER) mk/fmi3.mk $(STAMP) \
             $$(wildcard fmu_build/$$*/*.c fmu_build/$$*/*.h fmu_build/$$*/documentation/*) \
             $$(FMU_COMMON_FILES) $$(FMU_SHARED_FILES) \
             $$(SUNDIALS_STATIC) $$(call portm_sundials,win64) $$(call portm_lib,win64) $$(PORTM_HEADER)
	@rm -rf $(FMI3_DIR)/$*.dir && mkdir -p $(FMI3_DIR)/$*.dir/binaries/x86_64-linux \
	  $(FMI3_DIR)/$*.dir/binaries/x86_64-windows $(FMI3_DIR)/$*.dir/sources $(FMI3_DIR)/$*.dir/documentation
	$(PY) $(FMI3_WRITER) fmu_build/$* $(FMI3_DIR)/$*.dir $(wildcard $(FMU_SHARED)/*.c)
	cp fmu_build/$*/*.h $(fmi3_common_headers) $(FMU_SHARED_FILES) $(FMI3_HEADERS) $(FMI3_DIR)/$*.dir/sources/
	for f in $$(cat $(FMI3_DIR)/$*.dir/sources.txt); do \
	  for d in fmu_build/$* $(FMU_COMMON) $(FMU_SHARED); do [ -f $$d/$$f ] && cp $$d/$$f $(FMI3_DIR)/$*.dir/sources/ && break; done; \
	  [ -f $(FMI3_DIR)/$*.dir/sources/$$f ] || { echo "$$f: not found"; exit 1; }; done
	gcc $(FMU_CFLAGS) $(FMU_OPTFLAGS) -I$(FMI3_DIR)/$*.dir/sources -shared -o $(FMI3_DIR)/$*.dir/binaries/x86_64-linux/$*.so \
	  $(call fmi3_sources,$*) -Wl,--exclude-libs,ALL -Wl,--no-undefined $(SUNDIALS_STATIC) -lm
	$(CC_win64) $(FMU_WIN64_CFLAGS) $(FMU_OPTFLAGS) -I$(FMI3_DIR)/$*.dir/sources -shared \
	  -o $(FMI3_DIR)/$*.dir/binaries/x86_64-windows/$*.dll \
	  $(call fmi3_sources,$*) $(FMU_WIN64_LDFLAGS) $(call portm_sundials,win64) $(call portm_lib,win64)
	cp fmu_build/$*/documentation/* $(FMI3_DIR)/$*.dir/documentation/
	cd $(FMI3_DIR)/$*.dir && rm -f ../$*.fmu && zip -q -r ../$*.fmu modelDescription.xml binaries sources documentation
	@echo "built $@"

# The FMI 3.0 importer check (tests/c/fmi3_check.c) on every FMI 3.0 FMU: natively with FMI3_CHECK_SEEDS
# fuzz sequences, under valgrind and with an ASan/UBSan build of the FMU's FMI 3.0 sources (both with
# FMI3_CHECK_SANITIZED_SEEDS), as mk/ctest.mk does for FMI 2.0; part of make test. mk/win64_ctest.mk runs the
# same program, cross-compiled, on the x86_64-windows DLLs under wine (make fmi3-check-win64).
FMI3_CHECK_DIR := build/fmi3check
FMI3_CHECK_SEEDS := 1000
FMI3_CHECK_SANITIZED_SEEDS := 30
FMI3_CHECK_CFLAGS := -std=c11 -D_GNU_SOURCE -g -Wall -Wextra -Werror

FMI3_CHECK_SOURCES := tests/c/fmi3_check.c tests/c/platform.c

$(FMI3_CHECK_DIR)/fmi3_check: $(FMI3_CHECK_SOURCES) tests/c/platform.h tests/c/fnv.h $(STAMP)
	@mkdir -p $(@D)
	gcc $(FMI3_CHECK_CFLAGS) -O2 -Itests/c -I$(CTEST_FMI_INCLUDE) -o $@ $(FMI3_CHECK_SOURCES) -ldl -lm

$(FMI3_CHECK_DIR)/fmi3_check-asan: $(FMI3_CHECK_SOURCES) tests/c/platform.h tests/c/fnv.h $(STAMP)
	@mkdir -p $(@D)
	gcc $(FMI3_CHECK_CFLAGS) -O1 $(CTEST_SANITIZE) -Itests/c -I$(CTEST_FMI_INCLUDE) -o $@ $(FMI3_CHECK_SOURCES) -ldl -lm

$(FMI3_CHECK_DIR)/%.args: $(FMI3_DIR)/%.fmu tests/c/write_fmi3_args.py
	@mkdir -p $(@D)
	$(PY) tests/c/write_fmi3_args.py $< $@

# the FMU's FMI 3.0 sources built with ASan and UBSan, SUNDIALS linked statically as in the FMU
$(FMI3_CHECK_DIR)/%-asan.so: $(FMI3_DIR)/%.fmu
	@mkdir -p $(@D)
	gcc $(CTEST_FMU_CFLAGS) -O1 -g $(CTEST_SANITIZE) -I$(FMI3_DIR)/$*.dir/sources -shared -o $@ \
	  $(call fmi3_sources,$*) -Wl,--exclude-libs,ALL $(SUNDIALS_STATIC) -lm

.PHONY: fmi3-check
fmi3-check: $(FMI3_FILES) $(FMI3_CHECK_DIR)/fmi3_check $(FMI3_CHECK_DIR)/fmi3_check-asan \
  $(FMI3_MODELS:%=$(FMI3_CHECK_DIR)/%.args) $(FMI3_MODELS:%=$(FMI3_CHECK_DIR)/%-asan.so)
	@set -eo pipefail; for m in $(FMI3_MODELS); do args=$$(cat $(FMI3_CHECK_DIR)/$$m.args); \
	  echo "== fmi3-check $$m: native"; out=$(FMI3_CHECK_DIR)/$$m.linux64.out; \
	  eval $(FMI3_CHECK_DIR)/fmi3_check $(FMI3_DIR)/$$m.dir/binaries/x86_64-linux/$$m.so \
	    $$(echo $$args | cut -d' ' -f1-3) $(FMI3_CHECK_SEEDS) $$(echo $$args | cut -d' ' -f4-) > $$out \
	    || { grep -v '^digest' $$out | head -40; exit 1; }; grep -v '^digest' $$out; \
	  echo "== fmi3-check $$m: valgrind"; \
	  eval $(VALGRIND) $(FMI3_CHECK_DIR)/fmi3_check $(FMI3_DIR)/$$m.dir/binaries/x86_64-linux/$$m.so \
	    $$(echo $$args | cut -d' ' -f1-3) $(FMI3_CHECK_SANITIZED_SEEDS) $$(echo $$args | cut -d' ' -f4-) | grep -v '^digest'; \
	  echo "== fmi3-check $$m: ASan/UBSan"; \
	  eval $(CTEST_SANITIZER_ENV) $(FMI3_CHECK_DIR)/fmi3_check-asan $(FMI3_CHECK_DIR)/$$m-asan.so \
	    $$(echo $$args | cut -d' ' -f1-3) $(FMI3_CHECK_SANITIZED_SEEDS) $$(echo $$args | cut -d' ' -f4-) | grep -v '^digest'; \
	done
TEST_PREREQUISITES += fmi3-check
