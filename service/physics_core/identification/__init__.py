"""Learning the constants the robot really has: recursive least squares and offline fits."""
