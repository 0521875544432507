within SpurGear;
package Examples "Experiments for the seed study points and a small drivetrain"
  extends SpurGear.Icons.ExamplesPackage;

  annotation (Documentation(info = "<html>
<p>One experiment per study point of the seed
(shared/seeds/000_2388099c6c0cf04b.txt), each with an
<code>experiment(StopTime, Interval, Tolerance)</code> annotation:</p>
<table border=\"1\" cellspacing=\"0\" cellpadding=\"2\">
<tr><th>model</th><th>Omega</th><th>zeta</th><th>seed's claim</th><th>computed label</th></tr>
<tr><td>Omega0_7</td><td>0.7</td><td>0.02</td><td>period 1</td><td>P2</td></tr>
<tr><td>Omega0_9</td><td>0.9</td><td>0.02</td><td>period 4</td><td>P8</td></tr>
<tr><td>Omega1_219</td><td>1.219</td><td>0.02</td><td>chaos</td><td>chaos</td></tr>
<tr><td>Omega1_3</td><td>1.3</td><td>0.02</td><td>period 3</td><td>P3</td></tr>
<tr><td>Omega1_442</td><td>1.442</td><td>0.02</td><td>period 6</td><td>chaos</td></tr>
<tr><td>Zeta0</td><td>0.7</td><td>0</td><td>chaos</td><td>chaos</td></tr>
<tr><td>Zeta0_01</td><td>0.7</td><td>0.01</td><td>period 3</td><td>P2 (not robust)</td></tr>
<tr><td>ImpactStates_Omega0_7</td><td>0.7</td><td>0.02</td><td colspan=\"2\">impact type for one initial condition</td></tr>
</table>
<p>The models are named after their study point. The seed's claims are what the
seed reports; the computed labels are those of the literal model from zero
initial conditions (1000 transient and 512 sampled excitation periods), found
alike by the SpurGearPair FMU and by rumoca 0.10.2 simulating these models
(tests/test_modelica.py); where they differ from the seed, the model is not
tuned to agree.  Also here: <code>TorsionalStudyPoint</code> (the physical model
parameterised from a dimensionless point) and <code>Drivetrain</code>.</p>
</html>"));
end Examples;
