// Deliberately computes in double: the soft-double audit must reject it.
double rangefuse_negative_control_double(double a, double b) { return a * b + a / b; }
