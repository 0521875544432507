within SpurGear.Examples;
model Zeta0_01_Period3 "Period-3 motion at Omega = 0.7, zeta = 0.01"
  extends SpurGear.GearPairDimensionless(zeta = 0.01);
  annotation (
    experiment(StopTime = 2692.793703, Interval = 0.1795195802, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Seed study point Omega = 0.7, zeta = 0.01 (other parameters at the Table 1
defaults), zero initial conditions.  Damping study, zeta = 0.01: the seed reports period-3 motion for 0.00275 &lt; zeta &lt; 0.0165, with spectral lines at n Omega/3 and three Poincare points.</p>
<p>The experiment covers 300 excitation periods T = 2 pi/Omega = 8.97597901 with
50 output points per period, so every 50th output sample is a point of the
Poincare section tau = n T used in the seed.  Discard the first ~100 periods
(transient) before reading the Poincare section.</p>
</html>"));
end Zeta0_01_Period3;
