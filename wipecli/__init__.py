"""wipecli: plan robotic wiping chores from a symbolic goal to a validated trajectory."""

__version__ = "0.1.0"
