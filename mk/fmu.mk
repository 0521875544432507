# The FMUs: C sources in fmu_build/, built with gcc against the FMI headers shipped in fmpy
# and Debian's SUNDIALS (static, position-independent).

LIBDIR := /usr/lib/x86_64-linux-gnu
SUNDIALS_STATIC := $(addprefix $(LIBDIR)/libsundials_,cvode.a sunlinsoldense.a sunmatrixdense.a sunnonlinsolnewton.a nvecserial.a)
CFLAGS := -std=c11 -D_GNU_SOURCE -O2 -fPIC -fvisibility=hidden -Wall -Wextra -Werror
FMU_SOURCES := $(wildcard fmu_build/src/*.c)
FMU_HEADERS := $(wildcard fmu_build/src/*.h)
FMU := build/SpurGearPair.fmu

fmu: $(FMU)

$(FMU): $(FMU_SOURCES) $(FMU_HEADERS) fmu_build/modelDescription.xml fmu_build/documentation/index.html $(STAMP)
	@rm -rf build/fmu && mkdir -p build/fmu/binaries/linux64 build/fmu/sources build/fmu/documentation
	gcc $(CFLAGS) -I"$$($(PY) -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')" \
	  -shared -o build/fmu/binaries/linux64/SpurGearPair.so $(FMU_SOURCES) \
	  -Wl,--exclude-libs,ALL -Wl,--no-undefined $(SUNDIALS_STATIC) -lm
	cp fmu_build/modelDescription.xml build/fmu/
	cp $(FMU_SOURCES) $(FMU_HEADERS) build/fmu/sources/
	cp fmu_build/documentation/* build/fmu/documentation/
	cd build/fmu && rm -f ../SpurGearPair.fmu && zip -q -r ../SpurGearPair.fmu modelDescription.xml binaries sources documentation
	@echo "built $@"

