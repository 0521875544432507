within SpurGear;
package Interfaces "Rotational connectors, plug-compatible with Modelica.Mechanics.Rotational.Interfaces"
  extends SpurGear.Icons.Package;

  annotation (Documentation(info = "<html>
<p>Local copies of the one-dimensional rotational flanges of the Modelica
Standard Library.  Each has the potential variable <code>phi</code>
(absolute rotation angle, rad) and the flow variable <code>tau</code> (cut
torque, N.m), with the same names and types (<code>SpurGear.Units</code>
mirrors <code>Modelica.Units.SI</code>), so a <code>SpurGear</code> flange can
be connected to any MSL <code>Modelica.Mechanics.Rotational</code> flange.
As in the MSL, a positive <code>tau</code> is a torque acting on the component
that owns the flange, in the positive <code>phi</code> direction.</p>
</html>"));
end Interfaces;
