# Centre of pressure (Ito 2017 eq. 16 and its N-cell extension) in header.frame_id.
std_msgs/Header header
# False when the CoP could not be computed; reason says why (never a number then).
bool valid
string reason
# Total CoP over all feet in contact [m].
geometry_msgs/Point cop
# Total normal force over all cells [N].
float64 normal_force
# Per foot, in the same order: name, CoP [m], normal force [N], contact flag.
string[] foot_names
geometry_msgs/Point[] foot_cop
float64[] foot_normal_force
bool[] foot_contact
