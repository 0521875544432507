within SpurGear.Examples;
model TorsionalStudyPoint "Physical gear pair with constant torques, parameterised from a dimensionless study point"
  import SI = SpurGear.Units;
  // The names below deliberately differ from the parameter names of GearPairTorsional,
  // so that no modifier reads like a self-reference ("pair(I1 = I1)"), which some
  // tools resolve in the component's own scope.
  parameter Real zeta_d(unit = "1") = 0.02 "Damping ratio of the dimensionless study point";
  parameter Real Omega_d(unit = "1") = 0.7 "Mesh frequency ratio of the dimensionless study point";
  parameter Real Fm_d(unit = "1") = 0.1 "Mean force of the dimensionless study point";
  parameter Real Fah_d(unit = "1") = 0.2 "Error amplitude of the dimensionless study point";
  parameter SI.Angle phi_d = 0 "Excitation phase of the dimensionless study point";
  parameter SI.MomentOfInertia J1 = 0.01 "Moment of inertia of gear 1";
  parameter SI.MomentOfInertia J2 = 0.02 "Moment of inertia of gear 2";
  parameter SI.Length r1 = 0.03 "Base circle radius of gear 1";
  parameter SI.Length r2 = 0.04 "Base circle radius of gear 2";
  parameter SI.TranslationalSpringConstant k_mean = 2e8 "Mean mesh stiffness";
  parameter SI.Length b_half = 5e-5 "Half backlash";
  final parameter SI.Mass m_eq = 1/(r1^2/J1 + r2^2/J2) "Equivalent mass 1/(r1^2/J1 + r2^2/J2)";
  final parameter SI.AngularFrequency w_n = sqrt(k_mean/m_eq) "Natural frequency sqrt(k_mean/m_eq)";
  final parameter SI.Force F = Fm_d*k_mean*b_half "Physical mean force along the line of action";
  final parameter SI.Length e0 = Fah_d*b_half*sin(phi_d) "Transmission error at t = 0";
  final parameter SI.Velocity de0 = Fah_d*b_half*Omega_d*w_n*cos(phi_d) "Rate of the transmission error at t = 0";

  SpurGear.GearPairTorsional pair(
    I1 = J1, I2 = J2, rb1 = r1, rb2 = r2, km = k_mean, bh = b_half,
    ch = 2*zeta_d*m_eq*w_n, ea = Fah_d*b_half, omega_h = Omega_d*w_n, phi = phi_d,
    theta1(start = e0*r1*m_eq/J1), theta2(start = -e0*r2*m_eq/J2),
    w1(start = de0*r1*m_eq/J1), w2(start = -de0*r2*m_eq/J2)) "Gear pair"
    annotation (Placement(transformation(extent = {{-10, -10}, {10, 10}})));
  SpurGear.Components.ConstantTorque drive(tau_constant = F*r1) "Driving torque T1 = F*r1 on gear 1"
    annotation (Placement(transformation(extent = {{-60, -10}, {-40, 10}})));
  SpurGear.Components.ConstantTorque load(tau_constant = -F*r2) "Load torque T2 = F*r2 opposing gear 2"
    annotation (Placement(transformation(extent = {{60, -10}, {40, 10}})));
  output Real X(unit = "1") "Dimensionless dynamic transmission error pair.x/b_half";
  output Real tau(unit = "1") "Dimensionless time w_n*t";
equation
  connect(drive.flange, pair.flange_a) annotation (Line(points = {{-40, 0}, {-10, 0}}));
  connect(load.flange, pair.flange_b) annotation (Line(points = {{40, 0}, {10, 0}}));
  X = pair.x/b_half;
  tau = w_n*time;
  annotation (
    experiment(StopTime = 0.4618103102, Interval = 3.078735401e-05, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>The physical model <a href=\"modelica://SpurGear.GearPairTorsional\">GearPairTorsional</a>
with parameters derived from a dimensionless study point
(<code>zeta_d</code>, <code>Omega_d</code>, <code>Fm_d</code>, <code>Fah_d</code>,
<code>phi_d</code>) and arbitrary physical inertias <code>J1</code>, <code>J2</code>,
base radii <code>r1</code>, <code>r2</code>, mean mesh stiffness <code>k_mean</code>
and half backlash <code>b_half</code>:</p>
<pre>
  m_eq = 1/(r1^2/J1 + r2^2/J2),  w_n = sqrt(k_mean/m_eq)
  ch = 2 zeta_d m_eq w_n,  omega_h = Omega_d w_n,  ea = Fah_d b_half
  T1 = Fm_d k_mean b_half r1 (drive),  T2 = Fm_d k_mean b_half r2 (load)
</pre>
<p>The initial angles and speeds put the relative coordinate at
<code>X(0) = 0</code>, <code>dX/dtau(0) = 0</code> (matching the zero initial
conditions of the dimensionless model) and give the rigid-body mode zero
momentum, so the shafts do not drift.  Then <code>X = pair.x/b_half</code> versus
<code>tau = w_n t</code> must coincide with
<a href=\"modelica://SpurGear.GearPairDimensionless\">GearPairDimensionless</a>
for the same <code>zeta, Omega, Fm, Fah, phi</code> (the <code>*_d</code> values; a, b, eps at their defaults);
tests/test_modelica.py checks this.  The experiment covers 300 excitation
periods of the default point Omega = 0.7.</p>
</html>"));
end TorsionalStudyPoint;
