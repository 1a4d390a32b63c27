// Shared fixtures of the control tests: the Panda at a ready pose with its pen-tip frame.
#pragma once

#include "../robot/fixtures.hpp"
#include "hmmotion/robot/robot.hpp"

namespace hmmotion::control::test {

inline const Vector& q_ready() {
  static const Vector q = (Vector(7) << 0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785).finished();
  return q;
}

struct Panda {
  robot::Robot robot{robot::test::panda_urdf(), robot::test::panda_options()};
  robot::RobotWorkspace ws{robot};
  Index tcp = robot.frame_id("panda_hand_tcp");
};

}  // namespace hmmotion::control::test
