/* The negative control of check_no_float.cmake: an M3 object that does need the soft-float helpers
 * (a double product and an int-to-double conversion), which the check must report. */
double maif_float_canary(double a, int b) { return a * (double)b; }
