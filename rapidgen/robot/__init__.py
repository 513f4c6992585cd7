"""The robot: its data file (axis ranges, speeds, DH parameters, each with its source), forward
and inverse kinematics, rotations, and tool and work-object data. Stage 1 of the pipeline: it
imports nothing from the later stages."""
