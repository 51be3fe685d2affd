"""What stands between a user's input and the work: one-line refusals, checks before any work,
run folders that are never reused, resource limits, and interrupts that keep what was done.

The core packages (network, robot, control) know nothing of this package; the command-line entry
points and the experiment jobs use it.
"""
