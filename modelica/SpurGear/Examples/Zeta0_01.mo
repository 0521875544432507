within SpurGear.Examples;
model Zeta0_01 "Seed study point Omega = 0.7, zeta = 0.01 (seed: period-3 motion; computed: P2)"
  extends SpurGear.GearPairDimensionless(zeta = 0.01);
  annotation (
    experiment(StopTime = 2692.793703, Interval = 0.1795195802, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Seed study point Omega = 0.7, zeta = 0.01 (other parameters at the Table 1 defaults), zero
initial conditions; the model is named after the point, not after a motion.</p>
<p><b>Seed's claim:</b> period-3 motion (for 0.00275 &lt; zeta &lt; 0.0165, with spectral lines at n Omega/3 and three Poincare points).</p>
<p><b>Computed label:</b> <code>P2</code>, under the literal model (the seed's
equations as written) from zero initial conditions after 1000 transient and
512 sampled excitation periods, both with the SpurGearPair FMU's exact
piecewise-linear solver and with this model compiled and simulated by rumoca
0.10.2 (tests/test_modelica.py checks both). The label from zero initial conditions is not robust here: the FMU run started from X = 1e-9 ends on another (unresolved) motion, so a different integrator may land elsewhere.</p>
<p>The experiment covers 300 excitation periods T = 2 pi/Omega = 8.97597901 with
50 output points per period, so every 50th output sample is a point of the
Poincare section tau = n T used in the seed; the label above needs the longer
run (1512 periods).</p>
</html>"));
end Zeta0_01;
