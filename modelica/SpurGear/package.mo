within ;
package SpurGear "Nonlinear dynamics of a spur gear pair with backlash and time-varying mesh stiffness"
  extends SpurGear.Icons.Package;

  constant Real pi = 3.14159265358979323846 "Circle constant (local copy, no MSL dependency)";

  annotation (
    version = "0.1.0",
    Documentation(info = "<html>
<p>Models of the single-degree-of-freedom spur gear pair with backlash and
rectangular time-varying mesh stiffness studied in the seed study
<em>Dynamic Characteristics Analysis of Straight Spur Gears</em>
(shared/seeds/000_2388099c6c0cf04b.txt).</p>
<ul>
<li><a href=\"modelica://SpurGear.GearPairDimensionless\">GearPairDimensionless</a>:
the normalised equation
<code>X'' + 2 zeta X' + k(tau) f(X) = Fm + Fah Omega^2 sin(Omega tau + phi)</code>;
same variables, defaults and descriptions as the SpurGearPair FMU.</li>
<li><a href=\"modelica://SpurGear.GearPairTorsional\">GearPairTorsional</a>:
the physical two-rotor (pure torsional) model before normalisation, with
rotational flanges that plug into Modelica.Mechanics.Rotational.</li>
<li><a href=\"modelica://SpurGear.Examples\">Examples</a>: one experiment per
study point of the seed and a small drivetrain.</li>
</ul>
<p>The package is self-contained: it does not use the Modelica Standard Library
(local unit types in <code>SpurGear.Units</code>, local flanges in
<code>SpurGear.Interfaces</code>, tiny rotational components in
<code>SpurGear.Components</code>).  Load it with
<code>loadFile(\"modelica/SpurGear/package.mo\")</code>.</p>
</html>"));
end SpurGear;
