// A controller shaped like a ros2_control controller (controller_interface::ControllerInterface):
// on_configure() builds the fuzzytrack controller and sizes every buffer, update() runs once
// per control period on the state interfaces (position, velocity) and writes the command
// interfaces, without allocating. ROS itself is not needed to build this file: the few ROS
// types it uses are stood in for below, with the same names and shapes, so the class drops
// into a real controller plugin by replacing them with the ROS headers.
//
// As a check, main() replays the cases written by the Rust side
// (cargo run -p fuzzytrack-capi --example capi_expected > expected.txt) for the paper's
// controllers and compares every command to 1e-12:
//
//   ./ros2_style_controller expected.txt
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzzytrack.h"

namespace controller_interface {
enum class return_type { OK, ERROR };
}  // namespace controller_interface

namespace rclcpp_lifecycle::node_interfaces {
enum class CallbackReturn { SUCCESS, FAILURE, ERROR };
}  // namespace rclcpp_lifecycle::node_interfaces

namespace rclcpp {
/// Stand-ins for rclcpp::Time and rclcpp::Duration: seconds.
struct Time {
  double s;
  double seconds() const { return s; }
};
struct Duration {
  double s;
  double seconds() const { return s; }
};
}  // namespace rclcpp

namespace fuzzytrack_ros {

using controller_interface::return_type;
using rclcpp_lifecycle::node_interfaces::CallbackReturn;

/// Owns an FtController; frees it with ft_controller_free.
struct ControllerDeleter {
  void operator()(FtController* c) const { ft_controller_free(c); }
};
using ControllerHandle = std::unique_ptr<FtController, ControllerDeleter>;

/// The joint-space tracking controller: reference from a trajectory topic (here: set
/// directly), state from the hardware's position and velocity interfaces, command to the
/// effort (or voltage) interfaces.
class FuzzyTrackController {
 public:
  /// Parameters a real plugin reads from its node: the scenario and the controller's name in it.
  CallbackReturn on_configure(const std::string& scenario, const std::string& name) {
    FtController* raw = nullptr;
    if (ft_controller_from_scenario(scenario.c_str(), name.c_str(), &raw) != FT_OK) {
      error_ = ft_last_error();
      return CallbackReturn::ERROR;
    }
    controller_.reset(raw);
    const std::size_t n = ft_controller_dof(raw);
    // Every buffer update() touches is sized here, once.
    state_position_.assign(n, 0.0);
    state_velocity_.assign(n, 0.0);
    command_.assign(n, 0.0);
    q_ref_.assign(n, 0.0);
    qd_ref_.assign(n, 0.0);
    qdd_ref_.assign(n, 0.0);
    return CallbackReturn::SUCCESS;
  }

  CallbackReturn on_activate() {
    if (!controller_ || ft_controller_reset(controller_.get()) != FT_OK) {
      return CallbackReturn::ERROR;
    }
    return CallbackReturn::SUCCESS;
  }

  /// One control period: read the state interfaces, compute, write the command interfaces.
  /// Allocates nothing and takes no lock.
  return_type update(const rclcpp::Time& time, const rclcpp::Duration& period) {
    const FtControlInput input{time.seconds(),     period.seconds(),       command_.size(),
                               q_ref_.data(),      qd_ref_.data(),         qdd_ref_.data(),
                               state_position_.data(), state_velocity_.data()};
    if (ft_controller_update(controller_.get(), &input, command_.data(), command_.size()) !=
        FT_OK) {
      return return_type::ERROR;  // the command interfaces keep their last value
    }
    return return_type::OK;
  }

  const std::string& error() const { return error_; }

  // What the hardware and the reference subscriber would write, and the commands.
  std::vector<double> state_position_, state_velocity_, command_;
  std::vector<double> q_ref_, qd_ref_, qdd_ref_;

 private:
  ControllerHandle controller_;
  std::string error_;
};

}  // namespace fuzzytrack_ros

namespace {

bool close_to(double got, double want) {
  const double scale = std::fabs(want) > 1.0 ? std::fabs(want) : 1.0;
  return std::fabs(got - want) <= 1e-12 * scale;
}

void read_into(std::istringstream& in, std::vector<double>& v) {
  for (double& x : v) {
    if (!(in >> x)) throw std::runtime_error("malformed line");
  }
}

}  // namespace

int main(int argc, char** argv) {
  using fuzzytrack_ros::CallbackReturn;
  using fuzzytrack_ros::FuzzyTrackController;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s EXPECTED.txt\n", argv[0]);
    return 2;
  }
  int passed = 0;
  int failed = 0;
  for (const char* name : {"PD", "FLC", "CTC", "SMC"}) {
    FuzzyTrackController c;
    if (c.on_configure("paper", name) != CallbackReturn::SUCCESS ||
        c.on_activate() != CallbackReturn::SUCCESS) {
      std::fprintf(stderr, "cannot configure %s: %s\n", name, c.error().c_str());
      return 2;
    }
    const std::string label = std::string("paper/") + name;
    std::ifstream file(argv[1]);
    std::string line;
    std::vector<double> want(c.command_.size());
    while (std::getline(file, line)) {
      std::istringstream in(line);
      std::string kind, case_name;
      double t = 0.0, dt = 0.0;
      std::size_t dof = 0;
      in >> kind >> case_name;
      if (kind != "ctrl" || case_name != label) continue;
      in >> t >> dt >> dof;
      if (dof != c.command_.size()) throw std::runtime_error("joint count");
      read_into(in, c.q_ref_);
      read_into(in, c.qd_ref_);
      read_into(in, c.qdd_ref_);
      read_into(in, c.state_position_);
      read_into(in, c.state_velocity_);
      read_into(in, want);
      if (c.update(rclcpp::Time{t}, rclcpp::Duration{dt}) != fuzzytrack_ros::return_type::OK) {
        std::fprintf(stderr, "update failed: %s\n", ft_last_error());
        return 2;
      }
      for (std::size_t i = 0; i < dof; i++) {
        if (close_to(c.command_[i], want[i])) {
          passed++;
        } else {
          failed++;
          std::fprintf(stderr, "FAILED: %s t=%g joint %zu: %.17g, Rust %.17g\n", label.c_str(),
                       t, i, c.command_[i], want[i]);
        }
      }
    }
  }
  {
    FuzzyTrackController bad;
    if (bad.on_configure("paper", "LQR") == CallbackReturn::ERROR &&
        bad.error().find("no controller called LQR") != std::string::npos) {
      passed++;
    } else {
      failed++;
      std::fprintf(stderr, "FAILED: configuring an unknown controller must fail\n");
    }
  }
  std::printf("cpp: %d passed, %d failed\n", passed, failed);
  return failed == 0 && passed > 0 ? 0 : 1;
}
