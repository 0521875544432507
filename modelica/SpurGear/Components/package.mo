within SpurGear;
package Components "Tiny rotational components used by the examples (MSL-like, no MSL dependency)"
  extends SpurGear.Icons.Package;

  annotation (Documentation(info = "<html>
<p>Minimal rotational components with the same equations and sign
conventions as their namesakes in <code>Modelica.Mechanics.Rotational</code>;
they exist only so that the examples run without the Modelica Standard
Library.  In a model that uses the MSL, use the MSL components instead; the
flanges are plug-compatible.</p>
</html>"));
end Components;
