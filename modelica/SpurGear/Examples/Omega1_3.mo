within SpurGear.Examples;
model Omega1_3 "Seed study point Omega = 1.3, zeta = 0.02 (seed: period-3 motion; computed: P3)"
  extends SpurGear.GearPairDimensionless(Omega = 1.3);
  annotation (
    experiment(StopTime = 1449.96584, Interval = 0.09666438934, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Seed study point Omega = 1.3, zeta = 0.02 (other parameters at the Table 1 defaults), zero
initial conditions; the model is named after the point, not after a motion.</p>
<p><b>Seed's claim:</b> period-3 motion (a periodic window inside the mixed region 1.191 &lt; Omega &lt; 1.459; three Poincare points).</p>
<p><b>Computed label:</b> <code>P3</code>, under the literal model (the seed's
equations as written) from zero initial conditions after 1000 transient and
512 sampled excitation periods, both with the SpurGearPair FMU's exact
piecewise-linear solver and with this model compiled and simulated by rumoca
0.10.2 (tests/test_modelica.py checks both).</p>
<p>The experiment covers 300 excitation periods T = 2 pi/Omega = 4.833219467 with
50 output points per period, so every 50th output sample is a point of the
Poincare section tau = n T used in the seed; the label above needs the longer
run (1512 periods).</p>
</html>"));
end Omega1_3;
