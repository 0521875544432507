within SpurGear.Examples;
model Omega0_9 "Seed study point Omega = 0.9, zeta = 0.02 (seed: period-4 motion; computed: P8)"
  extends SpurGear.GearPairDimensionless(Omega = 0.9);
  annotation (
    experiment(StopTime = 2094.395102, Interval = 0.1396263402, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Seed study point Omega = 0.9, zeta = 0.02 (other parameters at the Table 1 defaults), zero
initial conditions; the model is named after the point, not after a motion.</p>
<p><b>Seed's claim:</b> period-4 motion (the seed reports period 4 for Omega in (0.865, 1.028), two closed orbits with indentations in the phase portrait and spectral lines at n Omega/4).</p>
<p><b>Computed label:</b> <code>P8</code>, under the literal model (the seed's
equations as written) from zero initial conditions after 1000 transient and
512 sampled excitation periods, both with the SpurGearPair FMU's exact
piecewise-linear solver and with this model compiled and simulated by rumoca
0.10.2 (tests/test_modelica.py checks both).</p>
<p>The experiment covers 300 excitation periods T = 2 pi/Omega = 6.981317008 with
50 output points per period, so every 50th output sample is a point of the
Poincare section tau = n T used in the seed; the label above needs the longer
run (1512 periods).</p>
</html>"));
end Omega0_9;
