# The instruction-count probe of `make bench` (issue 21): tests/c/orbit_cost.c runs one fmi2DoStep over
# N periods of an orbit; pysim.studies.bench runs it under callgrind for the instructions per period.

ORBIT_COST := build/orbit_cost

$(ORBIT_COST): tests/c/orbit_cost.c | $(STAMP)
	@mkdir -p $(@D)
	gcc -std=c11 -O2 -I$(CTEST_FMI_INCLUDE) $< -ldl -lm -o $@

bench: $(ORBIT_COST)
# tests/test_bench_counts.py runs it
TEST_PREREQUISITES += $(ORBIT_COST)
