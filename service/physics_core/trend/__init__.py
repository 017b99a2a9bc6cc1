"""What changed on the robot across an event's recordings (``physics-core trend``): pure, no I/O."""
