within SpurGear;
package Examples "Experiments for the seed study points and a small drivetrain"
  extends SpurGear.Icons.ExamplesPackage;

  annotation (Documentation(info = "<html>
<p>One experiment per study point of the seed
(shared/seeds/000_2388099c6c0cf04b.txt), each with an
<code>experiment(StopTime, Interval, Tolerance)</code> annotation:</p>
<table border=\"1\" cellspacing=\"0\" cellpadding=\"2\">
<tr><th>model</th><th>Omega</th><th>zeta</th><th>seed result</th></tr>
<tr><td>Omega0_7_Period1</td><td>0.7</td><td>0.02</td><td>period 1</td></tr>
<tr><td>Omega0_9_Period4</td><td>0.9</td><td>0.02</td><td>period 4</td></tr>
<tr><td>Omega1_219_Chaos</td><td>1.219</td><td>0.02</td><td>chaos</td></tr>
<tr><td>Omega1_3_Period3</td><td>1.3</td><td>0.02</td><td>period 3</td></tr>
<tr><td>Omega1_442_Period6</td><td>1.442</td><td>0.02</td><td>period 6</td></tr>
<tr><td>Zeta0_Chaos</td><td>0.7</td><td>0</td><td>chaos</td></tr>
<tr><td>Zeta0_01_Period3</td><td>0.7</td><td>0.01</td><td>period 3</td></tr>
<tr><td>ImpactStates_Omega0_7</td><td>0.7</td><td>0.02</td><td>impact type for one initial condition</td></tr>
</table>
<p>The motion types in the last column are the seed's claims; they were not
verified by the tests of this repository (which check the model equations
against independent implementations at periodic points).  Also here:
<code>TorsionalStudyPoint</code> (the physical model parameterised from a
dimensionless point) and <code>Drivetrain</code>.</p>
</html>"));
end Examples;
