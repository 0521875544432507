# The project's C importer (tests/c, mk/ctest.mk) cross-compiled for win64 and run under wine
# against each FMU's win64 DLL (issue 18): every harness case and a short fuzz, and each run's
# fingerprint of the FMU's answers compared, case by case and seed by seed, with the linux64
# run of make ctest on the linux64 binary (tests/c/compare_digests.py): bit-identical on both
# solvers. win64 has no fork: cases and sequences run in one process each, under a watchdog
# thread, so a hang or a crash ends that run with a FAIL line naming the case (tests/c/platform.h).
#   make ctest-win64   (part of make test; after make ctest, whose outputs it compares with)

CTEST_WIN64_DIR := $(CTEST_DIR)/win64
CTEST_WIN64_FUZZ_SEEDS := 300
# mingw's C99 printf (%zu, %a as glibc prints them), not msvcrt's
CTEST_WIN64_CFLAGS := -std=c11 -D__USE_MINGW_ANSI_STDIO=1 -g -O2 -Wall -Wextra -Werror -Itests/c $(PORTM_INCLUDE_FLAGS)
# static: the test programs need no DLL beside them (libwinpthread for the two-thread case)
CTEST_WIN64_LDFLAGS := $(call portm_lib,win64) -static -pthread -lm
CTEST_WIN64_PROGRAMS := $(CTEST_WIN64_DIR)/harness.exe $(CTEST_WIN64_DIR)/fuzz.exe $(CTEST_WIN64_DIR)/watchdog_probe.exe
CTEST_WIN64_PREREQUISITES := $(CTEST_HEADERS) $(STAMP) $(call portm_lib,win64) $(PORTM_HEADER)

$(CTEST_WIN64_DIR)/harness.exe: $(CTEST_HARNESS) $(CTEST_WIN64_PREREQUISITES)
	@mkdir -p $(@D)
	$(CC_win64) $(CTEST_WIN64_CFLAGS) -I$(CTEST_FMI_INCLUDE) -o $@ $(CTEST_HARNESS) $(CTEST_WIN64_LDFLAGS)

$(CTEST_WIN64_DIR)/fuzz.exe: $(CTEST_FUZZ) $(CTEST_WIN64_PREREQUISITES)
	@mkdir -p $(@D)
	$(CC_win64) $(CTEST_WIN64_CFLAGS) -I$(CTEST_FMI_INCLUDE) -o $@ $(CTEST_FUZZ) $(CTEST_WIN64_LDFLAGS)

$(CTEST_WIN64_DIR)/watchdog_probe.exe: tests/c/watchdog_probe.c tests/c/platform.c $(CTEST_WIN64_PREREQUISITES)
	@mkdir -p $(@D)
	$(CC_win64) $(CTEST_WIN64_CFLAGS) -I$(CTEST_FMI_INCLUDE) -o $@ tests/c/watchdog_probe.c tests/c/platform.c $(CTEST_WIN64_LDFLAGS)

.PHONY: ctest-win64 ctest-win64-build
TEST_PREREQUISITES += ctest-win64
ctest-win64-build: $(CTEST_WIN64_PROGRAMS) $(WIN64_DIR)/wineprefix/.created

# The wine server is started first and kept for 30 s after its last client (-p 30), so each of
# the runs below starts in about 0.4 s instead of 2 s; its helper processes get /dev/null, not
# a pipe of this recipe, which they would hold open. One model at a time: run two at a time on
# the loaded machine (load 18), SpurGearTorsional's probe omega_h = 1e6 overran the 5 s limit.
ctest-win64: ctest ctest-win64-build
	@status=0; \
	$(WINE_ENV) wineserver -p 30 < /dev/null > /dev/null 2>&1; \
	$(WINE_ENV) wine cmd /c exit < /dev/null > /dev/null 2>&1; \
	for m in $(CTEST_MODELS); do \
	  echo "== ctest-win64 $$m: harness and $(CTEST_WIN64_FUZZ_SEEDS) fuzz sequences on the win64 DLL under wine"; \
	  out=$(call ctest_out,$$m,harness,win64); \
	  $(WINE_ENV) wine $(CTEST_WIN64_DIR)/harness.exe $(call ctest_args,$$m) --timeout $(CTEST_TIMEOUT) \
	    --cycles $(CTEST_CYCLES) --digest > $$out 2>&1 || { status=1; grep -a 'FAIL' $$out | head -20; }; \
	  grep -a '^harness:\|passed,' $$out | tr -d '\r'; \
	  $(PY) tests/c/compare_digests.py $(call ctest_out,$$m,harness,linux64) $$out "$$m harness linux64 vs win64" --all || status=1; \
	  out=$(call ctest_out,$$m,fuzz,win64); \
	  $(WINE_ENV) wine $(CTEST_WIN64_DIR)/fuzz.exe $(call ctest_args,$$m) --seeds $(CTEST_WIN64_FUZZ_SEEDS) --digest \
	    > $$out 2>&1 || { status=1; grep -a 'FAIL' $$out | head -20; }; \
	  grep -a '^fuzz:' $$out | tr -d '\r'; \
	  $(PY) tests/c/compare_digests.py $(call ctest_out,$$m,fuzz,linux64) $$out "$$m fuzz linux64 vs win64" || status=1; \
	done; \
	if [ $$status != 0 ]; then echo "ctest-win64: FAILED (see the FAIL and DIFFER lines above)"; fi; \
	exit $$status

# The FMI 3.0 importer check (tests/c/fmi3_check.c, mk/fmi3.mk) cross-compiled for win64 and run under wine
# on each FMI 3.0 FMU's x86_64-windows DLL: the master's call sequences (event mode, early return, FMU
# states, refusals, Model Exchange) and FMI3_CHECK_WIN64_SEEDS fuzz sequences, each sequence's digest compared
# with make fmi3-check's x86_64-linux run (compare_digests.py): bit-identical on every sequence.
FMI3_CHECK_WIN64_SEEDS := 300

$(CTEST_WIN64_DIR)/fmi3_check.exe: $(FMI3_CHECK_SOURCES) $(CTEST_WIN64_PREREQUISITES)
	@mkdir -p $(@D)
	$(CC_win64) $(CTEST_WIN64_CFLAGS) -I$(CTEST_FMI_INCLUDE) -o $@ $(FMI3_CHECK_SOURCES) $(CTEST_WIN64_LDFLAGS)

.PHONY: fmi3-check-win64
TEST_PREREQUISITES += fmi3-check-win64
fmi3-check-win64: fmi3-check $(CTEST_WIN64_DIR)/fmi3_check.exe $(WIN64_DIR)/wineprefix/.created
	@set -eo pipefail; $(WINE_ENV) wineserver -p 30 < /dev/null > /dev/null 2>&1 || true; \
	for m in $(FMI3_MODELS); do args=$$(cat $(FMI3_CHECK_DIR)/$$m.args); out=$(FMI3_CHECK_DIR)/$$m.win64.out; \
	  echo "== fmi3-check-win64 $$m: the x86_64-windows DLL under wine"; \
	  eval $(WINE_ENV) wine $(CTEST_WIN64_DIR)/fmi3_check.exe $(FMI3_DIR)/$$m.dir/binaries/x86_64-windows/$$m.dll \
	    $$(echo $$args | cut -d' ' -f1-3) $(FMI3_CHECK_WIN64_SEEDS) $$(echo $$args | cut -d' ' -f4-) > $$out \
	    || { tr -d '\r' < $$out | grep -v '^digest' | head -40; exit 1; }; tr -d '\r' < $$out | grep -v '^digest'; \
	  $(PY) tests/c/compare_digests.py $(FMI3_CHECK_DIR)/$$m.linux64.out $$out "$$m FMI 3.0 x86_64-linux vs x86_64-windows"; \
	done
