within SpurGear.Examples;
model Zeta0 "Seed study point Omega = 0.7, zeta = 0 (seed: chaotic motion; computed: chaos)"
  extends SpurGear.GearPairDimensionless(zeta = 0.0);
  annotation (
    experiment(StopTime = 2692.793703, Interval = 0.1795195802, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Seed study point Omega = 0.7, zeta = 0 (other parameters at the Table 1 defaults), zero
initial conditions; the model is named after the point, not after a motion.</p>
<p><b>Seed's claim:</b> chaotic motion (fully chaotic for zeta &lt; 0.00275: dense Poincare section, continuous spectrum).</p>
<p><b>Computed label:</b> <code>chaos</code>, under the literal model (the seed's
equations as written) from zero initial conditions after 1000 transient and
512 sampled excitation periods, both with the SpurGearPair FMU's exact
piecewise-linear solver and with this model compiled and simulated by rumoca
0.10.2 (tests/test_modelica.py checks both).</p>
<p>The experiment covers 300 excitation periods T = 2 pi/Omega = 8.97597901 with
50 output points per period, so every 50th output sample is a point of the
Poincare section tau = n T used in the seed; the label above needs the longer
run (1512 periods).</p>
</html>"));
end Zeta0;
