within SpurGear.Examples;
model Omega1_442_Period6 "Period-6 motion at Omega = 1.442 (zeta = 0.02)"
  extends SpurGear.GearPairDimensionless(Omega = 1.442);
  annotation (
    experiment(StopTime = 1307.181409, Interval = 0.08714542728, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Seed study point Omega = 1.442, zeta = 0.02 (other parameters at the Table 1
defaults), zero initial conditions.  Period-6 motion: the seed reports period-6 motion at Omega = 1.442, near the end of the mixed region.</p>
<p>The experiment covers 300 excitation periods T = 2 pi/Omega = 4.357271364 with
50 output points per period, so every 50th output sample is a point of the
Poincare section tau = n T used in the seed.  Discard the first ~100 periods
(transient) before reading the Poincare section.</p>
</html>"));
end Omega1_442_Period6;
