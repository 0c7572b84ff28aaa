# Kinematic state of the robot estimated from joint states (and IMU), in header.frame_id.
std_msgs/Header header
# Centre of mass position [m] and velocity [m/s].
geometry_msgs/Point com
geometry_msgs/Vector3 com_velocity
# Joint state in the order of the model's joints [rad or m, rad/s or m/s].
string[] joint_names
float64[] joint_positions
float64[] joint_velocities
# Number of columns of the Jacobians below (generalised velocity dimension).
uint32 jacobian_columns
# CoM Jacobian, 3 x jacobian_columns, row-major.
float64[] com_jacobian
# Contact points: names, positions [m], and the stacked 3 x jacobian_columns
# translational Jacobians (row-major, one block per contact), as Hyon 2007 eq. 28 needs.
string[] contact_names
geometry_msgs/Point[] contact_positions
float64[] contact_jacobians
