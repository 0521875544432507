# The FMUs with a reference in the FMI cross-check layout (issue 18 item 4): fmus/2.0/cs/<platform>/pysim/<version>/<Model>/
# with the FMU, its _ref.csv (the reference result the FMU ships under extra/org.fmi-standard.fmi-ls-ref/), and the
# committed fmu_build/<Model>/cross-check/ files (_ref.opt, ReadMe.md, _in.csv for FMUs with inputs), for linux64 and
# win64, in build/cross-check/. A model takes part by having fmu_build/<Model>/cross-check/ReadMe.md. A model whose
# shipped reference needs start values (SpurGearTorsional) commits its own cross-check/<Model>_ref.csv of a run
# from its start state, used instead of the shipped one.

CROSSCHECK_VERSION := 0.1
CROSSCHECK_PLATFORMS := linux64 win64
CROSSCHECK_MODELS := $(patsubst fmu_build/%/cross-check/,%,$(dir $(wildcard fmu_build/*/cross-check/ReadMe.md)))
# $(call crosscheck_dir,platform,Model)
crosscheck_dir = build/cross-check/fmus/2.0/cs/$(1)/pysim/$(CROSSCHECK_VERSION)/$(2)
crosscheck_ref = fmu_build/$(1)/extra/org.fmi-standard.fmi-ls-ref/$(1)_ref.csv

.PHONY: cross-check
cross-check: $(foreach p,$(CROSSCHECK_PLATFORMS),$(foreach m,$(CROSSCHECK_MODELS),$(call crosscheck_dir,$(p),$(m))/.assembled))
TEST_PREREQUISITES += cross-check

# $(call crosscheck_rule,platform,Model)
define crosscheck_rule
$(call crosscheck_dir,$(1),$(2))/.assembled: build/$(2).fmu $(call crosscheck_ref,$(2)) $(wildcard fmu_build/$(2)/cross-check/*) mk/crosscheck.mk
	rm -rf $$(@D) && mkdir -p $$(@D)
	cp build/$(2).fmu fmu_build/$(2)/cross-check/* $$(@D)/
	[ -f fmu_build/$(2)/cross-check/$(2)_ref.csv ] || cp $(call crosscheck_ref,$(2)) $$(@D)/$(2)_ref.csv
	touch $$@
endef
$(foreach p,$(CROSSCHECK_PLATFORMS),$(foreach m,$(CROSSCHECK_MODELS),$(eval $(call crosscheck_rule,$(p),$(m)))))
