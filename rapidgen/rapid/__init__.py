"""RAPID output: number and identifier formatting, the template environment, the generated
redundancy module and painting programs. Imports the robot, paths and fit stages only."""
