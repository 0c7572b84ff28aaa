# Status of the balance controller, published every control cycle.
std_msgs/Header header
# Loop mode (lockstep or realtime), active law and feedback variant.
string mode
string law
string feedback
# Watchdog: ok or tripped, and the reason when tripped; safe_mode is true while
# the controller holds posture with damping instead of running the law.
string watchdog_state
string watchdog_reason
bool safe_mode
# Integrator state(s) of the law (tau_f of Ito 2017 eq. 7 or 19).
float64[] integrator_state
# Commanded joint torques of this cycle [N m].
float64[] effort
# This cycle: its input sample sent (DDS source timestamp: the sensor's with inputs:
# sensors, the state estimator's otherwise) -> the command sent [s], and the law's compute
# time [s]. The whole loop, to the command received, is end_to_end_latency below.
float64 loop_latency
float64 compute_time
# Cycles run and inputs older than the deadline, since start.
uint64 cycles
uint64 deadline_misses
# Realtime watchdog, since start: how often it tripped (an input older than
# watchdog.deadline) and how often it recovered (every input fresh again for
# watchdog.recover_time).
uint64 watchdog_trips
uint64 watchdog_recoveries
# End to end, from the newest `loop_timing` report of where the commands arrive (sim_robot):
# the sensor sample published -> the command received [s] (NaN with no report yet); the
# steps taken there and, of them, the deadline misses (a step taken before the command
# of the previous step arrived; 0 and 0 with no report).
float64 end_to_end_latency
uint64 end_to_end_deadline_misses
uint64 end_to_end_steps
# One commander per robot (docs/safety.md): sole (no other writer on joint_commands),
# confirmed (other writers, but the robot side's `commander` names this controller),
# refused (others, not named, exclusive: this controller sends no command), shared
# (others, not named, not exclusive: it sends, the robot side arbitrates); and the other
# writers, by node name (or writer GUID while a node is not known).
string command_state
string[] other_commanders
# The full-body law (Hyon 2007): the force each contact point is to apply to the ground
# this cycle (the desired GAF distributed, eqs. 22-28; at rest they sum to the weight
# pressing down, z negative) [N], world frame, by the kinematic state's contact names; its
# z is the desired normal force f_zSj (f-bar) of Fig. 10. Empty for the other laws and
# while the safe hold commands.
string[] contact_names
geometry_msgs/Vector3[] desired_contact_forces
