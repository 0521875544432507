within SpurGear.Interfaces;
connector Flange_b "One-dimensional rotational flange (white circle), plug-compatible with Modelica.Mechanics.Rotational.Interfaces.Flange_b"
  SpurGear.Units.Angle phi "Absolute rotation angle of flange";
  flow SpurGear.Units.Torque tau "Cut torque in the flange";
  annotation (
    Icon(coordinateSystem(extent = {{-100, -100}, {100, 100}}),
      graphics = {Ellipse(extent = {{-100, 100}, {100, -100}},
        lineColor = {0, 0, 0}, fillColor = {255, 255, 255}, fillPattern = FillPattern.Solid)}),
    Documentation(info = "<html>
<p>Rotational flange with potential variable <code>phi</code> (rad) and flow
variable <code>tau</code> (N.m).  Same variable names, types and sign
convention as <code>Modelica.Mechanics.Rotational.Interfaces.Flange_b</code>;
the two flange classes differ only in their icon.</p>
</html>"));
end Flange_b;
