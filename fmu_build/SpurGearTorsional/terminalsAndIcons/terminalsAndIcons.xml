<?xml version="1.0" encoding="UTF-8"?>
<!-- Terminals of SpurGearTorsional (issue 18 item 3), the FMI 3.0 "Terminals and Icons" file that FMI 2.0.4 allows in an
     FMU's terminalsAndIcons/ folder (fmiVersion is the version of this file's schema, fmi3TerminalsAndIcons.xsd).
     One terminal per rotational flange, the same pairs as SpurGearTorsional_OspModelDescription.xml's AngularMechanicalPorts.
     terminalKind: the Modelica connector a flange is (Modelica.Mechanics.Rotational.Interfaces.Flange; its
     potential is the angle phi, its flow the cut torque tau), so a Modelica-aware importer knows the kind.
     matchingRule plug: two flanges connect member by member (memberName tau to tau, w to w), and only if both
     have the same members. An absolute angle is not a member: no flange this one mates with has one, and plug
     would refuse the pair.
     variableKind of a torque: "inflow" if a positive value is a torque the outside applies to this FMU through the
     flange, "outflow" if it is a torque this FMU applies to the outside (Modelica's sign of a flange's tau); the
     speed is a potential, "signal". Connecting an outflow to an inflow is then a plain assignment.
     make fmu ships this file in build/SpurGearTorsional.fmu. -->
<fmiTerminalsAndIcons fmiVersion="3.0">
  <Terminals>
    <Terminal name="flange1" matchingRule="plug" terminalKind="Modelica.Mechanics.Rotational.Interfaces.Flange" description="Gear 1 (driving gear): torque tau1 in, speed w1 out">
      <!-- tau1 is the torque on the flange of gear 1, positive accelerating gear 1 (INTERFACE.md): inflow -->
      <TerminalMemberVariable variableName="tau1" memberName="tau" variableKind="inflow"/>
      <TerminalMemberVariable variableName="w1" memberName="w" variableKind="signal"/>
    </Terminal>
    <Terminal name="flange2" matchingRule="plug" terminalKind="Modelica.Mechanics.Rotational.Interfaces.Flange" description="Gear 2 (driven gear): torque tau2 in, speed w2 out">
      <!-- tau2 is the torque on the flange of gear 2, a load torque T2 is tau2 = -T2 (INTERFACE.md): inflow -->
      <TerminalMemberVariable variableName="tau2" memberName="tau" variableKind="inflow"/>
      <TerminalMemberVariable variableName="w2" memberName="w" variableKind="signal"/>
    </Terminal>
  </Terminals>
</fmiTerminalsAndIcons>
