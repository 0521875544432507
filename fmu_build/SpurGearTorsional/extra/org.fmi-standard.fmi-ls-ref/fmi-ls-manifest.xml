<?xml version="1.0" encoding="UTF-8"?>
<fmiReferences xmlns:fmi-ls="http://fmi-standard.org/fmi-ls-manifest"
    fmi-ls:fmi-ls-name="org.fmi-standard.fmi-ls-ref" fmi-ls:fmi-ls-version="1.0.0-alpha.1"
    fmi-ls:fmi-ls-description="Layered Standard providing information on related files included in an FMU.">
  <Related type="application/x-ssp-parameter-set" source="parameters.ssv" role="parameter"
      description="Parameters of the reference run: every parameter and input (start values, except tau1 = 1000.0 and tau2 = -1333.3333333333335, the static balance, and phi1_start = 0.007222222222222222, the static deflection), the inputs held for the whole run"/>
  <Related type="text/csv" source="SpurGearTorsional_ref.csv" role="result"
      description="Reference result of the run with parameters.ssv from time 0 to 0.031415926535897934 (20 mesh periods, 8 samples a period): phi1, w1, phi2, w2, x from scipy's DOP853 at rtol = 1e-12 with the contact changes as events (pysim's drivetrain reference, not this FMU)"/>
</fmiReferences>
