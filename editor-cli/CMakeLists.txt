# The aeroblocks command (added with the simulator).
