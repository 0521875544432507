within SpurGear.Examples;
model Omega0_7_Period1 "Period-1 motion at Omega = 0.7 (zeta = 0.02, all Table 1 defaults)"
  extends SpurGear.GearPairDimensionless;
  annotation (
    experiment(StopTime = 2692.793703, Interval = 0.1795195802, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Seed study point Omega = 0.7, zeta = 0.02 with all other parameters at the
Table 1 defaults and zero initial conditions: stable period-1 motion (the seed
reports period-1 motion for Omega &lt; 0.799 and Omega &gt; 1.555).  This is the
reference orbit of the impact study (see
<a href=\"modelica://SpurGear.Examples.ImpactStates_Omega0_7\">ImpactStates_Omega0_7</a>).</p>
<p>The experiment covers 300 excitation periods T = 2 pi/Omega = 8.975979010 with
50 output points per period, so every 50th output sample is a point of the
Poincare section tau = n T.</p>
</html>"));
end Omega0_7_Period1;
