# One load cell under a sole: its configured name and the vertical force it measures.
string name
# Vertical (normal) force on the cell [N], positive when the ground pushes up.
float64 force
