# The control loop's timing where the commands arrive: published by sim_robot a few times
# a second on `loop_timing` (a robot driver can publish the same), and copied by the
# controller into its status (ControllerStatus end_to_end_*).
# header.stamp: the step it was published at.
std_msgs/Header header
# End-to-end latency of the newest command received [s]: its step's sensor sample
# published -> the command received. NaN before the first command.
float64 loop_latency
# The largest since the previous message [s]; NaN when no command arrived in between.
float64 loop_latency_max
# Steps taken since the start, and of them the deadline misses (realtime: a step taken
# before the command of the previous step arrived; lockstep waits, so none).
uint64 steps
uint64 deadline_misses
