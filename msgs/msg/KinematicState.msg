# Kinematic state of the robot estimated from joint states (and IMU), in header.frame_id.
std_msgs/Header header
# True when the model stands on a floating base (free flyer): the base fields below are
# then estimated (orientation from the IMU, position and velocity by leg odometry from the
# feet in contact). False for a fixed base: the root link is the world's origin, at rest.
bool floating_base
geometry_msgs/Point base_position
geometry_msgs/Quaternion base_orientation
# Base (root link origin) linear and angular velocity, world-aligned [m/s, rad/s].
geometry_msgs/Vector3 base_linear_velocity
geometry_msgs/Vector3 base_angular_velocity
# Centre of mass position [m] and velocity [m/s].
geometry_msgs/Point com
geometry_msgs/Vector3 com_velocity
# Joint state in the order of the model's joints [rad or m, rad/s or m/s].
string[] joint_names
float64[] joint_positions
float64[] joint_velocities
# Number of columns of the Jacobians below (generalised velocity dimension): the joints,
# after six base columns on a floating base (Pinocchio's free-flyer order: the root's
# linear then angular velocity, both in the root frame).
uint32 jacobian_columns
# CoM Jacobian, 3 x jacobian_columns, row-major.
float64[] com_jacobian
# Contact points: names, whether each is in contact (its foot's flag from the CoP
# estimator; all true on a fixed base), positions [m], and the stacked
# 3 x jacobian_columns translational Jacobians (row-major, one block per contact), as
# Hyon 2007 eq. 28 needs.
string[] contact_names
bool[] contact_active
geometry_msgs/Point[] contact_positions
float64[] contact_jacobians
# Task points (Hyon 2007 Sec. III-B: a hand or a swinging foot the controller moves or
# pushes with; the state estimator's task_frames, empty by default): names, positions [m],
# velocities [m/s] (world-aligned) and the stacked 3 x jacobian_columns translational
# Jacobians (row-major, one block per point), as eq. 34 needs.
string[] task_names
geometry_msgs/Point[] task_positions
geometry_msgs/Vector3[] task_velocities
float64[] task_jacobians
