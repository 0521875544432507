within SpurGear.Examples;
model Omega1_3_Period3 "Period-3 motion at Omega = 1.3 (zeta = 0.02)"
  extends SpurGear.GearPairDimensionless(Omega = 1.3);
  annotation (
    experiment(StopTime = 1449.96584, Interval = 0.09666438934, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Seed study point Omega = 1.3, zeta = 0.02 (other parameters at the Table 1
defaults), zero initial conditions.  Period-3 motion: a periodic window inside the mixed region 1.191 &lt; Omega &lt; 1.459 of the seed; three Poincare points.</p>
<p>The experiment covers 300 excitation periods T = 2 pi/Omega = 4.833219467 with
50 output points per period, so every 50th output sample is a point of the
Poincare section tau = n T used in the seed.  Discard the first ~100 periods
(transient) before reading the Poincare section.</p>
</html>"));
end Omega1_3_Period3;
