within SpurGear;
package Icons "Icon classes used in the package"
  extends Icons.Package;

  partial package Package "Icon for packages"
    annotation (
      Icon(coordinateSystem(extent = {{-100, -100}, {100, 100}}),
        graphics = {Rectangle(extent = {{-100, -100}, {100, 100}},
          lineColor = {128, 128, 128}, fillColor = {245, 245, 245},
          fillPattern = FillPattern.Solid, radius = 25)}),
      Documentation(info = "<html><p>Standard package icon (a rounded grey box).</p></html>"));
  end Package;

  partial package ExamplesPackage "Icon for packages of examples"
    extends Icons.Package;
    annotation (
      Icon(graphics = {Polygon(points = {{-36, 60}, {64, 0}, {-36, -60}, {-36, 60}},
        lineColor = {75, 138, 73}, fillColor = {75, 138, 73},
        fillPattern = FillPattern.Solid)}),
      Documentation(info = "<html><p>Icon for a package of runnable examples (a green play symbol).</p></html>"));
  end ExamplesPackage;

  annotation (Documentation(info = "<html><p>Icon classes; they have no equations.</p></html>"));
end Icons;
