<?xml version="1.0" encoding="UTF-8"?>
<fmiReferences xmlns:fmi-ls="http://fmi-standard.org/fmi-ls-manifest"
    fmi-ls:fmi-ls-name="org.fmi-standard.fmi-ls-ref" fmi-ls:fmi-ls-version="1.0.0-alpha.1"
    fmi-ls:fmi-ls-description="Layered Standard providing information on related files included in an FMU.">
  <Related type="application/x-ssp-parameter-set" source="parameters.ssv" role="parameter"
      description="Parameters of the reference run: every parameter and input (start values, except wRef = 45.0), the inputs held for the whole run"/>
  <Related type="text/csv" source="SpeedController_ref.csv" role="result"
      description="Reference result of the run with parameters.ssv from time 0 to 0.06, 61 samples: xi, U of the exact solution (closed form in mpmath at 40 digits: the integral runs until the command reaches Umax, then holds, not this FMU), rounded to double"/>
</fmiReferences>
