within SpurGear.Components;
model Inertia "1D rotational component with inertia (like Modelica.Mechanics.Rotational.Components.Inertia)"
  import SI = SpurGear.Units;
  parameter SI.MomentOfInertia J(min = 0) = 1 "Moment of inertia";
  SI.Angle phi(start = 0, fixed = true) "Absolute rotation angle of component";
  SI.AngularVelocity w(start = 0, fixed = true) "Absolute angular velocity of component (= der(phi))";
  SI.AngularAcceleration a "Absolute angular acceleration of component (= der(w))";
  SpurGear.Interfaces.Flange_a flange_a "Left flange of the inertia"
    annotation (Placement(transformation(extent = {{-110, -10}, {-90, 10}})));
  SpurGear.Interfaces.Flange_b flange_b "Right flange of the inertia"
    annotation (Placement(transformation(extent = {{90, -10}, {110, 10}})));
equation
  phi = flange_a.phi;
  phi = flange_b.phi;
  w = der(phi);
  a = der(w);
  J*a = flange_a.tau + flange_b.tau;
  annotation (
    Icon(coordinateSystem(extent = {{-100, -100}, {100, 100}}),
      graphics = {Rectangle(extent = {{-50, 50}, {50, -50}}, lineColor = {0, 0, 0},
        fillColor = {192, 192, 192}, fillPattern = FillPattern.HorizontalCylinder),
        Text(extent = {{-150, -60}, {150, -100}}, textString = "%name")}),
    Documentation(info = "<html>
<p>Rigid rotating mass: <code>J der(w) = flange_a.tau + flange_b.tau</code>,
<code>phi = flange_a.phi = flange_b.phi</code>, <code>w = der(phi)</code>.
Angle and speed start at 0 (<code>fixed=true</code>); change them with
modifiers.</p>
</html>"));
end Inertia;
