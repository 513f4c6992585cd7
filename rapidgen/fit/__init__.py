"""The redundancy fit: the 5-DOF task and its criterion, the reference phi along a path,
hit-and-run sampling, the basis, the least-squares fit and the model file. Imports the robot and
paths stages only."""
