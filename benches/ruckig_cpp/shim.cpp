// C entry points over ruckig::Ruckig<5> (compile-time DOFs: std::array, no allocation per
// call), for the plan bench only. Second-order problems: max_jerk = +inf.
#include <cmath>
#include <limits>
#include <ruckig/ruckig.hpp>

namespace {
constexpr size_t DOFS = 5;

struct Planner {
    ruckig::Ruckig<DOFS> otg;
    ruckig::InputParameter<DOFS> input;
    ruckig::Trajectory<DOFS> trajectory;
};
}  // namespace

extern "C" {

void* pp_ruckig_new() { return new Planner(); }

void pp_ruckig_free(void* planner) { delete static_cast<Planner*>(planner); }

// Sets the problem: arrays of 5 doubles each. `min_duration_s <= 0` means none.
void pp_ruckig_set(void* planner, const double* cur_pos, const double* cur_vel,
                   const double* cur_acc, const double* target_pos, const double* target_vel,
                   const double* vel_max, const double* acc_max, double min_duration_s) {
    auto& in = static_cast<Planner*>(planner)->input;
    for (size_t d = 0; d < DOFS; ++d) {
        in.current_position[d] = cur_pos[d];
        in.current_velocity[d] = cur_vel[d];
        in.current_acceleration[d] = cur_acc[d];
        in.target_position[d] = target_pos[d];
        in.target_velocity[d] = target_vel[d];
        in.target_acceleration[d] = 0.0;
        in.max_velocity[d] = vel_max[d];
        in.max_acceleration[d] = acc_max[d];
        in.max_jerk[d] = std::numeric_limits<double>::infinity();
    }
    if (min_duration_s > 0.0) {
        in.minimum_duration = min_duration_s;
    } else {
        in.minimum_duration.reset();
    }
}

// Calculates the trajectory of the problem set last; returns Ruckig's result code
// (>= 0: success) and writes the duration.
int pp_ruckig_calculate(void* planner, double* duration_s) {
    auto* p = static_cast<Planner*>(planner);
    const ruckig::Result r = p->otg.calculate(p->input, p->trajectory);
    *duration_s = p->trajectory.get_duration();
    return static_cast<int>(r);
}

// Position of every DOF at `t_s` into `pos` (5 doubles).
void pp_ruckig_position_at(const void* planner, double t_s, double* pos) {
    const auto* p = static_cast<const Planner*>(planner);
    std::array<double, DOFS> q, v, a;
    p->trajectory.at_time(t_s, q, v, a);
    for (size_t d = 0; d < DOFS; ++d) pos[d] = q[d];
}
}
