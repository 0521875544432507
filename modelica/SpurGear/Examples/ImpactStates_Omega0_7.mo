within SpurGear.Examples;
model ImpactStates_Omega0_7 "Impact-state classification at Omega = 0.7, zeta = 0.02 for one initial condition (X0, V0)"
  extends SpurGear.GearPairDimensionless(X(start = X0), V(start = V0));
  parameter Real X0(unit = "1") = -1.5 "Initial value of X (seed grid: -2 <= X0 <= 2)";
  parameter Real V0(unit = "1") = 0.5 "Initial value of V (seed grid: -2 <= V0 <= 1)";
  parameter Real tTransient(unit = "1") = 897.5979010 "Transient discarded before the extremes are recorded (100 periods)";
  discrete Real Xmax(start = -1e10, fixed = true) "Largest local maximum of X after the transient";
  discrete Real Xmin(start = 1e10, fixed = true) "Smallest local minimum of X after the transient";
  output Integer impactType "Impact state: 1 no impact, 2 single-sided, 3 double-sided, 0 not yet classified";
equation
  // A local maximum (minimum) of X is where V crosses zero downwards (upwards).
  when V < 0 and time > tTransient then
    Xmax = max(pre(Xmax), X);
  end when;
  when V > 0 and time > tTransient then
    Xmin = min(pre(Xmin), X);
  end when;
  impactType = if Xmax < -1e9 or Xmin > 1e9 then 0
    elseif Xmin >= 1 then 1
    elseif Xmin >= -1 and Xmax >= 1 then 2
    elseif Xmin < -1 and Xmax >= 1 then 3
    else 0;
  annotation (
    experiment(StopTime = 1795.195802, Interval = 0.1795195802, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>Impact study of the seed (section <em>Impact States</em>, Table 4): at
Omega = 0.7, zeta = 0.02 the response is started from <code>(X0, V0)</code>
(the seed uses a 100 x 100 grid on [-2, 2] x [-2, 1]) and classified by the
extreme values of X on the settled motion:</p>
<ul>
<li><code>impactType = 1</code>, no impact (Type I): min X &gt;= 1;</li>
<li><code>impactType = 2</code>, single-sided impact (Type II): 1 &gt; min X &gt;= -1 and max X &gt;= 1;</li>
<li><code>impactType = 3</code>, double-sided impact (Type III): min X &lt; -1 and max X &gt;= 1.</li>
</ul>
<p>The extremes are taken from the local extrema of X (zero crossings of V)
after <code>tTransient</code> (100 excitation periods); the value at
<code>StopTime</code> (200 periods) is the classification.  The seed reports
about 45 % Type III, 55 % Type II and no Type I; sweep <code>X0</code>,
<code>V0</code> to reproduce the map.</p>
</html>"));
end ImpactStates_Omega0_7;
