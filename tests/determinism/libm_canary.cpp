// Not linked anywhere: an object that calls libm, so the symbol scan's own test can see it fail.
#include <cmath>

double tunesim_libm_canary(double x) { return std::sin(x) + std::atan2(x, 2.0); }
