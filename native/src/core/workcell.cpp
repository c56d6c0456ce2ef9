#include "millcell/core/workcell.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "millcell/core/error.hpp"
#include "sincos.hpp"

namespace millcell {
namespace {

bool is_rotary(const Link& L) { return L.joint != JointKind::kPrismatic; }

// Controller units per DH unit: deg per rad for rotary joints, mm per mm for the track.
double unit_scale(const Link& L) { return is_rotary(L) ? 180.0 / kPi : 1.0; }

std::string where(const std::string& source, int i, const Link& L) {
  std::ostringstream os;
  os << source << ": links[" << i << "] ('" << L.name << "')";
  return os.str();
}

}  // namespace

std::string_view to_string(JointKind kind) {
  switch (kind) {
    case JointKind::kRevolute: return "revolute";
    case JointKind::kPrismatic: return "prismatic";
    case JointKind::kVirtual: return "virtual";
  }
  return "?";
}

Workcell::Workcell(std::array<Link, kNumJoints> links, JointVector home_axes, double characteristic_length, Pose X_BP,
                   std::string source)
    : links_(std::move(links)),
      characteristic_length_(characteristic_length),
      X_BP_(std::move(X_BP)),
      source_(std::move(source)) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kNumJoints; ++i) {
    const Link& L = links_[static_cast<std::size_t>(i)];
    const std::string at = where(source_, i, L);
    if (L.axis != kAxisNames[static_cast<std::size_t>(i)]) {
      throw InputError(at + ": axis '" + L.axis + "' where the chain needs '" +
                       kAxisNames[static_cast<std::size_t>(i)] +
                       "' (the chain runs E2, E1, A1..A6, spin from the table frame to the TCP)");
    }
    const JointKind expected = i == kTrack  ? JointKind::kPrismatic
                               : i == kSpin ? JointKind::kVirtual
                                            : JointKind::kRevolute;
    if (L.joint != expected) {
      throw InputError(at + ": joint '" + std::string(to_string(L.joint)) + "' for axis " + L.axis +
                       ", which must be " + std::string(to_string(expected)));
    }
    for (const auto& [key, value] :
         {std::pair{"alpha", L.alpha}, {"a", L.a}, {"theta", L.theta}, {"d", L.d}, {"offset", L.offset}}) {
      if (!std::isfinite(value)) throw InputError(at + ": " + key + " is not a finite number");
    }
    if (L.sign != 1.0 && L.sign != -1.0) {
      std::ostringstream os;
      os << at << ": sign must be 1 or -1, not " << L.sign;
      throw InputError(os.str());
    }
    cos_alpha_[i] = std::cos(L.alpha);
    sin_alpha_[i] = std::sin(L.alpha);
    detail::sincos(L.joint == JointKind::kPrismatic ? L.theta : L.theta + 0.0, sin_theta0_[i], cos_theta0_[i]);
    if (L.joint == JointKind::kVirtual) {
      lower_[i] = -kInf;
      upper_[i] = kInf;
      continue;
    }
    if (std::isnan(L.min) || std::isnan(L.max) || !(L.min < L.max)) {
      std::ostringstream os;
      os << at << ": min (" << L.min << ") must be less than max (" << L.max << ")";
      throw InputError(os.str());
    }
    const double lo = (L.min - L.offset) / (L.sign * unit_scale(L));
    const double hi = (L.max - L.offset) / (L.sign * unit_scale(L));
    lower_[i] = std::min(lo, hi);
    upper_[i] = std::max(lo, hi);
  }
  if (!std::isfinite(characteristic_length_) || characteristic_length_ <= 0.0) {
    std::ostringstream os;
    os << source_ << ": characteristic_length must be a positive number of mm, not " << characteristic_length_;
    throw InputError(os.str());
  }
  home_ = joints_from_axes(home_axes);
  for (int i = 0; i < kNumJoints; ++i) {
    const Link& L = links_[static_cast<std::size_t>(i)];
    if (!std::isfinite(home_axes[i]) || home_[i] < lower_[i] || home_[i] > upper_[i]) {
      std::ostringstream os;
      os << source_ << ": home." << L.axis << " = " << home_axes[i] << " is outside the axis range [" << L.min << ", "
         << L.max << "]";
      throw InputError(os.str());
    }
  }
}

const char* to_string(ControllerGeneration generation) {
  return generation == ControllerGeneration::kKrc2 ? "krc2" : "krc4";
}

void Workcell::set_controller(ControllerModel controller) {
  const auto check = [&](const std::optional<JointVector>& limits, const char* key, const char* per) {
    if (!limits) return;
    for (int i = 0; i < kSpin; ++i) {
      const double v = (*limits)[i];
      if (!(v > 0.0)) {
        const bool linear = links_[static_cast<std::size_t>(i)].joint == JointKind::kPrismatic;
        std::ostringstream os;
        os << source_ << ": axis_limits." << key << "." << kAxisNames[static_cast<std::size_t>(i)] << " = " << v
           << ": must be > 0 [" << (linear ? "mm" : "deg") << per << "]";
        throw InputError(os.str());
      }
    }
  };
  check(controller.max_velocity, "velocity", "/s");
  check(controller.max_acceleration, "acceleration", "/s^2");
  if (!(controller.orientation_velocity > 0.0) || !std::isfinite(controller.orientation_velocity)) {
    std::ostringstream os;
    os << source_ << ": axis_limits.orientation = " << controller.orientation_velocity << ": must be > 0 [deg/s]";
    throw InputError(os.str());
  }
  controller_ = std::move(controller);
}

JointVector Workcell::axes_from_joints(const JointVector& q) const {
  JointVector axes;
  for (int i = 0; i < kNumJoints; ++i) {
    const Link& L = link(i);
    axes[i] = L.sign * q[i] * unit_scale(L) + L.offset;
  }
  return axes;
}

JointVector Workcell::joints_from_axes(const JointVector& axes) const {
  JointVector q;
  for (int i = 0; i < kNumJoints; ++i) {
    const Link& L = link(i);
    q[i] = (axes[i] - L.offset) / (L.sign * unit_scale(L));
  }
  return q;
}

int Workcell::index_of_axis(std::string_view axis) const {
  for (int i = 0; i < kNumJoints; ++i) {
    if (link(i).axis == axis) return i;
  }
  return -1;
}

}  // namespace millcell
