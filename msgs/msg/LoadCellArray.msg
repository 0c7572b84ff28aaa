# The load cells of the robot, sampled together at header.stamp.
std_msgs/Header header
LoadCell[] cells
