within SpurGear.Components;
model ConstantTorque "Constant torque acting on a flange (like Modelica.Mechanics.Rotational.Sources.ConstantTorque without support)"
  import SI = SpurGear.Units;
  parameter SI.Torque tau_constant = 0 "Torque acting on the connected flange, positive in the positive rotation direction";
  SpurGear.Interfaces.Flange_b flange "Flange on which the torque acts"
    annotation (Placement(transformation(extent = {{90, -10}, {110, 10}})));
equation
  flange.tau = -tau_constant;
  annotation (
    Icon(coordinateSystem(extent = {{-100, -100}, {100, 100}}),
      graphics = {Line(points = {{-80, 0}, {80, 0}}, color = {0, 0, 0}),
        Polygon(points = {{80, 0}, {50, 15}, {50, -15}, {80, 0}}, lineColor = {0, 0, 0},
          fillColor = {0, 0, 0}, fillPattern = FillPattern.Solid),
        Text(extent = {{-150, 60}, {150, 20}}, textString = "%tau_constant"),
        Text(extent = {{-150, -30}, {150, -70}}, textString = "%name")}),
    Documentation(info = "<html>
<p>Applies the torque <code>tau_constant</code> to the connected flange:
<code>flange.tau = -tau_constant</code> (MSL convention, so a positive value
accelerates the connected inertia in the positive direction).  The reaction
torque goes to ground (no support flange).</p>
</html>"));
end ConstantTorque;
