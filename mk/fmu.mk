# The FMUs: every folder fmu_build/<Model>/ with a modelDescription.xml is one
# model, built with the generic FMI plumbing of fmu_build/common/ into
# build/<Model>.fmu (binary with Debian's SUNDIALS 6.x CVODE linked statically
# and position-independent, the C sources, the documentation), and the same for win64
# (build/<Model>.dir/binaries/win64/<Model>.dll, mk/win64.mk). Both binaries take their
# transcendental functions from the portable math (mk/portable_math.mk), so they compute the same bits.

LIBDIR := /usr/lib/x86_64-linux-gnu
# SUNDIALS (Debian's archives with pow and sqrt redirected) and musl's math, both from mk/portable_math.mk
SUNDIALS_STATIC = $(call portm_sundials,linux64) $(call portm_lib,linux64)
FMU_COMMON := fmu_build/common
FMU_COMMON_FILES := $(wildcard $(FMU_COMMON)/*.c $(FMU_COMMON)/*.h)
# model-side helpers several model folders use (fmu_build/shared/README.md): compiled into
# every FMU like the plumbing; a model that does not include them carries dead code only
FMU_SHARED := fmu_build/shared
FMU_SHARED_FILES := $(wildcard $(FMU_SHARED)/*.c $(FMU_SHARED)/*.h)
FMU_CFLAGS = -std=c11 -fPIC -fvisibility=hidden -Wall -Wextra -Werror -DFMU_WITH_CVODE $(PORTM_INCLUDE_FLAGS)
# value-safe optimization only (no fast-math): results bit-identical to -O2, the
# exact solver 15 % fewer instructions (fmu_build/README.md, "Cost per period")
FMU_OPTFLAGS := -O3 -flto -fno-math-errno
# folders a model may add to its FMU's root, copied as they are: extra/ (layered standards such as
# fmi-ls-ref) and terminalsAndIcons/ (flange terminals; FMI 2.0.4 allows the FMI 3.0 file)
FMU_OPTIONAL_FOLDERS := extra terminalsAndIcons
# documentation/index.html of every FMU: the committed prose of fmu_build/<Model>/documentation/ with the
# variables table of its modelDescription.xml and a plot of its reference result (where it ships one), generated
# here so that they cannot drift (the venv's fmpy and matplotlib, hence the order-only $(STAMP))
FMU_DOC_TOOL := tools/fmu_documentation.py
FMUS := $(patsubst fmu_build/%/modelDescription.xml,%,$(wildcard fmu_build/*/modelDescription.xml))
FMU_FILES := $(FMUS:%=build/%.fmu)

# The C files a model's modelDescription.xml lists as SourceFiles (what an importer compiles): $(call fmu_listed,Model)
fmu_listed = $(shell sed -n 's/.*<File name="\([^"]*\)".*/\1/p' fmu_build/$(1)/modelDescription.xml | sort -u)
# The C files of a model's FMU: its folder, the common files and the model-side helpers of
# fmu_build/shared/ it lists (DriveMotor and ShaftLoad do not use the mesh vocabulary, so common/mesh.c
# is not built into them; only they list shared/lti.c), so that an FMU built from its listed sources
# links (tests/test_fmu_source_build.py): $(call fmu_c_sources,Model)
fmu_c_sources = $(wildcard fmu_build/$(1)/*.c) $(filter $(addprefix $(FMU_COMMON)/,$(call fmu_listed,$(1))),$(wildcard $(FMU_COMMON)/*.c)) \
  $(filter $(addprefix $(FMU_SHARED)/,$(call fmu_listed,$(1))),$(wildcard $(FMU_SHARED)/*.c))
# The common headers every model may include, and the common C files it uses: $(call fmu_common_files,Model)
fmu_common_files = $(wildcard $(FMU_COMMON)/*.h) $(filter $(FMU_COMMON)/%,$(call fmu_c_sources,$(1)))

fmu: $(FMU_FILES)

.SECONDEXPANSION:
build/%.fmu: $$(wildcard fmu_build/$$*/*.c fmu_build/$$*/*.h fmu_build/$$*/documentation/* fmu_build/$$*/extra/*/* fmu_build/$$*/terminalsAndIcons/*) \
             fmu_build/%/modelDescription.xml $(FMU_COMMON_FILES) $(FMU_SHARED_FILES) mk/fmu.mk $(FMU_DOC_TOOL) \
             $$(SUNDIALS_STATIC) $$(call portm_sundials,win64) $$(call portm_lib,win64) $$(PORTM_HEADER) | $(STAMP)
	@rm -rf build/$*.dir && mkdir -p build/$*.dir/binaries/linux64 build/$*.dir/binaries/win64 build/$*.dir/sources build/$*.dir/documentation
	gcc $(FMU_CFLAGS) $(FMU_OPTFLAGS) -Ifmu_build/$* -I$(FMU_COMMON) -I$(FMU_SHARED) -shared -o build/$*.dir/binaries/linux64/$*.so \
	  $(call fmu_c_sources,$*) -Wl,--exclude-libs,ALL -Wl,--no-undefined $(SUNDIALS_STATIC) -lm
	$(CC_win64) $(FMU_WIN64_CFLAGS) $(FMU_OPTFLAGS) -Ifmu_build/$* -I$(FMU_COMMON) -I$(FMU_SHARED) -shared -o build/$*.dir/binaries/win64/$*.dll \
	  $(call fmu_c_sources,$*) $(FMU_WIN64_LDFLAGS) $(call portm_sundials,win64) $(call portm_lib,win64)
	cp fmu_build/$*/modelDescription.xml build/$*.dir/
	cp fmu_build/$*/*.c fmu_build/$*/*.h $(call fmu_common_files,$*) $(wildcard $(FMU_SHARED)/*.h) $(filter $(FMU_SHARED)/%,$(call fmu_c_sources,$*)) build/$*.dir/sources/
	cp fmu_build/$*/documentation/* build/$*.dir/documentation/
	$(PY) $(FMU_DOC_TOOL) $* build/$*.dir/documentation
	for folder in $(FMU_OPTIONAL_FOLDERS); do if [ -d fmu_build/$*/$$folder ]; then cp -r fmu_build/$*/$$folder build/$*.dir/; fi; done
	cd build/$*.dir && rm -f ../$*.fmu && zip -q -r ../$*.fmu modelDescription.xml binaries sources documentation $$(ls -d $(FMU_OPTIONAL_FOLDERS) 2>/dev/null)
	@echo "built $@"
