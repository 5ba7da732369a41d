# Normal forces of the fingertip sensors, as the sensor driver publishes them (N, bias removed).
# header.stamp is the acquisition time of the sample.
Header header
string[] names
float64[] forces
