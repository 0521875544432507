within SpurGear.Examples;
model Omega0_9_Period4 "Period-4 motion at Omega = 0.9 (zeta = 0.02)"
  extends SpurGear.GearPairDimensionless(Omega = 0.9);
  annotation (
    experiment(StopTime = 2094.395102, Interval = 0.1396263402, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Seed study point Omega = 0.9, zeta = 0.02 (other parameters at the Table 1
defaults), zero initial conditions.  Period-4 motion: the seed reports period-4 motion for Omega in (0.865, 1.028); at Omega = 0.9 the phase portrait shows two closed orbits with indentations and the spectrum has discrete lines at n Omega/4.</p>
<p>The experiment covers 300 excitation periods T = 2 pi/Omega = 6.981317008 with
50 output points per period, so every 50th output sample is a point of the
Poincare section tau = n T used in the seed.  Discard the first ~100 periods
(transient) before reading the Poincare section.</p>
</html>"));
end Omega0_9_Period4;
