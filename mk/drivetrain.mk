# The drivetrain co-simulation (issue 9): SSP system of FMUs run on third-party engines.
# ecospy's wheel ships its proxyfmu and ecos executables without the execute bit;
# the engine spawns proxyfmu, so set the bit once the package is installed.

ECOS_BIN_STAMP := $(VENV)/.ecos-binaries

$(ECOS_BIN_STAMP): $(STAMP)
	chmod +x "$$($(PY) -c 'import importlib.util, os; print(os.path.dirname(importlib.util.find_spec("ecospy").origin))')"/binaries/{proxyfmu,ecos}
	touch $@

TEST_PREREQUISITES += $(ECOS_BIN_STAMP)
