# The robot side's commander (sim_robot's `commander` topic, reliable and transient
# local: a controller that starts later gets the newest): the one writer of
# joint_commands the robot obeys. Published at start and whenever it changes.
# header.stamp: the robot's time of the change.
std_msgs/Header header
# The node obeyed (fully qualified); empty: the first controller to send claims the robot.
string node
# The writer obeyed, its DDS GUID as rustdds prints it (24 hex digits of prefix, |, 8 of
# entity id); empty while the node has not sent since it was named.
string writer_guid
# Handovers since start; writers refused so far and their samples.
uint64 handovers
uint64 intruders
uint64 refused_samples
