<?xml version="1.0" encoding="UTF-8"?>
<!-- Terminals of DriveMotor (issue 18 item 3), the FMI 3.0 "Terminals and Icons" file that FMI 2.0.4 allows in an
     FMU's terminalsAndIcons/ folder (fmiVersion is the version of this file's schema, fmi3TerminalsAndIcons.xsd).
     One terminal per rotational flange, the same pairs as DriveMotor_OspModelDescription.xml's AngularMechanicalPorts.
     terminalKind: the Modelica connector a flange is (Modelica.Mechanics.Rotational.Interfaces.Flange; its
     potential is the angle phi, its flow the cut torque tau), so a Modelica-aware importer knows the kind.
     matchingRule plug: two flanges connect member by member (memberName tau to tau, w to w), and only if both
     have the same members. An absolute angle is not a member: no flange this one mates with has one, and plug
     would refuse the pair.
     variableKind of a torque: "inflow" if a positive value is a torque the outside applies to this FMU through the
     flange, "outflow" if it is a torque this FMU applies to the outside (Modelica's sign of a flange's tau); the
     speed is a potential, "signal". Connecting an outflow to an inflow is then a plain assignment.
     make fmu ships this file in build/DriveMotor.fmu. -->
<fmiTerminalsAndIcons fmiVersion="3.0">
  <Terminals>
    <Terminal name="flange" matchingRule="plug" terminalKind="Modelica.Mechanics.Rotational.Interfaces.Flange" description="The driven flange while J = 0: speed w in, torque tau out">
      <!-- tau = kt i is the torque the motor applies to the driven body (INTERFACE.md): outflow -->
      <TerminalMemberVariable variableName="tau" memberName="tau" variableKind="outflow"/>
      <TerminalMemberVariable variableName="w" memberName="w" variableKind="signal"/>
    </Terminal>
    <Terminal name="rotor" matchingRule="plug" terminalKind="Modelica.Mechanics.Rotational.Interfaces.Flange" description="The rotor's own flange while J &gt; 0: torque tauFlange in, speed wm out">
      <!-- tauFlange is the torque of the driven flange on the rotor, J dwm/dt = kt i + tauFlange (INTERFACE.md): inflow -->
      <TerminalMemberVariable variableName="tauFlange" memberName="tau" variableKind="inflow"/>
      <TerminalMemberVariable variableName="wm" memberName="w" variableKind="signal"/>
    </Terminal>
  </Terminals>
</fmiTerminalsAndIcons>
