within SpurGear.Examples;
model Zeta0_Chaos "Undamped gear pair at Omega = 0.7 (zeta = 0): chaotic motion"
  extends SpurGear.GearPairDimensionless(zeta = 0.0);
  annotation (
    experiment(StopTime = 2692.793703, Interval = 0.1795195802, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Seed study point Omega = 0.7, zeta = 0.0 (other parameters at the Table 1
defaults), zero initial conditions.  Damping study, zeta = 0: the seed reports fully chaotic motion for zeta &lt; 0.00275 (dense Poincare section, continuous spectrum).</p>
<p>The experiment covers 300 excitation periods T = 2 pi/Omega = 8.97597901 with
50 output points per period, so every 50th output sample is a point of the
Poincare section tau = n T used in the seed.  Discard the first ~100 periods
(transient) before reading the Poincare section.</p>
</html>"));
end Zeta0_Chaos;
