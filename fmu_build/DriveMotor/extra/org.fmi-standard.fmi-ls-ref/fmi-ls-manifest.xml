<?xml version="1.0" encoding="UTF-8"?>
<fmiReferences xmlns:fmi-ls="http://fmi-standard.org/fmi-ls-manifest"
    fmi-ls:fmi-ls-name="org.fmi-standard.fmi-ls-ref" fmi-ls:fmi-ls-version="1.0.0-alpha.1"
    fmi-ls:fmi-ls-description="Layered Standard providing information on related files included in an FMU.">
  <Related type="application/x-ssp-parameter-set" source="parameters.ssv" role="parameter"
      description="Parameters of the reference run: every parameter and input (start values), the inputs held for the whole run"/>
  <Related type="text/csv" source="DriveMotor_ref.csv" role="result"
      description="Reference result of the run with parameters.ssv from time 0 to 0.01, 101 samples: i, tau of the exact solution (mpmath expm of the linear equations at 40 digits, not this FMU), rounded to double"/>
</fmiReferences>
