#include "hitask/robots/environment.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"

namespace hitask {

namespace {

Eigen::Vector3d spring_damper(const ContactLaw& law, double depth, const Eigen::Vector3d& normal,
                              const Eigen::Vector3d& velocity) {
  const double magnitude = law.stiffness * depth - law.damping * velocity.dot(normal);
  return std::max(0.0, magnitude) * normal;
}

void check_law(const ContactLaw& law, const std::string& what) {
  if (!(std::isfinite(law.stiffness) && law.stiffness >= 0.0)) {
    throw InvalidArgument(what + ": stiffness must be finite and >= 0 N/m");
  }
  if (!(std::isfinite(law.damping) && law.damping >= 0.0)) {
    throw InvalidArgument(what + ": damping must be finite and >= 0 Ns/m");
  }
}

}  // namespace

Eigen::Vector3d Push::at(double t) const {
  const double local = t - start;
  if (local <= 0.0 || local >= duration)
    return Eigen::Vector3d::Zero();
  const double rise = ramp > 0.0 ? std::min(1.0, local / ramp) : 1.0;
  const double fall = ramp > 0.0 ? std::min(1.0, (duration - local) / ramp) : 1.0;
  return std::min(rise, fall) * force;
}

void Environment::validate() const {
  for (int f : frames()) {
    if (f < 0)
      throw InvalidArgument("environment: frame index " + std::to_string(f) + " is negative");
  }
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const std::string what = "environment plane " + std::to_string(i + 1);
    if (!planes[i].point.allFinite() || !planes[i].normal.allFinite() ||
        std::abs(planes[i].normal.norm() - 1.0) > 1e-9) {
      throw InvalidArgument(what + ": point must be finite and normal a unit vector");
    }
    check_law(planes[i].law, what);
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const std::string what = "environment box " + std::to_string(i + 1);
    if (!boxes[i].min.allFinite() || !boxes[i].max.allFinite() ||
        (boxes[i].min.array() > boxes[i].max.array()).any()) {
      throw InvalidArgument(what + ": min and max must be finite with min <= max per axis");
    }
    check_law(boxes[i].law, what);
  }
  for (std::size_t i = 0; i < pushes.size(); ++i) {
    const Push& p = pushes[i];
    const std::string what = "push " + std::to_string(i + 1);
    if (!std::isfinite(p.start) || !std::isfinite(p.duration) || !std::isfinite(p.ramp) ||
        !p.force.allFinite() || p.ramp < 0.0 || p.duration < 2.0 * p.ramp) {
      throw InvalidArgument(what + ": expected finite values, ramp >= 0 and duration >= 2 ramp");
    }
  }
}

Eigen::Vector3d Environment::contact_force(int frame, const Eigen::Vector3d& position,
                                           const Eigen::Vector3d& velocity) const {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  for (const ContactPlane& plane : planes) {
    if (plane.frame != frame)
      continue;
    const double depth = (plane.point - position).dot(plane.normal);
    if (depth > 0.0)
      force += spring_damper(plane.law, depth, plane.normal, velocity);
  }
  for (const ContactBox& box : boxes) {
    if (box.frame != frame)
      continue;
    if ((position.array() < box.min.array()).any() || (position.array() > box.max.array()).any()) {
      continue;
    }
    // Push out through the face of least penetration.
    double depth = kInfinity;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (int axis = 0; axis < 3; ++axis) {
      const double to_min = position(axis) - box.min(axis);
      const double to_max = box.max(axis) - position(axis);
      if (to_min < depth) {
        depth = to_min;
        normal = -Eigen::Vector3d::Unit(axis);
      }
      if (to_max < depth) {
        depth = to_max;
        normal = Eigen::Vector3d::Unit(axis);
      }
    }
    force += spring_damper(box.law, depth, normal, velocity);
  }
  return force;
}

Eigen::Vector3d Environment::push_force(int frame, double t) const {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  for (const Push& p : pushes) {
    if (p.frame == frame)
      force += p.at(t);
  }
  return force;
}

std::vector<int> Environment::frames() const {
  std::vector<int> out;
  const auto add = [&](int f) {
    if (std::find(out.begin(), out.end(), f) == out.end())
      out.push_back(f);
  };
  for (const ContactPlane& plane : planes)
    add(plane.frame);
  for (const ContactBox& box : boxes)
    add(box.frame);
  for (const Push& push : pushes)
    add(push.frame);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace hitask
