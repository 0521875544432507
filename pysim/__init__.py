"""Analysis harness for the SpurGearPair FMU (driven through fmpy)."""
