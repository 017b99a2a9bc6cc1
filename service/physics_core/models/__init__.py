"""Physical models of the robot: chassis limits, the mass tree, stability and ballistics."""
