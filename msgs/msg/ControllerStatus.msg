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
# Latency from the sensor stamp to the command (this cycle) [s], and compute time [s].
float64 loop_latency
float64 compute_time
# Cycles run and inputs older than the deadline, since start.
uint64 cycles
uint64 deadline_misses
