within SpurGear.Examples;
model Omega0_7 "Seed study point Omega = 0.7, zeta = 0.02 (seed: period-1 motion; computed: P2)"
  extends SpurGear.GearPairDimensionless;
  annotation (
    experiment(StopTime = 2692.793703, Interval = 0.1795195802, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Seed study point Omega = 0.7, zeta = 0.02 (other parameters at the Table 1 defaults), zero
initial conditions; the model is named after the point, not after a motion.</p>
<p><b>Seed's claim:</b> period-1 motion (the seed reports period-1 motion for Omega &lt; 0.799 and Omega &gt; 1.555).</p>
<p><b>Computed label:</b> <code>P2</code>, under the literal model (the seed's
equations as written) from zero initial conditions after 1000 transient and
512 sampled excitation periods, both with the SpurGearPair FMU's exact
piecewise-linear solver and with this model compiled and simulated by rumoca
0.10.2 (tests/test_modelica.py checks both). This is also the reference orbit of the impact study (see <a href=\"modelica://SpurGear.Examples.ImpactStates_Omega0_7\">ImpactStates_Omega0_7</a>).</p>
<p>The experiment covers 300 excitation periods T = 2 pi/Omega = 8.975979010 with
50 output points per period, so every 50th output sample is a point of the
Poincare section tau = n T used in the seed; the label above needs the longer
run (1512 periods).</p>
</html>"));
end Omega0_7;
