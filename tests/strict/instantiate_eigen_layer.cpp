// Instantiates the Eigen layer's templates (fit, trajectory) for the strict
// clang check; the Cortex-M4 check covers the dependency-free core.
#include "rangefuse/fit.hpp"
#include "rangefuse/trajectory.hpp"

namespace rangefuse {

template struct Polynomial<double>;
template Status fit_polynomial<double>(const double*, const double*, const double*, std::size_t, int,
                                       Polynomial<double>*);
template Status select_degree<double>(const double*, const double*, std::size_t, int, DegreeMethod, int, int*);
template Status fit_linear<double>(const double*, const double*, std::size_t, std::size_t, LinearModel<double>*);
template Status fit_scale_shift<double>(const double*, const double*, const bool*, std::size_t, DepthSpace, bool,
                                        double*, double*);
template Status fit_trajectory<double>(const double*, const double*, const double*, std::size_t, int, TrajectoryMode,
                                       int, DegreeMethod, TrajectoryFit<double>*);

}  // namespace rangefuse
