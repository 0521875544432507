within SpurGear.Examples;
model Omega1_219_Chaos "Chaotic motion at Omega = 1.219 (zeta = 0.02)"
  extends SpurGear.GearPairDimensionless(Omega = 1.219);
  annotation (
    experiment(StopTime = 1546.313037, Interval = 0.1030875358, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Seed study point Omega = 1.219, zeta = 0.02 (other parameters at the Table 1
defaults), zero initial conditions.  Chaotic motion: the seed reports a dense Poincare section, a non-repeating phase trajectory and a continuous spectrum at Omega = 1.219. Results of a chaotic simulation depend on the solver and tolerance in detail; only statistics (Poincare set, spectrum) are reproducible.</p>
<p>The experiment covers 300 excitation periods T = 2 pi/Omega = 5.15437679 with
50 output points per period, so every 50th output sample is a point of the
Poincare section tau = n T used in the seed.  Discard the first ~100 periods
(transient) before reading the Poincare section.</p>
</html>"));
end Omega1_219_Chaos;
