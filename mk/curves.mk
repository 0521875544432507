# Bifurcation curves in two parameters (pysim continue2, issue 22): the period-doubling, fold and grazing
# curves of the seed's P1-P4 families over the (Omega, zeta) chart, and their check against one-parameter
# continuation. Not part of `make test` (minutes). Both resume: the branch run is redone only when its file
# is missing, and continue2 keeps every finished curve in its folder's point store (rerun: the same files).

CURVES_OUT := results/curves
CURVES_BRANCHES := $(CURVES_OUT)/branches_omega/branches.json
# the stored chart of `make chart` when there is one, else a coarse chart of the seed's ranges
CURVES_CHART := $(if $(wildcard $(CHART_OUT)/chart.nc),$(CHART_OUT)/chart.nc,$(CURVES_OUT)/chart/chart.nc)
CURVES_FLAGS ?=

.PHONY: curves curves-check

# the one-parameter continuation at the seed's zeta = 0.02 whose events start the curves (periods up to 4;
# counted budgets, so the same branches on any machine once t22a's deterministic budgets are in)
$(CURVES_BRANCHES): | setup
	$(PY) -m pysim continue --param Omega --from 0.7 --to 1.7 --max-period 4 --max-branches 16 --cloud-points 0 \
		--out $(dir $@)

$(CURVES_OUT)/chart/chart.nc: | setup
	$(PY) -m pysim chart --x Omega 0.7 1.7 --nx 51 --y zeta 0 0.025 --ny 26 --out $(dir $@)

curves: setup $(CURVES_BRANCHES) $(CURVES_CHART)
	$(PY) -m pysim continue2 --branches $(CURVES_BRANCHES) --periods 1 2 3 4 --chart $(CURVES_CHART) \
		--out $(CURVES_OUT) $(CURVES_FLAGS)

curves-check: setup
	$(PY) -m pysim.studies.curves_check --out results/curves_check
