within SpurGear.Examples;
model Omega1_219 "Seed study point Omega = 1.219, zeta = 0.02 (seed: chaotic motion; computed: chaos)"
  extends SpurGear.GearPairDimensionless(Omega = 1.219);
  annotation (
    experiment(StopTime = 1546.313037, Interval = 0.1030875358, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Seed study point Omega = 1.219, zeta = 0.02 (other parameters at the Table 1 defaults), zero
initial conditions; the model is named after the point, not after a motion.</p>
<p><b>Seed's claim:</b> chaotic motion (a dense Poincare section, a non-repeating phase trajectory and a continuous spectrum).</p>
<p><b>Computed label:</b> <code>chaos</code>, under the literal model (the seed's
equations as written) from zero initial conditions after 1000 transient and
512 sampled excitation periods, both with the SpurGearPair FMU's exact
piecewise-linear solver and with this model compiled and simulated by rumoca
0.10.2 (tests/test_modelica.py checks both). Results of a chaotic simulation depend on the solver and tolerance in detail; only statistics (Poincare set, spectrum, Lyapunov exponent) are reproducible.</p>
<p>The experiment covers 300 excitation periods T = 2 pi/Omega = 5.15437679 with
50 output points per period, so every 50th output sample is a point of the
Poincare section tau = n T used in the seed; the label above needs the longer
run (1512 periods).</p>
</html>"));
end Omega1_219;
