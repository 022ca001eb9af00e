"""Stage 10, outcome: replay a tool path over the medium (ideal or from forward kinematics)
and group a trajectory's samples by wiping action."""
