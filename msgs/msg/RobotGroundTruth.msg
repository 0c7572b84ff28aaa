# What the simulator knows of a floating-base robot (sim_robot with model: urdf) and a
# real robot would not: published with each step, world frame.
std_msgs/Header header
geometry_msgs/Point base_position
geometry_msgs/Quaternion base_orientation
# Root link origin linear and angular velocity, world-aligned [m/s, rad/s].
geometry_msgs/Vector3 base_linear_velocity
geometry_msgs/Vector3 base_angular_velocity
# Centre of mass [m] and its velocity [m/s].
geometry_msgs/Point com
geometry_msgs/Vector3 com_velocity
# The ground's slope: pitch about the world y axis, then roll about the board's x [rad].
float64 slope_pitch
float64 slope_roll
# The contact points: names, the ground's force on each [N], in contact, sliding.
string[] contact_names
geometry_msgs/Vector3[] contact_forces
bool[] contact_active
bool[] contact_sliding
# The sum of the pushes acting now [N].
geometry_msgs/Vector3 push_force
bool fell
# Realtime mode: end-to-end loop latency of the newest command received [s] (NaN when
# none yet) and the deadline misses so far.
float64 loop_latency
uint64 deadline_misses
