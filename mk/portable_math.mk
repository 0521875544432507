# The portable math of every FMU binary (issue 18 item 2; fmu_build/portable_math/portable_math.h):
# musl's implementations of the functions IEEE 754 leaves open, compiled for each platform with
# the same flags and every defined symbol renamed to portm_<name>, so that linux64 and win64
# compute the same bits. SUNDIALS' calls of pow (CVODE's step-size choice) and sqrt go to
# portm_pow and portm_sqrt in copies of its archives.
#   build/portable_math/<platform>/libportm.a      musl's math
#   build/portable_math/<platform>/sundials/*.a    the SUNDIALS archives, pow and sqrt -> portm_*

PORTM_DIR := build/portable_math
PORTM_SRC := fmu_build/portable_math
PORTM_MUSL := $(DEBSRC)/musl
# the functions portable_math.h maps and what they call (musl file names under src/math/)
PORTM_FILES := sin cos sincos __sin __cos __rem_pio2 __rem_pio2_large exp exp_data expm1 hypot log log_data \
  log2 log2_data sinh __expo2 atan2 atan pow pow_data scalbn x86_64/sqrt \
  __math_oflow __math_uflow __math_xflow __math_divzero __math_invalid
# musl's own flags for its math (its configure: C99, rounding-mode and excess-precision safe)
PORTM_CFLAGS := -std=c99 -O2 -fPIC -ffp-contract=off -frounding-math -fexcess-precision=standard -fno-math-errno \
  -Wno-unused -Wno-parentheses -include $(PORTM_SRC)/shim/musl_build.h -I$(PORTM_DIR)/include -I$(PORTM_SRC)/shim \
  -idirafter $(PORTM_SRC)/shim_after -I$(PORTM_MUSL)/src/internal
PORTM_HEADER := $(PORTM_SRC)/portable_math.h
PORTM_INCLUDE_FLAGS := -include $(PORTM_HEADER)
PORTM_SHIM_FILES := $(wildcard $(PORTM_SRC)/*.h $(PORTM_SRC)/shim/*.h $(PORTM_SRC)/shim/bits/*.h $(PORTM_SRC)/shim_after/*.h)

CC_linux64 := gcc
CC_win64 := x86_64-w64-mingw32-gcc-win32
NM_linux64 := nm
NM_win64 := x86_64-w64-mingw32-nm
OBJCOPY_linux64 := objcopy
OBJCOPY_win64 := x86_64-w64-mingw32-objcopy
AR_linux64 := ar
AR_win64 := x86_64-w64-mingw32-ar

PORTM_SUNDIALS_NAMES := cvode sunlinsoldense sunmatrixdense sunnonlinsolnewton nvecserial
# where each platform's SUNDIALS archives come from: Debian's libsundials-dev, the cross build
SUNDIALS_ARCHIVES_linux64 := $(LIBDIR)
PORTM_SUNDIALS_REDEFINE := --redefine-sym pow=portm_pow --redefine-sym sqrt=portm_sqrt
portm_lib = $(PORTM_DIR)/$(1)/libportm.a
portm_sundials = $(PORTM_SUNDIALS_NAMES:%=$(PORTM_DIR)/$(1)/sundials/libsundials_%.a)

# musl's public math.h without its features.h (the platform's stdint.h needs the platform's own)
$(PORTM_DIR)/include/math.h: $(PORTM_MUSL)/.extracted
	@mkdir -p $(@D)
	sed 's|#include <features.h>||' $(PORTM_MUSL)/include/math.h > $@

# compile, list the defined global symbols, rename them all (definitions and references) to portm_*
$(PORTM_DIR)/%/libportm.a: $(PORTM_DIR)/include/math.h $(PORTM_SHIM_FILES) mk/portable_math.mk
	@rm -rf $(@D)/obj && mkdir -p $(@D)/obj
	@set -e; for f in $(PORTM_FILES); do $(CC_$*) $(PORTM_CFLAGS) -c $(PORTM_MUSL)/src/math/$$f.c -o $(@D)/obj/$${f##*/}.o; done
	$(NM_$*) -g --defined-only $(@D)/obj/*.o | awk 'NF == 3 {print $$3, "portm_" $$3}' | sort -u > $(@D)/rename.map
	@set -e; for o in $(@D)/obj/*.o; do $(OBJCOPY_$*) --redefine-syms=$(@D)/rename.map $$o; done
	@outside=$$($(NM_$*) -u $(@D)/obj/*.o | awk 'NF == 2 && $$2 !~ /^portm_/ {print $$2}' | sort -u); \
	if [ -n "$$outside" ]; then echo "musl's math calls functions outside PORTM_FILES: $$outside"; exit 1; fi
	rm -f $@ && $(AR_$*) rcs $@ $(@D)/obj/*.o

# SUNDIALS' archives with their pow and sqrt calls going to musl's
$(PORTM_DIR)/linux64/sundials/libsundials_%.a: $(SUNDIALS_ARCHIVES_linux64)/libsundials_%.a mk/portable_math.mk
	@mkdir -p $(@D)
	$(OBJCOPY_linux64) $(PORTM_SUNDIALS_REDEFINE) $< $@

# built through pattern rules only: keep them (make would delete them as intermediate files)
.SECONDARY: $(foreach p,linux64 win64,$(call portm_lib,$(p)) $(call portm_sundials,$(p))) \
  $(DEBSRC)/musl/.extracted $(DEBSRC)/sundials/.extracted
