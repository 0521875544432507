# win64 binaries in every FMU (issue 18): Debian's mingw-w64 gcc with the win32 thread model and
# -static-libgcc (the DLL imports only KERNEL32 and msvcrt), CVODE from SUNDIALS 6.4.1 cross-built
# static from Debian's own source package (mk/debsrc.mk), the portable math (mk/portable_math.mk);
# wine64 runs the win64 importer of the tests (tests/test_win64.py).
#   build/sundials-win64/.installed   the cross-built SUNDIALS (built once, then cached)
#   build/win64/crossrun.exe           tests/c/crossrun.c for win64 (build/win64/crossrun for linux64)

# wine: the `wine` command the recipes and tests call (wine64 only recommends it, and an apt set up
# without recommends, as container images often are, leaves it out)
APT_PACKAGES += gcc-mingw-w64-x86-64-win32 wine64 wine cmake dpkg-dev

SUNDIALS_WIN64 := build/sundials-win64
# only what the FMUs link: CVODE, the serial vector, the dense matrix and solver, Newton
SUNDIALS_WIN64_CMAKE := -DCMAKE_SYSTEM_NAME=Windows -DCMAKE_C_COMPILER=$(CC_win64) -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_C_FLAGS_RELEASE=-O2 -DBUILD_SHARED_LIBS=OFF -DBUILD_STATIC_LIBS=ON -DBUILD_CVODE=ON -DBUILD_ARKODE=OFF \
  -DBUILD_CVODES=OFF -DBUILD_IDA=OFF -DBUILD_IDAS=OFF -DBUILD_KINSOL=OFF -DEXAMPLES_ENABLE_C=OFF -DEXAMPLES_INSTALL=OFF
SUNDIALS_ARCHIVES_win64 := $(SUNDIALS_WIN64)/install/lib
# the win64 compile of an FMU: the linux64 flags without -fPIC (PE code is position independent)
FMU_WIN64_CFLAGS = $(filter-out -fPIC,$(FMU_CFLAGS)) -I$(SUNDIALS_WIN64)/install/include
FMU_WIN64_LDFLAGS := -static-libgcc -Wl,--no-undefined
WIN64_DIR := build/win64
# wine's prefix inside build/ (the user's ~/.wine stays untouched), its messages off
WINE_ENV = WINEARCH=win64 WINEPREFIX=$(abspath $(WIN64_DIR))/wineprefix WINEDEBUG=-all

$(SUNDIALS_WIN64)/.installed: $(DEBSRC)/sundials/.extracted mk/win64.mk
	rm -rf $(SUNDIALS_WIN64)/cmake $(SUNDIALS_WIN64)/install && mkdir -p $(SUNDIALS_WIN64)
	cmake -S $(DEBSRC)/sundials -B $(SUNDIALS_WIN64)/cmake $(SUNDIALS_WIN64_CMAKE) \
	  -DCMAKE_INSTALL_PREFIX=$(abspath $(SUNDIALS_WIN64))/install > $(SUNDIALS_WIN64)/cmake.log
	$(MAKE) -C $(SUNDIALS_WIN64)/cmake -j2 install > $(SUNDIALS_WIN64)/build.log
	touch $@
	# the archives newer than the stamp, so that their empty rule below does not count as a rebuild
	touch $(SUNDIALS_ARCHIVES_win64)/*.a

$(SUNDIALS_ARCHIVES_win64)/libsundials_%.a: $(SUNDIALS_WIN64)/.installed ;
# the installed archives are reached through pattern rules only: keep them, or make deletes them as
# intermediate files and every later `make fmu` cross-builds SUNDIALS again
.SECONDARY: $(PORTM_SUNDIALS_NAMES:%=$(SUNDIALS_ARCHIVES_win64)/libsundials_%.a)

$(PORTM_DIR)/win64/sundials/libsundials_%.a: $(SUNDIALS_ARCHIVES_win64)/libsundials_%.a mk/portable_math.mk
	@mkdir -p $(@D)
	$(OBJCOPY_win64) $(PORTM_SUNDIALS_REDEFINE) $< $@

# the cross-platform run of the tests: one source, dlopen on linux64, LoadLibrary on win64
WIN64_CROSSRUN_SRC := tests/c/crossrun.c
$(WIN64_DIR)/crossrun.exe: $(WIN64_CROSSRUN_SRC) $(STAMP)
	@mkdir -p $(@D)
	$(CC_win64) -std=c11 -O2 -Wall -Wextra -Werror -I$(CTEST_FMI_INCLUDE) -static-libgcc -o $@ $<
$(WIN64_DIR)/crossrun: $(WIN64_CROSSRUN_SRC) $(STAMP)
	@mkdir -p $(@D)
	gcc -std=c11 -O2 -Wall -Wextra -Werror -I$(CTEST_FMI_INCLUDE) -o $@ $< -ldl

# wine's first start creates its prefix (tens of seconds), once
$(WIN64_DIR)/wineprefix/.created:
	@mkdir -p $(@D)
	$(WINE_ENV) wine cmd /c exit > /dev/null
	$(WINE_ENV) wineserver -w
	touch $@

.PHONY: win64-test-prerequisites
win64-test-prerequisites: fmu $(WIN64_DIR)/crossrun.exe $(WIN64_DIR)/crossrun $(WIN64_DIR)/wineprefix/.created
TEST_PREREQUISITES += win64-test-prerequisites
