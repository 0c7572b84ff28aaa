# What the simulator knows and a real robot would not: published with each step.
std_msgs/Header header
# External force on the body [N] (Ito 2017 eq. 21 for a slope) and the slope [rad].
float64 disturbance_force_x
float64 disturbance_force_y
float64 slope
# True ankle angle [rad] and rate [rad/s], contact forces at heel and toe [N].
float64 theta
float64 theta_dot
float64 heel_force
float64 toe_force
# True CoP [m] from the foot centre, positive toward the toe.
float64 cop
# Foot rotation about its edge [rad] (0 while flat) and the contact state:
# flat, tipping_toe, tipping_heel or fallen.
float64 foot_angle
string contact_state
bool fell
# Realtime mode: end-to-end loop latency of the newest command received [s] (the sensor
# sample of its step published -> the command in the simulator; NaN when none yet) and
# the deadline misses so far (a step taken before the command of the previous step came).
float64 loop_latency
uint64 deadline_misses
